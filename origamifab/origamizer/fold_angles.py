"""The fold angles and assignments of an exact folded form, and its checks: CreasePattern + 3D
positions -> CreasePattern with foldedForm, edges_foldAngle and assignments, or a DesignError
naming the check that fails and the molecule where.

Place in the pipeline: the last step of folded_form.fold_exact, and of sink.sink_folds after each
sink; design runs check_hidden after the sinks. Every edge's fold angle is the signed dihedral
angle of the folded faces (FOLD's sign), its assignment follows the sign (the crimp creases, "U"
until then, get theirs here; a Voronoi "mountain" the folded form bends the other way becomes a
valley), and the result is checked (pattern.verify_folded): surface on the mesh, each assignment
agreeing with its angle, and unless the caller leaves it for later, the tucks hidden (inside a
closed mesh, no tuck face crossing a surface face). A flat crease (+-180) keeps its designed sign,
except in a fully flat crimp pair, where one becomes a mountain (Maekawa: flat_crimp_signs); the
layer order that decides which one is not computed, and Maekawa is reported (check_maekawa), not
enforced.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import DesignError
from ..mesh.polymesh import PolyMesh
from ..pattern.crease_pattern import CreasePattern, FaceCorners, molecule_name
from ..pattern.verify_folded import (check_angles, check_crossing, check_inside, check_surface, extent,
                                     fully_flat_vertices, signed_fold_angles)

FLAT_DEG = 1e-4  # a fold within this of +-180 degrees is flat; within this of 0, unfolded


def assignments_from_angles(designed: list[str] | np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Each crease's assignment (an array of strings) from its folded dihedral angle (FOLD's
    sign): M below 0, V above, F where it stays unfolded; B stays B. A flat fold (+-180: the two
    faces coincide, and their order, which the positions cannot tell, decides the sign) keeps
    its designed assignment unless that was F or U, which become V."""
    a = np.asarray(designed)
    size = np.abs(np.asarray(angles, dtype=np.float64))
    flat_keeps = (a == "M") | (a == "V")
    out = np.where(size < FLAT_DEG, "F",
                   np.where(180.0 - size < FLAT_DEG, np.where(flat_keeps, a, "V"), np.where(angles > 0, "V", "M")))
    return np.where(a == "B", "B", out)


def flat_crimp_signs(cp: CreasePattern, assignment: list[str] | np.ndarray,
                     flat: np.ndarray) -> list[str] | np.ndarray:
    """Assignments that satisfy Maekawa's theorem (|M - V| = 2) at every vertex whose folded
    creases all fold flat, where a flat crimp had kept its designed sign: at such a vertex of
    degree 4 with all four valleys, two of them on one straight line (a Voronoi valley or a fin
    axis) and the other two a crimp crease and its mirror image in the other layer, one of the
    pair must be a mountain (the two layers face opposite ways). The first of the pair,
    counter-clockwise after the line, whose other end is not itself a fully flat vertex is made
    the mountain (where both ends are, nothing is changed: the flip would have to run on along
    the lines). Likewise at a vertex of degree 4 with all four valleys on two lines crossing at
    right angles (the sheet folded flat in quarters: the bunny's three and the double torus's
    two Maekawa failures), the first of the four, counter-clockwise, whose other end is not fully
    flat. Which layer lies on top is not computed, so this is the local choice, not a checked
    layer order; check_maekawa counts what is left. The assignments come back as they were given
    (a list, or a copy of an array)."""
    marks = np.asarray(assignment)
    out = marks.copy() if isinstance(assignment, np.ndarray) else list(assignment)
    V = cp.vertices
    # flipping V to M keeps every crease folded, so which vertices are fully flat stays the same
    all_flat = fully_flat_vertices(cp.edges, marks, flat, len(V))
    ends_of = cp.edges.astype(np.int64)

    def count(at_edge: np.ndarray) -> np.ndarray:
        return np.bincount(ends_of[at_edge].ravel(), minlength=len(V))

    # the vertices looked at: fully flat, four folded creases, all valleys
    candidate = all_flat & (count(np.isin(marks, ["M", "V"])) == 4) & (count(marks == "V") == 4)
    around: dict[int, list[int]] = {}
    for e in np.flatnonzero(candidate[ends_of].any(axis=1)).tolist():
        for a in ends_of[e].tolist():
            if candidate[a]:
                around.setdefault(a, []).append(e)
    for v, edges in around.items():
        folded = [e for e in edges if out[e] in ("M", "V")]
        if len(folded) != 4 or any(out[e] != "V" for e in folded):
            continue
        ends = [int(cp.edges[e][1] if cp.edges[e][0] == v else cp.edges[e][0]) for e in folded]
        d = V[ends] - V[v]
        order = np.argsort(np.arctan2(d[:, 1], d[:, 0]), kind="stable")
        folded, ends = [folded[k] for k in order], [ends[k] for k in order]
        u = d[order] / np.linalg.norm(d[order], axis=1)[:, None]
        lines = [k for k in range(2) if u[k] @ u[k + 2] < -1 + 1e-9]  # creases k, k + 2 on one line
        if len(lines) == 1:
            choices = [lines[0] + 1, (lines[0] + 3) % 4]  # the crimp pair
        elif len(lines) == 2 and abs(u[0] @ u[1]) < 1e-9:
            # two lines crossing at right angles: the sheet folded flat in quarters, where the
            # second fold turns one half of its line over (any one of the four creases)
            choices = [0, 1, 2, 3]
        else:
            continue  # no straight line through v, or two at another angle: not folded flat so
        # the first crease whose other end is not itself fully flat (flipping one that is would
        # break Maekawa, or a straight valley, there)
        pair = [k for k in choices if not all_flat[ends[k]]]
        if pair:
            out[folded[pair[0]]] = "M"
    return out


def with_fold_angles(cp: CreasePattern, X: np.ndarray, mesh: PolyMesh, hidden: bool = True,
                     corners: FaceCorners | None = None) -> CreasePattern:
    """The pattern with the exact folded form X (one 3D point per vertex), every edge's fold angle
    the signed dihedral angle of X and its assignment following the sign (assignments_from_angles),
    after the independent checks (pattern.verify_folded: surface on the mesh, angles and
    assignments agreeing and, unless hidden=False, the tucks hidden: check_hidden); a DesignError
    naming the failed check otherwise. corners: face_corners(cp.faces), where the caller has them."""
    folded = signed_fold_angles(cp.edges, cp.faces, X, corners)
    angles = folded.copy()
    marks = assignments_from_angles(cp.assignment, angles)
    angles[(marks == "F") | (marks == "B")] = 0.0
    flat = 180.0 - np.abs(angles) < FLAT_DEG  # a flat fold's sign is its assignment's
    marks = np.asarray(flat_crimp_signs(cp, marks, flat))
    angles[flat] = np.where(marks[flat] == "V", 180.0, -180.0)
    result = replace(cp, folded=X, fold_angle=angles, assignment=marks.tolist())
    _raise_failed(result, check_surface(result, X, mesh, 1e-9 * extent(X)),
                  check_angles(result, X, folded=folded, assign=marks))
    if hidden:
        check_hidden(result, mesh)
    return result


def check_hidden(cp: CreasePattern, mesh: PolyMesh) -> None:
    """The DesignError of the first failing check of the folded form's tucks: inside a closed mesh
    (check_inside), no tuck face crossing a surface face (check_crossing)."""
    X = np.asarray(cp.folded, dtype=np.float64)
    tol = 1e-9 * extent(X)
    _raise_failed(cp, check_inside(cp, X, mesh, tol), check_crossing(cp, X, tol))


def _raise_failed(cp: CreasePattern, *checks) -> None:
    """The DesignError of the first of `checks` (pattern.verify_folded) that fails, naming the
    molecule where it does (the check names a face, or a vertex: the molecule of a tuck face at
    it); its `check` is that check's name."""
    for c in checks:
        if not c.ok:
            error = DesignError(f"the exact folded form fails the {c.name} check ({c.violations}x) at "
                                f"{_in_molecule(cp, c)}; try another cut or root face")
            error.check = c.name  # design's refusal adds the coarse mesh's advice to an inside check's
            raise error


def _in_molecule(cp: CreasePattern, check) -> str:
    """A failed check's `where` with the molecule it is in, where it names a face or a vertex."""
    f, v = check.face, check.vertex
    if v is not None and cp.face_kind is not None:
        f = next((f for f, face in enumerate(cp.faces) if v in face and cp.face_kind[f] != "surface"), None)
    return check.where if f is None or cp.face_kind is None else f"{check.where}, in the {molecule_name(cp, f)}"

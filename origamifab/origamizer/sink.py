"""Sink folds (paper Section 4.3.3, Figure 13): condition (12), the vertex tuck within the proxy.

Place in the pipeline: after `folded_form.fold_exact`, on its exact folded form; `design
--fold exact` runs it and reports condition (12).

(12) asks that the depth d_vert(i) of the folded vertex tuck at mesh vertex i (the largest
distance from the vertex, along its joint axis, of a point of the tuck) be at most the tuck
proxy's depth d'(i). Where it is deeper, the tuck is open-sunk about the plane perpendicular to
the joint axis at depth h = d'(i): every point of the tuck beyond the plane is reflected about
it, which is an isometry on each face, and every face that the plane crosses is split along it by
a new crease (the creases on the plane of reflection, whose assignments come out alike, as the
paper's open sink has them). The part beyond the plane must be the vertex tuck's own: when the
region beyond the plane reaches a surface corner, another vertex's tuck, or a face the plane
crosses more than twice, or when the sunk form fails the folded-form checks (a tuck poking
through the surface), that vertex is left as it was and (12) is reported violated there.

A reflected point at depth z comes back to 2 h - z; one sink brings any tuck up to 2 d'(i) deep
within d'(i), which is what the examples need (the designed cube's tucks are 1.47 d' deep).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import DesignError
from ..mesh.polymesh import PolyMesh
from ..pattern.crease_pattern import CreasePattern
from ..pattern.verify_folded import check_isometry
from .folded_form import ISOMETRY_TOL, with_fold_angles
from .solve import mesh_tuck_proxy
from .tuck_proxy import mean_edge_length, slack_entry

SIDE_REL = 1e-9  # a point within this (x the depth) of the plane is on it


def tuck_depths(cp: CreasePattern, X: np.ndarray, axis: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """d_vert(i) for every mesh vertex: the largest depth along its joint axis of a corner of its
    vertex-tuck faces (0 where it has none)."""
    out = np.zeros(len(axis))
    for face, kind, el in zip(cp.faces, cp.face_kind, cp.face_element):
        if kind == "vertex-tuck" and el is not None and el >= 0:
            out[el] = max(out[el], float(((X[face] - origin[el]) @ axis[el]).max()))
    return out


def _border_depth(cp: CreasePattern, X: np.ndarray, i: int, origin: np.ndarray, axis: np.ndarray) -> float:
    """The largest depth along the joint axis of a corner that vertex i's tuck shares with another
    face (the ends of the edge tucks around it: the paper's max d_edge(i, j))."""
    mine = np.zeros(len(X), dtype=bool)
    other = np.zeros(len(X), dtype=bool)
    for face, kind, el in zip(cp.faces, cp.face_kind, cp.face_element):
        (mine if kind == "vertex-tuck" and el == i else other)[face] = True
    shared = np.flatnonzero(mine & other)
    return float(((X[shared] - origin) @ axis).max()) if len(shared) else 0.0


class _Sink:
    """One vertex's sink on a copy of the pattern's lists (vertices, folded points, faces, edges)."""

    def __init__(self, cp: CreasePattern, X: np.ndarray) -> None:
        self.V = [tuple(p) for p in cp.vertices.tolist()]
        self.X = X.copy()
        self.faces = [list(f) for f in cp.faces]
        self.kind, self.element = list(cp.face_kind), list(cp.face_element)
        self.molecule = None if cp.face_molecule is None else list(cp.face_molecule)
        self.edges = [tuple(e) for e in cp.edges.tolist()]
        self.assignment = list(cp.assignment)
        self.angle = list(cp.fold_angle.tolist())

    def pattern(self, cp: CreasePattern) -> CreasePattern:
        return replace(cp, vertices=np.array(self.V), edges=np.array(self.edges), assignment=self.assignment,
                       fold_angle=np.array(self.angle), faces=self.faces, face_kind=self.kind,
                       face_element=self.element, face_molecule=self.molecule, folded=self.X)

    def region(self, i: int, side: np.ndarray) -> list[int] | None:
        """Vertex i's tuck faces with a corner beyond the plane; None when a corner beyond it is
        also a corner of another face (the plane does not cut the tuck off from the rest)."""
        mine = [f for f, (k, el) in enumerate(zip(self.kind, self.element)) if k == "vertex-tuck" and el == i]
        inside = np.zeros(len(self.kind), dtype=bool)
        inside[mine] = True
        beyond = side > 0
        region = [f for f in mine if beyond[self.faces[f]].any()]
        cut_off = np.zeros(len(side), dtype=bool)
        for f in region:
            cut_off[self.faces[f]] = True
        cut_off &= beyond
        for f, face in enumerate(self.faces):
            if not inside[f] and cut_off[face].any():
                return None
        return region

    def apply(self, i: int, origin: np.ndarray, axis: np.ndarray, h: float) -> bool:
        """Sink vertex i's tuck at depth h (see the module docstring); False when it cannot be
        done here (the lists may then hold new points: the caller drops this _Sink)."""
        z = (self.X - origin) @ axis
        eps = SIDE_REL * max(h, 1e-300)
        side = np.where(z > h + eps, 1, np.where(z < h - eps, -1, 0))
        region = self.region(i, side)
        if not region:
            return False
        cut: dict[tuple[int, int], int] = {}  # edge (a < b) crossed by the plane -> its new point
        pieces: dict[int, tuple[list[int], list[int]]] = {}
        for f in region:
            face = self.faces[f]
            ring: list[int] = []
            for a, b in zip(face, face[1:] + face[:1]):
                ring.append(a)
                if side[a] * side[b] < 0:
                    key = (a, b) if a < b else (b, a)
                    if key not in cut:
                        t = (h - z[a]) / (z[b] - z[a])
                        self.V.append(tuple((1 - t) * np.asarray(self.V[a]) + t * np.asarray(self.V[b])))
                        cut[key] = len(self.V) - 1
                        self.X = np.vstack([self.X, (1 - t) * self.X[a] + t * self.X[b]])
                        side = np.append(side, 0)
                    ring.append(cut[key])
            if not (side[ring] > 0).any() or not (side[ring] < 0).any():
                continue  # wholly beyond (or on) the plane: reflected, not split
            on = [k for k, v in enumerate(ring) if side[v] == 0]
            signs = [side[v] for v in ring if side[v] != 0]
            if sum(s != t for s, t in zip(signs, signs[1:] + signs[:1])) != 2 or len(on) != 2:
                return False  # the plane crosses this face more than once
            k0, k1 = on
            part1, part2 = ring[k0:k1 + 1], ring[k1:] + ring[:k0 + 1]
            if len(part1) < 3 or len(part2) < 3:
                return False
            pieces[f] = (part1, part2) if (side[part1] >= 0).all() else (part2, part1)
        # commit: split the crossed edges and faces, add the creases on the plane, reflect
        number = {(min(a, b), max(a, b)): k for k, (a, b) in enumerate(self.edges)}
        for key, p in cut.items():
            e = number[key]
            a, b = self.edges[e]
            self.edges[e] = (a, p)
            self.edges.append((p, b))
            self.assignment.append(self.assignment[e])
            self.angle.append(self.angle[e])
        for f, (outer, inner) in pieces.items():
            self.faces[f] = inner
            self.faces.append(outer)
            self.kind.append(self.kind[f])
            self.element.append(self.element[f])
            if self.molecule is not None:
                self.molecule.append(self.molecule[f])
            self.edges.append((outer[0], outer[-1]))
            self.assignment.append("U")
            self.angle.append(0.0)
        for face in [self.faces[f] if f not in pieces else pieces[f][0] for f in region]:
            for v in face:
                if side[v] > 0:
                    side[v] = 0  # reflected once
                    self.X[v] -= 2.0 * (z[v] - h) * axis
        return True


def _sunk(cp: CreasePattern, X: np.ndarray, mesh: PolyMesh, deep: list[tuple[int, float]], origin: np.ndarray,
          axis: np.ndarray) -> tuple[CreasePattern, int] | None:
    """The pattern with the tucks `deep` (vertex, depth) sunk and its folded form checked, with how
    many were sunk; None when one cannot be sunk or the result fails a check."""
    if not deep:
        return cp, 0
    step = _Sink(cp, X)
    for i, h in deep:
        if not step.apply(i, origin[i], axis[i], h):
            return None
    try:
        trial = with_fold_angles(step.pattern(cp), step.X, mesh)
    except DesignError:
        return None  # a sunk tuck would show or cross the surface
    if not check_isometry(trial, trial.folded, rel_tol=ISOMETRY_TOL).ok:
        return None
    return trial, len(deep)


def sink_folds(cp: CreasePattern, mesh: PolyMesh) -> tuple[CreasePattern, dict]:
    """The pattern with every vertex tuck deeper than the tuck proxy sunk to its depth where that
    can be done (see the module docstring), and the report of condition (12): {"sunk": vertices
    sunk, "12": {min_slack, where, violations, condition}} with the slack d'(i) - d_vert(i) in
    mean edge lengths."""
    if cp.folded is None or cp.mesh_scale is None or cp.face_kind is None:
        raise DesignError("sink folds need an exact folded form; run fold_exact first")
    proxy = mesh_tuck_proxy(mesh)  # the one the solve built for this mesh
    s = float(cp.mesh_scale)
    origin, axis, proxy_depth = mesh.vertices * s, proxy.axis, proxy.depth * s
    X = np.array(cp.folded, dtype=np.float64)
    depth = tuck_depths(cp, X, axis, origin)
    deep = []  # (vertex, sink depth) of every tuck deeper than the proxy with room to sink it
    for i in np.flatnonzero(depth > proxy_depth * (1 + 1e-9)).tolist():
        h = max(float(proxy_depth[i]), _border_depth(cp, X, i, origin[i], axis[i]))
        if depth[i] > h * (1 + 1e-9):  # else its border with the fins is as deep as it: (11) fails there
            deep.append((i, h))
    # all at once, checked once; where that fails, one vertex at a time
    both = _sunk(cp, X, mesh, deep, origin, axis)
    if both is not None:
        cp, sunk = both
    else:
        sunk = 0
        for i, h in deep:
            one = _sunk(cp, cp.folded, mesh, [(i, h)], origin, axis)
            if one is not None:
                cp, sunk = one[0], sunk + 1
    X = cp.folded
    depth = tuck_depths(cp, X, axis, origin)
    has_tuck = np.zeros(mesh.n_vertices, dtype=bool)
    for kind, el in zip(cp.face_kind, cp.face_element):
        if kind == "vertex-tuck" and el is not None and el >= 0:
            has_tuck[el] = True
    slack = np.where(has_tuck, (proxy_depth - depth) / (mean_edge_length(mesh) * s), np.nan)
    entry = slack_entry(slack, lambda k: f"vertex {k}", tol=1e-7)
    return cp, {"sunk": sunk, "12": {**entry, "condition": "d_vert <= d' (vertex tuck depth, after sink folds)"}}

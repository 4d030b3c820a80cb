"""An independent check of a written crease pattern against the input mesh (issue 3's tests).

It reads only the .fold file and the PolyMesh, never the solver's bookkeeping, and lists every
violation with where it is:

- the file against DESIGN.md (keys, classes, unit, counts, metadata), fold-angle signs agreeing
  with the assignments (V > 0, M < 0, B and F = 0);
- the planar graph: no duplicate vertices or edges, every face counter-clockwise with positive
  area, every face side an edge, every crease between two faces and every B edge on one;
- the tiling: the B edges form one convex cycle, the face areas sum to its area, no two faces
  overlap (proved by the faces' orientation and shared sides where they allow it: _covered_once;
  otherwise, and to say where, every pair of faces whose boxes meet, by shapely's STRtree);
- every surface face congruent to its mesh face scaled by origamifab:meshScale (all side lengths
  and diagonals, 1e-9 relative; a surface face's element is its face in the input file, which
  the loader may have split into several mesh faces), every mesh face covered, and its
  folded-form vertices on the scaled mesh;
- each edge-tucking molecule (its faces' union) an isosceles trapezoid whose legs are the mesh
  edge and with min(A0B1, A1B0) >= AB; each vertex-tucking molecule convex, except dented at the
  ends of split digons (edge splitting puts them on the arc at an ETM's wide end, Section 7.2);
  no flat valley on the boundary of a molecule (an ETM's axis and a VTM's Voronoi edges lie
  inside; an exact folded form may fold a border flat);
- an exact folded form (origamifab:foldedForm = "exact", written by `design --fold exact`): every
  check of pattern.verify_folded (faces isometric, surface on the mesh, tucks hidden, angles and
  assignments agreeing with the folded state).
"""

from __future__ import annotations

import itertools
import json
import math
import os
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UserError
from ..mesh.polymesh import PolyMesh
from .crease_pattern import FACE_KINDS, CreasePattern, face_corners
from .fold import from_fold_dict

REL = 1e-9  # relative tolerance of congruence and of the tiling sums


@dataclass
class Violation:
    """One failed check: which check, where (face / edge / molecule), and what was found."""

    check: str
    where: str
    detail: str

    def __str__(self) -> str:
        return f"{self.check}: {self.where}: {self.detail}"


@dataclass
class VerifyResult:
    """Every violation found, and a few figures about the pattern."""

    violations: list[Violation] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.violations

    def add(self, check: str, where: str, detail: str) -> None:
        self.violations.append(Violation(check, where, detail))

    def checks_failed(self) -> set[str]:
        return {v.check for v in self.violations}

    def summary(self, limit: int = 20) -> str:
        if self.ok:
            return "ok: " + ", ".join(f"{k} {v}" for k, v in self.stats.items())
        lines = [str(v) for v in self.violations[:limit]]
        if len(self.violations) > limit:
            lines.append(f"... and {len(self.violations) - limit} more")
        return "\n".join(lines)


def verify_file(path: str | os.PathLike[str], mesh: PolyMesh) -> VerifyResult:
    """Verify a .fold file against the mesh it was designed from."""
    name = Path(path).name
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise UserError(f"{name}: cannot read a FOLD file ({exc})") from None
    if not isinstance(data, dict):
        raise UserError(f"{name}: not a FOLD file (top level is not an object)")
    return verify_fold_dict(data, mesh, name)


def verify_fold_dict(data: dict[str, Any], mesh: PolyMesh, name: str = "FOLD") -> VerifyResult:
    """Verify a parsed FOLD object: its schema, then the pattern it holds."""
    result = VerifyResult()
    _check_schema(data, result)
    try:
        cp = from_fold_dict(data, name)
    except UserError as exc:
        result.add("schema", name, str(exc))
        return result
    _check_pattern(cp, mesh, result)
    return result


def verify_pattern(cp: CreasePattern, mesh: PolyMesh) -> VerifyResult:
    """Verify an in-memory CreasePattern (the schema checks need verify_file)."""
    result = VerifyResult()
    _check_pattern(cp, mesh, result)
    return result


# ----------------------------------------------------------------------------------------------
# schema


def _check_schema(data: dict[str, Any], r: VerifyResult) -> None:
    def need(key: str, ok: bool, detail: str) -> None:
        if not ok:
            r.add("schema", key, detail)

    need("file_spec", data.get("file_spec") == 1.2, f"is {data.get('file_spec')!r}, expected 1.2")
    need("file_creator", str(data.get("file_creator", "")).startswith("origamifab"),
         f"is {data.get('file_creator')!r}, expected 'origamifab <version>'")
    need("file_classes", data.get("file_classes") == ["singleModel"],
         f"is {data.get('file_classes')!r}, expected ['singleModel']")
    need("frame_classes", data.get("frame_classes") == ["creasePattern"],
         f"is {data.get('frame_classes')!r}, expected ['creasePattern']")
    need("frame_attributes", isinstance(data.get("frame_attributes"), list) and "2D" in data["frame_attributes"],
         f"is {data.get('frame_attributes')!r}, expected ['2D']")
    need("frame_unit", data.get("frame_unit") == "mm", f"is {data.get('frame_unit')!r}, expected 'mm'")
    keys = ("vertices_coords", "edges_vertices", "edges_assignment", "edges_foldAngle",
            "faces_vertices", "faces_origamifab:kind", "faces_origamifab:element")
    for key in keys:
        need(key, isinstance(data.get(key), list), "missing or not a list")
    if not all(isinstance(data.get(k), list) for k in keys):
        return
    n = len(data["vertices_coords"])
    m = len(data["edges_vertices"])
    nf = len(data["faces_vertices"])
    need("vertices_coords", all(isinstance(p, list) and len(p) == 2 for p in data["vertices_coords"]),
         "every vertex must have 2 coordinates (x, y) in frame 0")
    for key in ("edges_assignment", "edges_foldAngle"):
        need(key, len(data[key]) == m, f"has {len(data[key])} entries for {m} edges")
    for key in ("faces_origamifab:kind", "faces_origamifab:element"):
        need(key, len(data[key]) == nf, f"has {len(data[key])} entries for {nf} faces")
    if "faces_origamifab:molecule" in data:
        molecule = data["faces_origamifab:molecule"]
        need("faces_origamifab:molecule", isinstance(molecule, list) and len(molecule) == nf,
             f"has {len(molecule) if isinstance(molecule, list) else 'no list of'} entries for {nf} faces")
    bad = [k for k in data["faces_origamifab:kind"] if not isinstance(k, str) or k not in FACE_KINDS]
    need("faces_origamifab:kind", not bad, f"unknown kinds {sorted(set(map(str, bad)))}")
    need("faces_origamifab:element", all(isinstance(e, int) for e in data["faces_origamifab:element"]),
         "every element must be an integer")
    scale = data.get("origamifab:meshScale")
    need("origamifab:meshScale", isinstance(scale, (int, float)) and not isinstance(scale, bool)
         and math.isfinite(scale) and scale > 0,
         f"is {scale!r}, expected a positive number")
    frames = data.get("file_frames")
    folded = [f for f in frames if isinstance(f, dict) and isinstance(f.get("frame_classes"), list)
              and "foldedForm" in f["frame_classes"]] if isinstance(frames, list) else []
    need("file_frames", len(folded) == 1, "expected exactly one foldedForm frame")
    if len(folded) == 1:
        f = folded[0]
        need("file_frames[foldedForm].frame_parent", f.get("frame_parent") == 0, "expected 0")
        need("file_frames[foldedForm].frame_inherit", f.get("frame_inherit") is True, "expected true")
        coords = f.get("vertices_coords")
        need("file_frames[foldedForm].vertices_coords",
             isinstance(coords, list) and len(coords) == n
             and all(isinstance(p, list) and len(p) == 3 for p in coords),
             f"expected {n} points [x, y, z]")


# ----------------------------------------------------------------------------------------------
# the pattern


def _signed_area(pts: np.ndarray) -> float:
    p = pts.tolist()
    return 0.5 * sum(p[k - 1][0] * p[k][1] - p[k][0] * p[k - 1][1] for k in range(len(p)))


def _is_sliver(area: np.ndarray, longest2: np.ndarray) -> np.ndarray:
    """A face is degenerate when its area is at most REL x its longest side squared (`longest2`;
    a triangle then is at most 2 REL of that side thin: its corners are collinear within the
    congruence tolerance), whatever its size: a tiny face of a sound shape (a crimp across a
    short valley) is a face of the pattern like any other."""
    return area <= REL * longest2


def _polygons(face_pts: list[np.ndarray]) -> np.ndarray:
    """shapely polygons of all faces at once (an empty polygon where a face is unusable)."""
    import shapely

    good = [f for f, p in enumerate(face_pts) if len(p) >= 3]
    out = np.array([shapely.Polygon()] * len(face_pts), dtype=object)
    if good:
        lengths = [len(face_pts[f]) for f in good]
        rings = shapely.linearrings(np.concatenate([face_pts[f] for f in good]),
                                    indices=np.repeat(np.arange(len(good)), lengths))
        out[good] = shapely.polygons(rings)
    return out


def _strip_collinear(pts: np.ndarray, tol: float) -> list[int]:
    """Indices of the corners of a closed polygon, dropping vertices that lie on a straight side."""
    keep = list(range(len(pts)))
    changed = True
    while changed and len(keep) > 3:
        changed = False
        for n in range(len(keep)):
            a, b, c = pts[keep[n - 1]], pts[keep[n]], pts[keep[(n + 1) % len(keep)]]
            ac = c - a
            length = float(np.hypot(*ac))
            if length == 0:
                continue
            off = abs(float(ac[0] * (b - a)[1] - ac[1] * (b - a)[0])) / length
            along = float(np.dot(b - a, ac)) / length
            if off <= tol and 0 < along < length:
                del keep[n]
                changed = True
                break
    return keep


def _check_pattern(cp: CreasePattern, mesh: PolyMesh, r: VerifyResult) -> None:
    import shapely

    given = mesh
    mesh = cp.designed_mesh(mesh)
    V = cp.vertices
    n, m, nf = len(V), len(cp.edges), len(cp.faces)
    if n == 0 or m == 0 or nf == 0:
        r.add("graph", "pattern", f"{n} vertices, {m} edges, {nf} faces: nothing to check")
        return
    size = float(np.max(np.ptp(V, axis=0)))
    tol = REL * size  # two vertices closer than this are one vertex left unmerged
    _check_edges(cp, r, tol)
    sides = _Sides.of(cp)
    face_pts, areas = _check_faces(cp, r, sides)
    outline_area = _check_outline(cp, r)
    if outline_area is not None:
        total = float(sum(areas))
        if abs(total - outline_area) > REL * 10 * outline_area:
            r.add("tiling", "sheet", f"face areas sum to {total:.9g} mm2, outline encloses {outline_area:.9g}")
    polys = _polygons(face_pts)
    valid = shapely.is_valid(polys) & ~shapely.is_empty(polys)
    covered_once = bool(valid.all()) and _covered_once(cp, sides)  # then no overlap, and molecules are their rims
    _check_overlaps(polys, valid, areas, r, size, covered_once)
    _check_surface(cp, mesh, face_pts, areas, r)
    _check_molecules(cp, mesh, polys, r, size, covered_once)
    r.stats.update(vertices=n, edges=m, faces=nf,
                   sheet_mm=f"{np.ptp(V[:, 0]):.1f} x {np.ptp(V[:, 1]):.1f}")
    if cp.folded_exact:
        _check_folded(cp, given, r)


def _check_folded(cp: CreasePattern, mesh: PolyMesh, r: VerifyResult) -> None:
    """An exact folded form (the file's origamifab:foldedForm = "exact") must pass every check of
    pattern.verify_folded: faces isometric, the surface on the mesh, the tucks hidden, each
    crease's angle and assignment agreeing with the folded state."""
    from .verify_folded import verify_folded

    for c in verify_folded(cp, mesh).checks:
        if not c.ok:
            r.add("folded", c.where or "folded form", f"the exact folded form fails the {c.name} check"
                  + (f" ({c.violations}x)" if c.violations else ""))
    r.stats["folded_form"] = "exact"


def _check_edges(cp: CreasePattern, r: VerifyResult, tol: float) -> None:
    from scipy.spatial import cKDTree

    V, E = cp.vertices, np.asarray(cp.edges, dtype=np.int64).reshape(-1, 2)
    loop = E[:, 0] == E[:, 1]
    short = ~loop & (np.hypot(*(V[E[:, 0]] - V[E[:, 1]]).T) <= tol)
    for i in np.flatnonzero(loop | short).tolist():
        r.add("graph", f"edge {i}", "joins a vertex to itself" if loop[i] else "has zero length")
    keys = np.sort(E, axis=1) @ np.array([len(V) + 1, 1], dtype=np.int64)
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    first_of = first[inverse.ravel()]
    for i in np.flatnonzero(first_of != np.arange(len(E))).tolist():
        r.add("graph", f"edge {i}", f"repeats edge {first_of[i]}")
    for i, j in sorted(cKDTree(V).query_pairs(tol)):
        r.add("graph", f"vertex {j}", f"coincides with vertex {i} (not merged)")
    used = np.zeros(len(V), bool)
    used[E.reshape(-1)] = True
    for v in np.nonzero(~used)[0][:20]:
        r.add("graph", f"vertex {v}", "is on no edge")
    marks, angle = np.array(cp.assignment, dtype=object), np.asarray(cp.fold_angle, dtype=np.float64)
    ok = (((marks == "V") & (angle > 0) & (angle <= 180)) | ((marks == "M") & (angle >= -180) & (angle < 0))
          | (np.isin(marks, ["B", "F"]) & (angle == 0)))
    for i in np.flatnonzero(~ok).tolist():
        r.add("fold-angle", f"edge {i}", f"assignment {cp.assignment[i]} with fold angle {angle[i]:g}")


@dataclass
class _Sides:
    """Every face's sides as arrays, the faces' corners run one after another: side k goes from
    corner here[k] to there[k] of face face[k]. Faces whose vertex lists are no polygon of the
    pattern (too short, a vertex out of range or repeated) are left out (`usable`)."""

    usable: np.ndarray  # (F,) bool
    face: np.ndarray  # (S,) the face of each side
    here: np.ndarray
    there: np.ndarray
    area: np.ndarray  # (F,) signed area of each usable face (0 for the others)
    longest2: np.ndarray  # (F,) its longest side squared

    @staticmethod
    def of(cp: CreasePattern) -> "_Sides":
        faces, V = cp.faces, cp.vertices
        fc = face_corners(faces)
        lengths, corners, face = fc.size, fc.vertex, fc.face
        inside = (corners >= 0) & (corners < len(V))
        usable = (lengths >= 3) & (np.bincount(face, weights=~inside, minlength=len(faces)) == 0)
        pairs = np.unique(face * (len(V) + 1) + np.where(inside, corners, len(V)))
        usable &= np.bincount(pairs // (len(V) + 1), minlength=len(faces)) == lengths  # no vertex twice
        keep = usable[face]
        lengths, face, here, there = lengths[usable], face[keep], corners[keep], fc.following[keep]
        first = np.cumsum(lengths) - lengths
        area, longest2 = np.zeros(len(faces)), np.zeros(len(faces))
        if len(here):
            a, b = V[here], V[there]
            area[usable] = 0.5 * np.add.reduceat(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1], first)
            longest2[usable] = np.maximum.reduceat(((a - b) ** 2).sum(axis=1), first)
        return _Sides(usable, face, here, there, area, longest2)


@dataclass(frozen=True)
class _Edges:
    """The pattern's edges by key a * n + b (a < b): each key once, in order, with the first and
    the last edge that has it (repeated edges are _check_edges' finding)."""

    n: int
    keys: np.ndarray
    first: np.ndarray
    last: np.ndarray

    @staticmethod
    def of(cp: CreasePattern, n: int) -> "_Edges":
        E = np.sort(np.asarray(cp.edges, dtype=np.int64).reshape(-1, 2), axis=1)
        keys = E[:, 0] * n + E[:, 1]
        uniq, first = np.unique(keys, return_index=True)
        return _Edges(n, uniq, first, len(keys) - 1 - np.unique(keys[::-1], return_index=True)[1])

    def find(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The place in `keys` of each side a-b, -1 where it is no edge."""
        want = np.minimum(a, b) * self.n + np.maximum(a, b)
        if not len(self.keys):
            return np.full(len(want), -1, dtype=np.int64)
        at = np.minimum(np.searchsorted(self.keys, want), len(self.keys) - 1)
        return np.where(self.keys[at] == want, at, -1)


def _check_faces(cp: CreasePattern, r: VerifyResult, sides: _Sides) -> tuple[list[np.ndarray], list[float]]:
    """Every face a counter-clockwise polygon of the pattern, not degenerate (_is_sliver), its
    sides edges; every crease the side of one face each way, every B edge of one. Returns each
    face's corner points (none for an unusable face) and area."""
    V, n = cp.vertices, len(cp.vertices)
    edges = _Edges.of(cp, n)
    side_keys = np.minimum(sides.here, sides.there) * n + np.maximum(sides.here, sides.there)
    known = edges.find(sides.here, sides.there) >= 0
    problems = ~sides.usable | (sides.area <= 0) | _is_sliver(sides.area, sides.longest2)
    problems[sides.face[~known]] = True
    unknown_at = defaultdict(list)
    for k in np.flatnonzero(~known).tolist():
        unknown_at[int(sides.face[k])].append(k)
    for f in np.flatnonzero(problems).tolist():
        if not sides.usable[f]:
            r.add("face", f"face {f}", f"vertex list {cp.faces[f][:8]} is not a simple polygon of the pattern")
            continue
        area = float(sides.area[f])
        if area <= 0:
            r.add("orientation", f"face {f}", f"signed area {area:.3g} mm2: clockwise seen from the front")
        elif _is_sliver(area, sides.longest2[f]):
            r.add("face", f"face {f}", f"zero area ({area:.3g} mm2 for a longest side of "
                  f"{np.sqrt(sides.longest2[f]):.3g} mm)")
        for k in unknown_at.get(f, []):
            r.add("face", f"face {f}", f"side {sides.here[k]}-{sides.there[k]} is not an edge of the pattern")
    # per edge (the last of repeated ones, in the order of the first), its sides each way
    order = np.argsort(side_keys, kind="stable")
    uniq, start, count = np.unique(side_keys[order], return_index=True, return_counts=True)
    forward = np.add.reduceat((sides.here < sides.there)[order].astype(np.int64), start) if len(order) else np.zeros(0, int)
    keys_first, first_index, last_index = edges.keys, edges.first, edges.last
    at = np.searchsorted(uniq, keys_first)
    found = (at < len(uniq)) & (uniq[np.minimum(at, len(uniq) - 1)] == keys_first)
    uses = np.where(found, count[np.minimum(at, len(uniq) - 1)], 0) if len(uniq) else np.zeros(len(keys_first), int)
    fwd = np.where(found, forward[np.minimum(at, len(uniq) - 1)], 0) if len(uniq) else uses
    back = uses - fwd
    outline = np.array(cp.assignment, dtype=object)[last_index] == "B"
    bad = np.where(outline, uses != 1, (fwd != 1) | (back != 1))
    for q in np.flatnonzero(bad)[np.argsort(first_index[bad], kind="stable")].tolist():
        i = int(last_index[q])
        if outline[q]:
            r.add("outline", f"edge {i}", f"B edge is a side of {uses[q]} faces (expected 1)")
        else:
            r.add("graph", f"edge {i}", f"{cp.assignment[i]} edge has {fwd[q]}+{back[q]} faces on its two sides "
                  "(expected one each side)")
    face_pts = [np.zeros((0, 2))] * len(cp.faces)
    for f in np.flatnonzero(sides.usable).tolist():
        face_pts[f] = V[cp.faces[f]]
    return face_pts, np.abs(sides.area).tolist()


def _check_outline(cp: CreasePattern, r: VerifyResult) -> float | None:
    """The B edges must form one convex cycle; return the area it encloses."""
    b_edges = cp.edges[cp.edges_with("B")] if cp.edges_with("B").size else np.zeros((0, 2), int)
    if len(b_edges) < 3:
        r.add("outline", "sheet", f"{len(b_edges)} B edges: no outline")
        return None
    nbr: dict[int, list[int]] = defaultdict(list)
    for a, b in b_edges:
        nbr[int(a)].append(int(b))
        nbr[int(b)].append(int(a))
    bad = [v for v, ns in nbr.items() if len(ns) != 2]
    if bad:
        r.add("outline", f"vertex {bad[0]}", f"{len(bad)} outline vertices do not have exactly two B edges")
        return None
    start = int(b_edges[0][0])
    cycle, prev, cur = [start], -1, start
    while True:
        nxt = nbr[cur][0] if nbr[cur][0] != prev else nbr[cur][1]
        if nxt == start:
            break
        cycle.append(nxt)
        prev, cur = cur, nxt
        if len(cycle) > len(nbr):
            break
    if len(cycle) != len(nbr):
        r.add("outline", "sheet", f"B edges form more than one cycle ({len(cycle)} of {len(nbr)} vertices in the first)")
        return None
    pts = cp.vertices[cycle]
    area = _signed_area(pts)
    if area < 0:
        pts, area = pts[::-1], -area
    d1 = np.roll(pts, -1, axis=0) - pts
    cross = d1[:, 0] * np.roll(d1, -1, axis=0)[:, 1] - d1[:, 1] * np.roll(d1, -1, axis=0)[:, 0]
    lens = np.hypot(d1[:, 0], d1[:, 1])
    worst = int(np.argmin(cross / np.maximum(lens * np.roll(lens, -1), 1e-300)))
    if cross[worst] < -REL * 10 * lens[worst] * np.roll(lens, -1)[worst]:
        r.add("outline", f"vertex {cycle[(worst + 1) % len(cycle)]}", "the sheet outline is not convex there")
    r.stats["sheet_area_mm2"] = round(area, 6)
    return area


def _covered_once(cp: CreasePattern, sides: _Sides) -> bool:
    """Whether the faces' sides prove that they cover the sheet once: every face counter-clockwise,
    every side an edge, a crease the side of one face each way, a B edge of one face, the B sides
    one simple counter-clockwise cycle. Then the faces' boundaries summed as 1-chains are the
    outline (each crease's two sides cancel), so the number of faces over a point off the edges
    is the outline's winding number there: 1 on the sheet. (With simple faces, which the caller
    checks: a face whose sides cross winds twice round some points.)"""
    import shapely

    V, n, here, there = cp.vertices, len(cp.vertices), sides.here, sides.there
    if len(cp.faces) == 0 or not sides.usable.all() or (sides.area <= 0).any():
        return False
    cross = V[here, 0] * V[there, 1] - V[there, 0] * V[here, 1]
    if len(np.unique(here * n + there)) != len(here):  # a side run the same way twice
        return False
    edges = _Edges.of(cp, n)
    at_edge = edges.find(here, there)
    if (at_edge < 0).any():
        return False  # a side that is no edge
    outline = (np.array(cp.assignment, dtype=object) == "B")[edges.last[at_edge]]
    uses = np.bincount(at_edge, minlength=len(edges.keys))[at_edge]
    if (uses != np.where(outline, 1, 2)).any():
        return False
    start, end = here[outline], there[outline]
    if len(start) < 3 or len(np.unique(start)) != len(start) or len(np.unique(end)) != len(end):
        return False
    following = dict(zip(start.tolist(), end.tolist()))
    cycle = [int(start[0])]
    while following.get(cycle[-1], cycle[0]) != cycle[0] and len(cycle) <= len(start):
        cycle.append(following[cycle[-1]])
    if len(cycle) != len(start) or cross[outline].sum() <= 0:
        return False
    return bool(shapely.is_valid(shapely.Polygon(V[cycle])))


def _check_overlaps(polys: np.ndarray, valid: np.ndarray, areas: list[float], r: VerifyResult, size: float,
                    covered_once: bool) -> None:
    """No two faces overlap: proved at once where the faces are simple (`valid`) and
    _covered_once holds; otherwise the pairs of faces whose interiors meet, measured (shapely)."""
    import shapely
    from shapely import STRtree

    for f in np.nonzero(~valid)[0][:20]:
        r.add("face", f"face {f}", "is not a simple polygon (its sides cross)")
    if covered_once:
        return
    tree = STRtree(polys)
    left, right = tree.query(polys, predicate="intersects")
    keep = (left < right) & valid[left] & valid[right]
    left, right = left[keep], right[keep]
    # measured only where the interiors meet in an area (DE-9IM "2********"): most pairs are
    # neighbours touching along a side, whose intersection is a segment (the bunny's 600k: 2x faster)
    inner = np.flatnonzero(shapely.relate_pattern(polys[left], polys[right], "2********"))
    left, right = left[inner], right[inner]
    overlap = shapely.area(shapely.intersection(polys[left], polys[right]))
    a = np.asarray(areas)
    limit = np.maximum(REL * np.minimum(a[left], a[right]), 1e-13 * size * size)
    for n in np.nonzero(overlap > limit)[0]:
        r.add("overlap", f"faces {left[n]} and {right[n]}", f"overlap by {overlap[n]:.3g} mm2")


def _match_corners(d2: np.ndarray, d3: np.ndarray, tol: float) -> list[list[int]]:
    """Every cyclic order-preserving map of the face's k corners to the mesh face's vertices under
    which every pairwise distance agrees (d2: k x k on the sheet, d3: n x n scaled mesh). A
    symmetric face (a square) has several."""
    k, n = len(d2), len(d3)
    subsets = [tuple(range(n))] if k == n else (itertools.combinations(range(n), k) if n <= 16 else [])
    found = []
    for sub in subsets:
        for shift in range(k):
            idx = [sub[(c + shift) % k] for c in range(k)]
            if np.all(np.abs(d2 - d3[np.ix_(idx, idx)]) <= tol):
                found.append(idx)
    return found


def _check_surface(cp: CreasePattern, mesh: PolyMesh, face_pts: list[np.ndarray], areas: list[float],
                   r: VerifyResult) -> None:
    kinds, elems = cp.face_kind, cp.face_element
    if kinds is None or elems is None or len(kinds) != len(cp.faces) or len(elems) != len(cp.faces):
        r.add("schema", "faces_origamifab", "face kinds/elements missing or of the wrong length")
        return
    s = cp.mesh_scale
    if s is None or not s > 0:
        r.add("schema", "origamifab:meshScale", "missing: cannot compare with the mesh")
        return
    covered = np.zeros(mesh.n_faces)
    pieces: dict[int, list[list[int]]] = defaultdict(list)  # mesh face -> corner maps of its copies
    model = s * float(np.max(np.ptp(mesh.vertices, axis=0)))
    by_file: dict[int, list[int]] = defaultdict(list)  # file face -> the mesh faces made from it
    for mf in range(mesh.n_faces):
        by_file[mesh.file_face(mf)].append(mf)
    n_surface = 0
    limits = {"surface": max(by_file, default=-1) + 1, "edge-tuck": len(mesh.edges), "vertex-tuck": mesh.n_vertices}
    for f, (kind, e) in enumerate(zip(kinds, elems)):
        lim = limits.get(kind)
        if lim is None:
            r.add("schema", f"face {f}", f"unknown kind {kind!r}")
            continue
        if not (-1 <= e < lim) or (kind == "surface" and e not in by_file):
            r.add("schema", f"face {f}", f"{kind} element {e} does not exist in the mesh")
            continue
        if kind != "surface" or len(face_pts[f]) < 3:
            continue
        n_surface += 1
        best = None  # (folded-form error, mesh face, corner map, kept corners)
        for mf in by_file[e]:
            p3 = s * mesh.vertices[list(mesh.faces[mf])]
            scale = float(np.max(np.linalg.norm(p3[:, None] - p3[None], axis=2)))
            keep = _strip_collinear(face_pts[f], REL * scale)
            p2 = face_pts[f][keep]
            d2 = np.linalg.norm(p2[:, None] - p2[None], axis=2)
            d3 = np.linalg.norm(p3[:, None] - p3[None], axis=2)
            for idx in _match_corners(d2, d3, REL * scale):
                verts = [cp.faces[f][c] for c in keep]
                err = (np.linalg.norm(cp.folded[verts] - p3[idx], axis=1) if cp.folded is not None
                       else np.zeros(len(idx)))
                if best is None or np.max(err) < np.max(best[0]):
                    best = (err, mf, idx, verts)
        if best is None:
            r.add("congruence", f"face {f} (mesh face {e})",
                  f"not congruent to the mesh face scaled by {s:g} (sides/diagonals differ)")
            continue
        err, mf, idx, verts = best
        covered[mf] += areas[f]
        pieces[mf].append(idx)
        if np.max(err) > REL * max(model, 1.0) * 10:
            worst = int(np.argmax(err))
            r.add("folded-form", f"vertex {verts[worst]} (face {f}, mesh vertex {mesh.faces[mf][idx[worst]]})",
                  f"is {err[worst]:.3g} mm from its place on the scaled mesh")
    if cp.folded is None:
        r.add("folded-form", "file_frames", "no foldedForm frame")
    for e, face in enumerate(mesh.faces):
        p3 = s * mesh.vertices[list(face)]
        normal = np.cross(p3, np.roll(p3, -1, axis=0)).sum(axis=0)
        want = 0.5 * float(np.linalg.norm(normal))
        unit = normal / np.linalg.norm(normal) if want > 0 else normal
        planar = float(np.ptp(p3 @ unit)) <= REL * np.max(np.ptp(p3, axis=0))
        used = {c for idx in pieces[e] for c in idx}
        # the copies must partition the face: whole, or pieces of a triangulation of its corners
        partition = sum(len(idx) - 2 for idx in pieces[e]) == len(face) - 2 and len(used) == len(face)
        if not partition or (planar and abs(covered[e] - want) > REL * 10 * want):
            r.add("congruence", f"mesh face {e} (file face {mesh.file_face(e)})",
                  f"covered by {len(pieces[e])} surface face(s) of {covered[e]:.6g} mm2; its area is {want:.6g}")
    r.stats["surface_faces"] = n_surface


def _molecule_groups(cp: CreasePattern) -> dict[tuple, list[int]]:
    """Faces grouped by molecule: the molecule ids when present, else kind and element and
    adjacency (faces of one group that share a side)."""
    kinds, elems = cp.face_kind or [], cp.face_element or []
    groups: dict[tuple, list[int]] = defaultdict(list)
    if cp.face_molecule is not None and len(cp.face_molecule) == len(cp.faces):
        for f, (k, e, mol) in enumerate(zip(kinds, elems, cp.face_molecule)):
            if k != "surface":
                groups[(k, e, mol)].append(f)
        return groups
    parent = list(range(len(cp.faces)))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    side: dict[tuple[int, int], int] = {}
    for f, face in enumerate(cp.faces):
        if kinds[f] == "surface":
            continue
        for a, b in zip(face, face[1:] + face[:1]):
            g = side.setdefault((min(a, b), max(a, b)), f)
            if g != f and (kinds[g], elems[g]) == (kinds[f], elems[f]):
                parent[find(f)] = find(g)
    for f in range(len(cp.faces)):
        if kinds[f] != "surface":
            groups[(kinds[f], elems[f], find(f))].append(f)
    return groups


def _check_molecules(cp: CreasePattern, mesh: PolyMesh, face_polys: np.ndarray, r: VerifyResult,
                     size: float, covered_once: bool) -> None:
    import shapely

    if cp.face_kind is None or cp.face_element is None or len(cp.face_kind) != len(cp.faces):
        return
    s = cp.mesh_scale or 1.0
    counts = {"edge-tuck": 0, "vertex-tuck": 0}
    edge_of = {(min(a, b), max(a, b)): i for i, (a, b) in enumerate(cp.edges.tolist())}
    vertex_at = {tuple(p): v for v, p in enumerate(cp.vertices.tolist())}
    split_ends = _split_digon_ends(cp)
    dented = 0
    for (kind, e, mol), faces in _molecule_groups(cp).items():
        if kind not in counts:
            continue
        counts[kind] += 1
        where = f"{kind} molecule {mol} (mesh {'edge' if kind == 'edge-tuck' else 'vertex'} {e})"
        sides: dict[tuple[int, int], int] = defaultdict(int)
        for f in faces:
            face = cp.faces[f]
            for a, b in zip(face, face[1:] + face[:1]):
                sides[(min(a, b), max(a, b))] += 1
        # the flat valleys (axes, Voronoi edges) are inside molecules; an exact folded form may
        # fold a molecule's border too, even flat (its angles are checked in 3D: _check_folded)
        rim_valleys = [k for k, c in sides.items() if c == 1 and edge_of.get(k) is not None
                       and cp.assignment[edge_of[k]] == "V" and abs(cp.fold_angle[edge_of[k]]) >= 180.0 - 1e-6
                       and not cp.folded_exact]
        if rim_valleys:
            r.add("molecule", where, f"a flat valley lies on its boundary (edge {edge_of[rim_valleys[0]]}); "
                  "those belong inside a molecule")
        rim = _rim(cp, faces, sides) if covered_once else None
        if rim is not None:  # the faces cover the sheet once: their union is what the rim encloses
            pts = cp.vertices[rim]
            area = _signed_area(pts)
        else:
            union = shapely.unary_union(face_polys[faces])
            if union.geom_type != "Polygon":
                r.add("molecule", where, f"its faces {faces[:6]} do not form one polygon")
                continue
            if len(union.interiors):
                r.add("molecule", where, "has a hole")
                continue
            pts, area = np.asarray(union.exterior.coords)[:-1], union.area
            if _signed_area(pts) < 0:
                pts = pts[::-1]
        local = float(np.max(np.ptp(pts, axis=0)))
        corners = pts[_strip_collinear(pts, 10 * REL * max(local, 1e-300))]
        if kind == "vertex-tuck":
            hull = shapely.MultiPoint(pts).convex_hull.area
            if hull - area > 10 * REL * hull + 1e-13 * size * size:
                dents = _reflex_corners(corners, 10 * REL * max(local, 1e-300))
                unsplit = [c for c in dents if vertex_at.get(tuple(c)) not in split_ends]
                if unsplit:
                    r.add("vtm-convex", where, f"not convex at ({unsplit[0][0]:.4f}, {unsplit[0][1]:.4f}) "
                          f"(area {area:.6g} mm2, hull {hull:.6g}), and no split digon ends there")
                else:
                    dented += 1
            continue
        known = 0 <= e < len(mesh.edges)  # (an unknown element is reported by the schema check)
        ell = s * float(np.linalg.norm(np.subtract(*mesh.vertices[mesh.edges[e]]))) if known else None
        problem = _trapezoid_problem(corners, ell, 10 * REL * max(local, 1e-300))
        if problem:
            r.add("etm-trapezoid", where, problem)
    r.stats.update(edge_tucks=counts["edge-tuck"], vertex_tucks=counts["vertex-tuck"])
    if dented:
        r.stats["vertex_tucks_dented_by_splits"] = dented


def _rim(cp: CreasePattern, faces: list[int], sides: dict[tuple[int, int], int]) -> list[int] | None:
    """The boundary of a molecule's faces as one loop of corners, run as the faces run them
    (counter-clockwise), from its sides used once (`sides`: how many of the faces have each);
    None where those sides are not one loop through each corner once (a hole, two pieces)."""
    following: dict[int, int] = {}
    for f in faces:
        face = cp.faces[f]
        for a, b in zip(face, face[1:] + face[:1]):
            if sides[(min(a, b), max(a, b))] == 1:
                if a in following:
                    return None
                following[a] = b
    if not following:
        return None
    loop = [next(iter(following))]
    while len(loop) <= len(following):
        b = following.get(loop[-1])
        if b is None:
            return None
        if b == loop[0]:
            break
        loop.append(b)
    return loop if len(loop) == len(following) else None


def _reflex_corners(c: np.ndarray, tol: float) -> list[np.ndarray]:
    """The corners of a counter-clockwise polygon where it turns right."""
    out = []
    for n in range(len(c)):
        u, w = c[n] - c[n - 1], c[(n + 1) % len(c)] - c[n]
        if u[0] * w[1] - u[1] * w[0] < -tol * (np.hypot(*u) + np.hypot(*w)):
            out.append(c[n])
    return out


def _split_digon_ends(cp: CreasePattern) -> set[int]:
    """Vertices at the ends of split digons: mountains between two edge-tucking molecules of one
    mesh edge. A VTM may be dented there (the digon's corner on the arc at the ETM's wide end,
    Section 7.2); anywhere else a VTM must be convex."""
    fc = face_corners(cp.faces)
    here, there, face = fc.vertex, fc.following, fc.face
    if len(here) == 0 or here.min() < 0:  # (a broken vertex list: reported by _check_faces)
        return set()
    n = max(len(cp.vertices), int(here.max()) + 1, int(np.max(cp.edges, initial=0)) + 1)
    low, high = np.minimum(here, there), np.maximum(here, there)
    order = np.argsort(low * n + high, kind="stable")  # the sides of one key in face order
    keys = (low * n + high)[order]
    start = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    count = np.diff(np.r_[start, len(keys)])
    two = start[count == 2]
    f, g, key = face[order[two]], face[order[two + 1]], keys[two]
    edges = _Edges.of(cp, n)
    at = edges.find(key // n, key % n)
    mountain = at >= 0
    mountain[mountain] = np.array(cp.assignment, dtype=object)[edges.last[at[mountain]]] == "M"
    kinds = np.array(cp.face_kind or [None] * len(cp.faces), dtype=object)
    elems = np.array(cp.face_element or [None] * len(cp.faces), dtype=object)
    split = mountain & (kinds[f] == "edge-tuck") & (kinds[g] == "edge-tuck") & (elems[f] == elems[g])
    if cp.face_molecule is not None:  # two molecules (a molecule without id counts as another)
        mols = np.array(cp.face_molecule, dtype=object)
        split &= (mols[f] == None) | (mols[f] != mols[g])  # noqa: E711 (elementwise)
    return set((key[split] // n).tolist()) | set((key[split] % n).tolist())


def _trapezoid_problem(c: np.ndarray, leg: float | None, tol: float) -> str | None:
    """Why corners c (ccw) are not an isosceles trapezoid with legs `leg` and diagonals >= leg."""
    if len(c) == 3:  # one parallel side of zero width: an isosceles triangle
        sides = [float(np.linalg.norm(c[(k + 1) % 3] - c[k])) for k in range(3)]
        for k in range(3):
            a, b = sides[(k + 2) % 3], sides[k]  # the two sides meeting at corner k
            if abs(a - b) <= tol and (leg is None or abs(a - leg) <= tol):
                return None
        return f"a triangle that is not isosceles with legs {leg}: sides {np.round(sides, 6).tolist()}"
    if len(c) != 4:
        return f"has {len(c)} corners, expected 4"

    def cross(u: np.ndarray, v: np.ndarray) -> float:
        return float(u[0] * v[1] - u[1] * v[0])

    found = []
    for k in (0, 1):  # parallel sides c[k]c[k+1] and c[k+2]c[k+3]
        p, q = c[(k + 1) % 4] - c[k], c[(k + 3) % 4] - c[(k + 2) % 4]
        if abs(cross(p, q)) > tol * (np.linalg.norm(p) + np.linalg.norm(q)):
            continue
        leg0 = float(np.linalg.norm(c[(k + 2) % 4] - c[(k + 1) % 4]))
        leg1 = float(np.linalg.norm(c[k] - c[(k + 3) % 4]))
        diag0 = float(np.linalg.norm(c[(k + 2) % 4] - c[k]))
        diag1 = float(np.linalg.norm(c[(k + 3) % 4] - c[(k + 1) % 4]))
        if abs(leg0 - leg1) > tol:
            found.append(f"legs {leg0:.9g} and {leg1:.9g} differ")
        elif abs(diag0 - diag1) > tol:
            found.append(f"diagonals {diag0:.9g} and {diag1:.9g} differ (not isosceles)")
        elif leg is not None and abs(leg0 - leg) > tol:
            found.append(f"legs {leg0:.9g} are not the mesh edge {leg:.9g}")
        elif min(diag0, diag1) < leg0 - tol:
            found.append(f"min(A0B1, A1B0) = {min(diag0, diag1):.9g} < AB = {leg0:.9g}")
        else:
            return None
    return "; ".join(found) or "no two opposite sides are parallel"

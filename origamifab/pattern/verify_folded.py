"""Independent checks of a folded form (issue 4 item 4), from the written .fold file and the mesh.

Place in the pipeline: beside pattern/verify.py (which checks the flat pattern); this module checks
the foldedForm frame. It uses only what the file holds (vertices_coords of both frames,
faces_vertices, edges, assignments, fold angles, faces_origamifab:kind/element,
origamifab:meshScale) and the input mesh, never the solver's bookkeeping:

- isometry: every pair of corners of every face (sides and diagonals) has the same length folded
  as on the sheet, within `rel_tol` relative;
- surface: every corner of a surface face lies on its input face scaled by meshScale;
- inside (closed meshes): every tuck vertex lies inside the scaled solid (generalised winding
  number >= 1/2) or on its surface (on a mesh edge or face);
- crossing (any mesh, closed or with a boundary): no tuck face crosses a surface face (triangle
  against triangle, the two intervals on the planes' common line overlapping by more than the
  tolerance; touching along a shared edge or corner is not crossing);
- angles: every crease's edges_foldAngle equals the signed dihedral angle of the folded form
  (FOLD's sign: valley +, mountain -) and agrees with its assignment (M < 0, V > 0, F = 0; an
  exactly flat fold, +-180, agrees with either);
- maekawa (check_maekawa; reported in the design's report, not part of verify_folded's verdict,
  since the sign of a flat crease needs the layer order, which is not computed): at every vertex
  off the outline whose folded creases all fold flat (+-180 in the file), the numbers of
  mountains and valleys differ by exactly two.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from itertools import chain, compress

import numpy as np
from numba import njit

from ..mesh.polymesh import PolyMesh
from .crease_pattern import CreasePattern, FaceCorners, SideFaces, element_name, face_corners

REL_TOL = 1e-6  # lengths, relative
ANGLE_TOL_DEG = 1e-4  # fold angles, degrees


@dataclass
class FoldedCheck:
    """The outcome of one check: its worst figure, where, and how many violations."""

    name: str
    ok: bool
    worst: float | None = None
    where: str = ""
    violations: int = 0
    skipped: str = ""

    @property
    def face(self) -> int | None:
        """The face `where` names ("face 216 (edge-tuck, ...)"), or None."""
        return self._named("face")

    @property
    def vertex(self) -> int | None:
        """The vertex `where` names ("vertex 2074 (winding number)"), or None."""
        return self._named("vertex")

    def _named(self, what: str) -> int | None:
        words = self.where.split()
        return int(words[1]) if len(words) > 1 and words[0] == what and words[1].isdigit() else None

    def line(self) -> str:
        if self.skipped:
            return f"{self.name}: skipped ({self.skipped})"
        state = "ok" if self.ok else f"FAILS {self.violations}x"
        worst = "" if self.worst is None else f", worst {self.worst:.3g}"
        return f"{self.name}: {state}{worst}{' at ' + self.where if self.where else ''}"


@dataclass
class FoldedResult:
    checks: list[FoldedCheck] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.checks)

    def check(self, name: str) -> FoldedCheck:
        return next(c for c in self.checks if c.name == name)

    def summary(self) -> str:
        return "; ".join(c.line() for c in self.checks)


# --------------------------------------------------------------------------- geometry
def faces_by_size(faces: list[list[int]], select: np.ndarray | None = None,
                  corners: FaceCorners | None = None) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """The faces (those `select` marks) grouped by their number of corners k, the sizes in the
    order they first come: [(k, the faces in order, their corners (faces, k))]; `corners`: all
    the faces' face_corners where the caller has them."""
    chosen = np.arange(len(faces)) if select is None else np.flatnonzero(select)
    if corners is None:  # only the chosen faces' corners (a sink trial asks for its few changed faces of 60k)
        fc = face_corners(faces if select is None else [faces[f] for f in chosen.tolist()])
        lengths, corners, starts = fc.size, fc.vertex, fc.first
    elif select is None:
        lengths, corners, starts = corners.size, corners.vertex, corners.first
    else:
        lengths, corners = corners.size[chosen], corners.vertex[np.asarray(select, dtype=bool)[corners.face]]
        starts = np.cumsum(lengths) - lengths
    sizes, first = np.unique(lengths, return_index=True)
    groups = []
    for k in sizes[np.argsort(first, kind="stable")].tolist():
        mine = lengths == k
        groups.append((k, chosen[mine], corners[starts[mine][:, None] + np.arange(k)]))
    return groups


def face_pairs(faces: list[list[int]], corners: FaceCorners | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(pairs (p, 2), face of each pair): every pair of corners of every face (faces in order,
    each face's pairs in np.triu_indices order); corners: the faces' face_corners, where the
    caller has them."""
    out, owner = [], []
    for k, fs, F in faces_by_size(faces, corners=corners):
        a, b = np.triu_indices(k, 1)
        out.append(np.stack([F[:, a], F[:, b]], axis=2).reshape(-1, 2))
        owner.append(np.repeat(fs, len(a)))
    if not out:
        return np.zeros((0, 2), dtype=np.int64), np.zeros(0, dtype=np.int64)
    pairs, owner_all = np.concatenate(out), np.concatenate(owner)
    order = np.argsort(owner_all, kind="stable")
    return pairs[order], owner_all[order]


def face_normals(faces: list[list[int]], X: np.ndarray, corners: FaceCorners | None = None) -> np.ndarray:
    """Unit Newell normals of the faces at positions X (front side: counter-clockwise); corners:
    their face_corners, where the caller has them."""
    n = np.zeros((len(faces), 3))
    for _, fs, F in faces_by_size(faces, corners=corners):
        P = X[F]
        n[fs] = np.cross(P, np.roll(P, -1, axis=1)).sum(axis=1)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(length > 0, length, 1.0)


def signed_fold_angles(edges: np.ndarray, faces: list[list[int]], X: np.ndarray,
                       corners: FaceCorners | None = None) -> np.ndarray:
    """Signed dihedral angle (degrees, valley +, mountain -) of every edge at positions X; 0 for
    an edge with fewer than two faces. For edge u->v with face f1 on its left on the sheet (u->v
    in f1's counter-clockwise order) and f2 on its right: atan2(-(n1 x n2).e, n1.n2). corners:
    the faces' face_corners, where the caller has them."""
    fc = face_corners(faces) if corners is None else corners
    n = face_normals(faces, X, fc)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    N = int(max(len(X), int(e.max()) + 1 if len(e) else 0))
    left_of = SideFaces.of(fc, N).left_of
    f1, f2 = left_of(e[:, 0], e[:, 1]), left_of(e[:, 1], e[:, 0])
    both = (f1 >= 0) & (f2 >= 0)
    out = np.zeros(len(e))
    if both.any():
        n1, n2 = n[f1[both]], n[f2[both]]
        d = X[e[both, 1]] - X[e[both, 0]]
        d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-300)
        s = -np.einsum("ij,ij->i", np.cross(n1, n2), d)
        c = np.einsum("ij,ij->i", n1, n2)
        out[both] = np.degrees(np.arctan2(s, c))
    return out


PARALLEL_PAIRS = 2_000_000  # winding_numbers splits more point-triangle pairs than this between the cores


def winding_numbers(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Generalised winding number of closed triangle soup `tris` (t, 3, 3) at `points` (n, 3)
    (Van Oosterom-Strackee solid angles / 4 pi); many points are split between the cores (the
    compiled loop releases the GIL)."""
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    tris = np.ascontiguousarray(tris, dtype=np.float64).reshape(-1, 3, 3)
    workers = min(os.cpu_count() or 1, 4)
    if workers == 1 or len(points) * len(tris) < PARALLEL_PAIRS:
        return _winding_numbers(points, tris)
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(workers) as pool:
        parts = pool.map(lambda chunk: _winding_numbers(chunk, tris), np.array_split(points, workers))
        return np.concatenate(list(parts))


@njit(cache=True, nogil=True)
def _winding_numbers(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """winding_numbers, compiled: a point against every triangle in one loop (10 x numpy's blocks
    of temporaries: the double torus's 30k tuck points against its 400 triangles in 0.4 s)."""
    out = np.empty(len(points))
    for i in range(len(points)):
        px, py, pz = points[i, 0], points[i, 1], points[i, 2]
        total = 0.0
        for t in range(len(tris)):
            ax, ay, az = tris[t, 0, 0] - px, tris[t, 0, 1] - py, tris[t, 0, 2] - pz
            bx, by, bz = tris[t, 1, 0] - px, tris[t, 1, 1] - py, tris[t, 1, 2] - pz
            cx, cy, cz = tris[t, 2, 0] - px, tris[t, 2, 1] - py, tris[t, 2, 2] - pz
            la = np.sqrt(ax * ax + ay * ay + az * az)
            lb = np.sqrt(bx * bx + by * by + bz * bz)
            lc = np.sqrt(cx * cx + cy * cy + cz * cz)
            det = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
            den = (la * lb * lc + (ax * bx + ay * by + az * bz) * lc + (bx * cx + by * cy + bz * cz) * la
                   + (cx * ax + cy * ay + cz * az) * lb)
            total += np.arctan2(det, den)
        out[i] = total / (2.0 * np.pi)
    return out


@dataclass
class KnownWindings:
    """winding_numbers at points against one triangle soup, each position's number kept by its
    coordinates: a caller that moves a few points between calls pays for those only (fold_exact's
    rounds of holding points that reach through a closed solid: 2 s a round on the double torus)."""

    tris: np.ndarray
    seen: dict[bytes, float] = field(default_factory=dict)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        keys = [row.tobytes() for row in np.ascontiguousarray(points, dtype=np.float64)]
        new = {key: k for k, key in enumerate(keys) if key not in self.seen}  # one row per new position
        if new:
            self.seen.update(zip(new, winding_numbers(points[list(new.values())], self.tris).tolist()))
        return np.array([self.seen[key] for key in keys], dtype=np.float64)


@njit(cache=True, nogil=True)
def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The distance from point p to the segment a-b."""
    d0, d1, d2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    dd = max(d0 * d0 + d1 * d1 + d2 * d2, 1e-300)
    t = min(max(((p[0] - a[0]) * d0 + (p[1] - a[1]) * d1 + (p[2] - a[2]) * d2) / dd, 0.0), 1.0)
    e0, e1, e2 = a[0] + t * d0 - p[0], a[1] + t * d1 - p[1], a[2] + t * d2 - p[2]
    return np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)


@njit(cache=True, nogil=True)
def _triangle_distance(p: np.ndarray, t: np.ndarray) -> float:
    """The distance from point p to triangle t (3, 3): to its plane where p projects inside it,
    else to its nearest side."""
    u0, u1, u2 = t[1, 0] - t[0, 0], t[1, 1] - t[0, 1], t[1, 2] - t[0, 2]
    v0, v1, v2 = t[2, 0] - t[0, 0], t[2, 1] - t[0, 1], t[2, 2] - t[0, 2]
    n0, n1, n2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
    size = max(np.sqrt(n0 * n0 + n1 * n1 + n2 * n2), 1e-300)
    n0, n1, n2 = n0 / size, n1 / size, n2 / size
    h = (p[0] - t[0, 0]) * n0 + (p[1] - t[0, 1]) * n1 + (p[2] - t[0, 2]) * n2
    q0, q1, q2 = p[0] - h * n0, p[1] - h * n1, p[2] - h * n2
    inside = True
    for i in range(3):
        j = (i + 1) % 3
        e0, e1, e2 = t[j, 0] - t[i, 0], t[j, 1] - t[i, 1], t[j, 2] - t[i, 2]
        w0, w1, w2 = q0 - t[i, 0], q1 - t[i, 1], q2 - t[i, 2]
        if (e1 * w2 - e2 * w1) * n0 + (e2 * w0 - e0 * w2) * n1 + (e0 * w1 - e1 * w0) * n2 < 0:
            inside = False
    edge = min(_segment_distance(p, t[0], t[1]), _segment_distance(p, t[1], t[2]), _segment_distance(p, t[2], t[0]))
    return min(abs(h), edge) if inside else edge


@njit(cache=True, nogil=True)
def paired_triangle_distance(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """(n,) distance from each point points[k] to the triangle tris[k] (its interior or sides)."""
    out = np.empty(len(points))
    for k in range(len(points)):
        out[k] = _triangle_distance(points[k], tris[k])
    return out


@njit(cache=True, nogil=True)
def point_triangle_distance(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """(n,) distance from each point to the nearest triangle (interior or sides)."""
    out = np.full(len(points), np.inf)
    for k in range(len(points)):
        for m in range(len(tris)):
            out[k] = min(out[k], _triangle_distance(points[k], tris[m]))
    return out


def crossing_pairs(A: np.ndarray, B: np.ndarray, tol: float, ia: np.ndarray | None = None,
                   ib: np.ndarray | None = None) -> np.ndarray:
    """Indices k where triangle A[ia[k]] properly crosses B[ib[k]] (see the module docstring; A,
    B: (n, 3, 3); without ia and ib, A[k] against B[k])."""
    if ia is None or ib is None:
        ia = ib = np.arange(min(len(A), len(B)))
    A, B = np.ascontiguousarray(A, dtype=np.float64), np.ascontiguousarray(B, dtype=np.float64)
    return np.flatnonzero(_crossing(A, B, np.asarray(ia, dtype=np.int64), np.asarray(ib, dtype=np.int64), tol))


@njit(cache=True, nogil=True)
def _plane(t: np.ndarray, n: np.ndarray) -> float:
    """A triangle's unit normal (right-handed about its corners) into n; returns n . corner 0."""
    u0, u1, u2 = t[1, 0] - t[0, 0], t[1, 1] - t[0, 1], t[1, 2] - t[0, 2]
    v0, v1, v2 = t[2, 0] - t[0, 0], t[2, 1] - t[0, 1], t[2, 2] - t[0, 2]
    n[0], n[1], n[2] = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
    size = max(np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1e-300)
    n[0], n[1], n[2] = n[0] / size, n[1] / size, n[2] / size
    return n[0] * t[0, 0] + n[1] * t[0, 1] + n[2] * t[0, 2]


@njit(cache=True, nogil=True)
def _overlap(ta: np.ndarray, da: np.ndarray, tb: np.ndarray, db: np.ndarray, line: np.ndarray,
             tol: float) -> float:
    """How far the intervals along `line` where each triangle meets the other's plane overlap
    (d: its corners' heights over the other's plane; an interval: its corners on the plane and
    its sides' crossings of it)."""
    bounds = np.empty(4)
    for which in range(2):
        t, d = (ta, da) if which == 0 else (tb, db)
        lo, hi = np.inf, -np.inf
        for i in range(3):
            j = (i + 1) % 3
            di = 0.0 if abs(d[i]) <= tol else d[i]
            dj = 0.0 if abs(d[j]) <= tol else d[j]
            if di == 0.0:
                x = t[i, 0] * line[0] + t[i, 1] * line[1] + t[i, 2] * line[2]
                lo, hi = min(lo, x), max(hi, x)
            if di * dj < 0.0:
                w = di / (di - dj)
                x = ((t[i, 0] + w * (t[j, 0] - t[i, 0])) * line[0] + (t[i, 1] + w * (t[j, 1] - t[i, 1])) * line[1]
                     + (t[i, 2] + w * (t[j, 2] - t[i, 2])) * line[2])
                lo, hi = min(lo, x), max(hi, x)
        bounds[2 * which], bounds[2 * which + 1] = lo, hi
    return min(bounds[1], bounds[3]) - max(bounds[0], bounds[2])


@njit(cache=True, nogil=True)
def _crossing(A: np.ndarray, B: np.ndarray, ia: np.ndarray, ib: np.ndarray, tol: float) -> np.ndarray:
    """crossing_pairs' test for every pair, compiled (the bunny's 325k pairs near each other took
    0.45 s in numpy's whole-array steps). Each triangle's corners against the other's plane: a
    pair that straddles both planes crosses where the intervals on the planes' common line
    overlap by more than tol (most pairs that meet touch along a side, and stop at that test)."""
    out = np.zeros(len(ia), dtype=np.bool_)
    na, nb, line, da, db = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for k in range(len(ia)):
        ta, tb = A[ia[k]], B[ib[k]]
        ca, cb = _plane(ta, na), _plane(tb, nb)
        for v in range(3):
            da[v] = ta[v, 0] * nb[0] + ta[v, 1] * nb[1] + ta[v, 2] * nb[2] - cb
            db[v] = tb[v, 0] * na[0] + tb[v, 1] * na[1] + tb[v, 2] * na[2] - ca
        if not (max(da[0], da[1], da[2]) > tol and min(da[0], da[1], da[2]) < -tol
                and max(db[0], db[1], db[2]) > tol and min(db[0], db[1], db[2]) < -tol):
            continue
        line[0], line[1], line[2] = (na[1] * nb[2] - na[2] * nb[1], na[2] * nb[0] - na[0] * nb[2],
                                     na[0] * nb[1] - na[1] * nb[0])
        size = max(np.sqrt(line[0] * line[0] + line[1] * line[1] + line[2] * line[2]), 1e-300)
        line[0], line[1], line[2] = line[0] / size, line[1] / size, line[2] / size
        out[k] = _overlap(ta, da, tb, db, line, tol) > tol
    return out


def fan_triangles(faces: list[list[int]], select: np.ndarray,
                  corners: FaceCorners | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(triangles (t, 3) of vertex indices, face of each) for the selected convex faces: each
    face's fan from its first corner, the faces in order; corners: all the faces' face_corners,
    where the caller has them."""
    tris, owner, turn = [], [], []
    for k, fs, F in faces_by_size(faces, select, corners):
        if k < 3:
            continue
        j = np.arange(1, k - 1)
        tris.append(np.stack([np.repeat(F[:, :1], k - 2, axis=1), F[:, j], F[:, j + 1]], axis=2).reshape(-1, 3))
        owner.append(np.repeat(fs, k - 2))
        turn.append(np.tile(j, len(fs)))
    if not tris:
        return np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64)
    tris_all, owner_all = np.concatenate(tris), np.concatenate(owner)
    order = np.lexsort((np.concatenate(turn), owner_all))
    return tris_all[order], owner_all[order]


def mesh_triangles(mesh: PolyMesh, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(scaled fan triangles (t, 3, 3), file face of each) of the mesh."""
    V = mesh.vertices * scale
    tris, owner = [], []
    for f, face in enumerate(mesh.faces):
        for k in range(1, len(face) - 1):
            tris.append((face[0], face[k], face[k + 1]))
            owner.append(mesh.file_face(f))
    return V[np.array(tris, dtype=np.int64).reshape(-1, 3)], np.array(owner, dtype=np.int64)


def is_closed(mesh: PolyMesh) -> bool:
    count: dict[tuple[int, int], int] = {}
    for face in mesh.faces:
        for a, b in zip(face, face[1:] + face[:1]):
            key = (min(a, b), max(a, b))
            count[key] = count.get(key, 0) + 1
    return all(c == 2 for c in count.values())


# --------------------------------------------------------------------------- the checks
def _where_face(cp: CreasePattern, f: int) -> str:
    kind = cp.face_kind[f] if cp.face_kind else "face"
    el = cp.face_element[f] if cp.face_element else -1
    return f"face {f} ({kind}, {element_name(kind, el)})"


def isometry_errors(vertices: np.ndarray, faces: list[list[int]], X: np.ndarray,
                    among: np.ndarray | None = None,
                    corners: FaceCorners | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(the relative length error folded of every pair of corners of every face, of the faces
    `among` (indices) where given; the face of each pair). vertices: the sheet's points.
    corners: all the faces' face_corners (without among), where the caller has them."""
    if among is None:
        pairs, owner = face_pairs(faces, corners)
    else:
        among = np.asarray(among, dtype=np.int64)
        pairs, local = face_pairs([faces[f] for f in among.tolist()])
        owner = among[local]
    d2 = np.linalg.norm(vertices[pairs[:, 0]] - vertices[pairs[:, 1]], axis=1)
    d3 = np.linalg.norm(X[pairs[:, 0]] - X[pairs[:, 1]], axis=1)
    return np.abs(d3 - d2) / np.maximum(d2, 1e-300), owner


def check_isometry(cp: CreasePattern, X: np.ndarray, rel_tol: float = REL_TOL,
                   among: np.ndarray | None = None) -> FoldedCheck:
    """Every pair of corners of every face (of the faces `among`, indices, where given) as long
    folded as on the sheet, within rel_tol relative."""
    err, owner = isometry_errors(cp.vertices, cp.faces, X, among)
    k = int(np.argmax(err)) if len(err) else 0
    bad = err > rel_tol
    worst = float(err[k]) if len(err) else 0.0
    return FoldedCheck("isometry", not bad.any(), worst, _where_face(cp, int(owner[k])) if len(err) else "",
                       int(len(np.unique(owner[bad]))))


def check_surface(cp: CreasePattern, X: np.ndarray, mesh: PolyMesh, tol: float) -> FoldedCheck:
    tris, owner = mesh_triangles(mesh, float(cp.mesh_scale))
    surface = np.flatnonzero(np.asarray(cp.face_kind, dtype=object) == "surface")
    elements = np.array(cp.face_element, dtype=object)[surface].astype(np.int64)
    # every surface face's triangles (those of its mesh face): owner is in order of the file's faces
    order = np.argsort(owner, kind="stable")
    first = np.searchsorted(owner[order], elements)
    count = np.searchsorted(owner[order], elements, side="right") - first
    if (count == 0).any():
        f = int(surface[np.flatnonzero(count == 0)[0]])
        return FoldedCheck("surface", False, None, f"{_where_face(cp, f)}: no such mesh face", 1)
    fc = face_corners([cp.faces[f] for f in surface.tolist()])
    # (corner, triangle of its face's mesh face) for every corner of every surface face
    per_corner = count[fc.face]
    corner = np.repeat(np.arange(len(fc.vertex)), per_corner)
    tri = order[np.repeat(first[fc.face] - (np.cumsum(per_corner) - per_corner), per_corner) + np.arange(len(corner))]
    dist = np.full(len(fc.vertex), np.inf)
    np.minimum.at(dist, corner, paired_triangle_distance(np.ascontiguousarray(X[fc.vertex[corner]], dtype=np.float64),
                                                         np.ascontiguousarray(tris[tri], dtype=np.float64)))
    face_dist = np.zeros(len(surface))
    np.maximum.at(face_dist, fc.face, dist)
    if not len(surface):
        return FoldedCheck("surface", True, 0.0, "", 0)
    k = int(np.argmax(face_dist))
    worst = float(face_dist[k])
    return FoldedCheck("surface", bool((face_dist <= tol).all()), worst,
                       _where_face(cp, int(surface[k])) if worst > 0 else "", int((face_dist > tol).sum()))


def extent(X: np.ndarray) -> float:
    """The folded form's largest extent along an axis (1 where it has none): the checks'
    distances are fractions of it."""
    return float(np.ptp(X, axis=0).max()) or 1.0


def surface_corners(cp: CreasePattern) -> np.ndarray:
    """True for the vertices that are a corner of a surface face."""
    on_surface = np.zeros(len(cp.vertices), dtype=bool)
    surface = compress(cp.faces, map("surface".__eq__, cp.face_kind))
    on_surface[np.fromiter(chain.from_iterable(surface), dtype=np.int64)] = True
    return on_surface


def tuck_vertices(cp: CreasePattern) -> np.ndarray:
    """The vertices that are no corner of a surface face."""
    return np.flatnonzero(~surface_corners(cp))


def outside_points(points: np.ndarray, tris: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """(winding numbers, mask): the points outside the closed triangle soup `tris`, farther than
    tol from it (check_inside's test)."""
    w = winding_numbers(points, tris)
    out = w < 0.5 - 1e-9
    if out.any():
        still = point_triangle_distance(points[out], tris) > tol
        out[np.flatnonzero(out)[~still]] = False
    return w, out


def check_inside(cp: CreasePattern, X: np.ndarray, mesh: PolyMesh, tol: float) -> FoldedCheck:
    if not is_closed(mesh):
        return FoldedCheck("inside", True, skipped="the mesh has a boundary")
    tris, _ = mesh_triangles(mesh, float(cp.mesh_scale))
    tv = tuck_vertices(cp)
    if len(tv) == 0:
        return FoldedCheck("inside", True, 0.0)
    w, out = outside_points(X[tv], tris, tol)
    k = int(np.argmin(w))
    return FoldedCheck("inside", not out.any(), float(w[k]), f"vertex {int(tv[k])} (winding number)", int(out.sum()))


def crossing_faces(cp: CreasePattern, X: np.ndarray, tol: float, among: np.ndarray | None = None) -> np.ndarray:
    """The tuck faces (every face not of kind "surface"; with `among`, a boolean mask over the
    faces, only those of them) that properly cross a surface face, in order."""
    surf = np.asarray(cp.face_kind, dtype=object) == "surface"  # (an object array: 3 x faster to make)
    ts, _ = fan_triangles(cp.faces, surf)
    return faces_crossing(cp.faces, X, ~surf if among is None else ~surf & among, X[ts], tol)


def faces_crossing(faces: list[list[int]], X: np.ndarray, select: np.ndarray, tris: np.ndarray,
                   tol: float, corners: FaceCorners | None = None) -> np.ndarray:
    """The faces `select` marks (a boolean mask) that properly cross one of the triangles
    `tris` ((t, 3, 3), folded), in order; corners: all the faces' face_corners, where the
    caller has them."""
    tt, tt_face = fan_triangles(faces, select, corners)
    return np.unique(tt_face[crossing_triangles(X[tt], tris, tol)[0]])


def crossing_triangles(A: np.ndarray, B: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """(ia, ib): every pair of triangles A[ia[k]], B[ib[k]] (arrays (n, 3, 3)) that properly cross,
    the pairs whose bounding boxes overlap tested by crossing_pairs."""
    ia, ib = overlapping_boxes(A.min(axis=1), A.max(axis=1), B.min(axis=1), B.max(axis=1), tol)
    k = crossing_pairs(A, B, tol, ia, ib)
    return ia[k], ib[k]


def overlapping_boxes(lo_a: np.ndarray, hi_a: np.ndarray, lo_b: np.ndarray, hi_b: np.ndarray,
                      tol: float) -> tuple[np.ndarray, np.ndarray]:
    """(ia, ib): every pair of boxes a of (lo_a, hi_a) and b of (lo_b, hi_b) ((n, 3) corners)
    that overlap or lie within tol, in order of a. A sweep along x: with the boxes b in order of
    their low x (and their corners copied in that order, read one after another), each a looks
    only at those that start within its x range (less the widest b). (The sweep compiled: the
    bunny's 80k tuck triangles against its 374 surface triangles in milliseconds, where numpy's
    all-pairs comparison took half a second. The sort is numpy's: the same stable order, and
    numba's took 1.4 s to compile.)"""
    order = np.argsort(lo_b[:, 0], kind="stable")
    widest = float((hi_b[:, 0] - lo_b[:, 0]).max()) if len(lo_b) else 0.0
    return _sweep(np.ascontiguousarray(lo_a, dtype=np.float64), np.ascontiguousarray(hi_a, dtype=np.float64),
                  np.ascontiguousarray(lo_b[order], dtype=np.float64),
                  np.ascontiguousarray(hi_b[order], dtype=np.float64), order, widest, float(tol))


@njit(cache=True, nogil=True)
def _sweep(lo_a: np.ndarray, hi_a: np.ndarray, lo: np.ndarray, hi: np.ndarray, order: np.ndarray,
           widest: float, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """overlapping_boxes' sweep, the boxes b (lo, hi) in `order` of their low x."""
    start_x = lo[:, 0]
    ia, ib = np.empty(1024, dtype=np.int64), np.empty(1024, dtype=np.int64)
    row = np.empty(len(lo), dtype=np.int64)  # the boxes b that meet box a
    k = 0
    for a in range(len(lo_a)):
        n = 0
        x0, y0, z0 = lo_a[a, 0], lo_a[a, 1], lo_a[a, 2]
        x1, y1, z1 = hi_a[a, 0] + tol, hi_a[a, 1] + tol, hi_a[a, 2] + tol
        for q in range(np.searchsorted(start_x, x0 - tol - widest), len(order)):
            if start_x[q] > x1:
                break
            if (x0 <= hi[q, 0] + tol and y0 <= hi[q, 1] + tol and lo[q, 1] <= y1
                    and z0 <= hi[q, 2] + tol and lo[q, 2] <= z1):
                row[n] = order[q]
                n += 1
        if k + n > len(ia):  # full: at least twice the room
            room = max(2 * len(ia), k + n) - len(ia)
            ia = np.concatenate((ia, np.empty(room, dtype=np.int64)))
            ib = np.concatenate((ib, np.empty(room, dtype=np.int64)))
        for q in range(n):  # by element: a slice assignment's shape check compiles for seconds
            ia[k + q], ib[k + q] = a, row[q]
        k += n
    return ia[:k], ib[:k]


def check_crossing(cp: CreasePattern, X: np.ndarray, tol: float) -> FoldedCheck:
    bad = crossing_faces(cp, X, tol)
    where = _where_face(cp, int(bad[0])) if len(bad) else ""
    return FoldedCheck("crossing", len(bad) == 0, None, where, int(len(bad)))


def check_angles(cp: CreasePattern, X: np.ndarray, angle_tol: float = ANGLE_TOL_DEG,
                 folded: np.ndarray | None = None, assign: np.ndarray | None = None) -> FoldedCheck:
    """The file's fold angles and assignments against the signed dihedral angles of X (folded:
    signed_fold_angles(cp.edges, cp.faces, X), and assign: np.array(cp.assignment), where the
    caller has them)."""
    angle = signed_fold_angles(cp.edges, cp.faces, X) if folded is None else folded
    assign = np.array(cp.assignment) if assign is None else assign
    given = np.asarray(cp.fold_angle, dtype=np.float64)
    flat = np.abs(np.abs(angle) - 180.0) <= angle_tol
    wrong = np.zeros(len(angle), dtype=bool)
    wrong |= (assign == "M") & ~(flat | (angle < -angle_tol))
    wrong |= (assign == "V") & ~(flat | (angle > angle_tol))
    wrong |= (assign == "F") & (np.abs(angle) > angle_tol)
    creases = np.isin(assign, ["M", "V", "F"])
    diff = np.abs((angle - given + 180.0) % 360.0 - 180.0)
    diff = np.where(flat & (np.abs(np.abs(given) - 180.0) <= angle_tol), 0.0, diff)
    wrong |= creases & (diff > angle_tol)
    k = int(np.argmax(np.where(creases, diff, 0.0))) if len(diff) else 0
    bad = np.flatnonzero(wrong)
    e = int(bad[0]) if len(bad) else k
    where = (f"edge {e} ({assign[e]}, file {given[e]:.4g} deg, folded {angle[e]:.4g} deg)" if len(angle) else "")
    return FoldedCheck("angles", len(bad) == 0, float(diff[k]) if len(diff) else 0.0, where, int(len(bad)))


def _count_at(edges: np.ndarray, mask: np.ndarray, n: int) -> np.ndarray:
    """For each of n vertices, how many of the edges selected by mask end there."""
    return np.bincount(np.asarray(edges, dtype=np.int64)[mask].ravel(), minlength=n)


def fully_flat_vertices(edges: np.ndarray, assign: np.ndarray, flat: np.ndarray, n: int) -> np.ndarray:
    """True for the vertices off the outline (no B edge) with at least one folded crease (M, V)
    whose folded creases all fold flat (flat: per edge)."""
    folded = np.isin(assign, ["M", "V"])
    return ((_count_at(edges, folded, n) > 0) & (_count_at(edges, folded & ~flat, n) == 0)
            & (_count_at(edges, assign == "B", n) == 0))


def check_maekawa(cp: CreasePattern, angle_tol: float = ANGLE_TOL_DEG) -> FoldedCheck:
    """Maekawa's theorem at every vertex off the outline whose folded creases (M, V) all fold
    flat (the file's fold angle +-180): the mountains and valleys there differ by exactly two,
    as at every vertex of a flat fold."""
    assign = np.array(cp.assignment)
    flat = np.abs(np.abs(np.asarray(cp.fold_angle, dtype=np.float64)) - 180.0) <= angle_tol
    n = len(cp.vertices)
    excess = np.abs(_count_at(cp.edges, assign == "M", n) - _count_at(cp.edges, assign == "V", n))
    bad = np.flatnonzero(fully_flat_vertices(cp.edges, assign, flat, n) & (excess != 2))
    where = f"vertex {int(bad[0])} ({int(excess[bad[0]])} more of one kind than the other)" if len(bad) else ""
    return FoldedCheck("maekawa", len(bad) == 0, None, where, int(len(bad)))


def verify_folded(cp: CreasePattern, mesh: PolyMesh, rel_tol: float = REL_TOL) -> FoldedResult:
    """All folded-form checks of a crease pattern against its input mesh."""
    if cp.folded is None or cp.mesh_scale is None or cp.face_kind is None or cp.face_element is None:
        return FoldedResult([FoldedCheck("folded form", False, where="the file has no foldedForm frame, "
                                         "meshScale or face kinds/elements", violations=1)])
    mesh = cp.designed_mesh(mesh)
    X = np.asarray(cp.folded, dtype=np.float64)
    tol = rel_tol * extent(X)
    return FoldedResult([check_isometry(cp, X, rel_tol), check_surface(cp, X, mesh, tol),
                         check_inside(cp, X, mesh, tol), check_crossing(cp, X, tol), check_angles(cp, X)])


def verify_folded_file(path: str | os.PathLike[str], mesh: PolyMesh) -> FoldedResult:
    """The checks from a written .fold file."""
    from .fold import read_fold

    return verify_folded(read_fold(path), mesh)

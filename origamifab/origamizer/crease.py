"""The crease stage: Layout -> CreasePattern (DESIGN.md, Stages; paper Sections 3, 4.2).

From the solved molecule mesh it builds one planar graph on the sheet:
- surface polygons are faces, never subdivided, at their exact placed coordinates;
- each edge-tucking molecule (ETM) has a valley (+180) on its axis and mountains on the polygon
  edges A0B0, A1B1; it is split into faces by its axis and by any vertex-tucking creases that
  reach into it; its ends, where no crease lies, are flat (F) edges so that every face belongs to
  one molecule. Where the Voronoi vertex of an end's Delaunay triangle lies beyond that end
  (phi > 90 deg), the axis valley starts at that vertex (voronoi.py). An ETM of zero width at both
  ends joins its two polygons directly: their shared edge folds by the mesh's own bend (F when
  flat, V where concave, M where convex);
- each vertex-tucking molecule (VTM) gets its Voronoi folding (voronoi.py);
- a digon is a segment: a mountain where it splits an edge, on the outline (B) for a boundary digon;
- the sheet outline is the cycle of B edges.
Coincident points are merged with a tolerance relative to the layout's size, edges are split where
another vertex lies on them, and crossings are allowed only where a vertex-tucking crease leaves
its molecule across a flat edge (the circumcentre inside the adjacent ETM); any other crossing, a
gap, or a crease through a surface polygon is a DesignError naming where.

Fold angles: valleys +180. The mountain on a surface polygon's edge is the angle that hangs the
ETM behind the surface as a flat fin in the plane bisecting the mesh's dihedral angle there (-90 on
a flat or boundary edge, -135 on a cube's edge); the Voronoi mountains and split digons are -180
until the tuck proxy (issue 4) gives them. The folded form puts every polygon corner exactly on
s * its mesh vertex, every ETM vertex on that fin (isometric within the ETM, but for the part a
Voronoi vertex beyond its end gives to the VTM), and every other VTM vertex on the inward vertex
normal at its distance from the molecule's corners (approximate until issue 4).

Scale: the pattern is turned so that the smallest square containing the sheet is axis-aligned and
scaled so that square has side sheet_mm - 2 margin_mm (default 300 mm and 5 mm: a 300 mm square
sheet, which a 12-inch (305 mm) cutting mat takes); sheet_mm=None keeps the mesh's units as mm.
origamifab:meshScale = s, the folded form being s * the input coordinates.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from .. import __version__
from ..errors import DesignError, UserError
from ..pattern.crease_pattern import CreasePattern
from .layout import EdgeMolecule, Layout
from .voronoi import distinct_corners, voronoi_fold

DEFAULT_SHEET_MM = 300.0
DEFAULT_MARGIN_MM = 5.0
MERGE_REL = 1e-10  # points closer than this times the layout's size are one point (at 1e-8, until the
# twenty-fifth session, a flattened box split 2 x 2, whose smallest vertex molecules have a radius of
# 4e-3 of its layout, had a Voronoi vertex moved onto a side's midpoint by 2e-6 of that radius: the
# folded form split the difference of its mountains' lengths and stayed stretched by 1.000001e-6)
SNAP_REL = 1e-6  # Voronoi vertices this close (relative) to each other or to a side's midpoint merge

# segment kinds: their assignment and the priority when two coincide
_ASSIGN = {"outline": "B", "surface": "M", "digon": "M", "valley": "V", "mountain": "M", "border": "F"}
_PRIORITY = {"outline": 4, "surface": 3, "digon": 3, "valley": 2, "mountain": 2, "border": 1}


@dataclass
class _Segment:
    a: int
    b: int
    kind: str
    angle: float
    where: str


class _Points:
    """Points merged within a tolerance (a grid hash); exact points keep their coordinates."""

    def __init__(self, tol: float) -> None:
        self.tol = tol
        self.cell = 4.0 * tol
        self.coords: list[tuple[float, float]] = []
        self.exact: list[bool] = []
        self.grid: dict[tuple[int, int], list[int]] = defaultdict(list)
        self.index: dict[tuple[float, float], int] = {}  # exact coordinates seen -> point

    def find(self, x: float, y: float) -> int:
        """The point within the tolerance of (x, y), or -1."""
        cx, cy = math.floor(x / self.cell), math.floor(y / self.cell)
        best, best_d = -1, self.tol
        coords = self.coords
        for gx in (cx - 1, cx, cx + 1):
            for gy in (cy - 1, cy, cy + 1):
                for i in self.grid.get((gx, gy), ()):
                    q = coords[i]
                    d = math.hypot(q[0] - x, q[1] - y)
                    if d <= best_d:
                        best, best_d = i, d
        return best

    def add(self, p, exact: bool = False) -> int:
        x, y = float(p[0]), float(p[1])
        same = self.index.get((x, y))
        if same is not None and (self.exact[same] or not exact):
            return same
        best = self.find(x, y)
        coords = self.coords
        cx, cy = math.floor(x / self.cell), math.floor(y / self.cell)
        if best >= 0:
            if exact and not self.exact[best]:
                coords[best] = (x, y)
                self.exact[best] = True
            self.index[(x, y)] = best
            return best
        coords.append((x, y))
        self.index[(x, y)] = len(coords) - 1
        self.exact.append(exact)
        self.grid[(cx, cy)].append(len(coords) - 1)
        return len(coords) - 1

    def array(self) -> np.ndarray:
        return np.array(self.coords, dtype=np.float64).reshape(-1, 2)


def smallest_square(points: np.ndarray) -> tuple[float, float]:
    """(side, angle): the smallest square containing the points, turned by `angle` radians (the
    points rotated by -angle fit the axis-aligned square). Used for scaling and for the efficiency
    of Section 9.2.3 (mesh area / side^2)."""
    from scipy.optimize import minimize_scalar
    from scipy.spatial import ConvexHull

    pts = np.asarray(points, dtype=np.float64)
    hull = pts[ConvexHull(pts).vertices] if len(pts) >= 3 else pts

    def side(phi: float) -> float:
        c, s = math.cos(phi), math.sin(phi)
        x = hull[:, 0] * c + hull[:, 1] * s
        y = -hull[:, 0] * s + hull[:, 1] * c
        return max(np.ptp(x), np.ptp(y))

    edges = np.diff(np.vstack([hull, hull[:1]]), axis=0)
    candidates = list(np.mod(np.arctan2(edges[:, 1], edges[:, 0]), math.pi / 2))
    candidates += list(np.linspace(0, math.pi / 2, 181)[:-1])
    best = min(candidates, key=side)
    step = math.pi / 360
    res = minimize_scalar(side, bounds=(best - step, best + step), method="bounded",
                          options={"xatol": 1e-12})
    phi = float(res.x) if res.fun < side(best) else float(best)
    return side(phi), phi


class _Fins:
    """The flat-fin model of a folded ETM: both halves pressed together in the plane through the
    mesh edge that bisects the dihedral angle (behind a single face at a boundary edge)."""

    def __init__(self, layout: Layout) -> None:
        mesh = layout.disk.mesh
        self.mesh = mesh
        self.origin = np.asarray(layout.disk.vertex_origin)
        self.normals = np.zeros((mesh.n_faces, 3))
        self.centroids = np.zeros((mesh.n_faces, 3))
        by_size: dict[int, list[int]] = defaultdict(list)
        for fi, face in enumerate(mesh.faces):
            by_size[len(face)].append(fi)
        for k, fis in by_size.items():  # Newell's normal, a batch of faces of k corners at a time
            pts = mesh.vertices[np.array([mesh.faces[fi] for fi in fis])]
            self.normals[fis] = np.cross(pts, np.roll(pts, -1, axis=1)).sum(axis=1)
            self.centroids[fis] = pts.mean(axis=1)
        norms = np.linalg.norm(self.normals, axis=1, keepdims=True)
        self.units = self.normals / np.where(norms > 0, norms, 1.0)
        self.edge_faces: dict[tuple[int, int], list[int]] = defaultdict(list)
        for fi, face in enumerate(mesh.faces):
            for a, b in zip(face, face[1:] + face[:1]):
                self.edge_faces[(min(a, b), max(a, b))].append(fi)
        vn = np.zeros((mesh.n_vertices, 3))
        for fi, face in enumerate(mesh.faces):
            vn[list(face)] += self.normals[fi]
        lengths = np.linalg.norm(vn, axis=1, keepdims=True)
        self.vertex_inward = -vn / np.where(lengths > 0, lengths, 1.0)

    def frame(self, layout: Layout, etm: EdgeMolecule) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[int]]:
        """(A, T, d, faces): mesh point A of vertex i, unit T along AB, unit inward fin direction d,
        the mesh faces on the edge."""
        a, b = int(self.origin[etm.i]), int(self.origin[etm.j])
        A = self.mesh.vertices[a]
        T = self.mesh.vertices[b] - A
        T = T / math.sqrt(float(T @ T))
        faces = self.edge_faces.get((min(a, b), max(a, b)), [])
        if not faces:  # a diagonal of a triangulated face: the faces of its two polygons
            faces = [layout.polygons[p].element for p in etm.polygons if layout.polygons[p].kind == "surface"]
        total = self.units[faces[:2]].sum(axis=0) if faces else np.zeros(3)
        if float(total @ total) < 1e-18 and faces:
            total = self.units[faces[0]]
        d = -(total - (total @ T) * T)
        length = math.sqrt(float(d @ d))
        return A, T, (d / length if length > 0 else d), faces

    def hinge_angle(self, faces: list[int], A: np.ndarray) -> float:
        """Fold angle (degrees) between two faces joined directly (an ETM of zero width): the
        mesh's bend there, a mountain where the surface is convex, 0 where flat."""
        if len(faces) < 2:
            return -180.0
        n0, n1 = (self.normals[f] / np.linalg.norm(self.normals[f]) for f in faces[:2])
        bend = math.degrees(math.acos(min(1.0, max(-1.0, float(n0 @ n1)))))
        if bend < 1e-9:
            return 0.0
        convex = float((self.centroids[faces[1]] - A) @ n0) < 0
        return -bend if convex else bend

    def surface_angle(self, face: int, A: np.ndarray, T: np.ndarray, d: np.ndarray) -> float:
        """Fold angle (degrees, negative: mountain) on the copy in mesh face `face` of the edge."""
        n = self.normals[face]
        t_in = np.array([n[1] * T[2] - n[2] * T[1], n[2] * T[0] - n[0] * T[2], n[0] * T[1] - n[1] * T[0]])
        t_in /= math.sqrt(float(t_in @ t_in))
        if t_in @ (self.centroids[face] - A) < 0:
            t_in = -t_in
        return -math.degrees(math.acos(min(1.0, max(-1.0, -float(t_in @ d)))))


def crease(layout: Layout, sheet_mm: float | None = DEFAULT_SHEET_MM,
           margin_mm: float = DEFAULT_MARGIN_MM) -> CreasePattern:
    """The crease pattern of a solved layout, in mm (see the module docstring for the choices)."""
    outline = np.asarray(layout.outline, dtype=np.float64)
    size = float(np.max(np.ptp(outline, axis=0))) if outline.size else 0.0
    if not size > 0:
        raise DesignError("the layout's sheet outline is empty; re-run solve")
    if sheet_mm is not None and not sheet_mm - 2 * margin_mm > 0:
        raise UserError(f"a {sheet_mm:g} mm sheet leaves no room inside margins of {margin_mm:g} mm; "
                        "give a larger sheet")
    tol = MERGE_REL * size
    pts = _Points(tol)
    fins = _Fins(layout)
    segs, mesh_vertex, fin_frames = _segments(layout, pts, fins, tol)
    edges, kinds, angles = _node(pts.array(), segs, pts, tol)
    V = pts.array()
    faces = _faces(V, edges)
    kind_of, element_of, molecule_of, sources = _label(layout, V, faces, tol)
    folded = _folded(layout, V, faces, kind_of, sources, molecule_of, mesh_vertex, fins, fin_frames)
    _check_b_cycle(V, edges, kinds, faces)
    rim = sorted({v for e, k in zip(edges, kinds) if k == "outline" for v in e})
    out, scale = _onto_sheet(V, V[rim], sheet_mm, margin_mm)
    return CreasePattern(
        vertices=out,
        edges=np.array(edges, dtype=np.int64).reshape(-1, 2),
        assignment=[_ASSIGN[k] if k != "surface" else "M" if a < 0 else "V" if a > 0 else "F"
                    for k, a in zip(kinds, angles)],
        fold_angle=np.array(angles),
        faces=faces,
        face_kind=kind_of,
        face_element=element_of,
        face_molecule=molecule_of,
        mesh_scale=scale,
        folded=scale * folded,
        creator=f"origamifab {__version__}",
    )


def _onto_sheet(V: np.ndarray, rim: np.ndarray, sheet_mm: float | None, margin_mm: float):
    """Turn the pattern so its smallest containing square is axis-aligned, scale that square to
    sheet_mm - 2 margin_mm (or keep units), centre it in the sheet; return (vertices, scale)."""
    side, phi = smallest_square(rim)
    scale = 1.0 if sheet_mm is None else (sheet_mm - 2 * margin_mm) / side
    cph, sph = math.cos(phi), math.sin(phi)
    out = scale * V @ np.array([[cph, sph], [-sph, cph]]).T
    lo, hi = out.min(axis=0), out.max(axis=0)
    out += margin_mm + 0.5 * (scale * side - (hi - lo)) - lo
    return out, scale


def _segments(layout: Layout, pts: _Points, fins: _Fins, tol: float):
    """Every segment of the molecule mesh and its creases, before noding; also the mesh vertex of
    every polygon corner and the fin frame of every ETM."""
    segs: list[_Segment] = []
    mesh_vertex: dict[int, int] = {}
    origin = np.asarray(layout.disk.vertex_origin)
    poly_ids: dict[int, list[int]] = {}
    # surface corners first (exact, never moved), then digon corners
    for p, poly in sorted(enumerate(layout.polygons), key=lambda e: e[1].kind != "surface"):
        poly_ids[p] = [pts.add(c, exact=True) for c in poly.coords]
        for v, disk_v in zip(poly_ids[p], poly.corners):
            mesh_vertex.setdefault(v, int(origin[disk_v]))

    surface_angle: dict[tuple[int, tuple[int, int]], float] = {}  # (polygon, mesh edge) -> angle
    fin_frames: dict[int, tuple] = {}
    closed: set[int] = set()  # ETMs of zero width at both ends: their polygons meet directly
    for m, etm in enumerate(layout.edge_molecules):
        if etm.j < 0:
            continue
        A, T, d, faces = fins.frame(layout, etm)
        fin_frames[m] = (A, T, d)
        key = (min(origin[etm.i], origin[etm.j]), max(origin[etm.i], origin[etm.j]))
        c = np.asarray(etm.corners, dtype=np.float64)
        if np.hypot(*(c[3] - c[0])) <= tol and np.hypot(*(c[2] - c[1])) <= tol:
            closed.add(m)
        for p in etm.polygons:
            poly = layout.polygons[p]
            if poly.kind == "surface":
                surface_angle[(p, key)] = (fins.hinge_angle(faces, A) if m in closed
                                           else fins.surface_angle(poly.element, A, T, d))

    for p, poly in enumerate(layout.polygons):
        ids = poly_ids[p]
        if poly.kind == "digon":
            kind = "outline" if poly.on_outline else "digon"
            segs.append(_Segment(ids[0], ids[1], kind, 0.0 if poly.on_outline else -180.0,
                                 f"digon {p} (mesh edge {poly.element})"))
            continue
        k = len(ids)
        for n in range(k):
            a, b = poly.corners[n], poly.corners[(n + 1) % k]
            key = (min(origin[a], origin[b]), max(origin[a], origin[b]))
            segs.append(_Segment(ids[n], ids[(n + 1) % k], "surface", surface_angle.get((p, key), -180.0),
                                 f"surface polygon {p} (mesh face {poly.element})"))

    beyond_mid = _Points(tol)  # ETM end midpoints where a Voronoi vertex lies beyond the end ...
    beyond_centre: list[int] = []  # ... and that vertex, where the ETM's axis valley starts
    for t, vtm in enumerate(layout.vertex_molecules):
        fold = voronoi_fold(vtm.corners, tol, snap=SNAP_REL / MERGE_REL * tol)
        where = f"vertex-tucking molecule {t} (mesh vertex {vtm.vertex})"
        for a, b in fold.valleys:
            segs.append(_Segment(pts.add(a), pts.add(b), "valley", 180.0, where))
        for a, b in fold.mountains:
            segs.append(_Segment(pts.add(a), pts.add(b), "mountain", -180.0, where))
        for mid, c in fold.beyond:
            if beyond_mid.add(mid) == len(beyond_centre):
                beyond_centre.append(pts.add(c))

    for m, etm in enumerate(layout.edge_molecules):
        c = np.asarray(etm.corners, dtype=np.float64)
        if etm.j < 0:  # boundary molecule: its side A0A1 is on the outline
            segs.append(_Segment(pts.add(c[0]), pts.add(c[3]), "outline", 0.0,
                                 f"boundary molecule {m} (at disk vertex {etm.i})"))
            continue
        if m in closed:
            continue
        where = f"edge-tucking molecule {m} (mesh edge {etm.edge})"
        a0, b0, b1, a1 = (pts.add(q) for q in c)
        axis = []
        for x, y, mid in ((a0, a1, 0.5 * (c[0] + c[3])), (b0, b1, 0.5 * (c[1] + c[2]))):
            n = beyond_mid.find(float(mid[0]), float(mid[1]))
            if n >= 0:  # a Voronoi vertex beyond this end: the axis starts there
                axis.append(beyond_centre[n])
                segs.append(_Segment(x, y, "border", 0.0, where))
            else:  # the end is flat on both sides of its midpoint, where the axis starts
                axis.append(pts.add(mid))
                segs += [_Segment(x, axis[-1], "border", 0.0, where), _Segment(axis[-1], y, "border", 0.0, where)]
        segs.append(_Segment(axis[0], axis[1], "valley", 180.0, where))

    return segs, mesh_vertex, fin_frames


def _node(V: np.ndarray, segs: list[_Segment], pts: _Points, tol: float):
    """Split the segments at crossings and at points lying on them; merge duplicates."""
    import shapely
    from shapely import STRtree

    segs = [s for s in segs if s.a != s.b]
    lines = shapely.linestrings(np.stack([V[[s.a for s in segs]], V[[s.b for s in segs]]], axis=1))
    tree = STRtree(lines)
    on: dict[int, set[int]] = defaultdict(set)  # segment -> interior points
    problems: list[str] = []
    ends = np.array([[s.a, s.b] for s in segs])
    # candidate pairs by bounding box only: the crossing test below decides (a shapely
    # "intersects" predicate would find the same proper crossings, at several times the cost)
    left, right = tree.query(lines)
    keep = left < right
    left, right = left[keep], right[keep]
    shared = ((ends[left, 0, None] == ends[right]) | (ends[left, 1, None] == ends[right])).any(axis=1)
    left, right = left[~shared], right[~shared]
    p, q = V[ends[left, 0]], V[ends[left, 1]]
    r, z = V[ends[right, 0]], V[ends[right, 1]]
    u, v, w = q - p, z - r, r - p
    den = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    li, lj = np.hypot(u[:, 0], u[:, 1]), np.hypot(v[:, 0], v[:, 1])
    ok = np.abs(den) > 1e-12 * li * lj  # parallel or collinear: points on segments are found below
    den = np.where(ok, den, 1.0)
    t = (w[:, 0] * v[:, 1] - w[:, 1] * v[:, 0]) / den
    h = (w[:, 0] * u[:, 1] - w[:, 1] * u[:, 0]) / den
    proper = ok & (t * li > tol) & ((1 - t) * li > tol) & (h * lj > tol) & ((1 - h) * lj > tol)
    for n in np.nonzero(proper)[0]:  # a crossing away from both ends (else a T-junction)
        i, j = int(left[n]), int(right[n])
        si, sj = segs[i], segs[j]
        kinds = {si.kind, sj.kind}
        if not (len(kinds) == 2 and "border" in kinds and kinds & {"valley", "mountain"}):
            problems.append(f"{si.kind} crease of {si.where} crosses {sj.kind} of {sj.where}")
            continue
        x = pts.add(p[n] + t[n] * u[n])
        on[i].add(x)
        on[j].add(x)
    if problems:
        outside = [p for p in problems if "outline" in p]
        if outside:
            raise DesignError(f"Voronoi creases leave the sheet ({len(outside)}x): {outside[0]}; the angle "
                              "opposite that outline side exceeds 90 deg (condition (9) at a boundary "
                              "molecule); re-solve with a wider margin there or cut elsewhere")
        raise DesignError(f"creases cross ({len(problems)}x; condition (9) fails): " + problems[0])
    V = pts.array()
    point_geoms = shapely.points(V)
    pi, si_ = tree.query(point_geoms, predicate="dwithin", distance=tol)
    inner = (pi != ends[si_, 0]) & (pi != ends[si_, 1])
    for x, n in zip(pi[inner].tolist(), si_[inner].tolist()):
        on[n].add(x)
    best: dict[tuple[int, int], _Segment] = {}
    for n, seg in enumerate(segs):
        inside = on.get(n)
        if inside:
            a, b = V[seg.a], V[seg.b]
            d = b - a
            chain = [seg.a] + sorted(inside, key=lambda x: float((V[x] - a) @ d)) + [seg.b]
        else:
            chain = [seg.a, seg.b]
        for x, y in zip(chain, chain[1:]):
            if x == y:
                continue
            key = (min(x, y), max(x, y))
            old = best.get(key)
            if old is None or _PRIORITY[seg.kind] > _PRIORITY[old.kind]:
                best[key] = seg  # (only its kind, angle and place are read from here on)
            elif _PRIORITY[seg.kind] == _PRIORITY[old.kind] and _ASSIGN[seg.kind] != _ASSIGN[old.kind]:
                raise DesignError(f"a {seg.kind} crease of {seg.where} lies on a {old.kind} crease of "
                                  f"{old.where}; the layout is degenerate there")
    edges = list(best)
    return edges, [best[e].kind for e in edges], [best[e].angle for e in edges]


def _faces(V: np.ndarray, edges: list[tuple[int, int]]) -> list[list[int]]:
    """The bounded faces of the planar graph, counter-clockwise (half-edge traversal: arriving at
    v from u, the face on the left continues to the neighbour of v just before u in angle)."""
    E = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    n = len(E)
    he_from = np.concatenate([E[:, 0], E[:, 1]])
    he_to = np.concatenate([E[:, 1], E[:, 0]])
    twin = np.concatenate([np.arange(n, 2 * n), np.arange(n)])
    # vertices in order of first appearance; around each, outgoing half-edges by angle
    flat = E.reshape(-1)
    first = np.full(len(V), len(flat), dtype=np.int64)
    np.minimum.at(first, flat, np.arange(len(flat)))
    d = V[he_to] - V[he_from]
    angle = np.arctan2(d[:, 1], d[:, 0])
    srt = np.lexsort((angle, first[he_from]))
    deg = np.bincount(he_from, minlength=len(V))
    used = np.flatnonzero(deg > 0)
    order_v = used[np.argsort(first[used], kind="stable")]
    start_of = np.zeros(len(V), dtype=np.int64)
    start_of[order_v] = np.concatenate([[0], np.cumsum(deg[order_v])[:-1]])
    pos = np.empty(2 * n, dtype=np.int64)
    pos[srt] = np.arange(2 * n)
    v = he_to
    k = pos[twin] - start_of[v]  # index of v -> u among v's outgoing half-edges
    nxt = srt[start_of[v] + (k - 1) % deg[v]]
    nxt_l, from_l = nxt.tolist(), he_from.tolist()
    seen = [False] * (2 * n)
    faces, outer = [], 0
    P = V.tolist()
    for start in twin[srt].tolist():
        if seen[start]:
            continue
        face, he = [], start
        while not seen[he]:
            seen[he] = True
            face.append(from_l[he])
            he = nxt_l[he]
        if he != start:
            raise DesignError("the crease graph is not planar; the layout is inconsistent")
        area = 0.0
        for m in range(len(face)):
            (x0, y0), (x1, y1) = P[face[m - 1]], P[face[m]]
            area += x0 * y1 - x1 * y0
        if area > 0:
            faces.append(face)
        else:
            outer += 1
    if outer != 1:
        raise DesignError(f"the crease graph falls into {outer} separate pieces; the layout has a gap")
    return faces


def _polygons(coords: list[np.ndarray]):
    """shapely polygons of many rings at once."""
    import shapely

    lengths = np.array([len(c) for c in coords])
    flat = np.concatenate(coords).reshape(-1, 2)
    rings = shapely.linearrings(flat, indices=np.repeat(np.arange(len(coords)), lengths))
    return shapely.polygons(rings)


def _label(layout: Layout, V: np.ndarray, faces: list[list[int]], tol: float):
    """Kind, element and molecule of every face: the molecule containing it."""
    import shapely
    from shapely import STRtree

    mols: list[tuple[str, int, np.ndarray, str, int]] = []
    for p, poly in enumerate(layout.polygons):
        if poly.kind == "surface":
            mols.append(("surface", poly.element, np.asarray(poly.coords), f"surface polygon {p}", p))
    for m, etm in enumerate(layout.edge_molecules):
        if etm.j >= 0:
            mols.append(("edge-tuck", etm.edge, np.asarray(etm.corners), f"edge-tucking molecule {m}", m))
    for t, vtm in enumerate(layout.vertex_molecules):
        c = distinct_corners(np.asarray(vtm.corners), tol)
        if len(c) >= 3:
            mols.append(("vertex-tuck", vtm.vertex, c, f"vertex-tucking molecule {t}", t))
    polys = _polygons([c for _, _, c, _, _ in mols])
    mol_area = shapely.area(polys)
    face_polys = _polygons([V[f] for f in faces])
    face_area = shapely.area(face_polys)
    inside = shapely.point_on_surface(face_polys)
    tree = STRtree(polys)
    fi, mi = tree.query(inside, predicate="within")
    owner = np.full(len(faces), -1)
    owner[fi] = mi
    if np.any(owner < 0):
        f = int(np.nonzero(owner < 0)[0][0])
        x, y = V[faces[f]].mean(axis=0)
        raise DesignError(f"a face of the crease pattern near ({x:.4g}, {y:.4g}) lies in no molecule; "
                          "the layout leaves a gap there")
    got = np.zeros(len(mols))
    np.add.at(got, owner, face_area)
    bad = np.nonzero(np.abs(got - mol_area) > 1e-7 * np.maximum(mol_area, tol * tol))[0]
    if len(bad):
        m = int(bad[0])
        raise DesignError(f"creases cut into {mols[m][3]} or leave it partly uncovered "
                          f"({got[m]:.6g} of {mol_area[m]:.6g}); condition (9) fails there")
    surface_count = defaultdict(int)
    for f, m in enumerate(owner):
        if mols[m][0] == "surface":
            surface_count[m] += 1
    for m, count in surface_count.items():
        if count != 1:
            raise DesignError(f"creases cross {mols[m][3]} (mesh face {mols[m][1]}); condition (9) fails")
    mesh = layout.disk.mesh  # a surface face's element is its face in the input file
    element = [mesh.file_face(int(mols[m][1])) if mols[m][0] == "surface" else int(mols[m][1]) for m in owner]
    return ([mols[m][0] for m in owner], element, [int(m) for m in owner],
            [mols[m][4] for m in range(len(mols))])


def _folded(layout: Layout, V: np.ndarray, faces, kind_of, sources, molecule_of, mesh_vertex,
            fins: _Fins, fin_frames) -> np.ndarray:
    """Folded-form positions in mesh units (see the module docstring): a polygon corner at its
    mesh vertex, another point of an edge-tucking molecule (the first such face around it) on
    that molecule's fin, any other point of a vertex-tucking molecule on the inward normal."""
    mesh = layout.disk.mesh
    out = np.zeros((len(V), 3))
    corner = np.fromiter(mesh_vertex.keys(), dtype=np.int64, count=len(mesh_vertex))
    out[corner] = mesh.vertices[np.fromiter(mesh_vertex.values(), dtype=np.int64, count=len(mesh_vertex))]
    flat = np.fromiter((v for face in faces for v in face), dtype=np.int64)
    face_of = np.repeat(np.arange(len(faces)), [len(face) for face in faces])
    kind = np.array([k == "edge-tuck" for k in kind_of], dtype=bool), np.array([k == "vertex-tuck" for k in kind_of], dtype=bool)
    todo = np.ones(len(V), dtype=bool)
    todo[corner] = False
    firsts = []
    for is_kind in kind:
        first = np.full(len(V), len(faces), dtype=np.int64)
        sel = is_kind[face_of]
        np.minimum.at(first, flat[sel], face_of[sel])
        firsts.append(first)
    # points of edge-tucking molecules: where they go when the ETM is folded flat in half
    # onto its fin (the half on their side of the axis' midpoint, laid along T and d)
    v_e = np.flatnonzero(todo & (firsts[0] < len(faces)))
    if len(v_e):
        src = np.asarray(sources)[np.asarray(molecule_of)[firsts[0][v_e]]]
        c = np.array([layout.edge_molecules[m].corners for m in src.tolist()], dtype=np.float64)
        A = np.array([fin_frames[m][0] for m in src.tolist()])
        T = np.array([fin_frames[m][1] for m in src.tolist()])
        d = np.array([fin_frames[m][2] for m in src.tolist()])
        p = V[v_e]
        a0, b0, b1, a1 = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
        first_half = np.einsum("nd,nd->n", p - 0.5 * (a0 + a1), a1 - a0) <= 0
        x0 = np.where(first_half[:, None], a0, a1)
        y0 = np.where(first_half[:, None], b0, b1)
        t = (y0 - x0) / np.linalg.norm(y0 - x0, axis=1)[:, None]
        nrm = np.stack([-t[:, 1], t[:, 0]], axis=1)
        flip = np.einsum("nd,nd->n", c.mean(axis=1) - x0, nrm) < 0
        nrm[flip] = -nrm[flip]
        out[v_e] = (A + np.einsum("nd,nd->n", p - x0, t)[:, None] * T
                    + np.einsum("nd,nd->n", p - x0, nrm)[:, None] * d)
        todo[v_e] = False
    # other points of vertex-tucking molecules: on the inward normal at their distance from the corners
    for v in np.flatnonzero(todo & (firsts[1] < len(faces))).tolist():
        vtm = layout.vertex_molecules[sources[molecule_of[firsts[1][v]]]]
        r = float(np.min(np.linalg.norm(np.asarray(vtm.corners) - V[v], axis=1)))
        out[v] = mesh.vertices[vtm.vertex] + r * fins.vertex_inward[vtm.vertex]
    return out


def _check_b_cycle(V: np.ndarray, edges, kinds, faces) -> None:
    """The B edges must be exactly the boundary of the union of the faces."""
    flat = np.fromiter((v for face in faces for v in face), dtype=np.int64)
    sizes = np.fromiter((len(face) for face in faces), dtype=np.int64, count=len(faces))
    start = np.repeat(np.cumsum(sizes) - sizes, sizes)
    nxt = flat[start + (np.arange(len(flat)) - start + 1) % np.repeat(sizes, sizes)]
    n = len(V)
    sides, count = np.unique(np.minimum(flat, nxt) * n + np.maximum(flat, nxt), return_counts=True)
    E = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    keys = E.min(axis=1) * n + E.max(axis=1)
    at = np.clip(np.searchsorted(sides, keys), 0, max(len(sides) - 1, 0))
    once = (sides[at] == keys) & (count[at] == 1) if len(sides) else np.zeros(len(E), dtype=bool)
    wrong = np.flatnonzero(np.array([k == "outline" for k in kinds], dtype=bool) != once)
    if len(wrong):
        x, y = V[list(edges[int(wrong[0])])].mean(axis=0)
        raise DesignError(f"the sheet outline and the edge of the tiling disagree near ({x:.4g}, {y:.4g}); "
                          "the layout's outline is not its boundary")

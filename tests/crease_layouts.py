"""Hand-built valid Layouts for the crease tests, until solve() lands (and as small fixtures after).

A developable disk (flat at every interior vertex, bent anywhere along its edges) is unfolded
isometrically; every polygon is then translated by k times its circumcentre in the unfolding, and
every boundary edge's digon by k times a point on that edge's perpendicular bisector at distance r
outside. Neighbouring circumcentres differ perpendicularly to their shared edge, so every
edge-tucking molecule is a rectangle (theta = 0), every vertex-tucking molecule is k times a
Voronoi cell (convex), and equations (1), (2) hold by construction.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import ConvexHull

from origamifab.mesh.disk import Disk
from origamifab.mesh.polymesh import PolyMesh
from origamifab.origamizer.layout import EdgeMolecule, Layout, PlacedPolygon, VertexMolecule
from origamifab.origamizer.voronoi import circumcentre


def _boundary(mesh: PolyMesh) -> list[tuple[int, int, int]]:
    """Boundary edges (a, b, face) with a -> b in the face's order, as one loop."""
    count: dict[tuple[int, int], int] = {}
    for face in mesh.faces:
        for a, b in zip(face, face[1:] + face[:1]):
            count[(min(a, b), max(a, b))] = count.get((min(a, b), max(a, b)), 0) + 1
    out = {}
    for f, face in enumerate(mesh.faces):
        for a, b in zip(face, face[1:] + face[:1]):
            if count[(min(a, b), max(a, b))] == 1:
                out[a] = (a, b, f)
    loop, v = [], next(iter(out))
    while True:
        loop.append(out[v])
        v = out[v][1]
        if v == loop[0][0]:
            return loop


def _ccw(corners: np.ndarray) -> bool:
    x, y = corners[:, 0], corners[:, 1]
    return float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)) > 0


def exploded_layout(mesh: PolyMesh, uv: np.ndarray, k: float = 0.3, r: float = 1.0) -> Layout:
    uv = np.asarray(uv, dtype=np.float64)
    loop = _boundary(mesh)
    disk = Disk(mesh=mesh, vertices=mesh.vertices, faces=mesh.faces,
                vertex_origin=np.arange(mesh.n_vertices), cut_edges=(), root_face=0,
                boundary=tuple(a for a, _, _ in loop))
    polygons: list[PlacedPolygon] = []
    for f, face in enumerate(mesh.faces):
        p = uv[list(face)]
        cc = circumcentre(p[0], p[1], p[2])
        assert np.allclose(np.linalg.norm(p - cc, axis=1), np.linalg.norm(p[0] - cc)), "face not cyclic"
        polygons.append(PlacedPolygon("surface", f, tuple(face), p + k * cc))
    digon_of: dict[tuple[int, int], int] = {}
    for a, b, f in loop:
        d = uv[b] - uv[a]
        n_out = np.array([d[1], -d[0]]) / np.hypot(*d)
        q = 0.5 * (uv[a] + uv[b]) + r * n_out
        e = mesh.edge_index[(min(a, b), max(a, b))]
        polygons.append(PlacedPolygon("digon", e, (b, a), uv[[b, a]] + k * q, on_outline=True))
        digon_of[(a, b)] = len(polygons) - 1

    def copy(p: int, v: int) -> np.ndarray:
        poly = polygons[p]
        return poly.coords[poly.corners.index(v)]

    def etm(i: int, j: int, p0: int, p1: int, edge: int) -> EdgeMolecule:
        corners = np.array([copy(p0, i), copy(p0, j), copy(p1, j), copy(p1, i)])
        if not _ccw(corners):
            p0, p1 = p1, p0
            corners = np.array([copy(p0, i), copy(p0, j), copy(p1, j), copy(p1, i)])
        return EdgeMolecule(i, j, edge, (p0, p1), 0.0, float(np.hypot(*(corners[3] - corners[0]))),
                            float(np.hypot(*(corners[2] - corners[1]))), corners)

    molecules: list[EdgeMolecule] = []
    faces_of: dict[tuple[int, int], list[int]] = {}
    for f, face in enumerate(mesh.faces):
        for a, b in zip(face, face[1:] + face[:1]):
            faces_of.setdefault((min(a, b), max(a, b)), []).append(f)
    for (a, b), fs in faces_of.items():
        e = mesh.edge_index[(a, b)]
        if len(fs) == 2:
            molecules.append(etm(a, b, fs[0], fs[1], e))
        else:
            key = (a, b) if (a, b) in digon_of else (b, a)
            molecules.append(etm(a, b, fs[0], digon_of[key], e))
    for n, (a, b, f) in enumerate(loop):
        h = loop[n - 1]  # boundary edge (h0, a) before a
        d_in, d_out = digon_of[(h[0], h[1])], digon_of[(a, b)]
        a0, a1 = copy(d_in, a), copy(d_out, a)
        sector = 0.0
        for face in mesh.faces:
            if a in face:
                m = face.index(a)
                u, w = uv[face[m - 1]] - uv[a], uv[face[(m + 1) % len(face)]] - uv[a]
                sector += math.atan2(abs(u[0] * w[1] - u[1] * w[0]), float(u @ w))
        molecules.append(EdgeMolecule(a, -1, -1, (d_in, d_out), 2 * math.pi - sector,
                                      float(np.hypot(*(a1 - a0))), math.nan, np.array([a0, a0, a1, a1])))
    vtms = []
    for v in range(mesh.n_vertices):
        owners = [p for p, poly in enumerate(polygons) if v in poly.corners]
        pts = np.array([copy(p, v) for p in owners])
        centre = pts.mean(axis=0)
        order = np.argsort(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
        vtms.append(VertexMolecule(v, v, pts[order], tuple(owners[o] for o in order), ()))
    allpts = np.vstack([p.coords for p in polygons])
    hull = allpts[ConvexHull(allpts).vertices]
    return Layout(disk=disk, polygons=polygons, edge_molecules=molecules, vertex_molecules=vtms, outline=hull)


def rhombus(bend_deg: float = 0.0) -> tuple[PolyMesh, np.ndarray]:
    """Two equilateral triangles sharing edge 0-1, the second turned down by bend_deg."""
    h = math.sqrt(3) / 2
    uv = np.array([[0, 0], [1, 0], [0.5, h], [0.5, -h]])
    b = math.radians(bend_deg)
    xyz = np.array([[0, 0, 0], [1, 0, 0], [0.5, h, 0], [0.5, -h * math.cos(b), -h * math.sin(b)]])
    return PolyMesh(xyz, [(0, 1, 2), (1, 0, 3)]), uv


def hexagon_fan() -> tuple[PolyMesh, np.ndarray]:
    """Six equilateral triangles around vertex 0, flat."""
    ring = [[math.cos(a), math.sin(a)] for a in np.arange(6) * math.pi / 3]
    uv = np.array([[0, 0]] + ring)
    faces = [(0, 1 + n, 1 + (n + 1) % 6) for n in range(6)]
    return PolyMesh(np.c_[uv, np.zeros(7)], faces), uv


def bent_grid(bend_deg: float = 90.0, n: int = 2) -> tuple[PolyMesh, np.ndarray]:
    """An n x n grid of unit squares (quads), bent along the grid line x = n // 2 by bend_deg."""
    uv = np.array([[x, y] for y in range(n + 1) for x in range(n + 1)], dtype=float)
    half = n // 2
    b = math.radians(bend_deg)
    xyz = []
    for x, y in uv:
        if x <= half:
            xyz.append([x, y, 0.0])
        else:
            xyz.append([half + (x - half) * math.cos(b), y, (x - half) * math.sin(b)])
    faces = [(y * (n + 1) + x, y * (n + 1) + x + 1, (y + 1) * (n + 1) + x + 1, (y + 1) * (n + 1) + x)
             for y in range(n) for x in range(n)]
    return PolyMesh(np.array(xyz), faces), uv


def single_triangle() -> tuple[PolyMesh, np.ndarray]:
    uv = np.array([[0, 0], [1, 0], [0.5, math.sqrt(3) / 2]])
    return PolyMesh(np.c_[uv, np.zeros(3)], [(0, 1, 2)]), uv


def diagonal_square(bend_deg: float = 0.0) -> tuple[PolyMesh, np.ndarray]:
    """A unit square split along its diagonal 0-2, bent there: both triangles share one
    circumcentre, so their edge-tucking molecule has zero width (the faces meet directly)."""
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    b = math.radians(bend_deg)
    # rotate vertex 3 about the diagonal by the bend
    axis = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    p = np.array([0.0, 1.0, 0.0])
    par = (p @ axis) * axis
    perp = p - par
    p3 = par + math.cos(b) * perp + math.sin(b) * np.cross(axis, perp)
    xyz = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], p3])
    return PolyMesh(xyz, [(0, 1, 2), (0, 2, 3)]), uv


def flat_delaunay_disk(seed: int, n_boundary: int = 8) -> tuple[PolyMesh, np.ndarray]:
    """A flat disk: the Delaunay triangulation of points on the unit circle (evenly spaced for
    even seeds, random for odd ones) and a few random points inside. Its exploded layout has
    irregular vertex-tucking molecules, some with a circumcentre outside (inside an ETM)."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, n_boundary)) if seed % 2 else np.arange(n_boundary) * 2 * np.pi / n_boundary
    pts = np.vstack([np.c_[np.cos(ang), np.sin(ang)], rng.uniform(-0.5, 0.5, (int(rng.integers(1, 6)), 2))])
    faces = []
    for s in Delaunay(pts).simplices:
        a, b, c = pts[s]
        if (b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0] < 0:
            s = s[[0, 2, 1]]
        faces.append(tuple(int(x) for x in s))
    return PolyMesh(np.c_[pts, np.zeros(len(pts))], faces), pts


def split_etm(layout: Layout, m: int, t: float = 0.5) -> Layout:
    """Edge splitting (Section 7) of the rectangular ETM m of an exploded layout: a digon at
    fraction t across it, two ETMs of the same mesh edge, and a straight corner (exterior angle 0)
    added to each of the two vertex-tucking molecules at its ends."""
    etm = layout.edge_molecules[m]
    a0, b0, b1, a1 = np.asarray(etm.corners, dtype=np.float64)
    da, db = a0 + t * (a1 - a0), b0 + t * (b1 - b0)
    layout.polygons.append(PlacedPolygon("digon", etm.edge, (etm.j, etm.i), np.array([db, da])))
    d = len(layout.polygons) - 1
    first = EdgeMolecule(etm.i, etm.j, etm.edge, (etm.polygons[0], d), 0.0, t * etm.w_ij, t * etm.w_ji,
                         np.array([a0, b0, db, da]))
    second = EdgeMolecule(etm.i, etm.j, etm.edge, (d, etm.polygons[1]), 0.0, (1 - t) * etm.w_ij,
                          (1 - t) * etm.w_ji, np.array([da, db, b1, a1]))
    layout.edge_molecules[m] = first
    layout.edge_molecules.append(second)
    for vtm in layout.vertex_molecules:
        for p, q, new in ((a0, a1, da), (b0, b1, db)):
            c = vtm.corners
            at = [k for k in range(len(c)) if np.allclose(c[k], p, atol=1e-12)]
            nxt = [k for k in range(len(c)) if np.allclose(c[k], q, atol=1e-12)]
            if vtm.disk_vertex in (etm.i, etm.j) and at and nxt:
                k, n = at[0], nxt[0]
                pos = max(k, n) if abs(k - n) == 1 else 0 if {k, n} == {0, len(c) - 1} else None
                if pos is not None:
                    vtm.corners = np.insert(c, pos, new, axis=0) if pos else np.vstack([c, new])
                    owners = list(vtm.corner_polygons)
                    owners.insert(pos if pos else len(owners), d)
                    vtm.corner_polygons = tuple(owners)
    return layout

"""Preprocessing of a Disk into the molecule mesh (paper Section 5; DESIGN.md "Reading the paper").

Place in the pipeline: first step of `solve`. It turns the Disk into the bookkeeping that the
rotation (theta) and translation (w) steps work on:

- surface polygons: the disk's faces, concave and non-planar ones (or every polygon with more
  than three corners when asked) triangulated (Section 5.2), each with its canonical congruent
  unfolding to 2D;
- boundary digons (Section 5.1): each boundary edge AB gets a digon, a two-corner polygon with
  corner angle 0, glued to the face along AB by an edge-tucking molecule; its other side lies on
  the sheet outline;
- molecules: one per interior edge (between two polygons), one per boundary edge (face-digon) and
  one boundary molecule ETM(i, o) per boundary vertex (between its two digons);
- vertex fans: around each disk vertex, counter-clockwise, the polygon corners (copies of the
  vertex, with sector angle alpha) and the molecule after each corner with the sign of its theta
  seen from this vertex (theta(j, i) = -theta(i, j)).

Conventions: molecule m joins polygons p0[m] and p1[m]; its end `i` is a corner of both. p0 is
the polygon in which the edge runs j -> i, p1 the one in which it runs i -> j, so going
counter-clockwise around i one meets p0, the molecule, then p1, and the trapezoid A0 B0 B1 A1
(A = i, B = j) is counter-clockwise. theta[m] is the counter-clockwise rotation about i from the
copy of i->j in p0 to the copy in p1. For a boundary molecule the legs are the two digons' sides
leaving i (j = -1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp

from ..errors import UserError
from ..mesh.disk import Disk
from ..mesh.polymesh import PolyMesh
from ..mesh.topology import Topology

KIND_INTERIOR, KIND_BOUNDARY_EDGE, KIND_BOUNDARY = 0, 1, 2


@dataclass
class MoleculeMesh:
    """The molecule mesh of a Disk before placement (all arrays indexed as documented)."""

    disk: Disk
    # polygons: surface pieces first, then the boundary digons
    poly_kind: list[str]  # "surface" or "digon"
    poly_element: np.ndarray  # (P,) mesh face (surface) or mesh edge (digon)
    poly_corners: list[tuple[int, ...]]  # disk vertex ids, counter-clockwise
    poly_uv: list[np.ndarray]  # canonical 2D coordinates of each polygon's corners
    corner_start: np.ndarray  # (P+1,) corners of polygon p are corner_start[p]:corner_start[p+1]
    corner_vertex: np.ndarray  # (C,) disk vertex of each corner
    corner_poly: np.ndarray  # (C,) polygon of each corner
    corner_uv: np.ndarray  # (C, 2) canonical coordinates of each corner
    # molecules
    mol_kind: np.ndarray  # (M,) KIND_*
    mol_i: np.ndarray  # (M,) disk vertex i
    mol_j: np.ndarray  # (M,) disk vertex j, -1 for a boundary molecule
    mol_edge: np.ndarray  # (M,) mesh edge index, -1 for a boundary molecule or a diagonal
    mol_p: np.ndarray  # (M, 2) polygons p0, p1
    mol_ci: np.ndarray  # (M, 2) corner of i in p0, p1
    mol_cj: np.ndarray  # (M, 2) corner of j in p0, p1 (boundary molecule: the digons' far corners)
    mol_len: np.ndarray  # (M,) l(i, j) (0 for a boundary molecule)
    mol_leg: np.ndarray  # (M, 2) canonical angle of the leg i -> j in p0 and in p1
    # vertex fans, flattened: entries fan_start[v]:fan_start[v+1] belong to disk vertex v
    fan_start: np.ndarray  # (V+1,)
    fan_corner: np.ndarray  # (K,) corner (copy of v) in ccw order
    fan_alpha: np.ndarray  # (K,) sector angle at that corner (0 for a digon)
    fan_mol: np.ndarray  # (K,) molecule after the corner (between this polygon and the next)
    fan_sign: np.ndarray  # (K,) +1 if that molecule's i is v, -1 if its j is v
    vertex_boundary: np.ndarray  # (V,) bool
    root_poly: int  # polygon placed first (a piece of the disk's root face)
    poly_on_outline: np.ndarray  # (P,) bool: a boundary digon (its outer side is on the outline)

    @property
    def n_poly(self) -> int:
        return len(self.poly_kind)

    @property
    def n_mol(self) -> int:
        return len(self.mol_kind)

    @property
    def n_vert(self) -> int:
        return len(self.fan_start) - 1

    @cached_property
    def fan_vertex(self) -> np.ndarray:
        """(K,) disk vertex of each fan entry."""
        return np.repeat(np.arange(self.n_vert), np.diff(self.fan_start))

    @cached_property
    def fan_prev(self) -> np.ndarray:
        """(K,) index of the previous fan entry around the same vertex (cyclic)."""
        k = np.arange(len(self.fan_corner))
        start = self.fan_start[self.fan_vertex]
        size = np.diff(self.fan_start)[self.fan_vertex]
        return start + (k - start - 1) % size

    @cached_property
    def theta_rows(self) -> sp.csr_matrix:
        """(V, M) matrix C_theta of equation (1): row v sums theta seen from v."""
        return sp.csr_matrix(
            (self.fan_sign.astype(float), (self.fan_vertex, self.fan_mol)),
            shape=(self.n_vert, self.n_mol),
        )

    @cached_property
    def gauss_area(self) -> np.ndarray:
        """(V,) right-hand side g of (1): 2 pi minus the sum of sector angles."""
        return 2 * np.pi - np.bincount(self.fan_vertex, self.fan_alpha, minlength=self.n_vert)

    @cached_property
    def exterior_rows(self) -> sp.csr_matrix:
        """(K, M) matrix T with Theta = fan_alpha + T theta (equation (3)), one row per corner."""
        k = np.arange(len(self.fan_corner))
        prev = self.fan_prev
        rows = np.concatenate([k, k])
        cols = np.concatenate([self.fan_mol[prev], self.fan_mol])
        vals = np.concatenate([0.5 * self.fan_sign[prev], 0.5 * self.fan_sign])
        return sp.csr_matrix((vals, (rows, cols)), shape=(len(k), self.n_mol))

    @cached_property
    def mean_edge_length(self) -> float:
        lengths = self.mol_len[self.mol_kind != KIND_BOUNDARY]
        return float(lengths.mean()) if len(lengths) else 1.0

    @cached_property
    def surface_area(self) -> float:
        """Total area of the surface polygons (shoelace over every corner at once)."""
        surface = np.array([k == "surface" for k in self.poly_kind], dtype=bool)
        start = self.corner_start[self.corner_poly]
        size = np.diff(self.corner_start)[self.corner_poly]
        nxt = start + (np.arange(len(self.corner_poly)) - start + 1) % size
        u, v = self.corner_uv, self.corner_uv[nxt]
        cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
        return 0.5 * float(cross[surface[self.corner_poly]].sum())


def unfold_polygon(points: np.ndarray) -> np.ndarray:
    """Congruent 2D coordinates of a planar 3D polygon, counter-clockwise about its normal
    (Newell), first corner at the origin, first side along +x."""
    p = points - points[0]
    normal = np.cross(points, np.roll(points, -1, axis=0)).sum(axis=0)
    norm = np.linalg.norm(normal)
    if norm == 0:
        raise UserError("a face has zero area; remove degenerate faces from the mesh")
    normal /= norm
    e1 = p[1] / np.linalg.norm(p[1])
    e1 = e1 - normal * np.dot(e1, normal)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    return np.stack([p @ e1, p @ e2], axis=1)


def _unfold_triangles(verts: np.ndarray, faces) -> dict[int, np.ndarray]:
    """unfold_polygon for every triangle at once: {face index: (3, 2) coordinates}."""
    idx = [f for f, face in enumerate(faces) if len(face) == 3]
    if not idx:
        return {}
    tri = np.array([faces[f] for f in idx], dtype=np.int64)
    a, b, c = verts[tri[:, 0]], verts[tri[:, 1]], verts[tri[:, 2]]
    e1 = b - a
    l1 = np.linalg.norm(e1, axis=1)
    n = np.cross(e1, c - a)
    area2 = np.linalg.norm(n, axis=1)
    if (area2 == 0).any() or (l1 == 0).any():
        raise UserError("a face has zero area; remove degenerate faces from the mesh")
    u = e1 / l1[:, None]
    v = np.cross(n / area2[:, None], u)
    ac = c - a
    uv = np.zeros((len(idx), 3, 2))
    uv[:, 1, 0] = l1
    uv[:, 2, 0] = np.einsum("kd,kd->k", ac, u)
    uv[:, 2, 1] = np.einsum("kd,kd->k", ac, v)
    return dict(zip(idx, uv))


def is_planar(points: np.ndarray, rel: float = 1e-9) -> bool:
    """True when every corner lies on the polygon's mean plane (within rel times its size)."""
    normal = np.cross(points, np.roll(points, -1, axis=0)).sum(axis=0)
    normal /= np.linalg.norm(normal)
    d = (points - points.mean(axis=0)) @ normal
    return bool(np.abs(d).max() <= rel * np.ptp(points, axis=0).max())


def interior_angles(uv: np.ndarray) -> np.ndarray:
    """Interior angle at each corner of a counter-clockwise 2D polygon (in (0, 2 pi))."""
    to_next = np.roll(uv, -1, axis=0) - uv
    to_prev = np.roll(uv, 1, axis=0) - uv
    a_next = np.arctan2(to_next[:, 1], to_next[:, 0])
    a_prev = np.arctan2(to_prev[:, 1], to_prev[:, 0])
    return (a_prev - a_next) % (2 * np.pi)


def _ear_clip(uv: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangulate a simple counter-clockwise polygon by ear clipping (local corner indices)."""
    idx = list(range(len(uv)))
    tris: list[tuple[int, int, int]] = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    guard = 0
    while len(idx) > 3 and guard < 10 * len(uv) ** 2:
        guard += 1
        n = len(idx)
        for k in range(n):
            a, b, c = idx[(k - 1) % n], idx[k], idx[(k + 1) % n]
            if cross(uv[a], uv[b], uv[c]) <= 0:
                continue
            if any(
                cross(uv[a], uv[b], uv[q]) >= 0 and cross(uv[b], uv[c], uv[q]) >= 0
                and cross(uv[c], uv[a], uv[q]) >= 0
                for q in idx if q not in (a, b, c)
            ):
                continue
            tris.append((a, b, c))
            del idx[k]
            break
        else:
            raise UserError("a face is not a simple polygon; fix or triangulate it in the mesh")
    tris.append(tuple(idx))  # type: ignore[arg-type]
    return tris


def _angle(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0]))


def _surface_pieces(disk: Disk, verts: np.ndarray, triangulate: str) -> tuple[list[tuple[int, ...]], list[int],
                                                                              list[np.ndarray]]:
    """The disk's faces as surface polygons (Section 5.2): (corners, the face each comes from,
    its canonical unfolding). Concave and non-planar faces are ear-clipped into triangles, and
    with triangulate="all" every face with more than three corners."""
    pieces: list[tuple[int, ...]] = []
    piece_face: list[int] = []
    piece_uv: list[np.ndarray] = []
    tri_uv = _unfold_triangles(verts, disk.faces)
    for f, face in enumerate(disk.faces):
        if len(face) == 3:
            pieces.append(tuple(face))
            piece_face.append(f)
            piece_uv.append(tri_uv[f])
            continue
        pts = verts[list(face)]
        uv = unfold_polygon(pts)
        angles = interior_angles(uv)
        if len(face) > 3 and (triangulate == "all" or (angles >= np.pi - 1e-12).any()
                              or not is_planar(pts)):
            for tri in _ear_clip(uv):
                pieces.append(tuple(face[t] for t in tri))
                piece_face.append(f)
                piece_uv.append(unfold_polygon(verts[[face[t] for t in tri]]))
        else:
            pieces.append(tuple(face))
            piece_face.append(f)
            piece_uv.append(uv)
    return pieces, piece_face, piece_uv


@dataclass
class _Polygons:
    """The surface polygons and a digon per boundary half-edge (Section 5.1), their corners, and
    the corners of every half-edge's ends (of the working mesh's half-edges)."""

    kind: list[str]
    corners: list[tuple[int, ...]]
    uv: list[np.ndarray]
    element: list[int]
    digon_of_he: np.ndarray  # the digon of each boundary half-edge, -1 for the others
    boundary_he: np.ndarray
    corner_start: np.ndarray
    corner_vertex: np.ndarray
    corner_poly: np.ndarray
    corner_uv: np.ndarray
    he_corner: np.ndarray  # the corner of each half-edge's start in its face
    he_to_corner: np.ndarray  # ... of its end

    @staticmethod
    def of(topo: Topology, verts: np.ndarray, pieces, piece_face, piece_uv, mesh_edge) -> "_Polygons":
        he = topo.he
        n_face = len(pieces)
        boundary_he = np.flatnonzero(topo.he_twin < 0)
        kind = ["surface"] * n_face + ["digon"] * len(boundary_he)
        corners: list[tuple[int, ...]] = list(pieces)
        uv: list[np.ndarray] = list(piece_uv)
        element = list(piece_face)
        digon_of_he = np.full(len(he.he_face), -1, dtype=np.int64)
        for k, h in enumerate(boundary_he.tolist()):
            a, b = int(he.he_from[h]), int(he.he_to[h])
            length = float(np.linalg.norm(verts[a] - verts[b]))
            corners.append((b, a))
            uv.append(np.array([[0.0, 0.0], [length, 0.0]]))
            element.append(mesh_edge(a, b))
            digon_of_he[h] = n_face + k
        sizes = np.array([len(c) for c in corners], dtype=np.int64)
        corner_start = np.concatenate([[0], np.cumsum(sizes)])
        corner_vertex = np.array([v for c in corners for v in c], dtype=np.int64)
        corner_poly = np.repeat(np.arange(len(corners)), sizes)
        # the face pieces' corners follow the pieces, so a half-edge's corners are found by its side
        he_corner = corner_start[he.he_face] + he.he_side
        he_to_corner = corner_start[he.he_face] + (he.he_side + 1) % he.face_sizes[he.he_face]
        return _Polygons(kind, corners, uv, element, digon_of_he, boundary_he, corner_start, corner_vertex,
                         corner_poly, np.concatenate(uv, axis=0), he_corner, he_to_corner)

    def digon_corner(self, d: int, v: int) -> int:
        """The corner of digon d at vertex v."""
        s = self.corner_start[d]
        return int(s if self.corner_vertex[s] == v else s + 1)

    def alphas(self) -> np.ndarray:
        """The interior angle at every corner (interior_angles of each polygon, all at once)."""
        start, uv = self.corner_start, self.corner_uv
        local = np.arange(len(self.corner_vertex)) - start[self.corner_poly]
        size = np.diff(start)[self.corner_poly]
        to_next = uv[start[self.corner_poly] + (local + 1) % size] - uv
        to_prev = uv[start[self.corner_poly] + (local - 1) % size] - uv
        return (np.arctan2(to_prev[:, 1], to_prev[:, 0]) - np.arctan2(to_next[:, 1], to_next[:, 0])) % (2 * np.pi)


@dataclass
class _Molecules:
    """The molecules (one per edge of the working mesh, then one per boundary vertex), as lists,
    and which molecule each edge and each boundary vertex has."""

    kind: list[int] = field(default_factory=list)
    i: list[int] = field(default_factory=list)
    j: list[int] = field(default_factory=list)
    edge: list[int] = field(default_factory=list)
    p: list[tuple[int, int]] = field(default_factory=list)
    ci: list[tuple[int, int]] = field(default_factory=list)
    cj: list[tuple[int, int]] = field(default_factory=list)
    of_edge: np.ndarray | None = None
    of_boundary_vertex: dict[int, int] = field(default_factory=dict)
    he_in: dict[int, int] = field(default_factory=dict)  # boundary vertex -> the boundary half-edge entering it
    he_out: dict[int, int] = field(default_factory=dict)  # ... leaving it

    def add(self, kind: int, i: int, j: int, edge: int, p: tuple[int, int], ci: tuple[int, int],
            cj: tuple[int, int]) -> None:
        for rows, value in ((self.kind, kind), (self.i, i), (self.j, j), (self.edge, edge), (self.p, p),
                            (self.ci, ci), (self.cj, cj)):
            rows.append(value)

    @staticmethod
    def of(topo: Topology, polys: _Polygons, mesh_edge) -> "_Molecules":
        he = topo.he
        mols = _Molecules(of_edge=np.full(topo.n_edges, -1, dtype=np.int64))
        edges = topo.edges
        for e in range(topo.n_edges):
            h_fwd, h_back = topo.edge_halfedges[e]  # i -> j and j -> i with i = edges[e, 0]
            i, j = int(edges[e, 0]), int(edges[e, 1])
            if h_fwd >= 0 and h_back >= 0:
                kind = KIND_INTERIOR
                p0, p1 = int(he.he_face[h_back]), int(he.he_face[h_fwd])
                ci = (int(polys.he_to_corner[h_back]), int(polys.he_corner[h_fwd]))
                cj = (int(polys.he_corner[h_back]), int(polys.he_to_corner[h_fwd]))
            else:
                kind = KIND_BOUNDARY_EDGE
                h = h_fwd if h_fwd >= 0 else h_back
                i, j = int(he.he_from[h]), int(he.he_to[h])  # the face runs i -> j
                d = int(polys.digon_of_he[h])
                p0, p1 = d, int(he.he_face[h])
                ci = (polys.digon_corner(d, i), int(polys.he_corner[h]))
                cj = (polys.digon_corner(d, j), int(polys.he_to_corner[h]))
            mols.of_edge[e] = len(mols.kind)
            mols.add(kind, i, j, mesh_edge(i, j), (p0, p1), ci, cj)
        # boundary molecules: between the digon of the boundary half-edge entering i and leaving i
        mols.he_in = {int(he.he_to[h]): int(h) for h in polys.boundary_he}
        mols.he_out = {int(he.he_from[h]): int(h) for h in polys.boundary_he}
        for v in sorted(mols.he_out):
            d_in, d_out = int(polys.digon_of_he[mols.he_in[v]]), int(polys.digon_of_he[mols.he_out[v]])
            c0, c1 = polys.digon_corner(d_in, v), polys.digon_corner(d_out, v)
            far0 = int(polys.corner_start[d_in] + (1 - (c0 - polys.corner_start[d_in])))
            far1 = int(polys.corner_start[d_out] + (1 - (c1 - polys.corner_start[d_out])))
            mols.of_boundary_vertex[v] = len(mols.kind)
            mols.add(KIND_BOUNDARY, v, -1, -1, (d_in, d_out), (c0, c1), (far0, far1))
        return mols


@dataclass
class _Fans:
    """Around each vertex, counter-clockwise: the polygon corners and the molecule after each,
    with the sign of its theta seen from the vertex (MoleculeMesh's fan_* arrays), and which
    vertices are on the boundary."""

    start: list[int]
    corner: list[int]
    alpha: list[float]
    mol: list[int]
    sign: list[int]
    boundary: np.ndarray

    @staticmethod
    def of(topo: Topology, polys: _Polygons, mols: _Molecules, n_vert: int) -> "_Fans":
        he = topo.he
        alpha = polys.alphas().tolist()
        he_corner = polys.he_corner.tolist()
        mol_i = mols.i
        fans = _Fans([0], [], [], [], [], np.zeros(n_vert, dtype=bool))

        def add(corner: int, angle: float, m: int, sign: int) -> None:
            fans.corner.append(corner)
            fans.alpha.append(angle)
            fans.mol.append(m)
            fans.sign.append(sign)

        for v, fan in enumerate(topo.vertex_fans):
            if not fan:
                raise UserError(f"disk vertex {v} is used by no face; remove unused vertices")
            on_boundary = v in mols.he_out
            fans.boundary[v] = on_boundary
            if on_boundary:
                m = int(mols.of_edge[he.he_edge[fan[0]]])
                add(polys.digon_corner(int(polys.digon_of_he[fan[0]]), v), 0.0, m, 1 if mol_i[m] == v else -1)
            for h in fan:
                m = int(mols.of_edge[he.he_edge[he.he_prev[h]]])
                add(he_corner[h], alpha[he_corner[h]], m, 1 if mol_i[m] == v else -1)
            if on_boundary:
                add(polys.digon_corner(int(polys.digon_of_he[mols.he_in[v]]), v), 0.0, mols.of_boundary_vertex[v], 1)
            fans.start.append(len(fans.corner))
        return fans


def build_molecules(disk: Disk, triangulate: str = "concave") -> MoleculeMesh:
    """Preprocess a Disk (Section 5): triangulation, digons, molecules and vertex fans.

    triangulate: "concave" (default: only concave polygons are split, convex ones such as quads
    stay whole) or "all" (every polygon with more than three corners is split)."""
    if triangulate not in ("concave", "all"):
        raise UserError(f"unknown triangulate option {triangulate!r}; use 'concave' or 'all'")
    verts = np.asarray(disk.vertices, dtype=float)
    pieces, piece_face, piece_uv = _surface_pieces(disk, verts, triangulate)
    topo = Topology(PolyMesh(verts, pieces))
    origin = np.asarray(disk.vertex_origin, dtype=np.int64)
    mesh_edge_index = disk.mesh.edge_index

    def mesh_edge(a: int, b: int) -> int:
        a, b = int(origin[a]), int(origin[b])
        return mesh_edge_index.get((a, b) if a < b else (b, a), -1)

    polys = _Polygons.of(topo, verts, pieces, piece_face, piece_uv, mesh_edge)
    mols = _Molecules.of(topo, polys, mesh_edge)
    fans = _Fans.of(topo, polys, mols, len(verts))
    mol_ci = np.array(mols.ci, dtype=np.int64).reshape(-1, 2)
    mol_cj = np.array(mols.cj, dtype=np.int64).reshape(-1, 2)
    leg = polys.corner_uv[mol_cj] - polys.corner_uv[mol_ci]  # (M, 2, 2)
    mol_len = np.linalg.norm(leg[:, 0, :], axis=1)
    mol_len[np.array(mols.kind) == KIND_BOUNDARY] = 0.0
    root_face = int(disk.root_face) if 0 <= int(disk.root_face) < len(disk.faces) else 0
    return MoleculeMesh(
        disk=disk,
        poly_kind=polys.kind,
        poly_element=np.array(polys.element, dtype=np.int64),
        poly_corners=polys.corners,
        poly_uv=polys.uv,
        corner_start=polys.corner_start,
        corner_vertex=polys.corner_vertex,
        corner_poly=polys.corner_poly,
        corner_uv=polys.corner_uv,
        mol_kind=np.array(mols.kind, dtype=np.int64),
        mol_i=np.array(mols.i, dtype=np.int64),
        mol_j=np.array(mols.j, dtype=np.int64),
        mol_edge=np.array(mols.edge, dtype=np.int64),
        mol_p=np.array(mols.p, dtype=np.int64).reshape(-1, 2),
        mol_ci=mol_ci,
        mol_cj=mol_cj,
        mol_len=mol_len,
        mol_leg=np.arctan2(leg[..., 1], leg[..., 0]),
        fan_start=np.array(fans.start, dtype=np.int64),
        fan_corner=np.array(fans.corner, dtype=np.int64),
        fan_alpha=np.array(fans.alpha, dtype=float),
        fan_mol=np.array(fans.mol, dtype=np.int64),
        fan_sign=np.array(fans.sign, dtype=float),
        vertex_boundary=fans.boundary,
        root_poly=piece_face.index(root_face),
        poly_on_outline=np.array([k == "digon" for k in polys.kind], dtype=bool),
    )

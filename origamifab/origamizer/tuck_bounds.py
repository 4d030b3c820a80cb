"""Where the tucks may go in the exact folded form (folded_form.fold_exact): the half-spaces that
hold tuck points behind the scaled mesh's surface.

Place in the pipeline: fold_exact builds them once per fold (tuck_half_spaces), again per solve
at saddles (sector_half_spaces: the face over each point seen along the joint axis), and in its
active-set rounds (outside_half_spaces: points that reach through a closed solid; TuckTriangles:
tuck faces that cross a mesh face near their molecule). Below every plane of a vertex's fan is
below the surface near it where that vertex is locally convex, or a saddle whose joint axis is
behind all of them (clear_fans); elsewhere only the face over a point tells.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..mesh.polymesh import PolyMesh
from ..mesh.topology import Topology
from ..pattern.crease_pattern import CreasePattern, FaceCorners, face_corners
from ..pattern.verify_folded import KnownWindings, crossing_pairs, fan_triangles, overlapping_boxes, surface_corners
from .lm_solver import HalfSpaces
from .rowwise import row_lengths
from .tuck_proxy import joint_axes


MARGIN_REL = 1e-3  # tuck points stay this far (x the mean mesh edge) behind the surface planes


def face_planes(mesh: PolyMesh, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(outward unit normal, normal . centroid) of every mesh face, scaled by `scale`."""
    V = mesh.vertices * scale
    normals, centroids = np.zeros((mesh.n_faces, 3)), np.zeros((mesh.n_faces, 3))
    sizes = np.fromiter(map(len, mesh.faces), dtype=np.int64, count=mesh.n_faces)
    for k in np.unique(sizes).tolist():  # the faces of k corners at once
        mine = np.flatnonzero(sizes == k)
        P = V[np.array([mesh.faces[f] for f in mine.tolist()], dtype=np.int64)]  # (faces, k, 3)
        n = np.cross(P[:, 1:-1] - P[:, :1], P[:, 2:] - P[:, :1]).sum(axis=1)  # area vector of each fan
        length = row_lengths(n)  # np.linalg.norm's, bit for bit
        normals[mine] = n / np.where(length > 0, length, 1.0)[:, None]
        centroids[mine] = P.mean(axis=1)
    return normals, np.einsum("ij,ij->i", normals, centroids)


def _triangle_distances(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """(n, t) distance from every point to every triangle (its interior or its sides)."""
    a, b, c = (tris[None, :, k] for k in range(3))
    p = points[:, None]
    n = np.cross(b - a, c - a)
    n = n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300)
    h = np.einsum("ntk,ntk->nt", p - a, n)
    q = p - h[..., None] * n
    inside = np.ones(h.shape, dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ntk,ntk->nt", np.cross(v - u, q - u), n) >= 0
    best = np.where(inside, np.abs(h), np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        d = v - u
        t = np.clip(np.einsum("ntk,ntk->nt", p - u, d) / np.maximum(np.einsum("ntk,ntk->nt", d, d), 1e-300), 0, 1)
        best = np.minimum(best, np.linalg.norm(p - (u + t[..., None] * d), axis=-1))
    return best


def outside_half_spaces(Y: np.ndarray, cls: np.ndarray, fixed_cls: np.ndarray, surface: ScaledSurface,
                        windings: KnownWindings) -> HalfSpaces | None:
    """For every free point outside the closed solid (winding number < 1/2, off the surface), the
    half-space behind the mesh face nearest to it; None when every point is inside. windings: the
    winding numbers against the surface's triangles, kept from the earlier rounds."""
    points = np.unique(cls[~fixed_cls[cls]])
    tris = windings.tris
    w = windings(Y[points])
    out = points[w < 0.5 - 1e-9]
    if len(out) == 0:
        return None
    dist = _triangle_distances(Y[out], tris)
    tri = np.argmin(dist, axis=1)
    edge = surface.edge
    far = dist[np.arange(len(out)), tri] > 1e-9 * edge
    if not far.any():
        return None
    faces = surface.tri_face[tri[far]]
    return HalfSpaces(out[far], surface.normals[faces], surface.offsets[faces] - MARGIN_REL * edge, edge)


@dataclass(frozen=True)
class TuckTriangles:
    """The tuck faces as triangles of vertex classes, and which mesh triangles (of
    ScaledSurface.tris) to test them for crossing: each tuck triangle with the triangles of the
    mesh faces near its molecule (those of the fans around its mesh vertex, or its edge's two
    ends, and the faces next to them): `ends`, the mesh vertices of each one's molecule (twice
    a vertex tuck's; -1 for none), and `near`, the sorted keys vertex * n_mesh + mesh triangle
    of each mesh vertex's near triangles (a few thousand keys, where the pairs are 1.4M on the
    bunny)."""

    tris: np.ndarray  # (t, 3) vertex classes
    ends: np.ndarray  # (t, 2) mesh vertices, -1 for none
    near: np.ndarray  # (p,) sorted keys
    n_mesh: int  # mesh triangles
    known: list = field(default_factory=list, compare=False)  # half_spaces' last: [positions of tris, crossings]

    @staticmethod
    def of(cp: CreasePattern, cls: np.ndarray, mesh: PolyMesh, surface: ScaledSurface,
           corners: FaceCorners | None = None) -> "TuckTriangles":
        """corners: face_corners(cp.faces), where the caller has them."""
        import scipy.sparse as sp

        tt, tt_face = fan_triangles(cp.faces, np.array(cp.face_kind) != "surface", corners)
        n_mesh = len(surface.tris)
        # each mesh vertex's near triangles: those of the faces around it and next to them (the
        # faces with a corner that shares a face with it), vertex by vertex, in order
        mf = face_corners(mesh.faces)
        incidence = sp.csr_matrix((np.ones(len(mf.vertex)), (mf.vertex, mf.face)), shape=(mesh.n_vertices, mesh.n_faces))
        v, f = ((incidence @ (incidence.T @ incidence)) > 0).tocoo().coords
        order = np.lexsort((f, v))
        v, f = v[order], f[order]
        first = np.searchsorted(surface.tri_face, np.arange(mesh.n_faces + 1))  # each face's triangles
        count = (first[1:] - first[:-1])[f]
        tri = np.repeat(first[f] - np.cumsum(count) + count, count) + np.arange(int(count.sum()))
        near = np.repeat(v.astype(np.int64), count) * n_mesh + tri
        # each tuck triangle's molecule, by its kind and element
        kinds = np.asarray(cp.face_kind)[tt_face]
        element = cp.element_array()[tt_face]
        ends = np.full((len(tt), 2), -1, dtype=np.int64)
        at_vertex = (kinds == "vertex-tuck") & (element >= 0) & (element < mesh.n_vertices)
        ends[at_vertex] = element[at_vertex, None]
        at_edge = (kinds == "edge-tuck") & (element >= 0)
        ends[at_edge] = mesh.edges[element[at_edge]]
        return TuckTriangles(cls[tt], ends, near, n_mesh)

    def half_spaces(self, Y: np.ndarray, fixed_cls: np.ndarray, surface: ScaledSurface) -> HalfSpaces:
        """For every tuck triangle that crosses a mesh face near its molecule (farther ones reach
        through the solid: the sinks' to mend), the half-space MARGIN_REL behind that face for
        each of its free points not already that far behind it. (The pairs whose boxes overlap
        first, then those of them that are near: 1.4M near pairs on the bunny, a few thousand
        overlapping. The crossings found are kept: the next call tests only the triangles with a
        point moved since, fold_exact's rounds solving a few groups again.)"""
        edge = surface.edge
        tol = 1e-9 * edge
        A, B = Y[self.tris], surface.vertices[surface.tris]
        if self.known:
            before, ta, mb = self.known
            test = np.flatnonzero((A != before).any(axis=(1, 2)))
            kept = ~np.isin(ta, test)
            ta_new, mb_new = self._crossing(A, B, test, tol)
            ta, mb = np.r_[ta[kept], ta_new], np.r_[mb[kept], mb_new]
        else:
            ta, mb = self._crossing(A, B, np.arange(len(A)), tol)
        self.known[:] = [A, ta, mb]
        rows = set()
        for t, m in zip(ta.tolist(), surface.tri_face[mb].tolist()):
            rows.update((c, m) for c in self.tris[t].tolist()
                        if not fixed_cls[c] and surface.normals[m] @ Y[c] > surface.offsets[m] - MARGIN_REL * edge)
        arr = np.array(sorted(rows), dtype=np.int64).reshape(-1, 2)
        return HalfSpaces(arr[:, 0], surface.normals[arr[:, 1]], surface.offsets[arr[:, 1]] - MARGIN_REL * edge, edge)

    def _crossing(self, A: np.ndarray, B: np.ndarray, test: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
        """(tuck triangle, mesh triangle) of the near pairs that cross, the tuck triangles among `test`."""
        At = A[test]
        ta, mb = overlapping_boxes(At.min(axis=1), At.max(axis=1), B.min(axis=1), B.max(axis=1), tol)
        ta = test[ta]
        near = np.zeros(len(ta), dtype=bool)
        if len(self.near):
            for v in self.ends[ta].T:  # near either end of the molecule
                keys = v * self.n_mesh + mb
                at = np.minimum(np.searchsorted(self.near, keys), len(self.near) - 1)
                near |= (v >= 0) & (self.near[at] == keys)
        k = np.flatnonzero(near)
        k = k[crossing_pairs(A, B, tol, ta[k], mb[k])]
        return ta[k], mb[k]


def edge_faces(mesh: PolyMesh) -> dict[int, list[int]]:
    """The mesh faces on every edge (PolyMesh.edges numbering)."""
    on_edge: dict[int, list[int]] = {}
    for f, face in enumerate(mesh.faces):
        for a, b in zip(face, face[1:] + face[:1]):
            on_edge.setdefault(mesh.edge_index[(min(a, b), max(a, b))], []).append(f)
    return on_edge


def clear_fans(mesh: PolyMesh, normals: np.ndarray, scale: float,
               axis: np.ndarray | None = None) -> tuple[list[list[int]], np.ndarray]:
    """For every mesh vertex, the faces around it where below all of their planes is below the
    surface near it (locally convex, or a saddle whose joint axis is behind them all; else
    none), and which vertices are locally convex (locally_convex). axis: the joint axes, where
    the caller has them."""
    around: list[list[int]] = [[] for _ in range(mesh.n_vertices)]
    for f, face in enumerate(mesh.faces):
        for v in face:
            around[v].append(f)
    convex = locally_convex(mesh, around, normals, scale)
    axis = joint_axes(Topology(mesh))[0] if axis is None else axis
    return [fan if fan and (convex[v] or (normals[fan] @ axis[v]).max() < 0) else []
            for v, fan in enumerate(around)], convex


def locally_convex(mesh: PolyMesh, around_vertex: list[list[int]], normals: np.ndarray, scale: float) -> np.ndarray:
    """True for a vertex whose faces all have every other corner of the fan behind their plane
    (near it the solid is the intersection of the faces' half-spaces)."""
    V = mesh.vertices * scale
    out = np.ones(mesh.n_vertices, dtype=bool)
    for i, faces in enumerate(around_vertex):
        ring = sorted({v for f in faces for v in mesh.faces[f]} - {i})
        if ring:
            h = (V[ring] - V[i]) @ normals[faces].T
            out[i] = bool((h <= 1e-9 * np.abs(V[ring] - V[i]).max()).all())
    return out


def tuck_half_spaces(cp: CreasePattern, mesh: PolyMesh, cls: np.ndarray, margin_rel: float = MARGIN_REL,
                     held: np.ndarray | None = None, start: np.ndarray | None = None,
                     surface: ScaledSurface | None = None,
                     corners: FaceCorners | None = None) -> tuple[HalfSpaces, np.ndarray, HalfSpaces, HalfSpaces]:
    """The half-spaces that keep each tuck point behind the surface near its element: a point of an
    edge tuck behind the planes of the faces on that edge, a point of a vertex tuck at a locally
    convex vertex behind the plane of every face around it (margin: `margin_rel` x the scaled
    mean edge). At a saddle or concave vertex those planes cut through the solid far off, so its
    tuck points are returned apart, as (class, vertex) rows, for sector_half_spaces, and with the
    cone: the half-spaces of every face around it where its joint axis is behind all of them
    (below every plane of the fan is below the surface there, but a tuck may need more room).
    Last, the ends: with `held` (classes that never move) and `start` (class positions), every
    other point of an edge tuck behind every face around the nearer end of its edge, where that
    vertex is convex or has a cone (a fin's crimped end, which can cross a face there). surface:
    the mesh scaled by the pattern's meshScale (ScaledSurface), and corners, face_corners(cp.faces),
    where the caller has them."""
    s = float(cp.mesh_scale)
    V = mesh.vertices * s
    normals, offsets = face_planes(mesh, s) if surface is None else (surface.normals, surface.offsets)
    around_vertex: list[list[int]] = [[] for _ in range(mesh.n_vertices)]
    for f, face in enumerate(mesh.faces):
        for v in face:
            around_vertex[v].append(f)
    on_edge = edge_faces(mesh)
    E = mesh.edges
    scale = float(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1).mean()) if len(E) else 1.0
    fixed_cls = np.zeros(len(cls), dtype=bool)
    fixed_cls[cls[surface_corners(cp)]] = True
    # non-empty at a convex vertex, and at a saddle: its cone
    clear, convex = clear_fans(mesh, normals, s, None if surface is None else surface.axis)
    fans, cones = face_corners(around_vertex), face_corners(clear)  # lists of faces, flattened
    edge_fans = face_corners([on_edge.get(e, []) for e in range(len(E))])
    # every free corner of a tuck face with a mesh element: its class, its face's kind and element
    fc = face_corners(cp.faces) if corners is None else corners
    corner_cls, face_of = cls[fc.vertex], fc.face
    element = cp.element_array()
    kinds = np.array(cp.face_kind, dtype=object)
    keep = ~fixed_cls[corner_cls] & (element[face_of] >= 0)
    c, el, kind = corner_cls[keep], element[face_of[keep]], kinds[face_of[keep]]
    at_vertex = (kind == "vertex-tuck") & (el < mesh.n_vertices)
    at_convex = at_vertex & convex[np.where(at_vertex, el, 0)]
    at_saddle = at_vertex & ~at_convex
    at_edge = kind == "edge-tuck"
    pairs = np.concatenate([_pairs(fans, c[at_convex], el[at_convex]), _pairs(edge_fans, c[at_edge], el[at_edge])])
    saddle = np.column_stack([c[at_saddle], el[at_saddle]])
    cone = _pairs(cones, c[at_saddle], el[at_saddle])
    ends = np.zeros((0, 2), dtype=np.int64)
    if held is not None and start is not None:  # each free point of an edge tuck behind the fan at the nearer end of its edge
        moving = at_edge & ~held[c]
        point, edge = c[moving], el[moving]
        a, b = E[edge, 0], E[edge, 1]
        to_a, to_b = start[point] - V[a], start[point] - V[b]
        nearer = np.where(np.sqrt(np.einsum("ij,ij->i", to_a, to_a)) <= np.sqrt(np.einsum("ij,ij->i", to_b, to_b)), a, b)
        ends = _pairs(cones, point, nearer)

    def rows(chosen: np.ndarray) -> HalfSpaces:
        arr = distinct_pairs(chosen)[0]
        return HalfSpaces(arr[:, 0], normals[arr[:, 1]], offsets[arr[:, 1]] - margin_rel * scale, scale)

    return rows(pairs), distinct_pairs(saddle)[0], rows(cone), rows(ends)


def distinct_pairs(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct (a, b) rows of `rows` (numbers >= 0) in order (a, then b), and the place
    of every row among them (np.unique(rows, axis=0, return_inverse=True), by integer keys:
    several times faster)."""
    rows = np.asarray(rows, dtype=np.int64).reshape(-1, 2)
    width = int(rows[:, 1].max(initial=0)) + 1
    keys, inverse = np.unique(rows[:, 0] * width + rows[:, 1], return_inverse=True)
    return np.column_stack([keys // width, keys % width]), inverse.ravel()


def _pairs(lists: FaceCorners, c: np.ndarray, key: np.ndarray) -> np.ndarray:
    """(c[k], every item of list key[k]) for every k, as rows; `lists` flattened by face_corners."""
    n = lists.size[key]
    at = np.repeat(lists.first[key] - (np.cumsum(n) - n), n) + np.arange(int(n.sum()))
    return np.column_stack([np.repeat(c, n), lists.vertex[at]])


@dataclass(frozen=True)
class ScaledSurface:
    """The scaled mesh as the half-space choices read it, built once per fold_exact: vertices,
    face planes, every vertex's fan (its faces, each one's side to the next corner and to the
    previous one, as arrays), the joint axes, the mean edge length and the faces' fan triangles."""

    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    fans: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]  # vertex -> (faces, next sides, previous sides)
    axis: np.ndarray  # (V, 3) tuck_proxy.joint_axes
    edge: float
    tris: np.ndarray  # (m, 3) mesh vertices of every face's fan triangles
    tri_face: np.ndarray  # (m,) the face of each

    @staticmethod
    def of(mesh: PolyMesh, scale: float, edge: float, axis: np.ndarray | None = None) -> "ScaledSurface":
        """axis: the joint axes where the caller has them (the solve's tuck proxy's)."""
        V = mesh.vertices * scale
        normals, offsets = face_planes(mesh, scale)
        corners: dict[int, list[tuple[int, np.ndarray, np.ndarray]]] = {}
        for f, face in enumerate(mesh.faces):
            for k, v in enumerate(face):
                corners.setdefault(v, []).append((f, V[face[(k + 1) % len(face)]] - V[v], V[face[k - 1]] - V[v]))
        fans = {v: (np.array([f for f, _, _ in c], dtype=np.int64), np.array([e for _, e, _ in c]),
                    np.array([e for _, _, e in c])) for v, c in corners.items()}
        tris = np.array([(face[0], face[k], face[k + 1]) for face in mesh.faces for k in range(1, len(face) - 1)],
                        dtype=np.int64).reshape(-1, 3)
        tri_face = np.array([f for f, face in enumerate(mesh.faces) for _ in range(len(face) - 2)], dtype=np.int64)
        axis = joint_axes(Topology(mesh))[0] if axis is None else axis
        return ScaledSurface(V, normals, offsets, fans, axis, edge, tris, tri_face)

    def over(self, i: int, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(faces around vertex i, (n, faces) mask): for each point of X (n, 3), the faces over it
        seen along the vertex's joint axis, those whose corner at i holds its direction (over
        none, the face it is most in front of)."""
        if i not in self.fans:
            return np.zeros(0, dtype=np.int64), np.zeros((len(X), 0), dtype=bool)
        faces, e_next, e_prev = self.fans[i]
        u = np.atleast_2d(X) - self.vertices[i]
        out = -self.axis[i]
        mask = ((_cross(e_next[None], u[:, None]) @ out >= 0) & (_cross(u[:, None], e_prev[None]) @ out >= 0))
        none = ~mask.any(axis=1)
        mask[none, np.argmax(u[none] @ self.normals[faces].T, axis=1)] = True
        return faces, mask

    def front_over(self, i: int, X: np.ndarray) -> np.ndarray:
        """How far each point of X (n, 3) is in front of the faces over it at vertex i (over)."""
        faces, mask = self.over(i, X)
        h = X @ self.normals[faces].T - self.offsets[faces]
        return np.where(mask, h, -np.inf).max(axis=1, initial=-np.inf)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """np.cross of (..., 3) arrays that broadcast, by the same arithmetic without its handling of
    axes (which cost ~40 us a call: ScaledSurface.over runs a thousand times a fold)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def sector_half_spaces(Y: np.ndarray, saddle: np.ndarray, surface: ScaledSurface,
                       margin_rel: float = MARGIN_REL) -> HalfSpaces:
    """For tuck points (class, vertex) at saddle or concave vertices: the half-space of the face
    around the vertex that lies over each point where it is now. Seen along the vertex's joint
    axis (tuck_proxy.joint_axes: every face of the fan faces away from it where its margin is
    positive) the fan is a height field, so the face over a point is the one whose corner holds
    the point's direction projected along the axis (ScaledSurface.over)."""
    if len(saddle) == 0:
        return HalfSpaces.none()
    row, face = [np.zeros(0, dtype=np.int64)], [np.zeros(0, dtype=np.int64)]  # (row of saddle, face)
    for i in np.unique(saddle[:, 1]).tolist():
        at = np.flatnonzero(saddle[:, 1] == i)
        faces, mask = surface.over(i, Y[saddle[at, 0]])
        k, j = np.nonzero(mask)
        row.append(at[k])
        face.append(faces[j])
    rows, faces = np.concatenate(row), np.concatenate(face)
    order = np.lexsort((faces, rows))
    point, face_of = saddle[rows[order], 0], faces[order]
    edge = surface.edge
    return HalfSpaces(point, surface.normals[face_of], surface.offsets[face_of] - margin_rel * edge, edge)

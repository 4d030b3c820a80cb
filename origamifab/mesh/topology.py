"""Half-edge adjacency of a PolyMesh: the connectivity that validate, cut and solve all walk.

Place in the pipeline: `load` builds a PolyMesh, `validate` checks it (using the raw half-edge
arrays of this module), and every later stage builds a `Topology` of the validated mesh to ask
which faces meet at an edge, how the faces fan around a vertex, where the boundary runs, and what
the surface's Euler characteristic and genus are.

Conventions:
- Half-edge h runs from `he_from[h]` to `he_to[h]` along side k of face `he_face[h]`
  (side k joins corner k to corner k+1); half-edges are numbered face by face in file order.
- Edges use PolyMesh.edges numbering (first appearance walking faces and sides in order).
- `edge_faces[e] = (left, right)`: `left` is the face in which the edge runs from
  `edges[e, 0]` to `edges[e, 1]` (the face on its left, outward normal up), `right` the face in
  which it runs back; -1 where there is none (a boundary edge has exactly one of the two).
- Fans are counter-clockwise seen from outside (outward normal up). A boundary vertex's fan
  starts at the face whose side leaving the vertex is on the boundary.

A Topology needs a consistently oriented mesh whose edges have at most two faces (what
`validate` delivers); `Topology(mesh)` raises ValueError otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from itertools import chain

import numpy as np

from .polymesh import PolyMesh


@dataclass(frozen=True)
class HalfEdges:
    """Flat half-edge arrays of a mesh, with no assumption about manifoldness or orientation."""

    face_sizes: np.ndarray  # (F,) corners per face
    face_start: np.ndarray  # (F,) index of each face's first half-edge
    he_face: np.ndarray  # (H,) face of each half-edge
    he_side: np.ndarray  # (H,) side index within its face
    he_from: np.ndarray  # (H,) start vertex
    he_to: np.ndarray  # (H,) end vertex
    he_edge: np.ndarray  # (H,) undirected edge index, PolyMesh.edges numbering
    n_edges: int

    @cached_property
    def he_prev(self) -> np.ndarray:
        """(H,) the half-edge before each one in its face."""
        side = self.he_side
        size = self.face_sizes[self.he_face]
        return self.face_start[self.he_face] + (side - 1) % size

    @cached_property
    def he_next(self) -> np.ndarray:
        """(H,) the half-edge after each one in its face."""
        side = self.he_side
        size = self.face_sizes[self.he_face]
        return self.face_start[self.he_face] + (side + 1) % size

    def edge_face_counts(self) -> np.ndarray:
        """(E,) how many faces use each undirected edge."""
        return np.bincount(self.he_edge, minlength=self.n_edges)


def half_edges(faces: tuple[tuple[int, ...], ...], n_vertices: int) -> HalfEdges:
    """Flatten `faces` into half-edge arrays; edges numbered as PolyMesh.edges numbers them."""
    sizes = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
    total = int(sizes.sum())
    he_from = np.fromiter(chain.from_iterable(faces), dtype=np.int64, count=total)
    start = np.zeros(len(faces), dtype=np.int64)
    if len(faces):
        start[1:] = np.cumsum(sizes)[:-1]
    he_face = np.repeat(np.arange(len(faces), dtype=np.int64), sizes)
    he_side = np.arange(total, dtype=np.int64) - start[he_face]
    he_to = he_from[start[he_face] + (he_side + 1) % sizes[he_face]]
    lo = np.minimum(he_from, he_to)
    hi = np.maximum(he_from, he_to)
    keys = lo * max(n_vertices, 1) + hi
    uniq, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    # Renumber unique edges by first appearance (np.unique sorts by key).
    order = np.argsort(first, kind="stable")
    rank = np.empty(len(uniq), dtype=np.int64)
    rank[order] = np.arange(len(uniq), dtype=np.int64)
    return HalfEdges(
        face_sizes=sizes,
        face_start=start,
        he_face=he_face,
        he_side=he_side,
        he_from=he_from,
        he_to=he_to,
        he_edge=rank[inverse.reshape(-1)],
        n_edges=len(uniq),
    )


def face_vector_areas(vertices: np.ndarray, he: HalfEdges) -> np.ndarray:
    """(F, 3) vector area of each polygon, 1/2 sum v_k x v_k+1 (its norm is the area of a planar
    polygon; its direction the polygon's normal, by the right-hand rule)."""
    if len(he.he_face) == 0:
        return np.zeros((0, 3))
    origin = vertices.mean(axis=0) if len(vertices) else np.zeros(3)
    a = vertices[he.he_from] - origin
    b = vertices[he.he_to] - origin
    return 0.5 * np.add.reduceat(np.cross(a, b), he.face_start, axis=0)


def connected_components(he: HalfEdges, n_faces: int) -> np.ndarray:
    """(F,) component label of every face, faces joined when they share an edge. Labels are
    0..c-1, the largest component first (ties: the one holding the lowest face index)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components as cc

    if n_faces == 0:
        return np.zeros(0, dtype=np.int64)
    # Link every half-edge's face to the first face seen on the same edge.
    first_face = np.full(he.n_edges, -1, dtype=np.int64)
    first_face[he.he_edge[::-1]] = he.he_face[::-1]
    rows = he.he_face
    cols = first_face[he.he_edge]
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n_faces, n_faces))
    count, labels = cc(graph, directed=False)
    sizes = np.bincount(labels, minlength=count)
    lowest = np.full(count, n_faces, dtype=np.int64)
    np.minimum.at(lowest, labels, np.arange(n_faces))
    order = np.lexsort((lowest, -sizes))
    relabel = np.empty(count, dtype=np.int64)
    relabel[order] = np.arange(count)
    return relabel[labels]


class Topology:
    """Adjacency, fans, boundary and invariants of a consistently oriented, edge-manifold mesh."""

    def __init__(self, mesh: PolyMesh) -> None:
        self.mesh = mesh
        he = half_edges(mesh.faces, mesh.n_vertices)
        self.he = he
        counts = he.edge_face_counts()
        if len(counts) and counts.max() > 2:
            raise ValueError("Topology needs every edge to have at most two faces; validate the mesh first")
        # The two half-edges of each edge: slot 0 runs low -> high vertex, slot 1 high -> low.
        slot = (he.he_from > he.he_to).astype(np.int64)
        edge_he = np.full((he.n_edges, 2), -1, dtype=np.int64)
        taken = np.zeros((he.n_edges, 2), dtype=np.int64)
        np.add.at(taken, (he.he_edge, slot), 1)
        if len(taken) and taken.max() > 1:
            raise ValueError("Topology needs consistently oriented faces; validate the mesh first")
        edge_he[he.he_edge, slot] = np.arange(len(he.he_edge))
        self.edge_halfedges = edge_he  # (E, 2) half-edge of each direction, -1 where none
        self.he_twin = edge_he[he.he_edge, 1 - slot]  # (H,) opposite half-edge, -1 on the boundary
        faces = np.where(edge_he >= 0, he.he_face[edge_he], -1)
        self.edge_faces = faces  # (E, 2): (left, right), see the module docstring

    # ----------------------------------------------------------------- sizes and simple maps
    @property
    def n_vertices(self) -> int:
        return self.mesh.n_vertices

    @property
    def n_edges(self) -> int:
        return self.he.n_edges

    @property
    def n_faces(self) -> int:
        return self.mesh.n_faces

    @cached_property
    def edges(self) -> np.ndarray:
        """(E, 2) undirected edges (i < j), PolyMesh.edges numbering."""
        e = np.zeros((self.n_edges, 2), dtype=np.int64)
        e[self.he.he_edge] = np.sort(np.stack([self.he.he_from, self.he.he_to], axis=1), axis=1)
        return e

    @cached_property
    def face_edges(self) -> tuple[tuple[int, ...], ...]:
        """For each face, the edge index of each side (side k joins corner k to corner k+1)."""
        he = self.he
        flat = he.he_edge.tolist()
        return tuple(
            tuple(flat[s : s + n]) for s, n in zip(he.face_start.tolist(), he.face_sizes.tolist())
        )

    @cached_property
    def boundary_edge_mask(self) -> np.ndarray:
        """(E,) True for edges with only one face."""
        return (self.edge_halfedges < 0).any(axis=1)

    @cached_property
    def boundary_vertex_mask(self) -> np.ndarray:
        """(V,) True for vertices on a boundary edge."""
        mask = np.zeros(self.n_vertices, dtype=bool)
        mask[self.edges[self.boundary_edge_mask].ravel()] = True
        return mask

    def is_boundary_vertex(self, v: int) -> bool:
        return bool(self.boundary_vertex_mask[v])

    @property
    def closed(self) -> bool:
        """True when no edge is a boundary edge."""
        return not bool(self.boundary_edge_mask.any())

    # ----------------------------------------------------------------- vertex fans
    @cached_property
    def _vertex_outgoing(self) -> tuple[np.ndarray, np.ndarray]:
        """Half-edges grouped by start vertex: (order, start) with order[start[v]:start[v+1]]."""
        order = np.argsort(self.he.he_from, kind="stable")
        start = np.searchsorted(self.he.he_from[order], np.arange(self.n_vertices + 1))
        return order, start

    @cached_property
    def he_rotate(self) -> np.ndarray:
        """(H,) for half-edge h leaving v, the next half-edge leaving v counter-clockwise:
        twin(prev(h)); -1 where that side is on the boundary."""
        return self.he_twin[self.he.he_prev]

    @cached_property
    def vertex_fan_groups(self) -> tuple[tuple[tuple[int, ...], ...], ...]:
        """For each vertex, every fan of outgoing half-edges at it, each counter-clockwise seen
        from outside; a fan that reaches the boundary starts at its half-edge on the boundary.
        A manifold vertex has exactly one fan (validate reports the others)."""
        order, start = self._vertex_outgoing
        order_l = order.tolist()
        start_l = start.tolist()
        twin = self.he_twin.tolist()
        rotate = self.he_rotate.tolist()
        groups: list[tuple[tuple[int, ...], ...]] = []
        for v in range(self.n_vertices):
            out = order_l[start_l[v] : start_l[v + 1]]
            # Fans reaching the boundary start where the side leaving v has no twin; the rest
            # are closed cycles, which may start anywhere.
            starts = [h for h in out if twin[h] < 0] + out
            seen: set[int] = set()
            fans = []
            for first in starts:
                if first in seen:
                    continue
                fan = [first]
                h = rotate[first]
                while h >= 0 and h != first:
                    fan.append(h)
                    h = rotate[h]
                seen.update(fan)
                fans.append(tuple(fan))
            groups.append(tuple(fans))
        return tuple(groups)

    @cached_property
    def nonmanifold_vertices(self) -> tuple[int, ...]:
        """Vertices whose faces form more than one fan."""
        return tuple(v for v, fans in enumerate(self.vertex_fan_groups) if len(fans) > 1)

    @cached_property
    def vertex_fans(self) -> tuple[tuple[int, ...], ...]:
        """For each vertex, its outgoing half-edges counter-clockwise seen from outside; a boundary
        vertex's fan starts at the half-edge on the boundary. Raises ValueError at a vertex whose
        faces do not form one fan (validate reports those first)."""
        if self.nonmanifold_vertices:
            v = self.nonmanifold_vertices[0]
            raise ValueError(f"the faces around vertex {v} do not form one fan; validate the mesh first")
        return tuple(fans[0] if fans else () for fans in self.vertex_fan_groups)

    @cached_property
    def vertex_faces(self) -> tuple[tuple[int, ...], ...]:
        """For each vertex, its faces counter-clockwise seen from outside."""
        he_face = self.he.he_face.tolist()
        return tuple(tuple(he_face[h] for h in fan) for fan in self.vertex_fans)

    @cached_property
    def vertex_neighbors(self) -> tuple[tuple[int, ...], ...]:
        """For each vertex, its neighbours counter-clockwise seen from outside (k faces give k
        neighbours at an interior vertex, k + 1 at a boundary vertex)."""
        he_to = self.he.he_to.tolist()
        he_from = self.he.he_from.tolist()
        prev = self.he.he_prev.tolist()
        rotate = self.he_rotate.tolist()
        result = []
        for fan in self.vertex_fans:
            nbrs = [he_to[h] for h in fan]
            if fan and rotate[fan[-1]] < 0:
                nbrs.append(he_from[prev[fan[-1]]])
            result.append(tuple(nbrs))
        return tuple(result)

    # ----------------------------------------------------------------- boundary and invariants
    @cached_property
    def boundary_loops(self) -> tuple[tuple[int, ...], ...]:
        """Boundary loops as vertex cycles, each running the way its faces run (face on the left,
        outward normal up); loops are ordered by their lowest boundary half-edge."""
        he = self.he
        boundary_he = np.flatnonzero(self.he_twin < 0)
        nxt = {int(he.he_from[h]): int(he.he_to[h]) for h in boundary_he}
        if len(nxt) != len(boundary_he):
            raise ValueError("a vertex has two boundary edges leaving it; validate the mesh first")
        loops = []
        seen: set[int] = set()
        for h in boundary_he.tolist():
            v0 = int(he.he_from[h])
            if v0 in seen:
                continue
            loop = [v0]
            seen.add(v0)
            v = nxt[v0]
            while v != v0:
                loop.append(v)
                seen.add(v)
                v = nxt[v]
            loops.append(tuple(loop))
        return tuple(loops)

    @cached_property
    def face_components(self) -> np.ndarray:
        """(F,) component label per face (0 the largest; see connected_components)."""
        return connected_components(self.he, self.n_faces)

    @property
    def n_components(self) -> int:
        return int(self.face_components.max()) + 1 if self.n_faces else 0

    @property
    def n_used_vertices(self) -> int:
        return int(np.count_nonzero(np.bincount(self.he.he_from, minlength=self.n_vertices)))

    @property
    def euler(self) -> int:
        """Euler characteristic V - E + F (counting only vertices that some face uses)."""
        return self.n_used_vertices - self.n_edges + self.n_faces

    @property
    def genus(self) -> int:
        """Total genus of the (orientable) surface: (2c - chi - b) / 2 over its c components."""
        g2 = 2 * self.n_components - self.euler - len(self.boundary_loops)
        return g2 // 2

    # ----------------------------------------------------------------- geometry
    @cached_property
    def face_vector_areas(self) -> np.ndarray:
        """(F, 3) vector area per face (normal times area for a planar polygon)."""
        return face_vector_areas(self.mesh.vertices, self.he)

    @cached_property
    def face_areas(self) -> np.ndarray:
        """(F,) area per face (the norm of its vector area; exact for planar polygons)."""
        return np.linalg.norm(self.face_vector_areas, axis=1)

    @property
    def area(self) -> float:
        return float(self.face_areas.sum())

    @property
    def bbox(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(min corner, max corner) of the used vertices."""
        used = self.mesh.vertices[np.unique(self.he.he_from)] if self.n_faces else self.mesh.vertices
        if len(used) == 0:
            return ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        lo, hi = used.min(axis=0), used.max(axis=0)
        return (tuple(float(x) for x in lo), tuple(float(x) for x in hi))  # type: ignore[return-value]

    @cached_property
    def face_size_histogram(self) -> dict[int, int]:
        """{corners: number of faces}, sorted by corner count."""
        sizes, counts = np.unique(self.he.face_sizes, return_counts=True)
        return {int(s): int(c) for s, c in zip(sizes, counts)}

"""Cut stage: PolyMesh -> Disk, the polygonal schema of the paper's Sections 2.2.1 and 8.1.

Place in the pipeline: `load` gives a validated PolyMesh; `cut` cuts it along mesh edges into one
topological disk; `solve` lays the disk's faces out on the sheet.

How the automatic cut is built (the paper floods a tree from a root face and keeps the
complement; we keep that skeleton but steer it towards efficient patterns, Sections 9.1 and 10:
boundaries through sharp vertices give better patterns):

1. Terminals: interior vertices whose angle defect (Gauss curvature) exceeds `sharp_threshold`,
   the `sharp_count` sharpest of them (a closed genus-0 surface always takes at least two), plus
   every boundary loop and every component of the user's cut edges.
2. A Steiner tree joins the terminals (repeatedly connect the nearest unconnected terminal to the
   tree by a shortest path; boundary loops count as single nodes so that no path runs from a loop
   back to itself), or with `chains` unbranched paths from the boundary through them. Edge costs
   are lengths, discounted at sharp vertices and raised near the root face, so that cuts run
   through sharp vertices and away from the middle of the sheet.
3. Tree-cotree: the Steiner tree is grown to a shortest-path spanning tree; a dual spanning tree
   is taken over the remaining edges, keeping the edges with the longest loops (Erickson and
   Whittlesey's greedy system of loops), so that the edges left over close the shortest loops
   around the handles. The complement of the dual tree cuts the surface into a disk.
4. Simplification (Section 8.1): branches that end at a non-terminal vertex are glued back, and
   jags (a face whose sides but one lie on the cut) are straightened where that shortens the cut.

No one setting gives the most efficient pattern on every mesh; `candidate_cuts` returns the cuts
of several settings and cut_search.search_cuts keeps the one the solver does best with.

The user steers it with the root face, extra cut edges (joined to the rest of the boundary by
shortest paths, as in Section 8.1) or a cut file, which replaces the automatic terminals: its
edges are the cut, completed only as far as the topology requires. Vertex indices are 0-based.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import UserError
from .disk import Disk
from .polymesh import PolyMesh
from .ties import TIE, rounded
from .topology import Topology

SHARP_THRESHOLD = 0.5  # radians of angle defect above which an interior vertex is "sharp"
SHARP_COUNT = 8  # at most this many sharp vertices are put on the cut
CURVATURE_WEIGHT = 3.0  # how strongly edge costs are discounted at sharp vertices
ROOT_WEIGHT = 3.0  # how strongly edge costs are raised near a user-chosen root face
# A closed surface needs a cut of at least two edges: a slit along one edge would leave a disk
# whose boundary is a digon, two edges between the same two vertices.
MIN_CLOSED_CUT = 2


_EDGE_TEXT = re.compile(r"(\d+)\s*(?:-|,|\s)\s*(\d+)")


@dataclass(frozen=True)
class CutEdge:
    """A cut edge given by the user, with where it came from (for error messages)."""

    i: int
    j: int
    source: str  # e.g. "--cut 3-7" or "cuts.txt line 4"


# --------------------------------------------------------------------------- user cut edges
def parse_cut_edge(text: str, source: str) -> CutEdge | None:
    """Parse one "I-J" or "I J" (0-based vertex indices); None for a blank or comment line."""
    body = text.split("#", 1)[0].strip()
    if not body:
        return None
    match = _EDGE_TEXT.fullmatch(body)
    if match is None:
        raise UserError(
            f"{source}: cannot read {body!r} as a cut edge; write two 0-based vertex indices as I-J or I J"
        )
    return CutEdge(int(match[1]), int(match[2]), source)


def read_cut_file(path: str | Path) -> list[CutEdge]:
    """Read a cut file: one edge "I-J" or "I J" per line, '#' starts a comment."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise UserError(f"cannot read cut file {path}: {exc.strerror or exc}; check the path") from exc
    except UnicodeDecodeError as exc:
        raise UserError(f"cut file {path} is not text; give one I-J edge per line") from exc
    edges = []
    for number, line in enumerate(text.splitlines(), start=1):
        edge = parse_cut_edge(line, f"{path} line {number}")
        if edge is not None:
            edges.append(edge)
    return edges


def format_cut_file(disk: Disk) -> str:
    """The disk's cut edges in the cut-file format (re-reading it reproduces the cut)."""
    lines = [f"# cut edges of {disk.mesh.name or 'mesh'}: 0-based vertex indices, one edge per line"]
    lines += [f"{i}-{j}" for i, j in disk.cut_edges]
    return "\n".join(lines) + "\n"


def as_cut_edges(cuts: Iterable[object]) -> list[CutEdge]:
    edges = []
    for item in cuts:
        if isinstance(item, CutEdge):
            edges.append(item)
        elif isinstance(item, str):
            edge = parse_cut_edge(item, f"--cut {item}")
            if edge is None:
                raise UserError(f"--cut {item!r} is empty; give an edge as I-J")
            edges.append(edge)
        else:
            i, j = item  # type: ignore[misc]
            edges.append(CutEdge(int(i), int(j), f"cut edge {int(i)}-{int(j)}"))
    return edges


def _user_edge_ids(mesh: PolyMesh, edges: Sequence[CutEdge]) -> list[int]:
    """Mesh edge index of every user cut edge; one UserError naming all that do not exist."""
    bad = []
    ids = []
    n = mesh.n_vertices
    for edge in edges:
        key = (min(edge.i, edge.j), max(edge.i, edge.j))
        k = mesh.edge_index.get(key)
        if k is None:
            why = f"vertex {max(edge.i, edge.j)} does not exist" if max(edge.i, edge.j) >= n else "no face has it"
            bad.append(f"{edge.i}-{edge.j} ({edge.source}: {why})")
        else:
            ids.append(k)
    if bad:
        shown = ", ".join(bad[:5]) + (f" and {len(bad) - 5} more" if len(bad) > 5 else "")
        raise UserError(
            f"not an edge of the mesh: {shown}; a cut edge is a side of a face, given by its two vertex indices (0-based, 0..{n - 1})"
        )
    return ids


# --------------------------------------------------------------------------- geometry
def angle_defects(topo: Topology) -> np.ndarray:
    """(V,) angle defect per vertex: 2*pi - sum of corner angles inside, pi - sum on the boundary
    (the discrete Gauss curvature and geodesic curvature), rounded to TIE."""
    he = topo.he
    verts = topo.mesh.vertices
    a = verts[he.he_to] - verts[he.he_from]
    b = verts[he.he_from[he.he_prev]] - verts[he.he_from]
    cross = np.linalg.norm(np.cross(a, b), axis=1)
    angle = np.arctan2(cross, np.einsum("ij,ij->i", a, b))
    total = np.bincount(he.he_from, weights=angle, minlength=topo.n_vertices)
    full = np.where(topo.boundary_vertex_mask, math.pi, 2 * math.pi)
    return rounded(full - total, TIE)


class _UnionFind:
    def __init__(self, n: int) -> None:
        self.parent = list(range(n))

    def find(self, x: int) -> int:
        parent = self.parent
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    def union(self, a: int, b: int) -> bool:
        ra, rb = self.find(a), self.find(b)
        if ra == rb:
            return False
        self.parent[ra] = rb
        return True


# --------------------------------------------------------------------------- the cut graph
@dataclass
class _Graph:
    """The edge graph with every boundary loop contracted to one node."""

    node: np.ndarray  # (V,) node of each mesh vertex (loop nodes are V + loop index)
    n_nodes: int
    matrix: object  # scipy csr matrix of min cost between nodes
    pair_edge: dict[tuple[int, int], int]  # (node a, node b) -> cheapest mesh edge joining them


def _contracted_graph(topo: Topology, cost: np.ndarray) -> _Graph:
    """The interior edges as a graph on vertices and boundary loops, weighted by `cost`."""
    from scipy.sparse import csr_matrix

    nv = topo.n_vertices
    node = np.arange(nv, dtype=np.int64)
    for k, loop in enumerate(topo.boundary_loops):
        node[list(loop)] = nv + k
    n_nodes = nv + len(topo.boundary_loops)
    interior = np.flatnonzero(~topo.boundary_edge_mask)
    a = node[topo.edges[interior, 0]]
    b = node[topo.edges[interior, 1]]
    keep = a != b
    interior, a, b = interior[keep], a[keep], b[keep]
    pair_edge: dict[tuple[int, int], int] = {}
    for e, x, y in zip(interior.tolist(), a.tolist(), b.tolist()):
        key = (x, y) if x < y else (y, x)
        old = pair_edge.get(key)
        if old is None or cost[e] < cost[old]:
            pair_edge[key] = e
    rows = np.array([k[0] for k in pair_edge] + [k[1] for k in pair_edge], dtype=np.int64)
    cols = np.array([k[1] for k in pair_edge] + [k[0] for k in pair_edge], dtype=np.int64)
    data = np.tile(cost[np.array(list(pair_edge.values()), dtype=np.int64)], 2) if pair_edge else np.zeros(0)
    matrix = csr_matrix((data, (rows, cols)), shape=(n_nodes, n_nodes))
    return _Graph(node, n_nodes, matrix, pair_edge)


def _walk_back(graph: _Graph, pred: np.ndarray, target: int, in_tree: np.ndarray) -> tuple[list[int], int]:
    """Mesh edges on the shortest path from the tree to `target`, marking its nodes in the tree;
    also the tree node the path starts from."""
    edges = []
    x = target
    while not in_tree[x]:
        in_tree[x] = True
        p = int(pred[x])
        if p < 0:
            break
        edges.append(graph.pair_edge[(p, x) if p < x else (x, p)])
        x = p
    return edges, x


def _without(matrix, blocked: np.ndarray):
    """The graph with the blocked nodes' edges removed."""
    from scipy.sparse import diags

    keep = diags((~blocked).astype(float))
    result = (keep @ matrix @ keep).tocsr()
    result.eliminate_zeros()
    return result


def _steiner_tree(
    graph: _Graph, groups: list[set[int]], n_bases: int, chains: bool = False
) -> tuple[set[int], np.ndarray]:
    """Join the terminal groups (node sets) by shortest paths, nearest first; the first `n_bases`
    groups are bases (boundary loops, the user's cuts), the rest single vertices. With `chains`
    a vertex is joined only to a base or to the free end of a chain, and the paths avoid the
    chains already laid, so that the sharp vertices are strung on unbranched paths. Returns the
    mesh edges added and the in-tree mask of nodes."""
    from scipy.sparse.csgraph import dijkstra

    in_tree = np.zeros(graph.n_nodes, dtype=bool)
    added: set[int] = set()
    if not groups:
        return added, in_tree
    base = np.zeros(graph.n_nodes, dtype=bool)
    ends = np.zeros(graph.n_nodes, dtype=np.int64)  # free chain ends at each node
    first = list(groups[0])
    in_tree[first] = True
    if n_bases:
        base[first] = True
    else:
        ends[first] = 2  # a chain of one vertex has two free ends
    remaining = list(enumerate(groups))[1:]
    while remaining:
        remaining = [(k, g) for k, g in remaining if not in_tree[list(g)].any()]
        if not remaining:
            break
        for restricted in ((True, False) if chains else (False,)):
            if restricted:
                sources = base | (ends > 0)
                matrix = _without(graph.matrix, in_tree & ~sources)
            else:
                sources, matrix = in_tree, graph.matrix
            dist = dijkstra(matrix, indices=np.flatnonzero(sources), min_only=True, return_predecessors=True)
            dist, pred = dist[0], dist[1]
            best, best_node, best_group = math.inf, -1, -1
            for k, g in remaining:
                for x in g:
                    if dist[x] < best:
                        best, best_node, best_group = float(dist[x]), x, k
            if best_node >= 0:
                break
        if best_node < 0:
            raise UserError("the mesh falls apart into pieces that share no edge; give one connected surface")
        path, start = _walk_back(graph, pred, best_node, in_tree)
        added.update(path)
        group = list(groups[best_group])
        in_tree[group] = True
        if not base[start] and ends[start] > 0:
            ends[start] -= 1
        if best_group < n_bases:
            base[group] = True
        else:
            ends[group] = 1
    return added, in_tree


def _spanning_extension(graph: _Graph, in_tree: np.ndarray, base: int) -> tuple[set[int], np.ndarray]:
    """Grow the tree to a shortest-path spanning tree. Returns the extra edges and the distance of
    every node from the tree."""
    from scipy.sparse.csgraph import dijkstra

    if not in_tree.any():
        in_tree = in_tree.copy()
        in_tree[base] = True
    sources = np.flatnonzero(in_tree)
    dist, pred = dijkstra(graph.matrix, indices=sources, min_only=True, return_predecessors=True)[:2]
    extra = set()
    for x in np.flatnonzero(~in_tree & (pred >= 0)).tolist():
        p = int(pred[x])
        extra.add(graph.pair_edge[(p, x) if p < x else (x, p)])
    return extra, np.where(np.isfinite(dist), dist, 0.0)


def _dual_tree_complement(topo: Topology, tree: set[int], sigma: np.ndarray) -> set[int]:
    """Interior edges outside `tree` that a maximum dual spanning tree (by `sigma`) leaves out."""
    uf = _UnionFind(topo.n_faces)
    left_over = set()
    interior = np.flatnonzero(~topo.boundary_edge_mask)
    free = np.array([e for e in interior.tolist() if e not in tree], dtype=np.int64)
    order = free[np.argsort(-sigma[free], kind="stable")] if len(free) else free
    for e in order.tolist():
        f, g = topo.edge_faces[e]
        if not uf.union(int(f), int(g)):
            left_over.add(e)
    return left_over


def _separating_edges(topo: Topology, forced: set[int]) -> list[int]:
    """Forced edges whose two faces end up in different pieces when all of `forced` is cut."""
    uf = _UnionFind(topo.n_faces)
    for e in np.flatnonzero(~topo.boundary_edge_mask).tolist():
        if e not in forced:
            f, g = topo.edge_faces[e]
            uf.union(int(f), int(g))
    return sorted(e for e in forced if uf.find(int(topo.edge_faces[e][0])) != uf.find(int(topo.edge_faces[e][1])))


class _CutGraph:
    """The set of cut edges with per-vertex degree (cut plus boundary edges), for simplifying."""

    def __init__(self, topo: Topology, cut: set[int], fixed: set[int], protected: np.ndarray, cost: np.ndarray):
        self.topo = topo
        self.cut = set(cut)
        self.fixed = fixed  # user edges: never removed
        self.protected = protected  # (V,) vertices that must stay on the cut
        self.cost = cost
        edges = topo.edges
        self.incident: list[list[int]] = [[] for _ in range(topo.n_vertices)]
        for e, (i, j) in enumerate(edges.tolist()):
            self.incident[i].append(e)
            self.incident[j].append(e)
        self.degree = np.zeros(topo.n_vertices, dtype=np.int64)
        on = topo.boundary_edge_mask.copy()
        on[list(self.cut)] = True
        np.add.at(self.degree, edges[on].ravel(), 1)

    def _is_on(self, e: int) -> bool:
        return e in self.cut or bool(self.topo.boundary_edge_mask[e])

    def prune(self) -> None:
        """Glue back branches that end at a vertex that need not be on the cut."""
        topo = self.topo
        edges = topo.edges
        stack = [v for v in np.flatnonzero(self.degree == 1).tolist()]
        while stack:
            v = stack.pop()
            if self.degree[v] != 1 or self.protected[v] or topo.boundary_vertex_mask[v]:
                continue
            e = next(e for e in self.incident[v] if e in self.cut)
            if e in self.fixed or (topo.closed and len(self.cut) <= MIN_CLOSED_CUT):
                continue
            self.cut.discard(e)
            i, j = edges[e]
            self.degree[i] -= 1
            self.degree[j] -= 1
            other = int(j if i == v else i)
            if self.degree[other] == 1:
                stack.append(other)

    def straighten(self) -> bool:
        """Remove jags: a face all of whose sides but one are cut, where the chain of cut sides
        passes only through vertices that need not be on the cut, is moved across to the other
        side of the cut when its uncut side is cheaper than the chain (Figure 19). Returns
        whether anything changed."""
        topo = self.topo
        changed = False
        for f, sides in enumerate(topo.face_edges):
            uncut = [k for k, e in enumerate(sides) if not self._is_on(e)]
            if len(uncut) != 1:
                continue
            k = uncut[0]
            chain = [sides[(k + m) % len(sides)] for m in range(1, len(sides))]
            if any(e in self.fixed or topo.boundary_edge_mask[e] for e in chain):
                continue
            face = topo.mesh.faces[f]
            inner = [face[(k + m) % len(face)] for m in range(2, len(face))]
            if any(self.degree[v] != 2 or self.protected[v] or topo.boundary_vertex_mask[v] for v in inner):
                continue
            if self.cost[sides[k]] >= self.cost[chain].sum() * (1 - 1e-9):
                continue
            if topo.closed and len(self.cut) - len(chain) + 1 < MIN_CLOSED_CUT:
                continue
            for e in chain:
                self.cut.discard(e)
            self.cut.add(sides[k])
            self.degree[inner] = 0
            changed = True
        return changed


# --------------------------------------------------------------------------- the disk
def build_disk(mesh: PolyMesh, topo: Topology, cut_edges: Iterable[int], root: int | None = None) -> Disk:
    """Cut `mesh` along the given interior edges and return the Disk (vertices split per fan
    wedge). Raises AssertionError if the result is not a topological disk."""
    cut = np.zeros(topo.n_edges, dtype=bool)
    cut[list(cut_edges)] = True
    on = cut | topo.boundary_edge_mask
    he = topo.he
    he_vertex = np.full(len(he.he_from), -1, dtype=np.int64)  # disk vertex at each half-edge's start
    origin: list[int] = []
    for v, fan in enumerate(topo.vertex_fans):
        # fan[k] leaves v along the edge it shares with fan[k - 1]: a cut there starts a wedge.
        fan = list(fan)
        starts = [k for k, h in enumerate(fan) if on[he.he_edge[h]]]
        if starts:
            fan = fan[starts[0] :] + fan[: starts[0]]
        for k, h in enumerate(fan):
            if k == 0 or on[he.he_edge[h]]:
                origin.append(v)
            he_vertex[h] = len(origin) - 1
    vertex_origin = np.array(origin, dtype=np.int64)
    faces = tuple(
        tuple(int(x) for x in he_vertex[s : s + n]) for s, n in zip(he.face_start.tolist(), he.face_sizes.tolist())
    )
    vertices = mesh.vertices[vertex_origin] if len(vertex_origin) else np.zeros((0, 3))
    disk_topo = Topology(PolyMesh(vertices, faces))
    loops = disk_topo.boundary_loops
    assert disk_topo.n_components == 1 and disk_topo.euler == 1 and len(loops) == 1, (
        f"cut did not give a disk: euler {disk_topo.euler}, {len(loops)} boundary loops"
    )
    if root is None:
        root = _middle_face(disk_topo)
    edges = topo.edges
    cut_pairs = tuple((int(edges[e, 0]), int(edges[e, 1])) for e in np.flatnonzero(cut).tolist())
    return Disk(
        mesh=mesh,
        vertices=vertices,
        faces=faces,
        vertex_origin=vertex_origin,
        cut_edges=cut_pairs,
        root_face=int(root),
        boundary=tuple(int(v) for v in loops[0]),
    )


def _middle_face(disk_topo: Topology) -> int:
    """The face farthest (in steps across uncut edges) from the disk's boundary; ties go to the
    largest face."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    n = disk_topo.n_faces
    ef = disk_topo.edge_faces
    inner = (ef >= 0).all(axis=1)
    graph = coo_matrix((np.ones(int(inner.sum())), (ef[inner, 0], ef[inner, 1])), shape=(n, n)).tocsr()
    sources = np.unique(ef[~inner].max(axis=1))
    dist = dijkstra(graph, directed=False, indices=sources, min_only=True, unweighted=True)
    dist = np.where(np.isfinite(dist), dist, 0.0)
    areas = disk_topo.face_areas
    areas = rounded(areas, TIE * max(float(areas.max()), 1e-300))
    return int(np.lexsort((-areas, -dist))[0])


# --------------------------------------------------------------------------- the cut stage
def _topology(mesh: PolyMesh) -> Topology:
    try:
        topo = Topology(mesh)
        topo.vertex_fans  # noqa: B018 - raises if a vertex is not one fan
    except ValueError as exc:
        raise UserError(f"cannot cut {mesh.name or 'the mesh'}: {exc}") from exc
    if mesh.n_faces == 0:
        raise UserError("the mesh has no faces; give a polygon mesh")
    if topo.n_components != 1:
        raise UserError(
            f"the mesh has {topo.n_components} separate pieces; origamize one connected surface at a time"
        )
    return topo


def _edge_costs(topo: Topology, defect: np.ndarray, root: int | None, curvature_weight: float) -> np.ndarray:
    """Cost of cutting along each edge: its length, discounted at sharp vertices (positive angle
    defect) and raised near the root face; rounded to TIE of the longest edge."""
    edges = topo.edges
    verts = topo.mesh.vertices
    length = np.linalg.norm(verts[edges[:, 1]] - verts[edges[:, 0]], axis=1)
    length = np.maximum(length, 1e-9 * max(float(length.max()), 1e-300))  # well above TIE
    sharp = np.clip(np.where(topo.boundary_vertex_mask | ~_used(topo), 0.0, defect), 0.0, None)
    scale = float(sharp.max()) if sharp.max() > 0 else 1.0
    s = sharp / scale
    cost = length / (1.0 + curvature_weight * 0.5 * (s[edges[:, 0]] + s[edges[:, 1]]))
    if root is not None:
        hops = _face_hops(topo, root)
        ef = topo.edge_faces
        edge_hops = np.where(ef >= 0, hops[np.maximum(ef, 0)], np.inf).min(axis=1)
        radius = max(float(hops.max()) / 2.0, 1.0)
        cost = cost * (1.0 + ROOT_WEIGHT * np.clip(1.0 - edge_hops / radius, 0.0, None))
    return rounded(cost, TIE * float(length.max()))


def _face_hops(topo: Topology, root: int) -> np.ndarray:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    ef = topo.edge_faces
    inner = (ef >= 0).all(axis=1)
    n = topo.n_faces
    graph = coo_matrix((np.ones(int(inner.sum())), (ef[inner, 0], ef[inner, 1])), shape=(n, n)).tocsr()
    dist = dijkstra(graph, directed=False, indices=root, unweighted=True)
    return np.where(np.isfinite(dist), dist, 0.0)


def _through_vertices(topo: Topology, through: Iterable[int]) -> list[int]:
    """The interior vertices of `through` (boundary vertices are on the cut already); a
    UserError names any that do not exist."""
    wanted = [int(v) for v in through]
    used = _used(topo)
    bad = [v for v in wanted if not (0 <= v < topo.n_vertices and used[v])]
    if bad:
        raise UserError(
            f"no such vertex to cut through: {', '.join(map(str, bad[:8]))}; vertices are 0..{topo.n_vertices - 1}"
        )
    return [v for v in dict.fromkeys(wanted) if not topo.boundary_vertex_mask[v]]


def _used(topo: Topology) -> np.ndarray:
    """(V,) True for vertices that some face uses."""
    return np.bincount(topo.he.he_from, minlength=topo.n_vertices) > 0


def _sharp_terminals(topo: Topology, defect: np.ndarray, count: int, threshold: float, closed_genus0: bool) -> list[int]:
    interior = np.flatnonzero(~topo.boundary_vertex_mask & _used(topo))
    order = interior[np.argsort(-defect[interior], kind="stable")]
    chosen = [int(v) for v in order[:count] if defect[v] > threshold]
    if closed_genus0 and len(chosen) < 2:
        chosen = [int(v) for v in order[: max(2, len(chosen))]]
    return chosen


def _root_face(mesh: PolyMesh, root: int | None) -> int | None:
    """The mesh face of a root given as a file face number (the first piece of a split face)."""
    if root is None:
        return None
    n_file = mesh.n_faces if mesh.face_origin is None else max(mesh.face_origin) + 1
    matches = [f for f in range(mesh.n_faces) if mesh.file_face(f) == int(root)]
    if not matches:
        raise UserError(f"root face {root} does not exist; faces are numbered 0..{n_file - 1} as in the file")
    return matches[0]


def _base_node(topo: Topology, graph: _Graph, defect: np.ndarray, sharp: list[int], root: int | None) -> int:
    """Where the loops around the handles meet when nothing else is on the cut: the sharpest
    vertex, or with a root face given, the vertex farthest from it."""
    from scipy.sparse.csgraph import dijkstra

    if sharp:
        return int(graph.node[sharp[0]])
    if root is None:
        return int(graph.node[int(np.argmax(np.where(_used(topo), defect, -np.inf)))])
    dist = dijkstra(graph.matrix, directed=False, indices=graph.node[list(topo.mesh.faces[root])], min_only=True)
    return int(np.argmax(np.where(np.isfinite(dist), dist, -1.0)))


def cut(
    mesh: PolyMesh,
    root: int | None = None,
    cuts: Iterable[object] = (),
    cut_file: str | Path | None = None,
    force: bool = False,
    *,
    through: Iterable[int] = (),
    sharp_count: int = SHARP_COUNT,
    sharp_threshold: float = SHARP_THRESHOLD,
    saddle_threshold: float | None = None,
    curvature_weight: float = CURVATURE_WEIGHT,
    chains: bool = False,
    given: Iterable[object] | None = None,
) -> Disk:
    """Cut `mesh` into one topological disk along mesh edges.

    root: the face to place near the middle of the sheet, numbered as in the input file
      (PolyMesh.file_face; default: the face farthest from the cut); the automatic cut keeps away
      from it. cuts: extra cut edges, as (i, j) pairs or "I-J" strings
      (0-based vertex indices), added to the automatic cut and joined to the rest of the boundary
      by shortest paths. cut_file: a file of cut edges that replaces the automatic choice of sharp
      vertices (its edges are kept as given, completed only as the topology needs: joined to
      each other and to the boundary, loops round every handle, and on a closed surface at
      least two edges). force: cut a
      mesh that is already a disk (through its sharp vertices). sharp_count, sharp_threshold: how
      many interior vertices, with at least how much angle defect (radians), the cut runs through.
      through: vertices the cut must pass through (joined to the rest by shortest paths), e.g.
      where the solver asks for a cut. saddle_threshold: also run the cut through interior
      vertices whose angle defect is below minus this (saddles), up to sharp_count of them.
      curvature_weight: how much cheaper a cut through sharp vertices is than its length says.
      chains: string the sharp vertices on unbranched paths (from the boundary, or one path on a
      closed surface) instead of joining them by a branching tree. given: cut edges that replace
      the automatic choice as a cut file's do (cut_search tries such edge sets).
    """
    topo = _topology(mesh)
    root = _root_face(mesh, root)
    user = as_cut_edges(cuts)
    from_file = read_cut_file(cut_file) if cut_file is not None else as_cut_edges(given or ())
    user_ids = set(_user_edge_ids(mesh, user + from_file))
    user_ids = {e for e in user_ids if not topo.boundary_edge_mask[e]}  # already on the boundary
    through_ids = _through_vertices(topo, through)

    is_disk = len(topo.boundary_loops) == 1 and topo.genus == 0
    if is_disk and not user_ids and not through_ids and not force:
        return build_disk(mesh, topo, (), root)

    separating = _separating_edges(topo, user_ids)
    if separating:
        shown = ", ".join(f"{a}-{b}" for a, b in topo.edges[separating[:6]].tolist())
        raise UserError(
            f"the cut edges close a loop that splits the mesh into pieces (through {shown}); leave out one of them"
        )

    defect = angle_defects(topo)
    sharp = _sharp_vertices(topo, defect, through_ids, user_ids, cut_file is not None or given is not None,
                            sharp_count, sharp_threshold, saddle_threshold)
    cost = _edge_costs(topo, defect, root, curvature_weight)
    graph = _contracted_graph(topo, cost)
    groups = _terminal_groups(topo, graph, user_ids)
    n_bases = len(groups)
    steiner, in_tree = _steiner_tree(graph, groups + [{v} for v in sharp], n_bases, chains)
    forced = steiner | user_ids
    for e in user_ids:  # every node a user edge touches is in the tree
        in_tree[graph.node[topo.edges[e]]] = True
    extension, dist = _spanning_extension(graph, in_tree, _base_node(topo, graph, defect, sharp, root))
    tree = forced | extension
    dnode = dist[graph.node]
    sigma = dnode[topo.edges[:, 0]] + dnode[topo.edges[:, 1]] + cost
    left_over = _dual_tree_complement(topo, tree, sigma)

    protected = np.zeros(topo.n_vertices, dtype=bool)
    protected[sharp] = True
    graph_cut = _CutGraph(topo, tree | left_over, user_ids, protected, cost)
    graph_cut.prune()
    while graph_cut.straighten():
        graph_cut.prune()
    return build_disk(mesh, topo, sorted(graph_cut.cut), root)


def _terminal_groups(topo: Topology, graph: _Graph, user_ids: set[int]) -> list[set[int]]:
    """The groups of nodes of the contracted graph that the Steiner tree joins before the sharp
    vertices: every boundary loop (node n_vertices + k) with the user's edges that touch it, then
    each other component of the user's edges."""
    uf = _UnionFind(graph.n_nodes)
    for e in user_ids:
        uf.union(int(graph.node[topo.edges[e, 0]]), int(graph.node[topo.edges[e, 1]]))
    comps: dict[int, set[int]] = {}
    for e in user_ids:
        for v in topo.edges[e]:
            x = int(graph.node[v])
            comps.setdefault(uf.find(x), set()).add(x)
    nv = topo.n_vertices
    groups = [{nv + k} for k in range(len(topo.boundary_loops))]
    loop_roots = {uf.find(nv + k) for k in range(len(topo.boundary_loops))}
    for r, comp in comps.items():
        if r in loop_roots:
            for g in groups:
                if uf.find(next(iter(g))) == r:
                    g.update(comp)
                    break
        else:
            groups.append(comp)
    return groups


def _sharp_vertices(topo: Topology, defect: np.ndarray, through_ids: list[int], user_ids: set[int], given: bool,
                    sharp_count: int, sharp_threshold: float, saddle_threshold: float | None) -> list[int]:
    """The vertices the cut runs through: `through_ids`, then the sharp ones (cut's sharp_count
    and thresholds). With given edges (a cut file, cut_search's sets) none, except on a closed
    genus-0 surface with no edges of the user's: two, so that it opens."""
    closed_genus0 = topo.closed and topo.genus == 0
    if given:
        sharp = [] if (user_ids or not closed_genus0) else _sharp_terminals(topo, defect, 2, math.inf, True)
    else:
        sharp = _sharp_terminals(topo, defect, sharp_count, sharp_threshold, closed_genus0)
        if saddle_threshold is not None:
            sharp += _sharp_terminals(topo, -defect, sharp_count, saddle_threshold, False)
    return list(dict.fromkeys(through_ids + sharp))


# Settings that candidate_cuts tries, in order (the default first). No one setting is best on
# every mesh: on the examples and the random convex hulls of tests/bench/bench_cut.py each wins
# somewhere, and solving them all and keeping the best roughly doubles the mean efficiency of the
# default alone.
CANDIDATE_SETTINGS: tuple[dict, ...] = (
    {},
    {"force": True, "sharp_count": 4},
    {"force": True, "sharp_count": SHARP_COUNT, "chains": True},
    {"force": True, "sharp_count": 4, "chains": True},
    {"force": True, "sharp_count": 2},
    {"force": True, "sharp_count": SHARP_COUNT},
    {"force": True, "sharp_count": 16, "sharp_threshold": 0.3},
    {"force": True, "sharp_count": SHARP_COUNT, "saddle_threshold": 0.5},
    # the most curved vertices however little: on a finely tessellated smooth surface (an
    # icosphere of 320 faces, a capsule) no vertex passes SHARP_THRESHOLD, every setting above
    # gives the same two-edge slit, and no layout fits it
    {"force": True, "sharp_count": SHARP_COUNT, "sharp_threshold": 0.0},
    {"force": True, "sharp_count": 16, "sharp_threshold": 0.0},
)


def candidate_cuts(mesh: PolyMesh, n: int = 4, root: int | None = None) -> list[Disk]:
    """Up to `n` different disks for `mesh`, the default cut first, then cuts through more or
    fewer sharp vertices, on chains or trees (a disk-shaped mesh also gets cut ones), so that a
    caller can solve each and keep the most efficient pattern (see cut_search.search_cuts)."""
    found: list[Disk] = []
    seen: set[tuple[tuple[int, int], ...]] = set()
    for settings in CANDIDATE_SETTINGS:
        if len(found) >= n:
            break
        disk = cut(mesh, root=root, **settings)
        if disk.cut_edges not in seen:
            seen.add(disk.cut_edges)
            found.append(disk)
    return found

"""The cut stage: every result is a topological disk covering the mesh once, cut along mesh
edges, with vertices split per face fan; user cuts, cut files and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from origamifab.errors import UserError
from origamifab.mesh.cut import angle_defects, cut, format_cut_file
from origamifab.mesh.disk import Disk
from origamifab.mesh.polymesh import PolyMesh
from origamifab.mesh.topology import Topology


# --------------------------------------------------------------------------- meshes
def from_trimesh(tm: trimesh.Trimesh, name: str = "") -> PolyMesh:
    return PolyMesh(np.asarray(tm.vertices), [tuple(int(i) for i in f) for f in tm.faces], name=name)


def cube_quads() -> PolyMesh:
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return PolyMesh(v, faces, name="cube")


def octahedron() -> PolyMesh:
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
    faces = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    return PolyMesh(v, faces, name="octahedron")


def tetrahedron() -> PolyMesh:
    v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=float)
    faces = [(0, 1, 2), (0, 2, 3), (0, 3, 1), (1, 3, 2)]
    return PolyMesh(v, faces, name="tetrahedron")


def torus(n_u: int = 16, n_v: int = 8, big: float = 1.0, small: float = 0.35) -> PolyMesh:
    """A quad torus, faces counter-clockwise seen from outside."""
    verts = []
    for i in range(n_u):
        u = 2 * math.pi * i / n_u
        for j in range(n_v):
            w = 2 * math.pi * j / n_v
            r = big + small * math.cos(w)
            verts.append((r * math.cos(u), r * math.sin(u), small * math.sin(w)))
    idx = lambda i, j: (i % n_u) * n_v + (j % n_v)  # noqa: E731
    faces = [(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)) for i in range(n_u) for j in range(n_v)]
    return PolyMesh(np.array(verts), faces, name="torus")


def voxel_slab(mask: np.ndarray, name: str) -> PolyMesh:
    """The closed quad surface of a one-voxel-thick slab over the True cells of a 2D mask; each
    hole in the mask adds a handle (two holes: a double torus)."""
    filled = np.zeros((mask.shape[0] + 2, mask.shape[1] + 2, 3), dtype=bool)
    filled[1:-1, 1:-1, 1] = mask
    index: dict[tuple[int, int, int], int] = {}

    def vid(p: tuple[int, int, int]) -> int:
        return index.setdefault(p, len(index))

    faces = []
    for cell in zip(*np.nonzero(filled)):
        c = np.array(cell)
        for axis in range(3):
            for sign in (-1, 1):
                n = c.copy()
                n[axis] += sign
                if filled[tuple(n)]:
                    continue
                a, b = [k for k in range(3) if k != axis]
                base = c.copy()
                base[axis] += 1 if sign > 0 else 0
                corners = []
                for da, db in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = base.copy()
                    p[a] += da
                    p[b] += db
                    corners.append(tuple(int(x) for x in p))
                # (a, b, axis) right-handed? then (0,0),(1,0),(1,1),(0,1) is ccw about +axis
                right = (a, b, axis) in ((0, 1, 2), (1, 2, 0), (2, 0, 1))
                if right != (sign > 0):
                    corners.reverse()
                faces.append(tuple(vid(p) for p in corners))
    verts = np.zeros((len(index), 3))
    for p, k in index.items():
        verts[k] = p
    return PolyMesh(verts, faces, name=name)


def double_torus() -> PolyMesh:
    mask = np.ones((3, 5), dtype=bool)
    mask[1, 1] = mask[1, 3] = False
    return voxel_slab(mask, "double torus")


def annulus(n_r: int = 2, n_t: int = 12) -> PolyMesh:
    verts = [
        ((1 + i / n_r) * math.cos(2 * math.pi * j / n_t), (1 + i / n_r) * math.sin(2 * math.pi * j / n_t), 0.0)
        for i in range(n_r + 1)
        for j in range(n_t)
    ]
    idx = lambda i, j: i * n_t + j % n_t  # noqa: E731
    # radially out, then counter-clockwise: the normal is +z
    faces = [(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)) for i in range(n_r) for j in range(n_t)]
    return PolyMesh(np.array(verts), faces, name="annulus")


def drop_faces(mesh: PolyMesh, drop: set[int], name: str) -> PolyMesh:
    kept = [f for k, f in enumerate(mesh.faces) if k not in drop]
    used = sorted({v for f in kept for v in f})
    new = {v: k for k, v in enumerate(used)}
    return PolyMesh(mesh.vertices[used], [tuple(new[v] for v in f) for f in kept], name=name)


def sphere_with_holes(n_holes: int = 3) -> PolyMesh:
    ico = from_trimesh(trimesh.creation.icosphere(subdivisions=2))
    centres = [np.array(d, dtype=float) for d in ((1, 0, 0), (-0.5, 0.8, 0), (-0.5, -0.8, 0.1), (0, 0, 1))][:n_holes]
    drop = set()
    for c in centres:
        v = int(np.argmax(ico.vertices @ c))
        drop |= {k for k, f in enumerate(ico.faces) if v in f}
    return drop_faces(ico, drop, f"sphere with {n_holes} holes")


def cap() -> PolyMesh:
    """A spherical cap: a disk with curvature (sharp nowhere)."""
    ico = from_trimesh(trimesh.creation.icosphere(subdivisions=2))
    drop = {k for k, f in enumerate(ico.faces) if ico.vertices[list(f), 2].mean() < -0.2}
    return drop_faces(ico, drop, "cap")


def pyramid_disk() -> PolyMesh:
    """A flat square grid with one raised, sharp interior vertex: a disk."""
    n = 4
    verts = np.array([(i, j, 0.0) for i in range(n + 1) for j in range(n + 1)])
    verts[2 * (n + 1) + 2, 2] = 2.5
    idx = lambda i, j: i * (n + 1) + j  # noqa: E731
    faces = [(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)) for i in range(n) for j in range(n)]
    return PolyMesh(verts, faces, name="pyramid")


# --------------------------------------------------------------------------- the property check
def check_disk(mesh: PolyMesh, disk: Disk) -> None:
    """Everything a Disk promises, checked from the mesh and the disk alone."""
    topo = Topology(mesh)
    assert disk.mesh is mesh
    assert len(disk.faces) == mesh.n_faces
    origin = np.asarray(disk.vertex_origin)
    for df, mf in zip(disk.faces, mesh.faces):
        assert tuple(int(origin[v]) for v in df) == mf  # each face present once, same order
    np.testing.assert_array_equal(disk.vertices, mesh.vertices[origin])
    assert sorted({v for f in disk.faces for v in f}) == list(range(len(origin)))  # no unused copies
    dtopo = Topology(PolyMesh(disk.vertices, disk.faces))
    assert dtopo.n_components == 1 and dtopo.euler == 1 and len(dtopo.boundary_loops) == 1
    # The boundary runs with the faces on its left.
    directed = {(f[k], f[(k + 1) % len(f)]) for f in disk.faces for k in range(len(f))}
    loop = disk.boundary
    assert len(set(loop)) == len(loop)
    for a, b in zip(loop, loop[1:] + loop[:1]):
        assert (a, b) in directed and (b, a) not in directed
    # Every mesh edge is interior in the disk, or cut, or on the mesh boundary.
    cut_set = set(disk.cut_edges)
    assert all(i < j for i, j in cut_set) and len(cut_set) == len(disk.cut_edges)
    disk_pairs: dict[tuple[int, int], set[tuple[int, int]]] = {}
    for a, b in directed:
        key = (int(origin[a]), int(origin[b]))
        key = key if key[0] < key[1] else key[::-1]
        disk_pairs.setdefault(key, set()).add((min(a, b), max(a, b)))
    for e, (i, j) in enumerate(topo.edges.tolist()):
        copies = disk_pairs[(i, j)]
        if topo.boundary_edge_mask[e]:
            assert (i, j) not in cut_set and len(copies) == 1
        elif (i, j) in cut_set:
            assert len(copies) == 2  # the two sides of a cut are different disk edges
        else:
            assert len(copies) == 1  # glued: one disk edge with two faces
    n_boundary = int(topo.boundary_edge_mask.sum())
    assert len(loop) == n_boundary + 2 * len(cut_set)
    # Copies per mesh vertex: one per wedge of its fan between cut/boundary edges.
    cut_degree = np.zeros(mesh.n_vertices, dtype=int)
    for i, j in cut_set:
        cut_degree[[i, j]] += 1
    copies = np.bincount(origin, minlength=mesh.n_vertices)
    used = np.bincount(np.concatenate([np.array(f) for f in mesh.faces]), minlength=mesh.n_vertices) > 0
    expected = np.where(topo.boundary_vertex_mask, cut_degree + 1, np.maximum(cut_degree, 1))
    np.testing.assert_array_equal(copies[used], expected[used])
    assert 0 <= disk.root_face < mesh.n_faces


def cut_graph_leaves(mesh: PolyMesh, disk: Disk) -> list[int]:
    """Interior mesh vertices where exactly one cut edge ends (branch tips)."""
    topo = Topology(mesh)
    deg = np.zeros(mesh.n_vertices, dtype=int)
    for i, j in disk.cut_edges:
        deg[[i, j]] += 1
    return [v for v in np.flatnonzero(deg == 1).tolist() if not topo.boundary_vertex_mask[v]]


CLOSED_GENUS0 = {
    "cube-quads": cube_quads,
    "box-triangles": lambda: from_trimesh(trimesh.creation.box(), "box"),
    "octahedron": octahedron,
    "tetrahedron": tetrahedron,
    "icosphere": lambda: from_trimesh(trimesh.creation.icosphere(subdivisions=2), "icosphere"),
}


# --------------------------------------------------------------------------- closed surfaces
@pytest.mark.parametrize("name", sorted(CLOSED_GENUS0))
def test_closed_genus0_is_cut_along_a_tree(name):
    mesh = CLOSED_GENUS0[name]()
    disk = cut(mesh)
    check_disk(mesh, disk)
    cut_vertices = {v for e in disk.cut_edges for v in e}
    assert len(disk.cut_edges) >= 2
    assert len(cut_vertices) == len(disk.cut_edges) + 1  # connected and acyclic: a tree


def test_cube_cut_runs_through_every_corner():
    mesh = cube_quads()  # eight corners of defect pi/2: all sharp
    disk = cut(mesh)
    assert {v for e in disk.cut_edges for v in e} == set(range(8))
    # A tree's leaves are sharp corners only; no branch ends at a vertex of no interest.
    defect = angle_defects(Topology(mesh))
    assert all(defect[v] > 0.5 for v in cut_graph_leaves(mesh, disk))


def test_sharp_count_limits_the_terminals():
    mesh = from_trimesh(trimesh.creation.box(), "box")
    disk = cut(mesh, sharp_count=2)
    leaves = cut_graph_leaves(mesh, disk)
    assert len(leaves) == 2


def test_no_sharp_vertex_gives_a_path_between_the_two_sharpest():
    mesh = from_trimesh(trimesh.creation.icosphere(subdivisions=3), "ico3")
    disk = cut(mesh)  # every defect is far below the threshold
    check_disk(mesh, disk)
    defect = angle_defects(Topology(mesh))
    leaves = cut_graph_leaves(mesh, disk)
    assert len(leaves) == 2  # a path
    on_cut = sorted({v for e in disk.cut_edges for v in e})
    assert (defect[on_cut] == defect.max()).sum() >= 2  # through two of the sharpest vertices (they tie exactly)


@pytest.mark.parametrize("maker,genus", [(torus, 1), (lambda: torus(9, 5), 1), (double_torus, 2)])
def test_handles_are_cut_open(maker, genus):
    mesh = maker()
    assert Topology(mesh).genus == genus
    disk = cut(mesh)
    check_disk(mesh, disk)
    # Without sharp vertices the cut graph is only loops: no dangling branch is left.
    defect = angle_defects(Topology(mesh))
    leaves = [v for v in cut_graph_leaves(mesh, disk) if defect[v] <= 0.5]
    assert leaves == []
    cut_vertices = {v for e in disk.cut_edges for v in e}
    assert len(cut_vertices) - len(disk.cut_edges) == 1 - 2 * genus  # Euler characteristic of the cut graph


def test_torus_loops_are_short():
    mesh = torus(24, 8)
    disk = cut(mesh)
    # The greedy system of loops: one meridian (8 edges) and one longitude (24), nothing longer.
    assert len(disk.cut_edges) == 8 + 24


# --------------------------------------------------------------------------- boundaries
def test_annulus_is_cut_between_its_loops():
    mesh = annulus(3, 12)
    disk = cut(mesh)
    check_disk(mesh, disk)
    assert len(disk.cut_edges) == 3  # the radial path from the inner to the outer loop


@pytest.mark.parametrize("holes", [2, 3, 4])
def test_sphere_with_holes(holes):
    mesh = sphere_with_holes(holes)
    topo = Topology(mesh)
    assert len(topo.boundary_loops) == holes and topo.genus == 0
    disk = cut(mesh)
    check_disk(mesh, disk)
    assert cut_graph_leaves(mesh, disk) == []  # paths between loops only (no vertex is sharp)


def test_torus_with_a_hole():
    mesh = torus(12, 6)
    mesh = drop_faces(mesh, {0}, "holed torus")
    disk = cut(mesh)
    check_disk(mesh, disk)


def test_disk_is_not_cut_unless_asked():
    for mesh in (cap(), pyramid_disk()):
        disk = cut(mesh)
        check_disk(mesh, disk)
        assert disk.cut_edges == ()
        assert np.array_equal(disk.vertex_origin, np.arange(mesh.n_vertices))


def test_forced_cut_of_a_disk_reaches_its_sharp_vertex():
    mesh = pyramid_disk()
    apex = int(np.argmax(mesh.vertices[:, 2]))
    disk = cut(mesh, force=True)
    check_disk(mesh, disk)
    assert disk.cut_edges and cut_graph_leaves(mesh, disk) == [apex]
    # The path from the boundary is a shortest one: the apex is two steps from the boundary.
    assert len(disk.cut_edges) == 2


def test_open_mesh_cuts_reach_sharp_interior_vertices():
    mesh = sphere_with_holes(2)
    verts = mesh.vertices.copy()
    topo = Topology(mesh)
    interior = np.flatnonzero(~topo.boundary_vertex_mask)
    tip = int(interior[np.argmax(verts[interior, 2])])
    verts[tip] *= 1.8  # a spike
    spiky = PolyMesh(verts, mesh.faces)
    disk = cut(spiky)
    check_disk(spiky, disk)
    assert tip in {v for e in disk.cut_edges for v in e}
    assert tip not in {v for e in cut(spiky, sharp_count=0).cut_edges for v in e}


# --------------------------------------------------------------------------- the root face
def test_default_root_is_away_from_the_cut():
    mesh = from_trimesh(trimesh.creation.icosphere(subdivisions=3), "ico3")
    disk = cut(mesh)
    cut_vertices = {v for e in disk.cut_edges for v in e}
    assert not cut_vertices & set(mesh.faces[disk.root_face])
    # It is the farthest face: the centroid is roughly opposite the cut.
    centre = mesh.vertices[list(mesh.faces[disk.root_face])].mean(axis=0)
    cut_centre = mesh.vertices[sorted(cut_vertices)].mean(axis=0)
    assert np.dot(centre, cut_centre) < 0


def test_user_root_keeps_the_cut_away():
    mesh = torus(16, 8)
    for root in (0, 70):
        disk = cut(mesh, root=root)
        check_disk(mesh, disk)
        assert disk.root_face == root
        cut_vertices = {v for e in disk.cut_edges for v in e}
        assert not cut_vertices & set(mesh.faces[root])


def test_bad_root_is_a_user_error():
    with pytest.raises(UserError, match="root face 99"):
        cut(cube_quads(), root=99)


# --------------------------------------------------------------------------- user cuts
def test_user_cut_is_added_and_joined_to_the_boundary():
    mesh = pyramid_disk()  # a disk: a user edge in the middle is joined to the boundary
    disk = cut(mesh, cuts=["7-8"])
    check_disk(mesh, disk)
    assert (7, 8) in disk.cut_edges
    cut_vertices = {v for e in disk.cut_edges for v in e}
    assert cut_vertices & set(np.flatnonzero(Topology(mesh).boundary_vertex_mask).tolist())


@pytest.mark.parametrize("spec", [["0 1"], [(1, 0)], ["0-1"], [" 1 - 0 "], ["0,1"]])
def test_user_cut_forms(spec):
    mesh = cube_quads()
    disk = cut(mesh, cuts=spec, sharp_count=0)
    check_disk(mesh, disk)
    assert (0, 1) in disk.cut_edges


def test_user_cuts_on_a_torus_are_kept():
    mesh = torus(12, 6)
    ring = [(i * 6, ((i + 1) % 12) * 6) for i in range(12)]  # a whole longitude
    disk = cut(mesh, cuts=ring)
    check_disk(mesh, disk)
    assert {tuple(sorted(e)) for e in ring} <= set(disk.cut_edges)


def test_bad_cut_edges_are_named():
    mesh = cube_quads()
    with pytest.raises(UserError, match=r"0-7 \(.*no face.*0-99 \(.*vertex 99 does not exist"):
        cut(mesh, cuts=["0-7", "0-1", "0-99"])  # 0-7 is a diagonal, 99 no vertex
    for text in ("a-b", "-1-2", "1--2", "1 2 3", "1-"):
        with pytest.raises(UserError, match="cannot read"):
            cut(mesh, cuts=[text])


def test_a_separating_loop_is_refused():
    mesh = octahedron()
    equator = ["0-2", "2-1", "1-3", "3-0"]
    with pytest.raises(UserError, match="splits the mesh"):
        cut(mesh, cuts=equator)


def test_cut_file_round_trip(tmp_path):
    mesh = double_torus()
    disk = cut(mesh, root=3)
    path = tmp_path / "cut.txt"
    path.write_text(format_cut_file(disk))
    again = cut(mesh, cut_file=path, root=3)
    check_disk(mesh, again)
    assert again.cut_edges == disk.cut_edges


def test_cut_file_is_the_cut(tmp_path):
    mesh = cube_quads()
    path = tmp_path / "cut.txt"
    path.write_text("# two edges\n0-1   # first\n\n1 3\n")
    disk = cut(mesh, cut_file=path)
    check_disk(mesh, disk)
    assert disk.cut_edges == ((0, 1), (1, 3))  # no automatic cuts through the other corners


def test_cut_file_errors_name_the_line(tmp_path):
    mesh = cube_quads()
    path = tmp_path / "cut.txt"
    path.write_text("0-1\n1-3-5\n")
    with pytest.raises(UserError, match=r"cut.txt line 2"):
        cut(mesh, cut_file=path)
    path.write_text("0-1\n\n0-6\n")
    with pytest.raises(UserError, match=r"0-6 \(.*cut.txt line 3"):
        cut(mesh, cut_file=path)
    with pytest.raises(UserError, match="cannot read cut file"):
        cut(mesh, cut_file=tmp_path / "missing.txt")


def test_disconnected_mesh_is_a_user_error():
    a = tetrahedron()
    both = PolyMesh(
        np.vstack([a.vertices, a.vertices + 5]), list(a.faces) + [tuple(v + 4 for v in f) for f in a.faces]
    )
    with pytest.raises(UserError, match="2 separate pieces"):
        cut(both)


# --------------------------------------------------------------------------- random meshes
def convex_hull_mesh(points: np.ndarray) -> PolyMesh:
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points)
    used = np.unique(hull.simplices)
    new = {int(v): k for k, v in enumerate(used)}
    centre = points[used].mean(axis=0)
    faces = []
    for tri in hull.simplices:
        a, b, c = points[tri]
        if np.dot(np.cross(b - a, c - a), a - centre) < 0:
            tri = tri[::-1]
        faces.append(tuple(new[int(v)] for v in tri))
    return PolyMesh(points[used], faces)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(4, 60),
    count=st.integers(0, 10),
    weight=st.floats(0, 10),
    use_root=st.booleans(),
)
def test_random_convex_hulls_become_disks(seed, n, count, weight, use_root):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, 3)) * np.array([1.0, 0.6, 0.3])
    try:
        mesh = convex_hull_mesh(points)
    except Exception:  # degenerate (flat) point sets
        assume(False)
    root = int(rng.integers(mesh.n_faces)) if use_root else None
    disk = cut(mesh, root=root, sharp_count=count, curvature_weight=weight)
    check_disk(mesh, disk)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_cuts=st.integers(1, 4), holes=st.integers(0, 2))
def test_random_user_cuts_on_a_torus(seed, n_cuts, holes):
    rng = np.random.default_rng(seed)
    mesh = torus(10, 6)
    drop: list[int] = []
    for f in rng.permutation(mesh.n_faces).tolist():  # holes that share no vertex (no pinch)
        if len(drop) < holes and not any(set(mesh.faces[f]) & set(mesh.faces[g]) for g in drop):
            drop.append(f)
    if drop:
        mesh = drop_faces(mesh, set(drop), "holed")
    edges = mesh.edges[rng.choice(len(mesh.edges), n_cuts, replace=False)]
    try:
        disk = cut(mesh, cuts=[tuple(e) for e in edges.tolist()])
    except UserError as exc:  # random edges may close a separating loop (only with holes here)
        assert "splits the mesh" in str(exc)
        return
    check_disk(mesh, disk)
    topo = Topology(mesh)
    for i, j in edges.tolist():
        assert (min(i, j), max(i, j)) in disk.cut_edges or topo.boundary_edge_mask[mesh.edge_index[(min(i, j), max(i, j))]]


def test_candidate_cuts_are_different_disks():
    from origamifab.mesh.cut import candidate_cuts

    for mesh in (pyramid_disk(), cube_quads(), torus(12, 6)):
        disks = candidate_cuts(mesh, 4)
        assert 1 <= len(disks) <= 4
        assert len({d.cut_edges for d in disks}) == len(disks)
        assert disks[0].cut_edges == cut(mesh).cut_edges  # the default comes first
        for disk in disks:
            check_disk(mesh, disk)
    assert len(candidate_cuts(pyramid_disk(), 4)) == 2  # uncut, and cut to its apex


def test_cut_through_given_vertices():
    mesh = torus(12, 6)
    disk = cut(mesh, through=[40, 17])
    check_disk(mesh, disk)
    on_cut = {v for e in disk.cut_edges for v in e}
    assert {40, 17} <= on_cut
    flat = pyramid_disk()  # a disk is cut when asked to pass through a vertex
    disk = cut(flat, through=[6], sharp_count=0)
    check_disk(flat, disk)
    assert cut_graph_leaves(flat, disk) == [6] and len(disk.cut_edges) == 1
    with pytest.raises(UserError, match="no such vertex to cut through: 999"):
        cut(flat, through=[999])


def test_saddle_threshold_puts_saddles_on_the_cut():
    n = 6
    xs = np.linspace(-1, 1, n + 1)
    verts = np.array([(x, y, 0.8 * (x * x - y * y)) for x in xs for y in xs])
    idx = lambda i, j: i * (n + 1) + j  # noqa: E731
    faces = [(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)) for i in range(n) for j in range(n)]
    mesh = PolyMesh(verts, faces)
    defect = angle_defects(Topology(mesh))
    assert defect[idx(3, 3)] < -0.2  # the centre is a saddle
    assert cut(mesh, force=True).cut_edges == ()  # nothing sharp
    disk = cut(mesh, force=True, saddle_threshold=0.2, sharp_count=1)
    check_disk(mesh, disk)
    assert cut_graph_leaves(mesh, disk) == [int(np.argmin(np.where(Topology(mesh).boundary_vertex_mask, 0, defect)))]


def test_chains_string_sharp_vertices_on_paths():
    mesh = cube_quads()
    disk = cut(mesh, chains=True)
    check_disk(mesh, disk)
    assert {v for e in disk.cut_edges for v in e} == set(range(8))  # every corner ...
    assert len(cut_graph_leaves(mesh, disk)) == 2  # ... on one path
    open_mesh = sphere_with_holes(2)
    verts = open_mesh.vertices.copy()
    topo = Topology(open_mesh)
    interior = np.flatnonzero(~topo.boundary_vertex_mask)
    spikes = interior[np.argsort(verts[interior, 2])[[0, -1]]]
    verts[spikes] *= 1.8
    spiky = PolyMesh(verts, open_mesh.faces)
    disk = cut(spiky, chains=True, sharp_count=2)
    check_disk(spiky, disk)
    deg = np.zeros(spiky.n_vertices, dtype=int)
    for i, j in disk.cut_edges:
        deg[[i, j]] += 1
    assert set(spikes.tolist()) <= set(np.flatnonzero(deg).tolist())
    assert deg[~Topology(spiky).boundary_vertex_mask].max() <= 2  # no branching inside


def test_root_is_a_file_face_number():
    quad = cube_quads()
    faces = [t for f in quad.faces for t in ((f[0], f[1], f[2]), (f[0], f[2], f[3]))]
    split = PolyMesh(quad.vertices, faces, face_origin=[k // 2 for k in range(12)])
    disk = cut(split, root=5)  # file face 5 became mesh faces 10 and 11
    assert disk.root_face == 10
    with pytest.raises(UserError, match=r"root face 6 does not exist; faces are numbered 0..5"):
        cut(split, root=6)


@settings(max_examples=20, deadline=None)
@given(
    a=st.integers(1, 3),
    b=st.integers(1, 3),
    holes=st.integers(0, 2**9 - 1),
    chains=st.booleans(),
    count=st.integers(0, 12),
)
def test_random_slabs_of_any_genus(a, b, holes, chains, count):
    """Slabs over a (2a+1) x (2b+1) grid with some of the a*b isolated cells removed: genus =
    number of removed cells."""
    mask = np.ones((2 * a + 1, 2 * b + 1), dtype=bool)
    spots = [(2 * i + 1, 2 * j + 1) for i in range(a) for j in range(b)]
    removed = [p for k, p in enumerate(spots) if holes >> k & 1]
    for p in removed:
        mask[p] = False
    mesh = voxel_slab(mask, "slab")
    assert Topology(mesh).genus == len(removed)
    disk = cut(mesh, chains=chains, sharp_count=count)
    check_disk(mesh, disk)

"""The solve stage (issue 3): properties of the Layout on disk meshes, checked geometrically from
the placed coordinates and the input mesh, not from the solver's own bookkeeping."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from _layout_checks import check_layout, check_tiling, check_trapezoids
from _solver_meshes import as_disk, height_grid, open_cube, open_tetrahedron, pyramid_fan
from origamifab.errors import DesignError, UserError
from origamifab.origamizer.solve import solve

MESHES = {
    "flat-triangles": lambda: height_grid(4, 4),
    "flat-quads": lambda: height_grid(3, 4, quads=True),
    "wave-triangles": lambda: height_grid(6, 6, lambda x, y: 0.4 * np.sin(x) * np.cos(0.7 * y)),
    "bowl-triangles": lambda: height_grid(6, 6, lambda x, y: 0.15 * ((x - 3) ** 2 + (y - 3) ** 2)),
    "bowl-quads": lambda: height_grid(6, 6, lambda x, y: 0.1 * ((x - 3) ** 2 + (y - 3) ** 2), quads=True),
    "saddle-quads": lambda: height_grid(5, 5, lambda x, y: 0.1 * ((x - 2.5) ** 2 - (y - 2.5) ** 2), quads=True),
    "fan6": lambda: pyramid_fan(6),
}
# Meshes whose few boundary vertices make the outline sides long: condition 9o (the Voronoi
# vertex over an outline side stays on the sheet) may have no solution without another cut.
# solve must then refuse, naming where; when it returns a layout, the layout must be valid.
HARD = {
    "fan5-steep": lambda: pyramid_fan(5, height=2.0),
    "open-tetrahedron": open_tetrahedron,
    "open-cube": open_cube,
}


@pytest.mark.parametrize("name", sorted(MESHES))
def test_layout_is_valid(name):
    mesh = MESHES[name]()
    layout = solve(as_disk(mesh))
    check_layout(layout)
    report = layout.report
    assert 0 < report["efficiency"] <= 1
    assert report["counts"]["faces"] == mesh.n_faces
    # every face of the mesh appears as a surface polygon (whole, or its triangles)
    covered = {p.element for p in layout.polygons if p.kind == "surface"}
    assert covered == set(range(mesh.n_faces))
    # one digon on the outline per boundary edge; the others (inside) come from edge splitting
    digons = [p for p in layout.polygons if p.kind == "digon"]
    assert sum(p.on_outline for p in digons) == len(layout.disk.boundary)
    assert (len(digons) > len(layout.disk.boundary)) == (report["counts"]["splits"] > 0)


@pytest.mark.parametrize("name", sorted(HARD))
def test_layout_is_valid_or_refused_with_a_place(name):
    mesh = HARD[name]()
    try:
        layout = solve(as_disk(mesh))
    except DesignError as exc:
        message = str(exc)
        assert "(9o)" in message or "(9*)" in message
        assert "vertex" in message and "\n" not in message
        return
    check_layout(layout)


def test_flat_sheet_is_nearly_the_mesh_itself():
    """A flat convex disk needs almost no tucks (small theta only near the sheet's corners, where
    condition 9o asks for a little room) and the sheet is nearly the mesh."""
    layout = solve(as_disk(height_grid(4, 4)))
    inner = np.array([em.theta for em in layout.edge_molecules if em.j >= 0])
    assert np.abs(inner).max() < 0.3 and np.median(np.abs(inner)) < 1e-9
    assert layout.report["efficiency"] > 0.4


def test_layout_counts_and_contract():
    mesh = height_grid(3, 3, lambda x, y: 0.2 * x * y)
    layout = solve(as_disk(mesh))
    n_edges = len(mesh.edges)
    n_boundary = len(layout.disk.boundary)
    n_etm = sum(em.j >= 0 for em in layout.edge_molecules)
    assert n_etm == n_edges  # interior edges plus the boundary edges (face-digon)
    assert sum(em.j < 0 for em in layout.edge_molecules) == n_boundary
    assert len(layout.vertex_molecules) == mesh.n_vertices
    # the paper's count: N_vert = N_edge / 3 + 1 for a triangulated disk
    assert len(layout.vertex_molecules) == len(layout.edge_molecules) / 3 + 1
    for vm in layout.vertex_molecules:
        for n, m in enumerate(vm.molecules):
            em = layout.edge_molecules[m]
            assert vm.disk_vertex in (em.i, em.j)
            assert vm.corner_polygons[n] in em.polygons
            assert vm.corner_polygons[(n + 1) % len(vm.corner_polygons)] in em.polygons
    for key in ("1", "2", "4", "5", "6", "7", "8", "9", "19"):
        assert key in layout.report["conditions"]
        assert "where" in layout.report["conditions"][key]


def test_checks_catch_a_bad_layout():
    """The geometric checks are not vacuous: moving one polygon breaks them."""
    layout = solve(as_disk(height_grid(3, 3)))
    bad = copy.deepcopy(layout)
    bad.polygons[0].coords = bad.polygons[0].coords + 0.3
    with pytest.raises(AssertionError):
        check_tiling(bad)
    bad = copy.deepcopy(layout)
    bad.edge_molecules[0].corners[1] += 0.1
    with pytest.raises(AssertionError):
        check_trapezoids(bad)


def test_bad_options():
    disk = as_disk(height_grid(2, 2))
    with pytest.raises(UserError, match="unknown solve method 'nope'"):
        solve(disk, method="nope")
    with pytest.raises(UserError, match=r"unknown solve option\(s\) no_such_option"):
        solve(disk, no_such_option=1)


def test_icosphere_short_cut_is_solved():
    """A closed icosphere opened by two cut edges: once crashed the rotation LP (inf in b_ub);
    it lays out (0.057 of the sheet), a valid layout."""
    import trimesh

    from origamifab.mesh.cut import cut
    from origamifab.mesh.polymesh import PolyMesh

    tm = trimesh.creation.icosphere(1)
    mesh = PolyMesh(tm.vertices, [tuple(int(i) for i in f) for f in tm.faces], name="icosphere1")
    layout = solve(cut(mesh, root=25, cuts=[(25, 26), (26, 27)]))
    check_layout(layout)
    assert layout.report["efficiency"] > 0.03


def test_a_steep_twelve_fold_saddle_fan_lays_out():
    """A fan of 12 triangles whose rim goes up and down by 1.5 x its radius (a vertex of huge
    negative curvature, on the boundary all round): the tucks absorb it, a valid layout with
    every condition met (0.12 of the sheet)."""
    n = 12
    ang = np.arange(n) * 2 * np.pi / n
    z = 1.5 * (-1.0) ** np.arange(n)
    pts = np.vstack([[0, 0, 0], np.stack([np.cos(ang), np.sin(ang), z], 1)])
    faces = [(0, 1 + k, 1 + (k + 1) % n) for k in range(n)]
    from origamifab.mesh.polymesh import PolyMesh

    layout = solve(as_disk(PolyMesh(pts, faces)))
    check_layout(layout)
    assert layout.report["counts"]["vertex_tucking"] == 13 and layout.report["efficiency"] > 0.06


def test_a_flat_piece_with_no_layout_is_told_to_split_its_faces():
    """A flat 3 x 2 grid of 12 triangles (two cells' diagonals flipped) lays out from no root and
    no cut (no interior vertex is curved, so no cut helps): the refusal says to split the faces,
    and split 2 x 2 (more vertices along its edge) it lays out."""
    from origamifab.origamizer.design import design

    flips = np.array([[True, False], [False, False], [True, False]])
    mesh = height_grid(3, 2, seed_flip=flips)
    with pytest.raises(DesignError, match=r"the piece is flat, .* split the faces \(--subdivide 2"):
        design(mesh)
    _, report = design(mesh, subdivide=2)
    assert report["efficiency"] > 0.1


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    nx=st.integers(2, 6), ny=st.integers(2, 6), quads=st.booleans(),
    amp=st.floats(0.0, 0.6), seed=st.integers(0, 2**31 - 1),
)
@example(nx=3, ny=2, quads=False, amp=0.0, seed=3)  # flat, no layout from any root (below)
def test_random_height_fields(nx, ny, quads, amp, seed):
    rng = np.random.default_rng(seed)
    heights = amp * rng.standard_normal((nx + 1, ny + 1))
    flips = rng.random((nx, ny)) < 0.5
    mesh = height_grid(nx, ny, lambda x, y: heights[int(x), int(y)], quads=quads, seed_flip=flips)
    try:
        layout = solve(as_disk(mesh))
    except DesignError as exc:  # allowed, but then it must say where
        assert "vertex" in str(exc) or "edge" in str(exc)
        return
    check_layout(layout)

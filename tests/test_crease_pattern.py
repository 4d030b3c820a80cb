"""crease(): a Layout becomes one planar crease graph that the independent verifier accepts."""

import math

import numpy as np
import pytest

from crease_layouts import bent_grid, diagonal_square, exploded_layout, hexagon_fan, rhombus, single_triangle
from origamifab.errors import DesignError
from origamifab.origamizer.crease import crease, smallest_square
from origamifab.pattern.fold import write_fold
from origamifab.pattern.verify import verify_file

CASES = {
    "hexagon fan (flat, interior vertex)": (hexagon_fan, 0.3, 1.0),
    "2x2 quads bent 90 deg": (lambda: bent_grid(90.0, 2), 0.3, 1.0),
    "3x3 quads bent 60 deg (square VTMs)": (lambda: bent_grid(60.0, 3), 0.25, 0.8),
    "3x3 quads bent -70 deg (concave)": (lambda: bent_grid(-70.0, 3), 0.4, 1.0),
    "square on its diagonal (zero-width ETM, right-angled VTMs)": (lambda: diagonal_square(-30.0), 0.3, 1.0),
}


@pytest.fixture(params=list(CASES), scope="module")
def case(request, tmp_path_factory):
    make, k, r = CASES[request.param]
    mesh, uv = make()
    layout = exploded_layout(mesh, uv, k=k, r=r)
    cp = crease(layout)
    path = tmp_path_factory.mktemp("fold") / "out.fold"
    write_fold(cp, path)
    return mesh, layout, cp, path


def test_written_pattern_verifies(case):
    mesh, layout, cp, path = case
    result = verify_file(path, mesh)
    assert result.ok, result.summary()
    assert result.stats["surface_faces"] == mesh.n_faces
    with_area = [m for m in layout.edge_molecules if m.j >= 0 and max(m.w_ij, m.w_ji) > 1e-12]
    assert result.stats["edge_tucks"] == len(with_area)


def test_every_face_labelled_and_ccw(case):
    mesh, layout, cp, _ = case
    assert set(cp.face_kind) == {"surface", "edge-tuck", "vertex-tuck"}
    for face in cp.faces:
        p = cp.vertices[face]
        assert 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]) > 0


def test_sheet_fits_square_and_scale(case):
    mesh, layout, cp, _ = case
    lo, hi = cp.vertices.min(axis=0), cp.vertices.max(axis=0)
    assert np.all(lo >= 5.0 - 1e-9) and np.all(hi <= 295.0 + 1e-9)
    assert math.isclose(max(hi - lo), 290.0, rel_tol=1e-9)
    side, _ = smallest_square(layout.outline)
    assert math.isclose(cp.mesh_scale, 290.0 / side, rel_tol=1e-12)


def test_fold_angles(case):
    mesh, layout, cp, _ = case
    angles = dict(zip(map(tuple, cp.edges.tolist()), cp.fold_angle))
    for a, asg in zip(cp.fold_angle, cp.assignment):
        assert {"V": a == 180.0, "M": -180.0 <= a < 0, "B": a == 0, "F": a == 0}[asg]
    # surface edges: -(90 + bend/2) where the fin bisects the dihedral angle
    for face, kind in zip(cp.faces, cp.face_kind):
        if kind != "surface":
            continue
        for a, b in zip(face, face[1:] + face[:1]):
            angle = angles.get((a, b), angles.get((b, a)))
            assert -180 < angle < 0


def test_edge_tucks_fold_isometrically(case):
    """The folded form is exact inside every edge-tucking molecule (its flat fin)."""
    mesh, layout, cp, _ = case
    for face, kind in zip(cp.faces, cp.face_kind):
        if kind not in ("surface", "edge-tuck"):
            continue
        p2, p3 = cp.vertices[face], cp.folded[face]
        d2 = np.linalg.norm(p2[:, None] - p2[None], axis=2)
        d3 = np.linalg.norm(p3[:, None] - p3[None], axis=2)
        np.testing.assert_allclose(d3, d2, atol=1e-9 * 300)


@pytest.mark.parametrize("bend, hinge", [(-90.0, -135.0), (90.0, -45.0)])
def test_bend_angle_on_the_hinge(bend, hinge):
    """Faces are ccw about +z; bending the right half down (-90) makes a convex edge, whose fin
    bisects the 90 deg interior angle (-135 from each face); bending up (+90) a concave one
    (interior angle 270 deg: -45). Flat edges hang their fins straight behind (-90)."""
    mesh, uv = bent_grid(bend, 2)
    cp = crease(exploded_layout(mesh, uv))
    surface_edges = set()
    for face, kind in zip(cp.faces, cp.face_kind):
        if kind == "surface":
            surface_edges |= {(min(a, b), max(a, b)) for a, b in zip(face, face[1:] + face[:1])}
    got = sorted(round(a, 9) for e, a in zip(map(tuple, cp.edges.tolist()), cp.fold_angle) if e in surface_edges)
    assert got.count(hinge) == 4 and got.count(-90.0) == 12  # 2 hinge edges x 2 copies; 12 others


def test_units_kept_without_sheet():
    mesh, uv = hexagon_fan()
    layout = exploded_layout(mesh, uv)
    cp = crease(layout, sheet_mm=None, margin_mm=0.0)
    assert cp.mesh_scale == 1.0
    side, _ = smallest_square(layout.outline)
    assert math.isclose(float(np.max(np.ptp(cp.vertices, axis=0))), side, rel_tol=1e-9)


def test_surface_vertices_keep_their_placed_shape():
    mesh, uv = bent_grid(30.0, 3)
    layout = exploded_layout(mesh, uv, k=0.25, r=0.8)
    cp = crease(layout, sheet_mm=None, margin_mm=0.0)
    for face, kind, elem in zip(cp.faces, cp.face_kind, cp.face_element):
        if kind == "surface":
            placed = layout.polygons[elem].coords
            got = cp.vertices[face]
            d_got = np.linalg.norm(got[:, None] - got[None], axis=2)
            d_placed = np.linalg.norm(placed[:, None] - placed[None], axis=2)
            np.testing.assert_allclose(np.sort(d_got.ravel()), np.sort(d_placed.ravel()), atol=1e-12)


@pytest.mark.parametrize("make", [single_triangle, lambda: rhombus(30.0)])
def test_circumcentre_outside_sheet_is_a_design_error(make):
    """A boundary vertex on one face gives a VTM obtuse at the face corner: its circumcentre falls
    outside the sheet, so no valid pattern exists for this layout."""
    mesh, uv = make()
    with pytest.raises(DesignError, match="leave the sheet"):
        crease(exploded_layout(mesh, uv))


def test_smallest_square_of_a_turned_square():
    a = math.radians(30)
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]]) @ np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])
    side, phi = smallest_square(sq)
    assert math.isclose(side, 1.0, rel_tol=1e-9)


@pytest.mark.parametrize("bend, assignment, angle", [(0.0, "F", 0.0), (40.0, "V", 40.0), (-40.0, "M", -40.0)])
def test_faces_meeting_directly_fold_by_the_mesh_bend(bend, assignment, angle):
    """Where an ETM has zero width at both ends the two faces share their edge: that crease folds
    by the mesh's own dihedral (flat: F; concave: valley; convex: mountain), no tuck between."""
    mesh, uv = diagonal_square(bend)
    cp = crease(exploded_layout(mesh, uv))
    shared = [e for e, (a, b) in enumerate(cp.edges.tolist())
              if sum(1 for f, k in zip(cp.faces, cp.face_kind) if k == "surface" and a in f and b in f) == 2]
    assert len(shared) == 1
    assert cp.assignment[shared[0]] == assignment
    assert cp.fold_angle[shared[0]] == pytest.approx(angle, abs=1e-9)


@pytest.mark.parametrize("seed", [5, 20, 26, 44])
def test_circumcentre_inside_the_adjacent_etm(seed):
    """Where a VTM's Delaunay triangle is obtuse opposite a side, its circumcentre lies in the
    adjacent ETM: the creases cross the flat VTM/ETM border there and the pattern stays valid."""
    import shapely

    from crease_layouts import flat_delaunay_disk
    from origamifab.origamizer.voronoi import voronoi_fold
    from origamifab.pattern.verify import verify_pattern

    mesh, uv = flat_delaunay_disk(seed)
    layout = exploded_layout(mesh, uv, k=0.3, r=1.5)
    outside = 0
    for vtm in layout.vertex_molecules:
        poly = shapely.Polygon(vtm.corners).buffer(1e-9)
        outside += sum(not poly.contains(shapely.Point(c)) for c in voronoi_fold(vtm.corners, 1e-12).centres)
    assert outside > 0
    cp = crease(layout)
    result = verify_pattern(cp, mesh)
    assert result.ok, result.summary()


@pytest.mark.parametrize("make, which, t", [(hexagon_fan, "inner", 0.3), (hexagon_fan, "inner", 0.5),
                                            (lambda: bent_grid(-50.0, 3), "inner", 0.4),
                                            (lambda: bent_grid(-50.0, 3), 4, 0.5)])
def test_split_edge_tucking_molecule(make, which, t):
    """Edge splitting: a digon across an ETM makes two ETMs of one mesh edge, told apart by
    their molecule ids, with the digon a mountain between them and a straight corner added to
    the VTMs at both ends (Delaunay must not make a degenerate triangle of it)."""
    from crease_layouts import split_etm
    from origamifab.pattern.verify import verify_pattern

    mesh, uv = make()
    layout = exploded_layout(mesh, uv)
    if which == "inner":
        which = next(m for m, e in enumerate(layout.edge_molecules)
                     if e.j >= 0 and all(layout.polygons[p].kind == "surface" for p in e.polygons))
    edge = layout.edge_molecules[which].edge
    split_etm(layout, which, t)
    cp = crease(layout)
    result = verify_pattern(cp, mesh)
    assert result.ok, result.summary()
    mols = {m for k, e, m in zip(cp.face_kind, cp.face_element, cp.face_molecule) if k == "edge-tuck" and e == edge}
    assert len(mols) == 2
    faces_at = {}
    for f, (k, e, m) in enumerate(zip(cp.face_kind, cp.face_element, cp.face_molecule)):
        if k == "edge-tuck" and e == edge:
            faces_at.setdefault(m, []).append(f)
    # the crease between the two molecules is a mountain on the digon
    shared = set()
    for f0 in faces_at[min(mols)]:
        for f1 in faces_at[max(mols)]:
            shared |= {tuple(sorted(p)) for p in zip(cp.faces[f0], cp.faces[f0][1:] + cp.faces[f0][:1])} & \
                      {tuple(sorted(p)) for p in zip(cp.faces[f1], cp.faces[f1][1:] + cp.faces[f1][:1])}
    edge_index = {tuple(sorted(e)): n for n, e in enumerate(cp.edges.tolist())}
    assert shared and all(cp.assignment[edge_index[e]] == "M" and cp.fold_angle[edge_index[e]] == -180.0
                          for e in shared)


def _dihedral(cp, face_f, face_g, u, v):
    """Signed fold angle (degrees, FOLD sign) between faces f and g across edge u-v in the folded
    form: valley (+) when g turns towards f's front (its normal from the vertex order)."""
    def normal(face):
        p = cp.folded[face]
        n = np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)
        return n / np.linalg.norm(n)

    nf, ng = normal(face_f), normal(face_g)
    angle = math.degrees(math.atan2(np.linalg.norm(np.cross(nf, ng)), nf @ ng))
    side = (cp.folded[face_g].mean(axis=0) - cp.folded[u]) @ nf
    return angle if side > 0 else -angle


def test_fold_angles_agree_with_the_folded_form_on_etms(case):
    """The folded form is exact where the fin model is: every surface-edge mountain and every
    ETM axis valley is the dihedral angle of the folded form there."""
    mesh, layout, cp, _ = case
    sides = {}
    for f, face in enumerate(cp.faces):
        for a, b in zip(face, face[1:] + face[:1]):
            sides.setdefault((min(a, b), max(a, b)), []).append(f)
    checked = 0
    for e, (a, b) in enumerate(cp.edges.tolist()):
        fs = sides[(min(a, b), max(a, b))]
        if len(fs) != 2:
            continue
        kinds = {cp.face_kind[f] for f in fs}
        if kinds == {"surface", "edge-tuck"}:
            f, g = sorted(fs, key=lambda x: cp.face_kind[x] != "surface")
            assert _dihedral(cp, cp.faces[f], cp.faces[g], a, b) == pytest.approx(cp.fold_angle[e], abs=1e-6)
            checked += 1
        elif kinds == {"edge-tuck"} and cp.assignment[e] == "V" and len({cp.face_molecule[f] for f in fs}) == 1:
            assert abs(_dihedral(cp, cp.faces[fs[0]], cp.faces[fs[1]], a, b)) == pytest.approx(180.0, abs=1e-6)
            checked += 1
    assert checked > 0

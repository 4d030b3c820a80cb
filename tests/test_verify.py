"""The independent verifier: accepts a good pattern, and catches each kind of broken one."""

import copy
import json

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from crease_layouts import exploded_layout, hexagon_fan
from origamifab.mesh.polymesh import PolyMesh
from origamifab.origamizer.crease import crease
from origamifab.pattern.crease_pattern import CreasePattern
from origamifab.pattern.fold import to_fold_dict, write_fold
from origamifab.pattern.verify import _is_sliver, _signed_area, _trapezoid_problem, verify_file, verify_fold_dict


@pytest.fixture(scope="module")
def good():
    mesh, uv = hexagon_fan()
    cp = crease(exploded_layout(mesh, uv))
    return mesh, to_fold_dict(cp)


def broken(data, change):
    data = copy.deepcopy(data)
    change(data)
    return data


def first(data, kind):
    return data["faces_origamifab:kind"].index(kind)


def test_good_pattern_passes(good, tmp_path):
    mesh, data = good
    result = verify_fold_dict(data, mesh)
    assert result.ok, result.summary()
    path = tmp_path / "p.fold"
    path.write_text(json.dumps(data))
    assert verify_file(path, mesh).ok


def test_single_face_sheet(tmp_path):
    mesh = PolyMesh(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces=[(0, 1, 2)])
    cp = CreasePattern(vertices=np.array([[0, 0], [1, 0], [0, 1]]) * 100.0, edges=[[0, 1], [1, 2], [2, 0]],
                       assignment=["B"] * 3, fold_angle=[0, 0, 0], faces=[[0, 1, 2]], face_kind=["surface"],
                       face_element=[0], mesh_scale=100.0, folded=np.array([[0, 0, 0], [100, 0, 0], [0, 100, 0]]),
                       creator="origamifab test")
    write_fold(cp, tmp_path / "t.fold")
    assert verify_file(tmp_path / "t.fold", mesh).ok


def moved_surface_vertex(d):
    v = d["faces_vertices"][first(d, "surface")][0]
    d["vertices_coords"][v][0] += 1e-6 * 300


def flipped_face(d):
    f = first(d, "vertex-tuck")
    d["faces_vertices"][f] = d["faces_vertices"][f][::-1]


def overlapping_face(d):
    f = first(d, "edge-tuck")
    d["faces_vertices"].append(list(d["faces_vertices"][f]))
    for key in ("faces_origamifab:kind", "faces_origamifab:element", "faces_origamifab:molecule"):
        d[key].append(d[key][f])


def wrong_valley_sign(d):
    e = d["edges_assignment"].index("V")
    d["edges_foldAngle"][e] = -180.0


def outline_edge_not_b(d):
    e = d["edges_assignment"].index("B")
    d["edges_assignment"][e] = "F"


def missing_face(d):
    f = first(d, "vertex-tuck")
    for key in ("faces_vertices", "faces_origamifab:kind", "faces_origamifab:element", "faces_origamifab:molecule"):
        del d[key][f]


def wrong_scale(d):
    d["origamifab:meshScale"] *= 1.001


def folded_surface_vertex_off(d):
    v = d["faces_vertices"][first(d, "surface")][1]
    d["file_frames"][0]["vertices_coords"][v][2] += 0.01


def etm_face_relabelled(d):
    f = first(d, "edge-tuck")
    d["faces_origamifab:molecule"][f] = 10_000  # a molecule made of one half of a trapezoid


def vtm_made_of_two_pieces(d):
    kinds, mols = d["faces_origamifab:kind"], d["faces_origamifab:molecule"]
    vt = [f for f, k in enumerate(kinds) if k == "vertex-tuck"]
    other = next(f for f in vt if mols[f] != mols[vt[0]])
    mols[other] = mols[vt[0]]
    d["faces_origamifab:element"][other] = d["faces_origamifab:element"][vt[0]]


def crease_marked_b(d):
    e = d["edges_assignment"].index("V")
    d["edges_assignment"][e] = "B"
    d["edges_foldAngle"][e] = 0.0


def outline_dented(d):
    """An outline corner pulled towards the middle: the sheet is no longer convex."""
    kinds = d["faces_origamifab:kind"]
    surface = {v for f, k in zip(d["faces_vertices"], kinds) if k == "surface" for v in f}
    rim = [v for (a, b), asg in zip(d["edges_vertices"], d["edges_assignment"]) if asg == "B" for v in (a, b)]
    v = next(v for v in rim if v not in surface)
    xy = np.array(d["vertices_coords"])
    d["vertices_coords"][v] = (xy[v] + 0.1 * (xy.mean(axis=0) - xy[v])).tolist()


def unit_cm(d):
    d["frame_unit"] = "cm"


def creator_missing(d):
    del d["file_creator"]


@pytest.mark.parametrize("change, check", [
    (moved_surface_vertex, "congruence"),
    (flipped_face, "orientation"),
    (overlapping_face, "overlap"),
    (wrong_valley_sign, "fold-angle"),
    (outline_edge_not_b, "outline"),
    (missing_face, "tiling"),
    (wrong_scale, "congruence"),
    (folded_surface_vertex_off, "folded-form"),
    (etm_face_relabelled, "molecule"),
    (vtm_made_of_two_pieces, "molecule"),
    (crease_marked_b, "outline"),
    (outline_dented, "outline"),
    (unit_cm, "schema"),
    (creator_missing, "schema"),
])
def test_catches(good, change, check):
    mesh, data = good
    result = verify_fold_dict(broken(data, change), mesh)
    assert check in result.checks_failed(), result.summary()
    assert all(v.where for v in result.violations)


def test_other_mesh_is_not_congruent(good):
    _, data = good
    mesh = PolyMesh(np.c_[np.array([[0, 0]] + [[np.cos(a), np.sin(a)] for a in np.arange(6) * np.pi / 3]) * 1.1,
                          np.zeros(7)], [(0, 1 + n, 1 + (n + 1) % 6) for n in range(6)])
    assert "congruence" in verify_fold_dict(data, mesh).checks_failed()


@pytest.mark.parametrize("corners, leg, ok", [
    ([[0, 0], [4, 0], [3, 1], [1, 1]], np.hypot(1, 1), True),  # isosceles trapezoid, legs AB = sqrt 2
    ([[0, 0], [1, 0], [1, 2], [0, 2]], 2.0, True),  # rectangle (theta = 0)
    ([[0, 0], [4, 0], [5, 1], [1, 1]], np.hypot(1, 1), False),  # parallelogram: diagonals differ
    ([[0, 0], [4, 0], [3, 1], [0, 1]], None, False),  # right trapezoid: legs differ
    ([[0, 0], [4, 0], [3, 1], [1, 1]], 2.0, False),  # legs are not the mesh edge
    ([[0, 0], [2, 0], [1, 3]], np.hypot(1, 3), True),  # zero-width end: isosceles triangle
])
def test_trapezoid_shape(corners, leg, ok):
    assert (_trapezoid_problem(np.array(corners, float), leg, 1e-9) is None) == ok


def test_cli_verify(good, tmp_path):
    from click.testing import CliRunner

    from origamifab.cli import main

    mesh, data = good
    obj = tmp_path / "fan.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in mesh.vertices)
                   + "".join("f " + " ".join(str(i + 1) for i in f) + "\n" for f in mesh.faces))
    fold = tmp_path / "fan.fold"
    fold.write_text(json.dumps(data))
    runner = CliRunner()
    ok = runner.invoke(main, ["verify", str(fold), str(obj), "--json", str(tmp_path / "r.json")])
    assert ok.exit_code == 0, ok.output
    assert json.loads((tmp_path / "r.json").read_text())["ok"] is True
    bad = tmp_path / "bad.fold"
    bad.write_text(json.dumps(broken(data, wrong_valley_sign)))
    result = runner.invoke(main, ["verify", str(bad), str(obj)])
    assert result.exit_code == 1
    assert "fold-angle" in result.output and "violation" in result.output
    missing = runner.invoke(main, ["verify", str(tmp_path / "none.fold"), str(obj)])
    assert missing.exit_code == 2 and "no such file" in missing.output


def test_split_file_face_is_matched_to_its_pieces():
    """A non-planar quad that the loader split into two triangles is one file face: both surface
    faces carry element 0, and each is checked against the piece it is congruent to."""
    from crease_layouts import diagonal_square

    mesh, uv = diagonal_square(-30.0)
    split = PolyMesh(mesh.vertices, mesh.faces, face_origin=(0, 0))
    cp = crease(exploded_layout(split, uv))
    assert [e for e, k in zip(cp.face_element, cp.face_kind) if k == "surface"] == [0, 0]
    result = verify_fold_dict(to_fold_dict(cp), split)
    assert result.ok, result.summary()
    assert result.stats["surface_faces"] == 2


def test_non_planar_file_face_covered_by_triangles():
    """The mesh has one non-planar quad, which solve lays out as two triangles (both element 0,
    the diagonal's molecule on no mesh edge): each matches three of the quad's corners and
    together they partition it."""
    import dataclasses

    from crease_layouts import diagonal_square

    tris, uv = diagonal_square(-30.0)
    quad = PolyMesh(tris.vertices, [(0, 1, 2, 3)])
    layout = exploded_layout(tris, uv)
    layout.disk = dataclasses.replace(layout.disk, mesh=quad, faces=quad.faces)
    for poly in layout.polygons:
        if poly.kind == "surface":
            poly.element = 0
        else:
            poly.element = quad.edge_index[tuple(sorted(map(int, tris.edges[poly.element])))]
    for etm in layout.edge_molecules:
        if etm.edge >= 0:
            etm.edge = quad.edge_index.get(tuple(sorted(map(int, tris.edges[etm.edge]))), -1)
    cp = crease(layout)
    result = verify_fold_dict(to_fold_dict(cp), quad)
    assert result.ok, result.summary()
    one_missing = to_fold_dict(cp)
    f = one_missing["faces_origamifab:kind"].index("surface")
    one_missing["faces_origamifab:kind"][f] = "vertex-tuck"  # one triangle no longer a copy
    assert "congruence" in verify_fold_dict(one_missing, quad).checks_failed()


@pytest.mark.parametrize("split, assignment", [(True, "M"), (False, "M"), (True, "F")])
def test_vtm_may_be_dented_only_at_a_split_digon(split, assignment):
    """Edge splitting puts a digon's corner on the arc at an ETM's wide end, denting the VTM there
    (Section 7.2): allowed where a split digon (a mountain between two edge-tucking molecules of
    one mesh edge) ends, a violation anywhere else."""
    from pathlib import Path

    from origamifab.mesh.load import load_mesh
    from origamifab.pattern.verify import verify_pattern

    mesh = load_mesh(Path(__file__).resolve().parent.parent / "examples" / "cube.obj")
    V = [[0, 0], [2, 0], [2, 2], [1, 1.8], [0, 2], [1, 3], [0, 3], [2, 3]]  # 3: the dent, 5: T
    faces = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [3, 5, 6, 4], [2, 7, 5, 3]]
    sides = sorted({tuple(sorted(p)) for f in faces for p in zip(f, f[1:] + f[:1])})
    asg = [assignment if e == (3, 5) else "F" for e in sides]
    cp = CreasePattern(vertices=V, edges=sides, assignment=asg,
                       fold_angle=[-180.0 if a == "M" else 0.0 for a in asg], faces=faces,
                       face_kind=["vertex-tuck"] * 3 + ["edge-tuck"] * 2, face_element=[0, 0, 0, 5, 5],
                       face_molecule=[200, 200, 200, 100, 101 if split else 100], mesh_scale=1.0)
    failed = verify_pattern(cp, mesh).checks_failed()
    assert ("vtm-convex" in failed) == (not (split and assignment == "M"))


@pytest.mark.parametrize("scale", [1e-5, 1.0, 300.0])
def test_a_face_is_degenerate_by_its_shape_not_its_size(scale):
    """A sound triangle is a face at any size (a crimp across a 1e-5 mm valley makes such faces);
    one thinner than REL of its longest side is not, however large."""
    equilateral = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]]) * scale
    sliver = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1e-10]]) * scale

    def longest2(p):
        return float(((p - np.roll(p, 1, axis=0)) ** 2).sum(axis=1).max())

    assert not _is_sliver(_signed_area(equilateral), longest2(equilateral))
    assert _is_sliver(_signed_area(sliver), longest2(sliver))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), pick=st.integers(0, 29), dx=st.floats(-60, 60), dy=st.floats(-60, 60))
def test_the_covering_proof_never_passes_faces_that_overlap(seed, pick, dx, dy):
    """_covered_once (orientation and shared sides, no pairwise test) holds for a sound tiling,
    and wherever it holds after an inner vertex is dragged anywhere, the pairwise shapely test
    finds no overlap either (and where that test finds one, the proof fails)."""
    from _patterns import random_delaunay
    from origamifab.pattern.fold import from_fold_dict
    from origamifab.pattern.verify import VerifyResult, _Sides, _check_overlaps, _covered_once, _polygons

    data = random_delaunay(n=30, size=100.0, seed=seed)
    pts = np.array(data["vertices_coords"])
    data["faces_vertices"] = [f if _signed_area(pts[f]) > 0 else f[::-1] for f in data["faces_vertices"]]
    cp = from_fold_dict(data)
    assert _covered_once(cp, _Sides.of(cp))
    inner = len(pts) - 30 + pick
    data["vertices_coords"][inner] = [pts[inner][0] + dx, pts[inner][1] + dy]
    cp = from_fold_dict(data)
    face_pts = [cp.vertices[f] for f in cp.faces]
    areas = [abs(_signed_area(p)) for p in face_pts]
    pairwise = VerifyResult()
    polys = _polygons(face_pts)
    _check_overlaps(polys, np.ones(len(polys), dtype=bool), areas, pairwise, 100.0, covered_once=False)
    overlaps = [v for v in pairwise.violations if v.check == "overlap"]
    if _covered_once(cp, _Sides.of(cp)):
        # a face may be a sliver (reported elsewhere) but none overlaps another
        assert overlaps == [], overlaps[:3]
        assert min(areas) > 0
    elif not overlaps:
        # not proved, yet no overlap measured: only where a face turned clockwise or flat
        assert min(_signed_area(p) for p in face_pts) <= 0


@pytest.mark.parametrize("change", [None, etm_face_relabelled, vtm_made_of_two_pieces, flipped_face])
def test_the_proof_of_the_covering_changes_no_finding(good, change, monkeypatch):
    """Where the covering is proved, the overlaps are not measured and a molecule's union is its
    rim; the findings are those of the pairwise test and shapely's unions."""
    import origamifab.pattern.verify as verify

    mesh, data = good
    data = broken(data, change) if change else data
    proved = [str(v) for v in verify_fold_dict(data, mesh).violations]
    monkeypatch.setattr(verify, "_covered_once", lambda cp, sides: False)
    assert [str(v) for v in verify_fold_dict(data, mesh).violations] == proved

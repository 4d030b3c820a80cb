"""The folded form (issue 4 items 4 and 5): the independent folded-form checks, fold_exact, the
3D exports and the preview. Checks run from written files and the input mesh."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from origamifab.errors import DesignError, UserError
from origamifab.mesh.load import load_mesh
from origamifab.mesh.polymesh import PolyMesh
from origamifab.origamizer import tuck_bounds as tb
from origamifab.origamizer.folded_form import fold_exact
from origamifab.origamizer.lm_solver import HalfSpaces
from origamifab.origamizer.tuck_proxy import joint_axes, mean_edge_length
from origamifab.pattern.crease_pattern import CreasePattern
from origamifab.pattern.fold import read_fold, write_fold
from origamifab.pattern.mesh_export import write_folded_mesh
from origamifab.pattern.verify_folded import (crossing_pairs, signed_fold_angles, surface_corners, verify_folded,
                                              verify_folded_file, winding_numbers)

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def flap_pattern(angle_deg: float = -180.0, assignment: str = "M") -> tuple[CreasePattern, PolyMesh]:
    """A right triangle of the mesh (the surface) with a tuck flap on its hypotenuse, folded
    behind it by `angle_deg` about the hypotenuse (the flap's corner at (1, 1) on the sheet)."""
    mesh = PolyMesh(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), ((0, 1, 2),), name="tri")
    V = np.array([[0.0, 0], [1, 0], [0, 1], [1, 1]]) * 10
    faces = [[0, 1, 2], [1, 3, 2]]
    edges = np.array([[0, 1], [1, 2], [2, 0], [1, 3], [3, 2]])
    # rotate the flap's corner about the hypotenuse, from flat (0) by the fold angle
    p, q = np.array([10.0, 0, 0]), np.array([0.0, 10, 0])
    axis = (q - p) / np.linalg.norm(q - p)
    x = np.array([10.0, 10, 0]) - p
    a = np.radians(angle_deg)
    # FOLD's sign: valley +; the flap is on the right of 1->2, a valley lifts it to the front (+z)
    rot = x * np.cos(a) + np.cross(axis, x) * np.sin(-a) + axis * (axis @ x) * (1 - np.cos(a))
    folded = np.vstack([np.c_[V[:3], np.zeros(3)], p + rot])
    cp = CreasePattern(vertices=V, edges=edges, assignment=["B", assignment, "B", "B", "B"],
                       fold_angle=[0, angle_deg, 0, 0, 0], faces=faces, face_kind=["surface", "edge-tuck"],
                       face_element=[0, 0], mesh_scale=10.0, folded=folded, creator="test")
    return cp, mesh


@pytest.mark.parametrize("angle", [-180.0, -120.0, -30.0, 45.0, 150.0])
def test_signed_fold_angle_follows_fold_sign(angle):
    cp, _ = flap_pattern(angle)
    got = signed_fold_angles(cp.edges, cp.faces, cp.folded)
    assert abs(abs(got[1]) - abs(angle)) < 1e-9
    if abs(angle) < 180:
        assert np.sign(got[1]) == np.sign(angle)
    assert np.all(got[[0, 2, 3, 4]] == 0)


def test_exact_flap_passes_every_check_from_the_file(tmp_path):
    cp, mesh = flap_pattern(-180.0)
    path = tmp_path / "flap.fold"
    write_fold(cp, path)
    result = verify_folded_file(path, mesh)
    assert result.check("isometry").ok and result.check("isometry").worst < 1e-12
    assert result.check("surface").ok and result.check("angles").ok, result.summary()
    assert result.check("inside").skipped  # the triangle has a boundary


def test_checks_catch_stretch_wrong_sign_and_surface_off_mesh():
    cp, mesh = flap_pattern(-120.0)
    stretched = CreasePattern(**{**cp.__dict__, "folded": cp.folded + np.array([[0, 0, 0]] * 3 + [[0, 0, 0.01]])})
    assert not verify_folded(stretched, mesh).check("isometry").ok
    wrong = CreasePattern(**{**cp.__dict__, "assignment": ["B", "V", "B", "B", "B"]})
    assert not verify_folded(wrong, mesh).check("angles").ok
    off = CreasePattern(**{**cp.__dict__, "folded": cp.folded + np.array([0, 0, 0.01])})  # rigidly lifted
    assert not verify_folded(off, mesh).check("surface").ok
    stale = CreasePattern(**{**cp.__dict__, "fold_angle": np.array([0, -90.0, 0, 0, 0])})
    assert not verify_folded(stale, mesh).check("angles").ok


def test_winding_number_counts_inside_points():
    """Sphere (genus 0) and annulus (genus 1): 1 well inside, 0 well outside (analytic shapes,
    points kept away from the polygonal approximation's band)."""
    trimesh = pytest.importorskip("trimesh")
    rng = np.random.default_rng(1)
    pts = rng.uniform(-1.2, 1.2, size=(600, 3))
    sphere = trimesh.creation.icosphere(subdivisions=3)
    r = np.linalg.norm(pts, axis=1)
    w = winding_numbers(pts, sphere.vertices[sphere.faces])
    far = (r < 0.95) | (r > 1.01)
    assert np.allclose(w[far], (r[far] < 0.95).astype(float), atol=1e-9)
    ring = trimesh.creation.annulus(0.4, 1.0, 0.5, sections=64)
    rho, z = np.hypot(pts[:, 0], pts[:, 1]), pts[:, 2]
    w = winding_numbers(pts, ring.vertices[ring.faces])
    inside = (rho > 0.41) & (rho < 0.99) & (np.abs(z) < 0.24)
    outside = (rho < 0.39) | (rho > 1.01) | (np.abs(z) > 0.26)
    assert np.allclose(w[inside], 1.0, atol=1e-9) and np.allclose(w[outside], 0.0, atol=1e-9)
    assert inside.sum() > 20 and outside.sum() > 20


def test_known_windings_compute_each_new_position_once(monkeypatch):
    """KnownWindings (fold_exact's outside rounds) gives winding_numbers' answers; after five of
    600 points move, the next call computes those five only."""
    trimesh = pytest.importorskip("trimesh")
    from origamifab.pattern import verify_folded

    sphere = trimesh.creation.icosphere(subdivisions=2)
    tris = sphere.vertices[sphere.faces]
    pts = np.random.default_rng(2).uniform(-1.2, 1.2, size=(600, 3))
    known = verify_folded.KnownWindings(tris)
    assert np.array_equal(known(pts), winding_numbers(pts, tris))
    counted = []
    real = verify_folded.winding_numbers
    monkeypatch.setattr(verify_folded, "winding_numbers", lambda p, t: counted.append(len(p)) or real(p, t))
    pts[:5] *= 0.5
    assert np.array_equal(known(pts), real(pts, tris)) and counted == [5]


def test_triangle_crossing_test():
    base = np.array([[[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]])
    through = np.array([[[0.5, 0.5, -1], [0.5, 0.5, 1], [1.0, 0.2, 1]]])  # pierces the base
    hinge = np.array([[[0.0, 0, 0], [2, 0, 0], [1, 0, -1]]])  # shares the base's side, below it
    above = np.array([[[0.0, 0, 1], [2, 0, 1], [0, 2, 1]]])
    edge_touch = np.array([[[1.0, 1, 0], [1, 1, -1], [0.3, 0.3, -1]]])  # touches at a point of a side
    ta = np.concatenate([through, hinge, above, edge_touch])
    tb = np.repeat(base, 4, axis=0)
    assert crossing_pairs(ta, tb, 1e-9).tolist() == [0]


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 60), st.integers(0, 30), st.floats(0.0, 0.2), st.integers(0, 2**32 - 1))
def test_overlapping_boxes_are_those_of_the_all_pairs_test(n_a, n_b, tol, seed):
    """overlapping_boxes (a sweep along x) finds the same pairs as comparing every box with every
    other, touching and within-tol pairs included (corners on a coarse grid, so boxes often
    share a face or a corner exactly)."""
    from origamifab.pattern.verify_folded import overlapping_boxes

    rng = np.random.default_rng(seed)

    def boxes(n):
        lo = rng.integers(0, 8, (n, 3)) / 4.0
        return lo, lo + rng.integers(0, 4, (n, 3)) / 4.0

    (lo_a, hi_a), (lo_b, hi_b) = boxes(n_a), boxes(n_b)
    ia, ib = overlapping_boxes(lo_a, hi_a, lo_b, hi_b, tol)
    hit = ((lo_a[:, None] <= hi_b[None] + tol) & (lo_b[None] <= hi_a[:, None] + tol)).all(axis=2)
    assert sorted(zip(ia.tolist(), ib.tolist())) == sorted(zip(*(k.tolist() for k in np.nonzero(hit))))
    assert (np.diff(ia) >= 0).all()  # in order of a


def test_the_two_ends_of_a_short_flat_valley_stay_two_corners():
    """flat_classes merges the corners that a flat valley folds onto each other (a corner and its
    mirror image, within MERGE_REL of the sheet): an end of the valley is its own mirror image,
    and is not merged with the other end even where the valley is shorter than that tolerance;
    the two corners that do mirror each other are merged."""
    from origamifab.origamizer.mirror_corners import MERGE_REL, flat_classes

    short = 0.3 * MERGE_REL * 20.0  # the sheet is 20 wide
    V = np.array([[0.0, 0.0], [0.0, short], [-10.0, 0.0], [10.0, 0.0], [0.0, 20.0]])
    faces = [[0, 1, 2], [1, 0, 3]]  # mirror images across the valley 0-1
    edges = np.array([[0, 1], [1, 2], [2, 0], [0, 3], [3, 1], [1, 4]])
    cp = CreasePattern(vertices=V, edges=edges, assignment=["V", "B", "B", "B", "B", "B"],
                       fold_angle=[180.0, 0, 0, 0, 0, 0], faces=faces, face_kind=["vertex-tuck"] * 2,
                       face_element=[0, 0], creator="test")
    cls = flat_classes(cp, np.zeros(len(V), dtype=bool))
    assert cls[0] != cls[1] and cls[2] == cls[3]


def test_two_close_corners_of_a_face_are_not_merged_with_each_others_mirror():
    """Two corners of one face closer than MERGE_REL of the sheet (a crimp made such on the
    1280-face icosphere) each merge with their own mirror image only: each mirror is within the
    tolerance of both, but the nearer one, and within MIRROR_REL of the faces' shortest side, is
    the mirror."""
    from origamifab.origamizer.mirror_corners import MERGE_REL, flat_classes

    close = 0.3 * MERGE_REL * 200.0  # the sheet is 200 wide
    V = np.array([[100.0, 0.0], [100.0, 200.0], [0.0, 100.0 + close], [0.0, 100.0],
                  [200.0, 100.0], [200.0, 100.0 + close]])
    faces = [[0, 1, 2, 3], [1, 0, 4, 5]]  # mirror images across the valley 0-1
    edges = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 4], [4, 5], [5, 1]])
    cp = CreasePattern(vertices=V, edges=edges, assignment=["V"] + ["B"] * 6, fold_angle=[180.0] + [0.0] * 6,
                       faces=faces, face_kind=["vertex-tuck"] * 2, face_element=[0, 0], creator="test")
    cls = flat_classes(cp, np.zeros(len(V), dtype=bool))
    assert cls[3] == cls[4] and cls[2] == cls[5] and cls[2] != cls[3]


@pytest.mark.parametrize("offset, merged", [(1e-9, True), (1e-7, False)])
def test_corners_that_are_not_quite_mirror_images_keep_their_own_positions(offset, merged):
    """A corner and its mirror image across a flat valley are one corner only where the image
    lies within MIRROR_REL of the faces' shortest side (merging them otherwise stretches those
    faces by more than ISOMETRY_TOL): on the 1280-face icosphere a Voronoi vertex 4e-6 of such a
    side off an edge molecule's axis made two tuck faces that no folded form lays on each other.
    Both offsets here are within MERGE_REL of the sheet."""
    from origamifab.origamizer.folded_form import ISOMETRY_TOL
    from origamifab.origamizer.mirror_corners import MERGE_REL, MIRROR_REL, flat_classes

    side = 0.01  # the faces' shortest sides are about this long; the sheet is 20 wide
    assert MIRROR_REL == ISOMETRY_TOL and offset < MERGE_REL * 20.0
    assert (offset / side < MIRROR_REL) == merged
    V = np.array([[0.0, 0.0], [0.0, side], [-side, 0.5 * side], [side, 0.5 * side + offset], [0.0, 20.0]])
    faces = [[0, 1, 2], [1, 0, 3]]  # mirror images across the valley 0-1, but for the offset
    edges = np.array([[0, 1], [1, 2], [2, 0], [0, 3], [3, 1], [1, 4]])
    cp = CreasePattern(vertices=V, edges=edges, assignment=["V", "B", "B", "B", "B", "B"],
                       fold_angle=[180.0, 0, 0, 0, 0, 0], faces=faces, face_kind=["vertex-tuck"] * 2,
                       face_element=[0, 0], creator="test")
    cls = flat_classes(cp, np.zeros(len(V), dtype=bool))
    assert (cls[2] == cls[3]) == merged and cls[0] != cls[1]


def test_fold_exact_recovers_an_exact_flap_from_a_perturbed_start():
    cp, mesh = flap_pattern(-150.0)
    start = CreasePattern(**{**cp.__dict__, "folded": cp.folded + np.array([[0, 0, 0]] * 3 + [[0.3, -0.2, -0.4]])})
    out = fold_exact(start, mesh)
    r = verify_folded(out, mesh)
    assert r.ok, r.summary()
    assert r.check("isometry").worst < 1e-10
    assert out.fold_angle[1] < 0  # still a mountain: the flap hangs behind the surface


def test_fold_exact_puts_a_flap_that_starts_in_front_behind_the_surface():
    cp, mesh = flap_pattern(-150.0)
    front = CreasePattern(**{**cp.__dict__, "folded": cp.folded * np.array([1, 1, -1])})  # valley-folded
    out = fold_exact(front, mesh)
    assert out.folded[3, 2] < 0  # behind the surface (the mesh's normal is +z)
    assert out.assignment[1] == "M" and out.fold_angle[1] < 0
    assert verify_folded(out, mesh).ok


def test_fold_exact_refuses_a_tuck_that_cannot_hide():
    """Two tuck faces pin the tuck corner at its flat position (its distances to all three surface
    corners are fixed). Mesh vertex 1 also has a face hanging straight down from the hypotenuse,
    and that flat position is 7 units in front of it: there is no way to hide the tuck."""
    cp, _ = flap_pattern(-150.0)
    mesh = PolyMesh(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0.5, 0.5, -0.7]]), ((0, 1, 2), (2, 1, 3)), name="hinge")
    pinned = CreasePattern(vertices=cp.vertices, edges=np.vstack([cp.edges, [[0, 3]]]), assignment=cp.assignment + ["M"],
                           fold_angle=np.r_[cp.fold_angle, -90.0], faces=cp.faces + [[0, 1, 3]],
                           face_kind=["surface", "vertex-tuck", "vertex-tuck"], face_element=[0, 1, 1],
                           mesh_scale=10.0, folded=cp.folded, creator="test")
    with pytest.raises(DesignError, match="no exact folded form: the vertex molecule of mesh vertex 1 "):
        fold_exact(pinned, mesh)


@pytest.mark.parametrize("name", ["cube", "octahedron", "saddle", "bump"])
def test_fold_exact_folds_a_designed_pattern_with_crimps(name):
    """With crimp creases (origamizer.crimp) the designed examples fold exactly: every face
    isometric within 1e-6, the surface on the mesh, tucks behind it (inside a closed mesh), no
    tuck face crossing the surface, every crease's angle and assignment from the folded form; the
    crimps add creases only inside tuck flaps (the surface polygons stay whole). (The torus folds
    too, in ~6 s, and the bunny, in ~2 minutes: tests/bench/bench_folded.py.)"""
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.design import design

    mesh = load_mesh(EXAMPLES / f"{name}.obj")
    cp, _ = design(mesh)
    crimped = add_crimps(cp)
    assert len(crimped.faces) > len(cp.faces) and crimped.assignment.count("U") > 0
    def surface(p):
        return sorted(map(tuple, (f for f, k in zip(p.faces, p.face_kind) if k == "surface")))
    assert surface(crimped) == surface(cp)
    edges = {tuple(sorted(e)) for e in crimped.edges.tolist()}
    sides = {tuple(sorted((a, b))) for face in crimped.faces for a, b in zip(face, face[1:] + face[:1])}
    assert sides == edges  # every face side is a crease edge and every edge a face side
    out = fold_exact(crimped, mesh)
    result = verify_folded(out, mesh)
    assert result.ok, result.summary()
    assert result.check("isometry").worst <= 1e-6
    assert "U" not in out.assignment


@pytest.mark.parametrize("name", ["cube", "saddle"])
def test_designed_surface_is_exact_and_exports_read_back(name, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    mesh_path = EXAMPLES / f"{name}.obj"
    fold, obj, glb, png = (tmp_path / f"{name}.{s}" for s in ("fold", "obj", "glb", "png"))
    proc = subprocess.run([sys.executable, "-m", "origamifab", "design", str(mesh_path), "-o", str(fold),
                           "-o", str(obj), "-o", str(glb), "--preview", str(png)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "preview rendered in" in proc.stdout
    cp = read_fold(fold)
    mesh = load_mesh(mesh_path)
    result = verify_folded(cp, mesh)
    assert result.check("surface").ok and result.check("surface").worst < 1e-9, result.summary()
    # OBJ: every pattern vertex at its folded position, faces grouped by molecule kind
    text = obj.read_text().splitlines()
    verts = np.array([[float(v) for v in line.split()[1:]] for line in text if line.startswith("v ")])
    assert np.allclose(verts, cp.folded, atol=1e-6)
    groups: dict[str, int] = {}
    current = None
    for line in text:
        if line.startswith("g "):
            current = line[2:]
        elif line.startswith("f "):
            groups[current] = groups.get(current, 0) + 1
    assert groups == {k: cp.face_kind.count(k) for k in set(cp.face_kind)}
    # GLB: the surface node's area is the mesh's area scaled
    scene = trimesh.load(glb)
    surface = scene.geometry["surface"]
    area = 0.0
    for f in mesh.faces:
        p = mesh.vertices[list(f)]
        area += 0.5 * np.linalg.norm(np.cross(p[1:-1] - p[0], p[2:] - p[0]).sum(axis=0))
    assert abs(surface.area - area * cp.mesh_scale ** 2) < 1e-6 * area * cp.mesh_scale ** 2
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_export_names_are_user_errors_and_leave_no_file(tmp_path):
    cp, _ = flap_pattern()
    with pytest.raises(UserError, match=r"x\.stl: a folded mesh is \.obj or \.glb"):
        write_folded_mesh(cp, tmp_path / "x.stl")
    flat = CreasePattern(**{**cp.__dict__, "folded": None})
    with pytest.raises(UserError, match="the crease pattern has no folded form"):
        write_folded_mesh(flat, tmp_path / "x.obj")
    assert list(tmp_path.iterdir()) == []
    proc = subprocess.run([sys.executable, "-m", "origamifab", "design", str(EXAMPLES / "cube.obj"), "-o",
                           str(tmp_path / "c.fold"), "--preview", str(tmp_path / "c.jpg")], capture_output=True, text=True)
    assert proc.returncode == 2 and "preview" in proc.stderr and not list(tmp_path.iterdir())


@pytest.mark.parametrize("source", ["flap", "cube exact"])
def test_npm_fold_reads_back_the_same_graph(tmp_path, source):
    """The npm package `fold` loads our file (a hand-made flap, and the designed cube with its
    crimps, sinks and exact folded form) and sees the same vertices, edges and faces."""
    if shutil.which("node") is None or shutil.which("npm") is None:
        pytest.skip("node/npm not installed")
    if source == "flap":
        cp, _ = flap_pattern()
    else:
        from origamifab.origamizer.design import design

        cp, _ = design(EXAMPLES / "cube.obj", fold="exact")
    path = tmp_path / "flap.fold"
    write_fold(cp, path)
    install = subprocess.run(["npm", "install", "--no-audit", "--no-fund", "--silent", "fold"], cwd=tmp_path,
                             capture_output=True, text=True, timeout=25)
    loads = subprocess.run(["node", "-e", "require('fold')"], cwd=tmp_path, capture_output=True, timeout=20)
    if install.returncode != 0 or loads.returncode != 0:
        pytest.skip("npm package fold not installable here (offline?)")
    script = ("const FOLD=require('fold');const fs=require('fs');"
              "const f=JSON.parse(fs.readFileSync(process.argv[1]));"
              "FOLD.convert.edges_vertices_to_vertices_vertices_sorted(f);"
              "console.log(JSON.stringify({v:f.vertices_coords.length,e:f.edges_vertices.length,"
              "f:f.faces_vertices.length,vv:f.vertices_vertices.map(x=>x.length)}));")
    out = subprocess.run(["node", "-e", script, str(path)], cwd=tmp_path, capture_output=True, text=True, timeout=20)
    assert out.returncode == 0, out.stderr  # the package reads our file, and sorts its vertices' neighbours
    got = json.loads(out.stdout)
    assert (got["v"], got["e"], got["f"]) == (len(cp.vertices), len(cp.edges), len(cp.faces))
    degree = np.bincount(cp.edges.ravel(), minlength=len(cp.vertices))
    assert got["vv"] == degree.tolist()


def test_design_fold_exact_writes_a_pattern_both_verifiers_accept(tmp_path):
    """`origamifab design --fold exact`: the .fold carries the crimped pattern with its exact
    folded form; the flat-pattern verifier and the folded-form checks both accept it."""
    from origamifab.pattern.verify import verify_file

    mesh_path = EXAMPLES / "saddle.obj"
    out = tmp_path / "saddle.fold"
    proc = subprocess.run([sys.executable, "-m", "origamifab", "design", str(mesh_path), "-o", str(out),
                           "--fold", "exact"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "folded form: exact" in proc.stdout
    mesh = load_mesh(mesh_path)
    flat = verify_file(out, mesh)
    assert flat.ok, flat.summary()
    cp = read_fold(out)
    folded = verify_folded(cp, mesh)
    assert folded.ok and folded.check("isometry").worst <= 1e-6, folded.summary()
    assert set(cp.assignment) <= {"M", "V", "F", "B"}
    # the file says its folded form is exact, so verify checks that too: a tuck vertex moved by
    # 1% of an edge in the file is a violation of the flat-pattern verifier as well
    assert cp.folded_exact and flat.stats["folded_form"] == "exact"
    data = json.loads(out.read_text())
    frame = data["file_frames"][0]["vertices_coords"]
    faces = list(zip(data["faces_vertices"], data["faces_origamifab:kind"]))
    on_surface = {v for f, kind in faces if kind == "surface" for v in f}
    tuck = next(v for f, kind in faces if kind == "vertex-tuck" for v in f if v not in on_surface)
    edge = np.linalg.norm(mesh.vertices[mesh.edges[:, 0]] - mesh.vertices[mesh.edges[:, 1]], axis=1).mean()
    frame[tuck][2] += 0.01 * cp.mesh_scale * edge
    out.write_text(json.dumps(data))
    moved = verify_file(out, mesh)
    assert not moved.ok and "folded" in moved.checks_failed(), moved.summary()


def _random_heights(data):
    from _solver_meshes import height_grid

    n = 2
    h = np.array(data.draw(st.lists(st.floats(-0.6, 0.6), min_size=(n + 1) ** 2, max_size=(n + 1) ** 2), label="z"))
    return height_grid(n, n, z=lambda x, y: float(h[int(x) * (n + 1) + int(y)]), name="random heights")


@settings(max_examples=4, deadline=None)
@given(st.data())
def test_fold_exact_on_random_height_fields_is_exact_or_refuses(data):
    """Random triangulated height fields (open, convex and saddle vertices): fold_exact either
    returns a folded form that passes every independent check, or refuses with a DesignError
    naming a molecule; it never returns a stretched or visible tuck."""
    from origamifab.mesh.cut import cut
    from origamifab.origamizer.crease import crease
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.solve import solve

    mesh = _random_heights(data)
    try:
        cp = crease(solve(cut(mesh)))
    except DesignError:
        return  # no valid flat pattern: not this test's business
    try:
        out = fold_exact(add_crimps(cp), mesh)
    except DesignError as exc:
        assert "molecule" in str(exc)
        return
    result = verify_folded(out, mesh)
    assert result.ok, result.summary()
    assert result.check("isometry").worst <= 1e-6


def test_a_refusal_by_the_hidden_checks_names_the_molecule():
    """A height field (found by the test above) whose exact form has a tuck face crossing a surface
    face: the refusal names the face and the molecule it is in, as the other refusals do."""
    from _solver_meshes import height_grid
    from origamifab.mesh.cut import cut
    from origamifab.origamizer.crease import crease
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.solve import solve

    h = [0.0, 0.6, 0.0, -0.5709539514491387, 0.2619550262396805, 0.0, 0.4, -0.4709134628022982, 0.0]
    mesh = height_grid(2, 2, z=lambda x, y: h[int(x) * 3 + int(y)], name="random heights")
    with pytest.raises(DesignError, match=r"crossing check .* at face \d+ .*, in the edge molecule of mesh edge \d+"):
        fold_exact(add_crimps(crease(solve(cut(mesh)))), mesh)


def test_flipped_tucks_fold_exactly_on_the_other_side(tmp_path):
    """`design --fold exact --flip-tucks` on a surface with a boundary: the file says so
    (origamifab:tucks), both verifiers accept it against the mesh as given, and every tuck point is
    on the side the face normals point to (the saddle is a height field with normals up: above it)."""
    from scipy.interpolate import LinearNDInterpolator

    from origamifab.pattern.verify import verify_file

    mesh_path = EXAMPLES / "saddle.obj"
    out = tmp_path / "flipped.fold"
    proc = subprocess.run([sys.executable, "-m", "origamifab", "design", str(mesh_path), "-o", str(out),
                           "--fold", "exact", "--flip-tucks", "--trials", "1"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    mesh = load_mesh(mesh_path)
    assert verify_file(out, mesh).ok
    cp = read_fold(out)
    assert cp.tucks_flipped
    folded = verify_folded(cp, mesh)
    assert folded.ok and folded.check("isometry").worst <= 1e-6, folded.summary()
    V = mesh.vertices * cp.mesh_scale
    normal = np.cross(V[mesh.faces[0][1]] - V[mesh.faces[0][0]], V[mesh.faces[0][2]] - V[mesh.faces[0][0]])
    assert normal[2] > 0
    tuck = np.unique(np.concatenate([f for f, k in zip(cp.faces, cp.face_kind) if k != "surface"]))
    height = cp.folded[tuck, 2] - LinearNDInterpolator(V[:, :2], V[:, 2])(cp.folded[tuck, :2])
    height = height[np.isfinite(height)]
    assert len(height) > 100 and (height > -1e-6 * float(np.ptp(V))).all() and (height > 1e-6).sum() > 100


def test_a_boundary_tuck_folds_once_its_fins_turn(monkeypatch):
    """A height field whose tuck at boundary vertex 3 has no exact form with the boundary fins
    straight behind their faces (there the tuck's corner angle is less than the angle between the
    fins' ends): turning the fins lets it fold, and the result passes every check."""
    from _solver_meshes import height_grid

    from origamifab.mesh.cut import cut
    from origamifab.origamizer import tuck_fallbacks
    from origamifab.origamizer.crease import crease
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.solve import solve

    h = [-0.24, -0.093, -0.566, -0.451, 0.205, 0.177, 0.138, -0.14, 0.597]
    mesh = height_grid(2, 2, z=lambda x, y: h[int(x) * 3 + int(y)], name="heights")
    crimped = add_crimps(crease(solve(cut(mesh))))
    out = fold_exact(crimped, mesh)
    result = verify_folded(out, mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    monkeypatch.setattr(tuck_fallbacks, "BOUNDARY_TURNS", ())
    monkeypatch.setattr(tuck_fallbacks, "FIN_TURNS", ())  # (one fin turned, it folds but crosses a face)
    with pytest.raises(DesignError, match="vertex 3 .*on the disk's boundary.*avoids that vertex"):
        fold_exact(crimped, mesh)


def test_the_folded_form_is_the_same_on_any_number_of_threads(monkeypatch):
    """fold_exact solves the groups' first attempts, the held rounds, the polish and the fin turns
    WORKERS at a time, and a group again where an earlier group's fallbacks moved its inputs: the
    result is the one a single thread gives, position for position, on a height field whose tuck
    needs the restarts."""
    from _solver_meshes import height_grid

    from origamifab.mesh.cut import cut
    from origamifab.origamizer import folded_form, group_solve
    from origamifab.origamizer.crease import crease
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.solve import solve

    h = [0.512909, 0.561511, -0.582352, 0.436368, 0.577434, 0.548652, -0.421483, 0.567155, 0.467923]
    mesh = height_grid(2, 2, z=lambda x, y: h[int(x) * 3 + int(y)], name="heights")
    crimped = add_crimps(crease(solve(cut(mesh))))
    monkeypatch.setattr(group_solve, "WORKERS", 1)  # every pool of the fold
    alone = fold_exact(crimped, mesh)
    monkeypatch.setattr(group_solve, "WORKERS", 3)
    monkeypatch.setattr(folded_form, "LOOKAHEAD", 4)
    together = fold_exact(crimped, mesh)
    assert np.array_equal(alone.folded, together.folded) and alone.assignment == together.assignment


@settings(max_examples=20, deadline=None)
@given(st.lists(st.booleans(), max_size=9), st.integers(1, 4), st.integers(0, 2**32 - 1))
def test_the_fin_turns_tried_side_by_side_give_the_first_that_folds(folds, workers, seed):
    """first_of (the fin turns of turned_fins, WORKERS at a time) returns the result of the first
    choice, in order, whose attempt succeeds, however long each attempt takes; the choices after
    it that were started get their cancel flag set (the solver stops those), no other does."""
    import time
    from unittest import mock

    from origamifab.origamizer import group_solve, tuck_fallbacks

    delay = np.random.default_rng(seed).uniform(0, 0.003, len(folds))
    flags = {}

    def attempt(k, cancel):
        flags[k] = cancel
        time.sleep(delay[k])  # later choices may finish first
        return np.array([k]) if folds[k] else None

    with mock.patch.object(group_solve, "WORKERS", workers):
        found = tuck_fallbacks.first_of(attempt, iter(range(len(folds))))
    expected = next((k for k, ok in enumerate(folds) if ok), None)
    assert (found is None) if expected is None else found.tolist() == [expected]
    time.sleep(0.01)  # (a cancelled attempt may still be starting)
    cancelled = sorted(k for k, flag in flags.items() if flag[0])
    assert cancelled == ([] if expected is None else sorted(k for k in flags if k > expected))


@pytest.mark.parametrize("points, count", [(89, 32), (137, 32), (207, 23), (337, 14), (5000, 4)])
def test_a_large_tuck_tries_fewer_fin_turns(points, count):
    """Each fin turn solves the whole tuck again: a tuck of many points tries fewer of them
    (FIN_CHOICE_POINTS / points, at least MIN_FIN_CHOICES, at most MAX_FIN_CHOICES), the single
    turns first, in the same order whatever the count."""
    from origamifab.origamizer.tuck_fallbacks import FIN_TURNS, MAX_FIN_CHOICES, fin_choices

    fins = [(0, 1), (1, 2), (2, 3), (3, 4)]
    every = fin_choices(fins, 1)
    assert len(every) == MAX_FIN_CHOICES and every[:len(FIN_TURNS)] == [{fins[0]: t} for t in FIN_TURNS]
    assert fin_choices(fins, points) == every[:count]


def test_tucks_that_levenberg_marquardt_folds_flat_fold_from_restarts(monkeypatch):
    """Where every solve from a tuck's own starts ends in a local minimum (as Levenberg-Marquardt
    does on some height fields within 3000 steps: crimps folded fully back, stretched by 3%; which
    ones, and whether it crawls out, changes with the CPU's last bits), the random restarts
    (perturbed starts, the lengths by the dogleg, then the half-spaces) find the exact form, which
    passes every check; without restarts the design is refused, naming the vertex. The traps are
    made here: every solve of a tuck the restarts take (of at most RESTART_MAX_POINTS points: the
    height field's eight on its boundary, not the middle's 48) reports failure outside the
    restarts (its start kept), so each of those tucks must come from a restart."""
    import threading

    from _solver_meshes import height_grid

    from origamifab.mesh.cut import cut
    from origamifab.origamizer import folded_form, group_solve, tuck_fallbacks
    from origamifab.origamizer.crease import crease
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.solve import solve

    h = [-0.283444, 0.383858, 0.432607, -0.45259, 0.370531, 0.368747, 0.088413, -0.125354, 0.086796]
    mesh = height_grid(2, 2, z=lambda x, y: h[int(x) * 3 + int(y)], name="heights")
    crimped = add_crimps(crease(solve(cut(mesh))))
    solve_part, restarted, restarting = group_solve.solve_part, tuck_fallbacks.restarted, threading.local()
    restarts: list[bool] = []

    def trapped(Y, part, *args, **kwargs):
        if getattr(restarting, "on", False) or len(part) > tuck_fallbacks.RESTART_MAX_POINTS:
            return solve_part(Y, part, *args, **kwargs)
        return Y, np.inf, np.inf

    def counted(*args, **kwargs):
        restarting.on = True
        try:
            found = restarted(*args, **kwargs)
        finally:
            restarting.on = False
        restarts.append(found is not None)
        return found

    for module in (folded_form, group_solve, tuck_fallbacks):  # every solve but the restarts' is trapped
        monkeypatch.setattr(module, "solve_part", trapped)
    monkeypatch.setattr(folded_form, "restarted", counted)
    result = verify_folded(fold_exact(crimped, mesh, max_iter=3000), mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    assert len(restarts) == 8 and all(restarts)
    monkeypatch.setattr(tuck_fallbacks, "RESTARTS", 0)
    with pytest.raises(DesignError, match=r"mesh vertex \d+ stays stretched"):
        fold_exact(crimped, mesh, max_iter=3000)
    monkeypatch.undo()  # with the defaults (MAX_ITER steps, the restarts, no traps) it folds
    result = verify_folded(fold_exact(crimped, mesh), mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()


def test_a_generated_closed_box_folds_exactly_with_its_tucks_inside(tmp_path):
    """A box of two unit cubes (voxels, 10 quads, closed, not an example): `design` with the exact
    folded form writes a .fold whose folded form passes every check from the file, tucks inside."""
    from _meshes import voxels

    from origamifab.origamizer.design import design

    mesh = voxels({(0, 0, 0), (1, 0, 0)}, name="bar")
    cp, report = design(mesh, fold="exact")
    write_fold(cp, tmp_path / "bar.fold")
    result = verify_folded_file(tmp_path / "bar.fold", mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    assert result.check("inside").ok and report["folded_form"]["sunk"] >= 1
    assert report["folded_form"]["crimp_creases"] == 2  # the first crimps fold it


def test_a_sharp_cone_folds_exactly_with_more_crimp_creases_where_two_do_not(tmp_path):
    """A hexagonal cone (trimesh's, height 1.5 over the unit circle; its apex on the cut): with
    two crimp creases a flap its apex's tuck mostly stays stretched (7e-5; with 2e-16 noise on
    the vertices, one run in four folds so: bench_noise), and with three (crimp.FINE_FRACTIONS,
    design's second try) it folds; either way the written .fold passes every check from the
    file. The status lines (what the command shows on a terminal) say which layout is folded
    with which crimps, and why two did not fold where they did not."""
    import trimesh

    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.design import design

    trimesh.creation.cone(radius=1.0, height=1.5, sections=6).export(tmp_path / "cone6.obj")
    mesh = load_mesh(tmp_path / "cone6.obj")  # as the command loads it (the vertex order matters)
    lines: list[str] = []
    cp, report = design(mesh, fold="exact", status=lines.append)
    crimps = report["folded_form"]["crimp_creases"]
    assert lines[0].startswith("layout 1 (efficiency ") and lines[0].endswith("folding with 2 crimp creases a flap")
    assert lines[-1].endswith(f"folding with {crimps} crimp creases a flap")
    if crimps == 3:
        assert lines[1].startswith("layout 1 ") and "it does not fold so (no exact folded form: " in lines[1]
    else:
        assert crimps == 2 and len(lines) == 1
    write_fold(cp, tmp_path / "cone6.fold")
    result = verify_folded_file(tmp_path / "cone6.fold", mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    assert result.check("inside").ok and result.check("crossing").ok


def test_a_refusal_at_a_sharp_vertex_on_the_cut_says_it_is_sharp(tmp_path):
    """A 16-sided cone of height 2 over the unit circle: its apex (its faces' angles sum to 160
    degrees) is on the cut in every layout, and its tuck stays stretched in the two tried. The
    refusal says the vertex is sharp and to design with --fold approximate; it does not ask for a
    cut that avoids it (no layout does), and of splitting its faces it says only that it sometimes
    helps (its edge tucks are wider than the proxy, but split 2 x 2 it is refused just the same;
    a wedge's sharp vertices fold split so), not the coarse mesh's advice."""
    import trimesh

    from origamifab.errors import DesignError
    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.design import design
    from origamifab.origamizer.folded_form import _sharp_angle_sum

    trimesh.creation.cone(radius=1.0, height=2.0, sections=16).export(tmp_path / "cone16.obj")
    mesh = load_mesh(tmp_path / "cone16.obj")
    apex = int(np.argmax(mesh.vertices[:, 2]))
    apex_angles = 32 * np.degrees(np.arcsin(np.sin(np.pi / 16) / np.sqrt(5)))  # 16 faces' (slant sqrt(5))
    assert _sharp_angle_sum(mesh, apex) == pytest.approx(apex_angles, rel=1e-6)  # the .obj rounds
    assert all(_sharp_angle_sum(mesh, v) is None for v in range(mesh.n_vertices) if v != apex)
    with pytest.raises(DesignError) as refused:
        design(mesh, fold="exact")
    message = str(refused.value)
    assert f"the vertex molecule of mesh vertex {apex} stays stretched" in message
    assert f"mesh vertex {apex} is sharp (its faces' angles sum to 160 degrees)" in message
    assert "--fold approximate" in message
    assert "avoids that vertex" not in message and "--subdivide 2, say" not in message
    assert "its faces split, --subdivide auto tries 2 to 6, sometimes do" in message


def test_a_cylinder_whose_edge_tucks_the_splits_alone_leave_too_wide_folds_exactly(tmp_path):
    """trimesh's 12-sided cylinder of height 1: splitting only the edge molecules whose split keeps
    the layout valid left its edge tucks up to 2.4 edge lengths wider than the tuck proxy allows,
    and a fin's point outside the solid in every layout tried (the twenty-fourth session: refused,
    and with --subdivide 2 too). With the widths solved again for all of them split
    (splitting.fix_condition_11), (11) holds everywhere and the written .fold passes every check
    from the file, tucks inside and crossing no surface face."""
    import trimesh

    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.design import design

    trimesh.creation.cylinder(radius=1.0, height=1.0, sections=12).export(tmp_path / "cyl12.obj")
    mesh = load_mesh(tmp_path / "cyl12.obj")
    cp, report = design(mesh, fold="exact")
    assert report["conditions"]["11"]["violations"] == 0
    write_fold(cp, tmp_path / "cyl12.fold")
    result = verify_folded_file(tmp_path / "cyl12.fold", mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    assert result.check("inside").ok and result.check("crossing").ok


def test_a_flattened_box_split_2_x_2_folds_exactly(tmp_path):
    """A box of 2 x 2 x 0.5 (trimesh's, 12 triangles) split 2 x 2: its smallest vertex molecules
    have a radius of 4e-3 of the layout, where crease's old merge tolerance (1e-8 of the layout)
    moved a Voronoi vertex onto a side's midpoint by 2e-6 of that radius, and the folded form,
    splitting the difference of its mountains' lengths, stayed stretched by 1.000001e-6. Now every
    mountain from a vertex to the corners of one mesh vertex (which all fold to one point) has
    the same length within voronoi.EXACT_REL, and the exact design verifies from its file."""
    import trimesh

    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.design import design
    from origamifab.origamizer.voronoi import EXACT_REL

    trimesh.creation.box(extents=[2.0, 2.0, 0.5]).export(tmp_path / "slab.obj")
    mesh = load_mesh(tmp_path / "slab.obj")
    flat, _ = design(mesh, subdivide=2)
    mountains = flat.edges[[a == "M" for a in flat.assignment]]
    both_ways = np.concatenate([mountains, mountains[:, ::-1]])
    lengths = np.linalg.norm(flat.vertices[both_ways[:, 0]] - flat.vertices[both_ways[:, 1]], axis=1)
    # each vertex's mountains grouped by the point their other ends fold to
    groups: dict[tuple, list[float]] = {}
    for (p, q), length in zip(both_ways.tolist(), lengths):
        groups.setdefault((p, *flat.folded[q].tolist()), []).append(length)
    spread = max(max(g) / min(g) - 1 for g in groups.values())
    assert 0 < spread <= EXACT_REL
    cp, report = design(mesh, fold="exact", subdivide=2)
    write_fold(cp, tmp_path / "slab.fold")
    result = verify_folded_file(tmp_path / "slab.fold", mesh)  # the file says subdivide 2
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    assert result.check("inside").ok and result.check("crossing").ok


def test_a_box_of_12_triangles_folds_a_later_layout(tmp_path):
    """trimesh's unit box (12 triangles): its most efficient layout (0.138) does not fold exactly
    (with 12 default trials, none of the first three did, and its wider search's fourth folded),
    so design folds the next ones (at most wider_exact_layouts(mesh)); one of them folds, and its
    .fold passes every check from the file."""
    import trimesh

    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.design import design, wider_exact_layouts

    trimesh.creation.box().export(tmp_path / "box.obj")
    mesh = load_mesh(tmp_path / "box.obj")
    lines: list[str] = []
    cp, report = design(mesh, fold="exact", status=lines.append)
    folded = [line for line in lines if line.endswith("folding with 2 crimp creases a flap")]
    assert 1 < len(folded) <= wider_exact_layouts(mesh) == 12
    assert report["folded_form"]["layouts_refused"] == len(folded) - 1
    write_fold(cp, tmp_path / "box.fold")
    result = verify_folded_file(tmp_path / "box.fold", mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    assert result.check("inside").ok and result.check("crossing").ok


def test_a_generated_l_of_three_cubes_folds_exactly_with_its_tucks_inside(tmp_path):
    """A non-convex closed mesh: an L of three cubes, each face split 2 x 2 (voxels of half the
    size, 56 quads; its flat vertices and the vertices on its straight edges have tucks that lie
    against the surface, 1e-5 edge lengths behind it, where the default margin is 1e-3). `design`
    with the exact folded form writes a .fold whose folded form passes every check from the file,
    with the tucks inside the solid (with SMALL_MARGINS down to 3e-5 only, it failed at the
    straight edge's vertex (4, 2, 1), stretched 1e-4)."""
    from _meshes import voxels

    from origamifab.origamizer.design import design

    cubes = {(0, 0, 0), (1, 0, 0), (0, 1, 0)}
    mesh = voxels({(2 * x + i, 2 * y + j, 2 * z + k) for x, y, z in cubes for i in (0, 1) for j in (0, 1)
                   for k in (0, 1)}, name="L")
    assert mesh.n_faces == 56
    cp, report = design(mesh, fold="exact")
    write_fold(cp, tmp_path / "L.fold")
    result = verify_folded_file(tmp_path / "L.fold", mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    assert result.check("inside").ok and result.check("crossing").ok


def test_a_refined_genus_2_slab_has_an_exact_folded_form():
    """Genus 2: a voxel slab 5 x 3 with two holes, each face split 2 x 2 (200 quads). Its layout
    has ladder-shaped vertex molecules whose corners are nearly cocircular (1e-4 of the radius):
    crease keeps their two Voronoi vertices and the short valley between (merged, the mountains
    could not all keep their lengths: the isometry failed at 3.3e-4), and fold_exact solves the
    pattern with those valleys closed first, then sets them apart (from crease's form, the tuck
    at vertex 0 stalled stretched 10x), with the crimps of CRIMP_TRIES in turn as design does
    (with two creases a flap, its tuck at vertex 110 stays stretched on some machines: the
    solver's path depends on the last bits of OpenBLAS's products, whose kernels differ between
    CPUs: it folds with OPENBLAS_CORETYPE=SkylakeX, not with Haswell; with three, it folds).
    The folded form is isometric within 1e-6 with every surface face on the mesh. Its tucks are
    not all hidden yet (tucks at the holes' rims cross the hole walls, and the sinks leave some),
    so hidden=False, as design runs it."""
    from _meshes import voxels

    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.design import CRIMP_TRIES, design
    from origamifab.mesh.topology import Topology
    from origamifab.pattern.verify_folded import check_isometry, check_surface

    cells = {(x, y, 0) for x in range(5) for y in range(3)} - {(1, 1, 0), (3, 1, 0)}
    mesh = voxels({(2 * x + i, 2 * y + j, k) for x, y, _ in cells for i in (0, 1) for j in (0, 1) for k in (0, 1)},
                  name="slab")
    assert mesh.n_faces == 200 and Topology(mesh).euler == -2  # genus 2
    cp, _ = design(mesh, split_10=True, split_11=True)
    for k, fractions in enumerate(CRIMP_TRIES):  # as design folds it
        try:
            folded = fold_exact(add_crimps(cp, fractions), mesh, hidden=False)
            break
        except DesignError:
            if k == len(CRIMP_TRIES) - 1:
                raise
    assert check_isometry(folded, folded.folded, rel_tol=1e-6).ok
    assert check_surface(folded, folded.folded, mesh, 1e-9 * float(np.ptp(folded.folded, axis=0).max())).ok


def test_the_double_torus_designs_with_its_tucks_hidden(tmp_path):
    """Genus 2, end to end: examples/double_torus.obj (a slab with two holes smoothed by Loop
    subdivision: 400 triangles, no sharp edge; the voxel slab's 450-degree saddles at the holes'
    corners are what keep the refined slab's tucks crossing the hole walls, above). design with
    fold="exact" writes a .fold that both verifiers accept from the file: every face isometric,
    the surface on the mesh, every tuck vertex inside the solid and no tuck face crossing a
    surface face (about 80 s)."""
    from origamifab.mesh.topology import Topology
    from origamifab.origamizer.design import design
    from origamifab.pattern.verify import verify_file

    mesh = load_mesh(EXAMPLES / "double_torus.obj")
    assert Topology(mesh).genus == 2 and Topology(mesh).closed
    cp, report = design(mesh, fold="exact")
    assert report["folded_form"]["form"] == "exact" and report["folded_form"]["sunk"] > 0
    path = tmp_path / "g2.fold"
    write_fold(cp, path)
    assert verify_file(path, mesh).ok
    result = verify_folded_file(path, mesh)
    assert result.ok and result.check("isometry").worst <= 1e-6, result.summary()
    assert result.check("inside").ok and result.check("crossing").ok


def test_a_mesh_too_coarse_for_its_thickness_is_told_to_split_its_faces(monkeypatch):
    """The L of three plain cubes does not fold in the first layout of a search of 12 trials (its
    third does, after 2 to 3 minutes): its edge tucks are up to 3.2 edge lengths wider than the
    tuck proxy allows (condition (11)); its default search's first, (11) short by 1.4, leaves a
    tuck point outside the solid and gets the hint for tucks that reach out. The refusal says so and what to do (split the faces: the same L of 56
    half-size squares folds in its first, see above); a layout whose (11) is short by less than
    COARSE_SLACK (the cube's, -0.25, which folds) gets no such hint."""
    from types import SimpleNamespace

    from _meshes import voxels

    from origamifab.origamizer import design as design_module

    monkeypatch.setattr(design_module, "EXACT_LAYOUTS", 1)  # one layout is enough to see the message
    monkeypatch.setattr(design_module, "wider_exact_layouts", lambda mesh: 1)  # and no wider search for more
    with pytest.raises(DesignError, match=r"edge tucks are up to 3.2 edge lengths wider than the tuck proxy "
                                          r"allows \(condition \(11\) fails at \d+ edges\): the mesh is coarse "
                                          r"for its thickness, so split its faces"):
        design_module.design(voxels({(0, 0, 0), (1, 0, 0), (0, 1, 0)}, name="L"), fold="exact", max_trials=12)
    cube_like = SimpleNamespace(report={"conditions": {"11": {"min_slack": -0.25, "violations": 14}}})
    assert design_module._coarse_hint(cube_like) == "" and design_module._coarse_hint(None) == ""


def test_a_tetrahedron_whose_tucks_reach_out_is_told_to_split_its_faces():
    """The regular tetrahedron's one layout leaves edge-tuck points outside the solid (its (11) is
    short by 0.94 edge lengths, under COARSE_SLACK): the refusal names (11)'s shortfall and asks
    for split faces, with which it folds (split 4 x 4, 3.5 s: bench_shapes)."""
    from _meshes import tetrahedron

    from origamifab.origamizer.design import design

    with pytest.raises(DesignError, match=r"fails the inside check .* its edge tucks are up to 0.94 edge lengths "
                                          r"wider than the tuck proxy allows \(condition \(11\) fails at 7 edges\), "
                                          r"so they reach out of the solid: .* split its faces \(--subdivide auto tries 2 to 6"):
        design(tetrahedron(), fold="exact")


def test_subdivide_auto_folds_the_tetrahedron_split_as_finely_as_it_needs(tmp_path):
    """--subdivide auto tries 1 to 6 in turn: the tetrahedron (in trimesh's order of its hull)
    folds exactly split 3 x 3 (about 10 s; with 12 default trials it folded only 4 x 4, and in
    _meshes' order it folds 4 x 4), and the .fold it writes verifies against the tetrahedron as given."""
    import trimesh

    from origamifab.origamizer.design import design

    hull = trimesh.convex.convex_hull([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]])
    tetra = PolyMesh(np.asarray(hull.vertices), [tuple(f) for f in np.asarray(hull.faces).tolist()], name="tetra")
    said: list[str] = []
    cp, report = design(tetra, fold="exact", subdivide="auto", status=said.append)
    assert report["subdivide"] == 3 and report["folded_form"]["form"] == "exact"
    assert sum("splitting its faces" in line for line in said) == 2
    path = tmp_path / "tetra.fold"
    write_fold(cp, path)
    result = verify_folded_file(path, tetra)
    assert result.ok and result.check("inside").ok, result.summary()


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1))
@example(968832876)  # two minima
def test_levenberg_marquardt_reaches_the_least_squares_point(seed):
    """The banded Levenberg-Marquardt (points in reverse Cuthill-McKee order, the normal equations
    summed from the Jacobian's nonzeros) reaches a least-squares point, within 1e-6 the one that
    scipy's least_squares reaches from the same start: random points tied to four fixed anchors
    and to each other by slightly inconsistent bars, with a half-space pulling one point below a
    plane (a penalty; seldom, as for seed 968832876, the bars make two minima, 1% apart in cost,
    and the two solvers each find one: then ours is a minimum too, scipy's from it staying
    there); the free points given in any order; with Marquardt's scaling from the first step
    (far=True, as the lengths-alone solves from crease's form) or from a crawl."""
    from scipy.optimize import least_squares

    from origamifab.origamizer.lm_solver import levenberg_marquardt

    rng = np.random.default_rng(seed)
    n_fixed, n_free = 4, 5
    X = rng.normal(0, 1, (n_fixed + n_free, 3))
    free = np.arange(n_fixed, n_fixed + n_free)
    P = np.array([(a, f) for f in free for a in range(n_fixed)] + [(f, f + 1) for f in free[:-1]])
    d = np.linalg.norm(X[P[:, 0]] - X[P[:, 1]], axis=1) * rng.uniform(0.98, 1.02, len(P))
    plane = X[free[0], 2] - 0.05
    behind = HalfSpaces(np.array([free[0]]), np.array([[0.0, 0.0, 1.0]]), np.array([plane]), 1.0)
    start = X.copy()
    start[free] += rng.normal(0, 0.05, (n_free, 3))
    ours, r_ours = levenberg_marquardt(start, rng.permutation(free), P, d, 1e-12, 300, behind)
    scaled, r_scaled = levenberg_marquardt(start, rng.permutation(free), P, d, 1e-12, 300, behind, far=True)

    def residual(z):
        Y = X.copy()
        Y[free] = z.reshape(-1, 3)
        L = np.linalg.norm(Y[P[:, 0]] - Y[P[:, 1]], axis=1)
        return np.r_[(L - d) / d, max(Y[free[0], 2] - plane, 0.0)]

    def least_squares_point(z):
        return least_squares(residual, z, xtol=1e-15, ftol=1e-15, gtol=1e-15).x

    def cost(z):
        return float((residual(z) ** 2).sum())

    reference = least_squares_point(start[free].ravel())
    for Z, r in ((ours, r_ours), (scaled, r_scaled)):
        # the minimum has a nonzero residual: ours stops on the stall test, within about 1e-8 of
        # it: scipy started there stays there
        z = Z[free].ravel()
        assert np.allclose(z, least_squares_point(z), rtol=0, atol=1e-6)
        assert np.allclose(r, residual(z)[: len(P)], atol=1e-6)
        if abs(cost(z) - cost(reference)) <= 1e-9 * cost(reference):
            assert np.allclose(z, reference, rtol=0, atol=1e-6)  # the same minimum as scipy's
        else:  # (seldom: the inconsistent bars can make two minima, and each solver find one)
            assert cost(z) <= 1.05 * cost(reference)
    assert (ours[:n_fixed] == X[:n_fixed]).all()  # the anchors stay
    unheld, _ = levenberg_marquardt(start, free, P, d, 1e-12, 300)
    if unheld[free[0], 2] > plane:  # the half-space was active: it pulled the point down
        assert ours[free[0], 2] < unheld[free[0], 2]


def test_a_crawling_solve_counts_the_windows_it_still_needs():
    """lm_kernel.windows_to, the count by which Levenberg-Marquardt stops a crawling solve whose
    windows left would not fit in its steps left: a cost that fell tenfold in the last
    STALL_STEPS steps needs five more such windows from 1e-3 to 1e-8, and none once it is there."""
    from origamifab.origamizer.lm_kernel import windows_to

    assert windows_to(1e-8, 1e-3, 1e-2) == pytest.approx(5.0)
    assert windows_to(1e-8, 1e-9, 1e-2) == 0.0
    assert 750 < windows_to(1e-14, 0.97e-4, 1e-4) < 760  # 3% a window (the bunny's slowest failing solve)


def _crimp_vertex(assignment: list[str], ends=((-1.0, 0.0), (0.3, 1.0), (1.0, 0.0), (0.3, -1.0))) -> "CreasePattern":
    """A flat-folded degree-4 vertex as a flat crimp leaves it: a straight valley through the
    centre (edges 0 and 2) and a crimp crease with its mirror image (edges 1 and 3), all at 180
    degrees, ending on the outline of a square (at `ends`, on its sides, in this order round it)."""
    from origamifab.pattern.crease_pattern import CreasePattern

    c = np.array([0.0, 0.0])
    corners = [(-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)]
    vertices = np.vstack([c, ends, corners])
    outline = [1, 5, 2, 6, 3, 7, 4, 8]  # round the square, through the crease ends
    edges = [(0, k) for k in range(1, 5)] + list(zip(outline, outline[1:] + outline[:1]))
    return CreasePattern(vertices, edges, assignment + ["B"] * 8, [180.0 if a == "V" else -180.0 for a in assignment]
                         + [0.0] * 8)


def test_maekawa_check_refuses_a_flat_vertex_with_four_valleys():
    """check_maekawa: at a vertex whose creases all fold flat, #M - #V must be +-2; four valleys
    (what a fully flat crimp kept from its design) is refused, one of the crimp pair a mountain
    passes, and flat_crimp_signs makes that choice (on the crimp pair, not on the straight valley)."""
    from origamifab.origamizer.fold_angles import flat_crimp_signs
    from origamifab.pattern.verify_folded import check_maekawa

    four = _crimp_vertex(["V", "V", "V", "V"])
    check = check_maekawa(four)
    assert not check.ok and check.violations == 1 and check.where.startswith("vertex 0")
    assert check_maekawa(_crimp_vertex(["V", "M", "V", "V"])).ok
    fixed = flat_crimp_signs(four, four.assignment, np.abs(np.abs(four.fold_angle) - 180) < 1e-9)
    assert fixed[0] == fixed[2] == "V" and sorted(fixed[1:4:2]) == ["M", "V"]
    assert check_maekawa(_crimp_vertex(fixed[:4])).ok


def test_a_vertex_folded_flat_in_quarters_gets_one_mountain():
    """Four valleys on two lines crossing at right angles, all folded flat (the bunny's three
    Maekawa failures): flat_crimp_signs turns one of them into a mountain and Maekawa holds; on
    two lines crossing at 60 degrees (which cannot fold flat so) it changes nothing."""
    from origamifab.origamizer.fold_angles import flat_crimp_signs
    from origamifab.pattern.verify_folded import check_maekawa

    for ends, turned in [(((-1.0, 0.0), (0.0, 1.0), (1.0, 0.0), (0.0, -1.0)), 1),
                         (((-1.0, 0.0), (0.5774, 1.0), (1.0, 0.0), (-0.5774, -1.0)), 0)]:
        cross = _crimp_vertex(["V"] * 4, ends)
        fixed = flat_crimp_signs(cross, cross.assignment, np.abs(np.abs(cross.fold_angle) - 180) < 1e-9)
        assert fixed[:4].count("M") == turned and fixed[4:] == ["B"] * 8
        assert check_maekawa(_crimp_vertex(fixed[:4], ends)).ok == bool(turned)


def test_flat_crimp_pairs_of_the_saddle_get_a_mountain(monkeypatch):
    """The saddle's exact fold has vertices where a straight valley and a fully flat crimp pair
    meet, all four valleys as designed (Maekawa fails there: the report counts them); with
    flat_crimp_signs none is left, and the pattern still passes every folded-form check."""
    from origamifab.origamizer import fold_angles
    from origamifab.origamizer.design import design

    mesh = load_mesh(EXAMPLES / "saddle.obj")
    _, report = design(mesh, fold="exact", max_trials=1)
    assert report["folded_form"]["maekawa"]["violations"] == 0
    monkeypatch.setattr(fold_angles, "flat_crimp_signs", lambda cp, assignment, flat: list(assignment))
    cp, kept = design(mesh, fold="exact", max_trials=1)
    assert kept["folded_form"]["maekawa"]["violations"] >= 1
    assert verify_folded(cp, mesh).ok  # the verdict does not include Maekawa (reported only)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 30), st.integers(0, 60), st.integers(0, 2**32 - 1))
def test_a_groups_equations_are_those_at_its_classes(n, m, seed):
    """Equations.touching (by each class's rows) finds, in order, the equations that a mask over
    all of them finds: those with an end among the classes."""
    from origamifab.origamizer.group_solve import Equations

    rng = np.random.default_rng(seed)
    pairs = rng.integers(0, n, (m, 2))
    eqs = Equations.of(pairs, rng.uniform(1, 2, m))
    classes = np.unique(rng.integers(0, n + 3, rng.integers(0, n + 1)))  # some beyond every equation
    mask = np.isin(pairs, classes).any(axis=1)
    assert eqs.touching(classes).tolist() == np.flatnonzero(mask).tolist()


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 30), st.lists(st.integers(0, 40), min_size=0, max_size=20), st.integers(0, 2**32 - 1))
def test_a_groups_half_spaces_are_the_rows_at_its_points(n, runs, seed):
    """HalfSpaces.of_points gives the rows whose point is among the points, in order, whether the
    rows come in a few runs in order of their points (tuck_bounds' sets, extended) or not."""
    rng = np.random.default_rng(seed)
    point = np.concatenate([np.sort(rng.integers(0, n, k)) for k in runs] + [np.zeros(0, dtype=np.int64)])
    rows = HalfSpaces(point, rng.normal(size=(len(point), 3)), rng.normal(size=len(point)), 1.0)
    points = np.unique(rng.integers(0, n + 2, rng.integers(0, n + 1)))
    mine = np.isin(point, points)
    found = rows.of_points(points)
    assert found.point.tolist() == point[mine].tolist()
    assert np.array_equal(found.normal, rows.normal[mine]) and np.array_equal(found.offset, rows.offset[mine])


def test_the_fins_fronts_tested_together_are_each_fins_own():
    """Fins tests every fin's front in its bisecting plane at once (_unturned_fronts, per mesh
    vertex): the same values as each fin's own test (_Fin.front), on the bunny, to rounding (the
    plane tests' matrix products are grouped otherwise)."""
    from origamifab.origamizer import fins as fm
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.design import design

    mesh = load_mesh(EXAMPLES / "bunny.obj")
    cp = add_crimps(design(mesh)[0])
    fixed = surface_corners(cp)
    s = float(cp.mesh_scale)
    surface = tb.ScaledSurface.of(mesh, s, mean_edge_length(mesh) * s)
    found = fm.Fins(cp, mesh, np.arange(len(cp.vertices)), fixed, np.asarray(cp.folded, dtype=np.float64), surface)
    between = [fin for fin in found.fins.values() if fin.between is not None]
    together = fm._unturned_fronts(between, surface)
    for fin in between:
        fin._front.clear()
    alone = np.array([fin.front(0.0) for fin in between])
    assert len(between) > 100 and np.allclose(together, alone, rtol=0, atol=1e-12 * surface.edge)


def test_a_tuck_closer_to_the_surface_than_the_margin_folds_with_a_smaller_one():
    """A point whose exact place is 5e-4 edges behind a face plane stays stretched when held
    MARGIN_REL (1e-3) behind it, and is exact with the smaller margin 3e-4 (fold_exact's
    SMALL_MARGINS), which reports how far behind it is."""
    from origamifab.origamizer import folded_form as ff
    from origamifab.origamizer.group_solve import Equations, solve_part

    depth = 5e-4
    P = np.array([0.3, 0.3, -depth])
    # fixed points on the plane and one above the free point, which starts in front
    X = np.array([[0.0, 0, 0], [1, 0, 0], [0.3, 0.3, 1], [0.3, 0.3, 0.2]])
    target = np.linalg.norm(X[:3] - P, axis=1)
    pairs = np.array([[0, 3], [1, 3], [2, 3]])
    behind = HalfSpaces(np.array([3]), np.array([[0.0, 0, 1]]), np.array([-tb.MARGIN_REL]), 1.0)
    surface = tb.ScaledSurface(X[:3], np.array([[0.0, 0, 1]]), np.zeros(1), {}, np.zeros((3, 3)), 1.0,
                               np.array([[0, 1, 2]]), np.zeros(1, dtype=np.int64))
    part = np.array([3])
    none = np.zeros((0, 2), dtype=np.int64)
    eqs = Equations.of(pairs, target)
    _, worst, front = solve_part(X, part, eqs, behind, none, surface, 1e-10, 500)
    assert worst > 1e-4  # the residuals of the lengths and of the margin share the difference
    Y, worst, front = solve_part(X, part, eqs, behind, none, surface, 1e-10, 500, margin=3e-4)
    assert worst < 1e-8 and np.allclose(Y[3], P, atol=1e-8) and front == pytest.approx(-depth, abs=1e-8)
    assert 3e-4 in ff.SMALL_MARGINS


def test_a_tuck_that_cannot_be_held_behind_a_face_keeps_its_form(monkeypatch):
    """On a closed mesh a tuck point that reaches through the solid elsewhere is held behind the
    face it came out of, and its group solved again; where it cannot fold so, the group keeps the
    form it had (the sinks, and the checks after them, have the last word), and the rounds stop
    after one that mends nothing instead of solving the same groups again."""
    from origamifab.origamizer import folded_form as ff
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.design import design

    mesh = load_mesh(EXAMPLES / "cube.obj")
    cp, _ = design(mesh, split_10=True)
    plain = ff.fold_exact(add_crimps(cp), mesh, hidden=False)
    rounds = []

    def impossible(Y, cls, fixed_cls, surface, windings):
        """The first free point held a whole mesh size behind the plane of face 0."""
        rounds.append(1)
        point = np.unique(cls[~fixed_cls[cls]])[:1]
        n = surface.normals[:1]
        return HalfSpaces(point, n, surface.offsets[:1] - 10 * surface.edge * mesh.n_faces, surface.edge)

    monkeypatch.setattr(ff, "outside_half_spaces", impossible)
    held = ff.fold_exact(add_crimps(cp), mesh, hidden=False)
    assert len(rounds) == 1
    assert np.array_equal(held.folded, plain.folded)


@settings(max_examples=200, deadline=None)
@given(st.floats(0.3, 3.0), st.floats(-2.0, 2.0))
def test_a_fin_turns_only_as_far_as_it_stays_behind_both_faces(dihedral, turn):
    """A fin between two faces (interior angle `dihedral` about the z axis) turned from their
    bisecting plane towards the first face: the direction is a unit vector across the edge that
    stays FIN_CLEARANCE behind both faces' planes, and is the full turn wherever that one does."""
    from origamifab.origamizer.fins import FIN_CLEARANCE, _turned_within

    u1 = np.array([np.cos(dihedral / 2), np.sin(dihedral / 2), 0.0])  # into face 1, from the edge
    u2 = np.array([np.cos(dihedral / 2), -np.sin(dihedral / 2), 0.0])  # into face 2
    n1 = np.cross([0.0, 0.0, 1.0], u1)  # outward normals: the solid lies towards +x
    n2 = np.cross(u2, [0.0, 0.0, 1.0])
    inward = np.array([1.0, 0.0, 0.0])
    d = _turned_within(inward, u1, turn, np.array([n1, n2]))
    assert abs(np.linalg.norm(d) - 1) < 1e-12 and abs(d[2]) < 1e-12
    if np.sin(dihedral / 2) > FIN_CLEARANCE:  # the bisecting plane itself is clear
        assert (np.array([n1, n2]) @ d < -FIN_CLEARANCE + 1e-12).all()
    full = np.cos(turn) * inward + np.sin(turn) * u1
    full /= np.linalg.norm(full)
    if (np.array([n1, n2]) @ full < -FIN_CLEARANCE).all():
        assert np.allclose(d, full, atol=1e-12)
    assert np.sign(np.cross(inward, d)[2]) in (0.0, np.sign(turn))  # turned the way asked, if at all


def test_saddle_tucks_fold_within_the_cone_of_their_fan():
    """At a saddle vertex whose joint axis is behind every face around it, the vertex tuck is
    solved first behind all of those faces (the cone below every plane of the fan, which is below
    the surface there): on the saddle example every such tuck folds that way, each of its own
    points (not shared with a fin or a surface face) at least half the margin behind every plane
    of the fan, and the fold passes every check."""
    from origamifab.mesh.topology import Topology
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.design import design

    mesh = load_mesh(EXAMPLES / "saddle.obj")
    cp, _ = design(mesh, split_10=True, split_11=True)
    out = fold_exact(add_crimps(cp), mesh)
    s = float(out.mesh_scale)
    normals, offsets = tb.face_planes(mesh, s)
    around = [[f for f, face in enumerate(mesh.faces) if v in face] for v in range(mesh.n_vertices)]
    convex = tb.locally_convex(mesh, around, normals, s)
    axis = joint_axes(Topology(mesh))[0]
    edge = float(np.linalg.norm(np.diff(mesh.vertices[mesh.edges] * s, axis=1), axis=2).mean())
    shared = np.zeros(len(out.vertices), dtype=bool)
    for face, kind in zip(out.faces, out.face_kind):
        shared[face] |= kind != "vertex-tuck"
    coned = 0
    for v in np.flatnonzero(~convex):
        fan = around[v]
        own = [f for f, k, el in zip(out.faces, out.face_kind, out.face_element) if k == "vertex-tuck" and el == v]
        if (normals[fan] @ axis[v]).max() >= 0 or not own:
            continue
        points = np.unique(np.concatenate(own))
        points = points[~shared[points]]
        over = (out.folded[points] @ normals[fan].T - offsets[fan]) / edge
        assert over.max() <= -0.5 * tb.MARGIN_REL, f"vertex {v}"
        coned += 1
    assert coned >= 20
    assert verify_folded(out, mesh).ok


def test_a_tuck_face_crossing_a_face_near_it_is_held_behind_that_face():
    """The crossing rounds' half-spaces (tuck_bounds.TuckTriangles): the cube's exact fold has no tuck
    triangle crossing a face, so none; with one free tuck point pushed out through a face of its
    vertex's fan, its tuck triangles cross that face, and each free corner in front of it (the
    point itself) gets the half-space MARGIN_REL behind that face, and only free points do; the
    second call, which tests only the triangles with a point moved since the first, finds what a
    fresh one does."""
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.design import design

    mesh = load_mesh(EXAMPLES / "cube.obj")
    cp, _ = design(mesh)
    out = fold_exact(add_crimps(cp), mesh)
    X = np.asarray(out.folded, dtype=np.float64)
    cls = np.arange(len(X))  # one class per point: the folded form has its mirror points apart
    fixed = np.zeros(len(X), dtype=bool)
    fixed[surface_corners(out)] = True
    s = float(out.mesh_scale)
    surface = tb.ScaledSurface.of(mesh, s, mean_edge_length(mesh) * s)
    tucks = tb.TuckTriangles.of(out, cls, mesh, surface)
    assert len(tucks.half_spaces(X, fixed, surface).point) == 0

    f = next(f for f, kind in enumerate(out.face_kind) if kind == "vertex-tuck")
    i = int(out.face_element[f])
    p = next(v for v in out.faces[f] if not fixed[v])
    face = next(m for m, verts in enumerate(mesh.faces) if i in verts)
    centre = surface.vertices[list(mesh.faces[face])].mean(axis=0)
    Y = X.copy()
    Y[p] = centre + 0.2 * surface.edge * surface.normals[face]  # out through that face, near its middle
    rows = tucks.half_spaces(Y, fixed, surface)  # tests only the triangles at p again
    fresh = tb.TuckTriangles.of(out, cls, mesh, surface).half_spaces(Y, fixed, surface)
    assert rows.point.tolist() == fresh.point.tolist() and np.array_equal(rows.normal, fresh.normal)
    assert p in rows.point.tolist()
    k = rows.point.tolist().index(p)
    assert np.allclose(rows.normal[k], surface.normals[face])
    assert abs(rows.offset[k] - (surface.offsets[face] - tb.MARGIN_REL * surface.edge)) < 1e-12
    assert set(rows.point.tolist()) <= set(np.flatnonzero(~fixed).tolist())
    assert (np.einsum("ij,ij->i", rows.normal, Y[rows.point]) > rows.offset).all()  # each not yet held there


def test_the_surface_over_a_point_at_a_saddle_is_the_face_above_it_along_the_axis():
    """ScaledSurface.front_over, which the fins' automatic turns judge a saddle end by: a point
    on the joint axis behind the vertex is behind the face over it, one on the axis in front of
    the vertex in front of it; that face is one of the fan's, so being behind every plane of
    the fan implies being behind it, but not the other way round: at the saddle example's
    saddles many points behind the face over them are in front of another face's plane (the
    reason fins there are judged by the face over them)."""
    from origamifab.mesh.topology import Topology

    mesh = load_mesh(EXAMPLES / "saddle.obj")
    surface = tb.ScaledSurface.of(mesh, 1.0, mean_edge_length(mesh))
    fans, convex = tb.clear_fans(mesh, surface.normals, 1.0)
    axis = joint_axes(Topology(mesh))[0]
    rng = np.random.default_rng(1)
    saddles = [v for v in range(mesh.n_vertices) if fans[v] and not convex[v]]
    assert len(saddles) >= 10
    only_over = 0
    for v in saddles:
        V, fan = surface.vertices[v], surface.fans[v][0]
        along = V + np.outer([0.2, -0.2], axis[v]) * surface.edge
        assert surface.front_over(v, along)[0] < 0 < surface.front_over(v, along)[1]
        tilt = rng.normal(size=(200, 3))
        tilt -= np.outer(tilt @ axis[v], axis[v])
        P = V + 0.2 * surface.edge * (axis[v] + 3.0 * tilt)
        over = surface.front_over(v, P)
        planes = (P @ surface.normals[fan].T - surface.offsets[fan]).max(axis=1)
        assert (over <= planes + 1e-12).all()
        only_over += int(((over < 0) & (planes > 0)).sum())
    assert only_over > 0


def test_the_bunny_folds_exactly_and_both_verifiers_accept_it(tmp_path):
    """The bunny (374 triangles) designed with fold="exact": every vertex tuck folds, the deep
    ones are sunk, no tuck face crosses a surface face, and the written .fold passes the
    flat-pattern verifier with its exact folded form checked too (about a minute)."""
    from origamifab.origamizer.design import design
    from origamifab.pattern.verify import verify_file

    mesh = load_mesh(EXAMPLES / "bunny.obj")
    cp, report = design(mesh, fold="exact")
    assert report["folded_form"]["form"] == "exact" and report["folded_form"]["sunk"] > 0
    path = tmp_path / "bunny.fold"
    write_fold(cp, path)
    result = verify_file(path, mesh)
    assert result.ok and result.stats["folded_form"] == "exact", result.summary()


def test_the_preview_of_a_closed_exact_fold_draws_only_the_surface_facing_the_viewer():
    """preview3d.folded_polygons with hidden_tucks (design's --preview for an exact fold of a
    closed mesh, whose tucks are all inside): no tuck face and no surface face seen from behind
    is drawn, and the surface faces that face the viewer all are."""
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.design import design
    from origamifab.origamizer.preview3d import _face_arrays, folded_polygons, view_basis

    mesh = load_mesh(EXAMPLES / "cube.obj")
    cp, _ = design(mesh)
    out = fold_exact(add_crimps(cp), mesh)
    basis = view_basis()
    _, normals = _face_arrays(out, np.asarray(out.folded))
    facing = np.array([k == "surface" for k in out.face_kind]) & (normals @ basis[2] >= 0)
    everything = folded_polygons(out, basis)[0]
    shown = folded_polygons(out, basis, hidden_tucks=True)[0]
    assert len(everything) == len(out.faces) and len(shown) == int(facing.sum()) == 3  # a cube shows 3 faces


def test_a_failure_on_a_diagonal_molecule_names_it_so():
    """An edge molecule on the diagonal of a mesh face split into triangles (a non-planar quad of
    the saddle) has no mesh edge (element -1): a failure there says so, not "mesh edge -1"."""
    from origamifab.pattern.crease_pattern import molecule_name
    from origamifab.pattern.verify_folded import _where_face

    V = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    cp = CreasePattern(vertices=V, edges=np.array([[0, 1], [1, 2], [2, 0], [1, 3], [3, 2]]),
                       assignment=["B"] * 5, fold_angle=[0.0] * 5, faces=[[0, 1, 2], [1, 3, 2]],
                       face_kind=["edge-tuck", "edge-tuck"], face_element=[-1, 7], creator="test")
    assert molecule_name(cp, 0) == "edge molecule of a diagonal of a split mesh face"
    assert _where_face(cp, 0) == "face 0 (edge-tuck, a diagonal of a split mesh face)"
    assert molecule_name(cp, 1) == "edge molecule of mesh edge 7" and _where_face(cp, 1) == "face 1 (edge-tuck, mesh edge 7)"

"""Validation errors (one line, naming the element) and repairs (orientation, splits, reindexing)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from _meshes import BROKEN_OBJ, cube, grid, torus
from origamifab.errors import UserError
from origamifab.mesh.load import load_mesh
from origamifab.mesh.polymesh import PolyMesh
from origamifab.mesh.topology import Topology
from origamifab.mesh.validate import PLANAR_TOLERANCE, triangulate_polygon, validate


def canon(face):
    k = face.index(min(face))
    return tuple(face[k:] + face[:k])


def consistent(mesh: PolyMesh) -> bool:
    """Every edge with two faces is run in opposite directions by them."""
    directed = [(f[k], f[(k + 1) % len(f)]) for f in mesh.faces for k in range(len(f))]
    return len(set(directed)) == len(directed)


def signed_volume(mesh: PolyMesh) -> float:
    v = mesh.vertices - mesh.vertices.mean(axis=0)
    return sum(np.dot(v[f[0]], np.cross(v[f[k]], v[f[k + 1]])) / 6 for f in mesh.faces for k in range(1, len(f) - 1))


@pytest.mark.parametrize("case", sorted(BROKEN_OBJ))
def test_every_broken_file_is_one_line_naming_the_element(tmp_path, case):
    text, pattern = BROKEN_OBJ[case]
    path = tmp_path / f"{case}.obj"
    path.write_text(text)
    with pytest.raises(UserError, match=pattern) as info:
        load_mesh(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{case}.obj: ")


def test_validate_on_a_polymesh_built_in_code():
    with pytest.raises(UserError, match=r"^mesh: the mesh has no faces"):
        validate(PolyMesh(np.zeros((3, 3)), []))
    with pytest.raises(UserError, match=r"face 0 refers to vertex 7"):
        validate(PolyMesh(np.eye(3), [(0, 1, 7)], name="m"))


def _two_pieces() -> PolyMesh:
    big = cube()
    small = grid(1, 1)
    pts = np.vstack([small.vertices + 10, big.vertices, [[99, 99, 99]]])
    faces = list(small.faces) + [tuple(i + 4 for i in f) for f in big.faces]
    return PolyMesh(pts, faces, name="two.obj")


def test_component_selection_reindexes():
    mesh = _two_pieces()
    with pytest.raises(UserError, match=r"2 separate pieces \(connected components\) of 6, 1 faces"):
        validate(mesh)
    largest = validate(mesh, component="largest")
    assert largest.n_faces == 6 and largest.n_vertices == 8
    assert np.array_equal(largest.vertices, cube().vertices)
    assert [canon(f) for f in largest.faces] == [canon(f) for f in cube().faces]
    assert any("kept component 0 of 2 (6 faces); dropped 1 faces" in w for w in largest.warnings)
    assert any("dropped 1 vertices that no face uses" in w for w in largest.warnings)
    assert validate(mesh, component=0).faces == largest.faces
    square = validate(mesh, component=1)
    assert square.n_faces == 1 and square.n_vertices == 4 and square.faces == ((0, 1, 2, 3),)
    for bad in (2, -1, "smallest"):
        with pytest.raises(UserError, match="does not exist; the mesh has 2"):
            validate(mesh, component=bad)
    assert validate(cube(), component="largest").faces == cube().faces
    with pytest.raises(UserError, match=r"component 1 does not exist; the mesh is one piece"):
        validate(cube(), component=1)


def test_unused_vertices_dropped_with_warning():
    c = cube()
    pts = np.vstack([[[5, 5, 5]], c.vertices, [[7, 7, 7]]])
    mesh = validate(PolyMesh(pts, [tuple(i + 1 for i in f) for f in c.faces]))
    assert np.array_equal(mesh.vertices, c.vertices) and mesh.faces == c.faces
    assert mesh.warnings == ("dropped 2 vertices that no face uses",)


def test_consecutive_repeated_corners_are_removed():
    c = cube()
    faces = [c.faces[0][:2] + (c.faces[0][1],) + c.faces[0][2:]] + list(c.faces[1:])
    mesh = validate(PolyMesh(c.vertices, faces))
    assert mesh.faces == c.faces
    assert mesh.warnings == ("removed repeated corners from 1 faces",)


def test_orientation_repaired_outward_for_closed():
    c = cube()
    inward = PolyMesh(c.vertices, [f[::-1] for f in c.faces])
    assert signed_volume(validate(inward)) > 0
    mixed = PolyMesh(c.vertices, [f[::-1] if k % 2 else f for k, f in enumerate(c.faces)])
    repaired = validate(mixed)
    assert [canon(f) for f in repaired.faces] == [canon(f) for f in c.faces]
    assert repaired.warnings == ()  # silent


def test_orientation_on_open_surface_follows_the_majority():
    g = grid(3, 3)
    flipped = PolyMesh(g.vertices, [f[::-1] if k in (0, 4) else f for k, f in enumerate(g.faces)])
    assert [canon(f) for f in validate(flipped).faces] == [canon(f) for f in g.faces]
    mostly = PolyMesh(g.vertices, [f if k in (0, 4) else f[::-1] for k, f in enumerate(g.faces)])
    assert [canon(f) for f in validate(mostly).faces] == [canon(f[::-1]) for f in g.faces]


def test_torus_keeps_planar_quads():
    t = torus(12, 8)
    mesh = validate(t)
    assert mesh.faces == t.faces and mesh.warnings == ()


def test_nonplanar_quads_split_into_good_triangles():
    g = grid(4, 4, z=lambda x, y: 0.2 * x * y)  # bilinear: every quad is twisted
    planar = grid(2, 1, z=lambda x, y: x)  # tilted but planar
    mesh = validate(g)
    assert mesh.n_faces == 32
    assert mesh.warnings == (
        f"split 16 non-planar polygons into 32 triangles (planar means every corner within "
        f"{PLANAR_TOLERANCE:g} of the polygon's size from one plane)",
    )
    assert consistent(mesh)
    t = Topology(mesh)
    assert (t.n_vertices, len(t.boundary_loops), t.genus) == (25, 1, 0)
    normals = t.face_vector_areas
    assert np.all(normals[:, 2] > 0)  # still facing up like the quads
    assert validate(planar).faces == planar.faces


def test_rounding_to_six_decimals_keeps_quads_planar(tmp_path):
    t = torus(16, 12, big=3.0, small=1.0)
    text = "".join(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in t.vertices)
    text += "".join("f " + " ".join(str(i + 1) for i in f) + "\n" for f in t.faces)
    path = tmp_path / "torus.obj"
    path.write_text(text)
    mesh = load_mesh(path)
    assert mesh.n_faces == 16 * 12 and mesh.warnings == ()


def test_triangulate_nonconvex_polygon():
    # an L-shaped hexagon, lifted slightly off its plane at one corner
    pts = np.array([(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0.05), (1, 2, 0), (0, 2, 0)], float)
    face = (0, 1, 2, 3, 4, 5)
    tris = triangulate_polygon(pts, face)
    assert len(tris) == 4
    flat = pts[:, :2]
    areas = [0.5 * float(np.cross(np.append(flat[b] - flat[a], 0), np.append(flat[c] - flat[a], 0))[2]) for a, b, c in tris]
    assert all(a > 0.2 for a in areas) and sum(areas) == pytest.approx(3.0)  # no sliver
    assert sorted(map(sorted, tris)) == [[0, 1, 3], [0, 3, 5], [1, 2, 3], [3, 4, 5]]
    mesh = validate(PolyMesh(pts, [face]))
    assert mesh.n_faces == 4 and "split 1 non-planar polygons into 4 triangles" in mesh.warnings[0]


# ---------------------------------------------------------------------- orientation property
def _hull(seed: int, n: int) -> PolyMesh:
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n, 3))
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    hull = ConvexHull(pts)
    faces = []
    for a, b, c in hull.simplices.tolist():  # qhull's order is arbitrary: make each outward
        outward = np.dot(np.cross(pts[b] - pts[a], pts[c] - pts[a]), pts[a] - pts.mean(axis=0)) > 0
        faces.append((a, b, c) if outward else (a, c, b))
    return PolyMesh(pts, faces)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(5, 40), flips=st.lists(st.booleans(), min_size=80, max_size=80))
def test_random_flips_on_closed_mesh_repaired_outward(seed, n, flips):
    mesh = _hull(seed, n)
    scrambled = PolyMesh(mesh.vertices, [f[::-1] if flips[k] else f for k, f in enumerate(mesh.faces)])
    repaired = validate(scrambled)
    assert consistent(repaired) and signed_volume(repaired) > 0
    assert sorted(map(sorted, repaired.faces)) == sorted(map(sorted, mesh.faces))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(6, 40), flips=st.lists(st.booleans(), min_size=80, max_size=80))
def test_random_flips_on_open_mesh_repaired_consistently(seed, n, flips):
    closed = _hull(seed, n)
    # a sphere minus one face is a disk: open, orientable, one boundary loop
    disk = PolyMesh(closed.vertices, closed.faces[1:])
    scrambled = PolyMesh(disk.vertices, [f[::-1] if flips[k] else f for k, f in enumerate(disk.faces)])
    repaired = validate(scrambled)
    assert consistent(repaired)
    t = Topology(repaired)
    assert len(t.boundary_loops) == 1 and t.genus == 0
    # all faces agree with the original orientation or all disagree, the majority's way
    agree = [canon(a) == canon(b) for a, b in zip(repaired.faces, disk.faces)]
    assert all(agree) or not any(agree)
    kept = sum(not flips[k] for k in range(disk.n_faces))
    if 2 * kept != disk.n_faces:
        assert all(agree) == (2 * kept > disk.n_faces)


# ---------------------------------------------------------------------- face origin
def test_face_origin_through_splits_and_component_choice():
    g = grid(2, 2, z=lambda x, y: 0.3 * x * y)
    split = validate(g)
    assert split.face_origin == (0, 0, 1, 1, 2, 2, 3, 3)
    assert [split.file_face(f) for f in range(split.n_faces)] == list(split.face_origin)
    assert validate(cube()).face_origin is None  # nothing moved: face k is the file's face k
    cube_only = validate(_two_pieces(), component="largest")
    assert cube_only.face_origin == (1, 2, 3, 4, 5, 6) and cube_only.file_face(0) == 1
    assert validate(_two_pieces(), component=1).face_origin is None


def test_messages_after_component_choice_name_file_faces():
    pts = np.array([(9, 9, 9), (10, 9, 9), (9, 10, 9), (0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1)], float)
    # face 0 is a small separate piece; faces 1-3 share edge (3, 4)
    faces = [(0, 1, 2), (3, 4, 5), (4, 3, 6), (3, 4, 7)]
    with pytest.raises(UserError, match=r"edge \(3, 4\) is shared by 3 faces \(1, 2, 3\)"):
        validate(PolyMesh(pts, faces), component="largest")

"""Loaders: OBJ and OFF by our parser (polygons kept), STL/PLY/GLB/glTF through trimesh, welding."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from _meshes import cube
from origamifab.errors import UserError
from origamifab.mesh.load import WELD_TOLERANCE, load_mesh, parse_obj, weld
from origamifab.mesh.topology import Topology

# A pentagonal prism: two pentagons and five quads, outward.
_ang = np.arange(5) * 2 * np.pi / 5
PRISM_V = np.array([(np.cos(a), np.sin(a), z) for z in (0.0, 1.0) for a in _ang])
PRISM_F = [(4, 3, 2, 1, 0), (5, 6, 7, 8, 9)] + [(i, (i + 1) % 5, 5 + (i + 1) % 5, 5 + i) for i in range(5)]


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def same_faces(a, b) -> bool:
    """Faces equal up to the cyclic start of each face."""
    def canon(f):
        k = f.index(min(f))
        return f[k:] + f[:k]
    return [canon(tuple(f)) for f in a] == [canon(tuple(f)) for f in b]


def test_obj_all_face_forms_negative_indices_and_polygons(tmp_path):
    lines = ["# a pentagonal prism", "o prism", "mtllib none.mtl"]
    for p in PRISM_V:
        lines.append("v   " + "  ".join(repr(float(x)) for x in p) + "   # trailing comment")
    lines += ["vt 0 0", "vt 1 0", "vn 0 0 1", "g all", "usemtl x", "s off"]
    forms = [
        lambda i, n: f"{i + 1}",
        lambda i, n: f"{i + 1}/1",
        lambda i, n: f"{i + 1}//1",
        lambda i, n: f"{i + 1}/2/1",
        lambda i, n: f"{i - n}",  # negative: relative to the 10 vertices defined so far
        lambda i, n: f"{i - n}/1/1",
        lambda i, n: f"{i - n}//1",
    ]
    for k, face in enumerate(PRISM_F):
        tokens = [forms[(k + j) % len(forms)](i, len(PRISM_V)) for j, i in enumerate(face)]
        if k == 3:  # a continued line
            lines.append("f " + " ".join(tokens[:2]) + " \\")
            lines.append("   " + " ".join(tokens[2:]))
        else:
            lines.append("f  " + "   ".join(tokens))
    lines.append("l 1 2")
    mesh = load_mesh(write(tmp_path, "prism.obj", "\n".join(lines) + "\n"))
    assert mesh.n_vertices == 10 and mesh.n_faces == 7
    assert same_faces(mesh.faces, PRISM_F)
    assert sorted(map(len, mesh.faces)) == [4, 4, 4, 4, 4, 5, 5]
    assert np.allclose(mesh.vertices, PRISM_V)
    assert mesh.warnings == ()
    assert mesh.name == "prism.obj"


def test_obj_negative_index_counts_from_vertices_so_far():
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf -3 -1 -2\n"
    vertices, faces = parse_obj(text)
    assert faces == [(0, 1, 2), (1, 3, 2)]
    assert vertices.shape == (4, 3)


@pytest.mark.parametrize(
    "text, message",
    [
        ("v 0 0\nf 1 2 3\n", "line 1: a vertex needs x y z"),
        ("v 0 0 a\n", "line 1: vertex coordinates"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "line 4: face vertex 'x' is not an index"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "index 0"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", "points before the first vertex"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "face 0 refers to vertex 8 but there are only 3 vertices"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf\n", "line 4: a face with no vertices"),
        ("# only points\nv 0 0 0\nv 1 0 0\n", "no faces"),
        ("", "no faces"),
    ],
)
def test_obj_errors(tmp_path, text, message):
    with pytest.raises(UserError, match=message) as info:
        load_mesh(write(tmp_path, "bad.obj", text))
    assert "\n" not in str(info.value) and str(info.value).startswith("bad.obj: ")


def test_obj_binary_garbage(tmp_path):
    path = tmp_path / "junk.obj"
    path.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(UserError, match="not a text OBJ"):
        load_mesh(path)


def test_obj_duplicated_seam_is_welded_with_warning(tmp_path):
    # the cube with vertex 0 written twice: face 0 uses the copy
    c = cube()
    verts = np.vstack([c.vertices, c.vertices[:1]])
    faces = [tuple(8 if i == 0 else i for i in c.faces[0])] + list(c.faces[1:])
    text = "".join(f"v {x} {y} {z}\n" for x, y, z in verts)
    text += "".join("f " + " ".join(str(i + 1) for i in f) + "\n" for f in faces)
    mesh = load_mesh(write(tmp_path, "seam.obj", text))
    assert mesh.n_vertices == 8 and Topology(mesh).closed
    assert any("merged 1 duplicate vertices" in w for w in mesh.warnings)


def _off_body(extra_vertex="", extra_face=""):
    rows = [" ".join(repr(float(x)) for x in p) + extra_vertex for p in PRISM_V]
    rows += [f"{len(f)} " + " ".join(map(str, f)) + extra_face for f in PRISM_F]
    return rows


@pytest.mark.parametrize(
    "header, extra_vertex, extra_face",
    [
        (["OFF", "10 7 15"], "", ""),
        (["OFF 10 7 15"], "", ""),
        (["# no keyword, counts only", "10 7 0"], "", ""),
        (["COFF", "# colours", "10 7 15"], " 0.5 0.5 0.5 1.0", " 255 0 0"),
        (["NOFF", "10 7 15"], " 0 0 1", ""),
        (["CNOFF", "10 7 15"], " 0 0 1 1 1 1 1", " 1 2 3 4"),
        (["off", "10   7   0  # comment"], "", "  # comment"),
    ],
)
def test_off_variants(tmp_path, header, extra_vertex, extra_face):
    text = "\n".join(header + _off_body(extra_vertex, extra_face)) + "\n"
    mesh = load_mesh(write(tmp_path, "prism.off", text))
    assert mesh.n_vertices == 10 and mesh.n_faces == 7
    assert same_faces(mesh.faces, PRISM_F)
    assert np.allclose(mesh.vertices, PRISM_V)


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "the file is empty"),
        ("OFF\n", "must be followed by vertex, face and edge counts"),
        ("OFF\nten 7 0\n", "expected vertex and face counts"),
        ("OFF\n10 7 0\n0 0 0\n", "truncated"),
        ("OFF BINARY\n", "binary OFF"),
        ("4OFF\n1 0 0\n0 0 0 0\n", "not 3-D"),
        ("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "line 4: vertex 1 needs x y z"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", "face 0 says 4 vertices but lists 3"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", "face 0 refers to vertex 5"),
        ("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "no faces"),
    ],
)
def test_off_errors(tmp_path, text, message):
    with pytest.raises(UserError, match=message) as info:
        load_mesh(write(tmp_path, "bad.off", text))
    assert "\n" not in str(info.value)


def _box_trimesh():
    return trimesh.creation.box(extents=(2.0, 1.0, 0.5))


@pytest.mark.parametrize(
    "suffix, kwargs",
    [
        (".stl", {"file_type": "stl"}),
        (".stl", {"file_type": "stl_ascii"}),
        (".ply", {"file_type": "ply", "encoding": "binary"}),
        (".ply", {"file_type": "ply", "encoding": "ascii"}),
        (".glb", {"file_type": "glb"}),
    ],
    ids=["stl-binary", "stl-ascii", "ply-binary", "ply-ascii", "glb"],
)
def test_trimesh_formats(tmp_path, suffix, kwargs):
    box = _box_trimesh()
    data = box.export(**kwargs)
    path = tmp_path / f"box{suffix}"
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    if kwargs["file_type"] == "stl_ascii":
        assert path.read_bytes().startswith(b"solid")
    mesh = load_mesh(path)
    t = Topology(mesh)
    assert (mesh.n_vertices, t.n_edges, mesh.n_faces) == (8, 18, 12)
    assert t.closed and t.genus == 0
    assert t.area == pytest.approx(2 * (2 * 1 + 2 * 0.5 + 1 * 0.5))


def test_gltf_with_side_buffer(tmp_path):
    files = _box_trimesh().export(file_type="gltf")
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    mesh = load_mesh(tmp_path / "model.gltf")
    assert (mesh.n_vertices, mesh.n_faces) == (8, 12)


def test_stl_soup_is_welded_and_collapsed_triangles_dropped(tmp_path):
    box = _box_trimesh()
    tris = box.vertices[box.faces]  # (12, 3, 3) soup
    sliver = np.array([[box.vertices[0], box.vertices[0] + 1e-9, box.vertices[1]]])
    soup = trimesh.Trimesh(np.vstack([tris, sliver]).reshape(-1, 3), np.arange(39).reshape(-1, 3), process=False)
    path = tmp_path / "soup.stl"
    path.write_bytes(soup.export(file_type="stl"))
    mesh = load_mesh(path)
    assert (mesh.n_vertices, mesh.n_faces) == (8, 12)
    assert any("dropped 1 faces that welding collapsed" in w for w in mesh.warnings)
    assert mesh.face_origin is None  # the sliver was the last triangle: the others keep their numbers
    first = trimesh.Trimesh(np.vstack([sliver, tris]).reshape(-1, 3), np.arange(39).reshape(-1, 3), process=False)
    path.write_bytes(first.export(file_type="stl"))
    assert load_mesh(path).face_origin == tuple(range(1, 13))


@pytest.mark.parametrize(
    "name, content, message",
    [
        ("mesh.xyz", b"1 2 3", "unknown mesh format '.xyz'"),
        ("mesh", b"1 2 3", "unknown mesh format"),
        ("empty.stl", b"", "the file is empty"),
        ("junk.stl", b"solid x\nthis is not an stl\n", "cannot read it as STL|no faces"),
        ("junk.ply", b"ply\nformat nonsense\n", "no end_header"),
        ("junk2.ply", b"PK\x03\x04zip", "not a PLY file"),
        ("junk.glb", b"glTF\x02\x00\x00\x00garbage", "cannot read it as GLB"),
        # bytes that are neither: said so, not what trimesh's last guess tripped on
        ("noise.stl", bytes(range(256)) * 2, r"not ASCII text, nor binary STL: its header's count of "
                                              r"triangles does not fit its 512 bytes"),
        ("noise.gltf", b"\x00\xff" * 40, "a glTF file is JSON text, and this is not"),
        ("broken.gltf", b'{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 5}}]}]}',
         "its meshes, accessors or buffers are missing or broken"),
    ],
)
def test_unreadable_files(tmp_path, name, content, message):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(UserError, match=message) as info:
        load_mesh(path)
    assert "\n" not in str(info.value)


def test_gltf_without_its_buffer_file(tmp_path):
    files = trimesh.creation.box().export(file_type="gltf")
    for name, data in files.items():
        if name == "model.gltf":
            (tmp_path / name).write_bytes(data)
    missing = sorted(n for n in files if n != "model.gltf")[0]
    with pytest.raises(UserError, match=f"the file {missing} it refers to is not beside it"):
        load_mesh(tmp_path / "model.gltf")


def test_missing_file_or_folder(tmp_path):
    with pytest.raises(UserError, match="no such file"):
        load_mesh(tmp_path / "absent.obj")
    (tmp_path / "folder.obj").mkdir()
    with pytest.raises(UserError, match="is a folder"):
        load_mesh(tmp_path / "folder.obj")


def test_library_entry_point(tmp_path):
    import origamifab

    path = write(tmp_path, "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert origamifab.load(path).n_faces == 1


# ---------------------------------------------------------------------- welding properties
def _random_closed_mesh(seed: int, n: int):
    from scipy.spatial import ConvexHull

    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n, 3))
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)  # on a sphere: every point is a hull vertex
    hull = ConvexHull(pts)
    return pts, [tuple(int(i) for i in s) for s in hull.simplices]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(6, 40), scale=st.floats(1e-3, 1e3))
def test_weld_below_tolerance_restores_topology(seed, n, scale):
    pts, faces = _random_closed_mesh(seed, n)
    pts = pts * scale
    rng = np.random.default_rng(seed + 1)
    soup = pts[np.array(faces)].reshape(-1, 3)
    diagonal = np.linalg.norm(soup.max(axis=0) - soup.min(axis=0))
    # every copy moves by less than a third of the tolerance: copies stay within it of each other
    jitter = rng.normal(size=soup.shape)
    jitter *= (rng.uniform(0, 0.3, size=(len(soup), 1)) * WELD_TOLERANCE * diagonal) / np.linalg.norm(jitter, axis=1, keepdims=True)
    soup_faces = [tuple(range(3 * k, 3 * k + 3)) for k in range(len(faces))]
    vertices, welded, merged = weld(soup + jitter, soup_faces, WELD_TOLERANCE)
    assert len(vertices) == len(pts) and merged == len(soup) - len(pts)
    # same faces up to the vertex renumbering: map each welded vertex to its original
    original = np.argmin(np.linalg.norm(vertices[:, None] - pts[None], axis=-1), axis=1)
    assert len(set(original.tolist())) == len(pts)
    assert [tuple(original[list(f)]) for f in welded] == faces


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(6, 40))
def test_weld_above_tolerance_merges_nothing(seed, n):
    pts, faces = _random_closed_mesh(seed, n)
    rng = np.random.default_rng(seed + 2)
    soup = pts[np.array(faces)].reshape(-1, 3)
    diagonal = np.linalg.norm(soup.max(axis=0) - soup.min(axis=0))
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    # the c-th copy of a vertex moves 3c tolerances along one line: copies stay 3 tolerances apart
    copy_number = np.zeros(len(soup), dtype=int)
    seen: dict[int, int] = {}
    for k, v in enumerate(np.array(faces).ravel()):
        copy_number[k] = seen.get(v, 0)
        seen[v] = copy_number[k] + 1
    offsets = (3 * (copy_number + 1) * WELD_TOLERANCE * diagonal)[:, None] * direction
    soup_faces = [tuple(range(3 * k, 3 * k + 3)) for k in range(len(faces))]
    vertices, welded, merged = weld(soup + offsets, soup_faces, WELD_TOLERANCE)
    assert merged == 0 and len(vertices) == len(soup) and welded == soup_faces


# ---------------------------------------------------------------------- OBJ parser property
@settings(max_examples=40, deadline=None)
@given(data=st.data(), n=st.integers(3, 12))
def test_obj_writer_variations_parse_back(data, n):
    """Any mix of face forms, negative indices, spacing, comments and continuations parses to the
    same polygons."""
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    pts = rng.normal(size=(n, 3))
    faces = [tuple(rng.choice(n, size=rng.integers(3, min(n, 6) + 1), replace=False).tolist()) for _ in range(5)]
    lines, defined = [], 0
    for i, p in enumerate(pts):
        sep = data.draw(st.sampled_from([" ", "  ", "\t"]))
        lines.append("v" + sep + sep.join(repr(float(x)) for x in p) + data.draw(st.sampled_from(["", " # c", " 1.0"])))
        defined += 1
    for face in faces:
        tokens = []
        for i in face:
            ref = str(i + 1) if data.draw(st.booleans()) else str(i - defined)
            tokens.append(ref + data.draw(st.sampled_from(["", "/1", "//1", "/1/1"])))
        if len(tokens) > 3 and data.draw(st.booleans()):
            lines += ["f " + " ".join(tokens[:2]) + " \\", "  " + " ".join(tokens[2:])]
        else:
            lines.append("f " + data.draw(st.sampled_from([" ", "   "])).join(tokens))
    vertices, parsed = parse_obj("\r\n".join(lines) + "\n")
    assert parsed == faces
    assert np.array_equal(vertices, pts)


# ---------------------------------------------------------------------- PLY (own reader)
def _ply(fmt: str, vertices, faces, face_colour: bool = False, extra_element: bool = False) -> bytes:
    """A PLY file with normals and colours on the vertices, optionally colours on the faces and
    an edge element after the faces."""
    header = [
        "ply", f"format {fmt} 1.0", "comment made by the origamifab tests",
        f"element vertex {len(vertices)}", "property float x", "property float y", "property double z",
        "property float nx", "property float ny", "property float nz", "property uchar red",
        f"element face {len(faces)}", "property list uchar int vertex_indices",
    ]
    if face_colour:
        header.append("property ushort material")
    if extra_element:
        header += ["element edge 1", "property int vertex1", "property int vertex2"]
    header.append("end_header")
    head = ("\n".join(header) + "\n").encode()
    if fmt == "ascii":
        rows = [f"{x!r} {y!r} {z!r} 0 0 1 200" for x, y, z in np.asarray(vertices).tolist()]
        rows += [f"{len(f)} " + " ".join(map(str, f)) + (" 7" if face_colour else "") for f in faces]
        if extra_element:
            rows.append("0 1")
        return head + ("\n".join(rows) + "\n").encode()
    order = "<" if fmt == "binary_little_endian" else ">"
    out = bytearray(head)
    vert = np.zeros(len(vertices), dtype=[("x", order + "f4"), ("y", order + "f4"), ("z", order + "f8"),
                                          ("n", order + "f4", (3,)), ("red", "u1")])
    vert["x"], vert["y"], vert["z"] = np.asarray(vertices, float).T
    out += vert.tobytes()
    for f in faces:
        out += np.array([len(f)], "u1").tobytes() + np.array(f, order + "i4").tobytes()
        if face_colour:
            out += np.array([7], order + "u2").tobytes()
    if extra_element:
        out += np.array([0, 1], order + "i4").tobytes()
    return bytes(out)


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
@pytest.mark.parametrize("face_colour, extra_element", [(False, False), (True, True)])
def test_ply_keeps_polygons(tmp_path, fmt, face_colour, extra_element):
    path = tmp_path / "prism.ply"
    # float32 x, y: compare with what the file can hold
    expected = PRISM_V.copy()
    expected[:, :2] = expected[:, :2].astype(np.float32)
    path.write_bytes(_ply(fmt, PRISM_V, PRISM_F, face_colour, extra_element))
    mesh = load_mesh(path)
    assert same_faces(mesh.faces, PRISM_F) and sorted(map(len, mesh.faces)) == [4, 4, 4, 4, 4, 5, 5]
    assert np.allclose(mesh.vertices, expected) and mesh.warnings == ()
    # all quads: the binary reader's one-shot path
    quads = cube()
    path.write_bytes(_ply(fmt, quads.vertices, quads.faces, face_colour, extra_element))
    assert load_mesh(path).faces == quads.faces


def test_ply_polygon_soup_is_welded(tmp_path):
    c = cube()
    pts = np.array([c.vertices[i] for f in c.faces for i in f])
    faces = [tuple(range(4 * k, 4 * k + 4)) for k in range(6)]
    path = tmp_path / "soup.ply"
    path.write_bytes(_ply("binary_little_endian", pts, faces))
    mesh = load_mesh(path)
    assert mesh.n_vertices == 8 and mesh.faces == c.faces and Topology(mesh).closed


@pytest.mark.parametrize(
    "content, message",
    [
        (b"", "the file is empty"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"),
        (b"ply\nelement vertex 0\nend_header\n", "no format line"),
        (b"ply\nformat binary_middle_endian 1.0\nend_header\n", "unknown PLY format"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "line 4: cannot read header line"),
        (b"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "a property before any element"),
        (b"ply\nformat ascii 1.0\nfrobnicate\nend_header\n", "unknown header line"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
         "no vertex element with x, y, z"),
        (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         b"end_header\n0 0 0\n1 0 0\n", "ends early \\(element 'vertex'\\)"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
         b"end_header\n0 zero 0\n", "'zero' in element 'vertex' is not a number"),
        (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         b"end_header\n0 0 0\n1 0 0\n0 1 0\n", "no faces"),
    ],
)
def test_ply_errors(tmp_path, content, message):
    path = tmp_path / "bad.ply"
    path.write_bytes(content)
    with pytest.raises(UserError, match=message) as info:
        load_mesh(path)
    assert "\n" not in str(info.value) and str(info.value).startswith("bad.ply: ")


@pytest.mark.parametrize("fmt", ["binary_little_endian", "binary_big_endian"])
def test_ply_truncated_binary(tmp_path, fmt):
    data = _ply(fmt, PRISM_V, PRISM_F)
    path = tmp_path / "cut.ply"
    for cut in (len(data) - 3, len(data) - 60, len(data) - 300):
        path.write_bytes(data[:cut])
        with pytest.raises(UserError, match="truncated"):
            load_mesh(path)

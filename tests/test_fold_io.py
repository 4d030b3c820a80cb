"""FOLD reader/writer round trip and its one-line errors."""

import json
from dataclasses import replace

import numpy as np
import pytest

from origamifab.errors import UserError
from origamifab.pattern.crease_pattern import CreasePattern
from origamifab.pattern.fold import from_fold_dict, read_fold, write_fold


def square_with_diagonal() -> CreasePattern:
    return CreasePattern(
        vertices=[[0, 0], [10, 0], [10, 10], [0, 10]],
        edges=[[0, 1], [1, 2], [2, 3], [3, 0], [0, 2]],
        assignment=["B", "B", "B", "B", "V"],
        fold_angle=[0, 0, 0, 0, 90],
        faces=[[0, 1, 2], [0, 2, 3]],
        folded=np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0], [5, 5, 50 ** 0.5]]),  # folded 90 degrees on the diagonal
    )


def test_round_trip(tmp_path):
    path = tmp_path / "sq.fold"
    write_fold(square_with_diagonal(), path)
    data = json.loads(path.read_text())
    assert data["file_spec"] == 1.2
    assert data["frame_unit"] == "mm"
    assert data["file_frames"][0]["frame_classes"] == ["foldedForm"]
    back = read_fold(path)
    assert back.assignment == ["B", "B", "B", "B", "V"]
    np.testing.assert_allclose(back.vertices, square_with_diagonal().vertices)
    np.testing.assert_allclose(back.fold_angle, [0, 0, 0, 0, 90])
    assert back.faces == [[0, 1, 2], [0, 2, 3]] and back.edges.tolist() == square_with_diagonal().edges.tolist()
    np.testing.assert_allclose(back.folded, square_with_diagonal().folded, rtol=1e-12)


def test_foreign_fold_without_angles_or_faces(tmp_path):
    path = tmp_path / "foreign.fold"
    path.write_text(json.dumps({
        "vertices_coords": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
        "edges_vertices": [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]],
        "edges_assignment": ["B", "B", "B", "B", "M", "v"],
    }))
    cp = read_fold(path)
    np.testing.assert_allclose(cp.fold_angle, [0, 0, 0, 0, -180, 180])
    assert cp.faces == []


@pytest.mark.parametrize("content, message", [
    ("not json", "invalid JSON"),
    ("[]", "top level"),
    ('{"vertices_coords": [[0,0]]}', "no vertices_coords or edges_vertices"),
    ('{"vertices_coords": [[0,0],[1,0]], "edges_vertices": [[0,5]]}', "edge 0"),
    ('{"vertices_coords": [[0,0],[1,0]], "edges_vertices": [[0,1]], "edges_assignment": ["X"]}', "assignment"),
])
def test_errors(tmp_path, content, message):
    path = tmp_path / "bad.fold"
    path.write_text(content)
    with pytest.raises(UserError, match=message):
        read_fold(path)


def _fold_with(fields: dict, frame: dict | None = None) -> dict:
    """The square with its diagonal as a FOLD object, `fields` set (and `frame` in its folded
    form's frame)."""
    from origamifab.pattern.fold import to_fold_dict

    data = to_fold_dict(replace(square_with_diagonal(), face_kind=["surface"] * 2, face_element=[0, 1],
                                face_molecule=[0, 1], mesh_scale=2.0))
    data.update(fields)
    data["file_frames"][0].update(frame or {})
    return data


@pytest.mark.parametrize("fields, message", [
    ({"edges_assignment": None}, r"edges_assignment must be a list"),
    ({"edges_assignment": ["B", "B", "B", "B", 5]}, r"edges_assignment\[4\] is 5"),
    ({"edges_foldAngle": ["a", 0, 0, 0, 90]}, r"edges_foldAngle\[0\] is \"a\"; expected an angle"),
    ({"edges_foldAngle": [0, 0, 90]}, r"edges_foldAngle has 3 entries for 5 edges"),
    ({"faces_vertices": 5}, r"faces_vertices must be a list of faces"),
    ({"faces_vertices": [[0, 1, "x"], [0, 2, 3]]}, r"face 0 is \[0, 1, \"x\"\]"),
    ({"faces_vertices": [[0, 1, 9], [0, 2, 3]]}, r"face 0 .* vertex indices \(0 to 3\)"),
    ({"faces_vertices": [[0, 1], [0, 2, 3]]}, r"face 0 .* at least three"),
    ({"faces_origamifab:kind": ["surface", "tuck"]}, r"faces_origamifab:kind\[1\] is \"tuck\""),
    ({"faces_origamifab:kind": ["surface"]}, r"faces_origamifab:kind has 1 entries for 2 faces"),
    ({"faces_origamifab:element": [0, None]}, r"faces_origamifab:element\[1\] is null"),
    ({"faces_origamifab:molecule": None}, r"faces_origamifab:molecule must be a list"),
    ({"origamifab:meshScale": "2"}, r"origamifab:meshScale is \"2\"; expected a positive number"),
    ({"origamifab:meshScale": -1}, r"meshScale is -1"),
    ({"edges_vertices": [[0, 10 ** 30]]}, r"edges_vertices must be lists of numbers"),
])
def test_fields_that_are_not_what_fold_says_are_named(fields, message):
    with pytest.raises(UserError, match=message):
        from_fold_dict(_fold_with(fields), "bad.fold")


def test_a_folded_form_that_is_not_numbers_is_named():
    with pytest.raises(UserError, match=r"file_frames\[0\]\.vertices_coords must be points"):
        from_fold_dict(_fold_with({}, {"vertices_coords": [["x", 0, 0]] * 4}))


@pytest.mark.parametrize("fields, frame, folded", [({"file_frames": 5}, None, False), ({"frame_classes": None}, None, True),
                                                   ({"frame_attributes": 3}, None, True),
                                                   ({}, {"frame_classes": "foldedForm"}, False)])
def test_odd_frame_lists_are_no_frames(fields, frame, folded):
    """frame_classes and file_frames that are no lists of strings or of objects name no frame:
    the pattern reads (without a folded form where its frame is not one), and verify reports
    the schema."""
    from origamifab.mesh.polymesh import PolyMesh
    from origamifab.pattern.verify import verify_fold_dict

    data = _fold_with(fields, frame) if fields.get("file_frames") != 5 else {**_fold_with({}), **fields}
    cp = from_fold_dict(data)
    assert (cp.folded is not None) == folded and len(cp.edges) == 5
    mesh = PolyMesh(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float), [[0, 1, 2], [0, 2, 3]])
    result = verify_fold_dict(data, mesh)
    assert "schema" in result.checks_failed()

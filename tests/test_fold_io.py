"""FOLD reader/writer round trip and its one-line errors."""

import json

import numpy as np
import pytest

from origamifab.errors import UserError
from origamifab.pattern.crease_pattern import CreasePattern
from origamifab.pattern.fold import read_fold, write_fold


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

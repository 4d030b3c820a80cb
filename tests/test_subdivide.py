"""mesh.subdivide (design --subdivide N): the same surface, every face split N x N."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from origamifab.cli import main
from origamifab.mesh.load import load_mesh
from origamifab.mesh.polymesh import PolyMesh
from origamifab.mesh.subdivide import subdivided

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _area(mesh: PolyMesh) -> float:
    V = mesh.vertices
    return sum(0.5 * float(np.linalg.norm(sum(np.cross(V[f[k]] - V[f[0]], V[f[k + 1]] - V[f[0]])
                                               for k in range(1, len(f) - 1)))) for f in mesh.faces)


def _directed_edges(mesh: PolyMesh) -> list[tuple[int, int]]:
    return [(a, b) for f in mesh.faces for a, b in zip(f, f[1:] + f[:1])]


def _prism(ring: list[tuple[float, float]], name: str) -> PolyMesh:
    """A closed prism over a polygon (counter-clockwise): two k-gons and k quads."""
    k = len(ring)
    V = [(x, y, 0.0) for x, y in ring] + [(x, y, 1.0) for x, y in ring]
    faces = [tuple(reversed(range(k))), tuple(range(k, 2 * k))]
    faces += [(i, (i + 1) % k, k + (i + 1) % k, k + i) for i in range(k)]
    return PolyMesh(np.array(V), tuple(faces), name=name)


MESHES = {"cube": lambda: load_mesh(EXAMPLES / "cube.obj"), "octahedron": lambda: load_mesh(EXAMPLES / "octahedron.obj"),
          "saddle": lambda: load_mesh(EXAMPLES / "saddle.obj"),
          # a non-convex pentagon, whose centroid lies outside it (a fan from there would fold over)
          "notched": lambda: _prism([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (1.0, 0.8), (0.0, 2.0)], "notched"),
          "hexagonal": lambda: _prism([(np.cos(t), np.sin(t)) for t in np.arange(6) * np.pi / 3], "hexagonal"),
          # a square with a vertex on one side (a straight corner: still convex, a fan of 5)
          "straight": lambda: _prism([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)], "straight")}


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("name", sorted(MESHES))
def test_subdivision_keeps_the_surface(name, n):
    """Split n x n: the same area (1e-9 relative), every new vertex on the face it came from, the
    original vertices where they were, the same Euler characteristic and boundary, each side
    used once in each direction (orientation kept), n^2 pieces per triangle or convex quad and
    per ear of a non-convex face or per corner of another (n = 1: the faces as they were), each piece keeping its file
    face."""
    mesh = MESHES[name]()
    sub = subdivided(mesh, n)
    out = sub.mesh
    assert abs(_area(out) - _area(mesh)) <= 1e-9 * _area(mesh)
    assert np.array_equal(out.vertices[: mesh.n_vertices], mesh.vertices)
    directed = _directed_edges(out)
    assert len(directed) == len(set(directed))
    boundary = [e for e in directed if e[::-1] not in set(directed)]
    before = [e for e in _directed_edges(mesh) if e[::-1] not in set(_directed_edges(mesh))]
    assert len(boundary) == n * len(before)
    euler = lambda m: m.n_vertices - len(m.edges) + m.n_faces  # noqa: E731
    assert euler(out) == euler(mesh)
    counts = np.bincount([out.file_face(f) for f in range(out.n_faces)], minlength=mesh.n_faces)
    for f, face in enumerate(mesh.faces):
        # the notched pentagons: their k - 2 ears, each split n x n; the other k-gons: a fan of k
        expected = 1 if n == 1 else n * n if len(face) in (3, 4) else n * n * (len(face) - (name == "notched") * 2)
        assert counts[mesh.file_face(f)] == expected
        corners = mesh.vertices[list(face)]
        normal = np.cross(corners, np.roll(corners, -1, axis=0)).sum(axis=0)  # Newell's: any three may be collinear
        normal /= np.linalg.norm(normal)
        mine = {v for g in range(out.n_faces) if out.file_face(g) == mesh.file_face(f) for v in out.faces[g]}
        assert np.abs((out.vertices[sorted(mine)] - corners[0]) @ normal).max() <= 1e-12 * (1 + np.abs(corners).max())


def test_a_cut_edge_of_the_input_maps_onto_its_pieces():
    """An input edge i-j becomes the chain of new edges from i to j, in either direction; a pair
    that is no edge passes through as it is (cut then names it)."""
    mesh = MESHES["cube"]()
    sub = subdivided(mesh, 3)
    i, j = (int(v) for v in mesh.edges[0])
    pieces = sub.edge_pieces(i, j)
    assert len(pieces) == 3 and pieces[0][0] == i and pieces[-1][1] == j
    assert all(b == c for (_, b), (c, _) in zip(pieces, pieces[1:]))
    assert all((min(a, b), max(a, b)) in sub.mesh.edge_index for a, b in pieces)
    assert sub.edge_pieces(j, i) == [(b, a) for a, b in reversed(pieces)]
    assert sub.edge_pieces(0, 10_000) == [(0, 10_000)]


def test_design_subdivide_writes_a_pattern_verify_checks_against_the_input(tmp_path):
    """`design --subdivide 2` on the octahedron: the summary says each input face was split 2 x 2
    (32 faces) and names the root as an input face, the .fold records it, and `verify` against the
    input mesh accepts it (it splits the mesh the same way); a cut given for the input maps onto
    its pieces."""
    runner = CliRunner()
    out = tmp_path / "o.fold"
    mesh = str(EXAMPLES / "octahedron.obj")
    result = runner.invoke(main, ["design", mesh, "--subdivide", "2", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "32 faces (each input face split 2 x 2)" in result.output
    import re

    assert int(re.search(r"root face (\d+)", result.output)[1]) < 8  # an input face, as --root takes it
    assert '"origamifab:subdivide": 2' in out.read_text()
    checked = runner.invoke(main, ["verify", str(out), mesh])
    assert checked.exit_code == 0, checked.output
    a, b = (int(v) for v in load_mesh(mesh).edges[0])
    report = tmp_path / "r.json"
    result = runner.invoke(main, ["design", mesh, "--subdivide", "2", "--cut", f"{a}-{b}", "-o", str(out),
                                  "--report", str(report)])
    assert result.exit_code == 0, result.output
    import json

    cut = {tuple(sorted(e)) for e in json.loads(report.read_text())["cut_edges"]}
    pieces = subdivided(load_mesh(mesh), 2).edge_pieces(a, b)
    assert {tuple(sorted(p)) for p in pieces} <= cut


def test_subdivide_refuses_zero():
    result = CliRunner().invoke(main, ["design", str(EXAMPLES / "cube.obj"), "--subdivide", "0", "-o", "x.fold"])
    assert result.exit_code == 2 and "--subdivide" in result.output
    with pytest.raises(ValueError):
        subdivided(MESHES["cube"](), 0)

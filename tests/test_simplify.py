"""Simplifying a mesh too fine to fold (mesh.simplify, mesh.write, `origamifab simplify`): the
result is a valid mesh of the input's topology near the input's surface, written in every
format load reads; a count that would change the topology is refused with what to do."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from origamifab.cli import main
from origamifab.errors import UserError
from origamifab.mesh.load import load_mesh
from origamifab.mesh.polymesh import PolyMesh
from origamifab.mesh.simplify import simplify
from origamifab.mesh.topology import Topology
from origamifab.mesh.write import SUFFIXES, write_mesh

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _icosphere(subdivisions: int) -> PolyMesh:
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions)
    return PolyMesh(np.asarray(sphere.vertices), [tuple(f) for f in np.asarray(sphere.faces).tolist()], name="ico")


def test_a_fine_sphere_is_simplified_to_about_the_count_asked_near_its_surface():
    fine = _icosphere(3)  # 1280 faces on the unit sphere
    result = simplify(fine, 200)
    coarse = result.mesh
    assert result.faces_before == 1280 and abs(coarse.n_faces - 200) <= 20
    topo = Topology(coarse)
    assert topo.closed and topo.genus == 0
    radius = np.linalg.norm(coarse.vertices, axis=1)
    assert np.abs(radius - 1).max() < 0.03  # its vertices stay on the sphere (quadrics put some just outside)
    # the deviation (over the bounding box's diagonal, 2 sqrt(3)) is of the order of how far the
    # coarse faces' middles sag below the sphere
    middles = coarse.vertices[[list(f) for f in coarse.faces]].mean(axis=1)
    sag = 1 - np.linalg.norm(middles, axis=1).min()
    diagonal = float(np.linalg.norm(np.ptp(fine.vertices, axis=0)))
    assert 0.3 * sag / diagonal < result.deviation < 0.03


def test_the_topology_and_the_boundary_are_kept_or_the_count_is_refused():
    bunny = load_mesh(EXAMPLES / "bunny.obj")  # open at its base: one boundary loop
    coarse = simplify(bunny, 150).mesh
    assert len(Topology(coarse).boundary_loops) == 1 and Topology(coarse).genus == 0
    torus = load_mesh(EXAMPLES / "torus.obj")  # 48 quads
    assert Topology(simplify(torus, 40).mesh).genus == 1
    with pytest.raises(UserError, match=r"torus.obj collapsed to 12 faces .*; ask for more faces"):
        simplify(torus, 12)
    with pytest.raises(UserError, match=r"--faces 3: give at least 4"):
        simplify(torus, 3)
    assert simplify(torus, 100).mesh is torus  # no more faces than asked: as it is


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_a_written_mesh_loads_back_the_same(tmp_path, suffix):
    torus = load_mesh(EXAMPLES / "torus.obj")
    path = tmp_path / f"t{suffix}"
    write_mesh(torus, path)
    back = load_mesh(path)
    polygons = suffix in (".obj", ".off")  # the others hold triangles
    assert back.n_faces == (torus.n_faces if polygons else 2 * torus.n_faces)
    assert np.allclose(np.sort(back.vertices, axis=0), np.sort(torus.vertices, axis=0), atol=1e-6)
    assert Topology(back).genus == 1


def test_the_command_writes_the_simplified_mesh_and_refuses_bad_arguments(tmp_path):
    out = tmp_path / "bunny150.stl"
    result = CliRunner().invoke(main, ["simplify", str(EXAMPLES / "bunny.obj"), "--faces", "150", "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "bunny.obj: 374 faces -> 150 triangles" in result.output and "largest deviation" in result.output
    assert load_mesh(out).n_faces == 150
    bad = CliRunner().invoke(main, ["simplify", str(EXAMPLES / "bunny.obj"), "--faces", "150", "-o",
                                    str(tmp_path / "b.xyz")])
    assert bad.exit_code == 2 and "a mesh is written as .obj" in bad.output and not (tmp_path / "b.xyz").exists()
    few = CliRunner().invoke(main, ["simplify", str(EXAMPLES / "torus.obj"), "--faces", "12", "-o",
                                    str(tmp_path / "t.obj")])
    assert few.exit_code == 2 and "ask for more faces" in few.output and not (tmp_path / "t.obj").exists()
    assert "Traceback" not in bad.output + few.output


def test_design_says_where_the_edges_come_out_short_on_the_sheet(tmp_path):
    args = ["design", str(EXAMPLES / "cube.obj"), "-o", str(tmp_path / "c.fold")]
    assert "note: the mesh's edges" not in CliRunner().invoke(main, args).output  # 49 mm on 300 mm
    small = CliRunner().invoke(main, args + ["--sheet", "15"])
    assert small.exit_code == 0 and re.search(r"note: the mesh's edges are 0\.\d+ mm long on the sheet on average",
                                              small.output)

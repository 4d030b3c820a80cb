"""End to end: mesh -> cut -> solve -> crease -> .fold -> independent verify (issue 3's tests).

A pattern is only ever written when it verifies. The named cases are cuts that solve lays out
(a refusal fails the test); the random height fields skip those it refuses. A layout that solve
returns satisfies the conditions, so crease must turn it into a pattern: a refusal there means
the two disagree about a condition (e.g. (9) at a boundary molecule), and fails the test.
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from _solver_meshes import as_disk, height_grid, pyramid_fan
from origamifab.errors import DesignError
from origamifab.mesh.cut import cut
from origamifab.mesh.load import load_mesh
from origamifab.origamizer.crease import crease
from origamifab.origamizer.solve import solve
from origamifab.pattern.fold import write_fold
from origamifab.pattern.verify import verify_file

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def design_and_verify(mesh, disk, path):
    cp = crease(solve(disk))
    write_fold(cp, path)
    result = verify_file(path, mesh)
    assert result.ok, result.summary()
    assert result.stats["surface_faces"] >= mesh.n_faces
    return cp


@pytest.mark.parametrize("name, root", [("cube", 0), ("cube", 3), ("saddle", None), ("torus", None),
                                        ("bump", None), ("octahedron", None), ("bunny", "design's")])
def test_example(name, root, tmp_path):
    mesh = load_mesh(EXAMPLES / f"{name}.obj")
    if root == "design's":  # no single-path cut of the bunny lays out: the cut design's search finds
        from origamifab.origamizer.design import design

        _, report = design(mesh)
        disk = cut(mesh, root=report["root_face"], cuts=[tuple(e) for e in report["cut_edges"]])
    else:
        disk = cut(mesh, root=root)
    cp = design_and_verify(mesh, disk, tmp_path / f"{name}.fold")
    # the folded form puts every surface vertex on the scaled mesh (checked by verify) and the
    # tucks behind it: every tuck vertex within the mesh's scaled bounding box grown by its size
    lo, hi = cp.mesh_scale * mesh.vertices.min(axis=0), cp.mesh_scale * mesh.vertices.max(axis=0)
    grow = np.max(hi - lo)
    assert np.all(cp.folded >= lo - grow) and np.all(cp.folded <= hi + grow)


@pytest.mark.parametrize("mesh", [pyramid_fan(6, 0.5), pyramid_fan(5, 0.3), height_grid(3, 3, lambda x, y: 0.1 * x * y)],
                         ids=["fan6", "fan5", "twisted3x3"])
def test_small_disks(mesh, tmp_path):
    design_and_verify(mesh, as_disk(mesh), tmp_path / "m.fold")


@settings(max_examples=12, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(nx=st.integers(2, 4), ny=st.integers(2, 4),
       heights=st.lists(st.floats(-0.4, 0.4), min_size=25, max_size=25), quads=st.booleans())
def test_random_height_fields(tmp_path_factory, nx, ny, heights, quads):
    """Every layout that solve returns becomes a pattern that verifies."""
    h = np.array(heights).reshape(5, 5)
    mesh = height_grid(nx, ny, lambda x, y: float(h[x, y]) if not quads else float(h[x, 0] + h[0, y]), quads=quads)
    path = tmp_path_factory.mktemp("hf") / "h.fold"
    try:
        layout = solve(as_disk(mesh))
    except DesignError:
        return  # no layout: nothing is written, nothing to verify
    cp = crease(layout)
    write_fold(cp, path)
    result = verify_file(path, mesh)
    assert result.ok, result.summary()


def _trimesh_solid(name: str):
    import trimesh

    from origamifab.mesh.polymesh import PolyMesh

    tm = {"icosahedron": lambda: trimesh.creation.icosahedron(),
          "box": lambda: trimesh.creation.box(),
          "cylinder8": lambda: trimesh.creation.cylinder(1.0, 2.0, sections=8),
          "cone7": lambda: trimesh.creation.cone(1.0, 1.5, sections=7)}[name]()
    return PolyMesh(tm.vertices, [tuple(int(i) for i in f) for f in tm.faces], name=name)


@pytest.mark.parametrize("name, root", [("icosahedron", 3), ("box", 0), ("cylinder8", 4), ("cone7", 0),
                                        ("cone7", 4)])
def test_closed_solids(name, root, tmp_path):
    mesh = _trimesh_solid(name)
    design_and_verify(mesh, cut(mesh, root=root), tmp_path / f"{name}.fold")

"""The design pipeline and command (issue 3 items 6 and 7): outputs written, checked by the
independent verifier from the written .fold and the input mesh; report figures; library API."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from origamifab.mesh.load import load_mesh
from origamifab.pattern.verify import verify_file

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "origamifab", *args], capture_output=True, text=True)


def test_design_command_writes_verified_outputs(tmp_path):
    fold, svg, dxf, rep = (tmp_path / f"saddle.{s}" for s in ("fold", "svg", "dxf", "json"))
    proc = run_cli("design", str(EXAMPLES / "saddle.obj"), "-o", str(fold), "-o", str(svg),
                   "-o", str(dxf), "--sheet", "200", "--trials", "3", "--report", str(rep))
    assert proc.returncode == 0, proc.stderr
    for p in (fold, svg, dxf, rep):
        assert p.exists() and p.stat().st_size > 0
    result = verify_file(fold, load_mesh(EXAMPLES / "saddle.obj"))
    assert result.ok, result.summary()
    report = json.loads(rep.read_text())
    assert report["faces"] == 64
    assert 0 < report["efficiency"] <= 1
    assert max(report["pattern_size_mm"]) <= 200 + 1e-6
    timings = report["timings"]
    assert timings["total"] >= timings["load"] + timings["cut"] + timings["solve"] + timings["crease"] - 1e-6 > 0
    for key, entry in report["conditions"].items():
        if entry["required"] and entry["min_slack"] is not None:  # None: nothing to check
            assert entry["min_slack"] >= -1e-9, key
    out = proc.stdout
    assert "efficiency" in out and "edge-tucking" in out and "vertex-tucking" in out and "ms" in out


def test_design_command_bad_input(tmp_path):
    bad = tmp_path / "nothing.obj"
    bad.write_text("v 0 0 0\n")
    out = tmp_path / "x.fold"
    proc = run_cli("design", str(bad), "-o", str(out))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists()
    proc = run_cli("design", str(EXAMPLES / "saddle.obj"), "-o", str(tmp_path / "x.png"))
    assert proc.returncode == 2 and not (tmp_path / "x.png").exists()
    proc = run_cli("design", str(EXAMPLES / "saddle.obj"), "-o", str(out), "--cut", "nonsense")
    assert proc.returncode == 2 and not out.exists()


def test_library_api_chain(tmp_path):
    import origamifab

    mesh = origamifab.load(EXAMPLES / "saddle.obj")
    disk = origamifab.cut(mesh)
    layout = origamifab.solve(disk)
    cp = origamifab.crease(layout, sheet_mm=150)
    origamifab.write_fold(cp, tmp_path / "s.fold")
    assert verify_file(tmp_path / "s.fold", mesh).ok
    cp2, report = origamifab.design(mesh, sheet_mm=150, max_trials=3)
    assert report["efficiency"] >= layout.report["efficiency"] - 1e-12  # best of several cuts
    assert 1 <= len(report["cuts_tried"]) <= 3
    origamifab.write_fold(cp2, tmp_path / "s2.fold")
    assert verify_file(tmp_path / "s2.fold", mesh).ok
    assert max(np.ptp(cp2.vertices, axis=0)) <= 150 + 1e-6


def test_import_is_light():
    code = "import sys, origamifab; print('numpy' in sys.modules, 'scipy' in sys.modules)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("name", ["saddle", "bump", "cube", "octahedron", "torus"])
def test_examples_end_to_end_verified(name, tmp_path):
    """design -> .fold -> the independent verifier, on the example meshes (the automatic cut
    search picks the cut); the bunny has its own test below (fewer trials, to stay quick)."""
    import origamifab

    mesh = load_mesh(EXAMPLES / f"{name}.obj")
    cp, report = origamifab.design(mesh, max_trials=8)
    path = tmp_path / f"{name}.fold"
    origamifab.write_fold(cp, path)
    result = verify_file(path, mesh)
    assert result.ok, result.summary()
    assert report["efficiency"] > 0.05
    for key, entry in report["conditions"].items():
        if entry["required"] and entry["min_slack"] is not None:
            assert entry["min_slack"] >= -1e-9, key


def test_bunny_designs_and_verifies(tmp_path):
    """The decimated Stanford bunny (374 triangles): its thin vertex molecules next to wide tucks
    need edge splitting of tilted molecules (Section 7), which dents vertex molecules at the
    split digons' ends. Three cut trials include one that solves; the written .fold passes the
    independent verifier, dents and all."""
    import origamifab

    mesh = load_mesh(EXAMPLES / "bunny.obj")
    cp, report = origamifab.design(mesh, max_trials=3)
    path = tmp_path / "bunny.fold"
    origamifab.write_fold(cp, path)
    result = verify_file(path, mesh)
    assert result.ok, result.summary()
    assert report["faces"] == 374
    assert report["molecules"]["splits"] > 0
    assert report["efficiency"] >= 0.10
    for key, entry in report["conditions"].items():
        if entry["required"] and entry["min_slack"] is not None:
            assert entry["min_slack"] >= -1e-9, key


def test_a_wider_search_without_a_valid_layout_searches_as_wide_as_it_goes(tmp_path):
    """trimesh's capsule of radius 0.5, 10 x 10 (200 faces): no cut of the default search nor of
    wider_trials(mesh) (20) lays out ((9o) and (9*) fail), so design searches MAX_WIDER_TRIALS
    and finds one, which verifies; with max_trials given it keeps to them and refuses."""
    import trimesh

    from origamifab.errors import DesignError
    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer import design as pipeline
    from origamifab.pattern.fold import to_fold_dict
    from origamifab.pattern.verify import verify_fold_dict

    trimesh.creation.capsule(height=1.0, radius=0.5, count=[10, 10]).export(tmp_path / "capsule.obj")
    mesh = load_mesh(tmp_path / "capsule.obj")
    assert pipeline.wider_trials(mesh) < pipeline.MAX_WIDER_TRIALS
    with pytest.raises(DesignError, match="no valid layout"):
        pipeline.design(mesh, max_trials=pipeline.wider_trials(mesh))
    cp, report = pipeline.design(mesh)
    tried = report["cuts_tried"]
    assert pipeline.wider_trials(mesh) < len(tried) <= pipeline.MAX_WIDER_TRIALS and any(t["valid"] for t in tried)
    result = verify_fold_dict(to_fold_dict(cp), mesh)
    assert result.ok, result.summary()


def test_a_default_search_without_a_valid_layout_searches_wider(monkeypatch):
    """A smooth icosphere (320 faces, no vertex past cut.SHARP_THRESHOLD) with a default search
    of one trial: its one cut is the two-edge slit between the two most curved vertices, which no
    layout fits, so design searches wider_trials(mesh) and finds one; with max_trials=1 given, it
    keeps to it and refuses."""
    import numpy as np
    import trimesh

    from origamifab.errors import DesignError
    from origamifab.mesh.polymesh import PolyMesh
    from origamifab.origamizer import design as pipeline
    from origamifab.pattern.fold import to_fold_dict
    from origamifab.pattern.verify import verify_fold_dict

    sphere = trimesh.creation.icosphere(2)
    mesh = PolyMesh(np.asarray(sphere.vertices, float), [tuple(f) for f in sphere.faces.tolist()], name="ico2")
    with pytest.raises(DesignError, match="no translation satisfies"):
        pipeline.design(mesh, max_trials=1)
    monkeypatch.setattr(pipeline, "default_trials", lambda mesh: 1)
    cp, report = pipeline.design(mesh)
    tried = report["cuts_tried"]
    assert tried[0]["cut_edges"] == 2 and not tried[0]["valid"]
    assert 1 < len(tried) <= pipeline.wider_trials(mesh)
    result = verify_fold_dict(to_fold_dict(cp), mesh)
    assert result.ok, result.summary()


def test_a_flat_square_of_two_triangles_is_refused_with_what_helps():
    """A unit square of two triangles: each boundary molecule at least the width margin wide, (9o)
    at its corners asks more turn of the tucks than its four corners can give together (at the two
    on the diagonal the vertex molecule is a trapezoid), so no layout exists. The refusal says to
    split the faces, not to cut through a vertex (nothing is curved: no cut helps); split 3 x 3,
    it designs and verifies."""
    import numpy as np

    from origamifab.errors import DesignError
    from origamifab.mesh.polymesh import PolyMesh
    from origamifab.origamizer import design as pipeline
    from origamifab.pattern.fold import to_fold_dict
    from origamifab.pattern.verify import verify_fold_dict

    square = PolyMesh(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float), [(0, 1, 2), (0, 2, 3)],
                      name="square")
    with pytest.raises(DesignError) as info:
        pipeline.design(square)
    message = str(info.value)
    assert "(9o)" in message and "on the surface's edge: split the faces (--subdivide 3" in message
    assert "cut through" not in message
    cp, report = pipeline.design(square, subdivide=3)
    assert report["efficiency"] > 0.3
    result = verify_fold_dict(to_fold_dict(cp), square)
    assert result.ok, result.summary()
    said: list[str] = []
    cp, report = pipeline.design(square, subdivide="auto", status=said.append)  # the least split that lays out
    assert report["subdivide"] == 2 and said == [said[0]] and "does not lay out as it is" in said[0]
    assert verify_fold_dict(to_fold_dict(cp), square).ok
    from dataclasses import replace

    def never(n: int):
        raise DesignError(f"no layout split {n} x {n}")

    with pytest.raises(DesignError, match=r"^no layout split 1 x 1; split 2 x 2, 3 x 3, 4 x 4, 5 x 5, 6 x 6 "
                                          r"\(--subdivide auto\) it does not lay out either$"):
        pipeline._least_split(square, "approximate", None, never)
    with pytest.raises(DesignError, match=r"^no layout split 1 x 1; --subdivide auto splits a mesh only up to 2000"):
        pipeline._least_split(replace(square, faces=square.faces * 600), "approximate", None, never)


def test_a_genus_two_slab_designs_end_to_end(tmp_path):
    """A closed surface of genus 2 (a 5 x 3 slab with two holes): cut to a disk through both
    handles, solved, creased, written, and accepted by the independent verifier."""
    from _meshes import voxels

    from origamifab.mesh.topology import Topology
    from origamifab.origamizer.design import design
    from origamifab.pattern.fold import write_fold

    mesh = voxels({(x, y, 0) for x in range(5) for y in range(3)} - {(1, 1, 0), (3, 1, 0)}, name="genus2")
    assert Topology(mesh).genus == 2
    cp, report = design(mesh)
    assert report["efficiency"] > 0.05
    write_fold(cp, tmp_path / "g2.fold")
    result = verify_file(tmp_path / "g2.fold", mesh)
    assert result.ok, result.summary()


def test_design_leaves_the_garbage_collector_as_it_found_it():
    """design pauses Python's cyclic garbage collector while it runs (design._collector_paused:
    off when it reports folding a layout) and leaves it enabled or disabled as it was, after a
    refusal too."""
    import gc

    from origamifab.errors import UserError
    from origamifab.origamizer.design import design

    cube = EXAMPLES / "cube.obj"
    was = gc.isenabled()
    try:
        for enabled in (True, False):
            gc.enable() if enabled else gc.disable()
            during = []
            cp, _ = design(cube, fold="exact", status=lambda line: during.append(gc.isenabled()))
            assert during and not any(during)
            assert gc.isenabled() == enabled and cp.folded_exact
            with pytest.raises(UserError):
                design(cube, sheet_mm=1e-9)
            assert gc.isenabled() == enabled
    finally:
        gc.enable() if was else gc.disable()

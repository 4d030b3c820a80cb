"""Sink folds (origamizer.sink, paper Section 4.3.3) and condition (12) on the designed examples:
checked from the written .fold file and the input mesh."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from origamifab.mesh.load import load_mesh
from origamifab.origamizer.tuck_proxy import mean_edge_length, tuck_proxy
from origamifab.pattern.fold import read_fold
from origamifab.pattern.verify import verify_file
from origamifab.pattern.verify_folded import verify_folded

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _depths(cp, mesh):
    """(tuck depth, border depth, proxy depth) of every mesh vertex with a vertex tuck, from the
    pattern's folded form: the deepest corner of its vertex-tuck faces along the joint axis, the
    deepest corner they share with another face, and d'(i), all in pattern units."""
    proxy = tuck_proxy(mesh)
    s = float(cp.mesh_scale)
    origin = mesh.vertices * s
    X = cp.folded
    tuck, border, has = np.zeros(mesh.n_vertices), np.zeros(mesh.n_vertices), np.zeros(mesh.n_vertices, bool)
    mine = [np.zeros(len(X), bool) for _ in range(mesh.n_vertices)]
    used = np.zeros((mesh.n_vertices, len(X)), bool)
    for face, kind, el in zip(cp.faces, cp.face_kind, cp.face_element):
        if kind == "vertex-tuck":
            mine[el][face] = True
            has[el] = True
        for i in range(mesh.n_vertices):
            if not (kind == "vertex-tuck" and el == i):
                used[i, face] = True
    for i in np.flatnonzero(has):
        z = (X - origin[i]) @ proxy.axis[i]
        tuck[i] = z[mine[i]].max()
        shared = mine[i] & used[i]
        border[i] = z[shared].max() if shared.any() else 0.0
    return tuck, border, proxy.depth * s, has


@pytest.fixture(scope="module")
def cube_folded():
    """The cube's exact folded form before its sinks (design with the splits, crimps, fold_exact),
    and its tuck proxy."""
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.design import design
    from origamifab.origamizer.folded_form import fold_exact
    from origamifab.origamizer.solve import mesh_tuck_proxy

    mesh = load_mesh(EXAMPLES / "cube.obj")
    cp, _ = design(mesh, split_10=True, split_11=True)
    return mesh, fold_exact(add_crimps(cp), mesh, hidden=False), mesh_tuck_proxy(mesh)


def _accordion(monkeypatch, cube_folded):
    """cube_folded with the sinks set to a tuck proxy 0.3 as deep and SINK_TOPS = (0.8,): its
    vertex tucks reach to 1.7 times the sink depth and are sunk back and forth, several planes
    each. Returns (mesh, folded form, tuck proxy, the shallow proxy)."""
    from dataclasses import replace

    from origamifab.origamizer import sink

    mesh, folded, real = cube_folded
    shallow = replace(real, depth=0.3 * real.depth)
    monkeypatch.setattr(sink, "mesh_tuck_proxy", lambda m: shallow)
    monkeypatch.setattr(sink, "SINK_TOPS", (0.8,))
    return mesh, folded, real, shallow


@pytest.mark.parametrize("name", ["cube", "octahedron"])
def test_design_sinks_tucks_to_the_proxy_or_their_border(name, tmp_path):
    """After `design --fold exact` every vertex tuck is no deeper than the larger of d'(i) and its
    border with the edge tucks (the paper's max d_edge); the octahedron's tucks, and the cube's in
    its layout of 12 trials (0.170; its default search's 0.193 needs no sink), are deeper than d'
    before, so some are sunk; the sunk pattern passes both verifiers; the reported (12) is the one
    recomputed from the file."""
    mesh_path = EXAMPLES / f"{name}.obj"
    out, report = tmp_path / f"{name}.fold", tmp_path / f"{name}.json"
    trials = ["--trials", "12"] if name == "cube" else []
    proc = subprocess.run([sys.executable, "-m", "origamifab", "design", str(mesh_path), "-o", str(out),
                           "--fold", "exact", "--report", str(report), *trials], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    import json

    folded = json.loads(report.read_text())["folded_form"]
    assert folded["sunk"] >= 1
    assert f"{folded['sunk']} sink folds" in proc.stdout and "(12) tuck depth slack" in proc.stdout
    mesh = load_mesh(mesh_path)
    assert verify_file(out, mesh).ok
    cp = read_fold(out)
    check = verify_folded(cp, mesh)
    assert check.ok and check.check("isometry").worst <= 1e-6, check.summary()
    tuck, border, proxy, has = _depths(cp, mesh)
    size = float(np.ptp(cp.folded, axis=0).max())
    assert (tuck[has] <= np.maximum(proxy[has], border[has]) + 1e-7 * size).all()
    slack = (proxy - tuck)[has] / (mean_edge_length(mesh) * float(cp.mesh_scale))
    c12 = folded["conditions"]["12"]
    assert c12["min_slack"] == pytest.approx(slack.min(), abs=1e-6)
    assert c12["violations"] == int((slack < -1e-7).sum())
    # where (12) still fails, the tuck's border with its edge tucks is already deeper than d' (11)
    failing = np.flatnonzero(has)[slack < -1e-7]
    assert (border[failing] > proxy[failing]).all()


def test_saddle_needs_no_sink(tmp_path):
    """The saddle's tucks are within the proxy: nothing is sunk and (12) holds everywhere."""
    from origamifab.origamizer.design import design

    _, report = design(EXAMPLES / "saddle.obj", fold="exact")
    folded = report["folded_form"]
    assert folded["sunk"] == 0
    assert folded["conditions"]["12"]["violations"] == 0 and folded["conditions"]["12"]["min_slack"] > 0


def _first_fold_fails(monkeypatch) -> list[int]:
    """folded_form.fold_exact made to refuse the first layout's patterns (naming mesh vertex 0),
    one for each of design's CRIMP_TRIES, and fold the others; the list it returns grows by one
    per call."""
    from origamifab.errors import DesignError
    from origamifab.origamizer import folded_form
    from origamifab.origamizer.design import CRIMP_TRIES

    real, calls = folded_form.fold_exact, []

    def first_fails(cp, mesh, *args, **kwargs):
        calls.append(len(cp.vertices))
        if len(calls) <= len(CRIMP_TRIES):
            raise DesignError("no exact folded form: the vertex molecule of mesh vertex 0 stays stretched")
        return real(cp, mesh, *args, **kwargs)

    monkeypatch.setattr(folded_form, "fold_exact", first_fails)
    return calls


def test_a_layout_that_does_not_fold_gives_way_to_the_next(monkeypatch):
    """design(fold="exact") takes the layouts in efficiency order: where the most efficient one
    has no exact folded form (with any of its crimps), the next one is folded, and the report
    says one was refused."""
    from origamifab.origamizer.design import CRIMP_TRIES, design

    _, plain = design(EXAMPLES / "cube.obj")
    calls = _first_fold_fails(monkeypatch)
    _, report = design(EXAMPLES / "cube.obj", fold="exact")
    assert len(calls) == len(CRIMP_TRIES) + 1 and report["folded_form"]["layouts_refused"] == 1
    assert report["folded_form"]["crimp_creases"] == 2
    assert report["efficiency"] <= plain["efficiency"]  # the runner-up, not the best
    assert report["folded_form"]["form"] == "exact"


def _failing_at(vertices: list[int], calls: list[int], tries: int):
    """A fold_exact that fails every layout, the k-th (with each of its `tries` crimps) at the
    tuck of mesh vertex vertices[k]; each call appends to `calls`."""
    from origamifab.errors import DesignError

    def fold(cp, mesh, *args, **kwargs):
        calls.append(len(cp.vertices))
        at = vertices[(len(calls) - 1) // tries]
        error = DesignError(f"no exact folded form: the vertex molecule of mesh vertex {at} stays stretched")
        error.mesh_vertex = at
        raise error
    return fold


def test_layouts_stop_when_the_same_tuck_fails_three_times_in_a_row(monkeypatch):
    """A tuck that fails at the same mesh vertex in SAME_TUCK_FAILURES layouts in a row is the
    mesh's, not the layout's: design(fold="exact") stops there and says so; where the failing
    vertex changes it goes on, up to EXACT_LAYOUTS layouts."""
    from origamifab.errors import DesignError
    from origamifab.origamizer import design as design_module
    from origamifab.origamizer import folded_form
    from origamifab.origamizer.design import CRIMP_TRIES, EXACT_LAYOUTS, SAME_TUCK_FAILURES, design

    calls: list[int] = []
    tries = len(CRIMP_TRIES)  # folds a layout gets
    monkeypatch.setattr(design_module, "EXACT_LAYOUTS", SAME_TUCK_FAILURES + 1)  # the run, not the cap, stops it
    monkeypatch.setattr(folded_form, "fold_exact", _failing_at([4] * 20, calls, tries))
    with pytest.raises(DesignError, match=r"vertex 4 stays stretched \(and 2 other layout\(s\) too\); the tuck at "
                                          r"mesh vertex 4 failed in the last 3, so no more layouts were tried"):
        design(EXAMPLES / "cube.obj", fold="exact", max_trials=8)
    assert len(calls) == SAME_TUCK_FAILURES * tries
    monkeypatch.setattr(design_module, "EXACT_LAYOUTS", EXACT_LAYOUTS)
    calls.clear()
    monkeypatch.setattr(folded_form, "fold_exact", _failing_at([4, 5, 6, 7, 0, 1, 2, 3] * 3, calls, tries))
    with pytest.raises(DesignError, match="vertex 4 stays stretched") as failed:
        design(EXAMPLES / "cube.obj", fold="exact", max_trials=6)
    assert len(calls) == EXACT_LAYOUTS * tries and f"{EXACT_LAYOUTS} layouts failed, so no more layouts were tried" in str(failed.value)


def test_an_exact_design_folds_more_layouts_of_the_widest_search_unless_one_tuck_keeps_failing(monkeypatch):
    """Where none of the layouts of the default search (and of WIDER_TRIALS) folds, each failing
    at another tuck, design(fold="exact") searches wider_trials(mesh) and folds more layouts, at
    most wider_exact_layouts(mesh) in all (the cube: as many as that search finds, up to 12); where
    one tuck fails in SAME_TUCK_FAILURES layouts in a row it stops there and searches no wider."""
    from origamifab.errors import DesignError
    from origamifab.origamizer import folded_form
    from origamifab.origamizer.design import (CRIMP_TRIES, EXACT_LAYOUTS, MAX_WIDER_EXACT_LAYOUTS,
                                              SAME_TUCK_FAILURES, design)

    calls: list[int] = []
    tries = len(CRIMP_TRIES)
    monkeypatch.setattr(folded_form, "fold_exact", _failing_at([4, 5, 6, 7, 0, 1, 2, 3] * 5, calls, tries))
    with pytest.raises(DesignError, match="vertex 4 stays stretched") as failed:
        design(EXAMPLES / "cube.obj", fold="exact")
    layouts = len(calls) // tries
    assert EXACT_LAYOUTS < layouts <= MAX_WIDER_EXACT_LAYOUTS  # the cube's 6 faces: 200 // 6 -> 12
    assert (layouts == MAX_WIDER_EXACT_LAYOUTS) == (f"{MAX_WIDER_EXACT_LAYOUTS} layouts failed" in str(failed.value))
    calls.clear()
    monkeypatch.setattr(folded_form, "fold_exact", _failing_at([4] * 40, calls, tries))
    with pytest.raises(DesignError, match="the tuck at mesh vertex 4 failed in the last 3"):
        design(EXAMPLES / "cube.obj", fold="exact")
    assert len(calls) == SAME_TUCK_FAILURES * tries


def test_an_exact_design_searches_wider_where_no_layout_of_the_default_search_folds(monkeypatch):
    """Where every layout of the default search fails to fold (here the cube's one trial, its
    fold made to fail), design(fold="exact") searches WIDER_TRIALS trials and folds the next
    layout; given max_trials, it keeps to them and refuses."""
    from origamifab.errors import DesignError
    from origamifab.origamizer import design as design_module

    tries = len(design_module.CRIMP_TRIES)
    monkeypatch.setattr(design_module, "DEFAULT_TRIAL_FACES", 6)  # the cube (6 faces): 1 trial
    calls = _first_fold_fails(monkeypatch)
    cp, report = design_module.design(EXAMPLES / "cube.obj", fold="exact")
    assert len(calls) == tries + 1 and report["folded_form"]["form"] == "exact"
    assert report["folded_form"]["layouts_refused"] == 1
    assert len(report["cuts_tried"]) > 1  # the wider search
    calls.clear()
    with pytest.raises(DesignError, match="mesh vertex 0 stays stretched"):
        design_module.design(EXAMPLES / "cube.obj", fold="exact", max_trials=1)
    assert len(calls) == tries


def test_a_tuck_deeper_than_two_proxies_is_sunk_back_and_forth(monkeypatch, cube_folded):
    """The cube's exact fold with a tuck proxy 0.3 as deep (so vertex tucks reach to 1.7 times the
    sink depth h) and SINK_TOPS = (0.8,): every point of a sunk tuck that was beyond h is folded back
    and forth between 0.8 h and h (the accordion of open sinks: each point's depth is the triangle
    wave of its old depth, its offset from the axis unchanged), more than one plane was needed,
    and the sunk pattern passes every folded-form check with faces isometric within 1e-6."""
    from origamifab.origamizer import sink

    mesh, folded, real, shallow = _accordion(monkeypatch, cube_folded)
    out, report = sink.sink_folds(folded, mesh)
    assert report["sunk"] >= 1
    s = float(folded.mesh_scale)
    origin, X0, X1 = mesh.vertices * s, folded.folded, out.folded[: len(folded.vertices)]
    planes = 0
    border = sink.tuck_depths(folded, X0, real.axis, origin, border=True)
    for i in range(mesh.n_vertices):
        a = real.axis[i]
        h = max(shallow.depth[i] * s, border[i])
        mine = np.unique(np.concatenate([f for f, k, el in zip(folded.faces, folded.face_kind, folded.face_element)
                                         if k == "vertex-tuck" and el == i]))
        z0, z1 = (X0[mine] - origin[i]) @ a, (X1[mine] - origin[i]) @ a
        if z0.max() <= h * (1 + 1e-9) or np.allclose(X0[mine], X1[mine]):
            continue  # not sunk
        u, p = z0 - h, 0.2 * h
        k = np.floor(u / p)
        wave = np.where(u <= 0, z0, np.where(k % 2 == 0, h - (u - k * p), 0.8 * h + (u - k * p)))
        assert np.allclose(z1, wave, atol=1e-9 * s)
        assert np.allclose(X1[mine] - z1[:, None] * a, X0[mine] - z0[:, None] * a, atol=1e-9 * s)
        planes = max(planes, int(np.ceil(u.max() / p)))
    assert planes >= 2
    check = verify_folded(out, mesh)
    assert check.ok and check.check("isometry").worst <= 1e-6, check.summary()


def test_the_sinks_do_not_turn_on_the_last_bit_of_a_depth(monkeypatch, cube_folded):
    """The sinks' planes pass through the deepest point a tuck shares with its fins (depth h),
    and a point within SIDE_REL of a plane is on it: the cube's accordion sinks (the proxy made
    shallow) come out the same when the border depths change in their last bit (they once
    differed, 782 against 830 faces, with h computed in another order of sums)."""
    from origamifab.origamizer import sink

    mesh, folded, _, _ = _accordion(monkeypatch, cube_folded)
    plain, report = sink.sink_folds(folded, mesh)
    assert report["sunk"] >= 1
    depths = sink.tuck_depths

    for towards in (np.inf, -np.inf):
        def nudged(cp, X, axis, origin, border=False, corners=None, towards=towards):
            out = depths(cp, X, axis, origin, border, corners)
            return np.nextafter(out, towards) if border else out

        monkeypatch.setattr(sink, "tuck_depths", nudged)
        moved, _ = sink.sink_folds(folded, mesh)
        assert moved.faces == plain.faces and list(moved.assignment) == list(plain.assignment)
        assert np.allclose(moved.folded, plain.folded, rtol=0.0, atol=1e-9 * float(np.ptp(plain.folded)))


def test_the_outside_count_of_a_trial_recomputes_only_the_points_it_moved(monkeypatch):
    """_Outside (the sinks' count of tuck points outside a closed mesh) agrees with check_inside,
    and on a second pattern with a few points moved computes winding numbers for those only (each
    position once: coincident tuck points, mirror images, are many)."""
    from origamifab.origamizer import sink
    from origamifab.origamizer.design import design
    from origamifab.pattern.verify_folded import check_inside, mesh_triangles, tuck_vertices

    mesh = load_mesh(EXAMPLES / "cube.obj")
    cp, _ = design(mesh, fold="exact")
    X = np.array(cp.folded, dtype=np.float64)
    tol = 1e-9 * float(np.ptp(X, axis=0).max())
    computed = []
    real = sink.outside_points
    monkeypatch.setattr(sink, "outside_points", lambda p, t, tol: computed.append(len(p)) or real(p, t, tol))
    outside = sink._Outside(mesh_triangles(mesh, float(cp.mesh_scale))[0])
    assert outside.count(cp, X, tol) == check_inside(cp, X, mesh, tol).violations == 0
    moved = np.unique(tuck_vertices(cp))[:5]
    Y = X.copy()
    Y[moved] = 3 * X.max(axis=0)  # far outside the cube
    assert outside.count(cp, Y, tol) == check_inside(cp, Y, mesh, tol).violations >= 5
    points = {row.tobytes() for row in X[tuck_vertices(cp)]}
    assert computed == [len(points), 1]  # each position once; the five moved points are one point now


def test_a_sink_taken_back_leaves_the_pattern_as_if_it_had_not_been_made(monkeypatch, cube_folded):
    """sink_folds takes back a sink that fails its checks (_Sink.undo: the edges it split, the
    faces it cut, the points it moved, the edge numbers it set): on the cube's accordion sinks
    (the proxy made shallow, several planes a tuck), a vertex whose checks are made to fail
    after its sink is made gives the pattern that not making that sink at all gives, bit for
    bit, with one tuck fewer sunk."""
    from origamifab.origamizer import sink

    mesh, folded, _, _ = _accordion(monkeypatch, cube_folded)
    plain, report = sink.sink_folds(folded, mesh)

    def tuck_faces(pattern):
        return np.bincount([el for k, el in zip(pattern.face_kind, pattern.face_element) if k == "vertex-tuck"],
                           minlength=mesh.n_vertices)

    sunk = np.flatnonzero(tuck_faces(plain) > tuck_faces(folded))
    assert report["sunk"] >= 2 and len(sunk) == report["sunk"]
    v = int(sunk[0])
    holds, apply = sink._holds, sink._Sink.apply
    monkeypatch.setattr(sink, "_holds", lambda step, i, *args: i != v and holds(step, i, *args))
    undone, undone_report = sink.sink_folds(folded, mesh)
    monkeypatch.setattr(sink, "_holds", holds)
    monkeypatch.setattr(sink._Sink, "apply", lambda self, i, *args: i != v and apply(self, i, *args))
    skipped, skipped_report = sink.sink_folds(folded, mesh)
    assert undone_report["sunk"] == skipped_report["sunk"] == report["sunk"] - 1
    assert undone.faces == skipped.faces and list(undone.assignment) == list(skipped.assignment)
    for name in ("vertices", "edges", "fold_angle", "folded"):
        assert np.array_equal(getattr(undone, name), getattr(skipped, name)), name
    assert (undone.face_kind, undone.face_element) == (skipped.face_kind, skipped.face_element)

"""Edge splitting (paper Section 7.1) of tilted edge-tucking molecules, and the (arcs) condition
that a vertex molecule dented by split digons stays a simple polygon. Checked geometrically from
the placed corners."""

from __future__ import annotations

import numpy as np
import pytest

from _solver_meshes import as_disk, pyramid_fan
from origamifab.origamizer.conditions import arc_clearance, evaluate
from origamifab.origamizer.molecules import KIND_BOUNDARY, build_molecules
from origamifab.origamizer.solve import SolveOptions, map_lp
from origamifab.origamizer.splitting import split_molecules


def _mapping():
    mm = build_molecules(as_disk(pyramid_fan(6, height=0.6)), "concave")
    return map_lp(mm, SolveOptions())


@pytest.mark.parametrize("k", [2, 3, 5])
def test_tilted_split_keeps_corners_on_the_apex_arcs(k):
    mp = _mapping()
    mm = mp.mm
    inner = np.flatnonzero((mm.mol_kind != KIND_BOUNDARY) & (np.abs(mp.theta) > 0.05))
    assert len(inner) > 0
    m = int(inner[np.argmax(np.abs(mp.theta[inner]))])
    th = mp.theta[m]
    A0, A1 = mp.corners[mm.mol_ci[m, 0]], mp.corners[mm.mol_ci[m, 1]]
    B1 = mp.corners[mm.mol_cj[m, 1]]
    new_mm, theta, w, corners, origin = split_molecules(mm, mp.theta, mp.w, mp.corners, {m: k})
    parts = np.flatnonzero(origin == m)
    assert len(parts) == k and new_mm.n_mol == mm.n_mol + k - 1
    assert np.allclose(theta[parts], th / k)
    assert np.allclose(w[parts], mp.w[m] * np.sin(th / (2 * k)) / np.sin(th / 2))
    # the apex: the common point of the two legs' lines; every new corner is on its circles
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    apex = np.linalg.solve(np.eye(2) - R, A1 - R @ A0)
    for p in parts:
        a0, a1 = corners[new_mm.mol_ci[p]]
        b0, b1 = corners[new_mm.mol_cj[p]]
        assert np.isclose(np.linalg.norm(a0 - apex), np.linalg.norm(A0 - apex))
        assert np.isclose(np.linalg.norm(b1 - apex), np.linalg.norm(B1 - apex))
        # each part is an isosceles trapezoid of the mesh edge's length
        assert np.isclose(np.linalg.norm(b0 - a0), mm.mol_len[m])
        assert np.isclose(np.linalg.norm(b1 - a1), mm.mol_len[m])
        assert np.isclose(np.linalg.norm(a1 - a0), w[p])
    # nothing else moved; the closure (2) and the dented molecules stay simple
    assert np.array_equal(corners[: len(mp.corners)], mp.corners)
    report = evaluate(new_mm, theta, w, corners)
    assert report["2"]["min_slack"] >= -1e-9
    assert report["8"]["min_slack"] >= -1e-9
    assert report["arcs"]["min_slack"] > 0


def test_arcs_condition_catches_a_crossing():
    mp = _mapping()
    mm = mp.mm
    inner = np.flatnonzero((mm.mol_kind != KIND_BOUNDARY) & (np.abs(mp.theta) > 0.05))
    m = int(inner[0])
    new_mm, theta, w, corners, origin = split_molecules(mm, mp.theta, mp.w, mp.corners, {m: 2})
    verts, slack = arc_clearance(new_mm, corners)
    assert len(verts) == 2 and (slack > 0).all()
    # push the split digon's corner at vertex i far across its vertex molecule: its sides cross
    d = int(np.flatnonzero(origin == m)[1])
    ci = new_mm.mol_ci[d, 0]
    v = int(new_mm.mol_i[d])
    fan = new_mm.fan_corner[new_mm.fan_start[v]:new_mm.fan_start[v + 1]]
    centre = corners[fan].mean(axis=0)
    bad = corners.copy()
    bad[ci] = corners[ci] + 3.0 * (centre - corners[ci])
    verts, slack = arc_clearance(new_mm, bad)
    assert slack[list(verts).index(v)] < 0
    assert evaluate(new_mm, theta, w, bad)["arcs"]["violations"] >= 1


@pytest.mark.parametrize("name", ["cube", "bump"])
def test_split_for_the_tuck_angle_condition(name, tmp_path):
    """split_10 splits the edge molecules where (10) fails: fewer places fail it (the cube's two
    none), every required condition still holds, and the crease pattern verifies."""
    from pathlib import Path

    from _layout_checks import check_layout
    from origamifab.mesh.cut import cut
    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.crease import crease
    from origamifab.origamizer.solve import solve
    from origamifab.pattern.fold import write_fold
    from origamifab.pattern.verify import verify_file

    mesh = load_mesh(Path(__file__).resolve().parents[1] / "examples" / f"{name}.obj")
    plain = solve(cut(mesh))
    split = solve(cut(mesh), split_10=True)
    check_layout(split)
    before, after = plain.report["conditions"]["10"], split.report["conditions"]["10"]
    assert before["violations"] > 0 and split.report["counts"]["splits"] > 0
    assert after["violations"] < before["violations"]
    if name == "cube":
        assert after["violations"] == 0 and after["min_slack"] > 0
    assert not [k for k, c in split.report["conditions"].items() if c.get("required") and c["violations"]]
    write_fold(crease(split), tmp_path / "split.fold")
    result = verify_file(tmp_path / "split.fold", mesh)
    assert result.ok, result.summary()

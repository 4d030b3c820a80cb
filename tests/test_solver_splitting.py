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


def test_split_for_the_width_condition(tmp_path):
    """split_11 splits the edge molecules where (11) fails into the fewest pieces that fit the tuck
    proxy: on the torus's layout (77 sides fail it whole) every side holds (11) after, every
    required condition still holds and the crease pattern verifies; one piece fewer, each split
    molecule has a side that fails (11) again, as tuck_conditions evaluates it."""
    from pathlib import Path

    from origamifab.mesh.cut import cut
    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.conditions import tuck_conditions, tuck_sides
    from origamifab.origamizer.design import design
    from origamifab.origamizer.solve import mesh_tuck_proxy
    from origamifab.origamizer.splitting import condition_11_parts
    from origamifab.origamizer.tuck_proxy import tuck_width_slack
    from origamifab.pattern.fold import write_fold
    from origamifab.pattern.verify import verify_file

    mesh = load_mesh(Path(__file__).resolve().parents[1] / "examples" / "torus.obj")
    _, plain = design(mesh)
    cp, split = design(mesh, split_11=True)
    before, after = plain["conditions"]["11"], split["conditions"]["11"]
    assert before["violations"] > 0 and split["molecules"]["splits"] > plain["molecules"]["splits"]
    assert after["violations"] == 0 and after["min_slack"] >= 0
    assert not [k for k, c in split["conditions"].items() if c.get("required") and c["violations"]]
    write_fold(cp, tmp_path / "split.fold")
    result = verify_file(tmp_path / "split.fold", mesh)
    assert result.ok, result.summary()

    # minimality, from the unsplit mapping: k - 1 pieces leave a side of every such molecule failing
    mp = map_lp(build_molecules(cut(mesh), "concave"), SolveOptions())
    proxy = mesh_tuck_proxy(mesh)
    need = condition_11_parts(mp.mm, mp.theta, mp.w, proxy)
    assert need and max(need.values()) >= 3
    for fewer in (False, True):
        parts = {m: k - 1 if fewer else k for m, k in need.items()}
        mm, theta, w, corners, origin = split_molecules(mp.mm, mp.theta, mp.w, mp.corners, parts)
        sides = tuck_sides(mm, theta, w, corners)
        o = np.asarray(mm.disk.vertex_origin)
        slack = tuck_width_slack(sides["w"], proxy.tau_prime(o[sides["v"]], o[sides["other"]]), sides["theta"],
                                 proxy.depth[o[sides["v"]]])
        failing = set(origin[mm.fan_mol[sides["ks"][slack < -1e-9]]].tolist())
        if fewer:
            assert failing >= set(need)
        else:
            assert not failing & set(need)
            assert tuck_conditions(mm, theta, w, corners, proxy)["11"]["violations"] == len(
                [1 for s, m in zip(slack, origin[mm.fan_mol[sides["ks"]]]) if s < -1e-9])


def test_a_split_that_spoils_the_layout_leaves_only_its_own_molecule_whole():
    """fix_condition_11 leaves whole only the edge molecules whose split would make (9o), (9*) or
    the arcs fail: on the cube's layout 11 of the 16 molecules that fail (11) do so split on
    their own; the other 5 are split (their neighbours at the same vertices notwithstanding), and
    the split layout fails none of those conditions."""
    from pathlib import Path

    from origamifab.mesh.cut import cut
    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.solve import mesh_tuck_proxy
    from origamifab.origamizer.splitting import _spoiled_vertices, condition_11_parts, fix_condition_11

    mesh = load_mesh(Path(__file__).resolve().parents[1] / "examples" / "cube.obj")
    mp = map_lp(build_molecules(cut(mesh), "concave"), SolveOptions())
    proxy = mesh_tuck_proxy(mesh)
    base = (mp.mm, mp.theta, mp.w, mp.corners)
    assert len(_spoiled_vertices(*base)) == 0
    need = condition_11_parts(mp.mm, mp.theta, mp.w, proxy)
    memo: dict = {}
    alone = [m for m, k in need.items() if len(_spoiled_vertices(*split_molecules(*base, {m: k}, memo)[:4]))]
    assert len(need) > len(alone) > 0
    split, n = fix_condition_11(mp, proxy, SolveOptions().min_width * mp.mm.mean_edge_length)
    assert n == len(need) - len(alone)
    assert len(_spoiled_vertices(split.mm, split.theta, split.w, split.corners)) == 0
    after = evaluate(split.mm, split.theta, split.w, split.corners)
    assert not [k for k, c in after.items() if c.get("required") and c["violations"]]


def _forget_molecules() -> None:
    """Drop every vertex molecule result conditions keeps (_PerMolecule)."""
    from origamifab.origamizer import conditions

    conditions._SIDE_ANGLES.found.clear()
    conditions._ARC_SLACK.found.clear()


def test_the_kept_molecule_results_are_those_computed_afresh():
    """delaunay_side_angles and arc_clearance keep each vertex molecule's result by its corners
    (conditions._PerMolecule): on the pyramid fan's layout, split in ways that change the mean
    edge length (the tests' thresholds, 1e-9 x it), and with a digon corner moved so that a
    molecule's sides cross, every result (kept or not) is the one computed with nothing kept."""
    from origamifab.origamizer import conditions

    mp = _mapping()
    mm = mp.mm
    inner = np.flatnonzero((mm.mol_kind != KIND_BOUNDARY) & (np.abs(mp.theta) > 0.05))
    layouts = [(mm, mp.corners)]
    for parts in ({int(inner[0]): 2}, {int(inner[0]): 3, int(inner[1]): 2}, {int(m): 4 for m in inner}):
        new_mm, _, _, corners, origin = split_molecules(mm, mp.theta, mp.w, mp.corners, parts)
        layouts.append((new_mm, corners))
        d = int(np.flatnonzero(origin == int(inner[0]))[1])
        ci, v = new_mm.mol_ci[d, 0], int(new_mm.mol_i[d])
        centre = corners[new_mm.fan_corner[new_mm.fan_start[v]:new_mm.fan_start[v + 1]]].mean(axis=0)
        bad = corners.copy()
        bad[ci] = corners[ci] + 3.0 * (centre - corners[ci])  # across its vertex molecule: sides cross
        layouts.append((new_mm, bad))
    assert len({float(m.mean_edge_length) for m, _ in layouts}) >= 3

    def fresh(f, *args):
        _forget_molecules()
        return f(*args)

    for f in (conditions.delaunay_side_angles, conditions.arc_clearance):
        cold = [fresh(f, m, c) for m, c in layouts]
        for _ in range(2):  # kept from the calls before (the first round: in the order given)
            for (m, c), expected in zip(layouts, cold):
                for got, want in zip(f(m, c), expected):
                    assert np.array_equal(got, want, equal_nan=True)
    apex = conditions.delaunay_side_angles(*layouts[-1], with_apex=True)[3]
    assert np.array_equal(apex, fresh(conditions.delaunay_side_angles, *layouts[-1], True)[3])
    assert (conditions.arc_clearance(*layouts[-1])[1] < 0).any()  # the crossing is seen


def test_a_kept_molecule_result_holds_only_for_the_threshold_it_was_tested_at():
    """A vertex molecule that a split leaves as it was, with a side as long as 1e-9 x a mean edge
    length between the unsplit layout's and the split one's: its sides' angles and arcs are
    tested against each layout's own threshold, kept result or not."""
    from origamifab.origamizer import conditions

    mp = _mapping()
    mm = mp.mm
    inner = np.flatnonzero((mm.mol_kind != KIND_BOUNDARY) & (np.abs(mp.theta) > 0.05))
    m = int(inner[0])
    split_mm, _, _, split_corners, _ = split_molecules(mm, mp.theta, mp.w, mp.corners, {m: 4})
    t0, t1 = 1e-9 * mm.mean_edge_length, 1e-9 * split_mm.mean_edge_length
    assert t0 != t1
    v = next(v for v in range(mm.n_vert) if v not in (mm.mol_i[m], mm.mol_j[m]))
    a, b = mm.fan_corner[mm.fan_start[v]], mm.fan_corner[mm.fan_start[v] + 1]
    layouts = []
    for layout_mm, corners in ((mm, mp.corners), (split_mm, split_corners)):
        moved = corners.copy()
        moved[b] = moved[a] + np.sqrt(t0 * t1) * np.array([1.0, 0.0])  # between the two thresholds
        layouts.append((layout_mm, moved))
    for f in (conditions.delaunay_side_angles, conditions.arc_clearance):
        expected = []
        for layout in layouts:
            _forget_molecules()
            expected.append(f(*layout))
        _forget_molecules()
        for layout, want in zip(layouts, expected):  # the second finds the first's results kept
            for got, exp in zip(f(*layout), want):
                assert np.array_equal(got, exp, equal_nan=True)
    phi = [conditions.delaunay_side_angles(*layout)[0][layout[0].fan_start[v]] for layout in layouts]
    assert np.isnan(phi[0]) != np.isnan(phi[1])  # the side is degenerate at one threshold only


def _cylinder12(tmp_path):
    """trimesh's 12-sided cylinder of height 1 as a user brings it (an .obj file: the vertex order
    decides the cut), and its tuck proxy."""
    import trimesh

    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.solve import mesh_tuck_proxy

    path = tmp_path / "cylinder12.obj"
    trimesh.creation.cylinder(radius=1.0, height=1.0, sections=12).export(path)
    mesh = load_mesh(path)
    return mesh, mesh_tuck_proxy(mesh)


def test_the_widths_solved_again_where_splitting_alone_leaves_11_far_short(tmp_path, monkeypatch):
    """On the 12-sided cylinder's layout the molecules whose split keeps the layout valid leave
    (11) short by more than WIDEN_SLACK edge lengths (each split of the others spoils (9o) at its
    boundary vertex or (9*) at its unsplit neighbours); with all of them split and the widths
    solved again, (11) holds at every side, every required condition holds, and the sheet is
    smaller."""
    from origamifab.mesh.cut import cut
    from origamifab.origamizer import splitting
    from origamifab.origamizer.conditions import failing, tuck_conditions
    from origamifab.origamizer.splitting import WIDEN_SLACK, fix_condition_9, fix_condition_11

    mesh, proxy = _cylinder12(tmp_path)
    mp = map_lp(build_molecules(cut(mesh), "concave"), SolveOptions())
    delta = SolveOptions().min_width * mp.mm.mean_edge_length
    mp = fix_condition_9(mp)[0]
    assert not failing(evaluate(mp.mm, mp.theta, mp.w, mp.corners))

    def split(layout):
        return tuck_conditions(layout.mm, layout.theta, layout.w, layout.corners, proxy)["11"]

    with monkeypatch.context() as patch:
        patch.setattr(splitting, "WIDEN_SLACK", np.inf)
        kept, _ = fix_condition_11(mp, proxy, delta)
    assert split(kept)["min_slack"] < -WIDEN_SLACK
    widened, n = fix_condition_11(mp, proxy, delta)
    assert n > 0 and split(widened)["violations"] == 0
    assert not failing(evaluate(widened.mm, widened.theta, widened.w, widened.corners))
    assert widened.side < kept.side


def test_the_width_bounds_are_where_11_holds_with_no_slack(tmp_path):
    """width_bounds_11: at its bound every edge molecule meets (11) exactly at one end and with
    room at the other; a bound is left out (inf) only where it is below the margin of (7)."""
    from origamifab.mesh.cut import cut
    from origamifab.origamizer.splitting import _width_slack_11, width_bounds_11
    from origamifab.origamizer.translation import width_lower_bounds

    mesh, proxy = _cylinder12(tmp_path)
    mp = map_lp(build_molecules(cut(mesh), "concave"), SolveOptions())
    mm, delta = mp.mm, SolveOptions().min_width * mp.mm.mean_edge_length
    bounds = width_bounds_11(mm, mp.theta, proxy, delta)
    edge = np.flatnonzero(mm.mol_kind != KIND_BOUNDARY)
    assert np.isinf(bounds[mm.mol_kind == KIND_BOUNDARY]).all()
    bounded = edge[np.isfinite(bounds[edge])]
    assert len(bounded) > len(edge) // 2
    assert np.allclose(_width_slack_11(mm, mp.theta, bounds, proxy, bounded), 0.0, atol=1e-12)
    assert (_width_slack_11(mm, mp.theta, bounds + 1e-9, proxy, bounded) < 0).all()
    free = edge[np.isinf(bounds[edge])]
    lower = width_lower_bounds(mm, mp.theta, delta)
    assert (_width_slack_11(mm, mp.theta, lower, proxy, free) < 0).all()

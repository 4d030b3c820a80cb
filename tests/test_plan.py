"""Score planning: sides, coverage, dashes, placement, ordering, other tools' FOLD files."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from origamifab.errors import UserError
from origamifab.fab.dashes import dash_chain
from origamifab.fab.machine import get_machine
from origamifab.fab.merge import merge_edges
from origamifab.fab.order import order_strokes, travel_length
from origamifab.fab.plan import plan
from origamifab.pattern.fold import from_fold_dict

from _fabcheck import covered, expected_segments, on_creases, solid, strokes_to_segments
from _patterns import miura, square_twist, waterbomb

PATTERNS = {"twist": square_twist, "miura": miura, "waterbomb": waterbomb}


def _pass(job, side, op):
    for s in job.sides:
        if s.name == side:
            for p in s.passes:
                if p.operation == op:
                    return p
    return None


@pytest.mark.parametrize("name", sorted(PATTERNS))
@pytest.mark.parametrize("machine_name", ["grbl-laser", "silhouette-cameo", "hpgl-cutter"])
def test_two_sided_every_crease_scored_from_the_side_its_score_prepares(name, machine_name):
    cp = from_fold_dict(PATTERNS[name]())
    m = solid(get_machine(machine_name))
    job = plan(cp, m, sides="two", scale="fit")
    assert [s.name for s in job.sides] == ["front", "back"]
    assert "FLIP" in job.sides[1].instruction
    # both built-in score blocks prepare "mountain": M from the front, V from the back
    for kind, side, op in (("M", "front", "score-mountain"), ("V", "back", "score-valley")):
        exp = expected_segments(cp, job, m, cp.edges_with(kind), side)
        p = _pass(job, side, op)
        drawn = strokes_to_segments(p.strokes)
        assert covered(exp, drawn, m.resolution) < 1e-6
        assert on_creases(drawn, exp) < 1e-6
        other = "back" if side == "front" else "front"
        assert _pass(job, other, op) is None
    # the outline (the boundary edges) is cut last on the last side; with hole-flip registration a
    # rectangular one on the front instead (the front cuts the piece out, and the back is scored
    # with the piece turned over in its hole)
    cut_on = [s.name for s in job.sides if s.passes[-1].operation == "cut" and covered(
        expected_segments(cp, job, m, cp.edges_with("B"), s.name), strokes_to_segments(s.passes[-1].strokes),
        m.resolution) < 1e-6]
    assert cut_on == ["back"] or (cut_on == ["front"] and m.registration.method == "hole-flip"), cut_on


@pytest.mark.parametrize("name", sorted(PATTERNS))
def test_one_sided_all_from_the_front_told_apart_by_dashes(name):
    cp = from_fold_dict(PATTERNS[name]())
    m = get_machine("grbl-laser")
    job = plan(cp, m, sides="one", scale="fit")
    assert [s.name for s in job.sides] == ["front"]
    ops = [p.operation for p in job.sides[0].passes]
    assert ops[-1] == "cut" and ops.index("score-mountain") < ops.index("cut")
    valley = _pass(job, "front", "score-valley")
    op = m.operations["score-valley"]
    lengths = [np.linalg.norm(np.diff(s, axis=0), axis=1).sum() for s in valley.strokes]
    assert max(lengths) <= 2 * op.dash_on + op.dash_off + 1e-6  # dashed, never a long line
    mountain = _pass(job, "front", "score-mountain")
    exp = expected_segments(cp, job, m, cp.edges_with("M"), "front")
    assert on_creases(strokes_to_segments(mountain.strokes), exp) < 1e-6


def test_dashes_stop_short_of_crease_intersections_and_stay_on_their_crease():
    cp = from_fold_dict(miura())
    m = get_machine("silhouette-cameo")
    job = plan(cp, m, sides="one")  # mm pattern at scale 1
    op = m.operations["score-valley"]
    p = _pass(job, "front", "score-valley")
    exp = expected_segments(cp, job, m, cp.edges_with("V"), "front")
    drawn = strokes_to_segments(p.strokes)
    assert on_creases(drawn, exp) < 1e-6
    # intersection vertices on the machine bed
    deg = np.bincount(cp.edges.ravel(), minlength=len(cp.vertices))
    xs = expected_segments(cp, job, m, np.arange(len(cp.edges)), "front").reshape(-1, 2)
    inter = np.unique(np.round(xs[np.repeat(deg[cp.edges.ravel()] >= 3, 1)], 6), axis=0)
    pts = np.concatenate(p.strokes)
    gap = np.linalg.norm(pts[:, None] - inter[None], axis=-1).min(axis=1)
    assert gap.min() >= op.stop_short - 1e-6
    # and each valley crease still has most of its length scored
    for e in cp.edges_with("V"):
        seg = expected_segments(cp, job, m, [e], "front")
        L = float(np.linalg.norm(seg[0, 1] - seg[0, 0]))
        on = [s for s in p.strokes if on_creases(strokes_to_segments([s]), seg) < 1e-6]
        done = sum(np.linalg.norm(np.diff(s, axis=0), axis=1).sum() for s in on)
        assert done >= 0.5 * (L - 2 * op.stop_short)


def test_back_side_is_the_mirror_of_the_front_about_the_flip_axis():
    cp = from_fold_dict(waterbomb())
    for axis in ("x", "y"):
        m = dataclasses.replace(solid(get_machine("grbl-laser")), flip_axis=axis)
        job = plan(cp, m, sides="two")
        back = _pass(job, "back", "score-valley")
        front_geom = expected_segments(cp, job, m, cp.edges_with("V"), "front")
        x0, y0 = job.sheet_origin
        w, h = job.sheet_size
        mirrored = front_geom.copy()
        k = 0 if axis == "y" else 1
        mirrored[..., k] = 2 * (job.sheet_origin[k]) + (w, h)[k] - mirrored[..., k]
        drawn = strokes_to_segments(back.strokes)
        assert covered(mirrored, drawn, 1e-6) < 1e-6 and on_creases(drawn, mirrored) < 1e-6


def test_hole_flip_cuts_the_piece_out_on_the_front_and_the_outline_last_on_the_back():
    cp = from_fold_dict(miura())  # zigzag outline: not a rectangle
    m = solid(get_machine("grbl-laser"))
    job = plan(cp, m, sides="two")
    front_cut = _pass(job, "front", "cut")
    assert job.sides[0].passes[-1] is front_cut and len(front_cut.strokes) == 1
    x, y = job.sheet_origin
    w, h = job.sheet_size
    box = front_cut.strokes[0]
    assert np.allclose(box.min(axis=0), (x, y)) and np.allclose(box.max(axis=0), (x + w, y + h))
    back_cut = job.sides[1].passes[-1]
    assert back_cut.operation == "cut"
    exp = expected_segments(cp, job, m, cp.edges_with("B"), "back")
    assert covered(exp, strokes_to_segments(back_cut.strokes), 1e-6) < 1e-6


def test_too_big_gives_both_sizes_and_fit_scales_down():
    cp = from_fold_dict(miura(30, 22))
    m = get_machine("silhouette-cameo")
    with pytest.raises(UserError) as exc:
        plan(cp, m, scale=1.0)
    msg = str(exc.value)
    assert "605.0 x 330.0" in msg and "244.8 x 244.8" in msg and "--scale" in msg
    job = plan(cp, m, scale="fit")
    assert job.sheet_size[0] <= 244.8 + 1e-6
    for side in job.sides:
        for p in side.passes:
            pts = np.concatenate(p.strokes)
            assert pts.min() >= m.bed.margin - 1e-9
            assert (pts.max(axis=0) <= np.array([m.bed.width, m.bed.height]) - m.bed.margin + 1e-9).all()


def test_unitless_fold_without_faces_is_fitted_and_placed():
    cp = from_fold_dict(square_twist())
    assert cp.faces == []
    m = get_machine("hpgl-cutter")
    job = plan(cp, m)
    assert job.meta["scale"] > 100 and any("no length unit" in n for n in job.meta["notes"])
    job2 = plan(cp, m, scale=100.0, place="center")
    assert job2.sheet_size == pytest.approx((100.0, 100.0))
    assert job2.sheet_origin == pytest.approx(((600 - 100) / 2, (1000 - 100) / 2))
    job3 = plan(cp, m, scale=100.0, place=(50.0, 60.0))
    assert job3.sheet_origin == pytest.approx((50.0, 60.0))
    with pytest.raises(UserError, match="--place"):
        plan(cp, m, scale=100.0, place=(590.0, 60.0))


def test_two_sided_refused_when_registration_is_not_good_enough():
    cp = from_fold_dict(waterbomb())
    with pytest.raises(UserError, match="within 1 mm"):
        plan(cp, get_machine("grbl-laser"), sides="two", tolerance=0.2)
    assert len(plan(cp, get_machine("silhouette-cameo"), sides="two", tolerance=0.5).sides) == 2


def test_marks_are_outside_the_sheet_on_both_sides():
    cp = from_fold_dict(waterbomb())
    job = plan(cp, get_machine("silhouette-cameo"), sides="two")
    x, y = job.sheet_origin
    w, h = job.sheet_size
    for side in job.sides:
        assert len(side.marks) == 3
        for mk in side.marks:
            inside = (mk[:, 0] > x + 1e-9) & (mk[:, 0] < x + w - 1e-9) & (mk[:, 1] > y + 1e-9) & (mk[:, 1] < y + h - 1e-9)
            assert not inside.any()


def test_merge_joins_collinear_creases_into_long_strokes():
    cp = from_fold_dict(miura(8, 6))
    horiz = [e for e in cp.edges_with("M", "V") if abs(np.diff(cp.vertices[cp.edges[e]][:, 1])) < 1e-9]
    chains = merge_edges(cp.vertices, cp.edges[horiz])
    # straight horizontal lines j = 1..5, each all the way across through collinear vertices
    assert len(chains) == 5 and all(len(c) == 9 for c in chains)
    used = sorted(tuple(sorted((a, b))) for c in chains for a, b in zip(c, c[1:]))
    assert used == sorted(tuple(sorted(e)) for e in cp.edges[horiz].tolist())


@settings(max_examples=40, deadline=None)
@given(length=st.floats(0.2, 80), on=st.floats(0.5, 8), off=st.floats(0.3, 4), stop=st.floats(0, 3))
def test_dash_chain_properties(length, on, off, stop):
    pts = np.array([[0.0, 0.0], [length, 0.0]])
    strokes = dash_chain(pts, np.array([True, True]), on, off, stop)
    assert strokes
    starts = [s[0, 0] for s in strokes]
    ends = [s[-1, 0] for s in strokes]
    d = min(stop, length / 4)
    assert min(starts) == pytest.approx(d) and max(ends) == pytest.approx(length - d)
    assert all(b > a for a, b in zip(starts, ends))
    assert all(s2 >= e1 + off * 0.999 for e1, s2 in zip(ends, starts[1:]))  # gaps at least `off`
    done = sum(e - s for s, e in zip(starts, ends))
    assert done >= min(on, length - 2 * d) - 1e-9


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 300))
def test_order_is_a_permutation_and_never_worse_than_greedy(seed, n):
    rng = np.random.default_rng(seed)
    p = rng.uniform(0, 200, (n, 2))
    strokes = [np.array([a, a + rng.normal(0, 5, 2)]) for a in p]
    start = np.zeros(2)
    greedy = order_strokes(strokes, start, improve=False)
    best = order_strokes(strokes, start, effort=20_000)
    assert sorted(best.order) == list(range(n))
    assert travel_length(best.apply(strokes), start) <= travel_length(greedy.apply(strokes), start) + 1e-6


def test_order_is_the_same_however_busy_the_machine():
    """The budget counts work, not seconds (fab/order.py reads no clock): a search cut short by
    it gives the same order every time, and a larger budget a shorter travel."""
    import inspect

    import origamifab.fab.order as order

    assert "time" not in inspect.getsource(order)
    rng = np.random.default_rng(7)
    strokes = [np.array([a, a + rng.normal(0, 5, 2)]) for a in rng.uniform(0, 200, (400, 2))]
    first = order_strokes(strokes, np.zeros(2), effort=5_000)
    assert order_strokes(strokes, np.zeros(2), effort=5_000) == first
    more = order_strokes(strokes, np.zeros(2), effort=500_000)
    assert travel_length(more.apply(strokes)) < travel_length(first.apply(strokes))


def test_fold_without_assignments_takes_the_outline_from_its_faces():
    data = miura(4, 3)
    del data["edges_assignment"]  # every edge "U": perforated, the outline guessed from faces
    cp = from_fold_dict(data)
    m = solid(get_machine("hpgl-cutter"))
    job = plan(cp, m, sides="one")
    ops = [p.operation for p in job.sides[0].passes]
    assert ops == ["perforate", "cut"]
    assert any("faces' boundary" in n for n in job.meta["notes"])
    boundary = from_fold_dict(miura(4, 3)).edges_with("B")
    exp = expected_segments(cp, job, m, boundary, "front")
    drawn = strokes_to_segments(job.sides[0].passes[-1].strokes)
    assert covered(exp, drawn, 1e-6) < 1e-6 and on_creases(drawn, exp) < 1e-6
    del data["faces_vertices"]
    job = plan(from_fold_dict(data), m, sides="one")
    assert [p.operation for p in job.sides[0].passes] == ["perforate"]
    assert any("not cut out" in n for n in job.meta["notes"])


def test_draw_is_a_one_sided_pen_plot_keeping_each_kinds_dashes():
    cp = from_fold_dict(waterbomb())
    m = get_machine("hp7475a")
    job = plan(cp, m, sides="two", draw=True)
    assert len(job.sides) == 1
    passes = job.sides[0].passes
    assert {p.operation for p in passes} == {"draw"} and len(passes) == 3
    assert all(p.settings.tool == m.operations["draw"].tool for p in passes)
    solid_len = max(np.linalg.norm(np.diff(s, axis=0), axis=1).sum() for s in passes[0].strokes)
    dashed_len = max(np.linalg.norm(np.diff(s, axis=0), axis=1).sum() for s in passes[1].strokes)
    assert dashed_len <= 2 * m.operations["score-valley"].dash_on + m.operations["score-valley"].dash_off
    assert solid_len > dashed_len


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(3, 60),
       machine_name=st.sampled_from(["grbl-laser", "hpgl-cutter", "silhouette-cameo", "graphtec-ce"]),
       sides=st.sampled_from(["one", "two"]))
def test_random_patterns_every_crease_on_its_side_and_nothing_off_the_sheet(seed, n, machine_name, sides):
    from _patterns import random_delaunay

    cp = from_fold_dict(random_delaunay(n=n, size=150.0, seed=seed))
    m = solid(get_machine(machine_name))
    job = plan(cp, m, sides=sides, effort=10_000)
    x, y = job.sheet_origin
    w, h = job.sheet_size
    for side in job.sides:
        for p in side.passes:
            pts = np.concatenate(p.strokes)
            assert (pts >= (x - 1e-9, y - 1e-9)).all() and (pts <= (x + w + 1e-9, y + h + 1e-9)).all()
    for kind, op in (("M", "score-mountain"), ("V", "score-valley")):
        if len(cp.edges_with(kind)) == 0:
            continue
        side = "back" if (kind == "V" and len(job.sides) == 2) else "front"
        exp = expected_segments(cp, job, m, cp.edges_with(kind), side)
        drawn = strokes_to_segments(_pass(job, side, op).strokes)
        assert covered(exp, drawn, 1e-6) < 1e-6 and on_creases(drawn, exp) < 1e-6

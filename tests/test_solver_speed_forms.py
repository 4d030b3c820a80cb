"""The faster forms of the solver (issue 3, timing targets) give the same answers: the widths-only
translation LP has the full LP's optimum and exact trapezoids, the rotation LP meets every
inequality it encodes, and the cut search is deterministic (a trial count, no wall clock) and
ranked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from _solver_meshes import as_disk, height_grid, pyramid_fan
from origamifab.errors import DesignError
from origamifab.mesh.cut import cut
from origamifab.mesh.cut_search import search_cuts
from origamifab.mesh.load import load_mesh
from origamifab.origamizer.design import default_trials, design, split_trials
from origamifab.origamizer.molecules import KIND_BOUNDARY, build_molecules
from origamifab.origamizer.rotation import outline_pair_rows, solve_theta
from origamifab.origamizer.solve import MIN_EFFICIENCY, rotation_margin
from origamifab.origamizer.translation import (molecule_system, place_rotations, solve_translation,
                                               width_lower_bounds)

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

DISKS = {
    "wave": lambda: as_disk(height_grid(6, 6, lambda x, y: 0.4 * np.sin(x) * np.cos(0.7 * y))),
    "bowl-quads": lambda: as_disk(height_grid(5, 5, lambda x, y: 0.1 * ((x - 2.5) ** 2 + (y - 2.5) ** 2), quads=True)),
    "bowl4-quads": lambda: as_disk(height_grid(4, 4, lambda x, y: 0.05 * ((x - 2) ** 2 + (y - 2) ** 2), quads=True)),
    "saddle-quads": lambda: as_disk(height_grid(4, 4, lambda x, y: 0.1 * (x - 2) * (y - 2), quads=True)),
    "fan7": lambda: as_disk(pyramid_fan(7, height=0.5)),
    "cube-cut": lambda: cut(load_mesh(EXAMPLES / "cube.obj")),
    "bunny-cut": lambda: cut(load_mesh(EXAMPLES / "bunny.obj"), force=True, sharp_count=8),
}


@pytest.mark.parametrize("name", sorted(DISKS))
def test_widths_only_translation_lp_has_the_full_optimum(name):
    mm = build_molecules(DISKS[name]())
    ts = solve_theta(mm)
    pl = place_rotations(mm, ts.theta)
    delta = 0.05 * mm.mean_edge_length
    reduced = solve_translation(mm, ts.theta, pl, delta)
    # the full LP in (t, w) is still used when extra rows over the translations are given
    full = solve_translation(mm, ts.theta, pl, delta, extra_ub=(sp.csr_matrix((0, 2 * mm.n_poly)), np.zeros(0)))
    # the same feasible set, as solve uses it: a sheet under MIN_EFFICIENCY is no translation (the
    # 4 x 4 bowl's widths-only LP finds a ray towards infinity, side 1e7, where the full LP is
    # infeasible: solve remaps it, 0.80)
    def usable(sol) -> bool:
        return sol.status == 0 and mm.surface_area / sol.side ** 2 >= MIN_EFFICIENCY

    assert usable(reduced) == usable(full)
    if not usable(full):  # the bowls' quads kept whole (solve remaps or triangulates them)
        assert name in ("bowl-quads", "bowl4-quads")
        return
    # the objective's main term, the square's side, may tie among optima only up to the
    # small width term: equal to well within it
    assert reduced.side == pytest.approx(full.side, rel=2e-3, abs=1e-9)
    # exact trapezoids: the molecule equations hold to rounding, the width bounds hold
    A, b = molecule_system(mm, pl)
    x = np.concatenate([reduced.t.reshape(-1), reduced.w])
    assert np.abs(A @ x - b).max() <= 1e-9 * max(1.0, mm.mean_edge_length)
    assert (reduced.w >= width_lower_bounds(mm, ts.theta, delta) - 1e-7).all()
    # every outline corner lies in the square of the reported side
    digon = np.array([k == "digon" for k in mm.poly_kind])
    pts = reduced.corners[digon[mm.corner_poly]]
    assert np.ptp(pts, axis=0).max() <= reduced.side * (1 + 1e-7) + 1e-9


@pytest.mark.parametrize("name", sorted(DISKS))
def test_rotation_lp_meets_its_inequalities(name):
    mm = build_molecules(DISKS[name]())
    try:
        ts = solve_theta(mm)
    except DesignError:
        pytest.skip("no rotation for this disk")
    theta = ts.theta
    inner = mm.mol_kind != KIND_BOUNDARY
    big = mm.fan_alpha + mm.exterior_rows @ theta
    assert np.abs(mm.theta_rows @ theta - mm.gauss_area).max() < 1e-9  # (1)
    assert (theta[~inner] >= np.pi - 1e-9).all()  # (4)
    assert (np.abs(theta[inner]) <= np.pi - ts.margin + 1e-9).all()  # (6)
    assert (big >= -1e-9).all() and (big <= np.pi - ts.margin + 1e-9).all()  # (8)
    R, r = outline_pair_rows(mm)
    assert (R @ theta <= r + 1e-9).all()


def test_rotation_lp_holds_molecules_flat():
    mm = build_molecules(DISKS["wave"]())
    free = solve_theta(mm)
    inner = np.flatnonzero(mm.mol_kind != KIND_BOUNDARY)
    flat = inner[np.argsort(-np.abs(free.theta[inner]))[:3]]
    held = solve_theta(mm, flat=flat)
    assert np.abs(held.theta[flat]).max() < 1e-9
    assert np.abs(mm.theta_rows @ held.theta - mm.gauss_area).max() < 1e-9


def test_search_tries_the_highest_rank_first_and_keeps_ties_in_order():
    mesh = load_mesh(EXAMPLES / "bunny.obj")
    ranks = []

    def rank(disk):
        value = -abs(len(disk.cut_edges) - 24)  # closest to 24 cut edges first
        ranks.append(value)
        return value

    result = search_cuts(mesh, lambda d: (_ for _ in ()).throw(DesignError("no layout")), max_trials=4, rank=rank)
    tried = [-abs(t.n_cut_edges - 24) for t in result.trials]
    assert tried == sorted(tried, reverse=True)
    assert tried[0] == max(ranks)


def test_default_trials_and_their_split():
    assert default_trials(load_mesh(EXAMPLES / "bunny.obj")) == 2
    assert default_trials(load_mesh(EXAMPLES / "cube.obj")) == 36
    assert default_trials(height_grid(22, 22)) == 1
    assert split_trials(1) == (1, 0) and split_trials(3) == (3, 0)
    for n in range(1, 30):
        screen, holds = split_trials(n)
        assert screen + holds == n and screen >= min(n, 2) and holds >= 0


def test_rotation_margin_ranks_the_uncut_bunny_last():
    mesh = load_mesh(EXAMPLES / "bunny.obj")
    uncut = rotation_margin(cut(mesh))
    assert uncut < rotation_margin(cut(mesh, force=True, sharp_count=8))


def test_design_is_deterministic():
    """Same mesh, same pattern: no wall-clock budget decides anything."""
    first_cp, first = design(EXAMPLES / "octahedron.obj", max_trials=5)
    again_cp, again = design(EXAMPLES / "octahedron.obj", max_trials=5)
    assert first["cut_edges"] == again["cut_edges"] and first["root_face"] == again["root_face"]
    assert first["efficiency"] == again["efficiency"]
    assert [(t["cut_edges"], t["efficiency"]) for t in first["cuts_tried"]] == \
           [(t["cut_edges"], t["efficiency"]) for t in again["cuts_tried"]]
    assert np.array_equal(first_cp.vertices, again_cp.vertices)


def test_outline_check_catches_a_wrong_outline():
    from origamifab.origamizer.crease import _check_b_cycle

    V = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    faces = [[0, 1, 2], [0, 2, 3]]
    edges = [(0, 1), (1, 2), (0, 2), (2, 3), (0, 3)]
    _check_b_cycle(V, edges, ["outline", "outline", "valley", "outline", "outline"], faces)
    for kinds in (["outline"] * 5, ["outline", "valley", "valley", "outline", "outline"]):
        with pytest.raises(DesignError, match="outline"):
            _check_b_cycle(V, edges, kinds, faces)

"""One group of the exact folded form's points solved (folded_form.fold_exact's first attempts,
held rounds and polish): the distance equations of the classes, the groups they fall into (held
fins cut the pattern into one group per vertex tuck), and a group's solve by Levenberg-Marquardt,
first its lengths alone from crease's approximate form, then with its tuck points held behind the
surface (half-spaces), level by level.

Place in the pipeline: folded_form sets the problem up and runs the groups in turn (and
tuck_fallbacks what it tries where one fails); this module solves one group, and a list of them
WORKERS at a time (the solver releases the GIL); lm_solver has the solvers.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..pattern.verify_folded import REL_TOL
from .lm_solver import HalfSpaces, levenberg_marquardt
from .tuck_bounds import MARGIN_REL, ScaledSurface, sector_half_spaces

START_TOL = 1e-2  # the first solve (lengths alone) only needs to get this close
ISOMETRY_TOL = REL_TOL  # largest relative length error accepted (issue 4: every side and diagonal within 1e-6)
SECTOR_ROUNDS = 4  # re-choices of the faces over the tuck points at saddle vertices
WORKERS = min(4, os.cpu_count() or 1)  # threads for the groups' first attempts (the solver releases the GIL)


@dataclass(frozen=True)
class Equations:
    """The distance equations the folded form solves: one per pair of classes (rows of `pairs`)
    with its target length, and where each class's equations are (`by_class`: the rows of the
    equations at every class, class by class; class c's from start[c] to start[c + 1]), so
    touching() finds a group's equations without a pass over all of them (0.2 ms a call, the
    bunny's fold making 1.2k calls)."""

    pairs: np.ndarray  # (p, 2) classes
    target: np.ndarray  # (p,) lengths on the sheet
    by_class: np.ndarray  # (2p,) rows
    start: np.ndarray  # (classes + 1,)

    @staticmethod
    def of(pairs: np.ndarray, target: np.ndarray) -> "Equations":
        ends = pairs.ravel()
        order = np.argsort(ends, kind="stable")
        start = np.searchsorted(ends[order], np.arange(int(ends.max(initial=-1)) + 2))
        return Equations(pairs, target, order // 2, start)

    def touching(self, classes: np.ndarray) -> np.ndarray:
        """The rows, in order, of the equations that involve any of `classes`."""
        classes = np.asarray(classes, dtype=np.int64)
        classes = classes[classes < len(self.start) - 1]
        first, count = self.start[classes], self.start[classes + 1] - self.start[classes]
        at = np.repeat(first - np.cumsum(count) + count, count) + np.arange(int(count.sum()))
        return np.unique(self.by_class[at])


def components(free: np.ndarray, pairs: np.ndarray, fixed: np.ndarray) -> list[np.ndarray]:
    """The free classes split into the groups that share an equation (held fins cut the pattern
    into one group per vertex tuck), so each is solved on its own."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    n = len(fixed)
    both = ~fixed[pairs[:, 0]] & ~fixed[pairs[:, 1]]
    graph = sp.csr_matrix((np.ones(int(both.sum())), (pairs[both, 0], pairs[both, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    order = np.argsort(label[free], kind="stable")
    groups = np.split(free[order], np.flatnonzero(np.diff(label[free][order])) + 1)
    return [g for g in groups if len(g)]


def held_levels(behind: HalfSpaces, cone: HalfSpaces, ends: HalfSpaces) -> list[HalfSpaces]:
    """The half-spaces a group is held by at each level: behind alone (0), with the saddles'
    cones (1), with the fins' ends too (2)."""
    with_cone = behind.extended(cone)
    return [behind, with_cone, with_cone.extended(ends)]


def folds_exactly(worst: float, front: float, margin: float = MARGIN_REL) -> bool:
    """Whether a group solved by solve_part folds exactly: every length within ISOMETRY_TOL and
    every held point at least half its margin behind its plane."""
    return worst <= ISOMETRY_TOL and front <= -0.5 * margin


def lengths_alone(Y: np.ndarray, part: np.ndarray, eqs: Equations, max_iter: int,
                  cancel: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """The first solve of a group (solve_part): its lengths alone, to START_TOL; (positions,
    largest relative length error). It starts from crease's approximate form (lengths off by up to
    100%), far from a solution, where Marquardt's scaling from the first step takes a third of
    the steps (the bunny's 497 such solves that fold: 28k -> 10k steps)."""
    rows = eqs.touching(part)
    Y, r = levenberg_marquardt(Y, part, eqs.pairs[rows], eqs.target[rows], START_TOL, max_iter, far=True,
                               cancel=cancel)
    return Y, float(np.abs(r).max()) if len(r) else 0.0


def solve_part(Y: np.ndarray, part: np.ndarray, eqs: Equations, behind: HalfSpaces,
               saddle: np.ndarray, surface: ScaledSurface, tol: float,
               max_iter: int, margin: float = MARGIN_REL,
               cancel: np.ndarray | None = None) -> tuple[np.ndarray, float, float]:
    """Solve one group of free classes: first its lengths alone (from the current positions), then
    with its tuck points held behind the surface (started together, the half-spaces stall the
    solver far from any exact form; where the lengths alone stall above START_TOL, the group
    fails there); tuck points at saddle vertices are held behind the faces
    over them, chosen again after each solve until the choice stays the same. `behind` holds
    them MARGIN_REL (x the mean edge) behind the face planes, here `margin` instead. Returns
    (positions, largest relative length error, how far the point nearest the surface is in
    front of its plane, in mean edges: at most -margin / 2 is behind). cancel: as
    levenberg_marquardt's."""
    inside = np.zeros(len(Y), dtype=bool)
    inside[part] = True
    rows = eqs.touching(part)
    mine = behind.of_points(np.unique(part))
    local = HalfSpaces(mine.point, mine.normal, mine.offset + (MARGIN_REL - margin) * behind.scale, behind.scale)
    my_saddle = saddle[inside[saddle[:, 0]]] if len(saddle) else saddle
    Y, worst = lengths_alone(Y, part, eqs, max_iter, cancel)
    if worst > START_TOL:
        # the lengths alone stall: the half-spaces then never fold the group (none of the 21
        # such solves of the bunny did), and solving on costs it ~5 s
        return Y, worst, np.inf
    chosen = None
    for _ in range(SECTOR_ROUNDS):
        sector = sector_half_spaces(Y, my_saddle, surface, margin)
        key = (sector.point.tobytes(), sector.normal.tobytes())
        if key == chosen:
            break
        chosen = key
        held = local.extended(sector)
        Y, r = levenberg_marquardt(Y, part, eqs.pairs[rows], eqs.target[rows], tol, max_iter, held, cancel=cancel)
    over = (np.einsum("ij,ij->i", held.normal, Y[held.point]) - held.offset) / held.scale if len(held.point) else np.zeros(1)
    return Y, float(np.abs(r).max()) if len(r) else 0.0, float(over.max()) - margin


@dataclass(frozen=True)
class First:
    """A group's first attempts (first_attempts), which depend only on the positions of the
    points its equations hold, `inputs`: so fold_exact makes them for every group at once, side
    by side, and makes them again for a group whose inputs an earlier group's fallbacks moved."""

    inputs: np.ndarray  # the classes its equations hold
    positions: np.ndarray  # its positions after the attempt it ended with (the lengths alone where they stalled)
    stalled: bool  # the lengths alone stalled above START_TOL: no attempt was made
    level: int  # the attempt it ended with: 2 (fins' ends held), 1 (cones), 0 (plain)
    worst: float
    front: float


def first_attempts(Y: np.ndarray, part: np.ndarray, eqs: Equations,
                   attempts: list[tuple[int, HalfSpaces]], saddle: np.ndarray, surface: ScaledSurface,
                   tol: float, max_iter: int, cancel: np.ndarray | None = None) -> First:
    """A group's lengths alone (the same first solve for each attempt), then solve_part from
    there with each of `attempts` ((level, half-spaces), the plain one last) until one folds; where
    the lengths stall above START_TOL, none (each would fail there at once). cancel: as
    levenberg_marquardt's."""
    inputs = np.unique(eqs.pairs[eqs.touching(part)])
    Y0, start = lengths_alone(Y, part, eqs, max_iter, cancel)
    if start > START_TOL:
        return First(inputs, Y0[part], True, 0, start, np.inf)
    for level, held in attempts:
        Y2, worst, front = solve_part(Y0, part, eqs, held, saddle, surface, tol, max_iter, cancel=cancel)
        if folds_exactly(worst, front):
            break
    return First(inputs, Y2[part], False, level, worst, front)


def side_by_side(solve, parts: list[np.ndarray]) -> list:
    """[solve(part) for part in parts], WORKERS at a time (the solver releases the GIL)."""
    with ThreadPoolExecutor(WORKERS) as pool:
        return list(pool.map(solve, parts))


def held_rounds(Y: np.ndarray, parts: list[np.ndarray], eqs: Equations,
                behind: HalfSpaces, cone: HalfSpaces, ends: HalfSpaces, kept: np.ndarray,
                point_margin: np.ndarray, saddle: np.ndarray, surface: ScaledSurface, tol: float,
                max_iter: int, more_of, rounds: int) -> tuple[np.ndarray, HalfSpaces]:
    """An active set, at most `rounds` rounds: more_of(Y) gives the half-spaces that the tuck
    points should also be held by (or None, or none at all: done); every part holding such a point
    is solved again at its level with them, and kept, with them added to `behind`, only where it
    still folds (a part that does not keeps its form: the sinks, or the checks after them, have
    the last word). Stops after a round that mends no part. Returns (Y, behind)."""
    for _ in range(rounds):
        more = more_of(Y)
        if more is None or not len(more.point):
            break
        held_more = np.zeros(len(Y), dtype=bool)
        held_more[more.point] = True
        mended = False
        todo = [p for p in parts if held_more[p].any()]
        levels, start = held_levels(behind, cone, ends), Y

        def again(part: np.ndarray) -> tuple[np.ndarray, bool]:  # (its positions, whether it folds)
            margin = float(point_margin[part[0]])
            Y2, worst, front = solve_part(start, part, eqs, levels[kept[part[0]]].extended(more), saddle,
                                          surface, tol, max_iter, margin)
            return Y2[part], folds_exactly(worst, front, margin)

        Y = start.copy()
        for part, (rows, folds) in zip(todo, side_by_side(again, todo)):  # each part moves its own points only
            if folds:
                Y[part], mended = rows, True
                mine = np.isin(more.point, part)
                behind = behind.extended(HalfSpaces(more.point[mine], more.normal[mine], more.offset[mine], more.scale))
        if not mended:
            break
    return Y, behind

"""What the exact folded form tries for a vertex tuck whose first attempts fail (folded_form's
fallbacks, in its order): an umbrella start around the joint axis, random restarts (their lengths
by the dogleg, which escapes the flat folds that trap Levenberg-Marquardt), the fins on the disk's
boundary turned, the fins around the tuck free to turn, one or two fins next to it turned; the
fin turns tried group_solve.WORKERS at a time, the first that folds (in order) winning.

Place in the pipeline: called by folded_form.fold_exact for a group whose first attempts
(group_solve) do not fold: Umbrella gives it a start, fin_choices and boundary_choices the turns to
try, with_neighbours the wider group; restarted and turned_fins return the positions it folds
with, or None. (The smaller margins, which fold_exact tries after the umbrella, are its own.)
"""

from __future__ import annotations

from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from itertools import combinations, islice, product
from typing import TYPE_CHECKING

import numpy as np

from ..mesh.polymesh import PolyMesh
from ..pattern.crease_pattern import CreasePattern, FaceCorners
from .fins import Fins
from . import group_solve
from .group_solve import START_TOL, Equations, folds_exactly, solve_part
from .lm_solver import HalfSpaces, dogleg_lengths
from .tuck_bounds import ScaledSurface

if TYPE_CHECKING:
    from scipy.spatial import cKDTree

RESTARTS = 8  # random starts tried for a group that fails from its own (a test height field needs 1 to 7)
RESTART_MAX_POINTS = 30  # larger groups are not restarted (a start costs seconds there; none helped the bunny)
BOUNDARY_TURNS = (0.5, -0.5, 1.0, -1.0)  # radians: turns tried for the fins on the disk's boundary
FIN_TURNS = (0.45, -0.45, 0.9, -0.9)  # radians: turns tried for one or two fins next to a failed tuck
MAX_FIN_CHOICES = 32  # turns of the fins next to a failed tuck tried at most (singles first) ...
# ... and at most this many divided by its points (at least MIN_FIN_CHOICES): each choice solves the
# whole tuck again, a few seconds for the 337 points of a saddle split 2 x 2, whose 64 choices took
# 170 s of a refusal; the tucks they rescue: the bunny's of 89 points (its 9th choice folds), the
# 40-point random hull's (bench_shapes) of 137 (its 27th: at 3200 here it was refused)
FIN_CHOICE_POINTS, MIN_FIN_CHOICES = 4800, 4
TURN_ITER = 3000  # Levenberg-Marquardt steps for a tuck with its fins turned


@dataclass(frozen=True)
class Umbrella:
    """Starts for a group's points on an umbrella around the joint axis (start): each point at its
    distance on the sheet from the nearest corner of its faces that goes to a mesh vertex, in the
    direction of that vertex's axis tilted by `spread` towards the point's direction on the
    sheet (so the pages keep their order around the axis). Built once per fold: the pattern's
    corners, each class's first vertex (its member) and the scaled mesh vertices (a k-d tree)."""

    cp: CreasePattern
    cls: np.ndarray
    on_mesh: np.ndarray
    axis: np.ndarray  # each mesh vertex's joint axis
    corners: FaceCorners
    member: np.ndarray  # each class's first vertex
    tree: "cKDTree"  # of the scaled mesh vertices

    @staticmethod
    def of(cp: CreasePattern, cls: np.ndarray, on_mesh: np.ndarray, mesh: PolyMesh, axis: np.ndarray,
           corners: FaceCorners) -> "Umbrella":
        from scipy.spatial import cKDTree

        n = len(cls)
        member = np.full(n, n)
        np.minimum.at(member, cls, np.arange(n))
        scaled = mesh.vertices * float(cp.mesh_scale)
        return Umbrella(cp, cls, on_mesh, axis, corners, member, cKDTree(scaled))

    def start(self, Y: np.ndarray, part: np.ndarray, spread: float = 0.3) -> np.ndarray:
        """Y with the group `part`'s points on the umbrella (those with no corner on a mesh vertex,
        or whose vertex has no axis, where they are)."""
        cp, cls, fc, member = self.cp, self.cls, self.corners, self.member
        Y = Y.copy()
        is_member = np.zeros(len(cls), dtype=bool)
        is_member[member[part]] = True
        at = np.flatnonzero(is_member[fc.vertex])  # (a member, one of its faces) ...
        v_of, f_of = fc.vertex[at], fc.face[at]
        size = fc.size[f_of]
        start = np.cumsum(size) - size
        w = fc.vertex[np.repeat(fc.first[f_of], size) + np.arange(int(size.sum())) - np.repeat(start, size)]
        v = np.repeat(v_of, size)  # ... and every corner of that face
        mesh_corner = self.on_mesh[cls[w]]
        v, w = v[mesh_corner], w[mesh_corner]
        dist = np.linalg.norm(cp.vertices[w] - cp.vertices[v], axis=1)
        order = np.lexsort((w, dist, v))  # by member, nearest corner first (of two as near: the smaller)
        v, w = v[order], w[order]
        nearest = dict(zip(v[::-1].tolist(), w[::-1].tolist()))  # each member's nearest corner on a mesh vertex
        moved = [(c, m, nearest[m]) for c in part.tolist() if (m := int(member[c])) in nearest]
        if not moved:
            return Y
        hinge = Y[cls[np.array([k for _, _, k in moved], dtype=np.int64)]]  # each one's corner, where it is
        vertex = self.tree.query(hinge)[1]  # the mesh vertex it is on (the nearest)
        for (c, m, k), i, A in zip(moved, vertex.tolist(), hinge):
            u = self.axis[i]
            if not np.any(u):
                continue
            e1 = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0, 1.0, 0])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(u, e1)
            d = cp.vertices[m] - cp.vertices[k]
            r = float(np.linalg.norm(d))
            phi = float(np.arctan2(d[1], d[0]))
            direction = u + spread * (np.cos(phi) * e1 + np.sin(phi) * e2)
            Y[c] = A + r * direction / np.linalg.norm(direction)
        return Y


def with_neighbours(part: np.ndarray, parts: list[np.ndarray], eqs: Equations, held: np.ndarray) -> np.ndarray:
    """The group `part` with the held fin classes it shares an equation with, and the groups on
    the fins' other ends."""
    pairs = eqs.pairs
    touch = eqs.touching(part)
    fins = np.unique(pairs[touch][held[pairs[touch]]])
    reached = set(pairs[eqs.touching(fins)].ravel().tolist())
    out = [part, fins] + [p for p in parts if p is not part and reached.intersection(p.tolist())]
    return np.unique(np.concatenate(out))


def restarted(Y: np.ndarray, part: np.ndarray, eqs: Equations, behind: HalfSpaces,
              saddle: np.ndarray, surface: ScaledSurface, tol: float, max_iter: int,
              seed: int) -> np.ndarray | None:
    """The group solved from RESTARTS random perturbations of its positions (by 1% to 30% of the
    mean edge; seeded, so a design is reproducible): the lengths by dogleg_lengths, then
    solve_part with the half-spaces. The first start that folds exactly, or None (or at once
    for a group of more than RESTART_MAX_POINTS points)."""
    if len(part) > RESTART_MAX_POINTS:
        return None
    rng = np.random.default_rng(seed)
    rows = eqs.touching(part)
    for _ in range(RESTARTS):
        Z = Y.copy()
        Z[part] += rng.normal(0.0, rng.uniform(0.01, 0.3) * surface.edge, (len(part), 3))
        Z, r = dogleg_lengths(Z, part, eqs.pairs[rows], eqs.target[rows])
        if np.abs(r).max() > START_TOL:
            continue
        Z, worst, front = solve_part(Z, part, eqs, behind, saddle, surface, tol, max_iter)
        if folds_exactly(worst, front):
            return Z
    return None


def fins_of(part: np.ndarray, eqs: Equations, fin_key: dict[int, tuple[int, int]]) -> list[tuple[int, int]]:
    """The keys (fin_key: class -> key) of the fins that share an equation with a group."""
    return sorted({fin_key[c] for c in eqs.pairs[eqs.touching(part)].ravel().tolist() if c in fin_key})


def fin_choices(fins: list[tuple[int, int]], points: int) -> list[dict[tuple[int, int], float]]:
    """Turns to try for the fins next to a failed tuck of `points` points: each fin alone by each
    of FIN_TURNS, then each pair of them by each pair of turns, at most MAX_FIN_CHOICES in all,
    and fewer for a large tuck (FIN_CHOICE_POINTS)."""
    singles = [{f: t} for f in fins for t in FIN_TURNS]
    pairs = [dict(zip(two, turns)) for two in combinations(fins, 2) for turns in product(FIN_TURNS, repeat=2)]
    count = min(MAX_FIN_CHOICES, max(MIN_FIN_CHOICES, FIN_CHOICE_POINTS // max(points, 1)))
    return (singles + pairs)[:count]


def boundary_choices(edges: list[tuple[int, int]]) -> list[dict[tuple[int, int], float]]:
    """Turns to try for the fins on the disk's boundary around a failed tuck: all of them by each
    of BOUNDARY_TURNS."""
    return [dict.fromkeys(edges, turn) for turn in BOUNDARY_TURNS]


def turned_fins(Y: np.ndarray, part: np.ndarray, parts: list[np.ndarray], eqs: Equations,
                behind: HalfSpaces, saddle: np.ndarray, surface: ScaledSurface,
                tol: float, max_iter: int, umbrellas: Umbrella, start: np.ndarray, fins: Fins,
                choices: list[dict[tuple[int, int], float]]) -> np.ndarray | None:
    """The folded form with the fins next to a vertex tuck that failed turned by the first of
    `choices` ({fin key: angle}, see Fins.positions) with which the tuck (from its positions in
    `start`) folds and so do the other tucks those fins touch (from where they are, then from the
    umbrella; each solved in at most TURN_ITER steps), the choices that keep the fins clear of
    the surface at their ends first (Fins.positions' unclear); None where no choice does."""
    def placed():  # (turns, fin positions), the clear choices first
        later = []
        for turns in choices:
            unclear: set[tuple[int, int]] = set()
            turned = fins.positions(turns, unclear)
            if unclear:
                later.append(turns)
            else:
                yield turns, turned
        for turns in later:
            yield turns, fins.positions(turns)

    def attempt(choice: tuple[dict[tuple[int, int], float], dict[int, np.ndarray]],
                cancel: np.ndarray) -> np.ndarray | None:
        turns, turned = choice
        moved = {c: pos for c, pos in turned.items() if fins.edge_of.get(c) in turns}
        Z = Y.copy()
        Z[part] = start[part]  # the tuck from `start`, the turned fins where they are turned to
        for c, pos in moved.items():
            Z[c] = pos
        Z, worst, front = solve_part(Z, part, eqs, behind, saddle, surface, tol, min(max_iter, TURN_ITER),
                                     cancel=cancel)
        if not folds_exactly(worst, front):
            return None
        # the tucks at the fins' other ends, solved again with the fins where they are now
        reached = set(eqs.pairs[eqs.touching(np.array(list(moved), dtype=np.int64))].ravel().tolist())
        for other in parts:
            if other is part or not reached.intersection(other.tolist()):
                continue
            Z2, worst, front = solve_part(Z, other, eqs, behind, saddle, surface, tol, min(max_iter, TURN_ITER),
                                          cancel=cancel)
            if not folds_exactly(worst, front):  # from the umbrella, as fold_exact's second try
                umbrella = umbrellas.start(Z, other)
                Z2, worst, front = solve_part(umbrella, other, eqs, behind, saddle, surface, tol, max_iter,
                                              cancel=cancel)
            if not folds_exactly(worst, front):
                return None
            Z = Z2
        return Z

    return first_of(attempt, placed())


def first_of(attempt, choices) -> np.ndarray | None:
    """The result of attempt(choice, cancel) for the first of `choices` (in their order) where it
    is not None, or None: WORKERS choices tried at a time (each from its own copy of the
    positions), the next started as soon as the earliest one running fails, so the answer is the
    one trying them in order gives. It returns as soon as it has that answer (one of the bunny's
    tucks had its answer in 0.035 s and waited until 0.1 s for the choice after it), and sets the
    cancel flag (an array of one bool, for the solver) of every later choice still running: their
    solves stop at their next step (the bunny's fin turns kept a core busy 0.25 s after their
    answer)."""
    choices = iter(choices)
    workers = group_solve.WORKERS
    pool = ThreadPoolExecutor(workers)
    running: deque[tuple[np.ndarray, Future]] = deque()

    def start(choice) -> None:
        cancel = np.zeros(1, dtype=np.bool_)
        running.append((cancel, pool.submit(attempt, choice, cancel)))

    try:
        for choice in islice(choices, workers):
            start(choice)
        while running:
            result = running.popleft()[1].result()
            if result is not None:
                for cancel, _ in running:
                    cancel[0] = True
                return result
            for choice in islice(choices, 1):
                start(choice)
        return None
    finally:
        pool.shutdown(wait=False, cancel_futures=True)

"""Sparse least-squares solvers of the exact folded form (folded_form.fold_exact's inner loop):
Levenberg-Marquardt on the distance equations of one group of points, with one-sided residuals
for the half-spaces that hold tuck points behind the surface (a group is a strip of faces: in
reverse Cuthill-McKee order its normal equations are banded, solved by a banded Cholesky that
works within each column's envelope, a quarter of the band's work; its
damping is lam times the mean of J^T J's diagonal, and Marquardt's scaling, the largest diagonal
seen, once the solve crawls: the bunny's slowest groups crawled for 13k steps near flat folds,
where that scaling takes a few hundred, while on others the scaling itself crawls; or from the
first step, for a start far from the solution), and a
dogleg trust region (scipy's least_squares, "dogbox") for the lengths alone, which the random
restarts use to escape the flat folds that trap Levenberg-Marquardt.

Place in the pipeline: inside fold_exact, once per group of points and attempt. It knows points,
pairs of points and their target lengths, and half-spaces; nothing of patterns or meshes. This
module sets a solve up (the points a group names, their band order); lm_kernel takes the
Levenberg-Marquardt steps, compiled (numba: a step of the bunny's groups cost ~150 us of numpy
calls besides the factorisation), with the GIL released, so fold_exact runs groups side by side.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .lm_kernel import solve


MAX_ITER = 20000  # Levenberg-Marquardt steps per solve (slow near flat crimps; a stalled one stops sooner)
TOL = 1e-7  # the solver stops at this largest relative length residual
RESTART_NFEV = 2000  # dogleg evaluations per random start
MAX_RUNS = 16  # HalfSpaces.of_points bisects at most so many runs of rows in order of their points
NEVER = np.zeros(1, dtype=np.bool_)  # the cancel flag of a solve nobody cancels (never written)


class _Jacobian:
    """The Jacobian of the length residuals of dogleg_lengths, its nonzeros row by row (CSR
    layout: every row of a pair holds the three coordinates of each free end) in a structure
    built once per solve: each evaluation only refills its values."""

    def __init__(self, P: np.ndarray, col: np.ndarray, n_free: int) -> None:
        ends = col[P]  # (m, 2) unknown of each end, -1 when fixed
        per_row = 3 * (ends >= 0).sum(axis=1)
        cols = np.where(ends >= 0, 3 * ends, -1)[:, :, None] + np.arange(3)  # (m, 2, 3)
        self.pair_entries = np.flatnonzero(np.repeat(ends >= 0, 3, axis=1))  # which of each row's six exist
        self.indices = cols.reshape(-1)[self.pair_entries]
        self.shape = (len(P), 3 * n_free)
        self.rows = np.repeat(np.arange(self.shape[0]), per_row)  # the row of every entry

    def values(self, D: np.ndarray, L: np.ndarray, d: np.ndarray) -> np.ndarray:
        """The nonzero entries, row by row, at lengths D, L (targets d)."""
        g = D / (L * d)[:, None]
        return np.concatenate([g, -g], axis=1).take(self.pair_entries)

    def dense(self, data: np.ndarray) -> np.ndarray:
        """The Jacobian as a dense array (for scipy's least_squares)."""
        J = np.zeros(self.shape)
        J[self.rows, self.indices] = data
        return J


def _band_order(P: np.ndarray, free: np.ndarray, n_points: int) -> tuple[np.ndarray, int, np.ndarray]:
    """The free points in reverse Cuthill-McKee order of the bars between them, the bandwidth
    of J^T J's unknowns in that order (three per point), and each unknown's envelope: the first
    unknown it shares a bar with (or its point's first). A tuck group is a strip of faces, so the
    band is narrow (the bunny's groups of up to 313 points: at most 21 points) and the envelope
    narrower (its squared widths a quarter of the band's)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    local = -np.ones(n_points, dtype=np.int64)
    local[free] = np.arange(len(free))
    ends = local[P]
    ends = ends[(ends >= 0).all(axis=1)]
    graph = sp.coo_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])), shape=(len(free),) * 2).tocsr()
    order = reverse_cuthill_mckee(graph + graph.T, symmetric_mode=True)
    position = np.empty(len(free), dtype=np.int64)
    position[order] = np.arange(len(free))
    low, high = np.sort(position[ends], axis=1).T
    width = int((high - low).max(initial=0))
    first = np.arange(len(free))
    np.minimum.at(first, high, low)
    return free[order], 3 * width + 2, np.repeat(3 * first, 3)


def _among(values: np.ndarray, members: np.ndarray) -> np.ndarray:
    """np.isin(values, members) for arrays of point indices, by a mask (isin sorts them)."""
    mask = np.zeros(int(max(values.max(initial=-1), members.max(initial=-1))) + 1, dtype=bool)
    mask[members] = True
    return mask[values]


_BAND_ORDERS: dict[bytes, tuple[np.ndarray, int, np.ndarray]] = {}
_BAND_LOCK = threading.Lock()
BAND_ORDERS_KEPT = 2048  # a fold solves each group several times (its lengths, its half-spaces, the polish)


def _cached_band_order(P: np.ndarray, free: np.ndarray, n_points: int) -> tuple[np.ndarray, int, np.ndarray]:
    """_band_order, kept for the last BAND_ORDERS_KEPT groups (by their bars and free points: the
    same group gets the same order; the bunny's 756 solves took 1 s in scipy's sparse matrices
    and reverse Cuthill-McKee, 1.3 ms a solve)."""
    key = b"".join([np.int64(n_points).tobytes(), np.int64(len(free)).tobytes(), free.tobytes(), P.tobytes()])
    found = _BAND_ORDERS.get(key)
    if found is None:
        found = _band_order(P, free, n_points)
        with _BAND_LOCK:  # fold_exact solves groups on several threads
            _BAND_ORDERS[key] = found
            while len(_BAND_ORDERS) > BAND_ORDERS_KEPT:
                del _BAND_ORDERS[next(iter(_BAND_ORDERS))]  # the oldest
    return found


@dataclass(frozen=True)
class HalfSpaces:
    """Linear inequalities that keep tuck points behind the surface: for row k, point class
    `point[k]` must satisfy normal[k] . X <= offset[k] (an inward margin included)."""

    point: np.ndarray  # (k,) vertex class
    normal: np.ndarray  # (k, 3) outward unit normal of a mesh face
    offset: np.ndarray  # (k,) normal . (a point of the face) - margin
    scale: float  # residuals are divided by this length (the mesh's mean edge, scaled)

    def extended(self, other: "HalfSpaces") -> "HalfSpaces":
        return HalfSpaces(np.r_[self.point, other.point], np.vstack([self.normal, other.normal]),
                          np.r_[self.offset, other.offset], self.scale)

    @cached_property
    def _runs(self) -> np.ndarray:
        """Where the runs of rows in order of their points begin (and the end): tuck_bounds makes
        each set of rows in that order, extended() puts sets one after another."""
        return np.r_[0, np.flatnonzero(np.diff(self.point) < 0) + 1, len(self.point)]

    def of_points(self, points: np.ndarray) -> "HalfSpaces":
        """The rows, in order, whose point is one of `points` (distinct, in order): found in each
        run by bisection (a fold asks for a group's rows a few hundred times, of 144k for the
        bunny: a mask over all of them cost 0.5 ms a call), or by a mask where the rows are in
        no such order."""
        runs = self._runs
        if len(runs) > MAX_RUNS:
            mask = np.zeros(int(max(self.point.max(initial=-1), points.max(initial=-1))) + 1, dtype=bool)
            mask[points] = True
            rows = np.flatnonzero(mask[self.point])
        else:
            pieces = [np.zeros(0, dtype=np.int64)]
            for s, e in zip(runs[:-1].tolist(), runs[1:].tolist()):
                run = self.point[s:e]
                low, high = np.searchsorted(run, points, "left"), np.searchsorted(run, points, "right")
                count = high - low
                pieces.append(s + np.repeat(low - np.cumsum(count) + count, count) + np.arange(int(count.sum())))
            rows = np.concatenate(pieces)
        return HalfSpaces(self.point[rows], self.normal[rows], self.offset[rows], self.scale)

    @staticmethod
    def none() -> "HalfSpaces":
        return HalfSpaces(np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0), 1.0)


def levenberg_marquardt(X: np.ndarray, free: np.ndarray, P: np.ndarray, d: np.ndarray,
                        tol: float = TOL, max_iter: int = 100,
                        behind: HalfSpaces | None = None, far: bool = False,
                        cancel: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Minimise sum(((|X_a - X_b| - d) / d)^2) + sum(max(0, n.X_p - c) / scale)^2 over the rows
    `free` of X (the second sum over the half-spaces `behind`); return (X, length residuals).
    `far`: X is far from a solution (lengths off by tens of percent), so the damping follows
    Marquardt's scaling from the first step (lm_kernel.solve). cancel: a flag (an array of one
    bool) that another thread may set to stop the solve at its next step, its answer unwanted.
    It works on the points that the equations and `free` name only (a group's few hundred, not
    the pattern's tens of thousands), and returns a copy of X with those rows solved."""
    behind = behind or HalfSpaces.none()
    if len(free) == 0:
        return X, (np.linalg.norm(X[P[:, 0]] - X[P[:, 1]], axis=1) - d) / d
    r = _solved_already(X, P, d, behind, free, tol)
    if r is not None:
        return X.copy(), r
    local = np.unique(np.concatenate([P.ravel(), free]))
    mine = _among(behind.point, free)
    held = HalfSpaces(np.searchsorted(local, behind.point[mine]), behind.normal[mine], behind.offset[mine],
                      behind.scale)
    Y, r = _levenberg_marquardt(X[local], np.searchsorted(local, free), np.searchsorted(local, P), d, tol,
                                max_iter, held, far, NEVER if cancel is None else cancel)
    out = X.copy()
    out[local] = Y
    return out, r


def _solved_already(X: np.ndarray, P: np.ndarray, d: np.ndarray, behind: HalfSpaces, free: np.ndarray,
                    tol: float) -> np.ndarray | None:
    """The length residuals where X already meets tol (every length, and every half-space of a
    free point), as lm_kernel.solve computes them before its first step; None where it does not.
    (A group's solve with the half-spaces starts with the lengths alone, from where they are
    met: the bunny's 256 such calls skip the set-up.)"""
    D = X[P[:, 0]] - X[P[:, 1]]
    L = np.maximum(np.sqrt(D[:, 0] * D[:, 0] + D[:, 1] * D[:, 1] + D[:, 2] * D[:, 2]), 1e-300)
    r = (L - d) / d
    if len(r) and not np.abs(r).max() < tol:
        return None
    mine = _among(behind.point, free)
    if mine.any():
        Y, n = X[behind.point[mine]], behind.normal[mine]
        over = (n[:, 0] * Y[:, 0] + n[:, 1] * Y[:, 1] + n[:, 2] * Y[:, 2] - behind.offset[mine]) / behind.scale
        if not over.max() < tol:
            return None
    return r


def _levenberg_marquardt(X: np.ndarray, free: np.ndarray, P: np.ndarray, d: np.ndarray, tol: float,
                         max_iter: int, behind: HalfSpaces, far: bool,
                         cancel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """levenberg_marquardt on the points it names only: the unknowns in band order, then the
    compiled steps (lm_kernel.solve)."""
    free, band, top = _cached_band_order(P, free, len(X))
    col = -np.ones(len(X), dtype=np.int64)
    col[free] = np.arange(len(free))
    hs = np.flatnonzero(col[behind.point] >= 0)
    band = min(band, 3 * len(free) - 1)
    X, r, _ = solve(np.ascontiguousarray(X, dtype=np.float64), col, np.ascontiguousarray(P[:, 0]),
                    np.ascontiguousarray(P[:, 1]), np.asarray(d, dtype=np.float64), behind.point[hs],
                    np.ascontiguousarray(behind.normal[hs], dtype=np.float64), behind.offset[hs].astype(np.float64),
                    float(behind.scale), band, top, float(tol), int(max_iter), far, cancel)
    return X, r[: len(P)]


def dogleg_lengths(X: np.ndarray, free: np.ndarray, P: np.ndarray, d: np.ndarray,
                   max_nfev: int = RESTART_NFEV) -> tuple[np.ndarray, np.ndarray]:
    """The lengths alone (as levenberg_marquardt without half-spaces) by scipy's dogleg trust-region
    solver (least_squares, method="dogbox"): from a perturbed start it escapes the flat folds
    that trap Levenberg-Marquardt (crimps folded fully back). Returns (X, length residuals)."""
    from scipy.optimize import least_squares

    col = -np.ones(len(X), dtype=np.int64)
    col[free] = np.arange(len(free))
    structure = _Jacobian(P, col, len(free))
    base = X.copy()

    def lengths(z):
        Y = base.copy()
        Y[free] = z.reshape(-1, 3)
        D = Y[P[:, 0]] - Y[P[:, 1]]
        return D, np.maximum(np.sqrt(np.einsum("ij,ij->i", D, D)), 1e-300)

    def residual(z):
        _, L = lengths(z)
        return (L - d) / d

    def jacobian(z):
        D, L = lengths(z)
        return structure.dense(structure.values(D, L, d))

    sol = least_squares(residual, X[free].ravel(), jac=jacobian, method="dogbox", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=max_nfev)
    base[free] = sol.x.reshape(-1, 3)
    return base, sol.fun

"""Sparse least-squares solvers of the exact folded form (folded_form.fold_exact's inner loop):
Levenberg-Marquardt on the distance equations of one group of points, with one-sided residuals
for the half-spaces that hold tuck points behind the surface (a group is a strip of faces: in
reverse Cuthill-McKee order its normal equations are banded, solved by banded Cholesky; its
damping is lam times the mean of J^T J's diagonal, and Marquardt's scaling, the largest diagonal
seen, once the solve crawls: the bunny's slowest groups crawled for 13k steps near flat folds,
where that scaling takes a few hundred, while on others the scaling itself crawls), and a
dogleg trust region (scipy's least_squares, "dogbox") for the lengths alone, which the random
restarts use to escape the flat folds that trap Levenberg-Marquardt.

Place in the pipeline: inside fold_exact, once per group of points and attempt. It knows points,
pairs of points and their target lengths, and half-spaces; nothing of patterns or meshes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


MAX_ITER = 20000  # Levenberg-Marquardt steps per solve (slow near flat crimps; a stalled one stops sooner)
TOL = 1e-7  # the solver stops at this largest relative length residual
RESTART_NFEV = 2000  # dogleg evaluations per random start
STALL_STEPS = 200  # a solve that gains less than 1% in this many steps has stalled
CRAWL = 0.3  # one whose cost stays above this fraction of what it was STALL_STEPS steps before crawls (below)
HOPELESS = 10.0  # a crawling solve that needs this many times its steps left at its last window's rate stops


class _Jacobian:
    """The Jacobian of the length residuals and the half-space rows of levenberg_marquardt, its
    nonzeros row by row (CSR layout) in a structure built once per solve (every row of a pair
    holds the three coordinates of each free end; a half-space row the three of its point, zero
    while inactive): each step only refills its values."""

    def __init__(self, P: np.ndarray, col: np.ndarray, hs_col: np.ndarray, n_free: int) -> None:
        ends = col[P]  # (m, 2) unknown of each end, -1 when fixed
        per_row = np.concatenate([3 * (ends >= 0).sum(axis=1), np.full(len(hs_col), 3)])
        self.indptr = np.concatenate([[0], np.cumsum(per_row)])
        cols = np.where(ends >= 0, 3 * ends, -1)[:, :, None] + np.arange(3)  # (m, 2, 3)
        self.pair_entries = np.flatnonzero(np.repeat(ends >= 0, 3, axis=1))  # which of each row's six exist
        hs_cols = 3 * hs_col[:, None] + np.arange(3)
        self.indices = np.concatenate([cols.reshape(-1)[self.pair_entries], hs_cols.ravel()])
        self.shape = (len(P) + len(hs_col), 3 * n_free)
        self.rows = np.repeat(np.arange(self.shape[0]), per_row)  # the row of every entry
        self.products: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # for banded_gram()

    def values(self, D: np.ndarray, L: np.ndarray, d: np.ndarray, hs_values: np.ndarray) -> np.ndarray:
        """The nonzero entries, row by row, at lengths D, L (targets d); hs_values (k, 3): each
        half-space row."""
        g = D / (L * d)[:, None]
        pair = np.concatenate([g, -g], axis=1).take(self.pair_entries)
        return np.concatenate([pair, hs_values.ravel()])

    def dense(self, data: np.ndarray) -> np.ndarray:
        """The Jacobian as a dense array (for scipy's least_squares)."""
        J = np.zeros(self.shape)
        J[self.rows, self.indices] = data
        return J

    def banded_gram(self, data: np.ndarray, r: np.ndarray, band: int) -> tuple[np.ndarray, np.ndarray]:
        """J^T J in the upper banded form of scipy.linalg.solveh_banded (row band + i - j, column
        j holds entry (i, j), i <= j; every entry lies within `band` of the diagonal) and J^T r,
        summed row by row from the nonzeros (a row has at most six)."""
        n = self.shape[1]
        if self.products is None:
            products = []
            sizes = np.diff(self.indptr)
            for size in np.unique(sizes[sizes > 0]):
                entries = self.indptr[:-1][sizes == size][:, None] + np.arange(size)  # (rows, size)
                p = np.repeat(entries, size, axis=1).ravel()
                q = np.tile(entries, (1, size)).ravel()
                i, j = self.indices[p], self.indices[q]
                upper = i <= j
                products.append((p[upper], q[upper], (band + i[upper] - j[upper]) * n + j[upper]))
            self.products = (tuple(np.concatenate(a) for a in zip(*products)) if products
                             else (np.zeros(0, dtype=np.int64),) * 3)
        p, q, flat = self.products
        ab = np.bincount(flat, weights=data.take(p) * data.take(q), minlength=(band + 1) * n)
        g = np.bincount(self.indices, weights=data * r.take(self.rows), minlength=n)
        return ab.reshape(band + 1, n), g

    def times(self, data: np.ndarray, x: np.ndarray) -> np.ndarray:
        """J x."""
        return np.bincount(self.rows, weights=data * x.take(self.indices), minlength=self.shape[0])


def _band_order(P: np.ndarray, free: np.ndarray, n_points: int) -> tuple[np.ndarray, int]:
    """The free points in reverse Cuthill-McKee order of the bars between them, and the
    bandwidth of J^T J's unknowns in that order (three per point). A tuck group is a strip of
    faces, so the band is narrow (the bunny's groups of up to 313 points: at most 21 points)."""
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
    width = int(np.abs(position[ends[:, 0]] - position[ends[:, 1]]).max(initial=0))
    return free[order], 3 * width + 2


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

    @staticmethod
    def none() -> "HalfSpaces":
        return HalfSpaces(np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0), 1.0)


def levenberg_marquardt(X: np.ndarray, free: np.ndarray, P: np.ndarray, d: np.ndarray,
                        tol: float = TOL, max_iter: int = 100,
                        behind: HalfSpaces | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Minimise sum(((|X_a - X_b| - d) / d)^2) + sum(max(0, n.X_p - c) / scale)^2 over the rows
    `free` of X (the second sum over the half-spaces `behind`); return (X, length residuals).
    It works on the points that the equations and `free` name only (a group's few hundred, not
    the pattern's tens of thousands), and returns a copy of X with those rows solved."""
    behind = behind or HalfSpaces.none()
    if len(free) == 0:
        return X, (np.linalg.norm(X[P[:, 0]] - X[P[:, 1]], axis=1) - d) / d
    local = np.unique(np.concatenate([P.ravel(), free]))
    mine = np.isin(behind.point, free)
    held = HalfSpaces(np.searchsorted(local, behind.point[mine]), behind.normal[mine], behind.offset[mine],
                      behind.scale)
    Y, r = _levenberg_marquardt(X[local], np.searchsorted(local, free), np.searchsorted(local, P), d, tol,
                                max_iter, held)
    out = X.copy()
    out[local] = Y
    return out, r


def _levenberg_marquardt(X: np.ndarray, free: np.ndarray, P: np.ndarray, d: np.ndarray, tol: float,
                         max_iter: int, behind: HalfSpaces) -> tuple[np.ndarray, np.ndarray]:
    """levenberg_marquardt on the points it names only."""
    from scipy.linalg.lapack import dpbsv  # banded Cholesky solve (solveh_banded without its checks)

    free, band = _band_order(P, free, len(X))
    col = -np.ones(len(X), dtype=np.int64)
    col[free] = np.arange(len(free))
    hs_col = col[behind.point]
    hs = np.flatnonzero(hs_col >= 0)
    n = 3 * len(free)
    band = min(band, n - 1)

    first, second = P[:, 0].copy(), P[:, 1].copy()
    hs_point, hs_plane, hs_offset = behind.point[hs], behind.normal[hs], behind.offset[hs]
    hs_normal = hs_plane / behind.scale  # a half-space row's gradient

    def residual(Y):
        D = Y[first] - Y[second]
        L = np.maximum(np.sqrt(np.einsum("ij,ij->i", D, D)), 1e-300)
        if not len(hs):
            return (L - d) / d, D, L
        over = (np.einsum("ij,ij->i", hs_plane, Y[hs_point]) - hs_offset) / behind.scale
        return np.concatenate([(L - d) / d, np.maximum(over, 0.0)]), D, L

    structure = _Jacobian(P, col, hs_col[hs], len(free))

    def normal_equations(r, D, L):
        """The Jacobian's nonzeros, J^T J (banded) and J^T r at the current point."""
        active = (r[len(P):] > 0)[:, None]
        data = structure.values(D, L, d, np.where(active, hs_normal, 0.0))
        return (data, *structure.banded_gram(data, r, band))

    r, D, L = residual(X)
    cost = float(r @ r)
    lam, nu = 1e-3, 2.0
    checkpoint = cost
    data, A, g = normal_equations(r, D, L)  # refreshed after every accepted step only
    diagonal = float(A[band].sum()) / n or 1.0
    worst = float(np.abs(r).max())
    scale, scaled = A[band].copy(), False
    for it in range(max_iter):
        if worst < tol:
            break
        if it and it % STALL_STEPS == 0:
            if cost > 0.99 * checkpoint:  # stalled: less than 1% better in STALL_STEPS steps
                break
            if scaled and _windows_to(tol * tol, cost, checkpoint) * STALL_STEPS > HOPELESS * (max_iter - it):
                break  # crawling far too slowly to reach tol in the steps left
            scaled = scaled or cost > CRAWL * checkpoint
            checkpoint = cost
        damped = A.copy()  # A + lam * D, symmetric positive definite: banded Cholesky
        if scaled:  # D: the largest diagonal of A seen so far, at least its mean (Marquardt)
            scale = np.maximum(scale, A[band])
            damped[band] += lam * np.maximum(scale, float(scale.sum()) / n or 1.0)
        else:  # D = mean(diag A) I
            damped[band] += lam * diagonal
        _, step, info = dpbsv(damped, -g, lower=0, overwrite_ab=1, overwrite_b=0)
        if info:
            break  # not positive definite: no step
        Y = X.copy()
        Y[free] += step.reshape(-1, 3)
        rn, Dn, Ln = residual(Y)
        cn = float(rn @ rn)
        if cn < cost:
            Js = structure.times(data, step)
            rho = (cost - cn) / max(-float(2 * g @ step + Js @ Js), 1e-300)  # actual / predicted gain
            X, r, D, L, cost = Y, rn, Dn, Ln, cn
            lam = max(lam * max(1 / 3, 1 - (2 * rho - 1) ** 3), 1e-9)
            nu = 2.0
            data, A, g = normal_equations(r, D, L)
            diagonal = float(A[band].sum()) / n or 1.0
            worst = float(np.abs(r).max())
        else:
            lam *= nu
            nu *= 2.0
            if lam > 1e12:
                break
    return X, r[: len(P)]


def _windows_to(goal: float, cost: float, before: float) -> float:
    """How many more STALL_STEPS windows a solve whose cost went from `before` to `cost` in the
    last one needs to reach `goal` at that rate. A crawling solve that needs more than HOPELESS
    times its steps left stops: the bunny's fold 18.5 -> 16.3 s, with the same result, and none
    of its 928 recorded solves lost; at 1 x its steps left, a height field's tuck that crawls out
    of a local minimum in the default budget (test_folded_form) was stopped first."""
    return float(np.log(max(goal, 1e-300) / cost) / np.log(cost / before)) if cost > goal else 0.0


def dogleg_lengths(X: np.ndarray, free: np.ndarray, P: np.ndarray, d: np.ndarray,
                   max_nfev: int = RESTART_NFEV) -> tuple[np.ndarray, np.ndarray]:
    """The lengths alone (as levenberg_marquardt without half-spaces) by scipy's dogleg trust-region
    solver (least_squares, method="dogbox"): from a perturbed start it escapes the flat folds
    that trap Levenberg-Marquardt (crimps folded fully back). Returns (X, length residuals)."""
    from scipy.optimize import least_squares

    col = -np.ones(len(X), dtype=np.int64)
    col[free] = np.arange(len(free))
    structure = _Jacobian(P, col, np.zeros(0, dtype=np.int64), len(free))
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
        return structure.dense(structure.values(D, L, d, np.zeros((0, 3))))

    sol = least_squares(residual, X[free].ravel(), jac=jacobian, method="dogbox", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=max_nfev)
    base[free] = sol.x.reshape(-1, 3)
    return base, sol.fun

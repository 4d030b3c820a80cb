"""The compiled inner loop of lm_solver.levenberg_marquardt (numba): the Levenberg-Marquardt
steps on the distance equations of one group of points and its half-space rows, with the banded
normal equations assembled row by row and solved by a banded Cholesky factorisation in place,
within each column's envelope.

Place in the pipeline: lm_solver sets a solve up (the points it names, in their band order) and
calls solve() here; nothing else calls it. A step of the bunny's groups costs a few microseconds
of bookkeeping here, against about 150 in numpy calls, so the arithmetic is what is left.
"""

from __future__ import annotations

import numpy as np
from numba import njit

STALL_STEPS = 200  # a solve that gains less than 1% in this many steps has stalled
CRAWL = 0.3  # one whose cost stays above this fraction of what it was STALL_STEPS steps before crawls (below)
HOPELESS = 10.0  # a crawling solve that needs this many times its steps left at its last window's rate stops
# A solve gaining less than 2% (QUICK_STALL) in a short window stops too: in QUICK_WINDOW_FAR steps
# from a far start, in QUICK_WINDOW while still STUCK x tol from it (a tuck point that cannot get
# behind its plane: the bunny's failing attempts stuck at 3e-3). Found from every step of the 9.3k
# solves of 20 meshes' exact designs (bench_shapes', the examples'): it saves 15% of their 1.19M
# steps (17% of the bunny's), and not one solve that reached tol would have stopped (one crawling
# 1% in 50 steps at 2e-5, which then folds the 6-sided cone, is why STUCK is there).
QUICK_STALL, QUICK_WINDOW, QUICK_WINDOW_FAR, STUCK = 0.98, 50, 100, 1000.0
# The damping never falls below this fraction of its scale. At 1e-9 (until the twentieth session)
# a solve near a degenerate solution (a crease folding flat, J^T J's diagonal there falling
# towards 0 while Marquardt's scaling keeps the largest seen) crawled at that floor, its cost
# falling as 1 / steps: torus_12x8's four longest solves took 56k steps, two of them failing at
# 1e-6; at 1e-12, 5.3k, all four reaching tol (the same below 1e-12); the exact designs of 20
# meshes 1.02M -> 0.70M steps, each the same or fewer (tests/bench/bench_lm_census.py).
LAM_FLOOR = 1e-12


@njit(cache=True, nogil=True)
def windows_to(goal: float, cost: float, before: float) -> float:
    """How many more STALL_STEPS windows a solve whose cost went from `before` to `cost` in the
    last one needs to reach `goal` at that rate. A crawling solve that needs more than HOPELESS
    times its steps left stops: the bunny's fold 18.5 -> 16.3 s, with the same result, and none
    of its 928 recorded solves lost; at 1 x its steps left, a height field's tuck that crawls out
    of a local minimum in the default budget (test_folded_form) was stopped first."""
    if cost <= goal:
        return 0.0
    return np.log(max(goal, 1e-300) / cost) / np.log(cost / before)


@njit(cache=True, nogil=True)
def _residuals(X, first, second, d, hs_point, hs_plane, hs_offset, hs_scale, r, D, L) -> float:
    """Fill r (lengths, then half-spaces), D (ends' differences) and L (lengths) at X; return
    the cost r . r."""
    m = len(first)
    cost = 0.0
    for k in range(m):
        a, b = first[k], second[k]
        s = 0.0
        for t in range(3):
            D[k, t] = X[a, t] - X[b, t]
            s += D[k, t] * D[k, t]
        L[k] = max(np.sqrt(s), 1e-300)
        r[k] = (L[k] - d[k]) / d[k]
        cost += r[k] * r[k]
    for h in range(len(hs_point)):
        p = hs_point[h]
        over = (hs_plane[h, 0] * X[p, 0] + hs_plane[h, 1] * X[p, 1] + hs_plane[h, 2] * X[p, 2]
                - hs_offset[h]) / hs_scale
        r[m + h] = max(over, 0.0)
        cost += r[m + h] * r[m + h]
    return cost


@njit(cache=True, nogil=True)
def _normal_equations(col, first, second, d, D, L, hs_point, hs_normal, r, band, ab, g, G) -> None:
    """J^T J into ab (banded by columns: ab[j, band + i - j] holds entry (i, j), i <= j, so a
    column's band is contiguous) and J^T r into g; G gets each pair's row at its first end. A
    pair's row is +-D / (L d) at its free ends (G[k] at the first, -G[k] at the second), an active
    half-space's its normal at its point: each pair adds the outer product of its row to the
    two ends' diagonal blocks and subtracts it from the block between them. (Every entry gets one
    product a pair, added in the order of the pairs, so the sums are those of a loop over the
    row's entries; written out in one loop: a call per row to a compiled helper costs more than
    the row.)"""
    ab[:] = 0.0
    g[:] = 0.0
    m = len(first)
    for k in range(m):
        den = L[k] * d[k]
        x, y, z = D[k, 0] / den, D[k, 1] / den, D[k, 2] / den
        G[k, 0], G[k, 1], G[k, 2] = x, y, z
        xx, xy, xz, yy, yz, zz = x * x, x * y, x * z, y * y, y * z, z * z
        a, b = col[first[k]], col[second[k]]
        for c, sign in ((a, 1.0), (b, -1.0)):
            if c < 0:
                continue
            i = 3 * c
            g[i] += sign * x * r[k]
            g[i + 1] += sign * y * r[k]
            g[i + 2] += sign * z * r[k]
            ab[i, band] += xx
            ab[i + 1, band - 1] += xy
            ab[i + 1, band] += yy
            ab[i + 2, band - 2] += xz
            ab[i + 2, band - 1] += yz
            ab[i + 2, band] += zz
        if a >= 0 and b >= 0:
            lo, hi = 3 * min(a, b), 3 * max(a, b)  # rows lo.., columns hi..: U's part of the block
            for t in range(3):
                j = hi + t
                ab[j, band + lo - j] -= x * G[k, t]
                ab[j, band + lo + 1 - j] -= y * G[k, t]
                ab[j, band + lo + 2 - j] -= z * G[k, t]
    for h in range(len(hs_point)):
        if r[m + h] > 0.0:
            c = col[hs_point[h]]
            for s in range(3):
                g[3 * c + s] += hs_normal[h, s] * r[m + h]
                for t in range(s, 3):
                    ab[3 * c + t, band + s - t] += hs_normal[h, s] * hs_normal[h, t]


@njit(cache=True, nogil=True)
def _predicted_square(col, first, second, G, hs_point, hs_normal, r, step) -> float:
    """|J step|^2 (G: the pairs' rows, _normal_equations)."""
    m = len(first)
    total = 0.0
    for k in range(m):
        a, b = col[first[k]], col[second[k]]
        s = 0.0
        for t in range(3):
            s += G[k, t] * ((step[3 * a + t] if a >= 0 else 0.0) - (step[3 * b + t] if b >= 0 else 0.0))
        total += s * s
    for h in range(len(hs_point)):
        if r[m + h] > 0.0:
            c = col[hs_point[h]]
            s = hs_normal[h, 0] * step[3 * c] + hs_normal[h, 1] * step[3 * c + 1] + hs_normal[h, 2] * step[3 * c + 2]
            total += s * s
    return total


@njit(cache=True, nogil=True)
def reach_of(top):
    """For every row j, how far right its row of U can reach: the largest c - j over the columns
    c > j whose envelope starts at or above row j (top[c] <= j), 0 where none does."""
    reach = np.zeros(len(top), dtype=np.int64)
    for c in range(len(top)):
        for j in range(top[c], c):
            reach[j] = max(reach[j], c - j)
    return reach


@njit(cache=True, nogil=True)
def _banded_cholesky_solve(ab, x, band, top, row, reach) -> bool:
    """Solve A x = b in place (x holds b), A symmetric positive definite in ab's banded form
    (_normal_equations), which is overwritten by its Cholesky factor U (A = U^T U,
    ab[j, band + i - j] = U[i, j]); False where A is not positive definite. Column j of A is
    zero above row top[j] (its envelope, at least j - band), and so is U's: the work is that of
    the envelope (a group in reverse Cuthill-McKee order: a quarter of its band's), each entry
    computed in the same order as over the whole band. Right-looking, as LAPACK's dpbtf2: row
    j of U (into `row`, at least band long), then the rank-one update of the columns after it
    whose envelope reaches row j, each contiguous here, as far as row j of U reaches (reach:
    reach_of(top); beyond it U's row is zero, and the entries there stay the zeros they are).
    (The update indexes the flat array with unsigned integers: numba then drops its
    negative-index test, and the loop vectorises, 2.7 x faster.)"""
    n, width = ab.shape
    flat = ab.reshape(n * width)
    for j in range(n):
        pivot = ab[j, band]
        if not pivot > 0.0:
            return False
        pivot = np.sqrt(pivot)
        ab[j, band] = pivot
        count = reach[j]
        for q in range(count):
            c = j + 1 + q
            row[q] = ab[c, band + j - c] / pivot
            ab[c, band + j - c] = row[q]
        for q in range(count):
            c = j + 1 + q
            if top[c] > j:  # U[j, c] is zero: nothing to update
                continue
            u = row[q]
            start = np.uint64(c * width + band + j + 1 - c)  # ab[c, band + j + 1 - c]: U[j + 1, c]
            for p in range(np.uint64(q + 1)):
                flat[start + p] -= u * row[p]
    for j in range(n):  # U^T y = b: y_j = (b_j - U[:j, j] . y[:j]) / U[j, j]
        start = np.uint64(j * width + band - j)  # ab[j, band + k - j] at start + k
        s = x[j]
        for k in range(np.uint64(top[j]), np.uint64(j)):
            s -= flat[start + k] * x[k]
        x[j] = s / ab[j, band]
    for j in range(n - 1, -1, -1):  # U x = y, by columns: x_j, then y[:j] -= U[:j, j] x_j
        x[j] /= ab[j, band]
        start = np.uint64(j * width + band - j)
        for k in range(np.uint64(top[j]), np.uint64(j)):
            x[k] -= flat[start + k] * x[j]
    return True


@njit(cache=True, nogil=True)
def _mean_or_one(values) -> float:
    mean = values.sum() / len(values)
    return mean if mean != 0.0 else 1.0


@njit(cache=True, nogil=True)
def solve(X, col, first, second, d, hs_point, hs_plane, hs_offset, hs_scale, band, top, tol, max_iter, far, cancel):
    """Levenberg-Marquardt from X on the points with col >= 0 (their unknowns 3 col .. 3 col + 2):
    return (X, residuals: the lengths' then the half-spaces', the trial steps taken). The damping
    is lam (at least LAM_FLOOR) times the mean of J^T J's diagonal, or, once the solve crawls or
    from the start where `far` (a start far from the solution), Marquardt's scaling (the largest
    diagonal seen, at least its mean); a trial whose damped matrix is not positive definite in
    floating point is rejected like one that does not lower the cost. A solve stops at tol, when
    stalled (over STALL_STEPS, or over a short window while far from tol: QUICK_STALL), when
    crawling hopelessly, or when the damping needs to exceed 1e12, and at once when another
    thread sets cancel[0] (its answer is no longer wanted: tuck_fallbacks.first_of)."""
    m, k = len(first), len(hs_point)
    n = 3 * int(col.max() + 1)
    hs_normal = hs_plane / hs_scale  # a half-space row's gradient
    X = X.copy()
    Y = X.copy()
    r, rn = np.empty(m + k), np.empty(m + k)
    D, Dn = np.empty((m, 3)), np.empty((m, 3))
    L, Ln = np.empty(m), np.empty(m)
    A, damped = np.empty((n, band + 1)), np.empty((n, band + 1))
    g, step, row = np.empty(n), np.empty(n), np.empty(band + 1)
    cost = _residuals(X, first, second, d, hs_point, hs_plane, hs_offset, hs_scale, r, D, L)
    lam, nu = 1e-3, 2.0
    checkpoint = cost
    G = np.empty((m, 3))  # the pairs' rows of J at their first ends, at X
    reach = reach_of(top)
    _normal_equations(col, first, second, d, D, L, hs_point, hs_normal, r, band, A, g, G)  # after accepted steps only
    diagonal = _mean_or_one(A[:, band])
    worst = np.abs(r).max()
    scale, scaled = A[:, band].copy(), far
    window, recent = (QUICK_WINDOW_FAR if far else QUICK_WINDOW), cost
    steps = 0
    for it in range(max_iter):
        if worst < tol or cancel[0]:
            break
        if it and it % window == 0:
            if cost > QUICK_STALL * recent and (far or worst > STUCK * tol):
                break  # stalled in a short window, far from tol
            recent = cost
        if it and it % STALL_STEPS == 0:
            if cost > 0.99 * checkpoint:  # stalled: less than 1% better in STALL_STEPS steps
                break
            if scaled and windows_to(tol * tol, cost, checkpoint) * STALL_STEPS > HOPELESS * (max_iter - it):
                break  # crawling far too slowly to reach tol in the steps left
            scaled = scaled or cost > CRAWL * checkpoint
            checkpoint = cost
        for j in range(n):  # damped = A + lam * diag, symmetric positive definite (by element: see crimp_faces)
            for c in range(band + 1):
                damped[j, c] = A[j, c]
        if scaled:
            for j in range(n):
                scale[j] = max(scale[j], A[j, band])
            floor = _mean_or_one(scale)
            for j in range(n):
                damped[j, band] += lam * max(scale[j], floor)
        else:
            for j in range(n):
                damped[j, band] += lam * diagonal
        for j in range(n):
            step[j] = -g[j]
        steps += 1  # a trial step (accepted or not)
        cn = np.inf  # where the damped matrix is not positive definite in floating point: more damping
        if _banded_cholesky_solve(damped, step, band, top, row, reach):
            for p in range(len(col)):  # Y = X + step (their fixed points are the same: never moved)
                if col[p] >= 0:
                    for t in range(3):
                        Y[p, t] = X[p, t] + step[3 * col[p] + t]
            cn = _residuals(Y, first, second, d, hs_point, hs_plane, hs_offset, hs_scale, rn, Dn, Ln)
        if cn < cost:
            Js2 = _predicted_square(col, first, second, G, hs_point, hs_normal, r, step)
            rho = (cost - cn) / max(-(2.0 * (g @ step) + Js2), 1e-300)  # actual / predicted gain
            X, Y, r, rn, D, Dn, L, Ln, cost = Y, X, rn, r, Dn, D, Ln, L, cn
            lam = max(lam * max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3), LAM_FLOOR)
            nu = 2.0
            _normal_equations(col, first, second, d, D, L, hs_point, hs_normal, r, band, A, g, G)
            diagonal = _mean_or_one(A[:, band])
            worst = np.abs(r).max()
        else:
            lam *= nu
            nu *= 2.0
            if lam > 1e12:
                break
    return X, r, steps

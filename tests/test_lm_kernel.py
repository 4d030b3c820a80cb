"""The compiled parts of lm_kernel (the Levenberg-Marquardt steps of the folded form): the banded
Cholesky solve solves every symmetric positive definite banded system as a dense solve does,
within its band or within a narrower envelope, and refuses one that is not positive definite;
the normal equations are J^T J and J^T r of the distance and half-space rows."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from origamifab.origamizer.lm_kernel import _banded_cholesky_solve, _normal_equations, _residuals, reach_of


def _banded(A: np.ndarray, band: int) -> np.ndarray:
    """A's upper band by columns, as lm_kernel keeps it: row j, column band + i - j holds A[i, j]."""
    n = len(A)
    ab = np.zeros((n, band + 1))
    for j in range(n):
        for i in range(max(0, j - band), j + 1):
            ab[j, band + i - j] = A[i, j]
    return ab


def _whole_band(n: int, band: int) -> np.ndarray:
    return np.maximum(np.arange(n) - band, 0)


def _solve(ab: np.ndarray, x: np.ndarray, band: int, top: np.ndarray) -> bool:
    """_banded_cholesky_solve as lm_kernel.solve calls it (its row buffer, its rows' reach)."""
    return _banded_cholesky_solve(ab, x, band, top, np.empty(band + 1), reach_of(top))


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(0, 12), st.integers(0, 2**32 - 1))
def test_the_banded_cholesky_solve_agrees_with_a_dense_solve(n, band, seed):
    band = min(band, n - 1)
    rng = np.random.default_rng(seed)
    B = np.triu(rng.normal(size=(n, n)))
    B -= np.triu(B, band + 1)  # upper triangular with `band` superdiagonals
    B[np.diag_indices(n)] = 1.0 + np.abs(B.diagonal())  # well conditioned
    A = B.T @ B  # symmetric positive definite, within the band
    b = rng.normal(size=n)
    x = b.copy()
    assert _solve(_banded(A, band), x, band, _whole_band(n, band))
    expected = np.linalg.solve(A, b)
    assert np.allclose(x, expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max())


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(0, 12), st.integers(0, 2**32 - 1))
def test_within_an_envelope_the_solve_is_the_whole_bands_to_the_last_bit(n, band, seed):
    """A matrix whose column j is zero above row top[j] (an envelope inside the band, as a
    group's in reverse Cuthill-McKee order): its envelope's solve agrees with a dense solve and,
    bit for bit, with the whole band's (the factor too)."""
    band = min(band, n - 1)
    rng = np.random.default_rng(seed)
    top = np.minimum(np.arange(n), _whole_band(n, band) + rng.integers(0, band + 1, size=n))
    B = rng.normal(size=(n, n)) * (np.arange(n)[:, None] >= top[None, :]) * (np.arange(n)[:, None] <= np.arange(n))
    B[np.diag_indices(n)] = 1.0 + np.abs(B.diagonal())  # upper triangular within the envelope
    A = B.T @ B  # its envelope: column j from min(top[i] for the rows i <= j that reach it)
    top = np.array([int(np.flatnonzero(A[:, j])[0]) for j in range(n)])
    b = rng.normal(size=n)
    x, whole = b.copy(), b.copy()
    factor, whole_factor = _banded(A, band), _banded(A, band)
    assert _solve(factor, x, band, top)
    assert _solve(whole_factor, whole, band, _whole_band(n, band))
    assert np.array_equal(x, whole) and np.array_equal(factor, whole_factor)
    expected = np.linalg.solve(A, b)
    assert np.allclose(x, expected, rtol=1e-8, atol=1e-8 * np.abs(expected).max())


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 30), st.integers(0, 10), st.integers(0, 2**32 - 1))
def test_each_rows_reach_is_its_last_column_in_an_envelope(n, band, seed):
    """reach_of: row j reaches the last column c whose envelope starts at or above it (over the
    whole band: min(band, n - 1 - j))."""
    band = min(band, n - 1)
    top = np.minimum(np.arange(n), _whole_band(n, band) + np.random.default_rng(seed).integers(0, band + 1, size=n))
    expected = [max([c - j for c in range(j + 1, n) if top[c] <= j], default=0) for j in range(n)]
    assert reach_of(top).tolist() == expected
    assert reach_of(_whole_band(n, band)).tolist() == [min(band, n - 1 - j) for j in range(n)]


def test_a_matrix_that_is_not_positive_definite_is_refused():
    A = np.array([[1.0, 2.0, 0.0], [2.0, 1.0, 0.5], [0.0, 0.5, 3.0]])  # eigenvalue -1 in the first two
    assert not _solve(_banded(A, 1), np.ones(3), 1, _whole_band(3, 1))
    assert not _solve(_banded(np.diag([1.0, np.nan]), 0), np.ones(2), 0, _whole_band(2, 0))


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 12), st.integers(1, 30), st.integers(0, 6), st.integers(0, 2**32 - 1))
def test_the_normal_equations_are_those_of_the_jacobian(points, bars, planes, seed):
    """_normal_equations' banded J^T J and J^T r agree with the dense ones made from J (each bar's
    row +-D / (L d) at its free ends, an active half-space's its normal over the scale at its
    point), and G holds each bar's row at its first end."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(points, 3))
    free = rng.random(points) < 0.7
    free[0] = True
    col = np.where(free, np.cumsum(free) - 1, -1)
    ends = np.array([rng.choice(points, 2, replace=False) for _ in range(bars)], dtype=np.int64)
    first, second = np.ascontiguousarray(ends[:, 0]), np.ascontiguousarray(ends[:, 1])
    d = rng.uniform(0.5, 2.0, bars)
    hs_point = rng.choice(np.flatnonzero(free), planes).astype(np.int64)
    hs_plane = rng.normal(size=(planes, 3))
    hs_offset, scale = rng.normal(size=planes), 0.7
    m, n = bars, 3 * int(free.sum())
    r, D, L = np.empty(m + planes), np.empty((m, 3)), np.empty(m)
    _residuals(X, first, second, d, hs_point, hs_plane, hs_offset, scale, r, D, L)
    both = (col[first] >= 0) & (col[second] >= 0)
    band = min(3 * int(np.abs(col[first] - col[second])[both].max(initial=0)) + 2, n - 1)
    ab, g, G = np.empty((n, band + 1)), np.empty(n), np.empty((m, 3))
    _normal_equations(col, first, second, d, D, L, hs_point, hs_plane / scale, r, band, ab, g, G)
    J = np.zeros((m + planes, n))
    row = D / (L * d)[:, None]
    for k in range(m):
        for c, sign in ((col[first[k]], 1.0), (col[second[k]], -1.0)):
            if c >= 0:
                J[k, 3 * c:3 * c + 3] = sign * row[k]
    for h in range(planes):
        if r[m + h] > 0:
            J[m + h, 3 * col[hs_point[h]]:3 * col[hs_point[h]] + 3] = hs_plane[h] / scale
    dense = J.T @ J
    assert np.allclose(G, row, rtol=1e-15, atol=0)
    assert np.allclose(g, J.T @ r, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(J.T @ r).max()))
    for j in range(n):
        for i in range(max(0, j - band), j + 1):
            assert abs(ab[j, band + i - j] - dense[i, j]) <= 1e-12 * max(1.0, np.abs(dense).max())
    assert np.abs(np.triu(dense, band + 1)).max(initial=0) == 0  # nothing outside the band


def _hinge(theta: float, tol: float, max_iter: int = 20000):
    """lm_kernel.solve's arguments for a hinge that must unfold flat: A, B, C fixed, D free with
    |DA| = |DB| = |CA| = |CB| and |DC| = 2, which only the flat unfolded D = (0.5, -1, 0) meets
    (the largest |DC| over D's turns about AB: a degenerate solution, J's row of |DC| vanishing
    there), from D turned up by theta."""
    X = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -np.cos(theta), np.sin(theta)]], dtype=float)
    return (X, np.array([-1, -1, -1, 0]), np.array([3, 3, 3]), np.array([0, 1, 2]),
            np.array([np.sqrt(1.25), np.sqrt(1.25), 2.0]), np.zeros(0, dtype=np.int64), np.zeros((0, 3)),
            np.zeros(0), 1.0, 2, np.zeros(3, dtype=np.int64), tol, max_iter, True, np.zeros(1, dtype=np.bool_))


@settings(max_examples=20, deadline=None)
@given(st.floats(0.05, 1.5), st.sampled_from([1e-7, 1e-10, 1e-12]))
def test_a_hinge_unfolds_flat_to_tol_in_few_steps(theta, tol):
    """Near a degenerate solution the damping floor must not limit the steps: the hinge reaches
    1e-12 in tens of steps (with the floor at 1e-9, as until the twentieth session, it crawled:
    1472 steps from theta = 0.5)."""
    from origamifab.origamizer.lm_kernel import solve

    X, r, steps = solve(*_hinge(theta, tol))
    assert np.abs(r).max() < tol
    assert steps < 120
    assert np.allclose(X[3], [0.5, -1.0, 0.0], atol=5 * np.sqrt(tol))  # |DC| is quadratic in D's turn there


def test_a_trial_that_is_not_positive_definite_is_rejected_not_the_end():
    """A damped matrix that is not positive definite (here NaN lengths: every trial) counts as a
    rejected step, the damping grows, and the solve stops when it would exceed 1e12 (ten trials
    from 1e-3, the factor doubling each time), its start unchanged; until the twentieth session
    the first such trial ended the solve."""
    from origamifab.origamizer.lm_kernel import solve

    args = list(_hinge(0.5, 1e-7))
    args[4] = np.array([np.nan, 1.0, 2.0])
    X, r, steps = solve(*args)
    assert steps == 10
    assert np.array_equal(X, args[0])


def test_a_cancelled_solve_stops_at_its_next_step():
    """A solve whose cancel flag is set (by another thread: tuck_fallbacks.first_of, once an earlier
    choice has its answer) takes no more steps: here none, its start unchanged."""
    from origamifab.origamizer.lm_kernel import solve

    args = list(_hinge(0.5, 1e-12))
    assert solve(*args)[2] > 0
    args[-1] = np.ones(1, dtype=np.bool_)
    X, r, steps = solve(*args)
    assert steps == 0 and np.array_equal(X, args[0])

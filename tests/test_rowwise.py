"""origamizer.rowwise: the row-wise dot products and lengths give np.dot's and np.linalg.norm's
bits, which the array code of the fins, the face planes and the Voronoi triangulation relies on
to make the same patterns as the per-vector code they replaced."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from origamifab.origamizer.rowwise import row_dots, row_lengths


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 3), st.integers(0, 2**32 - 1), st.floats(1e-6, 1e6))
def test_row_dots_and_lengths_are_np_dot_and_norm_bit_for_bit(n, seed, scale):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(200, n)) * scale * rng.uniform(0.001, 1.0, (200, 1))
    b = rng.normal(size=(200, n))
    assert np.array_equal(row_dots(a, b), np.array([np.dot(x, y) for x, y in zip(a, b)]))
    assert np.array_equal(row_lengths(a), np.array([np.linalg.norm(x) for x in a]))

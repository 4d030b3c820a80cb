"""Row-wise dot products and lengths of vectors stacked in arrays, with the sums np.dot makes.

Place in the pipeline: a helper of the folded form's array code (fins, tuck_bounds, voronoi), which
replaced per-vector loops and must give the same bits: numpy's 1-D dot (BLAS) and an elementwise
`(a * b).sum(1)`, einsum or norm(axis=1) round differently; a stack of 1 x n by n x 1 products
makes the sums of the 1-D dot, bit for bit (checked on 200k random 2- and 3-vectors).
"""

from __future__ import annotations

import numpy as np


def row_dots(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(k,) the dot product of each row of a with the same row of b ((k, n) each), as
    np.dot(a[i], b[i]) computes it."""
    return (a[:, None, :] @ b[:, :, None])[:, 0, 0]


def row_lengths(v: np.ndarray) -> np.ndarray:
    """(k,) the length of each row of v, as np.linalg.norm(v[i]) computes it."""
    return np.sqrt(row_dots(v, v))

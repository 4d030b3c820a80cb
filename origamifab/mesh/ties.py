"""Rounding before comparison, so that the choices the pipeline makes between values equal in
exact arithmetic (a symmetric mesh's vertices, faces, cuts and layouts) are the same on every
CPU: their last bits can differ from one machine to another, and a tie broken by them sent the
cut, and with it the whole design, elsewhere (on an AMD machine the 6- and 12-sided cones and a
cylinder no longer folded, where they did on an Intel one: tests/bench/bench_shapes.py).

Place in the pipeline: used by mesh.cut (angle defects, edge costs, the middle face), by
mesh.cut_search (the spread roots) and by origamizer.solve and rotation (a layout's efficiency
and rank, the vertex a failing layout asks to cut through).
"""

from __future__ import annotations

import math

import numpy as np

TIE = 1e-12  # values this close (radians; or this fraction of the values' scale) tie


def rounded(values: np.ndarray, unit: float) -> np.ndarray:
    """`values` rounded to multiples of `unit` (made a power of two, at most `unit`): values that
    differ only by rounding noise tie, and sums of them (path lengths) are exact in any order."""
    step = 2.0 ** math.floor(math.log2(unit)) if unit > 0 else 1.0
    return np.round(values / step) * step


def rounded_value(value: float) -> float:
    """One value rounded to TIE of itself (about 40 significant bits)."""
    if not math.isfinite(value) or value == 0.0:
        return value
    return float(rounded(np.float64(value), TIE * abs(value)))

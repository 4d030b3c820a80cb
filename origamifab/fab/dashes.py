"""Dash patterns and stop-short gaps: turn a merged crease chain into tool-down strokes (plan stage).

Every chain is first broken at the crease intersections it meets (its ends and interior
vertices where three or more creases meet): the tool stays `stop_short` mm away from each
intersection, so crossing scores never weaken a vertex twice. The gap shrinks on a short crease
so that at least half of every crease is still scored. A dashed operation then lays whole dashes
on each piece: n dashes, n = floor((L + off) / (on + off)) and at least one, stretched evenly so
that the piece starts and ends with a dash.
"""

from __future__ import annotations

import numpy as np


def arc_lengths(points: np.ndarray) -> np.ndarray:
    """Cumulative length along a polyline, starting at 0."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(seg)])


def sub_polyline(points: np.ndarray, s: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """The part of a polyline between arc lengths t0 < t1 (its interior vertices kept)."""
    inner = np.nonzero((s > t0) & (s < t1))[0]
    ends = np.interp([t0, t1], s, np.arange(len(s), dtype=float))
    out = [_at(points, ends[0])]
    out.extend(points[i] for i in inner)
    out.append(_at(points, ends[1]))
    return np.array(out)


def _at(points: np.ndarray, u: float) -> np.ndarray:
    i = min(int(np.floor(u)), len(points) - 2)
    f = u - i
    return points[i] * (1.0 - f) + points[i + 1] * f


def pieces(s: np.ndarray, stops: np.ndarray, stop_short: float) -> list[tuple[float, float]]:
    """Arc-length intervals left to score on a chain with arc lengths `s` and intersection flags."""
    if stop_short <= 0:
        return [(0.0, float(s[-1]))]
    cuts = [0] + [i for i in range(1, len(s) - 1) if stops[i]] + [len(s) - 1]
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        length = s[b] - s[a]
        if length <= 0:
            continue
        d = min(stop_short, length / 4.0)
        lo = s[a] + (d if stops[a] else 0.0)
        hi = s[b] - (d if stops[b] else 0.0)
        out.append((lo, hi))
    return out


def dash_interval(lo: float, hi: float, on: float, off: float) -> list[tuple[float, float]]:
    """Dashes on [lo, hi]: whole dashes, the first at lo and the last ending at hi."""
    length = hi - lo
    if on <= 0 or off <= 0 or length <= on:
        return [(lo, hi)]
    n = max(1, int(np.floor((length + off) / (on + off))))
    f = length / (n * on + (n - 1) * off)
    return [(lo + k * (on + off) * f, lo + (k * (on + off) + on) * f) for k in range(n)]


def dash_chain(points: np.ndarray, stops: np.ndarray, on: float, off: float,
               stop_short: float) -> list[np.ndarray]:
    """Tool-down strokes for one chain of points; `stops[i]` marks a crease intersection."""
    s = arc_lengths(points)
    strokes = []
    for lo, hi in pieces(s, stops, stop_short):
        for t0, t1 in dash_interval(lo, hi, on, off):
            if t1 - t0 > 1e-9:
                strokes.append(sub_polyline(points, s, t0, t1))
    return strokes

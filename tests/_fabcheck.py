"""Geometry checks for the fabrication tests, computed from the pattern and the profile alone.

`expected_segments` places a pattern's creases on the bed the way the profile says (the sheet
corner and scale from the job, the view/machine frame change from the bed's axes, and for the
back side the mirror about the sheet's centre line parallel to the flip axis), independently of
the planner's own code. `covered` and `on_creases` compare tool-down segments read back from a
file with those creases.
"""

from __future__ import annotations

import dataclasses

import numpy as np


def solid(machine):
    """The profile with every operation solid and without stop-short (full coverage expected)."""
    ops = {k: dataclasses.replace(op, dash_on=0.0, dash_off=0.0, stop_short=0.0)
           for k, op in machine.operations.items()}
    return dataclasses.replace(machine, operations=ops)


def _view(machine, pts):
    pts = np.array(pts, dtype=float)
    if machine.bed.x_axis == "left":
        pts[..., 0] = machine.bed.width - pts[..., 0]
    if machine.bed.y_axis == "down":
        pts[..., 1] = machine.bed.height - pts[..., 1]
    return pts


def expected_segments(cp, job, machine, edge_ids, side):
    """(k, 2, 2) machine-frame segments of the given pattern edges on `side`."""
    x, y = job.sheet_origin
    w, h = job.sheet_size
    corners = _view(machine, [[x, y], [x + w, y + h]])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    pmin = cp.vertices.min(axis=0)
    seg = (cp.vertices[cp.edges[edge_ids]] - pmin) * job.meta["scale"] + lo
    if side == "back":
        if machine.flip_axis == "y":
            seg[..., 0] = lo[0] + hi[0] - seg[..., 0]
        else:
            seg[..., 1] = lo[1] + hi[1] - seg[..., 1]
    return _view(machine, seg)  # the view/machine change is its own inverse


def point_seg_dist(p: np.ndarray, seg: np.ndarray) -> np.ndarray:
    """Distance of every point (k, 2) to the nearest segment of (m, 2, 2)."""
    a, b = seg[:, 0][None], seg[:, 1][None]
    d = b - a
    t = np.clip(((p[:, None] - a) * d).sum(-1) / np.maximum((d * d).sum(-1), 1e-300), 0, 1)
    q = a + t[..., None] * d
    return np.linalg.norm(p[:, None] - q, axis=-1).min(axis=1)


def samples(seg: np.ndarray, step: float = 0.5, inset: float = 0.0) -> np.ndarray:
    """Points along every segment every `step` mm, `inset` mm from the ends."""
    out = []
    for a, b in seg:
        L = float(np.hypot(*(b - a)))
        if L <= 2 * inset:
            continue
        t = np.linspace(inset / L, 1 - inset / L, max(2, int(L / step) + 1))
        out.append(a + t[:, None] * (b - a))
    return np.concatenate(out) if out else np.zeros((0, 2))


def covered(expected: np.ndarray, drawn: np.ndarray, tol: float) -> float:
    """Largest distance from a point of the expected creases to the drawn segments."""
    pts = samples(expected)
    return float(point_seg_dist(pts, drawn).max()) if len(pts) else 0.0


def on_creases(drawn: np.ndarray, expected: np.ndarray) -> float:
    """Largest distance from a point of the drawn segments to the expected creases."""
    pts = samples(drawn, step=0.5)
    return float(point_seg_dist(pts, expected).max()) if len(pts) else 0.0


def strokes_to_segments(strokes) -> np.ndarray:
    segs = [np.stack([s[:-1], s[1:]], axis=1) for s in strokes if len(s) > 1]
    return np.concatenate(segs) if segs else np.zeros((0, 2, 2))

"""Inputs and geometry checks for the driver, simulator and `cut` tests.

- `pleat_fold(path)`: a small crease pattern (grid of mountain and valley pleats with a diagonal,
  in mm, with faces) written as a .fold file, as any tool could write it.
- `job_segments` / `device_segments`: tool-down geometry as (n, 4) arrays of x0, y0, x1, y1 mm.
- `same_geometry`: every point of one set lies within `tol` of the other set, both ways.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def pleat_fold(path: Path, nx: int = 4, ny: int = 3, step: float = 20.0) -> Path:
    def vid(i, j):
        return j * (nx + 1) + i

    coords = [[i * step, j * step] for j in range(ny + 1) for i in range(nx + 1)]
    edges, assign = [], []
    for j in range(ny + 1):
        for i in range(nx):
            edges.append([vid(i, j), vid(i + 1, j)])
            assign.append("B" if j in (0, ny) else ("M" if j % 2 else "V"))
    for j in range(ny):
        for i in range(nx + 1):
            edges.append([vid(i, j), vid(i, j + 1)])
            assign.append("B" if i in (0, nx) else ("V" if i % 2 else "M"))
    faces = [[vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)] for j in range(ny) for i in range(nx)]
    data = {"file_spec": 1.1, "file_creator": "driver tests", "frame_classes": ["creasePattern"],
            "frame_unit": "mm", "vertices_coords": coords, "edges_vertices": edges,
            "edges_assignment": assign, "faces_vertices": faces}
    path.write_text(json.dumps(data))
    return path


def job_segments(side) -> np.ndarray:
    segs = []
    for p in side.passes:
        for stroke in p.runs():
            s = np.asarray(stroke, dtype=float)
            segs.append(np.hstack([s[:-1], s[1:]]))
    return np.vstack(segs) if segs else np.zeros((0, 4))


def device_segments(rows) -> np.ndarray:
    arr = np.array([r[:4] for r in rows], dtype=float)
    return arr.reshape(-1, 4)


def _samples(segs: np.ndarray, step: float) -> np.ndarray:
    pts = []
    for x0, y0, x1, y1 in segs:
        n = max(1, int(np.ceil(np.hypot(x1 - x0, y1 - y0) / step)))
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        pts.append(np.hstack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)]))
    return np.vstack(pts) if pts else np.zeros((0, 2))


def _distance(points: np.ndarray, segs: np.ndarray, step: float = 0.5) -> np.ndarray:
    """Each point's distance to the nearest of `segs` (x0, y0, x1, y1), exactly: the nearest
    segment has a sample (every `step` along it) within d0 + step / 2 of the point, d0 the
    distance to the nearest sample, so only the segments of the samples that near are measured."""
    from scipy.spatial import cKDTree

    a, b = segs[:, :2], segs[:, 2:]
    n = np.maximum(1, np.ceil(np.hypot(*(b - a).T) / step)).astype(int)
    owner = np.repeat(np.arange(len(segs)), n + 1)
    t = (np.arange(len(owner)) - np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)) / np.repeat(n, n + 1)
    tree = cKDTree(a[owner] + t[:, None] * (b - a)[owner])
    d0, _ = tree.query(points)
    near = tree.query_ball_point(points, d0 + 0.5 * step + 1e-12)
    counts = np.fromiter(map(len, near), dtype=np.int64, count=len(points))
    point = np.repeat(np.arange(len(points)), counts)
    seg = owner[np.concatenate([np.asarray(k, dtype=np.int64) for k in near])] if len(point) else point
    d = b[seg] - a[seg]
    u = np.clip(((points[point] - a[seg]) * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), 1e-18), 0.0, 1.0)
    gap = np.hypot(*(a[seg] + u[:, None] * d - points[point]).T)
    out = np.full(len(points), np.inf)
    np.minimum.at(out, point, gap)
    return out


def same_geometry(planned: np.ndarray, done: np.ndarray, tol: float, step: float = 0.5) -> tuple[float, float]:
    """(worst distance planned->done, worst done->planned), mm."""
    if len(planned) == 0 or len(done) == 0:
        return (np.inf, np.inf) if len(planned) != len(done) else (0.0, 0.0)
    return (float(_distance(_samples(planned, step), done).max()),
            float(_distance(_samples(done, step), planned).max()))


def resumed_run_burned_the_job(fold: Path, first: str, second: str, tol: float = 0.01) -> bool:
    """Whether the simulated GRBL devices `first` (a run stopped part-way) and `second` (its
    resume) burned, between them, the one-sided grbl-laser job of `fold`, within tol mm."""
    import origamifab.drivers.sim as sim
    from origamifab.fab.machine import get_machine
    from origamifab.fab.plan import plan
    from origamifab.fab.source import load_pattern

    d1, d2 = sim.device(first), sim.device(second)
    d1.finish()
    d2.finish()
    job = plan(load_pattern(fold), get_machine("grbl-laser"), sides="one")
    done = device_segments(d1.burns + d2.burns)
    return max(same_geometry(job_segments(job.sides[0]), done, tol)) <= tol

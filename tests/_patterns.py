"""Crease patterns as other tools write them (FOLD dicts), for the fabrication tests.

- `square_twist`: the classic square twist on a 4 x 4 grid, scaled to a unit square, frame_unit
  "unit" and no faces (as many tools export it).
- `miura`: a Miura-ori sheet of parallelogram panels in mm with faces; its outline zigzags, so
  it is not a rectangle.
- `waterbomb`: the waterbomb base (diagonals valley, midlines mountain) in mm, with faces.
- `random_delaunay`: an irregular pattern (Delaunay triangulation of random points in a square,
  random M/V, the square's sides B) in mm, with faces; any size.
"""

from __future__ import annotations

import json
from pathlib import Path


def square_twist() -> dict:
    v = [(0, 0), (4, 0), (4, 4), (0, 4),            # 0-3 sheet corners
         (2, 1), (3, 2), (2, 3), (1, 2),            # 4-7 central square
         (2, 0), (4, 1), (4, 2), (3, 4), (2, 4), (0, 3), (0, 2), (1, 0)]  # 8-15 pleat ends
    edges, assign = [], []

    def add(a, b, t):
        edges.append([a, b])
        assign.append(t)

    for k in range(4):
        add(4 + k, 4 + (k + 1) % 4, "M")
    # corner k emits its "first" ray (valley) and "second" ray (mountain); the rays of
    # neighbouring corners pair up into pleats
    rays = {4: (8, 9), 5: (10, 11), 6: (12, 13), 7: (14, 15)}
    for c, (first, second) in rays.items():
        add(c, first, "V")
        add(c, second, "M")
    boundary = [0, 15, 8, 1, 9, 10, 2, 11, 12, 3, 13, 14]
    for a, b in zip(boundary, boundary[1:] + boundary[:1]):
        add(a, b, "B")
    return {
        "file_spec": 1.1, "file_creator": "hand-made test file", "frame_classes": ["creasePattern"],
        "frame_unit": "unit",
        "vertices_coords": [[x / 4, y / 4] for x, y in v],
        "edges_vertices": edges, "edges_assignment": assign,
    }


def miura(nx: int = 6, ny: int = 5, a: float = 20.0, b: float = 15.0, shift: float = 5.0) -> dict:
    def vid(i, j):
        return j * (nx + 1) + i

    coords = [[i * a + (j % 2) * shift, j * b] for j in range(ny + 1) for i in range(nx + 1)]
    edges, assign = [], []
    for j in range(ny + 1):
        for i in range(nx):
            edges.append([vid(i, j), vid(i + 1, j)])
            assign.append("B" if j in (0, ny) else ("M" if (i + j) % 2 == 0 else "V"))
    for j in range(ny):
        for i in range(nx + 1):
            edges.append([vid(i, j), vid(i, j + 1)])
            assign.append("B" if i in (0, nx) else ("M" if i % 2 == 0 else "V"))
    faces = [[vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)]
             for j in range(ny) for i in range(nx)]
    return {
        "file_spec": 1.1, "file_creator": "hand-made test file", "frame_classes": ["creasePattern"],
        "frame_unit": "mm", "vertices_coords": coords, "edges_vertices": edges,
        "edges_assignment": assign, "faces_vertices": faces,
    }


def waterbomb(size: float = 150.0) -> dict:
    h = size / 2
    coords = [[0, 0], [h, 0], [size, 0], [size, h], [size, size], [h, size], [0, size], [0, h], [h, h]]
    ring = list(range(8))
    edges = [[a, b] for a, b in zip(ring, ring[1:] + ring[:1])]
    assign = ["B"] * 8
    for k in ring:
        edges.append([8, k])
        assign.append("V" if k % 2 == 0 else "M")
    faces = [[ring[k], ring[(k + 1) % 8], 8] for k in range(8)]
    return {
        "file_spec": 1.1, "file_creator": "hand-made test file", "frame_classes": ["creasePattern"],
        "frame_unit": "mm", "vertices_coords": coords, "edges_vertices": edges,
        "edges_assignment": assign, "faces_vertices": faces,
    }


def random_delaunay(n: int = 260, size: float = 300.0, seed: int = 7) -> dict:
    import numpy as np
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(seed)
    corners = np.array([[0, 0], [size, 0], [size, size], [0, size]], float)
    k = max(2, n // 30)
    u = lambda: rng.uniform(0, size, k)  # noqa: E731
    side = np.concatenate([np.c_[u(), np.zeros(k)], np.c_[u(), np.full(k, size)],
                           np.c_[np.zeros(k), u()], np.c_[np.full(k, size), u()]])
    pts = np.concatenate([corners, side, rng.uniform(0.02 * size, 0.98 * size, (n, 2))])
    tri = Delaunay(pts)
    edges = sorted({(int(min(a, b)), int(max(a, b))) for t in tri.simplices
                    for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))})

    def border(a, b):
        pa, pb = pts[a], pts[b]
        return any(abs(pa[i] - c) < 1e-9 and abs(pb[i] - c) < 1e-9 for i in (0, 1) for c in (0.0, size))

    assign = ["B" if border(a, b) else ("M" if rng.random() < 0.5 else "V") for a, b in edges]
    faces = [[int(v) for v in t] for t in tri.simplices]
    return {
        "file_spec": 1.1, "file_creator": "random test pattern", "frame_classes": ["creasePattern"],
        "frame_unit": "mm", "vertices_coords": pts.tolist(), "edges_vertices": [list(e) for e in edges],
        "edges_assignment": assign, "faces_vertices": faces,
    }


def write(data: dict, path: Path) -> Path:
    path.write_text(json.dumps(data))
    return path

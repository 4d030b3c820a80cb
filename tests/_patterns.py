"""Crease patterns as other tools write them (FOLD dicts), for the fabrication tests.

- `square_twist`: the classic square twist on a 4 x 4 grid, scaled to a unit square, frame_unit
  "unit" and no faces (as many tools export it).
- `miura`: a Miura-ori sheet of parallelogram panels in mm with faces; its outline zigzags, so
  it is not a rectangle.
- `waterbomb`: the waterbomb base (diagonals valley, midlines mountain) in mm, with faces.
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


def write(data: dict, path: Path) -> Path:
    path.write_text(json.dumps(data))
    return path

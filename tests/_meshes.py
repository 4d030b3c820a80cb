"""Small meshes with known topology, built in code, shared by the mesh-stage tests."""

from __future__ import annotations

import numpy as np

from origamifab.mesh.polymesh import PolyMesh


def tetrahedron() -> PolyMesh:
    v = [(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)]
    f = [(0, 1, 2), (0, 2, 3), (0, 3, 1), (1, 3, 2)]
    return PolyMesh(np.array(v, float), f, name="tetrahedron")


def cube() -> PolyMesh:
    return voxels({(0, 0, 0)}, name="cube")


def grid(nx: int, ny: int, holes: set[tuple[int, int]] = frozenset(), z=None) -> PolyMesh:
    """A flat (or z(x, y)) nx x ny quad grid in the xy plane, faces counter-clockwise from +z,
    with the cells in `holes` left out (unused vertices are kept out too)."""
    index: dict[tuple[int, int], int] = {}
    faces = []
    for i in range(nx):
        for j in range(ny):
            if (i, j) in holes:
                continue
            corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
            faces.append(tuple(index.setdefault(c, len(index)) for c in corners))
    pts = np.array([(x, y, 0.0 if z is None else z(x, y)) for (x, y) in index], float)
    return PolyMesh(pts, faces, name=f"grid{nx}x{ny}")


def voxels(cells: set[tuple[int, int, int]], name: str = "voxels") -> PolyMesh:
    """The outward-oriented quad surface of a union of unit cubes (manifold when no two cubes
    meet only along an edge or at a corner)."""
    index: dict[tuple[int, int, int], int] = {}
    faces = []
    # For each axis and direction: the face's 4 corners counter-clockwise seen from outside.
    quads = {
        (0, -1): [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)],
        (0, 1): [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)],
        (1, -1): [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)],
        (1, 1): [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],
        (2, -1): [(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)],
        (2, 1): [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
    }
    for cell in sorted(cells):
        for (axis, sign), corners in quads.items():
            nb = list(cell)
            nb[axis] += sign
            if tuple(nb) in cells:
                continue
            face = []
            for c in corners:
                p = (cell[0] + c[0], cell[1] + c[1], cell[2] + c[2])
                face.append(index.setdefault(p, len(index)))
            faces.append(tuple(face))
    return PolyMesh(np.array(list(index), float), faces, name=name)


def ring(nx: int, ny: int, holes: list[tuple[int, int]]) -> PolyMesh:
    """A one-voxel-thick nx x ny slab with the given columns removed: genus len(holes)."""
    cells = {(i, j, 0) for i in range(nx) for j in range(ny) if (i, j) not in holes}
    return voxels(cells, name=f"slab-{len(holes)}-holes")


def torus(n: int = 8, m: int = 6, big: float = 3.0, small: float = 1.0) -> PolyMesh:
    """A quad torus of revolution (n around the axis, m around the tube), outward."""
    a = np.arange(n) * 2 * np.pi / n
    b = np.arange(m) * 2 * np.pi / m
    A, B = np.meshgrid(a, b, indexing="ij")
    rad = big + small * np.cos(B)
    pts = np.stack([rad * np.cos(A), rad * np.sin(A), small * np.sin(B)], axis=-1).reshape(-1, 3)
    faces = [
        (i * m + j, ((i + 1) % n) * m + j, ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m)
        for i in range(n)
        for j in range(m)
    ]
    return PolyMesh(pts, faces, name="torus")


def obj_text(vertices, faces) -> str:
    """An OBJ file's text for 0-based faces."""
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in np.asarray(vertices, float).tolist()]
    lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


def moebius(n: int = 7, width: float = 0.3) -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """A Moebius band of n quads: vertex 2i is the top, 2i+1 the bottom of rung i."""
    pts = []
    for i in range(n):
        a = 2 * np.pi * i / n
        b = a / 2
        centre = np.array([np.cos(a), np.sin(a), 0.0])
        across = np.cos(b) * centre + np.sin(b) * np.array([0.0, 0.0, 1.0])
        pts += [centre + width * across, centre - width * across]
    faces = [(2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1) for i in range(n - 1)]
    faces.append((2 * n - 2, 1, 0, 2 * n - 1))  # rung n is rung 0 turned over
    return np.array(pts), faces


def _pinched_strip() -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """A strip of 4 quads bent so that its two ends touch at one corner (vertex 0)."""
    m = grid(4, 1)
    pts = m.vertices.copy()
    end = int(np.flatnonzero((pts[:, 0] == 4) & (pts[:, 1] == 0))[0])
    faces = [tuple(0 if i == end else i for i in f) for f in m.faces]
    pts[:, 2] = np.sin(pts[:, 0] * np.pi / 4)  # keeps the quads planar (z depends on x only)
    return pts, faces


_T3 = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]

# name -> (OBJ text, regex the one-line message must match)
BROKEN_OBJ: dict[str, tuple[str, str]] = {
    "no-faces": ("v 0 0 0\nv 1 0 0\n", r"no faces"),
    "non-finite": (obj_text([(0, 0, 0), (1, float("nan"), 0), (0, 1, 0)], [(0, 1, 2)]),
                   r"vertex 1 has a non-finite coordinate"),
    "infinite": (obj_text([(0, 0, 0), (1, 0, 0), (0, float("inf"), 0)], [(0, 1, 2)]),
                 r"vertex 2 has a non-finite coordinate"),
    "two-distinct": (obj_text(_T3 + [(1, 1, 0)], [(0, 1, 2), (1, 3, 3, 3)]),
                     r"face 1 has only 2 distinct vertices \(1, 3, 3, 3\)"),
    "revisits-vertex": (obj_text(_T3 + [(1, 1, 0)], [(0, 1, 2, 1, 3)]), r"face 0 visits vertex 1 twice"),
    "zero-area": (obj_text([(0, 0, 0), (1, 0, 0), (2, 0, 0)], [(0, 1, 2)]), r"face 0 has zero area"),
    "duplicate": (obj_text(_T3 + [(0, 0, 1)], [(0, 1, 2), (0, 1, 3), (2, 1, 0)]),
                  r"faces 0 and 2 use the same vertices"),
    "components": (obj_text(_T3 + [(5, 0, 0), (6, 0, 0), (5, 1, 0), (6, 1, 0)], [(0, 1, 2), (3, 4, 6, 5)]),
                   r"2 separate pieces \(connected components\) of 1, 1 faces; keep one with --component"),
    "non-manifold-edge": (obj_text(_T3 + [(0, 0, 1), (0, 0, -1)], [(0, 1, 2), (1, 0, 3), (0, 1, 4)]),
                          r"edge \(0, 1\) is shared by 3 faces \(0, 1, 2\)"),
    "non-manifold-vertex": (obj_text(*_pinched_strip()), r"vertex 0 joins 2 separate fans of faces"),
    "non-orientable": (obj_text(*moebius()), r"not orientable"),
    "self-crossing": (obj_text([(0, 0, 0), (2, 2, 0), (2, 0, 0), (0, 1, 0)], [(0, 1, 2, 3)]),
                      r"face 0 \(0, 1, 2, 3\) crosses or touches itself"),
    "bad-index": ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", r"face 0 refers to vertex 3"),
    "bad-number": ("v 0 0 zero\n", r"line 1: vertex coordinates"),
}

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

"""Disk-shaped meshes built in code for the solver tests (height fields, fans, quads)."""

from __future__ import annotations

import numpy as np

from origamifab.mesh.disk import Disk
from origamifab.mesh.polymesh import PolyMesh
from origamifab.mesh.topology import Topology


def as_disk(mesh: PolyMesh, root_face: int = 0) -> Disk:
    """A disk-shaped mesh's Disk is itself (vertex_origin = identity, no cuts)."""
    loops = Topology(mesh).boundary_loops
    assert len(loops) == 1, "not a disk"
    return Disk(mesh=mesh, vertices=mesh.vertices, faces=mesh.faces,
                vertex_origin=np.arange(mesh.n_vertices), cut_edges=(), root_face=root_face,
                boundary=loops[0])


def height_grid(nx: int, ny: int, z=lambda x, y: 0.0, quads: bool = False, seed_flip=None,
                name: str = "height") -> PolyMesh:
    """An nx x ny grid over [0, nx] x [0, ny] lifted by z(x, y); quads or triangles
    (diagonals alternating, or chosen by the boolean array seed_flip[i, j])."""
    idx = lambda i, j: i * (ny + 1) + j
    pts = np.array([(x, y, z(x, y)) for x in range(nx + 1) for y in range(ny + 1)], float)
    faces = []
    for i in range(nx):
        for j in range(ny):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            if quads:
                faces.append((a, b, c, d))
                continue
            flip = (i + j) % 2 == 0 if seed_flip is None else bool(seed_flip[i, j])
            faces += [(a, b, c), (a, c, d)] if flip else [(a, b, d), (b, c, d)]
    return PolyMesh(pts, faces, name=name)


def pyramid_fan(n: int = 6, height: float = 0.8, radius: float = 1.0) -> PolyMesh:
    """n triangles around an apex (a cone): one interior vertex with positive Gauss area."""
    ang = np.arange(n) * 2 * np.pi / n
    pts = np.vstack([[0, 0, height], np.stack([radius * np.cos(ang), radius * np.sin(ang), np.zeros(n)], 1)])
    faces = [(0, 1 + k, 1 + (k + 1) % n) for k in range(n)]
    return PolyMesh(pts, faces, name=f"fan{n}")


def open_tetrahedron() -> PolyMesh:
    """A tetrahedron without its base: three triangles around the apex."""
    pts = np.array([[0, 0, 1.0], [1, 0, 0], [-0.5, 0.866, 0], [-0.5, -0.866, 0]])
    return PolyMesh(pts, [(0, 1, 2), (0, 2, 3), (0, 3, 1)], name="open-tetrahedron")


def open_cube() -> PolyMesh:
    """A unit cube without its bottom: five quads, four vertices of negative... of positive curvature."""
    v = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
    f = [(4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    return PolyMesh(np.array(v, float), f, name="open-cube")

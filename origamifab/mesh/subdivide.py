"""Subdivision: a PolyMesh -> the same surface with every face split into smaller ones (`design
--subdivide N`), for a mesh too coarse for its thickness (where the edge tucks are wider than the
tuck proxy allows, design says to split the faces).

Place in the pipeline: between `load` and `cut`. The shape does not change: every new vertex lies
on the face or edge it comes from. A triangle becomes N x N triangles (the grid of its barycentric
coordinates i/N, j/N), a convex quad an N x N grid of quads (its bilinear coordinates: a planar
quad's grid points stay in its plane), any other convex face a fan of triangles from its
centroid and any other face its triangles by ear clipping, each split N x N. Every edge is split
into N equal pieces, the same for the two faces beside it, so the result is a mesh of the same
topology, orientation and boundary. The original vertices keep their indices; the new ones
follow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .polymesh import PolyMesh


@dataclass(frozen=True)
class Subdivision:
    """The subdivided mesh (each face's face_origin that of the face it is part of), with where
    each original edge went (to map cut edges given for the original mesh)."""

    mesh: PolyMesh
    n: int
    along: dict[tuple[int, int], list[int]]  # original edge (i < j) -> its vertices from i to j

    def edge_pieces(self, i: int, j: int) -> list[tuple[int, int]]:
        """The new edges along original edge i-j, from i to j; [(i, j)] where it is no edge."""
        chain = self.along.get((min(i, j), max(i, j)))
        if chain is None:
            return [(i, j)]
        chain = chain if i < j else chain[::-1]
        return list(zip(chain, chain[1:]))


def subdivided(mesh: PolyMesh, n: int) -> Subdivision:
    """`mesh` with every face split n x n (see the module docstring); n = 1 leaves it as it is."""
    if n < 1:
        raise ValueError("subdivide into n x n with n >= 1")
    V = [tuple(p) for p in mesh.vertices.tolist()]
    along: dict[tuple[int, int], list[int]] = {}
    inner: dict[tuple[int, int], list[int]] = {}  # the same for the diagonals of ear-clipped faces

    def point(p: np.ndarray) -> int:
        V.append(tuple(float(x) for x in p))
        return len(V) - 1

    def edge_points(a: int, b: int, chains: dict = along) -> list[int]:
        """The n + 1 vertices from a to b along edge a-b (made once, shared by its faces)."""
        key = (min(a, b), max(a, b))
        if key not in chains:
            lo, hi = np.asarray(V[key[0]]), np.asarray(V[key[1]])
            chains[key] = [key[0], *(point(lo + (k / n) * (hi - lo)) for k in range(1, n)), key[1]]
        chain = chains[key]
        return chain if a == key[0] else chain[::-1]

    def side_points(a: int, b: int) -> list[int]:  # a side of an ear: a mesh edge or a diagonal
        return edge_points(a, b, along if (min(a, b), max(a, b)) in mesh.edge_index else inner)

    faces: list[tuple[int, ...]] = []
    origin: list[int] = []
    for f, face in enumerate(mesh.faces):
        if n == 1:
            pieces = [face]
        elif len(face) == 3:
            pieces = _triangle(face, edge_points, point, V, n)
        elif len(face) == 4 and _convex(np.asarray([V[v] for v in face])):
            pieces = _quad(face, edge_points, point, V, n)
        elif not _convex(np.asarray([V[v] for v in face])):
            pieces = [p for ear in _ears(face, mesh.vertices) for p in _triangle(ear, side_points, point, V, n)]
        else:
            centre = point(np.mean([V[v] for v in face], axis=0))
            spokes = {v: _spoke(centre, v, point, V, n) for v in face}
            pieces = []
            for a, b in zip(face, face[1:] + face[:1]):
                pieces += _triangle((centre, a, b), edge_points, point, V, n, spokes)
        faces += pieces
        origin += [mesh.file_face(f)] * len(pieces)
    out = PolyMesh(np.array(V), tuple(faces), name=mesh.name, warnings=mesh.warnings,
                   face_origin=None if n == 1 and mesh.face_origin is None else tuple(origin))
    return Subdivision(out, n, along)


def _convex(corners: np.ndarray) -> bool:
    """Whether a planar polygon's corners turn the same way all round or go straight on (a convex
    polygon; a straight corner is a vertex on a side, as a T-junction leaves)."""
    sides = np.roll(corners, -1, axis=0) - corners
    turns = np.cross(sides, np.roll(sides, -1, axis=0))
    normal = turns.sum(axis=0)
    return bool((turns @ normal >= -1e-12 * np.linalg.norm(turns, axis=1) * np.linalg.norm(normal)).all())


def _ears(face: tuple[int, ...], V: np.ndarray) -> list[tuple[int, int, int]]:
    """A planar polygon's triangles by ear clipping, each counter-clockwise like the face."""
    corners = V[list(face)]
    normal = np.cross(np.roll(corners, -1, axis=0) - corners, np.roll(corners, -2, axis=0) - corners).sum(axis=0)
    left = list(face)
    out = []

    def turn(a: int, b: int, c: int) -> float:
        return float(np.cross(V[b] - V[a], V[c] - V[b]) @ normal)

    def inside(p: int, a: int, b: int, c: int) -> bool:
        return turn(a, b, p) >= 0 and turn(b, c, p) >= 0 and turn(c, a, p) >= 0

    while len(left) > 3:
        for k in range(len(left)):
            a, b, c = left[k - 1], left[k], left[(k + 1) % len(left)]
            if turn(a, b, c) > 0 and not any(inside(p, a, b, c) for p in left if p not in (a, b, c)):
                out.append((a, b, c))
                left.pop(k)
                break
        else:
            raise ValueError(f"face {face} is not a simple planar polygon: it cannot be split")
    return out + [tuple(left)]


def _spoke(centre: int, v: int, point, V: list, n: int) -> list[int]:
    """The n + 1 vertices from a fan's centre to its corner v (a fan's inner edge)."""
    c, p = np.asarray(V[centre]), np.asarray(V[v])
    return [centre, *(point(c + (k / n) * (p - c)) for k in range(1, n)), v]


def _triangle(face, edge_points, point, V: list, n: int, spokes: dict | None = None) -> list[tuple[int, ...]]:
    """Triangle (a, b, c) as n x n triangles; grid vertex (i, j) at a + i/n (b - a) + j/n (c - a).
    With spokes (a fan's centre a), its sides a-b and c-a are the fan's inner edges."""
    a, b, c = face
    ab = spokes[b] if spokes else edge_points(a, b)
    ac = spokes[c] if spokes else edge_points(a, c)
    bc = edge_points(b, c)
    A, B, C = (np.asarray(V[v]) for v in (a, b, c))
    grid: dict[tuple[int, int], int] = {}
    for i in range(n + 1):
        for j in range(n + 1 - i):
            if j == 0:
                grid[i, j] = ab[i]
            elif i == 0:
                grid[i, j] = ac[j]
            elif i + j == n:
                grid[i, j] = bc[j]
            else:
                grid[i, j] = point(A + (i / n) * (B - A) + (j / n) * (C - A))
    out = []
    for i in range(n):
        for j in range(n - i):
            out.append((grid[i, j], grid[i + 1, j], grid[i, j + 1]))
            if i + j + 1 < n:
                out.append((grid[i + 1, j], grid[i + 1, j + 1], grid[i, j + 1]))
    return out


def _quad(face, edge_points, point, V: list, n: int) -> list[tuple[int, ...]]:
    """Convex quad (a, b, c, d) as n x n quads; grid vertex (i, j) at its bilinear coordinates
    (i/n along a-b, j/n along a-d)."""
    a, b, c, d = face
    ab, dc, ad, bc = edge_points(a, b), edge_points(d, c), edge_points(a, d), edge_points(b, c)
    A, B, C, D = (np.asarray(V[v]) for v in face)
    grid: dict[tuple[int, int], int] = {}
    for i in range(n + 1):
        for j in range(n + 1):
            if j == 0:
                grid[i, j] = ab[i]
            elif j == n:
                grid[i, j] = dc[i]
            elif i == 0:
                grid[i, j] = ad[j]
            elif i == n:
                grid[i, j] = bc[j]
            else:
                u, v = i / n, j / n
                grid[i, j] = point((1 - u) * (1 - v) * A + u * (1 - v) * B + u * v * C + (1 - u) * v * D)
    return [(grid[i, j], grid[i + 1, j], grid[i + 1, j + 1], grid[i, j + 1]) for i in range(n) for j in range(n)]

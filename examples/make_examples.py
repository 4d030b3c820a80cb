"""Generate the example meshes in this folder (all but bunny.obj, see make_bunny.py).

    python examples/make_examples.py [OUTPUT_FOLDER]

Every polygon is exactly planar (up to floating point): the method maps polygons flat onto the
sheet, so the examples keep quads quads. The two height fields are translational surfaces
z = f(x) + g(y) over a regular grid, the only height fields over a regular grid whose quads are
all planar (a grid quad is planar exactly when z00 + z11 = z10 + z01); the torus is a surface of
revolution of a hexagon, whose quads are isosceles trapezoids. Faces are counter-clockwise seen
from outside (from above for the height fields).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

Vertex = tuple[float, float, float]
Face = tuple[int, ...]


def write_obj(path: Path, comment: str, vertices: list[Vertex], faces: list[Face]) -> None:
    """Write an OBJ file (1-based indices), atomically."""
    lines = [f"# {line}" for line in comment.splitlines()]
    lines += [f"v {x:.10g} {y:.10g} {z:.10g}" for x, y, z in vertices]
    lines += ["f " + " ".join(str(i + 1) for i in face) for face in faces]
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


def height_field(n: int, spacing: float, f, g) -> tuple[list[Vertex], list[Face]]:
    """An n x n quad grid centred on the origin with z = f(x) + g(y)."""
    half = n * spacing / 2
    coords = [i * spacing - half for i in range(n + 1)]
    vertices = [(x, y, f(x) + g(y)) for y in coords for x in coords]
    faces = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            faces.append((a, a + 1, a + n + 2, a + n + 1))
    return vertices, faces


def bump() -> tuple[list[Vertex], list[Face]]:
    """8 x 8 quads, 1 unit apart: z = h (G(x) + G(y)), G a Gaussian of width 1.5."""
    gauss = lambda t: 1.5 * math.exp(-(t * t) / (2 * 1.5**2))  # noqa: E731
    return height_field(8, 1.0, gauss, gauss)


def saddle() -> tuple[list[Vertex], list[Face]]:
    """8 x 8 quads, 1 unit apart: z = (x^2 - y^2) / 8, a hyperbolic paraboloid."""
    return height_field(8, 1.0, lambda x: x * x / 8, lambda y: -y * y / 8)


def cube() -> tuple[list[Vertex], list[Face]]:
    """Six square faces, edge 2, centred on the origin."""
    vertices = [(x, y, z) for z in (-1.0, 1.0) for y in (-1.0, 1.0) for x in (-1.0, 1.0)]
    faces = [
        (0, 2, 3, 1),  # bottom, z = -1
        (4, 5, 7, 6),  # top
        (0, 1, 5, 4),  # y = -1
        (2, 6, 7, 3),  # y = +1
        (0, 4, 6, 2),  # x = -1
        (1, 3, 7, 5),  # x = +1
    ]
    return vertices, faces


def octahedron() -> tuple[list[Vertex], list[Face]]:
    """Eight triangles, vertices at distance 1 on the axes."""
    vertices = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)]
    faces = [(k, (k + 1) % 4, 4) for k in range(4)] + [((k + 1) % 4, k, 5) for k in range(4)]
    return vertices, faces


def torus(around: int = 8, tube: int = 6, big: float = 2.0, small: float = 0.8) -> tuple[list[Vertex], list[Face]]:
    """A hexagon (circumradius `small`) swept around the z axis in `around` steps."""
    vertices = []
    for i in range(around):
        a = 2 * math.pi * i / around
        for j in range(tube):
            b = 2 * math.pi * j / tube
            r = big + small * math.cos(b)
            vertices.append((r * math.cos(a), r * math.sin(a), small * math.sin(b)))
    faces = []
    for i in range(around):
        for j in range(tube):
            i1, j1 = (i + 1) % around, (j + 1) % tube
            faces.append((i * tube + j, i1 * tube + j, i1 * tube + j1, i * tube + j1))
    return vertices, faces


def double_torus() -> tuple[list[Vertex], list[Face]]:
    """Genus 2: a slab one unit thick over 3 x 5 unit cells with cells (1, 1) and (1, 3) left out,
    each square face cut into two triangles from its first corner, smoothed by one step of Loop
    subdivision (trimesh's), its coordinates rounded to 8 decimals. The layout the cut search
    finds is sensitive to the last digits: with these, design --fold exact folds its first
    layout; unrounded (3e-9 away), the first puts 80 tuck points outside the solid, and the design
    folds the wider search's best instead (in twice the time)."""
    import numpy as np
    import trimesh

    cells = [(i, j) for i in range(3) for j in range(5) if (i, j) not in ((1, 1), (1, 3))]
    index: dict[tuple[int, int, int], int] = {}
    triangles = []
    for i, j in cells:
        cell = (i + 1, j + 1, 1)  # (the slab from (1, 1, 1) to (4, 6, 2))
        for axis in range(3):
            for sign in (-1, 1):
                beside = list(cell)
                beside[axis] += sign
                if axis < 2 and (beside[0] - 1, beside[1] - 1) in cells:
                    continue
                a, b = [k for k in range(3) if k != axis]
                base = list(cell)
                base[axis] += sign > 0
                corners = []
                for da, db in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = list(base)
                    p[a] += da
                    p[b] += db
                    corners.append((p[0], p[1], p[2]))
                if ((a, b, axis) in ((0, 1, 2), (1, 2, 0), (2, 0, 1))) != (sign > 0):
                    corners.reverse()  # counter-clockwise seen from outside
                corners = [index.setdefault(p, len(index)) for p in corners]
                triangles += [(corners[0], corners[1], corners[2]), (corners[0], corners[2], corners[3])]
    smooth = trimesh.Trimesh(*trimesh.remesh.subdivide_loop(np.array(list(index), float), np.array(triangles)))
    vertices = [tuple(round(float(c), 8) for c in v) for v in smooth.vertices]  # see the docstring
    return vertices, [tuple(int(i) for i in f) for f in smooth.faces]


EXAMPLES = {
    "bump.obj": ("8x8-quad translational Gaussian bump z = 1.5 (G(x) + G(y)), planar quads", bump),
    "saddle.obj": ("8x8-quad saddle z = (x^2 - y^2) / 8, planar quads", saddle),
    "cube.obj": ("cube of six quads, edge 2", cube),
    "octahedron.obj": ("regular octahedron, eight triangles", octahedron),
    "torus.obj": ("quad torus: a hexagon swept around the z axis in 8 steps (48 planar quads)", torus),
    "double_torus.obj": ("double torus: a 3 x 5 slab with two holes, triangulated, one step of Loop "
                         "subdivision (400 triangles)", double_torus),
}


def main(argv: list[str]) -> int:
    folder = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parent
    for name, (description, build) in EXAMPLES.items():
        vertices, faces = build()
        write_obj(folder / name, f"origamifab example: {description}\ngenerated by examples/make_examples.py", vertices, faces)
        print(f"{name}: {len(vertices)} vertices, {len(faces)} faces")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

"""The PolyMesh type: the output of `load` and the input of `cut` (DESIGN.md, Stages).

Vertices are float64 (n, 3); faces are tuples of vertex indices, counter-clockwise seen from
outside, polygons kept as polygons (no triangulation on load).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class PolyMesh:
    """A polygon mesh: float64 vertex coordinates and faces as vertex-index tuples."""

    vertices: np.ndarray
    faces: tuple[tuple[int, ...], ...]
    name: str = ""
    warnings: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        verts = np.ascontiguousarray(self.vertices, dtype=np.float64).reshape(-1, 3)
        verts.setflags(write=False)
        object.__setattr__(self, "vertices", verts)
        object.__setattr__(self, "faces", tuple(tuple(int(i) for i in f) for f in self.faces))

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

"""The PolyMesh type: the output of `load` and the input of `cut` (DESIGN.md, Stages).

Vertices are float64 (n, 3); faces are tuples of vertex indices, counter-clockwise seen from
outside, polygons kept as polygons (no triangulation on load).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class PolyMesh:
    """A polygon mesh: float64 vertex coordinates and faces as vertex-index tuples."""

    vertices: np.ndarray
    faces: tuple[tuple[int, ...], ...]
    name: str = ""
    warnings: tuple[str, ...] = field(default=(), compare=False)
    # For each face, the index of the face of the input file it comes from (validate splits
    # non-planar polygons and may keep one component); None when face k is the file's face k.
    face_origin: tuple[int, ...] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        verts = np.ascontiguousarray(self.vertices, dtype=np.float64).reshape(-1, 3)
        verts.setflags(write=False)
        object.__setattr__(self, "vertices", verts)
        object.__setattr__(self, "faces", tuple(tuple(int(i) for i in f) for f in self.faces))
        if self.face_origin is not None:
            origin = tuple(int(k) for k in self.face_origin)
            if len(origin) != len(self.faces):
                raise ValueError("face_origin needs one entry per face")
            object.__setattr__(self, "face_origin", origin)

    def file_face(self, f: int) -> int:
        """The index, in the input file, of the face that face f comes from."""
        return f if self.face_origin is None else self.face_origin[f]

    def reversed(self) -> "PolyMesh":
        """The mesh with every face's orientation reversed (its normals point the other way)."""
        return replace(self, faces=tuple(tuple(reversed(f)) for f in self.faces))

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @cached_property
    def edges(self) -> np.ndarray:
        """(m, 2) undirected edges (i < j), numbered in order of first appearance when walking the
        faces in file order and each face's sides in order. This numbering is the one used
        everywhere an edge index is stored (e.g. faces_origamifab:element of an edge tuck)."""
        seen: dict[tuple[int, int], int] = {}
        for face in self.faces:
            for a, b in zip(face, face[1:] + face[:1]):
                seen.setdefault((a, b) if a < b else (b, a), len(seen))
        return np.array(list(seen), dtype=np.int64).reshape(-1, 2)

    @cached_property
    def edge_index(self) -> dict[tuple[int, int], int]:
        """Map from an undirected edge (i < j) to its index in `edges`."""
        return {(int(a), int(b)): k for k, (a, b) in enumerate(self.edges)}

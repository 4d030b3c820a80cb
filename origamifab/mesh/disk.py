"""The Disk type: output of `cut`, input of `solve` (DESIGN.md, Stages; paper Section 2.2.1).

A Disk is the input mesh cut along mesh edges into one topological disk (its polygonal schema).
Its faces are the mesh's faces in the same order (so face f of the disk is a copy of mesh face f);
vertices on a cut are duplicated, one copy per side, and `vertex_origin` maps every disk vertex
back to its mesh vertex. The disk's boundary is the mesh's boundary plus both sides of every cut.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .polymesh import PolyMesh


@dataclass(frozen=True)
class Disk:
    """A mesh cut to a topological disk."""

    mesh: PolyMesh  # the input, unchanged
    vertices: np.ndarray  # (n, 3) float64, the disk's vertices (copies of mesh vertices)
    faces: tuple[tuple[int, ...], ...]  # same order and orientation as mesh.faces
    vertex_origin: np.ndarray  # (n,) int, mesh vertex of each disk vertex
    cut_edges: tuple[tuple[int, int], ...]  # mesh edges (i < j) that were cut
    root_face: int  # the face placed near the middle of the sheet
    boundary: tuple[int, ...]  # the boundary loop of the disk, as disk vertex indices, in order

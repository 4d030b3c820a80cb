"""The Layout type: output of `solve`, input of `crease` (DESIGN.md, Stages; paper Sections 3-7).

A Layout is the molecule mesh on the plane, in mesh units (the crease step scales it to mm):
every surface polygon placed congruently, the digons (the boundary digons of Section 5.1, whose
outer side lies on the sheet outline, and the digons inserted by edge splitting, Section 7), the
edge-tucking molecules (isosceles trapezoids between two placed copies of one edge; boundary
molecules ETM(i, o) between the two digons at a boundary vertex), and the vertex-tucking
molecules (convex polygons whose corners are the placed copies of one vertex).

Conventions (DESIGN.md, "Reading the paper"): theta(j, i) = -theta(i, j) and
w(j, i) = w(i, j) + 2 l(i, j) sin(theta(i, j) / 2); every corner list is counter-clockwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..mesh.disk import Disk


@dataclass
class PlacedPolygon:
    """A surface polygon or a digon, placed on the plane."""

    kind: str  # "surface" or "digon"
    element: int  # surface: mesh face index; digon: mesh edge index it folds onto
    corners: tuple[int, ...]  # disk vertex ids, counter-clockwise (a digon has two)
    coords: np.ndarray  # (k, 2) placed coordinates of the corners
    on_outline: bool = False  # a boundary digon: its outer side is part of the sheet outline


@dataclass
class EdgeMolecule:
    """ETM(i, j): the isosceles trapezoid A0 B0 B1 A1 between two placed copies of edge AB.

    A0 B0 is the side of polygon `polygons[0]`, A1 B1 the side of `polygons[1]`; A is disk vertex
    `i`, B is `j`. A boundary molecule ETM(i, o) has j == -1, edge == -1 and only the A side: it
    joins the outer sides of the two boundary digons at i, and A0 A1 lies on the sheet outline.
    """

    i: int
    j: int
    edge: int  # mesh edge index (PolyMesh.edges numbering), -1 for a boundary molecule (and for
    # the diagonal of a concave or non-planar mesh face that solve triangulated: j >= 0 there)
    polygons: tuple[int, int]  # indices into Layout.polygons
    theta: float  # theta(i, j), radians
    w_ij: float  # |A0 A1|, the side shared with VTM(i)
    w_ji: float  # |B0 B1|, the side shared with VTM(j); nan for a boundary molecule
    corners: np.ndarray  # (4, 2): A0, B0, B1, A1 (boundary molecule: A0, A0, A1, A1)


@dataclass
class VertexMolecule:
    """VTM(i): the convex polygon whose corners are the placed copies of vertex i."""

    vertex: int  # mesh vertex index
    disk_vertex: int  # disk vertex id
    corners: np.ndarray  # (k, 2) counter-clockwise
    corner_polygons: tuple[int, ...]  # for each corner, the placed polygon it is a corner of
    molecules: tuple[int, ...]  # for each side corners[n] -> corners[n+1], the EdgeMolecule index


@dataclass
class Layout:
    """The solved molecule mesh, with the report of every condition's slack."""

    disk: Disk
    polygons: list[PlacedPolygon]
    edge_molecules: list[EdgeMolecule]
    vertex_molecules: list[VertexMolecule]
    outline: np.ndarray  # (k, 2) the sheet outline, counter-clockwise, convex
    report: dict = field(default_factory=dict)  # condition name -> {"min_slack", "where", ...}

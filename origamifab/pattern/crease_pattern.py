"""The CreasePattern type: output of `crease`, input of `plan` (DESIGN.md, The crease pattern file).

Coordinates are millimetres on the sheet, faces counter-clockwise seen from the front (the side
that becomes the model's visible surface). Fold angles are degrees with FOLD's sign: valley
positive, mountain negative, 0 for boundary (B) and flat (F) edges.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import chain
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..mesh.polymesh import PolyMesh

ASSIGNMENTS = ("B", "M", "V", "F", "U", "C")
FACE_KINDS = ("surface", "edge-tuck", "vertex-tuck")  # faces_origamifab:kind
TUCKS_KEY = "origamifab:tucks"  # file metadata: "flipped" when the tucks go to the side the normals point to
FOLDED_KEY = "origamifab:foldedForm"  # file metadata: "exact" when the foldedForm frame is an exact folded state
SUBDIVIDE_KEY = "origamifab:subdivide"  # file metadata: n when design split every mesh face n x n first


@dataclass(frozen=True)
class FaceCorners:
    """Faces (lists of vertex indices) as flat arrays, their corners one face after another:
    corner k is vertex `vertex[k]` of face `face[k]`, at `position[k]` in it, followed round the
    face by vertex `following[k]` (the side vertex[k] -> following[k])."""

    size: np.ndarray  # (F,) corners of each face
    first: np.ndarray  # (F,) the index of each face's first corner
    vertex: np.ndarray  # (S,)
    face: np.ndarray  # (S,)
    position: np.ndarray  # (S,)
    following: np.ndarray  # (S,)


def face_corners(faces: list[list[int]]) -> FaceCorners:
    """FaceCorners of `faces` (any lists of integers: a face may be empty)."""
    size = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
    first = np.cumsum(size) - size
    vertex = np.fromiter(chain.from_iterable(faces), dtype=np.int64, count=int(size.sum()))
    start = np.repeat(first, size)
    position = np.arange(len(vertex)) - start
    following = vertex[start + (position + 1) % np.repeat(size, size)]
    return FaceCorners(size, first, vertex, np.repeat(np.arange(len(faces)), size), position, following)


@dataclass(frozen=True)
class SideFaces:
    """The face left of every directed side a -> b of a list of faces (the side's face, for a
    counter-clockwise face), looked up by the key a * n + b: the first such face in order."""

    n: int
    keys: np.ndarray  # sorted
    face: np.ndarray  # the face of each key

    @staticmethod
    def of(fc: FaceCorners, n: int) -> "SideFaces":
        """From face_corners' arrays; n: more than every vertex index the lookups name."""
        n = max(n, int(fc.vertex.max(initial=-1)) + 1)
        keys = fc.vertex * n + fc.following
        order = np.argsort(keys, kind="stable")
        return SideFaces(n, keys[order], fc.face[order])

    def left_of(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The face left of each side a -> b, -1 where none is."""
        if not len(self.keys):
            return np.full(len(a), -1, dtype=np.int64)
        want = a * self.n + b
        k = np.minimum(np.searchsorted(self.keys, want), len(self.keys) - 1)
        return np.where(self.keys[k] == want, self.face[k], -1)


def element_name(kind: str | None, element) -> str:
    """What a face's mesh element is, for messages: "mesh edge 7", or for the edge molecule of a
    face's triangulation diagonal (element -1, molecules.py) "a diagonal of a split mesh face"."""
    if kind == "edge-tuck" and element is not None and element < 0:
        return "a diagonal of a split mesh face"
    what = {"surface": "mesh face", "edge-tuck": "mesh edge", "vertex-tuck": "mesh vertex"}.get(kind, "element")
    return f"{what} {element}"


def molecule_name(cp: "CreasePattern", f: int) -> str:
    """What face f of a pattern is part of, for messages: "vertex molecule of mesh vertex 12",
    "edge molecule of mesh edge 7", "surface face (mesh face 3)"; "face f" where its kind is unknown."""
    kind, el = cp.face_kind[f], cp.face_element[f]
    what = {"surface": "surface face ({})", "edge-tuck": "edge molecule of {}", "vertex-tuck": "vertex molecule of {}"}
    return what[kind].format(element_name(kind, el)) if kind in what else f"face {f}"


@dataclass
class CreasePattern:
    """A planar crease pattern, optionally with its folded form and origamifab metadata."""

    vertices: np.ndarray  # (n, 2) float64, mm
    edges: np.ndarray  # (m, 2) int
    assignment: list[str]  # one of ASSIGNMENTS per edge
    fold_angle: np.ndarray  # (m,) degrees
    faces: list[list[int]] = field(default_factory=list)
    face_kind: list[str] | None = None  # "surface", "edge-tuck", "vertex-tuck"
    face_element: list[int] | None = None  # mesh face / edge / vertex index, or -1
    face_molecule: list[int] | None = None  # which molecule (piece of the molecule mesh) a face is in
    mesh_scale: float | None = None
    folded: np.ndarray | None = None  # (n, 3) mm, the foldedForm frame
    creator: str = ""
    extra: dict = field(default_factory=dict)  # other file-level metadata to keep

    def __post_init__(self) -> None:
        self.vertices = np.asarray(self.vertices, dtype=np.float64).reshape(-1, 2)
        self.edges = np.asarray(self.edges, dtype=np.int64).reshape(-1, 2)
        self.fold_angle = np.asarray(self.fold_angle, dtype=np.float64).reshape(-1)
        self.assignment = list(map(str, self.assignment))
        if self.folded is not None:
            self.folded = np.asarray(self.folded, dtype=np.float64).reshape(-1, 3)

    @property
    def tucks_flipped(self) -> bool:
        """The pattern folds its tucks to the side the mesh's face normals point to (design
        flip_tucks, the file's origamifab:tucks = "flipped"): it is the design of the mesh with
        its orientation reversed, and is checked against that."""
        return self.extra.get(TUCKS_KEY) == "flipped"

    def designed_mesh(self, mesh: "PolyMesh") -> "PolyMesh":
        """The mesh as this pattern was designed for it (a PolyMesh): every face split n x n
        where the file's origamifab:subdivide says n (design subdivide; mesh.subdivide), its
        orientation reversed where the tucks are flipped."""
        n = int(self.extra.get(SUBDIVIDE_KEY, 1))
        if n != 1:
            from ..mesh.subdivide import subdivided

            mesh = subdivided(mesh, n).mesh
        return mesh.reversed() if self.tucks_flipped else mesh

    @property
    def folded_exact(self) -> bool:
        """The foldedForm frame is an exact folded state (design fold="exact", the file's
        origamifab:foldedForm = "exact"): every face isometric, the tucks hidden; verify checks it
        (pattern.verify_folded). Otherwise it is crease's approximate form (tucks as flat fins)."""
        return self.extra.get(FOLDED_KEY) == "exact"

    def element_array(self) -> np.ndarray:
        """face_element as an int64 array, -1 for a face with none (None)."""
        return np.array([-1 if e is None else e for e in self.face_element or ()], dtype=np.int64)

    def edges_with(self, *kinds: str) -> np.ndarray:
        """Indices of the edges whose assignment is one of `kinds`."""
        return np.array([i for i, a in enumerate(self.assignment) if a in kinds], dtype=np.int64)

    def segments(self, *kinds: str) -> np.ndarray:
        """(k, 2, 2) array of edge segments with the given assignments (all edges if none)."""
        idx = self.edges_with(*kinds) if kinds else np.arange(len(self.edges))
        return self.vertices[self.edges[idx]]

    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the pattern's vertices."""
        lo = self.vertices.min(axis=0)
        hi = self.vertices.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

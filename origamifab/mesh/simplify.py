"""Fewer faces for a mesh too fine to fold (`origamifab simplify MESH --faces N -o OUT`).

Place in the pipeline: before load -> cut, a preparation step. A scanned or sculpted model has
tens of thousands of triangles; folded from one sheet, each would be a millimetre across (the
bunny's 374 faces on a 300 mm sheet are about 9 mm), and the design takes minutes. This makes a
coarser mesh of the same shape, which the user looks at (`origamifab info`, any viewer) and then
designs: the pattern folds into the mesh it was designed from, so that mesh must be a file.

Method: quadric edge collapse (Garland and Heckbert), by the fast-simplification library through
trimesh's `simplify_quadric_decimation`, on the mesh's triangles (polygons are split first,
mesh.validate.triangulate_polygon). The result is checked as a loaded mesh is (mesh.validate:
manifold, oriented, one piece) and must keep the input's topology (its genus and boundary loops:
a torus collapsed to 20 faces loses its hole, which no crease pattern gives back); where it does
not, a UserError asks for more faces. Its deviation is measured, not estimated: the largest
distance from a vertex of either mesh to the other's surface, over the model's size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from .polymesh import PolyMesh
from .topology import Topology
from .validate import triangulate_polygon, validate

MIN_FACES = 4  # a tetrahedron: no closed mesh has fewer


@dataclass(frozen=True)
class Simplified:
    """A simplified mesh and how far it is from the input."""

    mesh: PolyMesh
    faces_before: int
    deviation: float  # the largest distance from a vertex of either mesh to the other's surface / the model's size


def triangles(mesh: PolyMesh) -> np.ndarray:
    """(t, 3) vertex indices: every face split into triangles (a triangle as it is)."""
    out: list[tuple[int, ...]] = []
    for face in mesh.faces:
        out += [face] if len(face) == 3 else (triangulate_polygon(mesh.vertices, face) or
                                               [(face[0], face[k], face[k + 1]) for k in range(1, len(face) - 1)])
    return np.array(out, dtype=np.int64).reshape(-1, 3)


def simplify(mesh: PolyMesh, faces: int) -> Simplified:
    """`mesh` (validated, as load_mesh returns it) collapsed to about `faces` triangles (see the
    module docstring). A mesh with no more faces than that is returned as it is (deviation 0).
    UserError where the count is below MIN_FACES or the result is not a usable mesh of the same
    topology."""
    import trimesh

    if faces < MIN_FACES:
        raise UserError(f"--faces {faces}: give at least {MIN_FACES} (a closed mesh has at least 4 faces)")
    if mesh.n_faces <= faces:
        return Simplified(mesh, mesh.n_faces, 0.0)
    tris = triangles(mesh)
    coarse = trimesh.Trimesh(np.array(mesh.vertices), tris, process=False).simplify_quadric_decimation(face_count=faces)
    name = mesh.name or "mesh"
    try:
        out = validate(PolyMesh(np.asarray(coarse.vertices), [tuple(f) for f in np.asarray(coarse.faces).tolist()],
                                name=name))
    except UserError as exc:  # its message without the name and the advice, which are for a file's mesh
        what = str(exc).removeprefix(f"{name}: ").rsplit("; ", 1)[0]
        raise UserError(f"{name} collapsed to {faces} faces is not a usable mesh: {what}; ask for more faces") from None
    before, after = Topology(mesh), Topology(out)
    if (before.genus, len(before.boundary_loops)) != (after.genus, len(after.boundary_loops)):
        raise UserError(f"{name} collapsed to {faces} faces changes its shape's topology (genus {before.genus}, "
                        f"{len(before.boundary_loops)} boundary loop(s) -> genus {after.genus}, "
                        f"{len(after.boundary_loops)}); ask for more faces")
    return Simplified(out, mesh.n_faces, _deviation(mesh, tris, out))


def _deviation(mesh: PolyMesh, tris: np.ndarray, out: PolyMesh) -> float:
    """The largest distance from a vertex of either mesh to the other's surface, over the
    input's bounding-box diagonal."""
    from ..pattern.verify_folded import point_triangle_distance

    size = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0))) or 1.0
    coarse = out.vertices[triangles(out)]
    fine = mesh.vertices[tris]
    far = max(float(point_triangle_distance(mesh.vertices, coarse).max()),
              float(point_triangle_distance(out.vertices, fine).max()))
    return far / size

"""Writing a PolyMesh to a mesh file (`origamifab simplify`'s output), in the formats load reads.

Place in the pipeline: the inverse of `load`, for a mesh prepared for design. OBJ and OFF are
written by origamifab and keep polygons as polygons; STL, PLY and GLB go through trimesh, which
holds triangles only (polygons are split as mesh.simplify.triangles splits them). Every file is
written atomically, so a failed write leaves no half a mesh behind.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..fileio import write_bytes, write_text
from .polymesh import PolyMesh

SUFFIXES = (".obj", ".off", ".stl", ".ply", ".glb")


def mesh_suffix(path: str | os.PathLike[str]) -> str:
    """The suffix of a mesh file to write, one of SUFFIXES; UserError for any other (a caller
    checks it before its work, write_mesh again)."""
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise UserError(f"{Path(path).name}: a mesh is written as {', '.join(SUFFIXES)}; give one of those suffixes")
    return suffix


def write_mesh(mesh: PolyMesh, path: str | os.PathLike[str]) -> None:
    """Write `mesh` to `path`, its format by the suffix (SUFFIXES)."""
    suffix = mesh_suffix(path)
    if suffix == ".obj":
        write_text(path, "".join([f"# {mesh.name or 'mesh'}, written by origamifab\n"] +
                                 [f"v {x!r} {y!r} {z!r}\n" for x, y, z in mesh.vertices.tolist()] +
                                 ["f " + " ".join(str(i + 1) for i in face) + "\n" for face in mesh.faces]))
    elif suffix == ".off":
        write_text(path, "".join([f"OFF\n{mesh.n_vertices} {mesh.n_faces} 0\n"] +
                                 [f"{x!r} {y!r} {z!r}\n" for x, y, z in mesh.vertices.tolist()] +
                                 [f"{len(face)} " + " ".join(map(str, face)) + "\n" for face in mesh.faces]))
    else:
        import trimesh

        from .simplify import triangles

        data = trimesh.Trimesh(np.array(mesh.vertices), triangles(mesh), process=False).export(file_type=suffix[1:])
        write_bytes(path, data if isinstance(data, bytes) else data.encode("utf-8"))

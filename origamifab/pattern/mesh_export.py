"""The folded form as a 3D mesh file: `origamifab design MESH -o folded.obj` / `-o folded.glb`.

Place in the pipeline: a writer beside fold/svg/dxf. It takes the CreasePattern's foldedForm
(`cp.folded`, mm) and its faces, and writes them so that any 3D viewer opens the folded model:
- OBJ: one `v` per crease-pattern vertex (mm), faces as polygons (1-based, counter-clockwise seen
  from the front, so their normals point to the model's visible side), grouped by molecule kind
  (`g surface`, `g edge-tuck`, `g vertex-tuck`);
- GLB (binary glTF, through trimesh): one node per group, faces triangulated (each crease-pattern
  face is convex, so a fan from its first corner; slivers from collinear corners are dropped),
  coloured surface light grey, edge tucks orange, vertex tucks blue.
Both are written atomically.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..fileio import write_bytes, write_text
from .crease_pattern import CreasePattern

GROUPS = ("surface", "edge-tuck", "vertex-tuck")
COLOURS = {"surface": (220, 220, 220, 255), "edge-tuck": (240, 150, 40, 255),
           "vertex-tuck": (70, 120, 220, 255), "other": (150, 150, 150, 255)}
SUFFIXES = (".obj", ".glb")


def _require_folded(cp: CreasePattern) -> np.ndarray:
    if cp.folded is None or len(cp.folded) != len(cp.vertices):
        raise UserError("the crease pattern has no folded form; design it with origamifab design "
                        "(a .fold file without a foldedForm frame cannot be exported as a 3D mesh)")
    return np.asarray(cp.folded, dtype=np.float64)


def face_groups(cp: CreasePattern) -> dict[str, list[int]]:
    """Face indices by molecule kind (faces without a kind go to "other")."""
    kinds = cp.face_kind or ["other"] * len(cp.faces)
    groups: dict[str, list[int]] = {}
    for f, kind in enumerate(kinds):
        groups.setdefault(kind if kind in GROUPS else "other", []).append(f)
    return groups


def triangulate(cp: CreasePattern, faces: list[int], points: np.ndarray) -> np.ndarray:
    """(t, 3) vertex indices: fan triangles of the given (convex) faces, slivers dropped."""
    tris = [(face[0], face[k], face[k + 1]) for face in (cp.faces[f] for f in faces)
            for k in range(1, len(face) - 1)]
    t = np.array(tris, dtype=np.int64).reshape(-1, 3)
    if len(t) == 0:
        return t
    p = points[t]
    area2 = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    scale = max(float(np.ptp(points, axis=0).max()), 1e-300)
    return t[area2 > 1e-12 * scale * scale]


def to_obj(cp: CreasePattern) -> str:
    """OBJ text of the folded form (see the module docstring)."""
    X = _require_folded(cp)
    lines = [f"# {cp.creator or 'origamifab'} folded form, millimetres",
             f"# {len(X)} vertices, {len(cp.faces)} faces"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in X]
    for name, faces in face_groups(cp).items():
        lines.append(f"g {name}")
        lines += ["f " + " ".join(str(v + 1) for v in cp.faces[f]) for f in faces]
    return "\n".join(lines) + "\n"


def to_glb(cp: CreasePattern) -> bytes:
    """Binary glTF of the folded form, one coloured node per group."""
    import trimesh

    X = _require_folded(cp)
    scene = trimesh.Scene()
    for name, faces in face_groups(cp).items():
        tris = triangulate(cp, faces, X)
        if len(tris) == 0:
            continue
        used, inverse = np.unique(tris, return_inverse=True)
        part = trimesh.Trimesh(vertices=X[used], faces=inverse.reshape(-1, 3), process=False)
        part.visual.face_colors = np.tile(COLOURS[name], (len(tris), 1))
        scene.add_geometry(part, node_name=name, geom_name=name)
    return scene.export(file_type="glb")


def write_folded_mesh(cp: CreasePattern, path: str | os.PathLike[str]) -> None:
    """Write the folded form to `path` as .obj or .glb according to the suffix (atomically)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".obj":
        write_text(path, to_obj(cp))
    elif suffix == ".glb":
        write_bytes(path, to_glb(cp))
    else:
        raise UserError(f"{Path(path).name}: a folded mesh is .obj or .glb")

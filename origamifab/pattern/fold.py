"""FOLD 1.2 reader and writer for CreasePattern (DESIGN.md, The crease pattern file).

The writer produces exactly the origamifab layout: frame 0 the crease pattern in mm, an optional
`file_frames` entry holding the folded form, and the `origamifab:` metadata. The reader takes any
FOLD crease pattern (other tools' files included): it needs vertices_coords and edges_vertices,
reads edges_assignment / edges_foldAngle / faces_vertices when present, and keeps the rest.
"""

from __future__ import annotations

import json
import math
from itertools import chain
import os
from pathlib import Path
from typing import Any

import numpy as np
import orjson

from .. import __version__
from ..errors import UserError
from ..fileio import write_text
from .crease_pattern import ASSIGNMENTS, FACE_KINDS, CreasePattern

DEFAULT_ANGLE = {"M": -180.0, "V": 180.0}
UNIT_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4, "pt": 25.4 / 72.0}


def to_fold_dict(cp: CreasePattern, arrays: bool = False) -> dict[str, Any]:
    """The FOLD object (a JSON-ready dict) for a crease pattern; with arrays, its numbers as numpy
    arrays (and the faces as they are), for orjson to write."""
    as_list = np.ascontiguousarray if arrays else (lambda a: a.tolist())  # orjson writes C-ordered arrays
    data: dict[str, Any] = {
        "file_spec": 1.2,
        "file_creator": cp.creator or f"origamifab {__version__}",
        "file_classes": ["singleModel"],
        "frame_classes": ["creasePattern"],
        "frame_attributes": ["2D"],
        "frame_unit": "mm",
        "vertices_coords": as_list(np.asarray(cp.vertices, dtype=np.float64)),
        "edges_vertices": as_list(np.asarray(cp.edges, dtype=np.int64).reshape(-1, 2)),
        "edges_assignment": list(cp.assignment),
        "edges_foldAngle": as_list(np.asarray(cp.fold_angle, dtype=np.float64)),
        "faces_vertices": cp.faces if arrays else [list(map(int, f)) for f in cp.faces],
    }
    if cp.face_kind is not None:
        data["faces_origamifab:kind"] = list(cp.face_kind)
    if cp.face_element is not None:
        data["faces_origamifab:element"] = as_list(np.asarray(cp.face_element, dtype=np.int64))
    if cp.face_molecule is not None:
        data["faces_origamifab:molecule"] = as_list(np.asarray(cp.face_molecule, dtype=np.int64))
    if cp.mesh_scale is not None:
        data["origamifab:meshScale"] = float(cp.mesh_scale)
    for key, value in cp.extra.items():
        data.setdefault(key, value)
    if cp.folded is not None:
        data["file_frames"] = [
            {
                "frame_classes": ["foldedForm"],
                "frame_attributes": ["3D"],
                "frame_parent": 0,
                "frame_inherit": True,
                "vertices_coords": as_list(np.asarray(cp.folded, dtype=np.float64)),
            }
        ]
    return data


def write_fold(cp: CreasePattern, path: str | os.PathLike[str]) -> None:
    """Write `cp` as a .fold file (atomically): one top-level key per line, each value compact
    (readable, and 3 x faster than indent=1), by orjson (the bunny's exact pattern: 0.8 s in the
    json module's float formatting, 18 x less in orjson's; the same numbers, 1e-05 written 0.00001)."""
    data = to_fold_dict(cp, arrays=True)
    body = ",\n".join(f" {json.dumps(k)}: {orjson.dumps(v, option=orjson.OPT_SERIALIZE_NUMPY).decode()}"
                      for k, v in data.items())
    write_text(path, "{\n" + body + "\n}\n")


def read_fold(path: str | os.PathLike[str]) -> CreasePattern:
    """Read a FOLD crease pattern; raise UserError with one line if it cannot be used."""
    name = Path(path).name
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise UserError(f"{name}: cannot read file ({exc.strerror})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{name}: not a FOLD file (invalid JSON at line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise UserError(f"{name}: not a FOLD file (top level is not an object)")
    return from_fold_dict(data, name)


def _crease_frame(data: dict[str, Any]) -> dict[str, Any]:
    """The frame holding the crease pattern: the top level, or the first creasePattern frame."""
    if "vertices_coords" in data and "creasePattern" in _strings(data.get("frame_classes", ["creasePattern"])):
        return data
    for frame in _frames(data):
        if "creasePattern" in _strings(frame.get("frame_classes")):
            merged = dict(data) if frame.get("frame_inherit") else {}
            merged.update(frame)
            return merged
    return data


def _strings(value: Any) -> list[str]:
    """A FOLD list of strings (frame_classes and the like); [] for anything else."""
    return [v for v in value if isinstance(v, str)] if isinstance(value, list) else []


def _frames(data: dict[str, Any]) -> list[dict[str, Any]]:
    """The file's frames that are objects (file_frames, where it is a list)."""
    frames = data.get("file_frames")
    return [f for f in frames if isinstance(f, dict)] if isinstance(frames, list) else []


def _is_int(value: Any) -> bool:
    return type(value) is int  # not bool


ANGLE_TYPES = frozenset({int, float, type(None)})  # an edges_foldAngle item: degrees, or null


def _per_item(frame: dict[str, Any], key: str, count: int, of: str, what: str, name: str,
              types: frozenset[type], allowed: frozenset | None = None) -> list | None:
    """frame[key] checked as a list of `count` items (one for each of `of`), each of one of
    `types` (bool is not int) and, given `allowed`, one of those values (None where the key is
    absent); UserError naming the field and the first bad item otherwise. (The items' types are
    taken in one pass: a bunny's .fold has 78k faces.)"""
    if key not in frame:
        return None
    value = frame[key]
    if not isinstance(value, list):
        raise UserError(f"{name}: {key} must be a list ({what} for each of the {count} {of})")
    if len(value) != count:
        raise UserError(f"{name}: {key} has {len(value)} entries for {count} {of}")
    if set(map(type, value)) <= types and (allowed is None or set(value) <= allowed):
        return value
    for i, item in enumerate(value):
        if type(item) not in types or (allowed is not None and item not in allowed):
            raise UserError(f"{name}: {key}[{i}] is {json.dumps(item)[:40]}; expected {what}")
    return value


def _faces(frame: dict[str, Any], n: int, name: str) -> list[list[int]]:
    """faces_vertices: lists of at least three vertex indices below n."""
    faces = frame.get("faces_vertices", [])
    if not isinstance(faces, list):
        raise UserError(f"{name}: faces_vertices must be a list of faces (lists of vertex indices)")
    if set(map(type, faces)) <= {list}:
        flat = list(chain.from_iterable(faces))
        if set(map(type, flat)) <= {int}:
            index = np.array(flat, dtype=np.int64)
            sizes = np.fromiter(map(len, faces), dtype=np.int64, count=len(faces))
            if (sizes >= 3).all() and (index.min(initial=0) >= 0) and index.max(initial=0) < n:
                return [list(face) for face in faces]
    for i, face in enumerate(faces):
        if not (isinstance(face, list) and len(face) >= 3 and all(_is_int(v) and 0 <= v < n for v in face)):
            raise UserError(f"{name}: face {i} is {json.dumps(face)[:40]}; a face is a list of at least three "
                            f"vertex indices (0 to {n - 1})")
    return [list(face) for face in faces]


def _folded(data: dict[str, Any], n: int, name: str) -> np.ndarray | None:
    """The first foldedForm frame's points (n x 3; None where there is none, or it has another
    number of points)."""
    for k, f in enumerate(_frames(data)):
        if "foldedForm" in _strings(f.get("frame_classes")) and "vertices_coords" in f:
            try:
                pts = np.asarray(f["vertices_coords"], dtype=np.float64)
            except (TypeError, ValueError, OverflowError):
                pts = None
            if pts is None or (pts.ndim == 2 and not np.isfinite(pts).all()):
                raise UserError(f"{name}: file_frames[{k}].vertices_coords must be points [x, y, z] of finite numbers")
            return pts if pts.shape == (n, 3) else None
    return None


def from_fold_dict(data: dict[str, Any], name: str = "FOLD") -> CreasePattern:
    """Build a CreasePattern from a parsed FOLD object (UserError, naming the field, where one
    it reads is not what FOLD says it is)."""
    frame = _crease_frame(data)
    if "vertices_coords" not in frame or "edges_vertices" not in frame:
        raise UserError(f"{name}: FOLD file has no vertices_coords or edges_vertices; "
                        "export the crease pattern with its edges")
    try:
        coords = np.asarray(frame["vertices_coords"], dtype=np.float64)
        edges = np.asarray(frame["edges_vertices"], dtype=np.int64).reshape(-1, 2)
    except (TypeError, ValueError, OverflowError):
        raise UserError(f"{name}: vertices_coords and edges_vertices must be lists of numbers") from None
    if coords.ndim != 2 or coords.shape[1] not in (2, 3) or len(coords) == 0:
        raise UserError(f"{name}: vertices_coords must be a non-empty list of 2D or 3D points")
    if coords.shape[1] == 3:
        if np.ptp(coords[:, 2]) > 1e-9 * max(1.0, float(np.ptp(coords[:, :2]))):
            raise UserError(f"{name}: frame 0 is not flat (vertices have different z); "
                            "give a crease pattern, not a folded form")
        coords = coords[:, :2]
    if not np.all(np.isfinite(coords)):
        raise UserError(f"{name}: vertices_coords has a non-finite coordinate")
    n, m = len(coords), len(edges)
    if m == 0:
        raise UserError(f"{name}: FOLD file has no edges")
    if edges.min() < 0 or edges.max() >= n:
        bad = int(np.nonzero((edges < 0) | (edges >= n))[0][0])
        raise UserError(f"{name}: edge {bad} refers to a vertex that does not exist ({n} vertices)")
    given = _per_item(frame, "edges_assignment", m, "edges", "one of B, M, V, F, U, C", name, frozenset({str}))
    assignment = [a.upper() for a in given] if given is not None else ["U"] * m
    for i, a in enumerate(assignment):
        if a not in ASSIGNMENTS:
            raise UserError(f"{name}: edge {i} has assignment {a!r}; expected one of B, M, V, F, U, C")
    default = np.array([DEFAULT_ANGLE.get(a, 0.0) for a in assignment])
    given = _per_item(frame, "edges_foldAngle", m, "edges", "an angle in degrees (or null)", name, ANGLE_TYPES)
    if given is not None:
        angles = np.asarray([np.nan if a is None else a for a in given], float)
        angles = np.where(np.isfinite(angles), angles, default)
    else:
        angles = default
    faces = _faces(frame, n, name)
    kinds = _per_item(frame, "faces_origamifab:kind", len(faces), "faces", f"one of {', '.join(FACE_KINDS)}", name,
                      frozenset({str}), frozenset(FACE_KINDS))
    element = _per_item(frame, "faces_origamifab:element", len(faces), "faces", "a mesh element's index", name,
                        frozenset({int}))
    molecule = _per_item(frame, "faces_origamifab:molecule", len(faces), "faces", "a molecule's index", name,
                         frozenset({int}))
    unit = str(frame.get("frame_unit", "unit"))
    scale = UNIT_MM.get(unit, 1.0)
    extra = {k: v for k, v in data.items() if k.startswith("origamifab:") and k != "origamifab:meshScale"}
    extra["origamifab:sourceUnit"] = unit
    folded = _folded(data, n, name)
    mesh_scale = data.get("origamifab:meshScale")
    if mesh_scale is not None and not (isinstance(mesh_scale, (int, float)) and not isinstance(mesh_scale, bool)
                                       and math.isfinite(mesh_scale) and mesh_scale > 0):
        raise UserError(f"{name}: origamifab:meshScale is {json.dumps(mesh_scale)[:40]}; expected a positive number")
    return CreasePattern(
        vertices=coords * scale,
        edges=edges,
        assignment=assignment,
        fold_angle=angles,
        faces=faces,
        face_kind=kinds,
        face_element=element,
        face_molecule=molecule,
        mesh_scale=None if mesh_scale is None else float(mesh_scale),
        folded=None if folded is None else folded * scale,
        creator=str(data.get("file_creator", "")),
        extra=extra,
    )

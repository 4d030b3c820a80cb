"""FOLD 1.2 reader and writer for CreasePattern (DESIGN.md, The crease pattern file).

The writer produces exactly the origamifab layout: frame 0 the crease pattern in mm, an optional
`file_frames` entry holding the folded form, and the `origamifab:` metadata. The reader takes any
FOLD crease pattern (other tools' files included): it needs vertices_coords and edges_vertices,
reads edges_assignment / edges_foldAngle / faces_vertices when present, and keeps the rest.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import orjson

from .. import __version__
from ..errors import UserError
from ..fileio import write_text
from .crease_pattern import ASSIGNMENTS, CreasePattern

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
    if "vertices_coords" in data and "creasePattern" in data.get("frame_classes", ["creasePattern"]):
        return data
    for frame in data.get("file_frames", []) or []:
        if isinstance(frame, dict) and "creasePattern" in frame.get("frame_classes", []):
            merged = dict(data) if frame.get("frame_inherit") else {}
            merged.update(frame)
            return merged
    return data


def from_fold_dict(data: dict[str, Any], name: str = "FOLD") -> CreasePattern:
    """Build a CreasePattern from a parsed FOLD object."""
    frame = _crease_frame(data)
    if "vertices_coords" not in frame or "edges_vertices" not in frame:
        raise UserError(f"{name}: FOLD file has no vertices_coords or edges_vertices; "
                        "export the crease pattern with its edges")
    try:
        coords = np.asarray(frame["vertices_coords"], dtype=np.float64)
        edges = np.asarray(frame["edges_vertices"], dtype=np.int64).reshape(-1, 2)
    except (TypeError, ValueError):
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
    assignment = [str(a).upper() for a in frame.get("edges_assignment", ["U"] * m)]
    if len(assignment) != m:
        raise UserError(f"{name}: edges_assignment has {len(assignment)} entries for {m} edges")
    for i, a in enumerate(assignment):
        if a not in ASSIGNMENTS:
            raise UserError(f"{name}: edge {i} has assignment {a!r}; expected one of B, M, V, F, U, C")
    if "edges_foldAngle" in frame:
        angles = np.asarray([np.nan if a is None else a for a in frame["edges_foldAngle"]], float)
        if len(angles) != m:
            raise UserError(f"{name}: edges_foldAngle has {len(angles)} entries for {m} edges")
        default = np.array([DEFAULT_ANGLE.get(a, 0.0) for a in assignment])
        angles = np.where(np.isfinite(angles), angles, default)
    else:
        angles = np.array([DEFAULT_ANGLE.get(a, 0.0) for a in assignment])
    unit = str(frame.get("frame_unit", "unit"))
    scale = UNIT_MM.get(unit, 1.0)
    extra = {k: v for k, v in data.items() if k.startswith("origamifab:") and k != "origamifab:meshScale"}
    extra["origamifab:sourceUnit"] = unit
    folded = None
    for f in data.get("file_frames", []) or []:
        if isinstance(f, dict) and "foldedForm" in f.get("frame_classes", []) and "vertices_coords" in f:
            pts = np.asarray(f["vertices_coords"], dtype=np.float64)
            if pts.shape == (n, 3):
                folded = pts * scale
            break
    mesh_scale = data.get("origamifab:meshScale")
    return CreasePattern(
        vertices=coords * scale,
        edges=edges,
        assignment=assignment,
        fold_angle=angles,
        faces=[list(map(int, f)) for f in frame.get("faces_vertices", [])],
        face_kind=frame.get("faces_origamifab:kind"),
        face_element=frame.get("faces_origamifab:element"),
        face_molecule=frame.get("faces_origamifab:molecule"),
        mesh_scale=None if mesh_scale is None or not math.isfinite(mesh_scale) else float(mesh_scale),
        folded=folded,
        creator=str(data.get("file_creator", "")),
        extra=extra,
    )

"""The input of plan: a crease pattern read from a .fold file, or designed from a mesh.

A mesh goes through the design pipeline (origamifab.origamizer.design) first; a .fold file from
any tool is read as it is (DESIGN.md: any FOLD crease pattern with M/V/B assignments).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import UserError
from ..pattern.crease_pattern import CreasePattern

MESH_SUFFIXES = (".obj", ".off", ".stl", ".ply", ".glb", ".gltf")


def load_pattern(path: str | Path, **design_options) -> CreasePattern:
    """The crease pattern of `path`: read a .fold file, or design one from a mesh file."""
    p = Path(path)
    suffix = p.suffix.lower()
    if not p.exists():
        raise UserError(f"{p}: no such file")
    if suffix == ".fold":
        from ..pattern.fold import read_fold

        return read_fold(p)
    if suffix in MESH_SUFFIXES:
        from ..origamizer.design import design

        cp, _report = design(p, **design_options)
        return cp
    raise UserError(f"{p.name}: expected a .fold crease pattern or a mesh "
                    f"({', '.join(MESH_SUFFIXES)}), not {suffix or 'a file without suffix'}")

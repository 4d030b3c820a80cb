"""Write a CreasePattern to a file chosen by its suffix: .fold, .svg or .dxf (the `write` step
a library user calls after `crease`; the design command's crease-pattern outputs come here, its
.obj and .glb folded forms go to pattern.mesh_export)."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import UserError
from .crease_pattern import CreasePattern

SUFFIXES = (".fold", ".svg", ".dxf")


def write_pattern(cp: CreasePattern, path: str | os.PathLike[str]) -> None:
    """Write `cp` to `path` as FOLD, SVG or DXF according to the suffix (atomically)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".fold":
        from .fold import write_fold
        write_fold(cp, path)
    elif suffix == ".svg":
        from .svg import write_svg
        write_svg(cp, path)
    elif suffix == ".dxf":
        from .dxf import write_dxf
        write_dxf(cp, path)
    else:
        raise UserError(f"{Path(path).name}: unknown output type {suffix or '(none)'}; "
                        "give a .fold, .svg or .dxf file name")

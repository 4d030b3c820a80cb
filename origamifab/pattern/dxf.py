"""DXF of a CreasePattern (ezdxf): millimetres ($INSUNITS = 4), LINE entities on one layer per
assignment: MOUNTAIN (red), VALLEY (blue), OUTLINE (the B edges, white/black), FLAT (grey, only
if the pattern has flat edges). For CAD and laser software that takes DXF; origamifab's own
scoring goes through `plan` instead.
"""

from __future__ import annotations

import io
import os

from ..fileio import write_text
from .crease_pattern import CreasePattern

LAYERS = {"M": ("MOUNTAIN", 1), "V": ("VALLEY", 5), "B": ("OUTLINE", 7), "F": ("FLAT", 8),
          "U": ("UNASSIGNED", 6), "C": ("CUT", 3)}


def to_dxf(cp: CreasePattern) -> str:
    """The DXF text of the crease pattern."""
    import ezdxf

    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4  # millimetres
    doc.header["$MEASUREMENT"] = 1  # metric
    msp = doc.modelspace()
    used = sorted(set(cp.assignment), key=list(LAYERS).index)
    for kind in used:
        name, colour = LAYERS[kind]
        doc.layers.add(name, color=colour)
    for (a, b), kind in zip(cp.edges, cp.assignment):
        x1, y1 = cp.vertices[a]
        x2, y2 = cp.vertices[b]
        msp.add_line((float(x1), float(y1)), (float(x2), float(y2)), dxfattribs={"layer": LAYERS[kind][0]})
    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue()


def write_dxf(cp: CreasePattern, path: str | os.PathLike[str]) -> None:
    """Write the crease pattern as DXF (atomically)."""
    write_text(path, to_dxf(cp))

"""DXF export of a Job side (encode stage): ezdxf, millimetres, one layer per pass.

Coordinates are the bed seen from above (origin lower-left, y up), so LightBurn and CAD tools
place the strokes where the machine will. Layers are named like the SVG's ("front 1
score-mountain") and coloured by operation; registration marks to print are a layer too.
"""

from __future__ import annotations

import io

import ezdxf

from .job import Job
from .machine import Machine
from .style import aci, layer_name


def side_dxf(job: Job, machine: Machine, index: int) -> bytes:
    """The DXF file (bytes) for side `index`."""
    doc = ezdxf.new("R2010", units=ezdxf.units.MM)
    msp = doc.modelspace()
    side = job.sides[index]
    for i, p in enumerate(side.passes):
        name = layer_name(side.name, i, p.operation)
        doc.layers.add(name, color=aci(p.operation))
        for s in p.strokes:
            msp.add_lwpolyline([tuple(map(float, q)) for q in machine.to_view(s)],
                               dxfattribs={"layer": name})
    if side.marks:
        doc.layers.add("registration marks (print)", color=aci("register"))
        for m in side.marks:
            msp.add_lwpolyline([tuple(map(float, q)) for q in machine.to_view(m)],
                               dxfattribs={"layer": "registration marks (print)"})
    stream = io.StringIO()
    doc.write(stream)
    return stream.getvalue().encode("utf-8")

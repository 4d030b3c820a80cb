"""SVG export of a Job side (encode stage, for Inkscape, LightBurn and other tools).

The document is the whole bed in millimetres, seen from above (the machine frame turned into
SVG's y-down frame), so positions survive an import. Every pass is its own Inkscape layer
(`inkscape:groupmode="layer"`, which LightBurn also reads as a layer) stroked in its colour; the
registration marks to print are one more layer.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

import numpy as np

from .. import __version__
from .job import Job
from .machine import Machine
from .style import color, layer_name


def _path(points: np.ndarray, height: float) -> str:
    pts = [(float(x), height - float(y)) for x, y in points]
    return "M" + " L".join(f"{x:.3f},{y:.3f}" for x, y in pts)


def side_svg(job: Job, machine: Machine, index: int) -> str:
    """The SVG text for side `index`."""
    W, H = machine.bed.width, machine.bed.height
    side = job.sides[index]
    parts = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" '
        f'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
        f'width="{W:g}mm" height="{H:g}mm" viewBox="0 0 {W:g} {H:g}">',
        f"<title>origamifab {__version__}: {machine.name}, {side.name} side</title>",
    ]
    if side.instruction:
        parts.append(f"<desc>{side.instruction}</desc>")
    for i, p in enumerate(side.passes):
        label = layer_name(side.name, i, p.operation)
        parts.append(f'<g inkscape:groupmode="layer" inkscape:label={quoteattr(label)} '
                     f'id="layer-{i + 1}" fill="none" stroke="{color(p.operation)}" stroke-width="0.2">')
        for s in p.strokes:
            parts.append(f'<path d="{_path(machine.to_view(s), H)}"/>')
        parts.append("</g>")
    if side.marks:
        parts.append('<g inkscape:groupmode="layer" inkscape:label="registration marks (print)" '
                     f'id="layer-marks" fill="none" stroke="{color("register")}" stroke-width="0.3">')
        square = side.marks[0]
        parts.append(f'<path d="{_path(machine.to_view(square), H)} Z" fill="#000000" stroke="#000000"/>')
        for m in side.marks[1:]:
            parts.append(f'<path d="{_path(machine.to_view(m), H)}" stroke="#000000"/>')
        parts.append("</g>")
    parts.append("</svg>")
    return "\n".join(parts) + "\n"

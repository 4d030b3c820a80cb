"""SVG of a CreasePattern that Origami Simulator reads (REFERENCES.md, FOLD and origami tools).

One <line> per edge, each a direct child of <svg> (Origami Simulator looks at no groups): black
boundary, red #f00 mountain, blue #00f valley, yellow #ff0 flat (its "facet" lines), and the
`opacity` attribute = |fold angle| / 180 (the simulator's first place to look for it). Units are
millimetres: width/height in mm and a viewBox in mm. SVG's y axis points down, so y is flipped:
the drawing shows the pattern as seen from the front, as the .fold's coordinates do.
"""

from __future__ import annotations

import os
from xml.sax.saxutils import escape

from ..fileio import write_text
from .crease_pattern import CreasePattern

COLOURS = {"B": "#000", "M": "#f00", "V": "#00f", "F": "#ff0", "U": "#f0f", "C": "#0f0"}


def to_svg(cp: CreasePattern, stroke_mm: float = 0.2, pad_mm: float = 0.0, title: str = "") -> str:
    """The SVG text of the crease pattern."""
    xmin, ymin, xmax, ymax = cp.bounds()
    width, height = xmax - xmin + 2 * pad_mm, ymax - ymin + 2 * pad_mm
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{width:.6f}mm" '
        f'height="{height:.6f}mm" viewBox="0 0 {width:.6f} {height:.6f}">',
        f"<title>{escape(title or cp.creator or 'origamifab crease pattern')}</title>",
    ]
    # draw flat lines first, then creases, the boundary last (on top)
    order = sorted(range(len(cp.edges)), key=lambda e: {"F": 0, "U": 1, "C": 1, "M": 2, "V": 2, "B": 3}[cp.assignment[e]])
    for e in order:
        a, b = cp.edges[e]
        kind = cp.assignment[e]
        x1, y1 = cp.vertices[a]
        x2, y2 = cp.vertices[b]
        opacity = min(1.0, abs(float(cp.fold_angle[e])) / 180.0) if kind in ("M", "V") else 1.0
        out.append(
            f'<line x1="{x1 - xmin + pad_mm:.6f}" y1="{ymax - y1 + pad_mm:.6f}" '
            f'x2="{x2 - xmin + pad_mm:.6f}" y2="{ymax - y2 + pad_mm:.6f}" stroke="{COLOURS[kind]}" '
            f'opacity="{opacity:.6f}" stroke-width="{stroke_mm:g}" stroke-linecap="round"/>'
        )
    out.append("</svg>")
    return "\n".join(out) + "\n"


def write_svg(cp: CreasePattern, path: str | os.PathLike[str], stroke_mm: float = 0.2) -> None:
    """Write the crease pattern as SVG (atomically)."""
    write_text(path, to_svg(cp, stroke_mm=stroke_mm))

"""Colours and names of the passes, shared by the SVG/DXF exports and the preview."""

from __future__ import annotations

COLORS = {  # hex for SVG / matplotlib, AutoCAD colour index for DXF
    "score-mountain": ("#e41a1c", 1),
    "score-valley": ("#1f5fd6", 5),
    "perforate": ("#2ca02c", 3),
    "cut": ("#000000", 7),
    "draw": ("#b000b0", 6),
    "register": ("#ff7f00", 30),
}


def color(operation: str) -> str:
    return COLORS.get(operation, ("#777777", 8))[0]


def aci(operation: str) -> int:
    return COLORS.get(operation, ("#777777", 8))[1]


def layer_name(side: str, index: int, operation: str) -> str:
    """'front 1 score-mountain': side, run order, operation."""
    return f"{side} {index + 1} {operation}"

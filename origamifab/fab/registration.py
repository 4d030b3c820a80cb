"""Registration of the back side onto the front (plan stage): the flip and what keeps it aligned.

The back side is the front geometry mirrored about the sheet's centre line parallel to the
profile's flip axis; turning the sheet over about that same line puts every back-side stroke on
its crease. What keeps the sheet in place between the sides depends on the profile:

- "marks": registration marks printed on each side (Silhouette / Graphtec layout: a filled
  square in the upper-left, L-marks at the upper-right and lower-left, `mark_inset` outside the
  sheet); the cutter reads them before each side.
- "hole-flip": the front ends by cutting the piece out of a taped-down carrier sheet; the piece
  is turned over and dropped back into its hole.
- "corner": the sheet is pushed against the bed's stops, turned over, and pushed back.
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from .machine import Machine


def mirror(points: np.ndarray, sheet: tuple[float, float, float, float], axis: str) -> np.ndarray:
    """Mirror view-frame points about the sheet's centre line parallel to `axis` ("x" or "y")."""
    x0, y0, x1, y1 = sheet
    out = np.array(points, dtype=np.float64, copy=True)
    if axis == "y":
        out[..., 0] = (x0 + x1) - out[..., 0]
    else:
        out[..., 1] = (y0 + y1) - out[..., 1]
    return out


def flip_words(axis: str) -> str:
    """How to turn the sheet over, in words."""
    return ("turn it over left to right (about its vertical centre line)" if axis == "y"
            else "turn it over top to bottom (about its horizontal centre line)")


def instruction(machine: Machine) -> str:
    """What the user does between the front and the back side."""
    how = flip_words(machine.flip_axis)
    method = machine.registration.method
    if method == "hole-flip":
        return ("FLIP: leave the carrier sheet in place; lift the cut-out piece, "
                f"{how}, and drop it back into its hole")
    if method == "marks":
        return (f"FLIP: print the same registration marks on the back, {how}, and load it the same "
                "way; the cutter reads the marks before cutting")
    return f"FLIP: {how} and push it against the same corner stops"


def check_two_sided(machine: Machine, tolerance: float | None) -> None:
    """Refuse a two-sided job the profile cannot register (well enough)."""
    reg = machine.registration
    if reg.method == "none":
        raise UserError(f"machine {machine.name!r} has no registration for a two-sided job; "
                        "use --sides one, or give the profile a [registration] method")
    if tolerance is not None and reg.tolerance > tolerance:
        raise UserError(f"machine {machine.name!r} registers the back side within {reg.tolerance:g} mm "
                        f"({reg.method}), not the {tolerance:g} mm asked; use --sides one or a "
                        "machine with finer registration")


def marks(machine: Machine, sheet: tuple[float, float, float, float]) -> list[np.ndarray]:
    """Registration mark outlines (view frame) around the sheet, for method "marks"."""
    reg = machine.registration
    x0, y0, x1, y1 = sheet
    g, L, q = reg.mark_inset, reg.mark_size, reg.mark_square
    left, right, bottom, top = x0 - g, x1 + g, y0 - g, y1 + g
    square = np.array([[left, top], [left + q, top], [left + q, top - q], [left, top - q], [left, top]])
    upper_right = np.array([[right - L, top], [right, top], [right, top - L]])
    lower_left = np.array([[left, bottom + L], [left, bottom], [left + L, bottom]])
    return [square, upper_right, lower_left]


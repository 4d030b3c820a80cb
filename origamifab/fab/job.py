"""The Job type: output of `plan`, input of `encode` (DESIGN.md, Stages).

A Job is everything a machine needs and nothing it must still decide: one or two sides, each an
ordered list of passes, each pass an ordered list of strokes that are exactly the tool-down
(pen-down, blade-down, laser-on) polylines, dashes already applied, in millimetres in the
machine's own coordinate frame (origin and axis directions of the profile). Encoders only
translate a Job into a protocol; simulated devices record what they execute in the same frame,
so a test compares the two directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class PassSettings:
    """How one pass is run: the profile's operation block, resolved."""

    speed: float  # mm/s while the tool is down
    power: float | None = None  # laser power, 0..1 of full scale
    force: float | None = None  # cutter/plotter force in the device's own units
    repeats: int = 1  # how many times each stroke is run
    tool: int = 1  # pen / tool holder number
    offset: float = 0.0  # blade offset, mm (GPGL FC; 0 for pens, styluses, lasers)


@dataclass
class Pass:
    """One operation on one side: ordered tool-down strokes (each a (k, 2) array, mm)."""

    operation: str  # "score-mountain", "score-valley", "perforate", "cut", "draw", "register"
    settings: PassSettings
    strokes: list[np.ndarray] = field(default_factory=list)

    def length(self) -> float:
        """Tool-down length of one repeat, mm."""
        return float(sum(np.linalg.norm(np.diff(s, axis=0), axis=1).sum() for s in self.strokes))

    def runs(self) -> list[np.ndarray]:
        """The strokes as the tool runs them: each stroke `repeats` times in a row, every other
        repeat reversed so the tool never travels back to the start. Encoders and simulators
        both follow this sequence."""
        out: list[np.ndarray] = []
        for s in self.strokes:
            for r in range(max(1, self.settings.repeats)):
                out.append(s if r % 2 == 0 else s[::-1])
        return out


@dataclass
class Side:
    """One face-up placement of the sheet: 'front' or 'back', with its passes in run order."""

    name: str  # "front" or "back"
    passes: list[Pass] = field(default_factory=list)
    instruction: str = ""  # what the user must do before this side (e.g. how to flip)
    marks: list[np.ndarray] = field(default_factory=list)  # registration marks printed on this
    # side for the machine's sensor to read (machine mm; never tool-down, so not a Pass)


@dataclass
class Job:
    """A planned job: sides in run order, sheet size and placement, the machine it is for."""

    machine_name: str
    sides: list[Side]
    sheet_size: tuple[float, float]  # mm
    sheet_origin: tuple[float, float]  # machine mm of the sheet's lower-left corner (front side)
    travel_speed: float  # mm/s for tool-up moves
    meta: dict = field(default_factory=dict)

"""G-code encoder for GRBL 1.1 lasers: Job side -> list of lines (encode stage).

G21 (mm), G90 (absolute); each pass runs under M4 (dynamic power: off when the head stops) or
the profile's M3; every travel move is `G0 ... S0` and every stroke starts `G1 ... S<power>
F<feed>`, so the laser is off on every G0 whatever the firmware's laser mode. S is the profile's
power scaled to the [$31, $30] range of [laser]; feeds are mm/min. M5 ends every pass, comes
before any pause (M0) and ends the file. Comments (;) say the machine, the side, the sheet and,
for a back side, the flip to do first.
"""

from __future__ import annotations

import math
import textwrap

import numpy as np

from .. import __version__
from ..fab.job import Job
from ..fab.machine import Machine
from .program import side_title


def _fmt(v: float, decimals: int) -> str:
    text = f"{v:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def s_value(machine: Machine, power: float) -> float:
    """Spindle word for a power fraction, in the profile's $31..$30 range."""
    assert machine.laser is not None
    return machine.laser.s_min + power * (machine.laser.s_max - machine.laser.s_min)


def header(job: Job, machine: Machine, index: int) -> list[str]:
    side = job.sides[index]
    w, h = job.sheet_size
    x, y = job.sheet_origin
    lines = [f"; origamifab {__version__} - machine {machine.name} - {side_title(job, index)}",
             f"; sheet {w:.1f} x {h:.1f} mm, corner at X{x:.1f} Y{y:.1f} (machine mm)",
             f"; {len(side.passes)} passes; needs GRBL laser mode ($32=1) and $30={machine.laser.s_max:g}"]
    if side.instruction:
        lines += _wrap(f"BEFORE RUNNING: {side.instruction}")
    if len(job.sides) > 1:
        other = [s.name for s in job.sides if s is not side]
        lines.append(f"; this is the {side.name.upper()} side; the {other[0]} side is a separate file")
    return lines


def _wrap(text: str) -> list[str]:
    """A comment as lines of at most 80 characters (GRBL's line buffer; the 128-byte receive
    buffer must hold any single line)."""
    return ["; " + part for part in textwrap.wrap(text, 78)]


def commands(job: Job, machine: Machine, index: int, with_header: bool = True) -> list[bytes]:
    """The G-code program for side `index` of `job`, one newline-terminated line per item."""
    decimals = max(0, math.ceil(math.log10(machine.per_mm) - 1e-9))
    mode = machine.laser.mode
    out: list[str] = header(job, machine, index) if with_header else []
    out += ["G21", "G90", "M5"]
    for p in job.sides[index].passes:
        st = p.settings
        s_on = _fmt(s_value(machine, st.power or 0.0), 1)
        feed = _fmt(st.speed * 60.0, 0)
        out.append(f"; pass {p.operation}: {st.speed:g} mm/s, power {100 * (st.power or 0):g}%, "
                   f"x{st.repeats}, {len(p.strokes)} strokes")
        out.append(f"{mode} S0")
        here = None
        for stroke in p.runs():
            pts = np.asarray(stroke)
            xy = [(_fmt(x, decimals), _fmt(y, decimals)) for x, y in pts]
            if here != xy[0]:
                out.append(f"G0 X{xy[0][0]} Y{xy[0][1]} S0")
            first = True
            for x, y in xy[1:]:
                if first:
                    out.append(f"G1 X{x} Y{y} S{s_on} F{feed}")
                    first = False
                else:
                    out.append(f"G1 X{x} Y{y}")
            here = xy[-1]
        out.append("M5")
    out += ["G0 X0 Y0 S0", "M5", "; end"]
    return [(line + "\n").encode("ascii") for line in out]


def paused(job: Job, machine: Machine) -> list[bytes]:
    """Both sides in one program with a safe pause: M5, then M0 with the flip instruction.

    GRBL's M0 waits for cycle start (~) with the laser off; use only where the operator can
    reach the sheet with the machine idle."""
    out = commands(job, machine, 0)
    for i in range(1, len(job.sides)):
        side = job.sides[i]
        note = _wrap(f"PAUSE (M0): {side.instruction}; then press cycle start (~)")
        out += [b"M5\n"] + [(line + "\n").encode("ascii") for line in note] + [b"M0\n"]
        out += commands(job, machine, i, with_header=False)
    return out

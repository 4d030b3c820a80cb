"""Follow the modal state of a G-code program line by line (position, laser, feed, units).

Place in the pipeline: the GRBL streamer of the `send` stage uses it to resume a job from a line
(re-send units, distance mode, laser state, feed and position first), to find the job's bounding
box for --frame and for the travel check, to rescale S words to the controller's $30, and to
tell which line a stopped machine was on. It understands what our G-code encoder writes and
what GRBL accepts: G0/G1/G2/G3 (arc end points only), G20/G21, G90/G91, G92, M3/M4/M5, F and S.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

_WORD = re.compile(r"([A-Z])([-+]?(?:\d+\.?\d*|\.\d+))")


def strip_line(line: str) -> str:
    """The line as GRBL keeps it: comments and whitespace removed, upper case."""
    out = []
    depth = False
    for ch in line:
        if depth:
            depth = ch != ")"
            continue
        if ch == "(":
            depth = True
        elif ch == ";":
            break
        elif not ch.isspace():
            out.append(ch.upper())
    return "".join(out)


def words(line: str) -> list[tuple[str, float]]:
    return [(m.group(1), float(m.group(2))) for m in _WORD.finditer(strip_line(line))]


@dataclass(frozen=True)
class ModalState:
    """State before (or after) a line: what a resumed job must re-establish."""

    x: float = 0.0  # work mm
    y: float = 0.0
    motion: int = 0
    absolute: bool = True
    inches: bool = False
    feed: float = 0.0
    spindle: int = 5  # 3, 4 or 5
    power: float = 0.0

    @property
    def laser_on(self) -> bool:
        return self.spindle in (3, 4) and self.power > 0


def step(state: ModalState, line: str) -> ModalState:
    """The state after `line`."""
    s = state
    ws = words(line)
    scale = 25.4 if s.inches else 1.0
    for letter, v in ws:
        if letter == "G":
            g = int(v) if v == int(v) else v
            if g in (20, 21):
                s = replace(s, inches=g == 20)
                scale = 25.4 if g == 20 else 1.0
            elif g in (90, 91):
                s = replace(s, absolute=g == 90)
            elif g in (0, 1, 2, 3):
                s = replace(s, motion=int(g))
        elif letter == "M" and int(v) in (3, 4, 5):
            s = replace(s, spindle=int(v))
        elif letter == "M" and int(v) in (2, 30):
            s = replace(s, spindle=5, absolute=True, motion=1)
    values = {k: v for k, v in ws if k not in "GM"}
    if "F" in values:
        s = replace(s, feed=values["F"] * scale)
    if "S" in values:
        s = replace(s, power=values["S"])
    if any(g == 92 for k, g in ws if k == "G"):
        return s  # G92 redefines the work position without moving
    if "X" in values or "Y" in values:
        if s.absolute:
            s = replace(s, x=values.get("X", s.x / scale) * scale, y=values.get("Y", s.y / scale) * scale)
        else:
            s = replace(s, x=s.x + values.get("X", 0.0) * scale, y=s.y + values.get("Y", 0.0) * scale)
    return s


def states(lines: list[str]) -> list[ModalState]:
    """states[i] is the state before lines[i]; states[len(lines)] the final state."""
    out = [ModalState()]
    for line in lines:
        out.append(step(out[-1], line))
    return out


def burn_bounds(lines: list[str]) -> tuple[float, float, float, float] | None:
    """(xmin, ymin, xmax, ymax) of the laser-on moves (end points; arcs by their end points)."""
    xs: list[float] = []
    ys: list[float] = []
    st = states(lines)
    for i, line in enumerate(lines):
        a, b = st[i], st[i + 1]
        if b.motion in (1, 2, 3) and b.laser_on and (a.x, a.y) != (b.x, b.y):
            xs += [a.x, b.x]
            ys += [a.y, b.y]
    if not xs:
        return None
    return min(xs), min(ys), max(xs), max(ys)


def all_bounds(lines: list[str]) -> tuple[float, float, float, float] | None:
    """(xmin, ymin, xmax, ymax) of every position the program visits."""
    st = states(lines)
    moved = [s for i, s in enumerate(st[1:]) if (s.x, s.y) != (st[i].x, st[i].y)]
    if not moved:
        return None
    xs = [s.x for s in moved] + [st[0].x]
    ys = [s.y for s in moved] + [st[0].y]
    return min(xs), min(ys), max(xs), max(ys)


def resume_preamble(state: ModalState) -> list[str]:
    """Lines that bring a freshly reset controller to `state` with the laser off during the move."""
    unit = "G20" if state.inches else "G21"
    scale = 25.4 if state.inches else 1.0
    out = ["M5", unit, "G90", f"G0X{state.x / scale:.3f}Y{state.y / scale:.3f}"]
    if not state.absolute:
        out.append("G91")
    if state.spindle in (3, 4):
        out.append(f"M{state.spindle}S{state.power:g}")
    elif state.power:
        out.append(f"S{state.power:g}")
    motion = f"G{state.motion}" if state.motion in (0, 1) else "G1"
    out.append(f"{motion}F{state.feed / scale:g}" if state.feed > 0 else motion)
    return out


_S_WORD = re.compile(r"S([-+]?(?:\d+\.?\d*|\.\d+))", re.IGNORECASE)


def rescale_power(lines: list[str], assumed_max: float, device_max: float) -> list[str]:
    """Rewrite every S word from a 0..assumed_max scale to the controller's 0..device_max ($30)."""
    if assumed_max <= 0 or math.isclose(assumed_max, device_max):
        return list(lines)
    k = device_max / assumed_max

    def fix(m: re.Match) -> str:
        return f"S{float(m.group(1)) * k:.4g}"

    return [_S_WORD.sub(fix, strip_line(line)) for line in lines]


RESUME_WINDOW = 64  # lines before the first unanswered one where a stopped machine can still be
# (GRBL's planner holds 16 moves, some 32-bit ports' more; a few lines hold no move)


def line_at(lines: list[str], position: tuple[float, float], last: int, first: int = 0, tol: float = 0.05) -> int:
    """Index of the line to resume from for a machine stopped at `position`: the earliest of the
    lines first .. last whose move contains it, or the next line where the position is that
    move's end; `first` where none does. The earliest: a job passes the same place again (the
    outline cut twice, crossing creases), and resuming at a later pass would leave out what lies
    between; an earlier one burns a little twice at worst.

    Used after a stop to resume where the machine really was: GRBL acknowledges a line when it
    enters the planner, moves before it runs (the caller gives `first` RESUME_WINDOW lines before
    the first line not acknowledged)."""
    st = states(lines[: last + 1])
    px, py = position
    for i in range(max(first, 0), min(last, len(lines) - 1) + 1):
        a, b = st[i], st[i + 1]
        if (a.x, a.y) == (b.x, b.y):
            continue
        dx, dy = b.x - a.x, b.y - a.y
        t = ((px - a.x) * dx + (py - a.y) * dy) / (dx * dx + dy * dy)
        if math.hypot(a.x + min(max(t, 0.0), 1.0) * dx - px, a.y + min(max(t, 0.0), 1.0) * dy - py) <= tol:
            return i if t < 1.0 - 1e-9 else i + 1
    return max(first, 0)

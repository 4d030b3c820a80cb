"""Preview of a Job: a summary and a picture of what the machine will do (before encode/send).

`summarize` measures the job (sheet, passes, creases, scored and travel length, and a run-time
estimate: every tool-down segment and travel move accelerates from rest to its speed and back
with the profile's acceleration, a trapezoidal profile; with no acceleration given, constant
speed). `render` draws every side on its bed seen from above: the sheet, each pass in its
colour with the dashes as they will be run, travel moves dotted, registration marks; PNG or SVG
by the suffix, with matplotlib's Agg backend and one LineCollection per pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import UserError
from ..fileio import atomic_open
from .job import Job, Side
from .machine import Machine
from .style import color


@dataclass
class Summary:
    """What a job is, in numbers a user can check before running it."""

    machine: str
    sheet_size: tuple[float, float]  # mm
    sides: int
    passes: int
    creases: int
    strokes: int
    scored_length: float  # mm tool-down, repeats included
    travel_length: float  # mm tool-up
    run_time: float  # s, estimate
    notes: list[str]

    def text(self) -> str:
        w, h = self.sheet_size
        minutes, seconds = divmod(int(round(self.run_time)), 60)
        lines = [
            f"machine      {self.machine}",
            f"sheet        {w:.1f} x {h:.1f} mm",
            f"sides        {self.sides}",
            f"passes       {self.passes}",
            f"creases      {self.creases}",
            f"strokes      {self.strokes}",
            f"scored       {self.scored_length / 1000:.2f} m",
            f"travel       {self.travel_length / 1000:.2f} m",
            f"run time     ~{minutes} min {seconds:02d} s (estimate)",
        ]
        lines += [f"note         {n}" for n in self.notes]
        return "\n".join(lines)


def move_time(length: np.ndarray, speed: float, accel: float) -> float:
    """Total time of moves of the given lengths, each from rest to rest (trapezoid or triangle)."""
    length = np.asarray(length, dtype=np.float64)
    if accel <= 0:
        return float(length.sum() / speed)
    ramp = speed * speed / accel  # length needed to reach speed and stop again
    full = length >= ramp
    t = np.where(full, length / speed + speed / accel, 2.0 * np.sqrt(length / accel))
    return float(t.sum())


def travel_moves(side: Side, start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(k, 2, 2) travel segments of one side from `start` and back to it, and where it ends."""
    here = np.asarray(start, dtype=np.float64)
    segs = []
    for p in side.passes:
        for s in p.runs():
            if np.hypot(*(s[0] - here)) > 1e-9:
                segs.append((here, s[0]))
            here = s[-1]
    if np.hypot(*(here - start)) > 1e-9:
        segs.append((here, np.asarray(start, float)))
    return (np.array(segs, dtype=np.float64).reshape(-1, 2, 2), here)


def summarize(job: Job, machine: Machine) -> Summary:
    """Measure a job (see the module docstring)."""
    start = np.zeros(2)
    scored = travel = run = 0.0
    strokes = passes = 0
    for side in job.sides:
        for p in side.passes:
            passes += 1
            strokes += len(p.strokes)
            runs = p.runs()
            seg = np.concatenate([np.linalg.norm(np.diff(s, axis=0), axis=1) for s in runs]) if runs else np.zeros(0)
            scored += float(seg.sum())
            run += move_time(seg, p.settings.speed, machine.acceleration)
        moves, _ = travel_moves(side, start)
        lengths = np.linalg.norm(moves[:, 1] - moves[:, 0], axis=1)
        travel += float(lengths.sum())
        run += move_time(lengths, job.travel_speed, machine.acceleration)
    return Summary(machine=job.machine_name, sheet_size=job.sheet_size, sides=len(job.sides),
                   passes=passes, creases=int(job.meta.get("creases", 0)), strokes=strokes,
                   scored_length=scored, travel_length=travel, run_time=run,
                   notes=list(job.meta.get("notes", [])))


def _draw_side(ax, job: Job, machine: Machine, side: Side) -> None:
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon, Rectangle

    W, H = machine.bed.width, machine.bed.height
    ax.add_patch(Rectangle((0, 0), W, H, facecolor="#e8e8e8", edgecolor="#888888", lw=0.8))
    x, y = job.sheet_origin
    w, h = job.sheet_size
    corners = machine.to_view(np.array([[x, y], [x + w, y + h]]))
    lo = corners.min(axis=0)
    ax.add_patch(Rectangle(tuple(lo), w, h, facecolor="white", edgecolor="#bbbbbb", lw=0.5))
    for i, p in enumerate(side.passes):
        segs = [machine.to_view(s) for s in p.strokes]
        ax.add_collection(LineCollection(segs, colors=color(p.operation), linewidths=0.6,
                                         label=f"{i + 1} {p.operation} ({len(p.strokes)})"))
    moves, _ = travel_moves(side, np.zeros(2))
    if len(moves):
        ax.add_collection(LineCollection(machine.to_view(moves), colors="#808080", linewidths=0.4,
                                         linestyles=":", label="travel"))
    for k, m in enumerate(side.marks):
        v = machine.to_view(m)
        if k == 0:
            ax.add_patch(Polygon(v, closed=True, facecolor="black", edgecolor="black"))
        else:
            ax.plot(v[:, 0], v[:, 1], color="black", lw=1.0)
    origin = machine.to_view(np.zeros(2))
    ax.plot([origin[0]], [origin[1]], marker="o", color="black", ms=3)
    ax.set_xlim(-0.02 * W, 1.02 * W)
    ax.set_ylim(-0.02 * H, 1.02 * H)
    ax.set_aspect("equal")
    ax.set_title(f"{side.name} side" + (f"\n{side.instruction}" if side.instruction else ""),
                 fontsize=7, wrap=True)
    ax.legend(loc="upper right", fontsize=6, framealpha=0.8)
    ax.tick_params(labelsize=6)


def render(job: Job, machine: Machine, path: str | Path) -> Path:
    """Draw the job to a PNG or SVG file (atomically); returns the path."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".png", ".svg"):
        raise UserError(f"{Path(path).name}: a preview is .png or .svg, not {suffix or '(no suffix)'!r}")
    from matplotlib.figure import Figure  # no pyplot: the Agg canvas, whatever the user's backend

    n = len(job.sides)
    aspect = machine.bed.height / machine.bed.width
    fig = Figure(figsize=(5.5 * n, 5.5 * aspect + 0.9), dpi=130)
    axes = [fig.add_subplot(1, n, i + 1) for i in range(n)]
    for ax, side in zip(axes, job.sides):
        _draw_side(ax, job, machine, side)
    s = summarize(job, machine)
    fig.suptitle(f"{machine.name}: sheet {s.sheet_size[0]:.0f} x {s.sheet_size[1]:.0f} mm, {s.creases} creases, "
                 f"scored {s.scored_length / 1000:.2f} m, travel {s.travel_length / 1000:.2f} m, "
                 f"~{math.ceil(s.run_time / 60)} min", fontsize=8)
    fig.tight_layout()
    with atomic_open(path, "wb") as handle:
        fig.savefig(handle, format=suffix[1:])
    return Path(path)

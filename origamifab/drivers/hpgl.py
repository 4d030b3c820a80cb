"""HP-GL encoder: Job side -> list of HP-GL commands (encode stage).

IN; then per pass SP (pen/tool), VS (speed, cm/s), FS (force, when the profile sets force), and
PU/PD in absolute device units (the profile's units per mm) of the machine frame. Strokes that
start where the last one ended keep the pen down. HP-GL has no comments and no pause, so a
two-sided job is one file per side (see program.side_path).
"""

from __future__ import annotations

import numpy as np

from ..fab.job import Job
from ..fab.machine import Machine

POINTS_PER_PD = 32


def _num(v: float) -> str:
    return f"{round(v, 1):g}"


def commands(job: Job, machine: Machine, index: int) -> list[bytes]:
    """The HP-GL program for side `index` of `job`, one command per item."""
    out: list[str] = ["IN;", "PA;"]
    scale = machine.per_mm
    here: tuple[int, int] | None = None
    for p in job.sides[index].passes:
        out.append(f"SP{p.settings.tool};")
        out.append(f"VS{_num(p.settings.speed / 10.0)};")
        if p.settings.force is not None:
            out.append(f"FS{_num(p.settings.force)};")
        for stroke in p.runs():
            pts = np.rint(np.asarray(stroke) * scale).astype(np.int64)
            first = (int(pts[0, 0]), int(pts[0, 1]))
            if here != first:
                out.append(f"PU{first[0]},{first[1]};")
            rest = pts[1:]
            for k in range(0, len(rest), POINTS_PER_PD):
                chunk = rest[k:k + POINTS_PER_PD]
                out.append("PD" + ",".join(f"{x},{y}" for x, y in chunk) + ";")
            here = (int(pts[-1, 0]), int(pts[-1, 1]))
        out.append("PU;")
        here = None
    out += ["PU0,0;", "SP0;"]
    return [c.encode("ascii") for c in out]

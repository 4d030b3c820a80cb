"""GP-GL encoder (Graphtec / Silhouette dialect): Job side -> list of commands (encode stage).

Every command ends with ETX (0x03); coordinates are device units (the profile's per_mm, 20 on
these machines) written y first, in the machine frame (origin upper-left of the media, y along
the feed). Per pass: J (tool holder), FC (blade offset, device units), ! (speed, cm/s), FX
(pressure). Strokes are M (move) then D (draw) per point; H homes at the end. A side with
registration marks (Silhouette) starts with TB123 (read the printed marks) spanning the mark
frame. Model-specific setup (media, orientation, track enhancing) is left to the device's
panel: the program keeps to the subset the Silhouette and Graphtec machines share.
The device-control escapes (ESC EOT init, ESC ENQ status) belong to the driver, not the program.
GP-GL has no pause, so a two-sided job is one file per side.
"""

from __future__ import annotations

import numpy as np

from ..fab.job import Job
from ..fab.machine import Machine

ETX = "\x03"


def commands(job: Job, machine: Machine, index: int) -> list[bytes]:
    """The GP-GL program for side `index` of `job`, one ETX-terminated command per item."""
    scale = machine.per_mm
    side = job.sides[index]
    out: list[str] = []
    if side.marks:
        pts = np.concatenate(side.marks)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        h, w = np.rint((hi - lo) * scale).astype(int)[::-1]
        top, left = np.rint(lo * scale).astype(int)[::-1]
        out.append(f"TB123,{h},{w},{top},{left}")
    here: tuple[int, int] | None = None
    for p in side.passes:
        out.append(f"J{p.settings.tool}")
        out.append(f"FC{int(round(p.settings.offset * scale))}")
        out.append(f"!{max(1, int(round(p.settings.speed / 10.0)))}")
        out.append(f"FX{int(round(p.settings.force or 1))}")
        for stroke in p.runs():
            pts = np.rint(np.asarray(stroke) * scale).astype(np.int64)
            first = (int(pts[0, 0]), int(pts[0, 1]))
            if here != first:
                out.append(f"M{first[1]},{first[0]}")
            out.extend(f"D{y},{x}" for x, y in pts[1:])
            here = (int(pts[-1, 0]), int(pts[-1, 1]))
        here = None
    out += ["M0,0", "H"]
    return [(c + ETX).encode("ascii") for c in out]

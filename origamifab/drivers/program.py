"""What every encoder shares: a side's program as a list of commands, and per-side file names.

An encoder (hpgl.py, gpgl.py, gcode.py) turns one Side of a Job into a list of commands, each
the bytes of one protocol command with its terminator (`;` for HP-GL, ETX for GP-GL, a newline
for G-code), so the streaming drivers (issue 6) can send and count them one by one; `join`
makes the file. A two-sided job is one program per side: `side_path` names their files so they
cannot be mixed up (bunny.front.gcode / bunny.back.gcode).
"""

from __future__ import annotations

from pathlib import Path

from ..fab.job import Job


def join(commands: list[bytes]) -> bytes:
    """The file holding a program."""
    return b"".join(commands)


def side_path(path: str | Path, side: str, n_sides: int) -> Path:
    """File for one side: the path itself for a one-sided job, else NAME.<side>.SUFFIX."""
    p = Path(path)
    if n_sides == 1:
        return p
    return p.with_name(f"{p.stem}.{side}{p.suffix}")


def side_title(job: Job, index: int) -> str:
    """'front side (1 of 2)' and the like."""
    side = job.sides[index]
    return f"{side.name} side ({index + 1} of {len(job.sides)})"

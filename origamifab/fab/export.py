"""Write a Job to files, the format chosen by the output suffix (encode stage entry point).

Machine formats (.hpgl/.plt, .gpgl/.gp, .gcode/.nc) must match the profile's protocol; .svg
and .dxf work for every machine. A two-sided job is one file per side (NAME.front.SUFFIX,
NAME.back.SUFFIX), except G-code with `pause=True`: one file with M5 + M0 between the sides.
Every file is written atomically.
"""

from __future__ import annotations

from pathlib import Path

from ..drivers import gcode, gpgl, hpgl
from ..drivers.program import join, side_path
from ..errors import UserError
from ..fileio import check_writable, write_bytes
from .export_dxf import side_dxf
from .export_svg import side_svg
from .job import Job
from .machine import Machine

PROTOCOL_OF = {".hpgl": "hpgl", ".plt": "hpgl", ".gpgl": "gpgl", ".gp": "gpgl",
               ".gcode": "gcode", ".nc": "gcode"}
SUFFIXES = tuple(PROTOCOL_OF) + (".svg", ".dxf")
ENCODERS = {"hpgl": hpgl.commands, "gpgl": gpgl.commands, "gcode": gcode.commands}


def side_bytes(job: Job, machine: Machine, index: int, suffix: str) -> bytes:
    """The file contents of one side in the format of `suffix`."""
    if suffix == ".svg":
        return side_svg(job, machine, index).encode("utf-8")
    if suffix == ".dxf":
        return side_dxf(job, machine, index)
    return join(ENCODERS[PROTOCOL_OF[suffix]](job, machine, index))


def check_format(path: str | Path, machine: Machine) -> str:
    """The output suffix, checked against the machine, and the output's folder; UserError if it
    cannot be written."""
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise UserError(f"{Path(path).name}: unknown output format {suffix or '(no suffix)'!r}; "
                        f"expected one of {', '.join(SUFFIXES)}")
    want = PROTOCOL_OF.get(suffix)
    if want is not None and want != machine.protocol:
        mine = [s for s, p in PROTOCOL_OF.items() if p == machine.protocol]
        raise UserError(f"machine {machine.name!r} speaks {machine.protocol}, not {want}; write "
                        f"{' or '.join(mine)} (or .svg / .dxf)")
    check_writable(path)
    return suffix


def export(job: Job, machine: Machine, path: str | Path, pause: bool = False) -> list[Path]:
    """Write `job` to `path` (one file per side unless `pause`); returns the files written."""
    suffix = check_format(path, machine)
    if pause and len(job.sides) > 1:
        if suffix not in (".gcode", ".nc"):
            raise UserError(f"only G-code has a safe pause (M0); {suffix} files are written one per side")
        data = join(gcode.paused(job, machine))
        write_bytes(path, data)
        return [Path(path)]
    written = []
    contents = [(side_path(path, s.name, len(job.sides)), side_bytes(job, machine, i, suffix))
                for i, s in enumerate(job.sides)]
    for target, data in contents:
        write_bytes(target, data)
        written.append(target)
    return written

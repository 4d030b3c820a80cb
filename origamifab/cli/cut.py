"""`origamifab cut INPUT --device URL`: design or read, plan, preview, confirm, then run the machine.

The whole `send` stage from the command line: the job is planned for the machine (named with
--machine, or identified from what the device answers), the summary printed and the preview
written, and nothing moves before "Start? [y/N]" (or --yes). Each side streams with a progress
bar; between sides it asks for the flip. Any fault exits 3 saying what the device said, how far
the job got and the exact command that resumes it. Ctrl-C pauses (feed hold on GRBL) and asks
to resume or abort; abort leaves the laser off.
"""

from __future__ import annotations

import shlex
import sys
from dataclasses import dataclass
from pathlib import Path

import click

from ..errors import DeviceError, UserError
from ._design_options import (as_arguments, design_options, for_input, sheet_option, terminal_status,
                              with_machine_sheet)


def _interactive() -> bool:
    try:
        return sys.stdin.isatty()
    except (AttributeError, ValueError):
        return False


def _confirm(question: str) -> bool:
    answer = click.prompt(f"{question} [y/N]", default="", show_default=False, err=True)
    return answer.strip().lower() in ("y", "yes")


def _on_interrupt(status) -> str:
    """Ctrl-C during a run: ask (on a terminal) whether to resume; otherwise abort."""
    where = ""
    if status is not None and getattr(status, "work_xy", None):
        x, y = status.work_xy
        where = f" at X{x:.1f} Y{y:.1f}"
    click.echo(f"\npaused{where} (laser off / tool held).", err=True)
    if not _interactive():
        return "abort"
    try:
        answer = click.prompt("[r]esume or [a]bort?", default="a", err=True)
    except (click.Abort, KeyboardInterrupt, EOFError):
        return "abort"
    return "resume" if answer.strip().lower().startswith("r") else "abort"


def _resume_command(ctx_args: dict, side: str, line: int) -> str:
    parts = ["origamifab", "cut", ctx_args["input_path"]]
    for key, flag in (("machine", "--machine"), ("device", "--device"), ("sides", "--sides"),
                      ("scale", "--scale"), ("place", "--place"), ("perforate", "--perforate"),
                      ("tolerance", "--tolerance")):
        value = ctx_args.get(key)
        if value not in (None, "", "corner" if key == "place" else None):
            parts += [flag, str(value)]
    parts += [flag for key, flag in (("home", "--home"), ("set_laser_mode", "--set-laser-mode"),
                                     ("ignore_laser_mode", "--ignore-laser-mode")) if ctx_args.get(key)]
    if ctx_args.get("timeout") is not None:
        parts += ["--timeout", f"{ctx_args['timeout']:g}"]
    parts += as_arguments(ctx_args.get("design", {}))
    parts += ["--start-side", side, "--start-line", str(line)]
    return " ".join(shlex.quote(p) for p in parts)


@click.command("cut")
@click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False))
@click.option("--device", "-d", required=True,
              help="Where the machine is: /dev/ttyUSB0, COM3, socket://HOST:PORT, rfc2217://..., "
                   "usb://, or sim://grbl|hpgl|gpgl (see `origamifab devices`).")
@click.option("--machine", "-m", default=None,
              help="Machine profile name or .toml path; without it the device is asked what it is.")
@click.option("--yes", "-y", is_flag=True, help="Do not ask before starting or before the flip.")
@click.option("--sides", type=click.Choice(["one", "two"]), default=None,
              help="Score from both sides (flip between) or all from the front; default from the profile.")
@click.option("--scale", default=None, help="Scale factor, or 'fit' to fill the bed.")
@click.option("--place", default="corner", show_default=True,
              help="'corner', 'center', or X,Y machine mm of the sheet's corner.")
@click.option("--perforate", default="", help="Assignments to perforate instead of score, e.g. V or M,V.")
@click.option("--tolerance", type=float, default=None, help="Registration (mm) the back side must reach.")
@click.option("--start-line", type=click.IntRange(min=1), default=None,
              help="Resume: start at this line (G-code) or command (HP-GL, GP-GL), 1-based.")
@click.option("--start-side", default=None, help="Resume: the side --start-line is on (front/back).")
@click.option("--frame", is_flag=True, help="Trace the job's bounding box with the laser off / tool up first.")
@click.option("--check", is_flag=True, help="GRBL: run the job in check mode ($C) before cutting.")
@click.option("--home", is_flag=True, help="GRBL: home ($H) when the controller is locked after reset.")
@click.option("--set-laser-mode", is_flag=True, help="GRBL: write $32=1 when laser mode is off.")
@click.option("--ignore-laser-mode", is_flag=True, help="GRBL: run a laser job even without $32=1.")
@click.option("--timeout", type=float, default=None,
              help="Seconds without an answer before giving up (default from the profile).")
@click.option("--preview", "preview_path", default=None, type=click.Path(dir_okay=False),
              help="Where to write the preview picture (.png/.svg); default INPUT-stem.preview.png here.")
@design_options
@sheet_option
def command(input_path, device, machine, yes, sides, scale, place, perforate, tolerance, start_line,
            start_side, frame, check, home, set_laser_mode, ignore_laser_mode, timeout, preview_path,
            **design):
    """Plan INPUT (.fold or mesh), show the preview, then score it on the machine at --device."""
    from ..drivers.identify import identify, pick_machine
    from ..drivers.session import SESSIONS, SessionOptions
    from ..drivers.transport import open_port
    from ..fab.export import ENCODERS
    from ..fab.machine import get_machine
    from ..fab.plan import plan
    from ..fab.source import load_pattern
    from ._job import _parse_perforate, _parse_place

    choices = for_input(input_path, **design)
    args = dict(input_path=input_path, machine=machine, device=device, sides=sides, scale=scale,
                place=place, perforate=perforate, tolerance=tolerance, home=home, set_laser_mode=set_laser_mode,
                ignore_laser_mode=ignore_laser_mode, timeout=timeout, design=choices)
    if not yes and not _interactive():
        raise UserError("refusing to start the machine without a confirmation: there is no terminal "
                        "to ask; look at the preview (origamifab preview) and pass --yes")
    if machine is None:
        protocol, said = identify(device)
        m = pick_machine(protocol, said, device)
        args["machine"] = m.name
        click.echo(f"device at {device}: {said} -> machine profile {m.name}")
    else:
        m = get_machine(machine)
    cp = load_pattern(input_path, status=terminal_status(), **with_machine_sheet(input_path, choices, m))
    job = plan(cp, m, sides=sides, scale=scale, place=_parse_place(place),
               perforate=_parse_perforate(perforate), tolerance=tolerance)
    programs = [ENCODERS[m.protocol](job, m, i) for i in range(len(job.sides))]
    first_side = _first_side([s.name for s in job.sides], programs, start_side, start_line)
    _show(job, m, programs, Path(preview_path) if preview_path else Path(Path(input_path).stem + ".preview.png"))

    opts = SessionOptions(timeout=timeout or (m.serial.timeout if m.serial else 10.0), home=home,
                          set_laser_mode=set_laser_mode, ignore_laser_mode=ignore_laser_mode)
    session = SESSIONS[m.protocol](open_port(device, m), m, opts)
    run = _Run(job.sides[first_side].name)
    try:
        if not _prepare(session, m, programs, first_side, check, frame, yes):
            click.echo("not started")
            return
        _score(session, job, programs, first_side, start_line, yes, run)
    except DeviceError as exc:
        if run.bar is not None:
            run.bar.close()
        raise DeviceError(f"{exc}{_how_far(exc, run, m, args)}") from None
    finally:
        session.close()
    click.echo("job done")


def _first_side(names: list[str], programs: list, start_side: str | None, start_line: int | None) -> int:
    """The side the run starts at (--start-side), --start-line checked against it."""
    first_side = 0
    if start_side is not None:
        if start_side not in names:
            raise UserError(f"--start-side {start_side!r}: this job's sides are {', '.join(names)}")
        first_side = names.index(start_side)
    if start_line is not None and start_line > len(programs[first_side]):
        raise UserError(f"--start-line {start_line}: the {names[first_side]} side has only "
                        f"{len(programs[first_side])} lines")
    return first_side


def _show(job, m, programs: list, preview: Path) -> None:
    """Write the preview and print the job's summary and each side's program size."""
    from ..fab.preview import render, summarize

    render(job, m, preview)
    click.echo(summarize(job, m).text())
    click.echo(f"preview      {preview}")
    for side, prog in zip(job.sides, programs):
        click.echo(f"side {side.name:<7} {len(prog)} {'lines' if m.protocol == 'gcode' else 'commands'}")


@dataclass
class _Run:
    """How far a run has got, for the message when the device stops it."""

    side: str  # the side being run (or to be run first)
    started: bool = False  # whether any side's program has started streaming
    bar: object | None = None  # the running side's progress bar


def _prepare(session, m, programs: list, first_side: int, check: bool, frame: bool, yes: bool) -> bool:
    """Connect, warn where the device is not the profile's, run check mode and framing where
    asked; whether the user says to start (always with --yes)."""
    from ..drivers.identify import mismatch

    said = session.prepare()
    click.echo(f"connected    {said}")
    note = mismatch(m, said)
    if note:
        click.echo(f"warning: {note}", err=True)
    if check:
        if m.protocol == "gcode":
            for prog in programs[first_side:]:
                session.check(prog)
            click.echo("check mode   no errors")
        else:
            click.echo("check mode   only GRBL has one; skipped")
    if frame:
        click.echo("framing the job (laser off / tool up)...")
        session.frame(programs[first_side])
    return yes or _confirm("Start?")


def _score(session, job, programs: list, first_side: int, start_line: int | None, yes: bool, run: _Run) -> None:
    """Stream each side from first_side on (from --start-line on the first), asking for the flip
    before every side after the sheet's first (with --yes, saying what to do)."""
    from ..drivers.progress import Bar
    from ..errors import StreamFault

    for i in range(first_side, len(programs)):
        side = job.sides[i]
        run.side = side.name
        if i > first_side or (i > 0 and start_line is None):
            text = side.instruction or f"turn the sheet over for the {side.name} side"
            if yes:
                click.echo(f"flip: {text}")
            elif not _confirm(f"{text}. Ready?"):
                raise StreamFault(f"stopped before the {side.name} side at your request", said="",
                                  resume_line=1, done=0, total=len(programs[i]))
        first = (start_line - 1) if (start_line and i == first_side) else 0
        run.started = True
        run.bar = Bar()
        session.run(programs[i], first=first, side=side.name, progress=run.bar, on_interrupt=_on_interrupt)
        run.bar.close()
        click.echo(f"side {side.name}: done")


def _how_far(exc: DeviceError, run: _Run, m, args: dict) -> str:
    """The end of a device fault's message: how far the job got, and the command that resumes it."""
    resume = getattr(exc, "resume_line", None)
    total = getattr(exc, "total", None)
    unit = "line" if m.protocol == "gcode" else "command"
    if not run.started:
        return "; nothing was run"
    if resume is None:
        return f"; the {run.side} side stopped part-way"
    got = (f"nothing of the {run.side} side was run" if resume <= 1 else
           f"the {run.side} side got to {unit} {resume - 1} of {total}")
    return f"; {got}; resume with: {_resume_command(args, run.side, resume)}"

"""`origamifab export INPUT --machine NAME -o FILE`: plan and write the job's files."""

from __future__ import annotations

from pathlib import Path

import click

from ._job import build_job, job_options


@click.command("export")
@job_options
@click.option("--output", "-o", required=True, type=click.Path(dir_okay=False),
              help="Output file: .hpgl/.plt, .gpgl/.gp, .gcode/.nc (must match the machine), .svg or .dxf.")
@click.option("--pause", is_flag=True,
              help="G-code only: both sides in one file, with M5 + M0 (pause) for the flip.")
def command(input_path, machine, sides, scale, place, perforate, tolerance, draw, output, pause, **design):
    """Plan INPUT (.fold or mesh) for a machine and write the files to run."""
    from ..fab.export import check_format, export
    from ..fab.machine import get_machine
    from ..fab.preview import summarize

    check_format(output, get_machine(machine))  # fail before the (slow) planning
    job, m = build_job(input_path, machine, sides, scale, place, perforate, tolerance, draw, **design)
    files = export(job, m, output, pause=pause)
    click.echo(summarize(job, m).text())
    for i, f in enumerate(files):
        side = job.sides[i] if len(files) == len(job.sides) else None
        what = f"{side.name} side" if side is not None and len(job.sides) > 1 else "job"
        click.echo(f"wrote {f} ({what})")
    if len(job.sides) > 1 and len(files) > 1:
        click.echo(f"run {files[0].name} first, then: {job.sides[1].instruction}; then run {files[1].name}")
    _warn_stale(Path(output), files)


def _warn_stale(output: Path, files: list) -> None:
    """Say so when files of an earlier export with the same name (but another side count) are
    still there: they are not this job."""
    from ..drivers.program import side_path

    candidates = {output, side_path(output, "front", 2), side_path(output, "back", 2)}
    for stale in sorted(candidates - set(files)):
        if stale.exists():
            click.echo(f"warning: {stale} is left from an earlier export, not this job; delete it", err=True)

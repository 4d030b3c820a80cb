"""`origamifab preview INPUT --machine NAME -o preview.png|svg`: the job drawn, and its summary."""

from __future__ import annotations

import click

from ._job import build_job, job_options


@click.command("preview")
@job_options
@click.option("--output", "-o", required=True, type=click.Path(dir_okay=False),
              help="Picture to write: .png or .svg.")
def command(input_path, machine, sides, scale, place, perforate, tolerance, draw, output, **design):
    """Plan INPUT for a machine, print the summary and draw the job (nothing is sent)."""
    from pathlib import Path

    from ..errors import UserError
    from ..fab.preview import render, summarize

    if Path(output).suffix.lower() not in (".png", ".svg"):
        raise UserError(f"{Path(output).name}: a preview is .png or .svg")
    job, m = build_job(input_path, machine, sides, scale, place, perforate, tolerance, draw, **design)
    render(job, m, output)
    click.echo(summarize(job, m).text())
    click.echo(f"wrote {output}")

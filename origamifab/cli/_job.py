"""Options shared by `export` and `preview`: the input, the machine, the planning choices and,
for a mesh INPUT, the design choices (_design_options)."""

from __future__ import annotations

import click

from ..errors import UserError
from ._design_options import design_options, for_input, sheet_option, terminal_status, with_machine_sheet


def _parse_place(value: str):
    if value in ("corner", "center"):
        return value
    try:
        x, y = (float(v) for v in value.split(","))
    except ValueError:
        raise UserError(f"--place {value!r}: expected 'corner', 'center' or X,Y (machine mm)") from None
    return (x, y)


def _parse_perforate(value: str) -> tuple[str, ...]:
    items = tuple(v.strip().upper() for v in value.split(",") if v.strip())
    for v in items:
        if v not in ("M", "V", "U"):
            raise UserError(f"--perforate {value!r}: expected a comma list of M, V, U")
    return items


def job_options(func):
    """Decorate a click command with INPUT, --machine, the plan options and the design options."""
    options = [
        click.argument("input_path", metavar="INPUT", type=click.Path(dir_okay=False)),
        click.option("--machine", "-m", "machine", required=True,
                     help="Machine profile name (see `origamifab machines`) or a .toml path."),
        click.option("--sides", type=click.Choice(["one", "two"]), default=None,
                     help="Score from both sides (flip between) or all from the front; default from the profile."),
        click.option("--scale", default=None, help="Scale factor, or 'fit' to fill the bed."),
        click.option("--place", default="corner", show_default=True,
                     help="'corner' (near the machine origin), 'center', or X,Y machine mm of the sheet's corner."),
        click.option("--perforate", default="", help="Assignments to perforate instead of score, e.g. V or M,V."),
        click.option("--tolerance", type=float, default=None,
                     help="Registration (mm) the back side must reach; refused if the profile cannot."),
        click.option("--draw", is_flag=True,
                     help="A check plot: everything run with the profile's draw operation (a pen), one side."),
    ]
    for option in reversed(options):
        func = option(func)
    return sheet_option(design_options(func))


def build_job(input_path, machine, sides, scale, place, perforate, tolerance, draw, **design):
    """Load the input (designed with the choices `design` for a mesh) and the profile and plan;
    returns (job, machine)."""
    from ..fab.machine import get_machine
    from ..fab.plan import plan
    from ..fab.source import load_pattern

    choices = for_input(input_path, **design)
    m = get_machine(machine)
    choices = with_machine_sheet(input_path, choices, m)
    place_v = _parse_place(place)
    perf = _parse_perforate(perforate)
    cp = load_pattern(input_path, status=terminal_status(), **choices)
    job = plan(cp, m, sides=sides, scale=scale, place=place_v, perforate=perf, tolerance=tolerance,
               draw=draw)
    return job, m

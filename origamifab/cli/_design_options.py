"""The design choices of a mesh: `design`'s --fold, --flip-tucks and --subdivide, which `cut`,
`export` and `preview` take too for a mesh INPUT (the pattern they plan is then the one
`design` with the same choices writes), and their --sheet: the side of the square sheet a mesh
is designed on, by default the largest the machine takes (at most design's 300 mm)."""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import UserError

DEFAULTS = {"fold": "approximate", "flip_tucks": False, "subdivide": 1, "sheet_mm": None}
FLAGS = {"fold": "--fold", "flip_tucks": "--flip-tucks", "subdivide": "--subdivide", "sheet_mm": "--sheet"}


class _Split(click.ParamType):
    """--subdivide's value: a whole number of at least 1, or "auto"."""

    name = "N|auto"

    def convert(self, value, param, ctx):
        if isinstance(value, int):  # the default
            return value
        text = str(value).strip().lower()
        if text == "auto":
            return text
        if text.isdigit() and int(text) >= 1:
            return int(text)
        self.fail(f"{value!r} is neither a whole number of at least 1 nor 'auto'", param, ctx)


def design_options(func):
    """Decorate a click command with --fold, --flip-tucks and --subdivide."""
    options = [
        click.option("--fold", "fold", type=click.Choice(["approximate", "exact"]), default=DEFAULTS["fold"],
                     show_default=True,
                     help="The folded form designed: approximate (surface exact, tucks as flat fins) or "
                          "exact (crimp and sink creases added, every face isometric within 1e-6, tucks "
                          "behind the surface; exit 1 naming the molecule where that fails)."),
        click.option("--flip-tucks", is_flag=True, default=DEFAULTS["flip_tucks"],
                     help="For a surface with a boundary: fold the tucks to the side the face normals "
                          "point to instead of behind the surface (the paper's Figure 20 (b)); the "
                          "pattern is then the mirror image, folded with its other side showing."),
        click.option("--subdivide", type=_Split(), default=DEFAULTS["subdivide"], metavar="N|auto",
                     help="Split every face N x N first (triangles into N x N triangles, quads into an "
                          "N x N grid), the shape unchanged: for a mesh too coarse for its thickness. "
                          "--root and --cut still name the input's face and vertices; verify splits the "
                          "mesh the same way. auto: the least split of 1 to 6 that designs (with --fold "
                          "exact, that folds exactly), while the split mesh has at most 2000 faces."),
    ]
    for option in reversed(options):
        func = option(func)
    return func


def sheet_option(func):
    """Decorate a job command (cut, export, preview) with --sheet."""
    return click.option("--sheet", "sheet_mm", type=click.FloatRange(min=1.0), default=DEFAULTS["sheet_mm"],
                        metavar="MM", help="For a mesh INPUT: the side of the square sheet it is designed on "
                        "(default: the largest the machine takes, at most 300 mm).")(func)


def with_machine_sheet(input_path: str, choices: dict, machine) -> dict:
    """`choices` with the sheet a mesh INPUT is designed on where --sheet did not say: the
    largest square the machine's bed takes (less margins), at most design's default."""
    from ..fab.plan import usable_area
    from ..origamizer.crease import DEFAULT_SHEET_MM

    if Path(input_path).suffix.lower() == ".fold" or choices.get("sheet_mm") is not None:
        return choices
    return {**choices, "sheet_mm": min(DEFAULT_SHEET_MM, *usable_area(machine))}


def for_input(input_path: str, **choices) -> dict:
    """The design keywords for fab.source.load_pattern: the choices given, for a mesh INPUT. A
    .fold INPUT is already designed, so a choice other than its default is a UserError."""
    given = {k: v for k, v in choices.items() if v != DEFAULTS[k]}
    if given and Path(input_path).suffix.lower() == ".fold":
        flags = ", ".join(FLAGS[k] for k in given)
        raise UserError(f"{flags}: a design choice for a mesh INPUT; {Path(input_path).name} is designed "
                        "already (design the mesh again with it, or drop it)")
    return given


def as_arguments(choices: dict) -> list[str]:
    """The command-line arguments that give `choices` (those other than the defaults)."""
    parts: list[str] = []
    for key, value in choices.items():
        if value == DEFAULTS[key]:
            continue
        parts += [FLAGS[key]] if value is True else [FLAGS[key], str(value)]
    return parts


def terminal_status():
    """A status callback for design that writes each line to stderr where that is a terminal
    (an exact fold takes seconds to minutes a layout), or None: logs and pipes stay clean."""
    import sys

    if not sys.stderr.isatty():
        return None
    return lambda line: click.echo(line, err=True)

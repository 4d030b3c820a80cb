"""The command line: a thin click layer over the library (DESIGN.md: no logic lives only here).

Each subcommand is a module of this package that defines `command`, a click command; `main`
registers every such module it finds, so a new subcommand is a new file. Errors follow DESIGN.md:
an OrigamifabError becomes one line on stderr and its exit status (2 user, 1 design, 3 device);
--debug shows the traceback instead.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

import click

from .. import __version__
from ..errors import OrigamifabError


class _Group(click.Group):
    """A click group that turns library errors into one line and an exit status."""

    def invoke(self, ctx: click.Context):  # type: ignore[override]
        try:
            return super().invoke(ctx)
        except OrigamifabError as exc:
            if ctx.obj and ctx.obj.get("debug"):
                raise
            click.echo(f"origamifab: error: {exc}", err=True)
            ctx.exit(exc.exit_code)
        except KeyboardInterrupt:
            click.echo("origamifab: interrupted", err=True)
            ctx.exit(130)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="origamifab")
@click.option("--debug", is_flag=True, help="Show tracebacks instead of one-line errors.")
@click.pass_context
def main(ctx: click.Context, debug: bool) -> None:
    """origamifab: fold a polyhedral mesh from one sheet, and score that sheet on your machine."""
    ctx.ensure_object(dict)
    ctx.obj["debug"] = debug


def _register() -> None:
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        command = getattr(module, "command", None)
        if isinstance(command, click.Command):
            main.add_command(command)


_register()

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

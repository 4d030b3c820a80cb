"""`origamifab machines` lists the machine profiles; `origamifab machines show NAME` prints one."""

from __future__ import annotations

import click


@click.group("machines", invoke_without_command=True)
@click.pass_context
def command(ctx: click.Context) -> None:
    """List machine profiles (built-in and ~/.config/origamifab/machines)."""
    if ctx.invoked_subcommand is not None:
        return
    from ..fab.machine import list_machines

    for m in list_machines():
        click.echo(f"{m.name:18} {m.protocol:6} {m.bed.width:g} x {m.bed.height:g} mm  {m.description}")


@command.command("show")
@click.argument("name")
def show(name: str) -> None:
    """Print one profile (NAME or a .toml path) and where it comes from."""
    from pathlib import Path

    from ..fab.machine import get_machine

    m = get_machine(name)
    click.echo(f"# {m.source}")
    click.echo(Path(m.source).read_text(encoding="utf-8").rstrip())

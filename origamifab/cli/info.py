"""`origamifab info MESH`: load and validate a mesh, print its topology summary (load stage)."""

from __future__ import annotations

import click


def _component(ctx: click.Context, param: click.Parameter, value: str | None):
    """'largest', a component number, or None."""
    if value is None or value == "largest":
        return value
    if value.isdigit():
        return int(value)
    raise click.BadParameter(f"{value!r} is neither 'largest' nor a component number (0 = largest)")


@click.command(name="info")
@click.argument("mesh", type=click.Path(dir_okay=False, path_type=str))
@click.option("--json", "as_json", is_flag=True, help="Print a JSON object instead of text.")
@click.option(
    "--component",
    metavar="largest|N",
    callback=_component,
    help="Keep one connected component of a mesh with several: the largest, or number N (0 = largest).",
)
def command(mesh: str, as_json: bool, component) -> None:
    """Load and validate MESH (OBJ, OFF, STL, PLY, GLB/glTF); print its topology summary.

    Face orientation is made consistent (outward when closed) silently; other repairs (splitting
    non-planar polygons, dropping unused vertices, keeping one component) are listed as notes. A
    mesh that cannot be used gets a one-line error; face and vertex numbers in messages count
    from 0 in file order.
    """
    import json

    from ..mesh.load import load_mesh
    from ..mesh.summary import summarize

    summary = summarize(load_mesh(mesh, component=component))
    if as_json:
        click.echo(json.dumps(summary.to_json(), indent=2))
    else:
        click.echo(summary.to_text())

"""`origamifab simplify MESH --faces N -o OUT`: a coarser mesh of the same shape, to design
(mesh.simplify: a scanned model's tens of thousands of faces would fold a millimetre each)."""

from __future__ import annotations

import click


@click.command(name="simplify")
@click.argument("mesh", type=click.Path(dir_okay=False, path_type=str))
@click.option("--faces", type=click.IntRange(min=1), required=True, metavar="N",
              help="About how many triangles to keep: a few hundred fold well on a 300 mm sheet "
                   "(the bunny example has 374).")
@click.option("-o", "--output", required=True, metavar="OUT",
              help="The mesh written: .obj, .off, .stl, .ply or .glb.")
def command(mesh: str, faces: int, output: str) -> None:
    """Collapse MESH's edges (quadric error) until about N triangles are left, keeping its
    topology; write the result to OUT for `origamifab design` (look at it first: the pattern folds
    into the coarser mesh). Prints the face counts and the largest deviation from the input."""
    from pathlib import Path

    from ..fileio import check_writable
    from ..mesh.load import load_mesh
    from ..mesh.simplify import simplify
    from ..mesh.write import mesh_suffix, write_mesh

    mesh_suffix(output)  # a bad suffix or folder is refused before the work
    check_writable(output)
    result = simplify(load_mesh(mesh), faces)
    name = result.mesh.name or Path(mesh).name
    if result.faces_before <= faces:
        click.echo(f"{name}: {result.faces_before} faces, no more than {faces}: written as it is")
    else:
        click.echo(f"{name}: {result.faces_before} faces -> {result.mesh.n_faces} triangles, "
                   f"{result.mesh.n_vertices} vertices (largest deviation {100 * result.deviation:.2g}% of its size)")
    write_mesh(result.mesh, output)
    click.echo(f"wrote {output}")

"""`origamifab verify PATTERN.fold MESH`: check a written crease pattern against its mesh with the
independent verifier (pattern/verify.py): congruent surface faces, a convex tiled sheet, the
molecules' shapes, the file against DESIGN.md. Exit 0 when it passes, 1 (design error) when not."""

from __future__ import annotations

import click


@click.command(name="verify")
@click.argument("pattern", type=click.Path(dir_okay=False, path_type=str))
@click.argument("mesh", type=click.Path(dir_okay=False, path_type=str))
@click.option("--json", "json_path", type=click.Path(dir_okay=False, path_type=str),
              help="Also write the result (violations and figures) as JSON to this file.")
@click.option("--max", "max_lines", type=click.IntRange(1), default=20, show_default=True,
              help="Print at most this many violations.")
def command(pattern: str, mesh: str, json_path: str | None, max_lines: int) -> None:
    """Verify PATTERN.fold (written by `origamifab design`) against the MESH it was made from.

    Every violation is listed with where it is (face, edge, vertex or molecule numbers of the
    .fold file; mesh face/edge/vertex numbers count from 0 in file order).
    """
    import json
    from pathlib import Path

    from ..errors import DesignError, UserError
    from ..fileio import write_text
    from ..mesh.load import load_mesh
    from ..pattern.verify import verify_file

    if not Path(pattern).is_file():
        raise UserError(f"{pattern}: no such file; give the .fold file written by `origamifab design`")
    result = verify_file(pattern, load_mesh(mesh))
    if json_path:
        write_text(json_path, json.dumps({
            "ok": result.ok,
            "stats": result.stats,
            "violations": [{"check": v.check, "where": v.where, "detail": v.detail} for v in result.violations],
        }, indent=2) + "\n")
    if result.ok:
        click.echo(f"{Path(pattern).name}: ok ({result.summary()[4:]})")
        return
    click.echo(result.summary(max_lines))
    checks = ", ".join(sorted(result.checks_failed()))
    raise DesignError(f"{Path(pattern).name}: {len(result.violations)} violation(s) ({checks}); "
                      "the pattern does not fold into this mesh")

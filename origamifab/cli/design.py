"""`origamifab design MESH -o OUT.fold ...`: mesh to crease pattern (load -> cut -> solve -> crease)."""

from __future__ import annotations

import click

from ._design_options import design_options, terminal_status

SUFFIXES = (".fold", ".svg", ".dxf", ".obj", ".glb")


def _cut_edge(ctx: click.Context, param: click.Parameter, values: tuple[str, ...]):
    edges = []
    for value in values:
        parts = value.replace(",", "-").split("-")
        if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
            raise click.BadParameter(f"{value!r} is not an edge I-J of two vertex numbers (0-based)")
        edges.append((int(parts[0]), int(parts[1])))
    return edges


TUCK_CONDITIONS = ("10", "11", "13", "14")  # the 3D conditions on the tuck proxy


def tuck_line(conditions: dict) -> str:
    """One line for the 3D conditions: each one's minimum slack and whether it holds (a required
    one always does in a returned layout; (10) and (11) are not required: design --fold exact
    splits edge molecules where they fail, where the layout stays valid)."""
    parts = []
    for key in TUCK_CONDITIONS:
        entry = conditions.get(key)
        if entry is None or entry["min_slack"] is None:
            continue
        state = "ok" if entry["violations"] == 0 else f"fails at {entry['violations']} ({entry['where']})"
        parts.append(f"({key}) slack {entry['min_slack']:.3g} {state}")
    if not parts:
        return ""
    return "3D conditions: " + ", ".join(parts) + "; (10), (11) not required"


SHORT_EDGE_MM = 3.0  # mesh edges shorter than this on the sheet, on average, are hard to fold by hand


def _short_edges(report: dict) -> list[str]:
    """A note where the mesh's edges are short on the sheet (none where they are not)."""
    mm = report.get("mean_edge_mm")
    if mm is None or mm >= SHORT_EDGE_MM:
        return []
    return [f"note: the mesh's edges are {mm:.2g} mm long on the sheet on average, short to fold by hand: a larger "
            "--sheet, or fewer faces (origamifab simplify MESH --faces N -o OUT), gives longer ones"]


def summary_text(report: dict, outputs: list[str]) -> str:
    """The short summary the command prints (also a library helper for the same text)."""
    m = report["molecules"]
    t = report["timings"]
    w, h = report["pattern_size_mm"]
    lines = [
        f"{report['mesh'] or 'mesh'}: {report['faces']} faces"
        + (f" (each input face split {report['subdivide']} x {report['subdivide']})" if report.get("subdivide", 1) != 1 else "")
        + f", {len(report['cut_edges'])} cut edges, root face {report['root_face']}",
        f"molecules: {m['edge_tucking']} edge-tucking (+{m['boundary']} boundary), "
        f"{m['vertex_tucking']} vertex-tucking, {m['splits']} split",
        f"sheet: {report['sheet_mm']:g} mm square (pattern {w:.1f} x {h:.1f} mm, scale {report['mesh_scale']:.4g} mm per mesh unit)",
        f"efficiency: {report['efficiency']:.3f} (mesh area / smallest square holding the sheet)",
        *_short_edges(report),
        "time: " + ", ".join(f"{k} {t[k] * 1000:.0f} ms" for k in ("load", "cut", "solve", "crease", "total")),
    ]
    worst = [(k, e["min_slack"]) for k, e in report["conditions"].items()
             if e["required"] and e["min_slack"] is not None and k not in TUCK_CONDITIONS]
    lines.append("min slack: " + ", ".join(f"({k}) {s:.3g}" for k, s in worst))
    tucks = tuck_line(report["conditions"])
    if tucks:
        lines.append(tucks)
    folded = report.get("folded_form", {"form": "approximate"})
    if folded["form"] == "exact":
        from ..origamizer.crimp import FRACTIONS

        c12 = folded["conditions"]["12"]
        depth = ("ok" if not c12["violations"] else f"fails at {c12['violations']} ({c12['where']})")
        crimps = ("crimps" if folded["crimp_creases"] == len(FRACTIONS)
                  else f"crimps ({folded['crimp_creases']} a flap)")
        lines.append(f"folded form: exact ({folded['edges_added']} crease edges added by {crimps} and "
                     f"{folded['sunk']} sink folds, solved in {t['fold'] * 1000:.0f} ms); "
                     f"(12) tuck depth slack {c12['min_slack']:.3g} {depth}")
        if folded.get("maekawa", {}).get("violations"):
            lines.append(f"  ({folded['maekawa']['violations']} fully flat vertex(es) break Maekawa's theorem, first "
                         f"{folded['maekawa']['where']}: the signs of flat creases there need a layer order, "
                         "which is not computed)")
        if folded.get("layouts_refused"):
            lines.append(f"  ({folded['layouts_refused']} more efficient layout(s) refused: no exact folded form)")
    else:
        lines.append("folded form: approximate (tucks as flat fins; --fold exact solves it)")
    lines += [f"wrote {o}" for o in outputs]
    return "\n".join(lines)


@click.command(name="design")
@click.argument("mesh", type=click.Path(dir_okay=False, path_type=str))
@click.option("-o", "--output", "outputs", multiple=True, required=True, metavar="OUT",
              help="Output file, .fold, .svg (Origami Simulator), .dxf (mm), or the folded form "
                   "as a 3D mesh .obj/.glb; repeatable.")
@click.option("--sheet", "sheet_mm", type=click.FloatRange(min=1.0, min_open=False), default=300.0,
              show_default=True, help="Side of the square sheet, in mm, that the pattern is scaled to fit.")
@click.option("--root", type=click.IntRange(min=0), default=None,
              help="Face (0-based) to place in the middle of the sheet; the cut keeps away from it.")
@click.option("--cut", "cuts", multiple=True, callback=_cut_edge, metavar="I-J",
              help="Add mesh edge I-J (0-based vertices) to the cut; repeatable.")
@click.option("--cut-file", type=click.Path(dir_okay=False, exists=True, path_type=str), default=None,
              help="A file of cut edges (one I-J per line) that replaces the automatic cut.")
@click.option("--method", type=click.Choice(["lp", "paper"]), default="lp", show_default=True,
              help="lp: our linear programs; paper: the paper's Algorithm 1 (penalty gradient descent).")
@click.option("--preview", "preview_path", type=click.Path(dir_okay=False, path_type=str), default=None,
              help="Draw the folded model beside the crease pattern (.png, .svg or .pdf).")
@click.option("--trials", type=click.IntRange(min=1), default=None,
              help="How many solves the automatic cut search makes when no --cut/--cut-file is "
                   "given (more trials, more cuts and roots tried); cuts are tried best-predicted "
                   "first (about a third of them, beyond two, re-solve the best holding tilted "
                   "molecules) and the valid pattern with the highest efficiency wins. The same "
                   "mesh always gives the same pattern. Default: 800 // faces, between 1 and 36 "
                   "(the bunny, 374 faces: 2); where those give no valid pattern, 4000 // faces, "
                   "between 12 and 36 (then 36), and with --fold exact where none folds, 12, then 4000 // "
                   "faces (folding up to 600 // faces layouts, 6 to 12).")
@design_options
@click.option("--report", "report_path", type=click.Path(dir_okay=False, path_type=str), default=None,
              help="Write the JSON report (the summary's figures and every condition's slack).")
def command(mesh: str, outputs: tuple[str, ...], sheet_mm: float, root, cuts, cut_file, method,
            trials: int | None, report_path, preview_path=None, fold: str = "approximate",
            flip_tucks: bool = False, subdivide: int | str = 1) -> None:
    """Design the crease pattern that folds into MESH (Tachi's Origamizer).

    Prints faces, molecules, sheet size, efficiency and the time of each step. When no valid
    pattern exists it exits with status 1, names the failing conditions and where, and suggests a
    cut or another root; nothing is written then.
    """
    import json
    from pathlib import Path

    from ..errors import UserError
    from ..fileio import check_writable, write_text
    from ..origamizer.design import design
    from ..pattern.writers import write_pattern

    for out in outputs:
        if Path(out).suffix.lower() not in SUFFIXES:
            raise UserError(f"{out}: unknown output type; give a .fold, .svg, .dxf, .obj or .glb file name")
    if preview_path and Path(preview_path).suffix.lower() not in (".png", ".svg", ".pdf"):
        raise UserError(f"{preview_path}: a preview is .png, .svg or .pdf")
    for path in (*outputs, preview_path, report_path):  # before the design, not after it
        if path:
            check_writable(path)
    cp, report = design(mesh, sheet_mm=sheet_mm, root=root, cuts=cuts, cut_file=cut_file, method=method,
                        max_trials=trials, fold=fold, flip_tucks=flip_tucks, subdivide=subdivide,
                        status=terminal_status())
    for out in outputs:
        if Path(out).suffix.lower() in (".obj", ".glb"):
            from ..pattern.mesh_export import write_folded_mesh
            write_folded_mesh(cp, out)
        else:
            write_pattern(cp, out)
    if preview_path:
        from ..mesh.load import load_mesh
        from ..origamizer.preview3d import render_preview
        from ..pattern.verify_folded import is_closed

        hidden = cp.folded_exact and is_closed(load_mesh(mesh))  # then every tuck is inside (checked)
        seconds = render_preview(cp, preview_path, title=report["mesh"] or "", hidden_tucks=hidden)
        click.echo(f"preview rendered in {seconds:.2f} s")
    if report_path:
        write_text(report_path, json.dumps(report, indent=2, default=float) + "\n")
    click.echo(summary_text(report, list(outputs) + ([report_path] if report_path else [])
                            + ([preview_path] if preview_path else [])))

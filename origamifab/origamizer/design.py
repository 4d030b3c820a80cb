"""The design pipeline: mesh (or mesh file) -> CreasePattern, chaining load -> cut -> solve -> crease.

Place in the pipeline: what `origamifab design` runs, and what a library user calls to go from a
mesh to a pattern in one step (each stage is also callable alone: load, cut, solve, crease).

When the user fixes neither cut edges nor a cut file, the automatic cut is chosen for
efficiency: up to `candidates` different disks (mesh.cut.candidate_cuts: the default cut, then
cuts through more or fewer sharp vertices) are solved and the valid layout with the highest
efficiency is kept. The report holds the figures the command prints (faces, molecules, sheet,
efficiency, per-step times) and every condition's slack.
"""

from __future__ import annotations

import os
import time
from typing import Iterable

from ..errors import DesignError
from ..mesh.polymesh import PolyMesh


def design(mesh_or_path: PolyMesh | str | os.PathLike[str], sheet_mm: float | None = None,
           root: int | None = None, cuts: Iterable[object] = (), cut_file: str | None = None,
           method: str = "lp", candidates: int = 4, **solve_options):
    """Run load -> cut -> solve -> crease; return (CreasePattern, report).

    sheet_mm: side of the square sheet the pattern is scaled to (default: crease's default,
    300 mm). root, cuts, cut_file: as in mesh.cut.cut. method: "lp" (ours) or "paper".
    candidates: how many automatic cuts to try (when no cuts are given). Other keyword options go
    to solve (see origamizer.solve.SolveOptions). Raises DesignError when no cut gives a valid
    layout, UserError for bad input."""
    from ..mesh.cut import candidate_cuts, cut
    from ..mesh.load import load_mesh
    from .crease import DEFAULT_SHEET_MM, crease
    from .solve import solve

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    mesh = mesh_or_path if isinstance(mesh_or_path, PolyMesh) else load_mesh(mesh_or_path)
    timings["load"] = time.perf_counter() - t0

    t1 = time.perf_counter()
    cuts = list(cuts)
    if cuts or cut_file is not None or candidates <= 1:
        disks = [cut(mesh, root=root, cuts=cuts, cut_file=cut_file)]
    else:
        disks = candidate_cuts(mesh, candidates, root=root)
    timings["cut"] = time.perf_counter() - t1

    t2 = time.perf_counter()
    sheet = DEFAULT_SHEET_MM if sheet_mm is None else sheet_mm
    best = None
    errors: list[str] = []
    tried = []
    crease_time = 0.0
    for disk in disks:
        entry = {"cut_edges": len(disk.cut_edges), "valid": False}
        tried.append(entry)
        try:
            layout = solve(disk, method=method, **solve_options)
        except DesignError as exc:
            errors.append(str(exc))
            continue
        entry["efficiency"] = layout.report["efficiency"]
        if best is not None and layout.report["efficiency"] <= best[0].report["efficiency"]:
            continue
        # the crease stage checks the whole planar crease graph (no crossings anywhere): a
        # layout it refuses is not valid either
        tc = time.perf_counter()
        try:
            cp = crease(layout, sheet_mm=sheet)
        except DesignError as exc:
            errors.append(str(exc))
            continue
        finally:
            crease_time += time.perf_counter() - tc
        entry["valid"] = True
        best = (layout, cp)
    timings["solve"] = time.perf_counter() - t2 - crease_time
    timings["crease"] = crease_time
    if best is None:
        more = f" (and {len(errors) - 1} other cut(s) failed too)" if len(errors) > 1 else ""
        raise DesignError(errors[0] + more)
    best, cp = best
    timings["total"] = time.perf_counter() - t0

    r = best.report
    lo_x, lo_y, hi_x, hi_y = cp.bounds()
    report = {
        "mesh": mesh.name,
        "method": method,
        "faces": mesh.n_faces,
        "cut_edges": [list(e) for e in best.disk.cut_edges],
        "root_face": int(best.disk.root_face),
        "molecules": {
            "edge_tucking": r["counts"]["edge_tucking"],
            "vertex_tucking": r["counts"]["vertex_tucking"],
            "boundary": r["counts"]["boundary_molecules"],
            "splits": r["counts"]["splits"],
        },
        "sheet_mm": sheet,
        "pattern_size_mm": [hi_x - lo_x, hi_y - lo_y],
        "mesh_scale": cp.mesh_scale,
        "efficiency": r["efficiency"],
        "conditions": r["conditions"],
        "remapped": r["remapped"],
        "cuts_tried": tried,
        "timings": {**timings, "solve_steps": r["timings"]},
    }
    return cp, report

"""The design pipeline: mesh (or mesh file) -> CreasePattern, chaining load -> cut -> solve -> crease.

Place in the pipeline: what `origamifab design` runs, and what a library user calls to go from a
mesh to a pattern in one step (each stage is also callable alone: load, cut, solve, crease).

When the user fixes neither cut edges nor a cut file, the automatic cut is chosen for
efficiency by trial (mesh.cut_search.search_cuts): each candidate disk is solved and creased,
and the valid pattern with the highest efficiency is kept. The report holds the figures the command prints (faces, molecules, sheet,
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
           method: str = "lp", max_trials: int = 8, time_budget: float | None = 20.0,
           **solve_options):
    """Run load -> cut -> solve -> crease; return (CreasePattern, report).

    sheet_mm: side of the square sheet the pattern is scaled to (default: crease's default,
    300 mm). root, cuts, cut_file: as in mesh.cut.cut. method: "lp" (ours) or "paper".
    max_trials, time_budget: how many automatic cuts to try, within how many seconds, when no
    cuts are given (mesh.cut_search.search_cuts: candidate cuts, other roots, cuts through the
    vertices a failure names; the valid pattern with the highest efficiency wins). Other
    keyword options go to solve (see origamizer.solve.SolveOptions). Raises DesignError when no cut gives a valid
    layout, UserError for bad input."""
    from ..mesh.cut import cut
    from ..mesh.cut_search import search_cuts
    from ..mesh.load import load_mesh
    from .crease import DEFAULT_SHEET_MM, crease
    from .solve import solve

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    mesh = mesh_or_path if isinstance(mesh_or_path, PolyMesh) else load_mesh(mesh_or_path)
    timings["load"] = time.perf_counter() - t0

    t1 = time.perf_counter()
    cuts = list(cuts)
    sheet = DEFAULT_SHEET_MM if sheet_mm is None else sheet_mm
    crease_time = solve_time = 0.0
    made: dict[int, tuple] = {}  # id(disk) -> (layout, pattern)

    def score(disk) -> float:
        """Solve and crease one disk; its efficiency, or DesignError (the search goes on)."""
        nonlocal crease_time, solve_time
        ts = time.perf_counter()
        try:
            layout = solve(disk, method=method, **solve_options)
        finally:
            solve_time += time.perf_counter() - ts
        tc = time.perf_counter()
        try:
            # the crease stage checks the whole planar crease graph (no crossing anywhere): a
            # layout it refuses is not valid either
            cp = crease(layout, sheet_mm=sheet)
        finally:
            crease_time += time.perf_counter() - tc
        made[id(disk)] = (layout, cp)
        return layout.report["efficiency"]

    if cuts or cut_file is not None or max_trials <= 1:
        disk = cut(mesh, root=root, cuts=cuts, cut_file=cut_file)
        timings["cut"] = time.perf_counter() - t1
        score(disk)  # raises DesignError when there is no valid pattern
        best_disk, tried = disk, [{"cut_edges": len(disk.cut_edges), "valid": True}]
    else:
        result = search_cuts(mesh, score, max_trials=max_trials, time_budget=time_budget, root=root)
        timings["cut"] = time.perf_counter() - t1 - solve_time - crease_time
        tried = [{"cut_edges": tr.n_cut_edges, "valid": tr.efficiency is not None,
                  "efficiency": tr.efficiency, "seconds": tr.seconds} for tr in result.trials]
        if result.best is None:
            errors = [tr.error for tr in result.trials if tr.error]
            more = f" (and {len(errors) - 1} other cut(s) failed too)" if len(errors) > 1 else ""
            raise DesignError((errors[0] if errors else "no cut could be tried") + more)
        best_disk = result.best
    timings["solve"] = solve_time
    timings["crease"] = crease_time
    best, cp = made[id(best_disk)]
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

"""Census of the folded form's solver work (issue 4): every lm_kernel.solve call of the exact
designs of the given meshes (the examples by name, and bench_shapes' generated shapes), counted
by kind of solve and by whether it reached its tolerance, with the Levenberg-Marquardt steps
each kind took. Where the steps go is what a faster fold has to change: the kernel's cost per
step is already small (tens of microseconds), so the count of steps is the cost.

The kinds (folded_form's): "lengths alone" (a group's first solve from crease's approximate
form, to START_TOL), "with half-spaces" (then behind the surface, to the fold's tol), "fin
turns" (the same within TURN_ITER, with fins turned), "polish" (lengths alone to POLISH_TOL at
the end). Twentieth session, 20 meshes (the seven examples and the 13 shapes): 1.02M steps in
9.5k solves; with half-spaces that did not reach tol: 464 solves, 32% of all steps (uv12's 13 of
them 111k steps, two thirds of its fold: long crawls stopped near max_iter), fin turns that did
not: 12%. The long crawls sat at the damping's floor (then 1e-9 of its scale) with their cost
falling as 1 / steps: near a degenerate solution (a crease folding flat) J^T J's diagonal falls
below the floor's damping. With the floor at 1e-12 (lm_kernel.LAM_FLOOR): 0.70M steps (uv12
167k -> 56k, ico3 148k -> 90k, torus_12x8 84k -> 30k, cone6 66k -> 32k, the bunny 53k -> 51k,
no mesh more), failing solves with half-spaces 96k steps; the same meshes fold. The bunny:
lengths alone 8.8k steps (median 24 a solve), with half-spaces 17.6k (about 80 a group: a slow
start near 1e-2, the gain ratio rho near 0.5, then quadratic convergence); replays of its
solves with the damping carried over from the lengths-alone solve, or START_TOL from 1e-3 to
3e-1, took as many steps or more. Twenty-second session: the slow solves were those with very
short bars (pieces of crimp chains on sliver flaps, down to 0.4% of the group's median side):
their relative residuals make J^T J's mean diagonal huge, so the damping scaled by it starves the
soft directions (an SVD of a stalled solve: 81% of |r|^2 in directions whose squared singular
values are under 1e-4 of the mean); the bunny's solves with a side under 1% of their median took
190 to 900 steps, the others 18 to 60. crimp.MIN_WEDGE leaves those crimps out: 0.58M -> 0.42M
steps, no mesh more, the same outcomes (the same 0.42M with OpenBLAS's Haswell kernels as with
SkylakeX's, though the meshes' counts differ a little). Weighting each length's error over
max(d, 0.3 x the group's median d) instead, in the kernel, halved the steps of most meshes'
solves (ico3 48k -> 28k, uv12 36k -> 23k) but changed which forms the solves find: the bunny's
first layout then refused (58k steps, its second layout folding) and cone6 refused; trying
that weighting first and the relative one where a group fails: the bunny 72k, cone6 still
refused. Left out. The failing far starts (the bunny's 8, 6.9k steps) cannot be stopped earlier
by their error alone: at step 300, 24 of the 3.2k solves that reach START_TOL are still above
0.2 (one at 1.13), more than the failing ones.

Run: /tmp/venv/bin/python tests/bench/bench_lm_census.py [mesh names...]   (not collected by CI;
the bunny alone takes a few seconds, every mesh about 2 minutes; default: bunny)
"""

from __future__ import annotations

import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _kind(tol: float, max_iter: int, far: bool) -> str:
    from origamifab.origamizer.folded_form import POLISH_TOL
    from origamifab.origamizer.group_solve import START_TOL
    from origamifab.origamizer.tuck_fallbacks import TURN_ITER

    if far and tol == START_TOL:
        return "lengths alone" + (" (fin turns)" if max_iter == TURN_ITER else "")
    if tol == POLISH_TOL:
        return "polish"
    return "fin turns" if max_iter == TURN_ITER else "with half-spaces"


def census(path: Path) -> tuple[dict, str, float]:
    """({(kind, reached tol): [solves, steps]}, "folds" or the refusal's first words, seconds) of
    the exact design of the mesh file."""
    from origamifab.errors import DesignError
    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer import lm_solver
    from origamifab.origamizer.design import design

    counts: dict = defaultdict(lambda: [0, 0])
    lock, solve = threading.Lock(), lm_solver.solve

    def counted(*args):
        X, r, steps = solve(*args)
        tol, max_iter, far = args[11], args[12], args[13]
        with lock:
            entry = counts[_kind(tol, max_iter, far), bool(abs(r).max() < tol) if len(r) else True]
            entry[0] += 1
            entry[1] += steps
        return X, r, steps

    lm_solver.solve = counted
    t = time.perf_counter()
    try:
        design(load_mesh(path), fold="exact")
        outcome = "folds"
    except DesignError as exc:
        outcome = "refused: " + " ".join(str(exc).split()[:8])
    finally:
        lm_solver.solve = solve
    return dict(counts), outcome, time.perf_counter() - t


def main(names: list[str]) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_shapes import shapes

    made = shapes()
    folder = Path(tempfile.mkdtemp())
    total: dict = defaultdict(lambda: [0, 0])
    print(f"{'mesh':<13}{'kind':<30}{'reached':>8}{'solves':>8}{'steps':>9}{'mean':>7}")
    for name in names:
        if (EXAMPLES / f"{name}.obj").exists():
            path = EXAMPLES / f"{name}.obj"
        else:
            path = folder / f"{name}.obj"
            made[name].export(path)
        counts, outcome, seconds = census(path)
        for (kind, reached), (solves, steps) in sorted(counts.items(), key=lambda kv: -kv[1][1]):
            print(f"{name:<13}{kind:<30}{'yes' if reached else 'no':>8}{solves:>8}{steps:>9}{steps / solves:>7.0f}")
            total[kind, reached][0] += solves
            total[kind, reached][1] += steps
        print(f"{name:<13}{outcome} in {seconds:.1f} s: {sum(s for _, s in counts.values())} steps")
    if len(names) > 1:
        steps = sum(s for _, s in total.values())
        for (kind, reached), (solves, s) in sorted(total.items(), key=lambda kv: -kv[1][1]):
            print(f"{'all':<13}{kind:<30}{'yes' if reached else 'no':>8}{solves:>8}{s:>9}{s / solves:>7.0f}"
                  f"  {s / steps:.0%}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["bunny"])

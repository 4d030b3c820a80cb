"""Benchmark of reproducibility across machines (twenty-third session): each shape is designed
with --fold exact from its own vertices and from copies with noise of 2e-16 (relative) on every
coordinate, as another CPU's last bits would give (its vector maths, its BLAS); per shape, how many
of the runs agree with the first on the layout (cut edges, efficiency to 9 digits, pattern size)
and on the exact outcome (folds, or where it refuses). The cut's and the search's comparisons are
rounded (mesh.ties) so that ties between values equal in exact arithmetic, which a symmetric
mesh is full of, break the same way everywhere; what this table shows apart is where the solvers
themselves (the layout's LPs at a degenerate optimum, the folded form's Levenberg-Marquardt)
still go another way.

Twenty-third session, on an AMD EPYC (2 cores), 4 runs each, "same layout" meaning the same cut
edges, root face, efficiency (9 digits) and pattern size:

    shape        faces  same layout  same outcome
    cone6           12       3            4       (one run folds with 3 crimp creases a flap, the others with 2)
    hull20          20       4            4       (refused at vertex 0)
    hull40          24       4            4
    cone12          24       2            3       (the same layout each time; one run refused: a tuck outside)
    cyl12           48       4            4       (refused: one tuck point outside the solid)
    capsule6        72       4            4
    capsule8       128       4            4
    box_sub2       192       4            4
    torus_12x8     192       3            4
    ico2, ellipsoid 320      4            4

Where the layouts differ, the cut, root and efficiency are the same and the pattern's size is
not: the folded form's solves (which crimps fold, which sinks) went another way. Before the
search's ties were rounded (the cut's defects and costs only), a 12-sided cylinder's and a
72-face capsule's searches went two to four ways in such runs (their refined cuts go through the
vertex a failure names, the largest |Gauss area|: a tie).

Run: /tmp/venv/bin/python tests/bench/bench_noise.py [--runs N] [shape names...]   (not collected
by CI; a few seconds to a minute a run).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_shapes import shapes  # noqa: E402


def outcome(mesh) -> tuple[tuple, str]:
    """((cut edges, root face, efficiency, pattern vertices) of the layout, the exact outcome)."""
    from origamifab.errors import DesignError
    from origamifab.origamizer.design import design

    try:
        cp, report = design(mesh, fold="exact")
    except DesignError as exc:
        return (), "refused: " + str(exc)[:60]
    layout = (tuple(map(tuple, report["cut_edges"])), report["root_face"], f"{report['efficiency']:.9f}",
              len(cp.vertices))
    return layout, "folds"


def main(names: list[str], runs: int) -> None:
    from origamifab.mesh.load import load_mesh
    from origamifab.mesh.polymesh import PolyMesh

    print(f"{'shape':<12}{'faces':>6}{'runs':>5}{'same layout':>12}{'same outcome':>13}{'s':>7}  first outcome")
    made = shapes()
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            path = Path(tmp) / f"{name}.obj"
            made[name].export(path)
            base = load_mesh(path)
            t = time.perf_counter()
            results = []
            for seed in range(runs):
                noise = 1 + (np.random.default_rng(seed).uniform(-2e-16, 2e-16, base.vertices.shape) if seed else 0.0)
                results.append(outcome(PolyMesh(base.vertices * noise, base.faces, name=name)))
            same_layout = sum(r[0] == results[0][0] for r in results)
            same_outcome = sum(r[1] == results[0][1] for r in results)
            print(f"{name:<12}{base.n_faces:>6}{runs:>5}{same_layout:>12}{same_outcome:>13}"
                  f"{time.perf_counter() - t:>7.1f}  {results[0][1]}", flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    runs = 4
    if "--runs" in args:
        k = args.index("--runs")
        runs = int(args[k + 1])
        del args[k:k + 2]
    main(args or list(shapes()), runs)

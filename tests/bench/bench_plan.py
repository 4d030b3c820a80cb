"""Benchmark: air travel of our stroke order against vpype's linesort, and plan + encode time.

Run:  python tests/bench/bench_plan.py [PATTERN.fold ...]

For every pass of the job (grbl-laser profile, two-sided), the same strokes are ordered by
  - ours: greedy nearest-neighbour with reversal, then 2-opt and Or-opt (origamifab.fab.order),
  - vpype linesort (greedy, flips allowed) and vpype linesort --two-opt,
each from the same first stroke's position; the table gives the summed tool-up travel (start to
first stroke plus between strokes) and our ratio to each. The pattern is the bunny's (the design
pipeline's output for examples/bunny.obj) when the design pipeline can make it, other designed
examples (saddle, cube) and FOLD files given on the command line, and always two large synthetic
patterns: a 20 x 17 Miura sheet and a random Delaunay pattern, both
over 600 creases. Target: ratio to vpype greedy <= 0.9; plan + encode of the bunny <= 1 s.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))

from origamifab.drivers import gcode  # noqa: E402
from origamifab.errors import OrigamifabError  # noqa: E402
from origamifab.fab.machine import get_machine  # noqa: E402
from origamifab.fab.order import travel_length  # noqa: E402
from origamifab.fab.plan import plan  # noqa: E402
from origamifab.pattern.crease_pattern import CreasePattern  # noqa: E402
from origamifab.pattern.fold import from_fold_dict, read_fold  # noqa: E402


def designed(name: str) -> tuple[CreasePattern | None, str]:
    """The design pipeline's pattern for examples/<name>.obj, or None and why not."""
    try:
        from origamifab.origamizer.design import design
    except ImportError:
        return None, "the design pipeline is not in this build"
    try:
        cp, _ = design(ROOT / "examples" / f"{name}.obj")
    except OrigamifabError as exc:
        return None, str(exc)
    return cp, ""


def vpype_travel(strokes: list[np.ndarray], start: np.ndarray, two_opt: bool) -> tuple[float, float]:
    import vpype as vp
    import vpype_cli

    doc = vp.Document()
    doc.add(vp.LineCollection([s[:, 0] + 1j * s[:, 1] for s in strokes]), 1)
    t = time.perf_counter()
    doc = vpype_cli.execute("linesort" + (" --two-opt" if two_opt else ""), doc)
    took = time.perf_counter() - t
    lines = [np.c_[line.real, line.imag] for line in doc.layers[1]]
    return travel_length(lines, start), took


def first_stroke_first(strokes: list[np.ndarray], start: np.ndarray, rng) -> list[np.ndarray]:
    """Shuffled strokes with the one nearest `start` first (where every method begins)."""
    order = list(rng.permutation(len(strokes)))
    ends = [min(np.hypot(*(s[0] - start)), np.hypot(*(s[-1] - start))) for s in strokes]
    k = int(np.argmin(ends))
    order.remove(k)
    s0 = strokes[k] if np.hypot(*(strokes[k][0] - start)) <= np.hypot(*(strokes[k][-1] - start)) else strokes[k][::-1]
    return [s0] + [strokes[i] for i in order]


def measure(name: str, cp: CreasePattern) -> tuple[float, float]:
    m = get_machine("grbl-laser")
    rng = np.random.default_rng(1)
    t = time.perf_counter()
    job = plan(cp, m, sides="two", scale="fit")
    t_plan = time.perf_counter() - t
    t = time.perf_counter()
    for i in range(len(job.sides)):
        gcode.commands(job, m, i)
    t_enc = time.perf_counter() - t
    ours = greedy = two = 0.0
    t_vg = t_v2 = 0.0
    strokes_total = 0
    for side in job.sides:
        for p in side.passes:
            if len(p.strokes) < 3:
                continue
            strokes_total += len(p.strokes)
            first = p.strokes[0]
            here = first[0]
            ours += travel_length(p.strokes, here)
            shuffled = first_stroke_first(p.strokes, here, rng)
            g, tg = vpype_travel(shuffled, here, False)
            o, to = vpype_travel(shuffled, here, True)
            greedy, two, t_vg, t_v2 = greedy + g, two + o, t_vg + tg, t_v2 + to
    creases = job.meta["creases"]
    print(f"{name:26} {creases:7d} {strokes_total:8d} {ours / 1000:9.2f} {greedy / 1000:9.2f} {two / 1000:9.2f} "
          f"{ours / greedy:7.3f} {ours / two:7.3f} {t_plan:7.3f} {t_enc:7.3f} {t_vg:7.2f} {t_v2:7.2f}")
    return ours / greedy, t_plan + t_enc


def main() -> None:
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}")
    print("travel in m over the passes with >= 3 strokes; plan/encode in s (grbl-laser, two-sided)")
    print(f"{'pattern':26} {'creases':>7} {'strokes':>8} {'ours':>9} {'vp-greedy':>9} {'vp-2opt':>9} "
          f"{'/greedy':>7} {'/2opt':>7} {'plan':>7} {'encode':>7} {'t-vpg':>7} {'t-vp2':>7}")
    patterns: list[tuple[str, CreasePattern]] = []
    for name in ("bunny", "saddle", "cube"):
        cp, why = designed(name)
        if cp is None:
            print(f"({name}: no pattern: {why[:150]})")
        else:
            patterns.append((f"{name} (design)", cp))
    for arg in sys.argv[1:]:
        patterns.append((Path(arg).name, read_fold(arg)))
    import _patterns

    patterns.append(("miura 20x17", from_fold_dict(_patterns.miura(20, 17))))
    patterns.append(("random delaunay", from_fold_dict(_patterns.random_delaunay())))
    ratios = [measure(name, cp) for name, cp in patterns]
    worst = max(r[0] for r in ratios)
    slowest = max(r[1] for r in ratios)
    print(f"worst ratio to vpype greedy: {worst:.3f} (target <= 0.9: {'met' if worst <= 0.9 else 'NOT met'}); "
          f"slowest plan + encode: {slowest:.3f} s (target <= 1 s: {'met' if slowest <= 1.0 else 'NOT met'})")


if __name__ == "__main__":
    main()

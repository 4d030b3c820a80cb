"""Benchmark of the folded form's solver kernel (lm_kernel.solve, issue 4) on the solves of a real
design: every call's inputs and result are recorded while an example is designed with --fold
exact, then the kernel is run on the same inputs again, timed, and its results compared bit for
bit with the recorded ones. A change to the kernel that keeps its arithmetic must give the same
bits (nineteenth session: the normal equations by outer products and the factorisation's rows
cut at their reach, checked so on the bunny's 759 solves: 2.54 -> 1.96 s); one that does not
shows how many solves come out otherwise. Pass --against FILE.py to time another version of
the kernel module (a copy of an older lm_kernel.py, say) alternately with the installed one.

Run: /tmp/venv/bin/python tests/bench/bench_lm_replay.py [mesh name] [--against FILE.py]   (not
collected by CI; the bunny's design and three replays take about a minute).
"""

from __future__ import annotations

import importlib.util
import sys
import threading
import time
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
ROUNDS = 3


def record(name: str) -> list[tuple[tuple, np.ndarray]]:
    """(inputs, result X) of every lm_kernel.solve call of the example's exact design."""
    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer import lm_solver
    from origamifab.origamizer.design import design

    calls, lock, solve = [], threading.Lock(), lm_solver.solve

    def recorded(*args):
        inputs = tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args)
        X, r, steps = solve(*args)
        if not args[-1][0]:  # (a solve cancelled while it ran is left out: its answer was not wanted)
            with lock:
                calls.append((inputs, X))
        return X, r, steps

    lm_solver.solve = recorded
    try:
        design(load_mesh(EXAMPLES / f"{name}.obj"), fold="exact")
    finally:
        lm_solver.solve = solve
    return calls


def replay(solve, calls) -> tuple[float, int]:
    """(seconds, solves whose result differs from the recorded one) of running `solve` on them."""
    differ, t = 0, time.perf_counter()
    for args, X in calls:
        differ += not np.array_equal(solve(*args)[0], X)
    return time.perf_counter() - t, differ


def main(name: str, against: str | None) -> None:
    from origamifab.origamizer import lm_kernel

    kernels = [("installed", lm_kernel.solve)]
    if against:
        spec = importlib.util.spec_from_file_location("lm_kernel_against", against)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        kernels.append((Path(against).name, module.solve))
    calls = record(name)
    for _, solve in kernels:  # compiled (or loaded) before the timing
        solve(*calls[0][0])
    seconds = {label: [] for label, _ in kernels}
    differ = {}
    for _ in range(ROUNDS):
        for label, solve in kernels:
            s, differ[label] = replay(solve, calls)
            seconds[label].append(s)
    print(f"{name}: {len(calls)} solves recorded")
    print(f"{'kernel':<24}{'mean s':>8}{'min s':>8}  differ")
    for label, _ in kernels:
        print(f"{label:<24}{np.mean(seconds[label]):>8.2f}{min(seconds[label]):>8.2f}  {differ[label]}")


if __name__ == "__main__":
    args = sys.argv[1:]
    against = args[args.index("--against") + 1] if "--against" in args else None
    names = [a for a in args if a != "--against" and a != against]
    main(names[0] if names else "bunny", against)

"""Benchmark of the solve stage (issue 3): our LP method against the paper's Algorithm 1 on the
same meshes and machine, file -> .fold times, growth with the face count, and the efficiency of
the automatic cut on the bunny. Not run by CI:

    /tmp/venv/bin/python tests/bench/bench_solver.py

Targets: bunny (374 triangles) file -> .fold <= 1 s; a 1000-triangle mesh <= 3 s; bunny
efficiency with the automatic cut >= 0.10.
"""

from __future__ import annotations

import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from _solver_meshes import as_disk, height_grid  # noqa: E402

from origamifab.errors import DesignError  # noqa: E402
from origamifab.mesh.cut import cut  # noqa: E402
from origamifab.mesh.load import load_mesh  # noqa: E402
from origamifab.origamizer.design import design  # noqa: E402
from origamifab.origamizer.solve import solve  # noqa: E402
from origamifab.pattern.fold import write_fold  # noqa: E402

EXAMPLES = HERE.parent.parent / "examples"


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.system()} {platform.release()}, {cpu}, {os.cpu_count()} CPUs, Python {platform.python_version()}"


def timed_solve(disk, method: str, repeat: int = 3):
    """(best time, layout or the DesignError message)."""
    best, result = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        try:
            result = solve(disk, method=method)
        except DesignError as exc:
            result = str(exc)
        best = min(best, time.perf_counter() - t)
    return best, result


def wave(n_faces: int):
    """A smooth triangulated height field (a disk) with about n_faces triangles."""
    k = max(2, int(round(np.sqrt(n_faces / 2))))
    return height_grid(k, k, lambda x, y: 0.35 * np.sin(0.6 * x) * np.cos(0.5 * y), name=f"wave{2 * k * k}")


def describe(result) -> str:
    if isinstance(result, str):
        return "no layout: " + result[:60]
    return f"valid, eff {result.report['efficiency']:.3f}, splits {result.report['counts']['splits']}"


def main() -> None:
    print(f"machine: {machine()}")
    print()
    cases = []
    for name in ("saddle", "bump", "cube", "octahedron", "torus", "bunny"):
        mesh = load_mesh(EXAMPLES / f"{name}.obj")
        cases.append((f"{name} ({mesh.n_faces} f)", cut(mesh)))
    for n in (200, 1000, 3000):
        mesh = wave(n)
        cases.append((f"{mesh.name} ({mesh.n_faces} f)", as_disk(mesh)))
    print(f"{'mesh':24} {'lp s':>8} {'paper s':>8} {'lp/paper':>9}  lp result / paper result")
    for label, disk in cases:
        t_lp, r_lp = timed_solve(disk, "lp", repeat=1 if len(disk.faces) > 1500 else 3)
        t_pa, r_pa = timed_solve(disk, "paper", repeat=1)
        print(f"{label:24} {t_lp:8.3f} {t_pa:8.3f} {t_lp / t_pa:9.2f}  {describe(r_lp)} / {describe(r_pa)}")
    print()
    # file -> .fold, the whole pipeline (load, cut or cut search, solve, crease, write)
    print(f"{'file -> .fold':24} {'trials':>6} {'seconds':>8}  result")
    for name, trials in (("bunny", 1), ("bunny", 24), ("saddle", 1), ("saddle", 8), ("bump", 1),
                         ("bump", 8), ("torus", 8), ("cube", 8)):
        print(f"{name:24} {trials:6d} {fold_time(EXAMPLES / f'{name}.obj', trials)}")
    for n in (1000,):
        mesh = wave(n)
        print(f"{mesh.name + ' (mesh)':24} {1:6d} {fold_time(mesh, 1)}")


def fold_time(mesh_or_path, trials: int) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        try:
            cp, report = design(mesh_or_path, max_trials=trials, time_budget=120)
            write_fold(cp, Path(tmp) / "out.fold")
            what = f"efficiency {report['efficiency']:.3f}, cuts tried {len(report['cuts_tried'])}"
        except DesignError as exc:
            what = "no valid pattern: " + str(exc)[:60]
        return f"{time.perf_counter() - t:8.3f}  {what}"


if __name__ == "__main__":
    main()

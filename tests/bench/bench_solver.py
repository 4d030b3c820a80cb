"""Benchmark of the solve stage (issue 3): the issue's targets in one table, our LP method against
the paper's Algorithm 1 on the same meshes and machine, and the growth with the face count. Not
run by CI:

    /tmp/venv/bin/python tests/bench/bench_solver.py [--quick]

Targets: bunny (374 triangles) file -> .fold <= 1 s; a 1000-triangle mesh <= 3 s; bunny
efficiency with the automatic cut >= 0.10. "file -> .fold" is timed two ways: inside one Python
process (design() + write_fold, the modules already imported), and as the command a user types
(`origamifab design MESH -o OUT.fold` in a fresh process: interpreter start, imports of numpy,
scipy and shapely, the summary). Each figure is the best of a few runs (the machine is shared).
--quick leaves out the 3000-face mesh.
"""

from __future__ import annotations

import os
import platform
import subprocess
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
from origamifab.origamizer.design import default_trials, design  # noqa: E402
from origamifab.origamizer.solve import solve  # noqa: E402
from origamifab.origamizer.tuck_proxy import tuck_proxy  # noqa: E402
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
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"{platform.system()} {platform.release()}, {cpu}, {os.cpu_count()} CPUs, "
            f"Python {platform.python_version()}, load average {load:.2f} at start")


def wave(n_faces: int):
    """A smooth triangulated height field (a disk) with about n_faces triangles."""
    k = max(2, int(round(np.sqrt(n_faces / 2))))
    return height_grid(k, k, lambda x, y: 0.35 * np.sin(0.6 * x) * np.cos(0.5 * y), name=f"wave{2 * k * k}")


def timed(fn, repeat: int):
    """(best time, result of the last run or the DesignError message)."""
    best, result = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        try:
            result = fn()
        except DesignError as exc:
            result = str(exc)
        best = min(best, time.perf_counter() - t)
    return best, result


def describe(result) -> str:
    if isinstance(result, str):
        return "no layout: " + result[:50]
    return f"valid, eff {result.report['efficiency']:.3f}, splits {result.report['counts']['splits']}"


def file_to_fold(mesh_or_path, repeat: int, **options):
    """design() + write_fold in this process: (best seconds, report or error text)."""
    with tempfile.TemporaryDirectory() as tmp:
        def run():
            cp, report = design(mesh_or_path, **options)
            write_fold(cp, Path(tmp) / "out.fold")
            return report
        return timed(run, repeat)


def command_seconds(mesh_path: Path, repeat: int = 3) -> float:
    """`origamifab design MESH -o OUT.fold` in a fresh process, wall clock (best of repeat)."""
    exe = Path(sys.executable).with_name("origamifab")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "origamifab"]
    best = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(repeat):
            t = time.perf_counter()
            proc = subprocess.run([*cmd, "design", str(mesh_path), "-o", str(Path(tmp) / "out.fold")],
                                  capture_output=True, text=True)
            best = min(best, time.perf_counter() - t)
            if proc.returncode != 0:
                raise SystemExit(f"design failed: {proc.stderr.strip()}")
    return best


def import_seconds() -> float:
    """A fresh interpreter importing what the design command loads (numpy, scipy, shapely)."""
    code = ("import numpy, scipy.sparse, scipy.sparse.linalg, scipy.sparse.csgraph, scipy.optimize, "
            "scipy.spatial, shapely")
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True)
    return time.perf_counter() - t


def chosen_disk(mesh):
    """The disk the design command's cut search picks (through a cut file, so it is reproduced
    exactly), for the per-solve comparison."""
    _, report = design(mesh)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cut.txt"
        path.write_text("".join(f"{a}-{b}\n" for a, b in report["cut_edges"]))
        return cut(mesh, root=report["root_face"], cut_file=path), report


def main() -> None:
    quick = "--quick" in sys.argv
    print(f"machine: {machine()}")
    bunny_path = EXAMPLES / "bunny.obj"
    bunny = load_mesh(bunny_path)
    design(bunny)  # warm up: imports, caches

    # ---- the targets
    t_bunny, rep_bunny = file_to_fold(bunny_path, repeat=3)
    t_cmd = command_seconds(bunny_path)
    t_imp = import_seconds()
    t_proxy, _ = timed(lambda: tuck_proxy(bunny), repeat=3)
    sizes = [200, 1000] + ([] if quick else [3000])
    growth = {}
    for n in sizes:
        mesh = wave(n)
        growth[n] = (mesh, *file_to_fold(mesh, repeat=1 if n > 1500 else 2))
    print()
    print("targets (file -> .fold = load, cut search, solve, crease, write; default --trials)")
    print(f"{'target':44} {'measured':>12} {'goal':>8}  met")
    eff = rep_bunny["efficiency"] if isinstance(rep_bunny, dict) else float("nan")
    rows = [
        (f"bunny {bunny.n_faces} f, file -> .fold in process", t_bunny, 1.0, "s"),
        ("bunny, `origamifab design` command (wall)", t_cmd, 1.0, "s"),
        ("  of which interpreter + imports", t_imp, None, "s"),
        ("bunny tuck proxy (once per design)", t_proxy, None, "s"),
        (f"{growth[1000][0].n_faces} faces, file -> .fold in process", growth[1000][1], 3.0, "s"),
        ("bunny efficiency (automatic cut)", eff, 0.10, ""),
    ]
    for label, value, goal, unit in rows:
        if goal is None:
            print(f"{label:44} {value:10.3f} {unit:1} {'':>8}")
            continue
        met = value >= goal if label.startswith("bunny efficiency") else value <= goal
        print(f"{label:44} {value:10.3f} {unit:1} {goal:8.2f}  {'yes' if met else 'NO'}")
    print()
    print("growth with the face count (file -> .fold in process, default trials)")
    print(f"{'mesh':14} {'faces':>6} {'trials':>6} {'seconds':>8}  result")
    print(f"{'bunny':14} {bunny.n_faces:6d} {default_trials(bunny):6d} {t_bunny:8.3f}  "
          f"efficiency {eff:.3f}, cuts tried {len(rep_bunny['cuts_tried'])}")
    if isinstance(rep_bunny, dict):
        c = rep_bunny["conditions"]
        print("  bunny 3D conditions (min slack / places failing): " + ", ".join(
            f"({k}) {c[k]['min_slack']:.3g} / {c[k]['violations']}" for k in ("10", "11", "13", "14")))
    for n in sizes:
        mesh, t, rep = growth[n]
        what = (f"efficiency {rep['efficiency']:.3f}, solve {rep['timings']['solve']:.2f} s, "
                f"crease {rep['timings']['crease']:.2f} s" if isinstance(rep, dict) else rep[:60])
        print(f"{mesh.name:14} {mesh.n_faces:6d} {default_trials(mesh):6d} {t:8.3f}  {what}")

    # ---- per solve: our LP method against the paper's Algorithm 1
    print()
    print("one solve, same disk: our LP method against the paper's Algorithm 1")
    cases = []
    for name in ("saddle", "bump", "cube", "octahedron", "torus"):
        mesh = load_mesh(EXAMPLES / f"{name}.obj")
        cases.append((f"{name} ({mesh.n_faces} f)", cut(mesh)))
    disk, _ = chosen_disk(bunny)
    cases.append((f"bunny ({bunny.n_faces} f, chosen cut)", disk))
    for n in sizes:
        mesh = growth[n][0]
        cases.append((f"{mesh.name} ({mesh.n_faces} f)", as_disk(mesh)))
    print("(lp: solve() as a library call gives it, both passes; lp 1: one pass, hold=False, as the")
    print(" cut search's trials run it; paper: Algorithm 1, --method paper)")
    print(f"{'mesh':30} {'lp s':>8} {'lp 1 s':>8} {'paper s':>8} {'lp/paper':>9} {'lp 1/paper':>10}  "
          "lp result / paper result")
    for label, disk in cases:
        repeat = 1 if len(disk.faces) > 1500 else 3
        t_lp, r_lp = timed(lambda: solve(disk, method="lp"), repeat=repeat)
        t_one, _ = timed(lambda: solve(disk, method="lp", hold=False), repeat=repeat)
        t_pa, r_pa = timed(lambda: solve(disk, method="paper"), repeat=1)
        print(f"{label:30} {t_lp:8.3f} {t_one:8.3f} {t_pa:8.3f} {t_lp / t_pa:9.2f} {t_one / t_pa:10.2f}  "
              f"{describe(r_lp)} / {describe(r_pa)}")


if __name__ == "__main__":
    main()

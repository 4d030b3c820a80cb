"""Benchmark: crease (Layout -> CreasePattern), writing .fold/.svg/.dxf, and the independent verify.

Run:  python tests/bench/bench_crease.py

Layouts: the examples that `solve` can lay out (default cut), plus exploded n x n quad grids bent
40 degrees (tests/crease_layouts.py) so that the growth with size is visible. Each time is the
best of 3 runs on this machine.
"""

from __future__ import annotations

import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))

from crease_layouts import bent_grid, exploded_layout  # noqa: E402
from origamifab.errors import DesignError  # noqa: E402
from origamifab.mesh.cut import cut  # noqa: E402
from origamifab.mesh.load import load_mesh  # noqa: E402
from origamifab.origamizer.crease import crease  # noqa: E402
from origamifab.origamizer.solve import solve  # noqa: E402
from origamifab.pattern.verify import verify_file  # noqa: E402
from origamifab.pattern.writers import write_pattern  # noqa: E402


def best(fn, runs: int = 3) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def cases():
    for name in ("cube", "saddle", "torus", "bump", "octahedron", "bunny"):
        mesh = load_mesh(ROOT / "examples" / f"{name}.obj")
        try:
            layout = solve(cut(mesh))
            crease(layout)
        except DesignError as exc:
            print(f"  ({name}: {str(exc)[:90]}...)")
            continue
        yield name, mesh, layout
    for n in (5, 10, 20, 30):
        mesh, uv = bent_grid(-40.0, n)
        yield f"grid {n}x{n}", mesh, exploded_layout(mesh, uv, k=0.25, r=0.8)


def main() -> None:
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, mesh, layout in cases():
            cp = crease(layout)
            t_crease = best(lambda: crease(layout))
            paths = {s: Path(tmp) / f"p{s}" for s in (".fold", ".svg", ".dxf")}
            t_write = {s: best(lambda: write_pattern(cp, p)) for s, p in paths.items()}
            t_verify = best(lambda: verify_file(paths[".fold"], mesh), runs=1)
            ok = verify_file(paths[".fold"], mesh).ok
            rows.append((name, mesh.n_faces, len(cp.faces), len(cp.edges), t_crease, t_write[".fold"],
                         t_write[".svg"], t_write[".dxf"], t_verify, ok))
    print(f"{'layout':<14}{'mesh faces':>11}{'cp faces':>10}{'cp edges':>10}{'crease s':>10}"
          f"{'fold s':>8}{'svg s':>8}{'dxf s':>8}{'verify s':>10}  ok")
    for r in rows:
        print(f"{r[0]:<14}{r[1]:>11}{r[2]:>10}{r[3]:>10}{r[4]:>10.3f}{r[5]:>8.3f}{r[6]:>8.3f}{r[7]:>8.3f}"
              f"{r[8]:>10.3f}  {r[9]}")


if __name__ == "__main__":
    main()

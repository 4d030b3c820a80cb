"""Benchmark of the automatic cut: time of `cut`, and the efficiency the solver reaches with each
cut setting, on the examples and on generated closed meshes. Not run by CI.

    /tmp/venv/bin/python tests/bench/bench_cut.py [--quick]

Prints one table per mesh group (efficiency per setting; "-" where the solver found no valid
pattern) and the mean over the group, with the machine named.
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

from origamifab.errors import DesignError  # noqa: E402
from origamifab.mesh.cut import cut  # noqa: E402
from origamifab.mesh.cut_search import search_cuts  # noqa: E402
from origamifab.mesh.load import load_mesh  # noqa: E402
from origamifab.origamizer.solve import solve  # noqa: E402

SETTINGS = {
    "default": {},
    "k2": {"force": True, "sharp_count": 2},
    "k4": {"force": True, "sharp_count": 4},
    "k8": {"force": True, "sharp_count": 8},
    "k4 chain": {"force": True, "sharp_count": 4, "chains": True},
    "k8 chain": {"force": True, "sharp_count": 8, "chains": True},
    "k8 saddle": {"force": True, "sharp_count": 8, "saddle_threshold": 0.5},
}


SOLVER_ERRORS: list[str] = []  # exceptions other than DesignError (solver bugs), shown at the end


def score(disk) -> float:
    """The solver's efficiency; a crash other than DesignError is recorded and counted as a
    failure so that the table completes."""
    try:
        return float(solve(disk).report["efficiency"])
    except DesignError:
        raise
    except Exception as exc:  # noqa: BLE001 - a solver bug: report it, do not stop the benchmark
        SOLVER_ERRORS.append(f"{type(exc).__name__}: {exc} (cut edges {list(disk.cut_edges)}, root {disk.root_face})")
        raise DesignError(str(exc)) from exc


def efficiency(disk) -> float | None:
    try:
        return score(disk)
    except DesignError:
        return None


def meshes(quick: bool):
    from test_cut import convex_hull_mesh, double_torus, from_trimesh, torus
    import trimesh

    found = {path.stem: load_mesh(path) for path in sorted((ROOT / "examples").glob("*.obj"))}
    generated = {
        "icosphere1": from_trimesh(trimesh.creation.icosphere(subdivisions=1)),
        "torus 12x6": torus(12, 6),
        "double torus": double_torus(),
    }
    rng = np.random.default_rng(7)
    for k in range(4 if quick else 12):
        pts = rng.normal(size=(int(rng.integers(8, 40)), 3)) * np.array([1.0, 0.7, 0.5])
        generated[f"hull {k}"] = convex_hull_mesh(pts)
    return {"examples": found, "generated": generated}


def main() -> None:
    quick = "--quick" in sys.argv
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    for group, items in meshes(quick).items():
        print(f"\n## {group}: efficiency per cut setting (- = no valid pattern)")
        names = list(SETTINGS) + ["search"]
        print(f"{'mesh':<14} {'faces':>5} {'cut ms':>7} " + " ".join(f"{n:>9}" for n in names))
        table = {n: [] for n in names}
        for name, mesh in items.items():
            t0 = time.perf_counter()
            cut(mesh)
            cut_ms = 1000 * (time.perf_counter() - t0)
            row = []
            for setting, kwargs in SETTINGS.items():
                value = efficiency(cut(mesh, **kwargs))
                table[setting].append(value or 0.0)
                row.append(value)
            found = search_cuts(mesh, score, max_trials=40)
            table["search"].append(found.efficiency or 0.0)
            row.append(found.efficiency)
            cells = " ".join(f"{'-' if v is None else f'{v:.3f}':>9}" for v in row)
            print(f"{name:<14} {mesh.n_faces:>5} {cut_ms:>7.1f} {cells}", flush=True)
        means = " ".join(f"{np.mean(table[n]):>9.3f}" for n in names)
        print(f"{'mean (fail=0)':<14} {'':>5} {'':>7} {means}")
    for text in dict.fromkeys(SOLVER_ERRORS):
        print(f"solver error (counted as no pattern): {text}")


if __name__ == "__main__":
    main()

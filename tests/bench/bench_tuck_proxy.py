"""Benchmark of the tuck proxy (paper Section 4.3.1): build time, trimming rounds and axis depths
on the examples and on icospheres of growing size. Not run by CI.

    /tmp/venv/bin/python tests/bench/bench_tuck_proxy.py
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

import numpy as np
import trimesh

from origamifab.mesh.load import load_mesh
from origamifab.mesh.polymesh import PolyMesh
from origamifab.origamizer.tuck_proxy import mean_edge_length, tuck_proxy

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    meshes = {path.stem: load_mesh(path) for path in sorted((ROOT / "examples").glob("*.obj"))}
    for level in (2, 3, 4):
        ico = trimesh.creation.icosphere(subdivisions=level)
        meshes[f"icosphere{level}"] = PolyMesh(ico.vertices, [tuple(f) for f in ico.faces])
    print(f"{'mesh':<12} {'faces':>6} {'ms':>8} {'rounds':>6} {'d/l min':>8} {'d/l med':>8} {'min (13)':>9} {'min (14)':>9}")
    for name, mesh in meshes.items():
        t0 = time.perf_counter()
        proxy = tuck_proxy(mesh)
        ms = 1000 * (time.perf_counter() - t0)
        length = mean_edge_length(mesh)
        nec = proxy.necessary_conditions()
        print(
            f"{name:<12} {mesh.n_faces:>6} {ms:>8.1f} {proxy.trim_rounds:>6} {proxy.depth.min() / length:>8.3f} "
            f"{np.median(proxy.depth) / length:>8.3f} {nec['13']['min_slack']:>9.3f} {nec['14']['min_slack']:>9.3f}"
        )


if __name__ == "__main__":
    main()

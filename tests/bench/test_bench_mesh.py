"""Benchmark of the load stage: parse + weld + validate, and Topology, on ~3000-face meshes.

Run: python -m pytest tests/bench/test_bench_mesh.py -s   (not run by CI)
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from _meshes import obj_text, torus  # noqa: E402

from origamifab.mesh.load import load_mesh  # noqa: E402
from origamifab.mesh.summary import summarize  # noqa: E402
from origamifab.mesh.topology import Topology  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _best(fn, repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times) * 1e3


def test_bench_load_and_topology(tmp_path):
    quads = torus(60, 50)
    obj = tmp_path / "torus3000.obj"
    obj.write_text(obj_text(quads.vertices, quads.faces))
    tris = [(f[0], f[1], f[2]) for f in quads.faces] + [(f[0], f[2], f[3]) for f in quads.faces]
    soup = trimesh.Trimesh(quads.vertices[np.array(tris)].reshape(-1, 3), np.arange(3 * len(tris)).reshape(-1, 3), process=False)
    stl = tmp_path / "torus6000.stl"
    stl.write_bytes(soup.export(file_type="stl"))
    cases = [("torus 60x50 quads (OBJ)", obj), ("same, 6000-triangle soup (STL)", stl), ("examples/bunny.obj", EXAMPLES / "bunny.obj")]
    load_mesh(obj)  # imports outside the timing
    print(f"\nmachine: {platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}")
    print(f"{'mesh':34} {'faces':>6} {'load ms':>8} {'topology ms':>12} {'fans ms':>8} {'summary ms':>11}")
    for label, path in cases:
        mesh = load_mesh(path)
        load_ms = _best(lambda: load_mesh(path), 3)
        topo_ms = _best(lambda: Topology(mesh))
        fans_ms = _best(lambda: (lambda t: (t.vertex_faces, t.vertex_neighbors, t.boundary_loops))(Topology(mesh)))
        summary_ms = _best(lambda: summarize(mesh))
        print(f"{label:34} {mesh.n_faces:6d} {load_ms:8.1f} {topo_ms:12.2f} {fans_ms:8.2f} {summary_ms:11.2f}")
        assert Topology(mesh).n_faces == mesh.n_faces

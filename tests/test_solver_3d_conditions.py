"""The 3D conditions (10), (11), (13), (14) in the solve's report: present, computed on the final
theta and w, equal to an independent recomputation from the Layout and the tuck proxy; (11)'s
formula against its geometric meaning; (13)/(14) failures end the solve with a one-line
DesignError naming the place."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _solver_meshes import as_disk, height_grid, pyramid_fan

import origamifab.origamizer.solve as solve_module
from origamifab.errors import DesignError, UserError
from origamifab.mesh.cut import cut
from origamifab.mesh.load import load_mesh
from origamifab.origamizer.conditions import CONDITIONS, corner_conditions
from origamifab.origamizer.molecules import build_molecules
from origamifab.origamizer.solve import solve
from origamifab.origamizer.tuck_proxy import tuck_proxy, tuck_width_slack
from origamifab.cli.design import summary_text, tuck_line

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
KEYS = ("10", "11", "13", "14")


# --------------------------------------------------------------------------- independent recomputation
def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.acos(max(-1.0, min(1.0, float(a @ b) / float(np.linalg.norm(a) * np.linalg.norm(b)))))


def _etm_sides(layout, min_length: float):
    """(vertex molecule, its edge molecule on the side, the side's ends a, b) for every side of a
    vertex molecule that borders an edge-tucking molecule (not a boundary molecule, which stands
    on no mesh edge) and is at least min_length long."""
    ems = layout.edge_molecules
    for vm in layout.vertex_molecules:
        c = vm.corners
        for k, m in enumerate(vm.molecules):
            em = ems[m]
            a, b = c[k], c[(k + 1) % len(c)]
            if em.j >= 0 and np.linalg.norm(b - a) >= min_length:
                yield vm, em, a, b


def recompute_10_11(layout, proxy) -> dict[str, tuple[float, int]]:
    """(min slack, violations) of (10) and (11) from the Layout alone: every side of a vertex
    molecule that borders an edge-tucking molecule, phi the largest angle under which another
    corner sees that side, theta and w as seen from the vertex, tau' the angle between the joint
    axis and the edge, d' the axis length; (11) in mean edge lengths."""
    verts = layout.disk.mesh.vertices
    origin = np.asarray(layout.disk.vertex_origin)
    ems = layout.edge_molecules
    lengths = [np.linalg.norm(verts[origin[e.i]] - verts[origin[e.j]]) for e in ems if e.j >= 0]
    scale = float(np.mean(lengths))
    s10, s11 = [], []
    for vm, em, a, b in _etm_sides(layout, 1e-9 * scale):
        phi = max(_angle(a - p, b - p) for p in vm.corners
                  if np.linalg.norm(a - p) >= 1e-9 * scale and np.linalg.norm(b - p) >= 1e-9 * scale)
        mine = em.i == vm.disk_vertex
        theta = em.theta if mine else -em.theta
        w = em.w_ij if mine else em.w_ji
        i, j = vm.vertex, int(origin[em.j if mine else em.i])
        tau = _angle(proxy.axis[i], verts[j] - verts[i])
        s10.append(math.pi - tau - (phi - theta / 2))
        s11.append((2 * math.sin(tau - theta / 2) * proxy.depth[i] - w) / scale)
    return {"10": (min(s10), sum(s < -1e-9 for s in s10)), "11": (min(s11), sum(s < -1e-9 for s in s11))}


def assert_report_matches(layout, proxy):
    conditions = layout.report["conditions"]
    for key in KEYS:
        entry = conditions[key]
        assert set(entry) >= {"min_slack", "where", "violations", "condition", "required"}
        assert entry["condition"] == CONDITIONS[key][0]
    got = recompute_10_11(layout, proxy)
    for key in ("10", "11"):
        low, bad = got[key]
        assert math.isclose(conditions[key]["min_slack"], low, abs_tol=1e-9), key
        assert conditions[key]["violations"] == bad, key


# --------------------------------------------------------------------------- hand-checkable meshes
def test_cube_corner_values_by_hand():
    """At a cube corner the joint axis is the diagonal, so tau' = acos(1/sqrt 3) on every edge;
    the square faces are kept whole (alpha = pi / 2): (13) = 3 pi / 2 - 2 tau', (14) = pi - tau'."""
    mesh = load_mesh(EXAMPLES / "cube.obj")
    layout = solve(cut(mesh))
    proxy = tuck_proxy(mesh)
    tau = math.acos(1 / math.sqrt(3))
    assert np.allclose(proxy.tau, tau, atol=1e-9)
    c = layout.report["conditions"]
    assert math.isclose(c["13"]["min_slack"], 1.5 * math.pi - 2 * tau, abs_tol=1e-9)
    assert math.isclose(c["14"]["min_slack"], math.pi - tau, abs_tol=1e-9)
    assert c["13"]["violations"] == c["14"]["violations"] == 0
    assert_report_matches(layout, proxy)
    assert c["10"]["required"] is False and c["11"]["required"] is False
    assert layout.report["tuck_proxy"]["side"] == "behind the surface"


def test_pyramid_apex_by_hand():
    """The apex of a 6-triangle cone of height 0.8 over the unit circle: axis straight down,
    tau' = atan(1 / 0.8) on every edge from the apex; at the apex corners alpha is the triangle's
    angle there (60 degrees' worth of the base circle seen from the apex)."""
    mesh = pyramid_fan(6, 0.8, 1.0)
    proxy = tuck_proxy(mesh)
    assert np.allclose(proxy.axis[0], [0, 0, -1], atol=1e-9)
    tau = math.atan(1 / 0.8)
    assert np.allclose(proxy.tau_prime(np.zeros(6, int), np.arange(1, 7)), tau)
    layout = solve(as_disk(mesh))
    assert_report_matches(layout, proxy)
    apex_alpha = _angle(mesh.vertices[1] - mesh.vertices[0], mesh.vertices[2] - mesh.vertices[0])
    corners = corner_conditions(build_molecules(as_disk(mesh)), proxy)
    assert corners["13"]["min_slack"] <= 2 * math.pi - apex_alpha - 2 * tau + 1e-12


def test_width_condition_is_the_crease_on_the_joint_axis():
    """(11)'s derivation checked by construction: the flap corner A at the origin, the leg along
    +x, the side of width w leaving A at pi / 2 + theta / 2, the flap's folded edge through the
    side's midpoint perpendicular to it. The ray from A at tau' meets that edge after d_edge; with
    d' = d_edge the slack is zero, with a longer axis positive, a shorter negative."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        theta = rng.uniform(-1.2, 1.2)
        tau = rng.uniform(abs(theta) / 2 + 0.1, math.pi - 0.1)
        if not 0 < tau - theta / 2 < math.pi:
            continue
        w = rng.uniform(0.01, 2.0)
        side = np.array([math.cos(math.pi / 2 + theta / 2), math.sin(math.pi / 2 + theta / 2)])
        mid = 0.5 * w * side
        edge_dir = np.array([math.cos(theta / 2), math.sin(theta / 2)])  # the folded edge, perpendicular to the side
        ray = np.array([math.cos(tau), math.sin(tau)])
        # A + t ray = mid + s edge_dir
        t, _ = np.linalg.solve(np.stack([ray, -edge_dir], axis=1), mid)
        assert t > 0
        assert math.isclose(tuck_width_slack(w, tau, theta, t), 0.0, abs_tol=1e-9)
        assert tuck_width_slack(w, tau, theta, 1.01 * t) > 0 > tuck_width_slack(w, tau, theta, 0.99 * t)
    # a flat vertex: tau' = pi / 2, theta = 0: the fin of depth w / 2 fits an axis of length d'
    assert math.isclose(tuck_width_slack(0.6, math.pi / 2, 0.0, 0.3), 0.0, abs_tol=1e-12)


def _circumcentre(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    sa, sb, sc = a @ a, b @ b, c @ c
    return np.array([sa * (b[1] - c[1]) + sb * (c[1] - a[1]) + sc * (a[1] - b[1]),
                     sa * (c[0] - b[0]) + sb * (a[0] - c[0]) + sc * (b[0] - a[0])]) / d


def test_potential_tuck_angle_is_the_angle_to_the_voronoi_vertex():
    """(10)'s tau = pi - phi + theta / 2, measured on the layout: at the corner A of VTM(i) on a
    side bordering ETM(i, j), the angle between the leg A B (the copy of edge ij) and the crease
    from A to the circumcentre of the Delaunay triangle over that side. This checks the reading of
    phi (the apex on VTM(i)'s side) and of theta's sign seen from i."""
    mesh = height_grid(3, 3, lambda x, y: 0.3 * math.sin(x) * math.cos(0.8 * y))
    layout = solve(as_disk(mesh))
    checked = 0
    for vm, em, a, b in _etm_sides(layout, 1e-6):
        others = [p for p in vm.corners if min(np.linalg.norm(p - a), np.linalg.norm(p - b)) > 1e-9]
        angles = [_angle(a - p, b - p) for p in others]
        apex = others[int(np.argmax(angles))]
        phi = max(angles)
        mine = em.i == vm.disk_vertex
        theta = em.theta if mine else -em.theta
        quad = em.corners  # copies of i in p0, j in p0, j in p1, i in p1
        corner, leg_end = (quad[0], quad[1]) if mine else (quad[1], quad[0])
        if np.linalg.norm(corner - a) > 1e-9 and np.linalg.norm(corner - b) > 1e-9:
            corner, leg_end = (quad[3], quad[2]) if mine else (quad[2], quad[3])
        assert min(np.linalg.norm(corner - a), np.linalg.norm(corner - b)) < 1e-9
        tau = math.pi - phi + theta / 2
        if not 0.05 < tau < math.pi - 0.05:
            continue
        voronoi = _circumcentre(a, b, apex)
        assert math.isclose(_angle(leg_end - corner, voronoi - corner), tau, abs_tol=1e-7)
        checked += 1
    assert checked > 20


# --------------------------------------------------------------------------- generated height fields
@settings(max_examples=8, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(nx=st.integers(2, 4), ny=st.integers(2, 4), a=st.floats(-0.5, 0.5), b=st.floats(0.3, 1.5),
       quads=st.booleans())
def test_height_fields_report_what_the_layout_gives(nx, ny, a, b, quads):
    mesh = height_grid(nx, ny, lambda x, y: a * math.sin(b * x) * math.cos(0.8 * b * y), quads=quads)
    try:
        layout = solve(as_disk(mesh))
    except DesignError:
        return  # no valid layout for this field: nothing reported
    assert_report_matches(layout, tuck_proxy(mesh))


def test_split_bunny_reports_what_the_layout_gives():
    """The bunny with the cut the design chooses: its layout has split molecules (Section 7), and
    (10), (11) are computed on the split theta and w, piece by piece."""
    from origamifab.origamizer.design import design

    mesh = load_mesh(EXAMPLES / "bunny.obj")
    _, report = design(mesh)
    disk = cut(mesh, root=report["root_face"], cuts=[tuple(e) for e in report["cut_edges"]])
    layout = solve(disk)
    assert layout.report["counts"]["splits"] > 0
    assert_report_matches(layout, tuck_proxy(mesh))
    for key in KEYS:
        assert report["conditions"][key]["min_slack"] is not None
    assert "3D conditions: (10) slack" in summary_text(report, [])


def test_flip_changes_the_side_and_the_angles():
    """Flipped tucks are the design of the mesh with its orientation reversed: its proxy is the
    original's flipped one, and the solve's conditions are measured against it."""
    from origamifab.origamizer.design import design, flipped_tucks

    mesh = pyramid_fan(5, 0.5)
    proxy = tuck_proxy(mesh, flip=True)
    assert np.allclose(proxy.axis[0], [0, 0, 1], atol=1e-9)
    assert np.allclose(tuck_proxy(flipped_tucks(mesh)).axis, proxy.axis, atol=1e-12)
    assert_report_matches(solve(as_disk(flipped_tucks(mesh))), proxy)
    _, report = design(mesh, flip_tucks=True)
    assert report["tuck_proxy"]["side"].startswith("flipped")
    with pytest.raises(UserError, match="closed mesh"):
        design(load_mesh(EXAMPLES / "octahedron.obj"), flip_tucks=True)


# --------------------------------------------------------------------------- (13), (14) refuse
def _axis_along(proxy, v: int, direction: np.ndarray):
    axis = proxy.axis.copy()
    axis[v] = direction / np.linalg.norm(direction)
    return replace(proxy, axis=axis)


def test_axis_in_a_face_plane_fails_13_and_14_in_one_line(monkeypatch):
    """A joint axis pointing straight away from one neighbour (tau' = pi: (14) fails), which puts
    it in the plane of the faces on that edge, outside their corner ((13) fails too). The solve
    stops before any LP with one line naming the vertex and the face, and what to do."""
    mesh = height_grid(3, 3)
    v = 5  # an interior vertex (1, 1)
    proxy = _axis_along(tuck_proxy(mesh), v, mesh.vertices[v] - mesh.vertices[v + 1])
    disk = as_disk(mesh)
    report = corner_conditions(build_molecules(disk), proxy)
    assert report["14"]["violations"] >= 1 and report["14"]["where"].startswith(f"vertex {v} in face ")
    assert report["13"]["violations"] >= 1
    monkeypatch.setattr(solve_module, "mesh_tuck_proxy", lambda mesh, flip=False: proxy)
    with pytest.raises(DesignError) as err:
        solve(disk)
    message = str(err.value)
    assert "\n" not in message
    assert f"at vertex {v} in face" in message and "condition (1" in message
    assert "triangulate" in message and "cut" in message


def test_a_concave_corner_fails_13():
    """The necessary condition on an L-shaped face kept whole: the reflex corner fails (13) by
    pi / 2 (tau' = pi / 2 on both edges of a flat face, alpha = 3 pi / 2); the pipeline
    triangulates such faces, so the solve never meets one."""
    from origamifab.mesh.polymesh import PolyMesh

    verts = np.array([(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (0, 2, 0)], dtype=float)
    mesh = PolyMesh(verts, [(0, 1, 2, 3, 4, 5)])
    entry = tuck_proxy(mesh).necessary_conditions()["13 concave"]
    assert entry["violations"] == 1 and entry["where"] == "vertex 3 in face 0"
    assert math.isclose(entry["min_slack"], -0.5 * math.pi)
    mm = build_molecules(as_disk(mesh))  # the solve's molecule mesh triangulates it
    assert sum(k == "surface" for k in mm.poly_kind) == 4
    report = corner_conditions(mm, tuck_proxy(mesh))
    assert report["13"]["violations"] == 0 and report["14"]["violations"] == 0


# --------------------------------------------------------------------------- summary and command
def test_summary_has_one_line_for_the_3d_conditions():
    mesh = load_mesh(EXAMPLES / "octahedron.obj")
    layout = solve(cut(mesh))
    line = tuck_line(layout.report["conditions"])
    assert line.startswith("3D conditions: (10) slack ")
    for key in KEYS:
        assert f"({key}) slack" in line
    assert "\n" not in line


def test_command_prints_and_reports_the_3d_conditions(tmp_path):
    import json
    import subprocess
    import sys

    run = lambda *a: subprocess.run([sys.executable, "-m", "origamifab", "design", *a],  # noqa: E731
                                    capture_output=True, text=True)
    rep = tmp_path / "r.json"
    proc = run(str(EXAMPLES / "saddle.obj"), "-o", str(tmp_path / "s.fold"), "--trials", "1",
               "--report", str(rep), "--flip-tucks")
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stdout.splitlines() if line.startswith("3D conditions:")]
    assert len(lines) == 1 and "(13) slack" in lines[0]
    report = json.loads(rep.read_text())
    for key in KEYS:
        assert report["conditions"][key]["min_slack"] is not None
    assert report["tuck_proxy"]["side"].startswith("flipped")
    proc = run(str(EXAMPLES / "cube.obj"), "-o", str(tmp_path / "c.fold"), "--flip-tucks")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "c.fold").exists()

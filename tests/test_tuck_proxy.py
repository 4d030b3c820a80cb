"""The tuck proxy: axes point inward, no two strips cross (checked here with an independent
segment-triangle test), d' > 0, tau' in (0, pi); flipping; the condition evaluations."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from origamifab.mesh.polymesh import PolyMesh
from origamifab.origamizer.tuck_proxy import (
    evaluate_3d,
    surface_triangles,
    tuck_angle_slack,
    tuck_proxy,
    tuck_width_slack,
)
from test_cut import (
    annulus,
    cap,
    convex_hull_mesh,
    cube_quads,
    double_torus,
    from_trimesh,
    octahedron,
    tetrahedron,
    torus,
)


# --------------------------------------------------------------------------- independent checks
def segments_hit_triangles(p: np.ndarray, q: np.ndarray, tri: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """(N,) whether segment p[n]q[n] meets triangle tri[n] (Moller-Trumbore, closed)."""
    d = q - p
    e1 = tri[:, 1] - tri[:, 0]
    e2 = tri[:, 2] - tri[:, 0]
    h = np.cross(d, e2)
    a = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(a) > eps
    f = np.where(ok, 1.0 / np.where(ok, a, 1.0), 0.0)
    s = p - tri[:, 0]
    u = f * np.einsum("ij,ij->i", s, h)
    qv = np.cross(s, e1)
    v = f * np.einsum("ij,ij->i", d, qv)
    t = f * np.einsum("ij,ij->i", e2, qv)
    return ok & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (t >= -1e-9) & (t <= 1 + 1e-9)


def triangles_cross(ta: np.ndarray, tb: np.ndarray) -> np.ndarray:
    """(N,) whether triangles ta[n], tb[n] intersect (non-coplanar case: an edge of one meets the
    other)."""
    hit = np.zeros(len(ta), dtype=bool)
    for x, y in ((ta, tb), (tb, ta)):
        for k in range(3):
            hit |= segments_hit_triangles(x[:, k], x[:, (k + 1) % 3], y)
    return hit


def proxy_triangles(proxy):
    """Strip triangles with the mesh vertices each touches, and surface triangles likewise."""
    mesh = proxy.mesh
    strips = proxy.strips().reshape(-1, 3, 3)
    strip_verts = np.repeat(mesh.edges, 2, axis=0)  # both triangles of edge (a, b) touch a and b
    surf_ids = surface_triangles(mesh)
    return strips, strip_verts, mesh.vertices[surf_ids], surf_ids


def assert_no_crossing(proxy):
    strips, strip_verts, surf, surf_ids = proxy_triangles(proxy)
    n = len(strips)
    i, j = np.triu_indices(n, 1)
    apart = ~(strip_verts[i][:, :, None] == strip_verts[j][:, None, :]).any(axis=(1, 2))
    i, j = i[apart], j[apart]
    assert not triangles_cross(strips[i], strips[j]).any(), "two strips that share no vertex cross"
    i, j = np.meshgrid(np.arange(n), np.arange(len(surf)), indexing="ij")
    i, j = i.ravel(), j.ravel()
    apart = ~(strip_verts[i][:, :, None] == surf_ids[j][:, None, :]).any(axis=(1, 2))
    i, j = i[apart], j[apart]
    assert not triangles_cross(strips[i], surf[j]).any(), "a strip crosses a surface face"


def winding_number(mesh: PolyMesh, points: np.ndarray) -> np.ndarray:
    """Generalised winding number of a closed mesh at each point (1 inside, 0 outside)."""
    tri = mesh.vertices[surface_triangles(mesh)]
    a = tri[None, :, 0] - points[:, None]
    b = tri[None, :, 1] - points[:, None]
    c = tri[None, :, 2] - points[:, None]
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    num = np.einsum("ptk,ptk->pt", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("ptk,ptk->pt", a, b) * lc + np.einsum("ptk,ptk->pt", b, c) * la
    den += np.einsum("ptk,ptk->pt", c, a) * lb
    return (2 * np.arctan2(num, den)).sum(axis=1) / (4 * np.pi)


def assert_basic(proxy):
    used = np.bincount(np.concatenate([np.array(f) for f in proxy.mesh.faces]), minlength=proxy.mesh.n_vertices) > 0
    assert (proxy.depth[used] > 0).all()
    assert np.allclose(np.linalg.norm(proxy.axis[used], axis=1), 1.0)
    assert ((proxy.tau > 0) & (proxy.tau < np.pi)).all()
    assert (proxy.margin[used] > 0).all()  # every axis is behind every face plane at its vertex


CONVEX = {
    "cube": cube_quads,
    "octahedron": octahedron,
    "tetrahedron": tetrahedron,
    "icosphere": lambda: from_trimesh(trimesh.creation.icosphere(subdivisions=2)),
    "thin box": lambda: from_trimesh(trimesh.creation.box((3, 1, 0.3))),
}


@pytest.mark.parametrize("name", sorted(CONVEX))
def test_convex_axes_end_inside(name):
    mesh = CONVEX[name]()
    proxy = tuck_proxy(mesh)
    assert_basic(proxy)
    assert_no_crossing(proxy)
    ends = proxy.ends
    for f in mesh.faces:  # strictly inside every face plane
        v = mesh.vertices[list(f)]
        n = np.cross(v[1] - v[0], v[2] - v[0])
        assert (((ends - v[0]) @ n) < 0).all()


@pytest.mark.parametrize("maker", [lambda: torus(16, 8), double_torus], ids=["torus", "double torus"])
def test_non_convex_axes_end_inside(maker):
    mesh = maker()
    proxy = tuck_proxy(mesh)
    assert_basic(proxy)
    assert_no_crossing(proxy)
    assert np.allclose(winding_number(mesh, proxy.ends), 1.0, atol=1e-6)
    # ... and every point of every strip is inside too (sampled at the strip centres).
    centres = proxy.strips().mean(axis=2).reshape(-1, 3)
    assert np.allclose(winding_number(mesh, centres), 1.0, atol=1e-6)


def test_trimming_shortens_axes_that_would_cross():
    mesh = cube_quads()
    deep = tuck_proxy(mesh, offset=5.0)  # asks for axes far longer than the cube is wide
    assert deep.trim_rounds > 0
    assert_no_crossing(deep)
    assert (deep.depth < math.sqrt(3) / 2).all()  # they would meet at the centre


def test_saddle_axes_are_behind_every_face():
    n = 6
    xs = np.linspace(-1, 1, n + 1)
    verts = np.array([(x, y, 0.6 * (x * x - y * y)) for x in xs for y in xs])
    idx = lambda i, j: i * (n + 1) + j  # noqa: E731
    faces = [(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)) for i in range(n) for j in range(n)]
    mesh = PolyMesh(verts, faces)
    proxy = tuck_proxy(mesh)
    assert_basic(proxy)
    assert_no_crossing(proxy)
    centre = idx(n // 2, n // 2)
    assert proxy.axis[centre, 2] < -0.9  # behind the +z-facing surface


def test_flip_sends_tucks_to_the_other_side():
    for mesh in (cap(), annulus()):
        a = tuck_proxy(mesh)
        b = tuck_proxy(mesh, flip=True)
        assert_basic(b)
        assert np.allclose(b.axis, -a.axis)
        assert np.allclose(b.tau, np.pi - a.tau)
    mesh = annulus()
    assert (tuck_proxy(mesh).axis[:, 2] < 0).all()  # faces point +z: tucks go below
    assert (tuck_proxy(mesh, flip=True).axis[:, 2] > 0).all()


def test_tau_prime_matches_the_edge_table():
    mesh = torus(10, 6)
    proxy = tuck_proxy(mesh)
    e = mesh.edges
    assert np.allclose(proxy.tau_prime(e[:, 0], e[:, 1]), proxy.tau[:, 0])
    assert np.allclose(proxy.tau_prime(e[:, 1], e[:, 0]), proxy.tau[:, 1])
    # By definition: the angle between the axis and the edge.
    i, j = int(e[3, 0]), int(e[3, 1])
    d = mesh.vertices[j] - mesh.vertices[i]
    assert math.isclose(proxy.tau[3, 0], math.acos(proxy.axis[i] @ d / np.linalg.norm(d)), abs_tol=1e-9)


# --------------------------------------------------------------------------- conditions
def test_concave_corner_violates_the_necessary_conditions():
    # A flat L-shaped hexagon: its reflex corner (vertex 3) cannot be tucked without triangulating.
    verts = np.array([(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (0, 2, 0)], dtype=float)
    mesh = PolyMesh(verts, [(0, 1, 2, 3, 4, 5)])
    proxy = tuck_proxy(mesh)
    report = proxy.necessary_conditions()
    entry = report["13 concave"]
    assert entry["violations"] == 1 and entry["where"] == "vertex 3 in face 0"
    assert math.isclose(entry["min_slack"], 2 * np.pi - 1.5 * np.pi - np.pi)  # tau' = pi/2 each
    assert report["14"]["min_slack"] > 0
    k = int(np.flatnonzero(proxy.corner_vertex == 3)[0])
    assert math.isclose(proxy.corner_alpha[k], 1.5 * np.pi)


def test_convex_meshes_pass_the_necessary_conditions():
    for maker in (cube_quads, octahedron, lambda: torus(12, 6)):
        report = tuck_proxy(maker()).necessary_conditions()
        assert report["13"]["violations"] == 0 and report["14"]["violations"] == 0
        assert report["13 concave"]["min_slack"] is None  # no concave corner


def test_condition_slacks_are_vectorised_formulas():
    rng = np.random.default_rng(1)
    phi, theta, tau, w, d = (rng.uniform(0.1, 2.0, 50) for _ in range(5))
    s10 = tuck_angle_slack(phi, theta, tau)
    s11 = tuck_width_slack(w, tau, theta, d)
    for k in range(50):
        assert math.isclose(s10[k], math.pi - tau[k] - (phi[k] - theta[k] / 2))
        assert math.isclose(s11[k], 2 * math.sin(tau[k] - theta[k] / 2) * d[k] - w[k])


def test_evaluate_3d_reports_the_worst_place():
    mesh = cube_quads()
    proxy = tuck_proxy(mesh)
    e = mesh.edges
    i, j = e[:, 0], e[:, 1]
    n = len(i)
    theta = np.zeros(n)
    phi = np.full(n, 0.5)
    phi[4] = 3.0  # too wide a Delaunay angle at one molecule
    w = np.zeros(n)
    report = evaluate_3d(proxy, i, j, theta, phi, w)
    assert report["10"]["where"] == f"edge {i[4]}-{j[4]} at vertex {i[4]}"
    assert report["10"]["violations"] == 1
    assert math.isclose(report["10"]["min_slack"], np.pi - proxy.tau[4, 0] - 3.0)
    assert report["11"]["violations"] == 0  # zero width always fits (tau' > theta / 2 = 0)
    wide = evaluate_3d(proxy, i, j, theta, phi, np.full(n, 10.0))  # wider than twice any axis
    assert wide["11"]["violations"] == n


# --------------------------------------------------------------------------- random convex solids
@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(5, 40), flat=st.floats(0.1, 1.0))
def test_random_convex_hulls(seed, n, flat):
    check_convex_hull(seed, n, flat)


def test_flat_five_point_hull():
    """Found by hypothesis: at the flat tip of this hull the gradient method's min-norm point had
    not converged in 300 steps and gave an axis in front of a face (margin -0.006), which the
    trimming could only shrink to nothing. The exact fallback (Wolfe) gives margin 0.018."""
    check_convex_hull(0, 5, 0.125)


def check_convex_hull(seed, n, flat):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(n, 3)) * np.array([1.0, 0.7, flat])
    try:
        mesh = convex_hull_mesh(points)
    except Exception:  # degenerate point sets
        assume(False)
    proxy = tuck_proxy(mesh)
    assert_basic(proxy)
    assert_no_crossing(proxy)
    assert np.allclose(winding_number(mesh, proxy.ends), 1.0, atol=1e-6)

"""Topology (half-edge adjacency, fans, boundary loops, invariants) on meshes with known counts."""

from __future__ import annotations

import time

import numpy as np
import pytest

from _meshes import cube, grid, ring, tetrahedron, torus, voxels
from origamifab.mesh.polymesh import PolyMesh
from origamifab.mesh.topology import Topology, half_edges


def signed_volume(mesh: PolyMesh) -> float:
    v = mesh.vertices
    total = 0.0
    for f in mesh.faces:
        for k in range(1, len(f) - 1):
            total += np.dot(v[f[0]], np.cross(v[f[k]], v[f[k + 1]])) / 6
    return total


@pytest.mark.parametrize(
    "mesh, V, E, F, loops, chi, genus, closed",
    [
        (tetrahedron(), 4, 6, 4, 0, 2, 0, True),
        (cube(), 8, 12, 6, 0, 2, 0, True),
        (torus(8, 6), 48, 96, 48, 0, 0, 1, True),
        (ring(3, 3, [(1, 1)]), 32, 64, 32, 0, 0, 1, True),
        (ring(5, 3, [(1, 1), (3, 1)]), 48, 100, 50, 0, -2, 2, True),
        (ring(7, 3, [(1, 1), (3, 1), (5, 1)]), 64, 136, 68, 0, -4, 3, True),
        (grid(4, 3), 20, 31, 12, 1, 1, 0, False),
        (grid(3, 3, {(1, 1)}), 16, 24, 8, 2, 0, 0, False),
    ],
    ids=["tetrahedron", "cube", "torus", "voxel-torus", "genus-2", "genus-3", "disk", "annulus"],
)
def test_known_counts(mesh, V, E, F, loops, chi, genus, closed):
    t = Topology(mesh)
    assert (t.n_used_vertices, t.n_edges, t.n_faces) == (V, E, F)
    assert len(t.boundary_loops) == loops
    assert t.euler == chi
    assert t.genus == genus
    assert t.closed is closed
    assert t.n_components == 1
    if closed:
        assert signed_volume(mesh) > 0  # the builders are outward; keeps the fixtures honest


def test_edge_numbering_matches_polymesh():
    for mesh in [tetrahedron(), cube(), torus(), grid(3, 2), ring(5, 3, [(1, 1), (3, 1)])]:
        t = Topology(mesh)
        assert np.array_equal(t.edges, mesh.edges)
        for f, face in enumerate(mesh.faces):
            for k, e in enumerate(t.face_edges[f]):
                a, b = face[k], face[(k + 1) % len(face)]
                assert mesh.edge_index[(min(a, b), max(a, b))] == e


def test_half_edge_numbering_on_mixed_polygons():
    faces = ((0, 1, 2, 3, 4), (0, 4, 5), (4, 3, 6, 5))
    he = half_edges(faces, 7)
    assert he.face_sizes.tolist() == [5, 3, 4]
    assert he.he_from.tolist() == [0, 1, 2, 3, 4, 0, 4, 5, 4, 3, 6, 5]
    assert he.he_to.tolist() == [1, 2, 3, 4, 0, 4, 5, 0, 3, 6, 5, 4]
    assert np.array_equal(he.he_next, [1, 2, 3, 4, 0, 6, 7, 5, 9, 10, 11, 8])
    assert np.array_equal(he.he_prev, [4, 0, 1, 2, 3, 7, 5, 6, 11, 8, 9, 10])
    mesh = PolyMesh(np.zeros((7, 3)), faces)
    expected = [mesh.edge_index[tuple(sorted((a, b)))] for a, b in zip(he.he_from, he.he_to)]
    assert he.he_edge.tolist() == expected


def test_edge_faces_left_and_right():
    for mesh in [cube(), grid(3, 3, {(1, 1)}), torus()]:
        t = Topology(mesh)
        for e, (a, b) in enumerate(t.edges):
            left, right = t.edge_faces[e]
            assert left >= 0 or right >= 0
            if left >= 0:
                f = mesh.faces[left]
                assert any(f[k] == a and f[(k + 1) % len(f)] == b for k in range(len(f)))
            if right >= 0:
                f = mesh.faces[right]
                assert any(f[k] == b and f[(k + 1) % len(f)] == a for k in range(len(f)))
        assert np.array_equal(t.boundary_edge_mask, (t.edge_faces < 0).any(axis=1))


def _fan_angles(mesh: PolyMesh, v: int, nbrs, normal) -> np.ndarray:
    """Angles of the neighbours of v around `normal`, unwrapped in the given order."""
    normal = normal / np.linalg.norm(normal)
    x = np.cross(normal, [0.3, 0.5, 0.7])
    x /= np.linalg.norm(x)
    y = np.cross(normal, x)
    d = mesh.vertices[list(nbrs)] - mesh.vertices[v]
    return np.unwrap(np.arctan2(d @ y, d @ x))


@pytest.mark.parametrize("mesh", [tetrahedron(), cube(), voxels({(0, 0, 0), (1, 0, 0)})])
def test_fans_counter_clockwise_on_convex_closed(mesh):
    t = Topology(mesh)
    centre = mesh.vertices.mean(axis=0)
    for v in range(mesh.n_vertices):
        faces, nbrs = t.vertex_faces[v], t.vertex_neighbors[v]
        assert len(faces) == len(nbrs) and not t.is_boundary_vertex(v)
        assert sorted(faces) == sorted(f for f, face in enumerate(mesh.faces) if v in face)
        # consecutive faces share the edge to the neighbour between them
        for k, f in enumerate(faces):
            g = faces[(k + 1) % len(faces)]
            shared = set(mesh.faces[f]) & set(mesh.faces[g])
            assert {v, nbrs[(k + 1) % len(nbrs)]} <= shared
        ang = _fan_angles(mesh, v, nbrs + nbrs[:1], mesh.vertices[v] - centre)
        assert np.all(np.diff(ang) > 0) and np.isclose(ang[-1] - ang[0], 2 * np.pi)


def test_fans_on_flat_disk_boundary_and_interior():
    mesh = grid(3, 3)
    t = Topology(mesh)
    up = np.array([0, 0, 1.0])
    for v in range(mesh.n_vertices):
        nbrs = t.vertex_neighbors[v]
        if t.is_boundary_vertex(v):
            assert len(nbrs) == len(t.vertex_faces[v]) + 1
            ang = _fan_angles(mesh, v, nbrs, up)
            assert np.all(np.diff(ang) > 0) and ang[-1] - ang[0] <= np.pi + 1e-9
            # the fan starts at a boundary edge and ends at one
            for w in (nbrs[0], nbrs[-1]):
                e = mesh.edge_index[(min(v, w), max(v, w))]
                assert t.boundary_edge_mask[e]
        else:
            assert len(nbrs) == len(t.vertex_faces[v]) == 4
            ang = _fan_angles(mesh, v, nbrs + nbrs[:1], up)
            assert np.all(np.diff(ang) > 0) and np.isclose(ang[-1] - ang[0], 2 * np.pi)
    assert t.boundary_vertex_mask.sum() == 12


def test_boundary_loops_run_with_the_faces():
    mesh = grid(3, 3, {(1, 1)})
    t = Topology(mesh)
    loops = t.boundary_loops
    assert sorted(len(loop) for loop in loops) == [4, 12]

    def signed_area(loop):
        p = mesh.vertices[list(loop)][:, :2]
        return 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])

    outer = max(loops, key=len)
    inner = min(loops, key=len)
    assert signed_area(outer) == pytest.approx(9.0)  # counter-clockwise, like the faces
    assert signed_area(inner) == pytest.approx(-1.0)  # a hole runs the other way
    for loop in loops:
        for a, b in zip(loop, loop[1:] + loop[:1]):
            e = mesh.edge_index[(min(a, b), max(a, b))]
            left, right = t.edge_faces[e]
            assert (left >= 0) == (a < b) and (right >= 0) == (a > b)


def test_geometry_area_bbox_histogram():
    t = Topology(cube())
    assert t.area == pytest.approx(6.0)
    assert t.bbox == ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert t.face_size_histogram == {4: 6}
    tor = torus(40, 30)
    # polygonal torus area approaches 4 pi^2 R r from below
    assert 0.98 * 4 * np.pi**2 * 3 < Topology(tor).area < 4 * np.pi**2 * 3
    mixed = PolyMesh(np.array([(0, 0, 0), (2, 0, 0), (2, 1, 0), (0, 1, 0), (1, 2, 0)], float),
                     [(0, 1, 2, 3), (3, 2, 4)])
    mt = Topology(mixed)
    assert mt.face_size_histogram == {3: 1, 4: 1}
    assert mt.face_areas.tolist() == pytest.approx([2.0, 1.0])
    assert np.allclose(mt.face_vector_areas[:, 2], [2.0, 1.0])


def test_several_components_labelled_largest_first():
    a = grid(1, 1)
    b = cube()
    pts = np.vstack([a.vertices, b.vertices + 5])
    faces = list(a.faces) + [tuple(i + 4 for i in f) for f in b.faces]
    t = Topology(PolyMesh(pts, faces))
    assert t.n_components == 2
    assert t.face_components.tolist() == [1] + [0] * 6
    assert t.genus == 0  # (2c - chi - b) / 2 = (4 - 3 - 1) / 2


def test_rejects_what_validate_must_catch():
    nonmanifold = PolyMesh(np.zeros((5, 3)), [(0, 1, 2), (1, 0, 3), (0, 1, 4)])
    with pytest.raises(ValueError, match="every edge to have at most two faces"):
        Topology(nonmanifold)
    misoriented = PolyMesh(np.zeros((4, 3)), [(0, 1, 2), (0, 1, 3)])
    with pytest.raises(ValueError, match="consistently oriented faces"):
        Topology(misoriented)
    # two cones sharing an apex: edge-manifold, but vertex 0 has two fans
    pinched = PolyMesh(np.zeros((7, 3)), [(0, 1, 2), (0, 2, 3), (0, 3, 1), (0, 4, 5), (0, 5, 6), (0, 6, 4)])
    with pytest.raises(ValueError, match="vertex 0"):
        Topology(pinched).vertex_fans


def test_fast_on_3000_faces():
    Topology(cube()).genus  # import scipy outside the timed part
    mesh = torus(60, 50)
    start = time.perf_counter()
    t = Topology(mesh)
    t.vertex_neighbors, t.vertex_faces, t.boundary_loops, t.face_edges, t.area, t.genus
    elapsed = time.perf_counter() - start
    assert t.genus == 1
    assert elapsed < 0.5  # ~15 ms on a laptop core; a generous guard against quadratic code

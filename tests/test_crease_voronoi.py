"""Voronoi folding of vertex-tucking molecules: Delaunay of convex corners, merged centres, creases."""

import math

import numpy as np
from hypothesis import assume, given, settings, strategies as st
from scipy.spatial import Delaunay

from origamifab.origamizer.voronoi import circumcentre, delaunay_polygon, voronoi_fold


def regular(k: int, radius: float = 1.0, phase: float = 0.0) -> np.ndarray:
    a = phase + 2 * math.pi * np.arange(k) / k
    return radius * np.c_[np.cos(a), np.sin(a)]


def area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


@st.composite
def convex_polygons(draw):
    k = draw(st.integers(3, 9))
    gaps = np.array(draw(st.lists(st.floats(0.2, 1.0), min_size=k, max_size=k)))
    angles = np.cumsum(gaps / gaps.sum() * 2 * math.pi)
    radii = np.array(draw(st.lists(st.floats(0.5, 1.0), min_size=k, max_size=k)))
    pts = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
    from scipy.spatial import ConvexHull
    return pts[ConvexHull(pts).vertices]


@settings(max_examples=60, deadline=None)
@given(convex_polygons())
def test_delaunay_is_empty_circle_and_tiles(pts):
    tris = delaunay_polygon(pts)
    assert len(tris) == len(pts) - 2
    total = 0.0
    for a, b, c in tris:
        t = pts[[a, b, c]]
        assert area(t) > 0  # counter-clockwise, not degenerate
        total += area(t)
        cc = circumcentre(*t)
        r = np.linalg.norm(t[0] - cc)
        others = np.delete(pts, [a, b, c], axis=0)
        assert np.all(np.linalg.norm(others - cc, axis=1) >= r * (1 - 1e-9))
    assert math.isclose(total, area(pts), rel_tol=1e-12)


@settings(max_examples=30, deadline=None)
@given(convex_polygons())
def test_delaunay_matches_qhull_on_generic_points(pts):
    tris = delaunay_polygon(pts)
    for t in tris:  # generic: no fourth corner (nearly) on a triangle's circle
        cc = circumcentre(*pts[list(t)])
        d = np.linalg.norm(np.delete(pts, list(t), axis=0) - cc, axis=1)
        assume(d.size == 0 or d.min() > np.linalg.norm(pts[t[0]] - cc) * (1 + 1e-6))
    ours = {tuple(sorted(t)) for t in tris}
    theirs = {tuple(sorted(t)) for t in Delaunay(pts).simplices.tolist()}
    assert ours == theirs


@settings(max_examples=40, deadline=None)
@given(convex_polygons())
def test_voronoi_creases_are_bisectors_and_spokes(pts):
    fold = voronoi_fold(pts, 1e-12)
    reached = set()
    for c, p in fold.mountains:  # spokes: from a Voronoi vertex to a corner at its radius
        n = int(np.argmin(np.linalg.norm(pts - p, axis=1)))
        reached.add(n)
        m = int(np.argmin(np.linalg.norm(fold.centres - c, axis=1)))
        assert math.isclose(np.linalg.norm(p - c), fold.radii[m], rel_tol=1e-9)
    assert reached == set(range(len(pts)))
    for c, r in zip(fold.centres, fold.radii):
        d = np.linalg.norm(pts - c, axis=1)
        assert d.min() >= r * (1 - 1e-9)  # a Voronoi vertex is nearest to its own corners
    k = len(pts)
    mids = {n: 0.5 * (pts[n] + pts[(n + 1) % k]) for n in range(k)}
    for a, b in fold.valleys:
        side = [n for n, m in mids.items() if np.linalg.norm(b - m) < 1e-12]
        for t in (0.0, 0.5, 1.0):
            x = a + t * (b - a)
            if side:  # to a side's midpoint: on that side's perpendicular bisector (the ETM axis)
                n = side[0]
                d0, d1 = np.linalg.norm(x - pts[n]), np.linalg.norm(x - pts[(n + 1) % k])
                assert abs(d0 - d1) <= 1e-9 * d0
            else:  # between two circumcentres: a Voronoi edge, equidistant from its two nearest corners
                d = np.sort(np.linalg.norm(pts - x, axis=1))
                assert d[1] - d[0] <= 1e-9 * d[1]
    # one valley per Delaunay edge whose two triangles have different centres, plus one per side
    assert len(fold.valleys) <= (len(pts) - 3) + len(pts)


def test_square_merges_cocircular_centres():
    fold = voronoi_fold(regular(4, math.sqrt(0.5), math.pi / 4), 1e-12)
    assert len(fold.triangles) == 2 and len(fold.centres) == 1
    np.testing.assert_allclose(fold.centres[0], [0, 0], atol=1e-15)
    assert len(fold.mountains) == 4  # the X to the corners
    assert len(fold.valleys) == 4  # from the centre to each side's midpoint
    for a, b in fold.valleys:
        assert math.isclose(np.linalg.norm(b - a), 0.5, rel_tol=1e-12)


def test_regular_hexagon_one_centre():
    fold = voronoi_fold(regular(6), 1e-12)
    assert len(fold.centres) == 1 and len(fold.mountains) == 6 and len(fold.valleys) == 6


def test_obtuse_triangle_centre_outside_across_long_side():
    """phi > 90 deg opposite side 0-1: the circumcentre lies beyond it (in the adjacent ETM). The
    Voronoi edge of corners 0, 1 starts there and runs outward along the ETM's axis; the stretch
    from the side's midpoint to the centre is inside corner 2's cell, so no valley there."""
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 0.5]])
    fold = voronoi_fold(pts, 1e-12)
    c = fold.centres[0]
    assert c[1] < 0  # beyond side 0-1, outside the molecule
    mids = [tuple(np.round(b, 12)) for _, b in fold.valleys]
    assert (2.0, 0.0) not in mids and len(fold.valleys) == 2  # valleys to the two short sides only
    assert len(fold.beyond) == 1
    mid, centre = fold.beyond[0]
    np.testing.assert_allclose(mid, [2.0, 0.0])
    np.testing.assert_allclose(centre, c)


def test_zero_width_side_and_segment_molecule():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])  # w = 0 between corners 1, 2
    fold = voronoi_fold(pts, 1e-12)
    assert len(fold.corners) == 3 and len(fold.triangles) == 1
    seg = voronoi_fold(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]), 1e-12)
    assert len(seg.mountains) == 1 and not seg.valleys
    point = voronoi_fold(np.array([[1.0, 1.0], [1.0, 1.0]]), 1e-12)
    assert not point.mountains and not point.valleys


def test_straight_corner_gives_no_degenerate_triangle():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])  # corner 1 straight
    tris = delaunay_polygon(pts)
    assert len(tris) == 3 and all(area(pts[list(t)]) > 1e-12 for t in tris)


def test_nearly_cocircular_and_nearly_right_angles_snap():
    """A square off by 1e-9 has two circumcentres 1e-9 apart: with a snap of 1e-7 they are one
    Voronoi vertex; a right triangle off by 1e-9 has its centre put on the hypotenuse's midpoint."""
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0 + 1e-9], [0.0, 1.0]])
    assert len(voronoi_fold(sq, 1e-12).centres) == 2
    fold = voronoi_fold(sq, 1e-12, snap=1e-7)
    assert len(fold.centres) == 1 and len(fold.mountains) == 4
    right = np.array([[0.0, 0.0], [2.0, 0.0], [1e-9, 1.0]])
    fold = voronoi_fold(right, 1e-12, snap=1e-7)
    mid = 0.5 * (right[1] + right[2])
    np.testing.assert_array_equal(fold.centres[0], mid)
    assert all(np.linalg.norm(b - a) > 0 for a, b in fold.valleys)


def test_a_snap_keeps_the_mountains_lengths():
    """A square off by 1e-4 of its size has circumcentres 7e-5 apart: within a snap of 1e-3, but
    merged, one vertex would be 1e-4 of the radius nearer some corners than others, and the
    folded form needs every mountain of a Voronoi vertex equally long (it folds to a point that
    far from the mesh vertex all the corners fold to). They stay two, with a valley between."""
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0 + 1e-4], [0.0, 1.0]])
    fold = voronoi_fold(sq, 1e-12, snap=1e-3)
    assert len(fold.centres) == 2 and len(fold.valleys) >= 1
    for centre in fold.centres:
        lengths = [np.linalg.norm(b - a) for a, b in fold.mountains if np.array_equal(a, centre)]
        assert len(lengths) == 3 and np.ptp(lengths) < 1e-12 * max(lengths)


def test_dented_molecule_is_triangulated_inside():
    """A split digon's corner on the arc at an ETM's wide end dents the VTM (exterior angle < 0):
    the triangulation stays inside the polygon."""
    import shapely

    pts = np.array([[0.0, 0.0], [1.0, 0.05], [2.0, 0.0], [2.0, 1.5], [0.0, 1.5]])  # corner 1 dented
    tris = delaunay_polygon(pts)
    poly = shapely.Polygon(pts)
    assert len(tris) == 3
    assert math.isclose(sum(area(pts[list(t)]) for t in tris), poly.area, rel_tol=1e-12)
    for t in tris:
        assert area(pts[list(t)]) > 0
        assert poly.buffer(1e-12).contains(shapely.Polygon(pts[list(t)]))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.integers(3, 40), straight=st.integers(0, 6))
def test_the_array_test_of_long_chains_triangulates_as_the_scalar_one(seed, k, straight):
    """delaunay_polygon's array test of a chord's corners (_fitting, for chains longer than
    MANY_CORNERS) gives the same triangles as the corner-by-corner one, on convex polygons with
    straight corners (points on a side) and on dented ones."""
    import origamifab.origamizer.voronoi as vor

    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, k))
    radius = rng.uniform(0.6, 1.0, k) if seed % 2 else np.ones(k)  # odd seeds: dented
    pts = np.c_[radius * np.cos(angles), radius * np.sin(angles)] * 50.0
    for _ in range(straight):  # a corner on the side after a random corner
        n = int(rng.integers(len(pts)))
        pts = np.insert(pts, n + 1, 0.5 * (pts[n] + pts[(n + 1) % len(pts)]), axis=0)
    many = vor.MANY_CORNERS
    try:
        vor.MANY_CORNERS = 10**9
        scalar = vor.delaunay_polygon(pts)
        vor.MANY_CORNERS = 0
        assert vor.delaunay_polygon(pts) == scalar
    finally:
        vor.MANY_CORNERS = many

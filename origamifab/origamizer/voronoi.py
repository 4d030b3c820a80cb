"""Voronoi folding of a vertex-tucking molecule (paper Section 3.2), used by `crease`.

The corners of a vertex-tucking molecule (VTM) are the generating points: a convex polygon, or
one dented where edge splitting put a digon's corners on the arc at an ETM's wide end (Section
7.2). Their Delaunay triangulation (constrained to the polygon) gives the Voronoi vertices (the
circumcentres); the creases are
- valleys (+180) on the Voronoi edges: between the circumcentres of two Delaunay triangles that
  share a diagonal, and from the circumcentre of each triangle on a side of the molecule to the
  midpoint of that side (where it continues as the adjacent edge-tucking molecule's axis);
- mountains from each Voronoi vertex to the corners of its Delaunay triangle(s).
A circumcentre may lie outside the molecule, inside the adjacent edge-tucking molecule, when the
angle phi opposite a side exceeds 90 degrees (condition (9) bounds how far). The Voronoi edge of
that side's two corners then starts at the circumcentre and runs outward on the ETM's axis, and
the stretch of axis between the side's midpoint and the circumcentre lies in the apex corner's
cell: no valley there (`beyond` tells crease where the axis valley starts). Cocircular corners (a
square VTM) give coincident circumcentres, merged here into one Voronoi vertex. Sides of zero
width (w = 0, allowed on the sheet outline) give coincident corners, merged first; a molecule
that is left with two distinct corners is a segment and becomes one mountain crease.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .rowwise import row_dots

# a snap beyond the corner tolerance moves a Voronoi vertex by at most this times its radius: the
# cube's nearly right angles (off by up to 1.5e-6, the layout's precision) still snap, and its
# folded form still meets 1e-6 (measured); the genus-2 slab's ladders (1e-4) no longer do. The
# folded form splits the difference of the mountains' lengths, so half of this plus the solver's
# 1e-7 must stay below the 1e-6 of the isometry check (at 2e-6 a tuck stayed stretched by 1.000001e-6)
EXACT_REL = 1.6e-6


@dataclass
class VoronoiFold:
    """The crease segments of one vertex-tucking molecule."""

    corners: np.ndarray  # (k, 2) the distinct corners, counter-clockwise
    triangles: list[tuple[int, int, int]]  # Delaunay triangles, corner indices, counter-clockwise
    centres: np.ndarray  # (c, 2) Voronoi vertices (circumcentres, coincident ones merged)
    radii: np.ndarray  # (c,) distance from each Voronoi vertex to its corners
    valleys: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    mountains: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    # (side midpoint, Voronoi vertex beyond that side): where the adjacent ETM's axis must start
    beyond: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)


def distinct_corners(corners: np.ndarray, tol: float) -> np.ndarray:
    """The corners with cyclically consecutive coincident ones (zero-width sides) merged."""
    out: list[tuple[float, float]] = []
    for x, y in np.asarray(corners, dtype=np.float64).reshape(-1, 2).tolist():
        if not out or math.hypot(x - out[-1][0], y - out[-1][1]) > tol:
            out.append((x, y))
    while len(out) > 1 and math.hypot(out[0][0] - out[-1][0], out[0][1] - out[-1][1]) <= tol:
        out.pop()
    return np.array(out, dtype=np.float64).reshape(-1, 2)


def _widest(pts: np.ndarray, candidates: list[int], a: np.ndarray, b: np.ndarray) -> int:
    """The first of `candidates` (corners p) that sees a b under the largest angle, atan2(|u x v|,
    u . v) with u = a - p, v = b - p: for all at once (row_dots: the sums np.dot makes, bit for
    bit), a single candidate without it."""
    if len(candidates) == 1:
        return candidates[0]
    P = pts[candidates]
    U, V = a - P, b - P
    cross = np.abs(U[:, 0] * V[:, 1] - U[:, 1] * V[:, 0]).tolist()
    dot = row_dots(U, V).tolist()
    angles = [math.atan2(c, d) for c, d in zip(cross, dot)]
    return candidates[angles.index(max(angles))]


MANY_CORNERS = 8  # delaunay_polygon tests longer chains of corners in array operations (_fitting)


def _cross(o, a, b) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def _fitting(P: np.ndarray, qi: list[float], qj: list[float]) -> np.ndarray:
    """delaunay_polygon's test for every corner m of the chain P (the corners between the chord
    qi qj) at once: (qi, m, qj) is counter-clockwise and holds no other corner of P strictly
    inside. The same arithmetic as _cross, elementwise, so the same answers."""
    x, y = P[:, 0], P[:, 1]
    (ix, iy), (jx, jy) = qi, qj
    turn = (x - ix) * (jy - iy) - (y - iy) * (jx - ix)  # _cross(qi, m, qj)
    c1 = (x[:, None] - ix) * (y[None, :] - iy) - (y[:, None] - iy) * (x[None, :] - ix)  # _cross(qi, m, c)
    c2 = (jx - x[:, None]) * (y[None, :] - y[:, None]) - (jy - y[:, None]) * (x[None, :] - x[:, None])  # _cross(m, qj, c)
    c3 = (ix - jx) * (y - jy) - (iy - jy) * (x - jx)  # _cross(qj, qi, c)
    inside = (c1 > 0) & (c2 > 0) & (c3[None, :] > 0)
    np.fill_diagonal(inside, False)
    return (turn > 0) & ~inside.any(axis=1)


def delaunay_polygon(pts: np.ndarray) -> list[tuple[int, int, int]]:
    """Delaunay triangulation of the corners of a simple polygon (counter-clockwise), constrained
    to the polygon: convex VTMs, and the slightly non-convex ones that edge splitting makes (a
    split digon's corners on the arc at an ETM's wide end dent the VTM; Section 7.2).

    Each chord (i, j) takes as apex, among the corners between them that form with it a
    counter-clockwise triangle holding no other of those corners, the one that sees it under the
    largest angle (for a convex polygon: every corner between, and the result is the Delaunay
    triangulation; ties are cocircular corners, where either choice is Delaunay). Straight
    corners (exterior angle 0) are handled: a nearer corner on the same line sees the chord under
    a larger angle than a farther one.
    """
    k = len(pts)
    if k < 3:
        return []
    tris: list[tuple[int, int, int]] = []
    pl = pts.tolist()  # Python floats: the same arithmetic as _cross on arrays, faster
    stack = [(1, k)]  # chord from corner 1 to corner k = 0, over corners 2 .. k-1
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        pi, pj = pts[i % k], pts[j % k]
        chain = range(i + 1, j)
        qi, qj = pl[i % k], pl[j % k]

        def fits(m: int) -> bool:
            qm = pl[m]
            if _cross(qi, qm, qj) <= 0:
                return False
            return not any(_cross(qi, qm, pl[c]) > 0 and _cross(qm, qj, pl[c]) > 0 and _cross(qj, qi, pl[c]) > 0
                           for c in chain if c != m)

        if len(chain) == 1:
            candidates = [i + 1]  # fitting or not, the only one
        elif len(chain) > MANY_CORNERS:
            candidates = [i + 1 + int(n) for n in np.flatnonzero(_fitting(pts[i + 1:j], qi, qj))] or list(chain)
        else:
            candidates = [m for m in chain if fits(m)] or list(chain)
        m = _widest(pts, candidates, pi, pj)
        tris.append((i % k, m, j % k))
        stack.append((i, m))
        stack.append((m, j))
    return tris


def circumcentre(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Circumcentre of triangle abc (computed relative to a, for accuracy)."""
    u, v = b - a, c - a
    d = 2.0 * (u[0] * v[1] - u[1] * v[0])
    uu, vv = float(u @ u), float(v @ v)
    return a + np.array([v[1] * uu - u[1] * vv, u[0] * vv - v[0] * uu]) / d


def voronoi_fold(corners: np.ndarray, tol: float, snap: float | None = None) -> VoronoiFold:
    """The Voronoi-folding creases of a convex VTM given by its corners (counter-clockwise).

    `tol` is the distance below which two corners are one (a zero-width side). `snap` (default
    tol) is the distance below which two circumcentres are one Voronoi vertex (cocircular
    corners, also nearly so) and a circumcentre is put on a side's midpoint (a right angle, or
    nearly): creases shorter than that are no use on paper and only make slivers. A snap beyond
    `tol` moves a vertex by at most EXACT_REL of its radius, though: its mountains must keep
    their lengths for the exact folded form (the Voronoi vertex folds to a point at that distance
    from the molecule's corners, which all fold to its mesh vertex). Nearly cocircular corners
    further off (the refined genus-2 slab's ladder-shaped molecules, 1e-4 of the radius) keep
    their two vertices and the short valley between.
    """
    snap = tol if snap is None else snap
    pts = distinct_corners(np.asarray(corners, dtype=np.float64).reshape(-1, 2), tol)
    k = len(pts)
    if k < 3:
        fold = VoronoiFold(pts, [], np.zeros((0, 2)), np.zeros(0))
        if k == 2:
            fold.mountains.append((pts[0], pts[1]))
        return fold
    tris = delaunay_polygon(pts)
    raw = np.array([circumcentre(pts[a], pts[b], pts[c]) for a, b, c in tris])
    rl = raw.tolist()
    radius = np.hypot(*(pts[[t[0] for t in tris]] - raw).T)
    # merge coincident circumcentres (cocircular corners)
    cluster = list(range(len(tris)))
    for t in range(len(tris)):
        for u in range(t):
            if math.hypot(rl[t][0] - rl[u][0], rl[t][1] - rl[u][1]) <= max(tol, min(snap, EXACT_REL * radius[t])):
                cluster[t] = cluster[u]
                break
    ids = sorted(set(cluster))
    index = {c: n for n, c in enumerate(ids)}
    centre_of = [index[cluster[t]] for t in range(len(tris))]
    centres = raw[ids].copy()
    radii = radius[ids]
    mids = 0.5 * (pts + np.roll(pts, -1, axis=0))
    gaps = np.hypot(mids[None, :, 0] - centres[:, None, 0], mids[None, :, 1] - centres[:, None, 1])
    for n in np.nonzero(gaps.min(axis=1) <= np.maximum(tol, np.minimum(snap, EXACT_REL * radii)))[0]:
        centres[n] = mids[int(np.argmin(gaps[n]))]
    fold = VoronoiFold(pts, tris, centres, radii)
    # Delaunay edges -> the triangles on each side
    sides: dict[tuple[int, int], list[int]] = {}
    for t, tri in enumerate(tris):
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            sides.setdefault((min(a, b), max(a, b)), []).append(t)
    mountain_seen: set[tuple[int, int]] = set()
    for t, tri in enumerate(tris):
        for corner in tri:
            key = (centre_of[t], corner)
            if key not in mountain_seen:
                mountain_seen.add(key)
                fold.mountains.append((centres[centre_of[t]], pts[corner]))
    for (a, b), ts in sides.items():
        if len(ts) == 2:
            c0, c1 = centre_of[ts[0]], centre_of[ts[1]]
            if c0 != c1:
                fold.valleys.append((centres[c0], centres[c1]))
        else:  # a side of the molecule
            p, q = (pts[a], pts[b]) if (b - a) % k == 1 else (pts[b], pts[a])  # counter-clockwise
            mid = 0.5 * (p + q)
            c = centres[centre_of[ts[0]]]
            if (c[0] - mid[0]) * (q[1] - p[1]) - (c[1] - mid[1]) * (q[0] - p[0]) > 0:
                # beyond the side (obtuse apex): the Voronoi edge of p, q starts at c and runs
                # outward along the ETM's axis; between the midpoint and c lies the apex's cell
                fold.beyond.append((mid, c))
            elif c[0] != mid[0] or c[1] != mid[1]:  # to the midpoint, where the ETM's axis continues it
                fold.valleys.append((c, mid))
    return fold

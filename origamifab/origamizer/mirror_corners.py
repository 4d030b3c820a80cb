"""Which corners of a crease pattern one flat fold makes one point: CreasePattern -> a class for
every vertex (union-find over the mirror images across every valley folded flat, +180 degrees).

Place in the pipeline: folded_form.fold_exact solves for one point per class (a flat fold is a
bifurcation point of the distance equations: with the two corners apart, Gauss-Newton crawls
there), and crimp.add_crimps finds the vertices that fold onto a mesh vertex by it. Only true
mirrors merge: a corner's reflection within MIRROR_REL of the faces' shortest side (a nearly
cocircular vertex molecule can leave faces beside a valley that are mirror images only to 4e-6
of that side; merged, they would stay stretched by as much).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..pattern.crease_pattern import CreasePattern, FaceCorners, SideFaces, face_corners
from ..pattern.verify_folded import REL_TOL

MERGE_REL = 1e-7  # mirror corners closer than this times the pattern size are the same corner
# ... and than this times the shortest side of their faces: merging corners further apart would
# stretch those faces by more than the isometry tolerance (the 1280-face icosphere's nearly cocircular
# vertex molecule puts a Voronoi vertex 4e-6 of such a side off an edge molecule's axis)
MIRROR_REL = REL_TOL


@njit(cache=True, nogil=True)
def _find(parent: np.ndarray, a: int) -> int:
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@njit(cache=True, nogil=True)
def _merge(parent: np.ndarray, fixed: np.ndarray, a_corner: np.ndarray, b_corner: np.ndarray) -> None:
    """Union-find: each a_corner[k] joins b_corner[k]'s class, a fixed vertex staying the root.
    (Compiled: the bunny's 73k merges took 0.2 s in Python.)"""
    for k in range(len(a_corner)):
        a, b = _find(parent, a_corner[k]), _find(parent, b_corner[k])
        if a != b:
            if fixed[b]:
                a, b = b, a
            parent[b] = a


def flat_classes(cp: CreasePattern, fixed: np.ndarray, corners: FaceCorners | None = None) -> np.ndarray:
    """Class of every vertex: vertices that a flat valley makes coincide share a class; the root
    of a class holding a fixed vertex is a fixed vertex. corners: face_corners(cp.faces), where
    the caller has them."""
    V, n = cp.vertices, len(cp.vertices)
    size = float(np.ptp(V, axis=0).max())
    tol = MERGE_REL * size
    parent = np.arange(n)
    fc = face_corners(cp.faces) if corners is None else corners
    here, there, face_of = fc.vertex, fc.following, fc.face
    left_of = SideFaces.of(fc, n).left_of

    angle = np.asarray(cp.fold_angle, dtype=np.float64)
    flat = np.flatnonzero((np.array(cp.assignment, dtype=object) == "V") & (np.abs(angle - 180.0) < 1e-9))
    u, v = (np.asarray(cp.edges, dtype=np.int64)[flat].T if len(flat) else (np.zeros(0, np.int64),) * 2)
    f1, f2 = left_of(u, v), left_of(v, u)  # the faces left of u -> v and of v -> u
    both = (f1 >= 0) & (f2 >= 0)
    f1, f2, u, v = f1[both], f2[both], u[both], v[both]
    if not len(f1):
        return parent
    corners = np.full((len(cp.faces), int(fc.size.max())), -1, dtype=np.int64)  # each face's corners, padded with -1
    corners[face_of, fc.position] = here
    A, B = corners[f1], corners[f2]  # (valleys, width)
    p = V[u]
    t = (V[v] - p) / np.linalg.norm(V[v] - p, axis=1)[:, None]
    off = V[A] - p[:, None]
    mirrored = p[:, None] + 2 * np.einsum("ekj,ej->ek", off, t)[..., None] * t[:, None] - off  # A's corners reflected
    # the distance from each reflected corner to the nearest corner of the other face, and which
    # that is: the valleys whose faces have at most w corners at once (most are triangles)
    width = np.maximum(fc.size[f1], fc.size[f2])
    nearest, gap = np.zeros(A.shape, dtype=np.int64), np.full(A.shape, np.inf)
    for w in np.unique(width).tolist():
        g = np.flatnonzero(width == w)
        dist = np.linalg.norm(mirrored[g, :w, None] - V[B[g, :w]][:, None], axis=3)
        dist[~np.broadcast_to((B[g, :w] >= 0)[:, None], dist.shape)] = np.inf
        nearest[g, :w] = np.argmin(dist, axis=2)
        gap[g, :w] = np.take_along_axis(dist, nearest[g, :w, None], axis=2)[..., 0]
    # each corner's mirror corner is the nearest, and near by the faces' sides too: a crimp can
    # put corners of one face closer than tol (the 1280-face icosphere's, 6e-6 mm apart, were all
    # merged into one; those lie within 1 of the shortest side), and a corner whose mirror image
    # is further than MIRROR_REL of it from the corner keeps its own position (its faces are not
    # quite mirror images, so no folded form lays one exactly on the other)
    shortest = np.full(len(cp.faces), np.inf)
    has = fc.size > 0
    shortest[has] = np.minimum.reduceat(np.linalg.norm(V[here] - V[there], axis=1), fc.first[has])
    near = np.minimum(tol, MIRROR_REL * np.minimum(shortest[f1], shortest[f2]))
    e, i = np.nonzero((gap < near[:, None]) & (A >= 0))
    a_corner, b_corner = A[e, i], B[e, nearest[e, i]]
    # an end of the valley is its own mirror image (a short valley's two ends are not one)
    keep = ~(((a_corner == u[e]) | (a_corner == v[e])) & (a_corner != b_corner))
    _merge(parent, np.asarray(fixed, dtype=np.bool_), a_corner[keep], b_corner[keep])
    while (parent[parent] != parent).any():  # every vertex to its root
        parent = parent[parent]
    return parent

"""The compiled per-face loop of crimp.add_crimps (numba): which faces are flaps, where their crimp
creases meet their valleys, and the pieces each face is split into.

Place in the pipeline: crimp.add_crimps hands it the pattern's faces as flat arrays and turns what
it returns into the new pattern (the valleys' chains of points, the edges); nothing else calls it.
The arithmetic is that of the Python loop it replaced, operation for operation (the bunny's 12.8k
faces: 0.3 s there), so the points come out with the same bits: the valleys' lengths are given
(math.dist's, made by the caller), the other distances are libm's hypot.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

@njit(cache=True)
def _valley(keys: np.ndarray, a: int, b: int, n: int) -> int:
    """The index of the flat valley a b in `keys` (sorted min * n + max), -1 where it is none."""
    key = min(a, b) * n + max(a, b)
    k = np.searchsorted(keys, key)
    return k if k < len(keys) and keys[k] == key else -1


@njit(cache=True)
def _at_angle(V: np.ndarray, a: int, x: int, y: int, t: float) -> float:
    """The fraction along x -> y where the ray from a turned by t x angle(x a y) meets xy."""
    ax, ay, xx, xy, yx, yy = V[a, 0], V[a, 1], V[x, 0], V[x, 1], V[y, 0], V[y, 1]
    ux, uy, vx, vy = xx - ax, xy - ay, yx - ax, yy - ay
    cross = ux * vy - uy * vx
    phi = math.copysign(t * math.atan2(abs(cross), ux * vx + uy * vy), cross if cross else -1.0)
    rx, ry = ux * math.cos(phi) - uy * math.sin(phi), ux * math.sin(phi) + uy * math.cos(phi)
    return ((ax - xx) * ry - (ay - xy) * rx) / ((yx - xx) * ry - (yy - xy) * rx)


@njit(cache=True)
def crimp_faces(vertex, size, first, kind, on_mesh, keys, ends, length, V0, F0, fractions, sheet, end_gap,
                same_rel, min_wedge):
    """The crimped faces of a pattern (see crimp.add_crimps): faces as (vertex, size, first), kind
    1 for a vertex tuck, 2 for an edge tuck, 0 otherwise; on_mesh by vertex; the flat valleys
    as sorted keys (min * n + max over the vertex count n), their ends (a < b) and lengths; the
    sheet's points V0 (n, 2) and folded points F0 ((n, 3), or (0, 3): none); the sheet's size.
    Returns (ring corners, ring sizes, how many rings each face became, points (k, 2) and folded
    points (k, 3) made, numbered n.., the valleys in the order a point was first asked of them,
    their points as (u from a, point) rows in the order made (slot by valley: count, u, point),
    the chords (a, point))."""
    n, faces = len(V0), len(size)
    width = len(fractions)
    room_points = faces * (1 + 2 * width) + 1
    V = np.empty((n + room_points, 2))
    V[:n] = V0
    folded = len(F0) > 0
    F = np.empty((n + room_points if folded else 0, 3))
    if folded:
        F[:n] = F0
    made = n
    count = np.full(len(keys), -1, dtype=np.int64)  # -1: no point asked of the valley yet
    slots = 2 * (1 + 2 * width)  # the points one valley can get: its two faces', a fin's each
    slot_u = np.empty((len(keys), slots))
    slot_p = np.empty((len(keys), slots), dtype=np.int64)
    rooms = np.empty(len(keys))
    asked = np.empty(len(keys), dtype=np.int64)
    n_asked = 0
    rings = np.empty(int(size.sum()) + faces * 4 * (2 * width + 2), dtype=np.int64)
    ring_size = np.empty(faces * (2 * width + 2), dtype=np.int64)
    parts = np.ones(faces, dtype=np.int64)
    chords = np.empty((faces * 2 * width, 2), dtype=np.int64)
    n_rings = n_corners = n_chords = 0
    ring = np.empty(int(size.max()) if faces else 1, dtype=np.int64)
    chain = np.empty(width + 2, dtype=np.int64)
    near_a = np.empty(width, dtype=np.int64)
    near_b = np.empty(width, dtype=np.int64)

    for f in range(faces):
        m_size, start = size[f], first[f]
        for q in range(m_size):
            ring[q] = vertex[start + q]
        split = False
        if kind[f] != 0:
            hinged, at = 0, 0
            for q in range(m_size):
                if on_mesh[ring[q]]:
                    if hinged == 0:
                        at = q
                    hinged += 1
            if hinged == 1:
                # a flap (A, ..., X, Y, ...) with the flat valley XY across from its corner A
                rot = ring[:m_size].copy()
                for q in range(m_size):
                    rot[q] = ring[(at + q) % m_size]
                best, best_len = -1, -1.0
                for m in range(1, m_size - 1):
                    e = _valley(keys, rot[m], rot[m + 1], n)
                    if e >= 0 and length[e] > best_len:
                        best, best_len = m, length[e]
                if best >= 0:
                    a, x, y = rot[0], rot[best], rot[best + 1]
                    least = min_wedge * max(math.hypot(V[a, 0] - V[x, 0], V[a, 1] - V[x, 1]),
                                            math.hypot(V[a, 0] - V[y, 0], V[a, 1] - V[y, 1]))
                    c_len = 0
                    chain[c_len] = x
                    c_len += 1
                    for w in range(width):
                        t = _at_angle(V, a, x, y, fractions[w])
                        p, made, n_asked = _point_on(x, y, t, least, V, F, folded, made, keys, ends, length,
                                                     count, slot_u, slot_p, rooms, asked, n_asked, n, sheet,
                                                     end_gap, same_rel)
                        if p >= 0:
                            c_len = _append_new(chain, c_len, p)
                    c_len = _append_new(chain, c_len, y)
                    if c_len > 2:
                        split = True
                        parts[f] = c_len - 1
                        # [a, *rot[1:m], chain[0], chain[1]]
                        n_corners, n_rings = _ring_start(rings, ring_size, n_corners, n_rings, a)
                        for q in range(1, best):
                            n_corners = _put(rings, ring_size, n_corners, n_rings, rot[q])
                        n_corners = _put(rings, ring_size, n_corners, n_rings, chain[0])
                        n_corners = _put(rings, ring_size, n_corners, n_rings, chain[1])
                        for q in range(1, c_len - 2):  # [a, chain[q], chain[q + 1]]
                            n_corners, n_rings = _ring_start(rings, ring_size, n_corners, n_rings, a)
                            n_corners = _put(rings, ring_size, n_corners, n_rings, chain[q])
                            n_corners = _put(rings, ring_size, n_corners, n_rings, chain[q + 1])
                        # [a, chain[-2], chain[-1], *rot[m + 2:]]
                        n_corners, n_rings = _ring_start(rings, ring_size, n_corners, n_rings, a)
                        n_corners = _put(rings, ring_size, n_corners, n_rings, chain[c_len - 2])
                        n_corners = _put(rings, ring_size, n_corners, n_rings, chain[c_len - 1])
                        for q in range(best + 2, m_size):
                            n_corners = _put(rings, ring_size, n_corners, n_rings, rot[q])
                        for q in range(1, c_len - 1):
                            chords[n_chords, 0], chords[n_chords, 1] = a, chain[q]
                            n_chords += 1
            elif m_size == 4 and kind[f] == 2 and hinged == 2:
                k = -1
                for q in range(4):
                    if on_mesh[ring[q]] and on_mesh[ring[(q + 1) % 4]] and k < 0:
                        k = q
                if k >= 0:
                    a, b, c, d = ring[k], ring[(k + 1) % 4], ring[(k + 2) % 4], ring[(k + 3) % 4]  # hinge a b, valley c d
                    if _valley(keys, c, d, n) >= 0:
                        mid, made, n_asked = _point_on(c, d, 0.5, 0.0, V, F, folded, made, keys, ends, length, count,
                                                       slot_u, slot_p, rooms, asked, n_asked, n, sheet, end_gap,
                                                       same_rel)
                        nb = na = 0
                        for w in range(width):
                            t = min(_at_angle(V, b, c, mid, fractions[w]), 1 - 2 * end_gap) / 2
                            p, made, n_asked = _point_on(c, d, t, 0.0, V, F, folded, made, keys, ends, length, count,
                                                         slot_u, slot_p, rooms, asked, n_asked, n, sheet, end_gap,
                                                         same_rel)
                            nb = _append_new(near_b, nb, p)
                        for w in range(width):
                            t = 1.0 - min(_at_angle(V, a, d, mid, fractions[w]), 1 - 2 * end_gap) / 2
                            p, made, n_asked = _point_on(c, d, t, 0.0, V, F, folded, made, keys, ends, length, count,
                                                         slot_u, slot_p, rooms, asked, n_asked, n, sheet, end_gap,
                                                         same_rel)
                            na = _append_new(near_a, na, p)
                        near_a[:na] = near_a[:na][::-1].copy()  # in the order c -> d like near_b
                        split = True
                        parts[f] = 1 + (nb - 1) + 1 + (na - 1) + 1
                        n_corners, n_rings = _ring_start(rings, ring_size, n_corners, n_rings, b)
                        n_corners = _put(rings, ring_size, n_corners, n_rings, c)
                        n_corners = _put(rings, ring_size, n_corners, n_rings, near_b[0])
                        for q in range(nb - 1):
                            n_corners, n_rings = _ring_start(rings, ring_size, n_corners, n_rings, b)
                            n_corners = _put(rings, ring_size, n_corners, n_rings, near_b[q])
                            n_corners = _put(rings, ring_size, n_corners, n_rings, near_b[q + 1])
                        n_corners, n_rings = _ring_start(rings, ring_size, n_corners, n_rings, a)
                        for p in (b, near_b[nb - 1], mid, near_a[0]):
                            n_corners = _put(rings, ring_size, n_corners, n_rings, p)
                        for q in range(na - 1):
                            n_corners, n_rings = _ring_start(rings, ring_size, n_corners, n_rings, a)
                            n_corners = _put(rings, ring_size, n_corners, n_rings, near_a[q])
                            n_corners = _put(rings, ring_size, n_corners, n_rings, near_a[q + 1])
                        n_corners, n_rings = _ring_start(rings, ring_size, n_corners, n_rings, a)
                        n_corners = _put(rings, ring_size, n_corners, n_rings, near_a[na - 1])
                        n_corners = _put(rings, ring_size, n_corners, n_rings, d)
                        for q in range(nb):
                            chords[n_chords, 0], chords[n_chords, 1] = b, near_b[q]
                            n_chords += 1
                        for q in range(na):
                            chords[n_chords, 0], chords[n_chords, 1] = a, near_a[q]
                            n_chords += 1
        if not split:  # the face as it was
            ring_size[n_rings] = 0
            n_rings += 1
            for q in range(m_size):
                n_corners = _put(rings, ring_size, n_corners, n_rings, ring[q])
    return (rings[:n_corners], ring_size[:n_rings], parts, V[n:made], F[n:made] if folded else F[:0],
            asked[:n_asked], count, slot_u, slot_p, chords[:n_chords])


@njit(cache=True)
def _append_new(out: np.ndarray, k: int, p: int) -> int:
    """Append p to out[:k] unless it is there already; the new length."""
    for q in range(k):
        if out[q] == p:
            return k
    out[k] = p
    return k + 1


@njit(cache=True)
def _ring_start(rings, ring_size, n_corners, n_rings, p):
    """Start a ring with p; (corners, rings) after."""
    rings[n_corners] = p
    ring_size[n_rings] = 1
    return n_corners + 1, n_rings + 1


@njit(cache=True)
def _put(rings, ring_size, n_corners, n_rings, p):
    """Add p to the last ring; the corners after."""
    rings[n_corners] = p
    ring_size[n_rings - 1] += 1
    return n_corners + 1


@njit(cache=True)
def _point_on(x, y, t, least, V, F, folded, made, keys, ends, length, count, slot_u, slot_p, rooms, asked,
              n_asked, n, sheet, end_gap, same_rel):
    """The point at fraction t from x to y on the valley xy (made once, shared), kept end_gap
    away from the ends; where `least` (a length) is given, -1 if nearer an end than that, and a
    point of the valley nearer than that instead of a new one. Returns (point, points made so
    far, valleys asked so far)."""
    t = min(max(t, end_gap), 1.0 - end_gap)
    if x < y:
        a, b, u = x, y, t
    else:
        a, b, u = y, x, 1.0 - t
    e = _valley(keys, a, b, n)
    if count[e] < 0:
        count[e] = 0
        rooms[e] = same_rel * sheet / max(length[e], 1e-300)
        asked[n_asked] = e
        n_asked += 1
    room = rooms[e]
    if least > 0.0:
        if min(u, 1.0 - u) * length[e] < least:
            return -1, made, n_asked
        room = max(room, least / length[e])
    for k in range(count[e]):
        if abs(slot_u[e, k] - u) < room:
            return slot_p[e, k], made, n_asked
    for k in range(count[e]):  # (room 0: a sheet of no size)
        if slot_u[e, k] == u:
            return slot_p[e, k], made, n_asked
    V[made, 0] = (1 - u) * V[a, 0] + u * V[b, 0]
    V[made, 1] = (1 - u) * V[a, 1] + u * V[b, 1]
    if folded:
        for s in range(3):
            F[made, s] = (1 - u) * F[a, s] + u * F[b, s]
    slot_u[e, count[e]], slot_p[e, count[e]] = u, made
    count[e] += 1
    return made, made + 1, n_asked

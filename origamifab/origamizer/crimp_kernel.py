"""The compiled per-face loop of crimp.add_crimps (numba): which faces are flaps, where their crimp
creases meet their valleys, and the pieces each face is split into.

Place in the pipeline: crimp.add_crimps hands it the pattern's faces as flat arrays and turns what
it returns into the new pattern (the valleys' chains of points, the edges); nothing else calls it.
The arithmetic is that of the Python loop it replaced, operation for operation (the bunny's 12.8k
faces: 0.3 s there), so the points come out with the same bits: the valleys' lengths are given
(math.dist's, made by the caller), the other distances are libm's hypot.

The state the loop builds travels in three tuples: the points (V, F: the sheet's and the folded
points, with room for the new ones), the valleys (their keys, ends and lengths, and for each the
points made on it: count, u, point, and its SAME_REL room; `asked`, the order they were first
asked for a point), and the output (rings: their corners and sizes, chords), with its counters in
`state` (MADE, ASKED, CORNERS, RINGS, CHORDS).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

MADE, ASKED, CORNERS, RINGS, CHORDS = range(5)  # the counters in `state`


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
def _point_on(x, y, t, least, points, valleys, state, params):
    """The point at fraction t from x to y on the valley xy (made once, shared), kept END_GAP
    away from the ends; where `least` (a length) is positive, -1 if nearer an end than that,
    and a point of the valley nearer than that instead of a new one."""
    V, F = points
    keys, ends, length, count, slot_u, slot_p, rooms, asked = valleys
    n, sheet, end_gap, same_rel, _ = params
    t = min(max(t, end_gap), 1.0 - end_gap)
    if x < y:
        a, b, u = x, y, t
    else:
        a, b, u = y, x, 1.0 - t
    e = _valley(keys, a, b, n)
    if count[e] < 0:
        count[e] = 0
        rooms[e] = same_rel * sheet / max(length[e], 1e-300)
        asked[state[ASKED]] = e
        state[ASKED] += 1
    room = rooms[e]
    if least > 0.0:
        if min(u, 1.0 - u) * length[e] < least:
            return -1
        room = max(room, least / length[e])
    for k in range(count[e]):  # the mirror face's point, or one within the room
        if abs(slot_u[e, k] - u) < room:
            return slot_p[e, k]
    for k in range(count[e]):  # (room 0: a sheet of no size)
        if slot_u[e, k] == u:
            return slot_p[e, k]
    if count[e] == slot_u.shape[1]:  # (a planar pattern's valley has two faces: never)
        raise ValueError("a valley of the crease pattern borders more than two faces")
    p = state[MADE]
    V[p, 0] = (1 - u) * V[a, 0] + u * V[b, 0]
    V[p, 1] = (1 - u) * V[a, 1] + u * V[b, 1]
    if len(F):
        for s in range(3):
            F[p, s] = (1 - u) * F[a, s] + u * F[b, s]
    slot_u[e, count[e]], slot_p[e, count[e]] = u, p
    count[e] += 1
    state[MADE] += 1
    return p


@njit(cache=True)
def _appended(out: np.ndarray, k: int, p: int) -> int:
    """Append p to out[:k] unless it is there already; the new length."""
    for q in range(k):
        if out[q] == p:
            return k
    out[k] = p
    return k + 1


@njit(cache=True)
def _ring(output, state, corners) -> None:
    """Add a ring of `corners` to the output."""
    rings, ring_size, _ = output
    ring_size[state[RINGS]] = len(corners)
    state[RINGS] += 1
    for p in corners:
        rings[state[CORNERS]] = p
        state[CORNERS] += 1


@njit(cache=True)
def _chord(output, state, a: int, p: int) -> None:
    _, _, chords = output
    chords[state[CHORDS], 0], chords[state[CHORDS], 1] = a, p
    state[CHORDS] += 1


@njit(cache=True)
def _flap(rot, fractions, points, valleys, output, state, params) -> int:
    """A flap (A, ..., X, Y, ...) (rot: its corners, A first) with the flat valley XY across from
    its corner A (the longest, if several), split by crimp creases from A: its rings added, and
    their count returned; 0 where it has no such valley or gets no crease."""
    keys, _, length, _, _, _, _, _ = valleys
    n, _, _, _, min_wedge = params
    V, _ = points
    best, best_len = -1, -1.0
    for m in range(1, len(rot) - 1):
        e = _valley(keys, rot[m], rot[m + 1], n)
        if e >= 0 and length[e] > best_len:
            best, best_len = m, length[e]
    if best < 0:
        return 0
    a, x, y = rot[0], rot[best], rot[best + 1]
    least = min_wedge * max(math.hypot(V[a, 0] - V[x, 0], V[a, 1] - V[x, 1]),
                            math.hypot(V[a, 0] - V[y, 0], V[a, 1] - V[y, 1]))
    chain = np.empty(len(fractions) + 2, dtype=np.int64)
    chain[0] = x
    k = 1
    for t in fractions:
        p = _point_on(x, y, _at_angle(V, a, x, y, t), least, points, valleys, state, params)
        if p >= 0:
            k = _appended(chain, k, p)
    k = _appended(chain, k, y)
    if k <= 2:
        return 0
    _ring(output, state, np.concatenate((np.array([a]), rot[1:best], chain[:2])))
    for q in range(1, k - 2):
        _ring(output, state, np.array([a, chain[q], chain[q + 1]]))
    _ring(output, state, np.concatenate((np.array([a]), chain[k - 2:k], rot[best + 2:])))
    for q in range(1, k - 1):
        _chord(output, state, a, chain[q])
    return k - 1


@njit(cache=True)
def _fin(a, b, c, d, fractions, points, valleys, output, state, params) -> int:
    """A fin (hinge a b on a mesh edge, flat valley c d; c is b's end of the valley, d is a's)
    split by crimp creases from a to points on the half of cd nearer a and from b to points on
    the other half: its rings added, and their count returned."""
    V, _ = points
    _, _, end_gap, _, _ = params
    mid = _point_on(c, d, 0.5, 0.0, points, valleys, state, params)
    near_b = np.empty(len(fractions), dtype=np.int64)
    near_a = np.empty(len(fractions), dtype=np.int64)
    nb = na = 0
    for t in fractions:
        u = min(_at_angle(V, b, c, mid, t), 1 - 2 * end_gap) / 2
        nb = _appended(near_b, nb, _point_on(c, d, u, 0.0, points, valleys, state, params))
    for t in fractions:
        u = 1.0 - min(_at_angle(V, a, d, mid, t), 1 - 2 * end_gap) / 2
        na = _appended(near_a, na, _point_on(c, d, u, 0.0, points, valleys, state, params))
    toward_d = near_a[:na][::-1]  # in the order c -> d like near_b
    _ring(output, state, np.array([b, c, near_b[0]]))
    for q in range(nb - 1):
        _ring(output, state, np.array([b, near_b[q], near_b[q + 1]]))
    _ring(output, state, np.array([a, b, near_b[nb - 1], mid, toward_d[0]]))
    for q in range(na - 1):
        _ring(output, state, np.array([a, toward_d[q], toward_d[q + 1]]))
    _ring(output, state, np.array([a, toward_d[na - 1], d]))
    for q in range(nb):
        _chord(output, state, b, near_b[q])
    for q in range(na):
        _chord(output, state, a, toward_d[q])
    return nb + na + 1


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
    n, faces, width = len(V0), len(size), len(fractions)
    room = faces * (1 + 2 * width) + 1  # the points a face can make: a fin's
    V = np.empty((n + room, 2))
    F = np.empty((n + room if len(F0) else 0, 3))
    for q in range(n):  # copied by element: a slice assignment's shape check compiles for seconds
        V[q, 0], V[q, 1] = V0[q, 0], V0[q, 1]
    for q in range(len(F0)):
        F[q, 0], F[q, 1], F[q, 2] = F0[q, 0], F0[q, 1], F0[q, 2]
    slots = 2 * (1 + 2 * width)  # the points one valley can get: its two faces', a fin's each
    count = np.full(len(keys), -1, dtype=np.int64)  # -1: no point asked of the valley yet
    slot_u, slot_p = np.empty((len(keys), slots)), np.empty((len(keys), slots), dtype=np.int64)
    asked = np.empty(len(keys), dtype=np.int64)
    points = (V, F)
    valleys = (keys, ends, length, count, slot_u, slot_p, np.empty(len(keys)), asked)
    output = (np.empty(int(size.sum()) + faces * 4 * (2 * width + 2), dtype=np.int64),
              np.empty(faces * (2 * width + 2), dtype=np.int64), np.empty((faces * 2 * width, 2), dtype=np.int64))
    params = (n, sheet, end_gap, same_rel, min_wedge)
    state = np.zeros(5, dtype=np.int64)
    state[MADE] = n
    parts = np.zeros(faces, dtype=np.int64)
    for f in range(faces):
        ring = vertex[first[f]: first[f] + size[f]]
        if kind[f] != 0:
            hinged = np.flatnonzero(on_mesh[ring])
            if len(hinged) == 1:  # a flap hinged at its one corner on a mesh vertex, A
                parts[f] = _flap(np.roll(ring, -hinged[0]), fractions, points, valleys, output, state, params)
            elif len(ring) == 4 and kind[f] == 2 and len(hinged) == 2:
                for k in hinged:  # the hinge: the first side with both ends on mesh vertices
                    if on_mesh[ring[(k + 1) % 4]]:
                        a, b, c, d = ring[k], ring[(k + 1) % 4], ring[(k + 2) % 4], ring[(k + 3) % 4]
                        if _valley(keys, c, d, n) >= 0:
                            parts[f] = _fin(a, b, c, d, fractions, points, valleys, output, state, params)
                        break
        if parts[f] == 0:  # the face as it was
            _ring(output, state, ring)
            parts[f] = 1
    rings, ring_size, chords = output
    made = state[MADE]
    return (rings[:state[CORNERS]], ring_size[:state[RINGS]], parts, V[n:made], F[n:made] if len(F0) else F[:0],
            asked[:state[ASKED]], count, slot_u, slot_p, chords[:state[CHORDS]])

"""The compiled part of a sink's split (numba): which of a tuck's faces a plane crosses, the new
points on the sides it crosses, and the two rings each crossed face is split into.

Place in the pipeline: sink._Sink._split hands it the corners of the faces a plane may cross and
every point's depth, and applies what it returns to the pattern (points, edges, faces); nothing
else calls it. (The bunny's sinks split 36k faces in 236 planes: in array operations and a loop
over the faces, 1.6 ms a plane.)
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.typed import Dict


@njit(cache=True)
def cut_faces(corners: np.ndarray, sizes: np.ndarray, z: np.ndarray, h: float, eps: float):
    """The faces (corners, flat, face after face; sizes) cut by the plane at depth h (z: every
    point's depth; within eps of h is on it). Returns (ok, beyond: the faces wholly beyond the
    plane, crossed: the faces with corners on both sides, the crossed sides (first end, second
    end, as the first face to cross it has them) in the order they are first met, their
    fractions t from the first end, for each crossed face its side of the new points by number
    (0: the first new point), the rings before the plane (flat, sizes) and beyond it (flat,
    sizes), in the order of the crossed faces, with each new point as -1 - its number). ok is
    False where a crossed face does not have exactly two points on the plane and two changes of
    side around it, or where a part would be a side alone."""
    n_faces = len(sizes)
    first = np.zeros(n_faces + 1, dtype=np.int64)
    for f in range(n_faces):
        first[f + 1] = first[f] + sizes[f]
    side = np.empty(len(corners), dtype=np.int64)
    for k in range(len(corners)):
        zc = z[corners[k]]
        side[k] = 1 if zc > h + eps else (-1 if zc < h - eps else 0)
    beyond = np.zeros(n_faces, dtype=np.bool_)
    across = np.zeros(n_faces, dtype=np.bool_)
    for f in range(n_faces):
        hi, lo = -2, 2
        for k in range(first[f], first[f + 1]):
            hi, lo = max(hi, side[k]), min(lo, side[k])
        beyond[f] = hi > 0
        across[f] = hi > 0 and lo < 0
    crossed = np.flatnonzero(across)
    # a crossed side's key (a * n + b, a < b) -> the number of its new point
    number = Dict.empty(key_type=types.int64, value_type=types.int64)
    n = np.int64(len(z))
    room = 0
    for f in crossed:
        room += 2 * sizes[f]
    ends_a = np.empty(room, dtype=np.int64)
    ends_b = np.empty(room, dtype=np.int64)
    t = np.empty(room)
    ring = np.empty(2 * int(sizes.max()) + 2 if n_faces else 1, dtype=np.int64)
    ring_side = np.empty(len(ring), dtype=np.int64)
    inner = np.empty(room + 4 * len(crossed), dtype=np.int64)
    outer = np.empty(room + 4 * len(crossed), dtype=np.int64)
    inner_size = np.empty(len(crossed), dtype=np.int64)
    outer_size = np.empty(len(crossed), dtype=np.int64)
    n_new = n_inner = n_outer = 0
    for j in range(len(crossed)):
        f = crossed[j]
        s0, m = first[f], sizes[f]
        length = 0
        for q in range(m):
            a, sa = corners[s0 + q], side[s0 + q]
            ring[length], ring_side[length] = a, sa
            length += 1
            b, sb = corners[s0 + (q + 1) % m], side[s0 + (q + 1) % m]
            if sa * sb < 0:  # the plane crosses the side a -> b: its new point
                key = min(a, b) * n + max(a, b)
                p = number.get(key, -1)
                if p < 0:
                    p = n_new
                    number[key] = p
                    ends_a[p], ends_b[p] = a, b
                    t[p] = (h - z[a]) / (z[b] - z[a])
                    n_new += 1
                ring[length], ring_side[length] = -1 - p, 0
                length += 1
        # one crossing: two points on the plane, the others' signs changing twice around
        k0 = k1 = -1
        on = 0
        for q in range(length):
            if ring_side[q] == 0:
                on += 1
                if k0 < 0:
                    k0 = q
                else:
                    k1 = q
        changes, last, first_sign = 0, 0, 0
        for q in range(length):
            s = ring_side[q]
            if s != 0:
                if last != 0 and s != last:
                    changes += 1
                if first_sign == 0:
                    first_sign = s
                last = s
        if last != first_sign:
            changes += 1
        if on != 2 or changes != 2 or k1 - k0 < 2 or length - (k1 - k0) < 2:
            return (False, beyond & ~across, crossed, ends_a[:0], ends_b[:0], t[:0], inner[:0], inner_size[:0],
                    outer[:0], outer_size[:0])
        # the part from the first point on the plane to the second, and the rest
        part1 = ring[k0:k1 + 1]
        part2 = np.concatenate((ring[k1:length], ring[:k0 + 1]))
        beyond_part, before_part = (part1, part2) if ring_side[k0 + 1] > 0 else (part2, part1)
        outer[n_outer:n_outer + len(beyond_part)] = beyond_part
        outer_size[j], n_outer = len(beyond_part), n_outer + len(beyond_part)
        inner[n_inner:n_inner + len(before_part)] = before_part
        inner_size[j], n_inner = len(before_part), n_inner + len(before_part)
    return (True, beyond & ~across, crossed, ends_a[:n_new], ends_b[:n_new], t[:n_new], inner[:n_inner],
            inner_size, outer[:n_outer], outer_size)

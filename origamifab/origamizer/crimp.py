"""Crimp folds (paper Section 4.3.2, Figure 12): extra creases that let a folded tuck turn in its
own plane so that its edges meet the surface edges and its inner side follows the joint axis.

Place in the pipeline: after `crease`, before `folded_form.fold_exact`, which decides how far each
crimp folds.

Every vertex-tucking molecule is Voronoi-folded (crease.py): its faces are fans of triangles
(A, X, Y) from a polygon corner A (which goes to the mesh vertex) to a Voronoi valley XY folded
flat, so each triangle and its mirror across XY form a two-layer flap hinged at the corner A. A
crimp of such a flap is a pair of creases from A to two points P1, P2 of XY in both layers (the
mirror creases meet XY at the same points): folding the wedge A P1 P2 under turns the rest of the
flap about A by up to twice the wedge's angle, which reduces the tuck angle but cannot increase
it — exactly the freedom condition (10) asks for. The creases split the flap's angle at A at
`fractions` of it (by angle, not by length: a long narrow fin still gets a wide wedge at its
end), except where a crease would meet its valley nearer an end of it or another crease than
MIN_WEDGE of the flap's longer side: a sliver of a flap (a short valley far from its corner) gets
fewer creases or none. Such a wedge turns the flap by a degree at most, too little to matter and
too small to fold by hand, while its short pieces of valley, stiff in the folded form's
equations, slowed their solver more than anything else (MIN_WEDGE's note). How far each wedge
folds (from not at all to flat) is the folded form's choice, so the crease assignment is left
to it ("U" until then). Two creases a flap (FRACTIONS) by default;
where those leave a tuck no exact form, design tries three (FINE_FRACTIONS): each wedge turns
the flap less, but the flap bends in more places (the apex of a sharp cone, where the tuck must
fit a narrow solid, folds so).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..pattern.crease_pattern import CreasePattern, face_corners

FRACTIONS = (1.0 / 3.0, 2.0 / 3.0)  # where the crimp creases split the flap's angle at its corner
# design's second try where those do not fold (three creases a flap: the tucks at the apexes of
# 6- and 12-sided cones and of a box of 192 triangles fold so, not with two)
FINE_FRACTIONS = (0.25, 0.5, 0.75)
END_GAP = 0.02  # no crimp crease meets its valley nearer an end than this fraction of it
SAME_REL = 1e-6  # two points on a valley closer than this (x the sheet's size) are one point
# A flap's crimp crease meets its valley at least this far (x the flap's longer side from its
# corner: about the wedge's angle at the corner, in radians) from an end of the valley and from
# the flap's other creases; a point nearer another is that point, one nearer an end is left out.
# Twenty-second session: a Voronoi valley across a sliver of a flap can be 0.1% of the tuck's
# median side, and its crimp points cut it into pieces as short; the relative residual of such
# a piece weighs 1e6 times a side's, so the solver's damping, scaled by the mean of J^T J's
# diagonal, held back the soft directions of the rest of the group: its solves converged
# linearly, ~5% a step (the bunny's groups with a side under 1% of their median took 190 to 900
# steps a solve, those without, 18 to 60). At 0.01, over the 20 meshes of bench_lm_census,
# 0.58M -> 0.42M solver steps, every mesh's the same or fewer (the torus's 27k -> 7.6k, the
# 642-face icosphere's 90k -> 48k, the bunny's 44k -> 34k) with the same outcomes; at 0.03 the
# 2 x 2 split box no longer folds, at 0.1 the bunny does not.
MIN_WEDGE = 0.01


def _flat_valleys(cp: CreasePattern) -> dict[tuple[int, int], int]:
    out = {}
    for e, ((a, b), asg, ang) in enumerate(zip(cp.edges.tolist(), cp.assignment, cp.fold_angle)):
        if asg == "V" and abs(ang - 180.0) < 1e-9:
            out[(a, b) if a < b else (b, a)] = e
    return out


def _chain_places(chains: dict[tuple[int, int], list[int]], among: set[int]) -> dict[int, list[tuple[list[int], int]]]:
    """Every point of a split valley's chain that is `among` the given ones -> [(chain, its
    index in it)]."""
    place: dict[int, list[tuple[list[int], int]]] = {}
    for chain in chains.values():
        for k, v in enumerate(chain):
            if v in among:
                place.setdefault(v, []).append((chain, k))
    return place


def _through_points(face: list[int], place: dict[int, list[tuple[list[int], int]]]) -> list[int]:
    """The face with the points made on its sides inserted in order (a face across a split valley
    from a crimped flap gets them too, and so does a face whose side is a piece of such a valley,
    between two points of its chain); `place` is _chain_places of the chains."""
    if place.keys().isdisjoint(face):
        return face
    out: list[int] = []
    for a, b in zip(face, face[1:] + face[:1]):
        out.append(a)
        for chain, ka in place.get(a, []):
            kb = next((k for c, k in place.get(b, []) if c is chain), None)
            if kb is not None:
                inner = chain[ka + 1:kb] if ka < kb else chain[kb + 1:ka][::-1]
                out += [p for p in inner if p not in face]
                break
    return out


def _faces_past_points(faces: list[list[int]], chains: dict[tuple[int, int], list[int]], n: int) -> np.ndarray:
    """The faces with a side that runs past points of a split valley's chain (from one point of
    it to another that is not the next): the only ones _through_points changes (the bunny's 159
    of 42k faces). n: more than every vertex index."""
    fc = face_corners(faces)
    ends = [(chain[i], chain[j]) for chain in chains.values()
            for i in range(len(chain) - 2) for j in range(i + 2, len(chain))]
    if not ends:
        return np.zeros(0, dtype=np.int64)
    a, b = np.array(ends, dtype=np.int64).T
    past = np.concatenate([a * n + b, b * n + a])
    return np.unique(fc.face[np.isin(fc.vertex * n + fc.following, past)])


def add_crimps(cp: CreasePattern, fractions: tuple[float, ...] = FRACTIONS) -> CreasePattern:
    """The pattern with crimp creases in every tuck flap hinged at a mesh vertex (see the module
    docstring): a tuck face with one corner A that goes to a mesh vertex and a flat valley XY
    across from it (the longest, if several) is split by creases from A to points of XY that
    divide the angle X A Y at `fractions` (none within MIN_WEDGE of the flap's longer side of
    an end of XY or of another); a fin
    (an edge-tuck face with a side A B on a mesh edge and a flat valley side C D) gets creases
    from A and from B to points of CD, A's on the half of CD nearer A, B's on the other half.
    The points on a valley are shared with the mirror face across it."""
    from ..pattern.verify_folded import surface_corners
    from .folded_form import flat_classes

    if cp.face_kind is None:
        return cp
    surface = surface_corners(cp)
    cls = flat_classes(cp, surface)
    on_mesh = surface[cls].tolist()  # the vertices that fold onto a mesh vertex
    valleys = _flat_valleys(cp)
    V = [tuple(p) for p in cp.vertices.tolist()]
    size = float(np.ptp(cp.vertices, axis=0).max())
    F = None if cp.folded is None else [tuple(p) for p in cp.folded.tolist()]
    split_points: dict[tuple[int, int], dict[float, int]] = {}  # valley (a < b) -> {t from a: point}
    rooms: dict[tuple[int, int], float] = {}  # valley (a < b) -> SAME_REL of the sheet as a fraction of it
    lengths: dict[tuple[int, int], float] = {}  # valley (a < b) -> its length

    def point_on(x: int, y: int, t: float, least: float = 0.0) -> int | None:
        """The point at fraction t from x to y on the valley xy (made once, shared), kept
        END_GAP away from the ends; where `least` (a length) is given, None if nearer an end
        than that, and a point of the valley nearer than that instead of a new one."""
        t = min(max(t, END_GAP), 1.0 - END_GAP)
        a, b, u = (x, y, t) if x < y else (y, x, 1.0 - t)
        made = split_points.get((a, b))
        if made is None:
            made = split_points[a, b] = {}
            lengths[a, b] = math.dist(V[a], V[b])
            rooms[a, b] = SAME_REL * size / max(lengths[a, b], 1e-300)
        # the mirror face's point, found again (or one within SAME_REL of the sheet: crease snapped
        # the mirror corners by up to that much)
        room = rooms[a, b]
        if least > 0.0:
            length = lengths[a, b]
            if min(u, 1.0 - u) * length < least:
                return None
            room = max(room, least / length)
        for k, point in made.items():
            if abs(k - u) < room:
                return point
        if u in made:  # (room 0: a sheet of no size)
            return made[u]
        (px, py), (qx, qy) = V[a], V[b]
        V.append(((1 - u) * px + u * qx, (1 - u) * py + u * qy))
        if F is not None:
            (px, py, pz), (qx, qy, qz) = F[a], F[b]
            F.append(((1 - u) * px + u * qx, (1 - u) * py + u * qy, (1 - u) * pz + u * qz))
        made[u] = len(V) - 1
        return made[u]

    def at_angle(a: int, x: int, y: int, t: float) -> float:
        """The fraction along x -> y where the ray from a turned by t x angle(x a y) meets xy.
        (In floats, not arrays: it runs 30k times on the bunny.)"""
        (ax, ay), (xx, xy), (yx, yy) = V[a], V[x], V[y]
        ux, uy, vx, vy = xx - ax, xy - ay, yx - ax, yy - ay
        cross = ux * vy - uy * vx
        phi = math.copysign(t * math.atan2(abs(cross), ux * vx + uy * vy), cross if cross else -1.0)
        rx, ry = ux * math.cos(phi) - uy * math.sin(phi), ux * math.sin(phi) + uy * math.cos(phi)
        # X + f (Y - X) = A + s ray: f = cross(A - X, ray) / cross(Y - X, ray)
        return ((ax - xx) * ry - (ay - xy) * rx) / ((yx - xx) * ry - (yy - xy) * rx)

    def is_valley(x: int, y: int) -> bool:
        return (min(x, y), max(x, y)) in valleys

    faces, kinds, elements, molecules = [], [], [], []
    element = cp.face_element if cp.face_element is not None else [-1] * len(cp.faces)
    molecule = cp.face_molecule if cp.face_molecule is not None else [-1] * len(cp.faces)
    chords: list[tuple[int, int]] = []
    for f, face in enumerate(cp.faces):
        parts = [face]
        n = len(face)
        if cp.face_kind[f] in ("vertex-tuck", "edge-tuck"):
            hinged = [k for k in range(n) if on_mesh[face[k]]]
            if len(hinged) == 1:
                # a flap (A, ..., X, Y, ...) with the flat valley XY across from its corner A
                k = hinged[0]
                ring = [face[(k + m) % n] for m in range(n)]  # A first
                sides = [m for m in range(1, n - 1) if is_valley(ring[m], ring[m + 1])]
                if sides:
                    m = max(sides, key=lambda m: math.dist(V[ring[m]], V[ring[m + 1]]))
                    a, x, y = ring[0], ring[m], ring[m + 1]
                    least = MIN_WEDGE * max(math.dist(V[a], V[x]), math.dist(V[a], V[y]))
                    points = (point_on(x, y, at_angle(a, x, y, t), least) for t in fractions)
                    chain = list(dict.fromkeys([x, *(p for p in points if p is not None), y]))
                    if len(chain) > 2:
                        parts = [[a, *ring[1:m], chain[0], chain[1]]]
                        parts += [[a, chain[q], chain[q + 1]] for q in range(1, len(chain) - 2)]
                        parts += [[a, chain[-2], chain[-1], *ring[m + 2:]]]
                        chords += [(a, p) for p in chain[1:-1]]
            elif n == 4 and cp.face_kind[f] == "edge-tuck" and len(hinged) == 2:
                k = next((k for k in hinged if (k + 1) % 4 in hinged), None)
                if k is not None:
                    a, b, c, d = (face[(k + m) % 4] for m in range(4))  # hinge a b, valley c d
                    if is_valley(c, d):
                        mid = point_on(c, d, 0.5)  # c is b's end of the valley, d is a's
                        near_b = list(dict.fromkeys(point_on(c, d, min(at_angle(b, c, mid, t), 1 - 2 * END_GAP) / 2)
                                                    for t in fractions))
                        near_a = list(dict.fromkeys(point_on(c, d, 1.0 - min(at_angle(a, d, mid, t), 1 - 2 * END_GAP) / 2)
                                                    for t in fractions))
                        parts = [[b, c, near_b[0]]]
                        parts += [[b, p, q] for p, q in zip(near_b, near_b[1:])]
                        near_a = near_a[::-1]  # in the order c -> d like near_b
                        parts += [[a, b, near_b[-1], mid, near_a[0]]]
                        parts += [[a, p, q] for p, q in zip(near_a, near_a[1:])]
                        parts += [[a, near_a[-1], d]]
                        chords += [(b, p) for p in near_b] + [(a, p) for p in near_a]
        faces += parts
        kinds += [cp.face_kind[f]] * len(parts)
        elements += [element[f]] * len(parts)
        molecules += [molecule[f]] * len(parts)
    if not split_points:
        return cp
    chains = {key: [key[0], *(pts[u] for u in sorted(pts)), key[1]] for key, pts in split_points.items()}
    past = _faces_past_points(faces, chains, len(V)).tolist()
    place = _chain_places(chains, {v for f in past for v in faces[f]})
    for f in past:
        faces[f] = _through_points(faces[f], place)
    edges, assignment, angles = [], [], []
    for (a, b), asg, ang in zip(cp.edges.tolist(), cp.assignment, cp.fold_angle.tolist()):
        key = (a, b) if a < b else (b, a)
        pieces = [(a, b)]
        if key in chains:
            pieces = list(zip(chains[key], chains[key][1:]))
        for piece in pieces:
            edges.append(piece)
            assignment.append(asg)
            angles.append(ang)
    for a, p in chords:
        edges.append((a, p))
        assignment.append("U")
        angles.append(0.0)
    return replace(cp, vertices=np.array(V), edges=np.array(edges), assignment=assignment,
                   fold_angle=np.array(angles), faces=faces, face_kind=kinds, face_element=elements,
                   face_molecule=molecules if cp.face_molecule is not None else None,
                   folded=None if F is None else np.array(F))

"""Crimp folds (paper Section 4.3.2, Figure 12): extra creases that let a folded tuck turn in its
own plane so that its edges meet the surface edges and its inner side follows the joint axis.

Place in the pipeline: after `crease`, before `folded_form.fold_exact`, which decides how far each
crimp folds. The loop over the faces is compiled (crimp_kernel); this module makes the pattern of
what it returns.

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
KINDS = {"vertex-tuck": 1, "edge-tuck": 2}  # crimp_kernel's codes of the faces it crimps


def _flat_valleys(cp: CreasePattern) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The flat valleys (V at 180): (their keys min * n + max over the vertex count n, sorted,
    unique; their ends (a < b); their lengths on the sheet, math.dist's)."""
    angle = np.asarray(cp.fold_angle, dtype=np.float64)
    flat = (np.asarray(cp.assignment, dtype=object) == "V") & (np.abs(angle - 180.0) < 1e-9)
    edges = np.sort(np.asarray(cp.edges, dtype=np.int64).reshape(-1, 2)[flat], axis=1)
    n = len(cp.vertices)
    keys, at = np.unique(edges[:, 0] * n + edges[:, 1], return_index=True)
    ends = edges[at]
    points = cp.vertices.tolist()
    length = np.array([math.dist(points[a], points[b]) for a, b in ends.tolist()], dtype=np.float64)
    return keys, ends, length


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


def _chains(asked: np.ndarray, count: np.ndarray, slot_u: np.ndarray, slot_p: np.ndarray,
            ends: np.ndarray) -> dict[tuple[int, int], list[int]]:
    """Every valley asked for points (crimp_faces' asked, in that order) -> its chain: its smaller
    end, its points by their fraction u from that end, its other end."""
    k = count[asked]
    rows = np.repeat(asked, k)
    col = np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k)
    valley = np.repeat(np.arange(len(asked)), k)
    order = np.lexsort((slot_u[rows, col], valley))  # u is distinct within a valley
    points = slot_p[rows, col][order].tolist()
    first = (np.cumsum(k) - k).tolist()
    return {(a, b): [a, *points[s: s + m], b] for (a, b), s, m in zip(ends[asked].tolist(), first, k.tolist())}


def _edges_through(cp: CreasePattern, keys: np.ndarray, asked: np.ndarray,
                   chains: dict[tuple[int, int], list[int]]) -> tuple[np.ndarray, list[str], np.ndarray]:
    """(edges, assignments, fold angles) of the pattern's edges with every valley in `chains`
    replaced by the pieces of its chain (in the chain's order, each with the valley's
    assignment and angle)."""
    E = np.asarray(cp.edges, dtype=np.int64).reshape(-1, 2)
    n = len(cp.vertices)
    lo, hi = E.min(axis=1), E.max(axis=1)
    in_chain = np.zeros(len(keys), dtype=np.int64)
    in_chain[asked] = np.arange(len(asked)) + 1  # 1 + the chain's index, 0: none
    key = lo * n + hi
    chain_of = np.full(len(E), -1, dtype=np.int64)  # the chain replacing each edge, -1: none
    if len(keys):
        at = np.minimum(np.searchsorted(keys, key), len(keys) - 1)
        hit = keys[at] == key
        chain_of[hit] = in_chain[at[hit]] - 1
    flat = list(chains.values())
    sizes = np.array([len(c) for c in flat], dtype=np.int64)
    points = np.fromiter((v for c in flat for v in c), dtype=np.int64, count=int(sizes.sum()))
    starts = np.cumsum(sizes) - sizes
    pieces = np.where(chain_of >= 0, sizes[np.maximum(chain_of, 0)] - 1, 1)
    edge = np.repeat(np.arange(len(E)), pieces)
    step = np.arange(int(pieces.sum())) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    out = E[edge].copy()
    mine = chain_of[edge] >= 0
    first = starts[chain_of[edge][mine]] + step[mine]
    out[mine, 0], out[mine, 1] = points[first], points[first + 1]
    assignment = np.asarray(cp.assignment, dtype=object)[edge].tolist()
    return out, assignment, np.asarray(cp.fold_angle, dtype=np.float64)[edge]


def _faces_past_points(faces: list[list[int]], chains: dict[tuple[int, int], list[int]], n: int) -> np.ndarray:
    """The faces with a side that runs past points of a split valley's chain (from one point of
    it to another that is not the next): the only ones _through_points changes (the bunny's 159
    of 42k faces). n: more than every vertex index."""
    fc = face_corners(faces)
    by_length: dict[int, list[list[int]]] = {}
    for chain in chains.values():
        if len(chain) > 2:
            by_length.setdefault(len(chain), []).append(chain)
    if not by_length:
        return np.zeros(0, dtype=np.int64)
    a_parts, b_parts = [], []
    for k, group in by_length.items():  # every point of a chain with every one after the next
        i, j = np.triu_indices(k, 2)
        rows = np.array(group, dtype=np.int64)
        a_parts.append(rows[:, i].ravel())
        b_parts.append(rows[:, j].ravel())
    a, b = np.concatenate(a_parts), np.concatenate(b_parts)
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
    from .crimp_kernel import crimp_faces  # (numba: imported where crimps are made, not with design)
    from .mirror_corners import flat_classes

    if cp.face_kind is None:
        return cp
    surface = surface_corners(cp)
    on_mesh = surface[flat_classes(cp, surface)]  # the vertices that fold onto a mesh vertex
    keys, ends, length = _flat_valleys(cp)
    fc = face_corners(cp.faces)
    kind = np.fromiter((KINDS.get(k, 0) for k in cp.face_kind), dtype=np.int64, count=len(cp.faces))
    folded = np.zeros((0, 3)) if cp.folded is None else np.asarray(cp.folded, dtype=np.float64)
    rings, ring_size, parts, new_V, new_F, asked, count, slot_u, slot_p, chord_rows = crimp_faces(
        fc.vertex, fc.size, fc.first, kind, on_mesh, keys, ends, length, np.asarray(cp.vertices, dtype=np.float64),
        folded, np.array(fractions, dtype=np.float64), float(np.ptp(cp.vertices, axis=0).max()), END_GAP, SAME_REL,
        MIN_WEDGE)
    if not len(asked):
        return cp
    corners = rings.tolist()
    ring_first = (np.cumsum(ring_size) - ring_size).tolist()
    faces = [corners[s: s + k] for s, k in zip(ring_first, ring_size.tolist())]
    source = np.repeat(np.arange(len(cp.faces)), parts)

    def spread(values) -> list:
        return np.asarray(values, dtype=object)[source].tolist()

    kinds = spread(cp.face_kind)
    elements = spread(cp.face_element) if cp.face_element is not None else [-1] * len(faces)
    molecules = spread(cp.face_molecule) if cp.face_molecule is not None else None
    V = np.vstack([cp.vertices, new_V])
    chains = _chains(asked, count, slot_u, slot_p, ends)
    past = _faces_past_points(faces, chains, len(V)).tolist()
    place = _chain_places(chains, {v for f in past for v in faces[f]})
    for f in past:
        faces[f] = _through_points(faces[f], place)
    edges, assignment, angles = _edges_through(cp, keys, asked, chains)
    edges = np.vstack([edges, chord_rows])
    assignment += ["U"] * len(chord_rows)
    angles = np.concatenate([angles, np.zeros(len(chord_rows))])
    return replace(cp, vertices=V, edges=edges, assignment=assignment,
                   fold_angle=angles, faces=faces, face_kind=kinds, face_element=elements, face_molecule=molecules,
                   folded=None if cp.folded is None else np.vstack([folded, new_F]))

"""Sink folds (paper Section 4.3.3, Figure 13): condition (12), the vertex tuck within the proxy.

Place in the pipeline: after `folded_form.fold_exact` (run with hidden=False), on its exact folded
form; `design --fold exact` runs it, reports condition (12), and then checks that every tuck is
hidden (fold_angles.check_hidden): a sink can hide a tuck that reached through the surface.

(12) asks that the depth d_vert(i) of the folded vertex tuck at mesh vertex i (the largest
distance from the vertex, along its joint axis, of a point of the tuck) be at most the tuck
proxy's depth d'(i). Where it is deeper, the tuck is open-sunk about the plane perpendicular to
the joint axis at depth h = d'(i): every point of the tuck beyond the plane is reflected about
it, which is an isometry on each face, and every face that the plane crosses is split along it by
a new crease (the creases on the plane of reflection, whose assignments come out alike, as the
paper's open sink has them). One reflection brings a point at depth z to 2 h - z, which is above
the surface where z > 2 h; a deeper tuck (the bunny's reach 13 d') is sunk again and again, about
the planes h + n p (p = h - top, n = 1, 2, ...), folded back and forth between the depths h and
top like an accordion: the part between two planes is reflected or moved along the axis, again
an isometry. The top is first the shallowest depth at which every folded-back point (its offset
from the axis kept) is still behind every face around the vertex (_cone_top, between
SINK_TOPS[0] h and MAX_TOP h), then, for a tuck that cannot be sunk so or shows more, each of
SINK_TOPS x h (a deeper top: more layers, at most MAX_PLANES). The part beyond the plane must
be the vertex tuck's own: when the region beyond the plane reaches a surface corner, another
vertex's tuck, or a face a plane crosses more than twice, or when the sunk form fails the folded-form checks (isometry, surface,
angles) or shows its tuck more (more of its faces crossing a surface face, more tuck points
outside a closed solid) than before, that vertex is left as it was and (12) is reported violated
there. The cuts make thin faces, whose diagonals magnify the solve's length errors: fold_exact
polishes every group to POLISH_TOL for them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from itertools import chain, repeat

import numpy as np

from ..errors import DesignError
from ..mesh.polymesh import PolyMesh
from ..mesh.topology import Topology
from ..pattern.crease_pattern import CreasePattern, FaceCorners, face_corners
from ..pattern.verify_folded import (crossing_faces, extent, faces_crossing, fan_triangles, is_closed,
                                     isometry_errors, mesh_triangles, outside_points, tuck_vertices)
from .fold_angles import with_fold_angles
from .group_solve import ISOMETRY_TOL
from .solve import mesh_tuck_proxy
from .tuck_bounds import MARGIN_REL, face_planes
from .tuck_proxy import mean_edge_length, slack_entry

SIDE_REL = 1e-9  # a point within this (x the depth) of the plane is on it
SINK_TOPS = (0.5, 0.8)  # a tuck deeper than 2 h - top is folded back and forth between h and top = this x h
MAX_TOP = 0.9  # the top _cone_top asks for, at most this x h
MAX_PLANES = 64  # a tuck that would need more planes is not sunk


def _tuck_corners(cp: CreasePattern, fc: FaceCorners | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(corner, the mesh vertex of its vertex tuck or -1, whether another face shares it) for
    every corner of every face, face after face: a point is shared where the faces around it do
    not all belong to one vertex's tuck. fc: face_corners(cp.faces), where the caller has them."""
    element = cp.element_array()
    owner = np.where((np.asarray(cp.face_kind) == "vertex-tuck") & (element >= 0), element, -1)
    fc = face_corners(cp.faces) if fc is None else fc
    corners, owners = fc.vertex, np.repeat(owner, fc.size)
    lo = np.full(len(cp.vertices), np.iinfo(np.int64).max)
    hi = np.full(len(cp.vertices), np.iinfo(np.int64).min)
    np.minimum.at(lo, corners, owners)
    np.maximum.at(hi, corners, owners)
    return corners, owners, (lo != hi)[corners]


def tuck_depths(cp: CreasePattern, X: np.ndarray, axis: np.ndarray, origin: np.ndarray,
                border: bool = False, corners: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """d_vert(i) for every mesh vertex: the largest depth along its joint axis of a corner of its
    vertex-tuck faces (0 where it has none). border: of a corner it shares with another face only
    (the ends of the edge tucks around it: the paper's max d_edge(i, j)). corners: cp's
    _tuck_corners, where the caller has them."""
    at, owners, shared = _tuck_corners(cp) if corners is None else corners
    keep = (owners >= 0) & shared if border else owners >= 0
    c, el = at[keep], owners[keep]
    out = np.zeros(len(axis))
    np.maximum.at(out, el, np.einsum("ij,ij->i", X[c] - origin[el], axis[el]))
    return out


@dataclass(frozen=True)
class _Base:
    """What every sink trial on one pattern starts from (_Sink): its edges' keys (a < b, as
    (a << 32) | b) in order and where each is, every vertex's tuck faces, and the points that
    are corners of one vertex's tuck and of another face (a split adds points only on edges of
    the tuck's own faces, so these stay the same). Built once per pattern (a sink's from what it
    kept, _Sink.base; handed from one round of sink_folds' tops to the next): the double torus's
    63 trials took 3 s building it again."""

    keys: np.ndarray
    by_key: np.ndarray
    tuck: dict[int, list[int]]
    shared: np.ndarray

    @staticmethod
    def of(cp: CreasePattern, tucks: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> "_Base":
        """tucks: cp's _tuck_corners, where the caller has them."""
        keys = _keys(cp.edges)
        by_key = np.argsort(keys, kind="stable")
        faces = np.flatnonzero(np.asarray(cp.face_kind) == "vertex-tuck")
        element = cp.element_array()[faces]
        order = np.argsort(element, kind="stable")  # each vertex's faces in order
        vertices, starts = np.unique(element[order], return_index=True)
        tuck = {v: part.tolist() for v, part in zip(vertices.tolist(), np.split(faces[order], starts[1:]))}
        corners, _, shared_corner = _tuck_corners(cp) if tucks is None else tucks
        shared = np.zeros(len(cp.vertices), dtype=bool)
        shared[corners[shared_corner]] = True
        return _Base(keys[by_key], by_key, tuck, shared)


class _Rows:
    """Rows of an array that a sink trial adds to (points, folded points, edges): kept in a buffer
    with room to grow, so a split appends its rows without copying the pattern's."""

    def __init__(self, a: np.ndarray) -> None:
        self.data = np.empty((len(a) + len(a) // 2 + 16, a.shape[1]), dtype=a.dtype)
        self.data[: len(a)] = a
        self.n = len(a)

    @property
    def rows(self) -> np.ndarray:
        return self.data[: self.n]

    def add(self, rows: np.ndarray) -> None:
        if self.n + len(rows) > len(self.data):
            grown = np.empty((2 * (self.n + len(rows)), self.data.shape[1]), dtype=self.data.dtype)
            grown[: self.n] = self.rows
            self.data = grown
        self.data[self.n: self.n + len(rows)] = rows
        self.n += len(rows)


def _keys(edges: np.ndarray) -> np.ndarray:
    """Each edge's key (a < b, as (a << 32) | b)."""
    edges = edges.astype(np.int64)
    return (edges.min(axis=1) << 32) | edges.max(axis=1)


class _Sink:
    """The sinks of one trial on a copy of the pattern: its points, folded points and edges as
    arrays that the splits append to (_Rows), its faces and the edges' attributes as lists that
    they append to (a split puts new lists in, it never changes one). What a sink changes in
    place (the edges it splits, the faces it cuts, the points it moves, the edge numbers it
    sets) is logged, so that undo(mark()) takes one vertex's sink back: sink_folds leaves out a
    tuck whose sink fails without doing the others again."""

    def __init__(self, cp: CreasePattern, X: np.ndarray, base: _Base) -> None:
        self.V, self.X, self.E = _Rows(cp.vertices), _Rows(X), _Rows(cp.edges)
        self.faces = list(cp.faces)
        self.kind, self.element = list(cp.face_kind), list(cp.face_element)
        self.molecule = None if cp.face_molecule is None else list(cp.face_molecule)
        self.by_key, self.keys = base.by_key, base.keys
        self.number: dict[int, int] = {}  # key (_keys) -> index, for the edges set here
        self.assignment = list(cp.assignment)
        self.angle = list(cp.fold_angle.tolist())
        self.tuck = {i: list(faces) for i, faces in base.tuck.items()}  # mesh vertex -> the faces of its tuck
        self.shared = base.shared
        self._log: list[tuple] = []  # (what, where, the old value) of every change in place since mark()

    def mark(self) -> tuple[int, ...]:
        """Where the sink is now, for undo (which can take back the changes since the last mark
        only: those before it are forgotten)."""
        self._log.clear()
        return self.V.n, self.E.n, len(self.faces), len(self.assignment)

    def undo(self, mark: tuple[int, ...]) -> None:
        """Take back every change since mark()."""
        points, edges, faces, attributes = mark
        for what, where, old in reversed(self._log):
            if what == "edges":
                self.E.rows[where, 1] = old
            elif what == "face":
                self.faces[where] = old
            elif what == "points":
                self.X.rows[where] = old
            elif what == "tuck":
                del self.tuck[where][old:]
            else:  # "numbers": keys, and the number each had (-1: none)
                for key, number in zip(reversed(where), reversed(old)):
                    if number < 0:
                        del self.number[key]
                    else:
                        self.number[key] = number
        self._log.clear()
        self.V.n = self.X.n = points
        self.E.n = edges
        for rows in (self.faces, self.kind, self.element) + ((self.molecule,) if self.molecule is not None else ()):
            del rows[faces:]
        del self.assignment[attributes:], self.angle[attributes:]

    def _set_numbers(self, keys: list[int], numbers) -> None:
        self._log.append(("numbers", keys, list(map(self.number.get, keys, repeat(-1, len(keys))))))
        self.number.update(zip(keys, numbers))

    def pattern(self, cp: CreasePattern) -> CreasePattern:
        angle = np.fromiter(self.angle, dtype=np.float64, count=len(self.angle))
        return replace(cp, vertices=self.V.rows.copy(), edges=self.E.rows.copy(), assignment=self.assignment,
                       fold_angle=angle, faces=self.faces, face_kind=self.kind, face_element=self.element,
                       face_molecule=self.molecule, folded=self.X.rows.copy())

    def base(self) -> _Base:
        """_Base.of the pattern this sink makes, from what it kept (a split gives a vertex's tuck
        new faces of its own, and new points that no other face has)."""
        keys = _keys(self.E.rows)
        by_key = np.argsort(keys, kind="stable")
        return _Base(keys[by_key], by_key, {i: list(faces) for i, faces in self.tuck.items()}, self.shared)

    def _indices(self, keys: np.ndarray) -> np.ndarray:
        """The index of each edge by its key (_keys)."""
        listed = keys.tolist()
        out = np.fromiter(map(self.number.get, listed, repeat(-1, len(listed))), dtype=np.int64, count=len(listed))
        base = np.flatnonzero(out < 0)
        k = np.searchsorted(self.keys, keys[base])
        if (k == len(self.keys)).any() or (self.keys[np.minimum(k, len(self.keys) - 1)] != keys[base]).any():
            raise KeyError("a side of a tuck face is no edge of the pattern")
        out[base] = self.by_key[k]
        return out

    def _add_edges(self, edges: np.ndarray, assignment: list[str], angle: list[float]) -> None:
        self._set_numbers(_keys(edges).tolist(), range(self.E.n, self.E.n + len(edges)))
        self.E.add(edges)
        self.assignment += assignment
        self.angle += angle

    def _shared(self, i: int) -> np.ndarray:
        """The corners of vertex i's tuck that are corners of another face too."""
        mine = np.unique([v for f in self.tuck.get(i, []) for v in self.faces[f]]).astype(np.int64)
        mine = mine[mine < len(self.shared)]
        return mine[self.shared[mine]]

    def apply(self, i: int, origin: np.ndarray, axis: np.ndarray, h: float, top: float) -> bool:
        """Sink vertex i's tuck at depth h (see the module docstring): every point of it beyond h is
        folded back and forth between the depths h and top (open sinks about the planes h, h + p,
        h + 2 p, ..., p = h - top, each face they cross split along them); False when it cannot be
        done here (the caller then drops this _Sink)."""
        z = (self.X.rows - origin) @ axis
        p = h - top
        live = list(self.tuck.get(i, []))  # the faces the next plane may cross: those beyond the last
        deepest = float(z[list(chain.from_iterable(self.faces[f] for f in live))].max())
        planes = max(1, int(np.ceil((deepest - h) / p)))
        if planes > MAX_PLANES:
            return False
        shared = self._shared(i)
        for n in range(planes):
            known = self.X.n
            live = self._split(i, z, h + n * p, shared, live)
            if live is None:
                return False
            z = np.concatenate([z, (self.X.rows[known:] - origin) @ axis])  # with the points the split added
        mine = np.unique(np.fromiter(chain.from_iterable(map(self.faces.__getitem__, self.tuck[i])), dtype=np.int64))
        u = z[mine] - h
        beyond = u > SIDE_REL * h
        k = np.floor(u / p)
        wave = np.where(k % 2 == 0, h - (u - k * p), top + (u - k * p))
        moved = mine[beyond]
        self._log.append(("points", moved, self.X.rows[moved].copy()))
        self.X.rows[moved] += (wave - z[mine])[beyond, None] * axis
        return True

    def _split(self, i: int, z: np.ndarray, h: float, shared: np.ndarray, faces: list[int]) -> list[int] | None:
        """Split those of vertex i's tuck faces `faces` (the others lie on this side of the plane)
        that the plane at depth h (z: every point's depth) crosses along it, with a new crease
        there; return the faces beyond the plane after it (for a deeper plane), or None when the
        plane does not cut the part of the tuck beyond it off from the rest (a corner beyond it is
        one of `shared`, _shared), or crosses one of its faces more than once. All the crossed
        faces at once: each side the plane crosses gets a new point (shared by the two faces
        beside it, numbered in the order the faces and their sides come), and each face is
        split into the part beyond the plane (a new face) and the part before it."""
        eps = SIDE_REL * max(h, 1e-300)
        if (z[shared] > h + eps).any():
            return None
        if not faces:
            return []
        sizes = np.array([len(self.faces[f]) for f in faces])
        corners = np.fromiter(chain.from_iterable(self.faces[f] for f in faces), dtype=np.int64, count=int(sizes.sum()))
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        zc = z[corners]
        at = np.where(zc > h + eps, 1, np.where(zc < h - eps, -1, 0))  # each corner's side of the plane
        beyond = np.maximum.reduceat(at, starts) > 0
        across = beyond & (np.minimum.reduceat(at, starts) < 0)  # the faces with corners on both sides
        later = np.asarray(faces)[beyond & ~across].tolist()  # wholly beyond
        crossed = np.asarray(faces)[across].tolist()
        if not crossed:
            return later
        # the crossed faces' corners in order, each with the next one around its face
        take = np.repeat(across, sizes)
        c, side, n = corners[take], at[take], sizes[across]
        face_of = np.repeat(np.arange(len(n)), n)
        first = np.cumsum(n) - n
        after = np.arange(len(c)) + 1
        after[first + n - 1] = first
        cut = side * side[after] < 0  # the plane crosses the side from this corner to the next
        a, b = c[cut], c[after][cut]
        uniq, seen_at, which = np.unique(_keys(np.column_stack([a, b])), return_index=True, return_inverse=True)
        order = np.argsort(seen_at, kind="stable")  # the new points in the order the sides are met
        rank = np.empty(len(uniq), dtype=np.int64)
        rank[order] = np.arange(len(uniq))
        fa, fb = a[seen_at[order]], b[seen_at[order]]  # each side as its first face has it
        t = ((h - z[fa]) / (z[fb] - z[fa]))[:, None]
        new = self.V.n + np.arange(len(uniq))
        # the rings with the new points in: each corner, then its side's new point where cut
        place = np.arange(len(c)) + np.cumsum(cut) - cut
        ring = np.empty(len(c) + len(a), dtype=np.int64)
        ring_side = np.zeros(len(ring), dtype=np.int64)
        ring[place], ring_side[place] = c, side
        ring[place[cut] + 1] = new[rank[which.ravel()]]
        length = n + np.bincount(face_of[cut], minlength=len(n))
        ring_start = np.cumsum(length) - length
        # one crossing each: two points on the plane, the others' signs changing twice around
        on = np.flatnonzero(ring_side == 0)
        nonzero = side != 0
        signs, owner = side[nonzero], face_of[nonzero]
        following = np.arange(len(signs)) + 1
        new_owner = owner[1:] != owner[:-1]
        following[np.r_[new_owner, True]] = np.flatnonzero(np.r_[True, new_owner])  # each face's last -> its first
        changes = np.bincount(owner, weights=signs != signs[following], minlength=len(n))
        if (np.bincount(np.searchsorted(ring_start, on, side="right") - 1, minlength=len(n)) != 2).any() \
                or (changes != 2).any():
            return None
        k0, k1 = on[0::2] - ring_start, on[1::2] - ring_start
        if ((k1 - k0) < 2).any() or ((length - (k1 - k0)) < 2).any():
            return None
        self.V.add((1 - t) * self.V.rows[fa] + t * self.V.rows[fb])
        self.X.add((1 - t) * self.X.rows[fa] + t * self.X.rows[fb])
        # the crossed edges split at their new points: (a, p) in place, (p, b) added
        es = self._indices(uniq[order])
        ends = self.E.rows[es].copy()
        self._log.append(("edges", es, ends[:, 1].copy()))
        self.E.rows[es, 1] = new
        self._set_numbers(_keys(self.E.rows[es]).tolist(), es.tolist())
        split = es.tolist()
        self._add_edges(np.column_stack([new, ends[:, 1]]), [self.assignment[e] for e in split],
                        [self.angle[e] for e in split])
        # the faces split: the part before the plane in place, the part beyond it added
        outer_first = (ring_side[ring_start + k0 + 1] > 0).tolist()
        ring_list = ring.tolist()
        outers, inners = [], []
        for s0, k0_, k1_, size, out_first in zip(ring_start.tolist(), k0.tolist(), k1.tolist(), length.tolist(),
                                                 outer_first):
            r = ring_list[s0: s0 + size]
            part1, part2 = r[k0_:k1_ + 1], r[k1_:] + r[:k0_ + 1]
            outers.append(part1 if out_first else part2)
            inners.append(part2 if out_first else part1)
        added = range(len(self.faces), len(self.faces) + len(crossed))
        for f, inner in zip(crossed, inners):
            self._log.append(("face", f, self.faces[f]))
            self.faces[f] = inner
        self.faces += outers
        self._log.append(("tuck", i, len(self.tuck[i])))
        self.tuck[i] += added
        later += added
        self.kind += [self.kind[f] for f in crossed]
        self.element += [self.element[f] for f in crossed]
        if self.molecule is not None:
            self.molecule += [self.molecule[f] for f in crossed]
        chords = [(outer[0], outer[-1]) for outer in outers]
        self._add_edges(np.array(chords, dtype=self.E.data.dtype), ["U"] * len(chords), [0.0] * len(chords))
        return later


def _sunk(cp: CreasePattern, base: _Base, deep: list[tuple[int, float, float]], origin: np.ndarray,
          axis: np.ndarray, before: dict[int, int],
          outside: _Outside) -> tuple[tuple[CreasePattern, _Base] | None, list[int]]:
    """((The pattern with those of the tucks `deep` (vertex, depth h, top) sunk, folded back and
    forth between the depths h and top, whose sink can be done and whose faces then pass the
    checks (isometry; no more of them crossing a surface face than `before`, vertex -> count),
    its _Base), the vertices left out), or (None, []) where the tuck points outside a closed mesh
    are then more than before[-1] (its creases' angles and assignments are set by sink_folds at
    the end). Each sink is checked as it is made and taken back where it fails (_Sink.undo): a
    sink moves and cuts the faces of its own tuck only (_split refuses a plane with a shared
    point beyond it), so its checks do not depend on the others, and the pattern is the one
    the kept sinks alone make."""
    step = _Sink(cp, np.asarray(cp.folded, dtype=np.float64), base)
    surface = np.asarray(step.kind, dtype=object) == "surface"  # the sinks never cut nor move these
    ts, _ = fan_triangles(step.faces, surface)
    surface_tris = step.X.rows[ts]
    tol = 1e-9 * extent(step.X.rows)  # as _shown's (the surface's extent)
    kept, left = [], []
    for i, h, top in deep:
        mark = step.mark()
        if step.apply(i, origin[i], axis[i], h, top) and _holds(step, i, before[i], surface_tris, tol):
            kept.append(i)
        else:
            step.undo(mark)
            left.append(i)
    if not kept:
        return None, left
    trial = step.pattern(cp)
    X = trial.folded
    if outside.count(trial, X, 1e-9 * extent(X)) > before[-1]:
        return None, []
    return (trial, step.base()), left


def _holds(step: _Sink, i: int, crossings: int, surface_tris: np.ndarray, tol: float) -> bool:
    """Whether vertex i's tuck as `step` has sunk it keeps every face isometric and has at most
    `crossings` faces crossing a surface face (surface_tris: the surface's fan triangles, folded;
    tol: the crossing test's distance)."""
    faces = list(map(step.faces.__getitem__, step.tuck[i]))
    fc = face_corners(faces)  # for both checks
    err, _ = isometry_errors(step.V.rows, faces, step.X.rows, corners=fc)
    if (err > ISOMETRY_TOL).any():
        return False
    every = np.ones(len(faces), dtype=bool)
    return len(faces_crossing(faces, step.X.rows, every, surface_tris, tol, fc)) <= crossings


def _sink_all(cp: CreasePattern, base: _Base, deep: list[tuple[int, float, float]], origin: np.ndarray,
              axis: np.ndarray, before: dict[int, int],
              outside: _Outside) -> tuple[CreasePattern, _Base, set[int]]:
    """The pattern with as many of the tucks `deep` (vertex, h, top) sunk as pass _sunk's checks,
    its _Base, and which: all at once; where more tuck points are then outside the mesh, one
    at a time. base: cp's _Base."""
    kept, left = _sunk(cp, base, deep, origin, axis, before, outside)
    if kept is not None:
        return kept[0], kept[1], {i for i, _, _ in deep} - set(left)
    if len(left) == len(deep):
        return cp, base, set()
    sunk = set()
    for one_tuck in deep:
        one, _ = _sunk(cp, base, [one_tuck], origin, axis, before, outside)
        if one is not None:
            cp, base = one
            sunk.add(one_tuck[0])
    return cp, base, sunk


def _cone_top(mine: np.ndarray, X: np.ndarray, h: float, origin: np.ndarray, axis: np.ndarray,
              normals: np.ndarray, fan: list[int], margin: float) -> float:
    """The shallowest depth to which a vertex's tuck (its points `mine`) can be folded back with
    every point beyond h (its offset from the axis kept) still `margin` behind every face of its
    fan (0 where the axis is not behind them all, or nothing lies beyond h)."""
    n = normals[fan]
    down = -(n @ axis)  # > 0 for a face the axis goes behind
    if not len(fan) or down.min() <= 0:
        return 0.0
    z = (X[mine] - origin) @ axis
    beyond = z > h * (1 + SIDE_REL)  # a point on the plane (as _split has it) is not beyond it
    if not beyond.any():
        return 0.0
    r = X[mine[beyond]] - origin - z[beyond, None] * axis  # offsets from the axis
    return float(((r @ n.T + margin) / down).max())


@dataclass
class _Outside:
    """How many tuck points lie outside a closed mesh (check_inside's count), each point's answer
    kept by its coordinates: a sink trial moves its own tucks' points only, and the others need
    no winding numbers again (the refined genus-2 slab's 76 trials took 300 s in them). A point
    where the last count had it (the same vertex, the same coordinates) takes that answer at
    once; only the others are looked up by their coordinates."""

    tris: np.ndarray | None  # the scaled mesh's triangles; None where the mesh has a boundary
    tol: float = -1.0  # the distance tolerance the answers in `seen` are for
    seen: dict[bytes, bool] = field(default_factory=dict)
    last: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # by vertex: its position at the last count
    last_out: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))  # and whether it was outside

    def count(self, cp: CreasePattern, X: np.ndarray, tol: float) -> int:
        if self.tris is None:
            return 0
        if tol != self.tol:
            self.tol, self.seen, self.last = tol, {}, np.zeros((0, 3))
        tv = tuck_vertices(cp)
        points = X[tv]
        same = np.zeros(len(tv), dtype=bool)
        had = np.flatnonzero(tv < len(self.last))
        same[had] = (self.last[tv[had]] == points[had]).all(axis=1)  # NaN (no tuck vertex then) is never equal
        out = np.zeros(len(tv), dtype=bool)
        out[same] = self.last_out[tv[same]]
        rest = np.flatnonzero(~same)
        keys = [points[k].tobytes() for k in rest.tolist()]
        new = {key: k for k, key in zip(rest.tolist(), keys) if key not in self.seen}  # one row per new position
        if new:
            _, found = outside_points(points[list(new.values())], self.tris, tol)
            self.seen.update(zip(new, found.tolist()))
        out[rest] = [self.seen[key] for key in keys]
        self.last = np.full((len(X), 3), np.nan)
        self.last[tv] = points
        self.last_out = np.zeros(len(X), dtype=bool)
        self.last_out[tv] = out
        return int(out.sum())


def _shown(cp: CreasePattern, vertices: list[int], outside: _Outside) -> np.ndarray:
    """For each of `vertices`, how many faces of its vertex tuck cross a surface face; last, how
    many tuck points lie outside a closed mesh (pattern.verify_folded)."""
    X = np.asarray(cp.folded, dtype=np.float64)
    tol = 1e-9 * extent(X)
    mine = {v: k for k, v in enumerate(vertices)}
    among = np.array([kind == "vertex-tuck" and el in mine for kind, el in zip(cp.face_kind, cp.face_element)])
    count = np.zeros(len(vertices) + 1, dtype=np.int64)
    for f in crossing_faces(cp, X, tol, among).tolist():
        count[mine[cp.face_element[f]]] += 1
    count[-1] = outside.count(cp, X, tol)
    return count


def sink_folds(cp: CreasePattern, mesh: PolyMesh) -> tuple[CreasePattern, dict]:
    """The pattern with every vertex tuck deeper than the tuck proxy sunk to its depth where that
    can be done (see the module docstring), and the report of condition (12): {"sunk": vertices
    sunk, "12": {min_slack, where, violations, condition}} with the slack d'(i) - d_vert(i) in
    mean edge lengths."""
    if cp.folded is None or cp.mesh_scale is None or cp.face_kind is None:
        raise DesignError("sink folds need an exact folded form; run fold_exact first")
    proxy = mesh_tuck_proxy(mesh)  # the one the solve built for this mesh
    s = float(cp.mesh_scale)
    origin, axis, proxy_depth = mesh.vertices * s, proxy.axis, proxy.depth * s
    X = np.array(cp.folded, dtype=np.float64)
    tucks = _tuck_corners(cp)
    depth = tuck_depths(cp, X, axis, origin, corners=tucks)
    border = tuck_depths(cp, X, axis, origin, border=True, corners=tucks)
    corners, owners, _ = tucks
    deep = []  # (vertex, sink depth) of every tuck deeper than the proxy with room to sink it
    for i in np.flatnonzero(depth > proxy_depth * (1 + 1e-9)).tolist():
        h = max(float(proxy_depth[i]), float(border[i]))
        if depth[i] > h * (1 + 1e-9):  # else its border with the fins is as deep as it: (11) fails there
            deep.append((i, h))
    outside = _Outside(mesh_triangles(mesh, s)[0] if is_closed(mesh) else None)
    shown = _shown(cp, [i for i, _ in deep], outside)
    before = {**{i: int(n) for (i, _), n in zip(deep, shown[:-1])}, -1: int(shown[-1])}
    normals, _ = face_planes(mesh, s)
    fans = Topology(mesh).vertex_faces
    margin = MARGIN_REL * mean_edge_length(mesh) * s
    cone = {i: _cone_top(np.unique(corners[owners == i]), X, h, origin[i], axis[i], normals, list(fans[i]), margin)
            for i, h in deep}
    sunk: set[int] = set()
    # first with the top that keeps the folded-back points behind the fan; then, for the tucks
    # that cannot be sunk so (too many planes) or show more, with each of SINK_TOPS
    tops = [{i: min(max(SINK_TOPS[0] * h, cone[i]), MAX_TOP * h) for i, h in deep}]
    tops += [{i: share * h for i, h in deep} for share in SINK_TOPS]
    base = _Base.of(cp, tucks)
    for top in tops:
        cp, base, now = _sink_all(cp, base, [(i, h, top[i]) for i, h in deep if i not in sunk], origin, axis,
                                  before, outside)
        sunk |= now
    fc = face_corners(cp.faces)
    if sunk:  # every crease's angle and assignment from the folded form (the sinks turned some over)
        cp = with_fold_angles(cp, np.asarray(cp.folded, dtype=np.float64), mesh, hidden=False, corners=fc)
    tucks = _tuck_corners(cp, fc)
    depth = tuck_depths(cp, cp.folded, axis, origin, corners=tucks)
    has_tuck = np.zeros(mesh.n_vertices, dtype=bool)
    has_tuck[tucks[1][tucks[1] >= 0]] = True
    slack = np.where(has_tuck, (proxy_depth - depth) / (mean_edge_length(mesh) * s), np.nan)
    entry = slack_entry(slack, lambda k: f"vertex {k}", tol=1e-7)
    return cp, {"sunk": len(sunk), "12": {**entry, "condition": "d_vert <= d' (vertex tuck depth, after sink folds)"}}

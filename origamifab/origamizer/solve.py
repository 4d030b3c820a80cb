"""The solve stage: Disk -> Layout (DESIGN.md, Stages; paper Sections 5-7).

Place in the pipeline: after `cut`, before `crease`. Steps: preprocessing (molecules.py), the
rotation LP (rotation.py), the translation LP (translation.py), a few rounds that ask for more
room where the outline condition 9o fails and hold at theta = 0 the molecules where 9* fails,
remapping when the translation has no solution or an absurd one (remap.py), edge splitting where
9* still fails (splitting.py: rectangles into parallel strips, tilted molecules on their apex
arcs), with split_11 where the width condition (11) fails (into pieces narrow enough for the
tuck proxy), with split_10 where the tuck angle condition (10) fails, the evaluation of every
condition (conditions.py; the 3D ones (10), (11), (13), (14) on the tuck proxy of the input
mesh, tuck_proxy.py: (13) and (14) are checked before any LP, since they depend on the polygons alone), then the sheet is turned so that the smallest square holding it is axis-aligned. When the
polygons kept whole leave no valid layout, all of them are triangulated and solve tries again. A layout that violates a required condition is never returned: DesignError names
the conditions, where they fail, and what to change.

method="lp" is ours; method="paper" is the paper's Algorithm 1 (paper_method.py), kept as a
baseline.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..errors import DesignError, UserError
from ..mesh.disk import Disk
from ..mesh.ties import TIE, rounded, rounded_value
from .conditions import corner_conditions, delaunay_side_angles, evaluate, failing, outline_failures, tuck_conditions
from .layout import EdgeMolecule, Layout, PlacedPolygon, VertexMolecule
from .molecules import KIND_BOUNDARY, MoleculeMesh, build_molecules
from .remap import remap_target
from .rotation import OUTLINE_ROOM, least_squares_theta, outline_pair_rows, solve_theta, upper_margin
from .splitting import SMALL_THETA, condition_9_failures, fix_condition_9, fix_condition_10, fix_condition_11
from .translation import place_rotations, solve_translation
from .tuck_proxy import TuckProxy, tuck_proxy
from .voronoi_room import refine_for_crease_room


# a translation whose sheet is this inefficient sends the solver on to remapping
MIN_EFFICIENCY = 0.02
# the most room (radians below 3 pi / 2) asked of a boundary vertex's two outline corners, and
# the step by which it grows where condition 9o fails
MAX_OUTLINE_ROOM = 0.45
ROOM_STEP = 0.1


@dataclass
class SolveOptions:
    """Options of the solve stage (all lengths relative to the mean edge length)."""

    method: str = "lp"  # "lp" or "paper"
    triangulate: str = "concave"  # "concave" or "all"
    min_width: float = 0.05  # margin of (7): w(i, j), w(j, i) >= min_width * mean edge length
    margin_fraction: float = 0.5  # rotation LP keeps this share of the best angular margin ...
    margin_cap: float = np.pi / 6  # ... but never asks for more than this (radians)
    remap_steps: int = 3  # bisection steps between the even theta and the remapped one
    split: bool = True  # split edge-tucking molecules where (9*) fails
    split_10: bool = False  # and where the tuck angle condition (10) fails, where that keeps the layout valid
    split_11: bool = False  # and where the width condition (11) fails, likewise
    # (design turns it on for the exact folded form: the bunny's failing tucks 9 of 220 -> 3, its solve 0.25 -> 0.55 s)
    refine_room: bool = False  # sequential LP on the linearised (9*)/(9o) before splitting
    # hold tilted molecules where (9*) fails at theta = 0 (see _attempt): None tries without,
    # then with when that could change anything, and keeps the smaller sheet; False / True
    # make one pass (the design search screens cuts without, then holds for the best ones)
    hold: bool | None = None


@dataclass
class Mapping:
    """A solved molecule mesh before it is turned into a Layout."""

    mm: MoleculeMesh
    theta: np.ndarray
    w: np.ndarray
    corners: np.ndarray  # (C, 2) placed corners
    side: float
    remapped: bool
    remap_blend: float
    iterations: tuple[int, int] = (0, 0)  # descent steps (theta, w) of the paper's method
    tilted_9: bool = False  # some round saw (9*) fail at a molecule with theta != 0


def _translate(mm: MoleculeMesh, theta: np.ndarray, delta: float, refine: bool = False):
    pl = place_rotations(mm, theta)
    tr = solve_translation(mm, theta, pl, delta)
    if tr.status == 0 and refine:
        tr = refine_for_crease_room(mm, theta, pl, delta, tr)
    return tr


def _attempt(mm: MoleculeMesh, opts: SolveOptions, target: np.ndarray, delta: float,
             room: np.ndarray, rounds: int = 5, hold: bool = True, seen: list | None = None,
             memo: "_Memo | None" = None):
    """Rotation then translation near `target`, repeated: where 9o fails, more room at those
    boundary vertices (outline_pair_rows); with `hold`, where 9* fails at a molecule with
    theta != 0, that molecule is held at theta = 0 next time, so that edge splitting can divide
    it into parallel strips (without, splitting divides it on its apex arcs). Returns
    (theta, translation) of the last round that had a translation, or None; appends True to
    `seen` when some round had such a molecule (holding would change the result). memo: the
    LP results of earlier rounds and passes (_Memo), reused where they would repeat."""
    memo = _Memo() if memo is None else memo
    result = None
    flat = np.zeros(0, dtype=np.int64)
    tilted = np.zeros(0, dtype=np.int64)  # the molecules condition (9*) tilted in the last round
    ts = None
    for n in range(rounds):
        # an optimal theta that meets the grown room stays optimal (only outline rows changed),
        # so that round would give the same theta and translation: it is not solved again
        if ts is None or len(tilted) or not _meets_outline_rows(mm, ts.theta, room):
            try:
                ts = memo.theta(mm, opts, target, room, flat)
            except DesignError:
                if n > 0:
                    return result  # that much is impossible: keep the last layout
                # not even the first room: drop the outline rows (9o is then checked afterwards)
                room[:] = -4 * np.pi  # never binding
                ts = memo.theta(mm, opts, target, room, None)
            ts, tr = memo.translation(mm, opts, ts, delta)
            if tr.status != 0:
                return result
            result = (ts.theta, tr)
            if mm.surface_area / tr.side**2 < MIN_EFFICIENCY:
                return result  # absurdly large already: map_lp remaps (fail fast, no more rounds)
            phi = delaunay_side_angles(mm, tr.corners)[0]
            bad, _ = outline_failures(mm, tr.corners, phi)
            tilted = condition_9_failures(mm, ts.theta, tr.w, tr.corners, phi=phi) if opts.split else np.zeros(0, int)
            tilted = tilted[np.abs(ts.theta[tilted]) >= SMALL_THETA]
            if len(tilted) and seen is not None:
                seen.append(True)
            if not hold:
                tilted = tilted[:0]
        grow_room = len(bad) > 0 and room[bad].min() < MAX_OUTLINE_ROOM
        if grow_room:
            room[bad] = np.minimum(np.maximum(room[bad], 0.0) + ROOM_STEP, MAX_OUTLINE_ROOM)
        if not grow_room and len(tilted) == 0:
            break
        flat = np.union1d(flat, tilted)
    return result


class _Memo:
    """LP results of one solve, reused when a later round or pass would solve the same LP: the
    rotation LP by its inputs (target, room, held molecules), the translation by its theta (a
    remapping attempt or the held pass often comes back to a theta seen before)."""

    def __init__(self) -> None:
        self._theta: dict[bytes, object] = {}
        self._translations: list[tuple[np.ndarray, object]] = []

    def theta(self, mm: MoleculeMesh, opts: SolveOptions, target: np.ndarray, room: np.ndarray,
              flat: np.ndarray | None):
        key = b"|".join([np.asarray(target, float).tobytes(), np.asarray(room, float).tobytes(),
                         b"" if flat is None else np.asarray(flat, np.int64).tobytes()])
        if key not in self._theta:
            try:
                self._theta[key] = solve_theta(mm, opts.margin_fraction, opts.margin_cap, target=target,
                                               outline_room=room, flat=flat)
            except DesignError as exc:
                self._theta[key] = exc
        got = self._theta[key]
        if isinstance(got, DesignError):
            raise got
        return got

    def translation(self, mm: MoleculeMesh, opts: SolveOptions, ts, delta: float):
        """(ts, translation): the theta of an earlier translation when it is the same to 1e-13."""
        for theta, tr in self._translations:
            if np.abs(theta - ts.theta).max() <= 1e-13:
                return replace(ts, theta=theta), tr
        tr = _translate(mm, ts.theta, delta, opts.refine_room)
        self._translations.append((ts.theta, tr))
        return ts, tr


def _meets_outline_rows(mm: MoleculeMesh, theta: np.ndarray, room: np.ndarray) -> bool:
    """theta satisfies the outline rows (outline_pair_rows) with this room."""
    R, r = outline_pair_rows(mm, room)
    return bool((R @ theta <= r + 1e-12).all())


def map_lp(mm: MoleculeMesh, opts: SolveOptions, hold: bool = True, memo: _Memo | None = None) -> Mapping:
    """Rotation LP then translation LP. Remapping (with a bisection towards the even theta, for
    compactness) when the translation has no solution, or only one whose sheet is absurdly
    large (efficiency below MIN_EFFICIENCY). hold: see _attempt."""
    delta = opts.min_width * mm.mean_edge_length
    ref = least_squares_theta(mm)
    room = np.full(mm.n_vert, OUTLINE_ROOM)
    seen: list = []
    memo = _Memo() if memo is None else memo
    first = _attempt(mm, opts, ref, delta, room, hold=hold, seen=seen, memo=memo)
    efficiency = lambda tr: mm.surface_area / tr.side**2
    if first is not None and efficiency(first[1]) >= MIN_EFFICIENCY:
        theta, tr = first
        return Mapping(mm, theta, tr.w, tr.corners, tr.side, False, 0.0, tilted_9=bool(seen))
    target = remap_target(mm, ref)
    best = None if first is None else (0.0, *first)
    lo, hi = 0.0, 1.0
    for lam in [1.0] + [None] * opts.remap_steps:
        if lam is None:
            lam = 0.5 * (lo + hi)
        got = _attempt(mm, opts, (1 - lam) * ref + lam * target, delta, room.copy(), hold=hold, seen=seen, memo=memo)
        if got is not None and efficiency(got[1]) >= MIN_EFFICIENCY:
            hi = lam
        else:
            lo = lam
        if got is not None and (best is None or got[1].side < best[2].side):
            best = (lam, *got)
        if lam == 1.0 and got is None:
            break
    if best is None:
        raise DesignError("no translation satisfies conditions (2), (5), (7) even after remapping; "
                          + _what_to_change(mm))
    lam, theta, tr = best
    return Mapping(mm, theta, tr.w, tr.corners, tr.side, lam > 0, lam, tilted_9=bool(seen))


def _worst_vertex(mm: MoleculeMesh) -> str | None:
    """The interior vertex with the largest |Gauss area| (the first of those that tie: mesh.ties):
    where a cut helps most; None where no interior vertex is curved (a flat disk: no cut helps)."""
    g = rounded(np.abs(mm.gauss_area), TIE)
    g[mm.vertex_boundary] = -1
    v = int(np.argmax(g))
    return f"vertex {int(mm.disk.vertex_origin[v])}" if g[v] > 0 else None


def _what_to_change(mm: MoleculeMesh, outline: tuple[np.ndarray, np.ndarray] | None = None) -> str:
    """The end of a refusal: what to change. outline: where (9o) fails (outline_failures). Where
    that is on the surface's own edge (not only on the cut), the edge has too few vertices to
    give the outline room: with every boundary molecule at least the width margin wide, (9o) at
    a triangle's corners, or a square's of two triangles, asks more turn of the tucks than the
    other corners can give; split 3 x 3 (more vertices along the edge) they design. A flat piece
    whose layout fails elsewhere (no interior vertex is curved, so no cut helps) is told to split
    its faces too."""
    from ..mesh.topology import Topology

    advice = []
    surface_edge = Topology(mm.disk.mesh).boundary_vertex_mask  # the mesh's own edge, not the cut
    if outline is not None and len(outline[0]):
        at = np.asarray(mm.disk.vertex_origin)[outline[0]]
        on_edge = surface_edge[at]
        if on_edge.any():
            worst_at = int(at[on_edge][np.argmax(outline[1][on_edge])])
            advice.append(f"the sheet's outline has too little room at mesh vertex {worst_at} on the surface's "
                          "edge: split the faces (--subdivide 3, or more, or auto) for more vertices along the edge")
    worst = _worst_vertex(mm)
    if worst is None and not advice and surface_edge.any():
        # a flat piece (no cut helps): its edge has too few vertices for the outline, as a flat
        # 3 x 2 grid of 12 triangles whose every root fails (split 2 x 2, it lays out at 0.43)
        advice.append("the piece is flat, and its edge may have too few vertices to give the sheet's outline "
                      "room: split the faces (--subdivide 2, or more, or auto) for more vertices along the edge")
    advice.append(f"add a cut through {worst} or choose another root face (--root)" if worst
                  else "choose another root face (--root)")
    return ", or ".join(advice)


def outline_points(mm: MoleculeMesh, corners: np.ndarray) -> np.ndarray:
    """The sheet outline, counter-clockwise: for each boundary vertex in boundary order, its
    copies in the digon entering it and in the digon leaving it (duplicates dropped)."""
    bmol = np.flatnonzero(mm.mol_kind == KIND_BOUNDARY)
    nxt = dict(zip(mm.mol_p[bmol, 0].tolist(), bmol.tolist()))  # digon entering v -> bmol at v
    out_digon = dict(zip(bmol.tolist(), mm.mol_p[bmol, 1].tolist()))
    m = int(bmol[0])
    pts = []
    for _ in range(len(bmol)):
        pts.append(corners[mm.mol_ci[m, 0]])
        pts.append(corners[mm.mol_ci[m, 1]])
        m = nxt[out_digon[m]]
    pts = np.array(pts)
    keep = np.linalg.norm(pts - np.roll(pts, 1, axis=0), axis=1) > 1e-12 * mm.mean_edge_length
    return pts[keep] if keep.any() else pts[:1]


def smallest_square(points: np.ndarray) -> tuple[float, float]:
    """(side, angle): the smallest square containing the points, turned by -angle to be
    axis-aligned. Coarse search over [0, pi/2) then golden-section refinement."""
    def side(a: float) -> float:
        c, s = np.cos(a), np.sin(a)
        x = points[:, 0] * c + points[:, 1] * s
        y = -points[:, 0] * s + points[:, 1] * c
        return max(x.max() - x.min(), y.max() - y.min())

    grid = np.linspace(0, np.pi / 2, 181, endpoint=False)
    vals = [side(a) for a in grid]
    k = int(np.argmin(vals))
    lo, hi = grid[k] - np.pi / 360, grid[k] + np.pi / 360
    g = (np.sqrt(5) - 1) / 2
    for _ in range(40):
        a, b = hi - g * (hi - lo), lo + g * (hi - lo)
        if side(a) < side(b):
            hi = b
        else:
            lo = a
    best = 0.5 * (lo + hi)
    return (side(best), best) if side(best) <= vals[k] else (vals[k], grid[k])


def build_layout(mp: Mapping, disk: Disk, report: dict) -> Layout:
    """Fill the Layout contract from a solved mapping (coordinates already final)."""
    mm, corners, theta, w = mp.mm, mp.corners, mp.theta, mp.w
    cs = mm.corner_start
    polygons = [
        PlacedPolygon(kind=mm.poly_kind[p], element=int(mm.poly_element[p]),
                      corners=tuple(int(v) for v in mm.poly_corners[p]),
                      coords=corners[cs[p]:cs[p + 1]].copy(),
                      on_outline=mm.poly_kind[p] == "digon" and bool(mm.poly_on_outline[p]))
        for p in range(mm.n_poly)
    ]
    w_other = w + 2 * mm.mol_len * np.sin(0.5 * theta)
    edge_molecules = []
    for m in range(mm.n_mol):
        ci0, ci1 = mm.mol_ci[m]
        boundary = mm.mol_kind[m] == KIND_BOUNDARY
        if boundary:
            quad = corners[[ci0, ci0, ci1, ci1]]
        else:
            cj0, cj1 = mm.mol_cj[m]
            quad = corners[[ci0, cj0, cj1, ci1]]
        edge_molecules.append(EdgeMolecule(
            i=int(mm.mol_i[m]), j=int(mm.mol_j[m]), edge=int(mm.mol_edge[m]),
            polygons=(int(mm.mol_p[m, 0]), int(mm.mol_p[m, 1])), theta=float(theta[m]),
            w_ij=float(w[m]), w_ji=float("nan") if boundary else float(w_other[m]),
            corners=quad.copy()))
    vertex_molecules = []
    origin = np.asarray(disk.vertex_origin)
    for v in range(mm.n_vert):
        sl = slice(mm.fan_start[v], mm.fan_start[v + 1])
        fc = mm.fan_corner[sl]
        vertex_molecules.append(VertexMolecule(
            vertex=int(origin[v]), disk_vertex=v, corners=corners[fc].copy(),
            corner_polygons=tuple(int(p) for p in mm.corner_poly[fc]),
            molecules=tuple(int(m) for m in mm.fan_mol[sl])))
    return Layout(disk=disk, polygons=polygons, edge_molecules=edge_molecules,
                  vertex_molecules=vertex_molecules, outline=outline_points(mm, corners),
                  report=report)


def rotation_margin(disk: Disk, mm: MoleculeMesh | None = None) -> float:
    """How much room the rotation step has on this disk: the smallest slack of (6) and of the
    upper side of (8) under the even spread of (1) (rotation.least_squares_theta), no LP. A cut
    that leaves a vertex-tucking corner near pi there forces large tucks; the cut search tries
    the disks with the most room first. mm: the disk's molecule mesh if already built."""
    mm = build_molecules(disk, "concave") if mm is None else mm
    return rounded_value(upper_margin(mm, least_squares_theta(mm)))  # compared between cuts: mesh.ties


_PROXIES: list[tuple[object, TuckProxy]] = []  # the last few tuck proxies built, by mesh
_PROXY_CACHE_SIZE = 4


def mesh_tuck_proxy(mesh) -> TuckProxy:
    """The tuck proxy of `mesh` (tuck_proxy.tuck_proxy, tucks behind the surface), built once per
    mesh object: the cut search solves several disks of one mesh. (Tucks on the other side of a
    surface with a boundary are the design of the mesh with its orientation reversed:
    design.flipped_tucks.)"""
    for known, proxy in _PROXIES:
        if known is mesh:
            return proxy
    proxy = tuck_proxy(mesh)
    _PROXIES.append((mesh, proxy))
    del _PROXIES[:-_PROXY_CACHE_SIZE]
    return proxy


def solve(disk: Disk, method: str = "lp", molecules: MoleculeMesh | None = None, **options) -> Layout:
    """Solve the molecule mesh of `disk` (Sections 5-7) and return the Layout (mesh units).

    Options: see SolveOptions (triangulate, min_width, margin_fraction, margin_cap, remap_steps,
    split, hold). molecules: build_molecules(disk) (triangulate="concave") if the caller has it.
    Raises DesignError when no layout satisfying the conditions is found."""
    if method not in ("lp", "paper"):
        raise UserError(f"unknown solve method {method!r}; use 'lp' or 'paper'")
    unknown = set(options) - set(SolveOptions.__dataclass_fields__)
    if unknown:
        raise UserError(f"unknown solve option(s) {', '.join(sorted(unknown))}")
    opts = SolveOptions(method=method, **options)
    try:
        return _solve(disk, opts, molecules if molecules is not None and molecules.disk is disk
                      and opts.triangulate == "concave" else None)
    except DesignError as first:
        # quads and other convex polygons have fewer degrees of freedom than triangles: when
        # they leave no valid layout, try again with every polygon triangulated (Section 5.2)
        if opts.triangulate == "all" or all(len(f) == 3 for f in disk.faces):
            raise
        try:
            layout = _solve(disk, replace(opts, triangulate="all"))
        except DesignError as second:
            second.hold_would_change = (getattr(first, "hold_would_change", False)
                                        or getattr(second, "hold_would_change", False))
            raise
        layout.report["triangulated"] = "all (no layout with the polygons kept whole)"
        return layout


def _solve(disk: Disk, opts: SolveOptions, mm: MoleculeMesh | None = None) -> Layout:
    """solve() with one triangulation: the corners' conditions, the mapping passes, the splits for
    the tucks, the conditions on the tuck proxy, the sheet turned; mm: the molecules, if built."""
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    mm = build_molecules(disk, opts.triangulate) if mm is None else mm
    timings["preprocess"] = time.perf_counter() - t0
    t_proxy = time.perf_counter()
    proxy = mesh_tuck_proxy(disk.mesh)
    _check_corners(corner_conditions(mm, proxy))
    timings["tuck_proxy"] = time.perf_counter() - t_proxy
    passes = _Passes.run(mm, opts, timings)
    if passes.best is None:
        bad, mp, conditions = passes.bad, passes.last, passes.conditions
        detail = "; ".join(f"({k}) at {conditions[k]['where']} (slack {conditions[k]['min_slack']:.3g})"
                           for k in bad)
        outline = outline_failures(mp.mm, mp.corners) if "9o" in bad else None
        error = DesignError(f"no valid layout: conditions fail: {detail}; {_what_to_change(mp.mm, outline)}")
        error.hold_would_change = bool(passes.hold_changes)  # a pass with hold=True might succeed
        raise error
    mp, conditions, n_split, (side, angle) = _split_for_the_tucks(passes.best, opts, proxy, mm.mean_edge_length)
    t3 = time.perf_counter()
    conditions.update(tuck_conditions(mp.mm, mp.theta, mp.w, mp.corners, proxy))
    timings["tuck_proxy"] += time.perf_counter() - t3
    # turn the sheet so that its smallest containing square is axis-aligned
    c, s = np.cos(-angle), np.sin(-angle)
    mp.corners = mp.corners @ np.array([[c, -s], [s, c]]).T
    timings["total"] = time.perf_counter() - t0
    report = _report(disk, opts, mp, conditions, n_split, side, passes.hold_changes, proxy)
    report["timings"] = timings
    return build_layout(mp, disk, report)


def _check_corners(corners_3d: dict) -> None:
    """DesignError where (13) or (14) fails: they depend on the polygons alone, so no LP helps."""
    for key in ("13", "14"):
        entry = corners_3d[key]
        if entry["violations"]:
            raise DesignError(
                f"condition ({key}) fails at {entry['where']} (slack {entry['min_slack']:.3g}): the tuck "
                f"proxy's joint axis there leaves no room to tuck that corner; triangulate the face "
                f"(a concave corner) or cut through that vertex")


@dataclass
class _Passes:
    """The mapping passes of a solve (_Passes.run): the best valid one (mapping, conditions,
    splits, (square side, angle)) or None, and the last pass's mapping, conditions and failures
    (the refusal's), and whether holding tilted molecules could change the sheet."""

    best: tuple | None
    last: Mapping
    conditions: dict
    bad: list[str]
    hold_changes: bool

    @staticmethod
    def run(mm: MoleculeMesh, opts: SolveOptions, timings: dict[str, float]) -> "_Passes":
        """Ours: first theta as the rotation LP gives it, split on the apex arcs where 9* fails;
        if 9* failed at a tilted molecule on the way, or a condition is left failing, again with
        such molecules held at theta = 0 (rectangles, split into parallel strips): either can give
        the smaller sheet (bump 0.34 held vs 0.30; a bunny cut 0.08 held vs 0.14); the smaller
        wins. The paper's method makes one pass. Adds to timings' mapping and splitting."""
        timings["mapping"] = timings["splitting"] = 0.0
        best = None
        passes = (False, True) if opts.hold is None else (opts.hold,)
        memo = _Memo()  # the held pass starts with the same LPs as the first
        hold_changes = False
        for hold in ((None,) if opts.method == "paper" else passes):
            t1 = time.perf_counter()
            if opts.method == "paper":
                from .paper_method import map_paper

                mp = map_paper(mm, opts)
            else:
                mp = map_lp(mm, opts, hold=hold, memo=memo)
            t2 = time.perf_counter()
            timings["mapping"] += t2 - t1
            conditions = evaluate(mp.mm, mp.theta, mp.w, mp.corners)
            n_split = 0
            # splitting mends only (9*) (it adds corners, so the angles over outline sides, 9o,
            # can only grow): with anything else failing the layout is refused as it is
            if opts.split and failing(conditions) == ["9*"]:
                mp, n_split, before = fix_condition_9(mp, before=conditions["19"])
                conditions = evaluate(mp.mm, mp.theta, mp.w, mp.corners)
                if before is not None:  # the arcs of the split molecules were checked before splitting
                    conditions["19"] = before
            timings["splitting"] += time.perf_counter() - t2
            bad = failing(conditions)
            if not bad:
                square = smallest_square(outline_points(mp.mm, mp.corners))
                if best is None or square[0] < best[3][0]:
                    best = (mp, conditions, n_split, square)
            hold_changes = hold_changes or (hold is False and mp.tilted_9)
            if not mp.tilted_9:
                break  # holding would change nothing
        return _Passes(best, mp, conditions, bad, hold_changes)


def _split_for_the_tucks(best: tuple, opts: SolveOptions, proxy: TuckProxy, mean_edge: float) -> tuple:
    """The best pass with its edge molecules split where opts ask for (11) and (10) to hold, each
    kept only where the layout stays valid (the pieces at least opts.min_width x mean_edge, the
    unsplit molecules' mean edge, wide): (mapping, conditions, splits, (square side, angle))."""
    mp, conditions, n_split, (side, angle) = best
    # (11) before (10): the pieces of (11)'s split change the angles (10) depends on
    delta = opts.min_width * mean_edge
    for wanted, fix in ((opts.split_11, lambda layout: fix_condition_11(layout, proxy, delta)),
                        (opts.split_10, lambda layout: fix_condition_10(layout, proxy))):
        if not wanted:
            continue
        split, n = fix(mp)
        if n:
            after = evaluate(split.mm, split.theta, split.w, split.corners)
            if not failing(after):
                after["19"] = conditions["19"]
                mp, conditions, n_split = split, after, n_split + n
    if mp is not best[0]:  # split (where its widths were solved again, the outline moved)
        side, angle = smallest_square(outline_points(mp.mm, mp.corners))
    return mp, conditions, n_split, (side, angle)


def _report(disk: Disk, opts: SolveOptions, mp: Mapping, conditions: dict, n_split: int, side: float,
            hold_changes: bool, proxy: TuckProxy) -> dict:
    """The layout's report (without its timings)."""
    area = mp.mm.surface_area
    return {
        "method": opts.method,
        "triangulated": opts.triangulate,
        "conditions": conditions,
        "counts": {
            "faces": len(disk.faces),
            "surface_polygons": int(sum(k == "surface" for k in mp.mm.poly_kind)),
            "edge_tucking": int((mp.mm.mol_kind != KIND_BOUNDARY).sum()),
            "boundary_molecules": int((mp.mm.mol_kind == KIND_BOUNDARY).sum()),
            "vertex_tucking": mp.mm.n_vert,
            "splits": n_split,
        },
        "square_side": float(side),
        "surface_area": float(area),
        "efficiency": rounded_value(float(area / side**2)),  # compared between layouts: ties as in mesh.ties
        "min_width": opts.min_width * mp.mm.mean_edge_length,
        "remapped": mp.remapped,
        "remap_blend": mp.remap_blend,
        "hold_would_change": bool(hold_changes),  # a pass with hold=True could give another sheet
        "descent_steps": list(mp.iterations),
        "tuck_proxy": {
            "side": "flipped (along the outward normals)" if proxy.flip else "behind the surface",
            "offset": proxy.offset,
            "trim_rounds": proxy.trim_rounds,
            "min_depth": float(proxy.depth[proxy.depth > 0].min()) if (proxy.depth > 0).any() else 0.0,
            # sine of the smallest angle between a joint axis and the plane of a face at its
            # vertex; negative where no direction is behind every face (a wild saddle)
            "min_margin": float(proxy.margin[proxy.depth > 0].min()) if (proxy.depth > 0).any() else 0.0,
        },
    }


"""Making conditions (9*), (10) and (11) hold by edge splitting (Section 7).

Place in the pipeline: `solve` calls `fix_condition_9` when the evaluated layout violates (9),
and with split_11 and split_10 (design --fold exact) `fix_condition_11`, then
`fix_condition_10`, on the layout it returns ((10) after (11): the pieces of (11)'s split change
the Delaunay angles (10) depends on, and (10)'s pieces are narrower still).

(9*) fails where an edge-tucking molecule is wide for its length and the Delaunay triangles of
the neighbouring vertex-tucking molecules are obtuse over it. The molecule is split (Section 7.1): k - 1 digons are inserted between its
two polygons, on the arcs about the trapezoid's apex (parallel copies for theta = 0), giving k
isosceles trapezoids with angle theta / k and widths w sin(theta / 2k) / sin(theta / 2). Splitting
is local: no polygon moves. A rectangle (theta = 0) splits into parallel copies; a tilted molecule
puts the digon corners at its wide end on an arc bulging into that vertex molecule, which is then
dented there (the paper accepts this under (19)): conditions.py checks only the upper side of (8)
at those corners, and the crease stage (voronoi.py) and the verifier accept dents exactly there.

Splitting alone moves no polygon, so a split that spoils the layout is left out, and with it
the narrower pieces (11) needs. Where that leaves (11) far short, fix_condition_11 splits every
molecule that needs it and solves the widths again (the translation LP on the split molecule
mesh, theta kept, each width bounded by (11)): the polygons move, the pieces keep (11), and the
sheet is often smaller (the paper's (19) in the translation step serves the same end).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .conditions import arc_clearance, axis_room, delaunay_side_angles, evaluate, failing, outline_failures, tuck_sides
from .molecules import KIND_BOUNDARY, MoleculeMesh
from .translation import place_rotations, solve_translation, width_lower_bounds
from .tuck_proxy import TuckProxy, tuck_angle_slack, tuck_width_slack

# below this |theta| a molecule is a rectangle: its split leaves every vertex molecule convex, so
# solve first holds tilted molecules that fail (9*) at theta = 0 (see solve._attempt)
SMALL_THETA = 1e-9
MAX_PARTS_10 = 8  # an edge molecule is split into at most this many for (10)
MAX_PARTS_11 = 32  # and into at most this many for (11)
# where the molecules whose split keeps the layout valid leave (11) short by more than this many
# mean edge lengths, the widths are solved again with all of them split (fix_condition_11; the
# examples' layouts fold with (11) short by 0.25-0.41, a 12-sided cylinder's failed with 1.9-3.1)
WIDEN_SLACK = 1.0


def condition_9_failures(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray,
                         corners: np.ndarray, tol: float = 1e-9, phi: np.ndarray | None = None) -> np.ndarray:
    """Molecules whose axis the neighbouring Voronoi vertices overrun (condition 9*); phi:
    delaunay_side_angles' apex angles, where the caller has them."""
    phi = delaunay_side_angles(mm, corners)[0] if phi is None else phi
    room = axis_room(mm, theta, w, phi)
    return np.flatnonzero(room < -tol * mm.mean_edge_length)


def split_molecules(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, corners: np.ndarray,
                    parts: dict[int, int], memo: dict | None = None):
    """Split molecule m into parts[m] molecules (Section 7.1). Returns the new molecule mesh
    and its theta, w, placed corners, and for every new molecule the molecule it is part of
    (the old molecule m becomes the part next to p0; the others are appended in order, and so
    are the k - 1 digons between the parts, their corners at i and j, and the parts' fan
    entries: at i after m's in order, at j before it in reverse). All at once on the arrays.
    memo: a dict the caller keeps for one layout (mm, theta, w, corners) across calls, where the
    digons' corners placed for each molecule and count of parts are kept (fix_condition_10 and
    _split_where_valid split the same molecules again and again)."""
    memo = {} if memo is None else memo
    split = [(m, k) for m, k in sorted(parts.items()) if k >= 2]
    n_mol, n_poly, n_corner = mm.n_mol, len(mm.poly_kind), len(mm.corner_vertex)
    ms = np.array([m for m, _ in split], dtype=np.int64)
    ks = np.array([k for _, k in split], dtype=np.int64)
    extra = ks - 1
    K = int(extra.sum())
    first_new = np.cumsum(extra) - extra  # each split molecule's first digon (and new part), counted from 0
    owner = np.repeat(ms, extra)  # the molecule of each digon and new part, in order
    i_of, j_of = mm.mol_i[owner], mm.mol_j[owner]
    digon = n_poly + np.arange(K)  # the digons' polygons
    new_part = n_mol + np.arange(K)  # the new parts' molecules
    at_i = n_corner + 2 * np.arange(K)  # each digon's corner at i (at j: the next)
    placed, w_sub = [], np.empty(len(split))
    for q, (m, k) in enumerate(split):
        if (m, k) not in memo:
            memo[m, k] = _digons(corners[mm.mol_ci[m, 0]], corners[mm.mol_ci[m, 1]], corners[mm.mol_cj[m, 0]],
                                 float(theta[m]), float(w[m]), k)
        these, w_sub[q] = memo[m, k]
        placed += these
    ell = mm.mol_len[owner]
    uv = np.zeros((2 * K, 2))
    uv[1::2, 0] = ell
    # every part of every split molecule: t = 0 .. k - 1 of molecule m (t = 0 is m itself)
    part_of = np.repeat(np.arange(len(split)), ks)
    t = np.arange(int(ks.sum())) - np.repeat(np.cumsum(ks) - ks, ks)
    k_of, m_of, base = ks[part_of], ms[part_of], first_new[part_of]
    sub = np.where(t == 0, m_of, n_mol + base + t - 1)
    below = base + np.maximum(t - 1, 0)  # the digon before part t (t >= 1)
    above = base + np.minimum(t, k_of - 2)  # the digon after part t (t <= k - 2)
    first, last = t == 0, t == k_of - 1
    mol_p = np.concatenate([mm.mol_p, np.zeros((K, 2), dtype=mm.mol_p.dtype)])
    mol_ci, mol_cj = (np.concatenate([a, np.zeros((K, 2), dtype=a.dtype)]) for a in (mm.mol_ci, mm.mol_cj))
    mol_leg = np.concatenate([mm.mol_leg, np.zeros((K, 2))])
    lo_p = np.where(first, mm.mol_p[m_of, 0], digon[below])
    hi_p = np.where(last, mm.mol_p[m_of, 1], digon[above])
    lo_i = np.where(first, mm.mol_ci[m_of, 0], at_i[below])
    hi_i = np.where(last, mm.mol_ci[m_of, 1], at_i[above])
    lo_j = np.where(first, mm.mol_cj[m_of, 0], at_i[below] + 1)
    hi_j = np.where(last, mm.mol_cj[m_of, 1], at_i[above] + 1)
    leg_lo, leg_hi = np.where(first, mm.mol_leg[m_of, 0], 0.0), np.where(last, mm.mol_leg[m_of, 1], 0.0)
    # every part's row, m's own among them
    mol_p[sub] = np.column_stack([lo_p, hi_p])
    mol_ci[sub] = np.column_stack([lo_i, hi_i])
    mol_cj[sub] = np.column_stack([lo_j, hi_j])
    mol_leg[sub] = np.column_stack([leg_lo, leg_hi])
    theta_new = np.concatenate([theta, np.zeros(K)])
    w_new = np.concatenate([w, np.zeros(K)])
    theta_new[sub] = theta[m_of] / k_of
    w_new[sub] = w_sub[part_of]
    # fans: the entry of m at i grows into m's parts in order, at j into them in reverse
    entry_key = mm.fan_vertex * n_mol + mm.fan_mol
    order = np.argsort(entry_key, kind="stable")
    e_i = order[np.searchsorted(entry_key[order], mm.mol_i[ms] * n_mol + ms)]
    e_j = order[np.searchsorted(entry_key[order], mm.mol_j[ms] * n_mol + ms)]
    counts = np.ones(len(mm.fan_corner), dtype=np.int64)
    counts[e_i] += extra
    counts[e_j] += extra
    fan_corner, fan_alpha, fan_mol, fan_sign = (np.repeat(a, counts) for a in
                                                (mm.fan_corner, mm.fan_alpha, mm.fan_mol, mm.fan_sign))
    block = np.cumsum(counts) - counts  # where each old entry's block starts
    s = np.arange(K) - np.repeat(first_new, extra) + 1  # 1 .. k - 1 for each digon of its molecule
    bi = np.repeat(block[e_i], extra) + s  # at i: digon s after the entry
    fan_corner[bi], fan_alpha[bi], fan_mol[bi] = at_i, 0.0, new_part
    bj = block[e_j]
    fan_mol[bj] = n_mol + first_new + extra - 1  # the entry at j now is the last part's
    kk = np.repeat(ks, extra)
    pos = np.repeat(bj, extra) + 1 + (kk - 1 - s)  # digon s comes (k - 1 - s)th after it
    fan_corner[pos], fan_alpha[pos] = at_i + 1, 0.0
    fan_mol[pos] = np.where(s == 1, owner, n_mol + np.repeat(first_new, extra) + s - 2)
    sizes = np.diff(mm.fan_start).astype(np.int64)
    np.add.at(sizes, mm.mol_i[ms], extra)
    np.add.at(sizes, mm.mol_j[ms], extra)
    new_mm = replace(
        mm,
        poly_kind=list(mm.poly_kind) + ["digon"] * K,
        poly_element=np.concatenate([mm.poly_element, mm.mol_edge[owner]]).astype(np.int64),
        poly_corners=list(mm.poly_corners) + list(zip(i_of.tolist(), j_of.tolist())),
        poly_uv=list(mm.poly_uv) + [np.array([[0.0, 0.0], [e, 0.0]]) for e in ell.tolist()],
        corner_start=np.concatenate([mm.corner_start, mm.corner_start[-1] + 2 * np.arange(1, K + 1)]).astype(np.int64),
        corner_vertex=np.concatenate([mm.corner_vertex, np.column_stack([i_of, j_of]).ravel()]).astype(np.int64),
        corner_poly=np.concatenate([mm.corner_poly, np.repeat(digon, 2)]).astype(np.int64),
        corner_uv=np.concatenate([mm.corner_uv, uv]),
        mol_kind=np.concatenate([mm.mol_kind, mm.mol_kind[owner]]).astype(np.int64),
        mol_i=np.concatenate([mm.mol_i, i_of]).astype(np.int64),
        mol_j=np.concatenate([mm.mol_j, j_of]).astype(np.int64),
        mol_edge=np.concatenate([mm.mol_edge, mm.mol_edge[owner]]).astype(np.int64),
        mol_p=mol_p.astype(np.int64), mol_ci=mol_ci.astype(np.int64), mol_cj=mol_cj.astype(np.int64),
        mol_len=np.concatenate([mm.mol_len, ell]).astype(float),
        mol_leg=mol_leg,
        fan_start=np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
        fan_corner=fan_corner.astype(np.int64), fan_alpha=fan_alpha.astype(float),
        fan_mol=fan_mol.astype(np.int64), fan_sign=fan_sign.astype(float),
        poly_on_outline=np.concatenate([mm.poly_on_outline, np.zeros(K, dtype=bool)]),
    )
    origin = np.concatenate([np.arange(n_mol), owner])
    return new_mm, theta_new, w_new, np.concatenate([corners] + placed), origin


def _digons(A0: np.ndarray, A1: np.ndarray, B0: np.ndarray, th: float, w: float, k: int) -> tuple[list, float]:
    """The corners (at i, at j) of the k - 1 digons that split a molecule with corners A0, A1 at i
    and B0 at j, angle th and width w into k parts (Section 7.1: on the arcs about its apex,
    parallel copies for th = 0), and the parts' width at i."""
    if abs(th) < 1e-9:
        shift = (A1 - A0) / k
        return [np.array([A0 + s * shift, B0 + s * shift]) for s in range(1, k)], w / k
    c, s_ = np.cos(th), np.sin(th)
    R = np.array([[c, -s_], [s_, c]])
    apex = np.linalg.solve(np.eye(2) - R, A1 - R @ A0)
    placed = []
    for s in range(1, k):
        a = th * s / k
        Rs = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        placed.append(np.array([apex + Rs @ (A0 - apex), apex + Rs @ (B0 - apex)]))
    return placed, w * np.sin(th / (2 * k)) / np.sin(th / 2)


def fix_condition_9(mp, max_parts: int = 64, before: dict | None = None):
    """Split until (9*) holds or splitting cannot help. Returns (mapping, number of molecules
    split, the (19) report entry taken before splitting, or None without splits). before: that
    entry, if the caller has evaluated the unsplit layout already."""
    base = (mp.mm, mp.theta, mp.w, mp.corners)
    bad = condition_9_failures(*base[:1], mp.theta, mp.w, mp.corners)
    if len(bad) == 0:
        return mp, 0, None
    if before is None:
        before = evaluate(*base)["19"]
    parts: dict[int, int] = {}
    result = base
    memo: dict = {}  # split_molecules' digons of this layout
    while True:
        grow = [int(m) for m in bad]
        if not grow or any(parts.get(m, 1) * 2 > max_parts for m in grow):
            break
        for m in grow:
            parts[m] = parts.get(m, 1) * 2
        mm, theta, w, corners, origin = split_molecules(*base, parts, memo)
        result = (mm, theta, w, corners)
        still = condition_9_failures(mm, theta, w, corners)
        if len(still) == 0:
            break
        bad = np.unique(origin[still])
    mm, theta, w, corners = result
    return replace(mp, mm=mm, theta=theta, w=w, corners=corners), len(parts), before


def condition_10_failures(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, corners: np.ndarray,
                          proxy: TuckProxy, tol: float = 1e-9) -> np.ndarray:
    """Edge molecules at one of whose ends the tuck angle condition (10) fails."""
    sides = tuck_sides(mm, theta, w, corners)
    origin = np.asarray(mm.disk.vertex_origin, dtype=np.int64)
    tau = proxy.tau_prime(origin[sides["v"]], origin[sides["other"]])
    slack = tuck_angle_slack(sides["phi"], sides["theta"], tau)
    return np.unique(mm.fan_mol[sides["ks"][slack < -tol]])


def fix_condition_10(mp, proxy: TuckProxy, max_parts: int = MAX_PARTS_10):
    """Split the edge molecules where the tuck angle condition (10) fails (Section 7.2: thinner
    molecules see their vertex molecules' sides under smaller Delaunay angles phi), doubling the
    parts until (10) holds there or a molecule would have more than max_parts. Molecules whose
    split makes (9o), (9*) or the arcs fail are left whole (_split_where_valid).
    Returns (mapping, number of molecules split)."""
    base = (mp.mm, mp.theta, mp.w, mp.corners)
    memo: dict = {}  # split_molecules' digons of this layout
    first = condition_10_failures(*base, proxy)

    def split(whole: np.ndarray) -> tuple[dict[int, int], tuple]:
        parts: dict[int, int] = {}
        result = base
        bad = first[~whole[first]]
        while len(bad):
            grow = [int(m) for m in bad if parts.get(int(m), 1) * 2 <= max_parts]
            if not grow:
                break
            for m in grow:
                parts[m] = parts.get(m, 1) * 2
            mm, theta, w, corners, origin = split_molecules(*base, parts, memo)
            result = (mm, theta, w, corners)
            bad = np.unique(origin[condition_10_failures(mm, theta, w, corners, proxy)])
            bad = bad[~whole[bad]]
        return parts, result

    split_mp, parts = _split_where_valid(mp, split, memo)
    return split_mp, len(parts)


def _split_where_valid(mp, split, memo: dict) -> tuple:
    """(mapping, the parts of each molecule split) of split(whole) -> (parts, (mm, theta, w, corners)),
    called again with molecules left whole (whole: True for them) until its layout fails (9o),
    (9*) and the arcs nowhere: of the split molecules at the disk vertices where it fails, those
    whose split alone makes it fail somewhere, or where none does (they fail together), all of
    them. memo: split_molecules' for the layout."""
    whole = np.zeros(mp.mm.n_mol, dtype=bool)  # molecules that stay whole
    sound = None  # whether the unsplit layout holds (9o), (9*) and the arcs
    while True:
        parts, result = split(whole)
        over = np.zeros(mp.mm.n_vert, dtype=bool)
        over[_spoiled_vertices(*result)] = True
        at = [m for m in parts if over[mp.mm.mol_i[m]] or over[mp.mm.mol_j[m]]]
        if not over.any() or not at:
            break
        if sound is None:
            sound = not len(_spoiled_vertices(mp.mm, mp.theta, mp.w, mp.corners))
        alone = _failing_alone(mp, parts, at, memo) if sound else at
        whole[alone or at] = True
    mm, theta, w, corners = result
    return replace(mp, mm=mm, theta=theta, w=w, corners=corners), parts


def _failing_alone(mp, parts: dict[int, int], at: list[int], memo: dict) -> list[int]:
    """The molecules of `at` whose split alone (into parts[m], the others whole) makes the layout
    `mp`, which holds (9o), (9*) and the arcs, fail one of them. A split changes those conditions
    only near the molecule: at its ends and at the vertices an edge molecule joins to them. So
    molecules whose neighbourhoods are apart are split together and tested at once, each by
    the failures in its own neighbourhood (the bunny's 38 single tests: 27)."""
    mm = mp.mm
    joined: list[set[int]] = [set() for _ in range(mm.n_vert)]
    inner = np.flatnonzero(mm.mol_j >= 0)
    for i, j in zip(mm.mol_i[inner].tolist(), mm.mol_j[inner].tolist()):
        joined[i].add(j)
        joined[j].add(i)

    def near(m: int) -> set[int]:
        ends = {int(v) for v in (mm.mol_i[m], mm.mol_j[m]) if v >= 0}
        return ends.union(*(joined[v] for v in ends))

    batches: list[tuple[list[int], set[int]]] = []  # (molecules, their neighbourhoods' vertices)
    for m in at:
        region = near(m)
        batch = next((b for b in batches if not b[1] & region), None)
        if batch is None:
            batches.append(([m], region))
        else:
            batch[0].append(m)
            batch[1].update(region)
    failing: set[int] = set()
    for members, _ in batches:
        split = split_molecules(mm, mp.theta, mp.w, mp.corners, {m: parts[m] for m in members}, memo)
        spoiled = set(_spoiled_vertices(*split[:4]).tolist())
        failing.update(m for m in members if spoiled & near(m))
    return [m for m in at if m in failing]


def _spoiled_vertices(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """The disk vertices where a split layout fails (9o), (9*) or the arcs condition (with
    repeats)."""
    phi = delaunay_side_angles(mm, corners)[0]
    crossed = condition_9_failures(mm, theta, w, corners, phi=phi)
    arcs, slack = arc_clearance(mm, corners)
    return np.concatenate([outline_failures(mm, corners, phi)[0], mm.mol_i[crossed], mm.mol_j[crossed],
                           arcs[slack < 0]]).astype(np.int64)


def condition_11_parts(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, proxy: TuckProxy,
                       max_parts: int = MAX_PARTS_11, tol: float = 1e-9) -> dict[int, int]:
    """For every edge molecule where the width condition (11) fails at one of its ends, the
    fewest parts k <= max_parts whose pieces (angle theta / k, widths w sin(theta / 2k) /
    sin(theta / 2) at i and that plus 2 l sin(theta / 2k) at j) satisfy it at both ends (or
    max_parts where none does). Every piece fits as k grows: its widths shrink like 1 / k."""
    edge = np.flatnonzero(mm.mol_kind != KIND_BOUNDARY)
    th = theta[edge]
    k = np.arange(1, max_parts + 1, dtype=float)[:, None]
    small = np.abs(th) < SMALL_THETA
    ratio = np.where(small, 1.0 / k, np.sin(th / (2 * k)) / np.where(small, 1.0, np.sin(th / 2)))
    fits = _piece_slack_11(mm, proxy, edge, th / k, w[edge] * ratio) >= -tol * mm.mean_edge_length
    need = np.where(fits.any(axis=0), fits.argmax(axis=0) + 1, max_parts)
    return {int(m): int(n) for m, n in zip(edge, need) if n > 1}


def fix_condition_11(mp, proxy: TuckProxy, delta: float, max_parts: int = MAX_PARTS_11):
    """Split the edge molecules where the width condition (11) fails into pieces narrow enough
    for the tuck proxy (Section 7.1: 'sufficiently narrow edge-tucking molecules, which satisfy
    (9) and (11)'). Molecules whose split makes (9o), (9*) or the arcs fail are left whole
    (_split_where_valid); where one of those left whole is short of (11) by more than
    WIDEN_SLACK mean edge lengths, the widths are solved again with every molecule split
    (_split_and_widen), and that layout is taken where it is valid. delta: the margin of (7), as
    the translation LP has it. Returns (mapping, number of molecules split)."""
    base = (mp.mm, mp.theta, mp.w, mp.corners)
    memo: dict = {}  # split_molecules' digons of this layout
    need = condition_11_parts(mp.mm, mp.theta, mp.w, proxy, max_parts)

    def split(whole: np.ndarray) -> tuple[dict[int, int], tuple]:
        parts = {m: k for m, k in need.items() if not whole[m]}
        return parts, (split_molecules(*base, parts, memo)[:4] if parts else base)

    kept, parts = _split_where_valid(mp, split, memo)
    whole = np.array([m for m in need if m not in parts], dtype=np.int64)
    if _width_slack_11(mp.mm, mp.theta, mp.w, proxy, whole).min(initial=0.0) >= -WIDEN_SLACK * mp.mm.mean_edge_length:
        return kept, len(parts)
    return _split_and_widen(mp, proxy, delta, need, memo) or (kept, len(parts))


def _width_slack_11(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, proxy: TuckProxy,
                    molecules: np.ndarray) -> np.ndarray:
    """(11)'s slack (tuck_width_slack, mesh units) of the given edge molecules at the end where
    it is smaller."""
    return _piece_slack_11(mm, proxy, molecules, theta[molecules], w[molecules])


def _piece_slack_11(mm: MoleculeMesh, proxy: TuckProxy, molecules: np.ndarray, th: np.ndarray,
                    w_i: np.ndarray) -> np.ndarray:
    """(11)'s slack at the end where it is smaller of a piece of each of the given edge molecules
    with angle th and width w_i at i (w_i + 2 l sin(th / 2) at j); th and w_i broadcast against
    the molecules (condition_11_parts: a row of pieces for each count of parts)."""
    origin = np.asarray(mm.disk.vertex_origin, dtype=np.int64)
    i, j = origin[mm.mol_i[molecules]], origin[mm.mol_j[molecules]]
    w_j = w_i + 2 * mm.mol_len[molecules] * np.sin(th / 2)
    return np.minimum(tuck_width_slack(w_i, proxy.tau_prime(i, j), th, proxy.depth[i]),
                      tuck_width_slack(w_j, proxy.tau_prime(j, i), -th, proxy.depth[j]))


def width_bounds_11(mm: MoleculeMesh, theta: np.ndarray, proxy: TuckProxy, delta: float) -> np.ndarray:
    """(M,) the widest w(i, j) each edge molecule can have with (11) holding at both of its ends
    (w(j, i) = w(i, j) + 2 l sin(theta / 2)); inf for the boundary molecules and where even the
    margin delta of (7) is too wide (there no width fits, and none is asked)."""
    edge = np.flatnonzero(mm.mol_kind != KIND_BOUNDARY)
    widest = _width_slack_11(mm, theta, np.zeros(mm.n_mol), proxy, edge)  # the slack of w = 0
    bounds = np.full(mm.n_mol, np.inf)
    bounds[edge] = np.where(widest >= width_lower_bounds(mm, theta, delta)[edge], widest, np.inf)
    return bounds


def _split_and_widen(mp, proxy: TuckProxy, delta: float, need: dict[int, int], memo: dict):
    """(mapping, number of molecules split) with every molecule of `need` split into its parts
    and the widths solved again for the split molecule mesh (theta kept: the translation LP,
    its widths bounded by (11), width_bounds_11), then split where (9*) fails (fix_condition_9);
    None where that LP has no solution or the layout fails a required condition. Splitting
    only the molecules whose split keeps the widths valid can leave whole the very molecules
    (11) needs split (a 12-sided cylinder's: 15 of 37, each split spoiling (9o) at its
    boundary vertex or pushing Voronoi vertices into its unsplit neighbours, (9*)); with all of
    them split and the widths solved again, (9o) and (11) hold (and the sheet is smaller)."""
    mm, theta = split_molecules(mp.mm, mp.theta, mp.w, mp.corners, need, memo)[:2]
    placement = place_rotations(mm, theta)
    solved = solve_translation(mm, theta, placement, delta, w_upper=width_bounds_11(mm, theta, proxy, delta))
    if solved.status != 0:
        return None
    widened = replace(mp, mm=mm, theta=theta, w=solved.w, corners=solved.corners, side=solved.side)
    widened, n_split, _ = fix_condition_9(widened)
    if failing(evaluate(widened.mm, widened.theta, widened.w, widened.corners)):
        return None
    return widened, len(need) + n_split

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
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .conditions import arc_clearance, axis_room, delaunay_side_angles, evaluate, outline_failures, tuck_sides
from .molecules import KIND_BOUNDARY, MoleculeMesh
from .tuck_proxy import TuckProxy, tuck_angle_slack, tuck_width_slack

# below this |theta| a molecule is a rectangle: its split leaves every vertex molecule convex, so
# solve first holds tilted molecules that fail (9*) at theta = 0 (see solve._attempt)
SMALL_THETA = 1e-9
MAX_PARTS_10 = 8  # an edge molecule is split into at most this many for (10)
MAX_PARTS_11 = 32  # and into at most this many for (11)


def condition_9_failures(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray,
                         corners: np.ndarray, tol: float = 1e-9, phi: np.ndarray | None = None) -> np.ndarray:
    """Molecules whose axis the neighbouring Voronoi vertices overrun (condition 9*); phi:
    delaunay_side_angles' apex angles, where the caller has them."""
    phi = delaunay_side_angles(mm, corners)[0] if phi is None else phi
    room = axis_room(mm, theta, w, phi)
    return np.flatnonzero(room < -tol * mm.mean_edge_length)


def _as_lists(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray) -> dict:
    """The molecule mesh's arrays as Python lists, the form split_molecules edits (built once
    per unsplit layout: fix_condition_9 splits the same layout again with more parts; its
    "digons" are those of that layout's corners)."""
    lists = {
        "poly_kind": list(mm.poly_kind), "poly_element": mm.poly_element.tolist(),
        "poly_corners": list(mm.poly_corners), "poly_uv": list(mm.poly_uv),
        "on_outline": mm.poly_on_outline.tolist(), "corner_vertex": mm.corner_vertex.tolist(),
        "corner_poly": mm.corner_poly.tolist(), "mol_p": mm.mol_p.tolist(),
        "mol_ci": mm.mol_ci.tolist(), "mol_cj": mm.mol_cj.tolist(), "mol_leg": mm.mol_leg.tolist(),
        "theta": theta.tolist(), "w": w.tolist(),
        "digons": {},  # (molecule, parts) -> the corners of its digons and the parts' width (split_molecules)
        "fans": [list(zip(mm.fan_corner[a:b].tolist(), mm.fan_alpha[a:b].tolist(),
                          mm.fan_mol[a:b].tolist(), mm.fan_sign[a:b].tolist()))
                 for a, b in zip(mm.fan_start[:-1], mm.fan_start[1:])],
    }
    for k in ("mol_kind", "mol_i", "mol_j", "mol_edge", "mol_len"):
        lists[k] = getattr(mm, k).tolist()
    return lists


def split_molecules(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, corners: np.ndarray,
                    parts: dict[int, int], lists: dict | None = None):
    """Split molecule m into parts[m] molecules (Section 7.1). Returns the new molecule mesh
    and its theta, w, placed corners, and for every new molecule the molecule it is part of
    (the old molecule m becomes the part next to p0; the others are appended in order).
    lists: _as_lists(mm, theta, w) if the caller has it (its lists are copied, not changed; it
    keeps the digons' corners placed for each molecule and count of parts for the next call:
    fix_condition_10 and _split_where_valid split the same molecules again and again)."""
    base = _as_lists(mm, theta, w) if lists is None else lists
    # shallow copies: the lists grow and entries are replaced, no entry is changed in place
    poly_kind, poly_element = list(base["poly_kind"]), list(base["poly_element"])
    poly_corners, poly_uv = list(base["poly_corners"]), list(base["poly_uv"])
    on_outline = list(base["on_outline"])
    corner_vertex, corner_poly = list(base["corner_vertex"]), list(base["corner_poly"])
    corner_uv = [mm.corner_uv]
    new_corners = [corners]
    n_corner = len(corner_vertex)
    cols = {k: list(base[k]) for k in ("mol_kind", "mol_i", "mol_j", "mol_edge", "mol_len")}
    mol_p, mol_ci, mol_cj = list(base["mol_p"]), list(base["mol_ci"]), list(base["mol_cj"])
    mol_leg = list(base["mol_leg"])
    theta_l, w_l = list(base["theta"]), list(base["w"])
    fans = list(base["fans"])
    digons = base.setdefault("digons", {})
    for m, k in sorted(parts.items()):
        if k < 2:
            continue
        i, j = cols["mol_i"][m], cols["mol_j"][m]
        ell = cols["mol_len"][m]
        th = theta_l[m]
        if (m, k) not in digons:
            digons[m, k] = _digons(corners[mol_ci[m][0]], corners[mol_ci[m][1]], corners[mol_cj[m][0]], th, w_l[m], k)
        placed, w_sub = digons[m, k]
        chain = [mol_p[m][0]]
        chain_ci = [mol_ci[m][0]]
        chain_cj = [mol_cj[m][0]]
        for s in range(1, k):
            d = len(poly_kind)
            poly_kind.append("digon")
            poly_element.append(cols["mol_edge"][m])
            poly_corners.append((i, j))
            poly_uv.append(np.array([[0.0, 0.0], [ell, 0.0]]))
            on_outline.append(False)
            corner_vertex += [i, j]
            corner_poly += [d, d]
            corner_uv.append(poly_uv[-1])
            new_corners.append(placed[s - 1])
            chain.append(d)
            chain_ci.append(n_corner)
            chain_cj.append(n_corner + 1)
            n_corner += 2
        chain.append(mol_p[m][1])
        chain_ci.append(mol_ci[m][1])
        chain_cj.append(mol_cj[m][1])
        legs = [mol_leg[m][0]] + [0.0] * (k - 1) + [mol_leg[m][1]]
        sub = [m]
        for s in range(1, k):
            sub.append(len(mol_p))
            for key in cols:
                cols[key].append(cols[key][m])
            mol_p.append(None)
            mol_ci.append(None)
            mol_cj.append(None)
            mol_leg.append(None)
            theta_l.append(None)
            w_l.append(None)
        for s, ms in enumerate(sub):
            mol_p[ms] = [chain[s], chain[s + 1]]
            mol_ci[ms] = [chain_ci[s], chain_ci[s + 1]]
            mol_cj[ms] = [chain_cj[s], chain_cj[s + 1]]
            mol_leg[ms] = [legs[s], legs[s + 1]]
            theta_l[ms] = th / k
            w_l[ms] = w_sub
        # fans: at i the corners of the digons follow p0 in order; at j they come in reverse
        for v, order in ((i, range(1, k)), (j, range(k - 1, 0, -1))):
            fan = fans[v]
            pos = next(n for n, e in enumerate(fan) if e[2] == m)
            corner, alpha, _, sign = fan[pos]
            if v == i:
                entries = [(corner, alpha, sub[0], sign)]
                entries += [(chain_ci[s], 0.0, sub[s], sign) for s in order]
            else:
                entries = [(corner, alpha, sub[k - 1], sign)]
                entries += [(chain_cj[s], 0.0, sub[s - 1], sign) for s in order]
            fans[v] = fan[:pos] + entries + fan[pos + 1:]
    flat = [e for fan in fans for e in fan]
    sizes = [len(c) for c in poly_corners]
    new_mm = replace(
        mm,
        poly_kind=poly_kind,
        poly_element=np.array(poly_element, dtype=np.int64),
        poly_corners=poly_corners,
        poly_uv=poly_uv,
        corner_start=np.concatenate([[0], np.cumsum(sizes)]),
        corner_vertex=np.array(corner_vertex, dtype=np.int64),
        corner_poly=np.array(corner_poly, dtype=np.int64),
        corner_uv=np.concatenate(corner_uv),
        mol_kind=np.array(cols["mol_kind"], dtype=np.int64),
        mol_i=np.array(cols["mol_i"], dtype=np.int64),
        mol_j=np.array(cols["mol_j"], dtype=np.int64),
        mol_edge=np.array(cols["mol_edge"], dtype=np.int64),
        mol_p=np.array(mol_p, dtype=np.int64),
        mol_ci=np.array(mol_ci, dtype=np.int64),
        mol_cj=np.array(mol_cj, dtype=np.int64),
        mol_len=np.array(cols["mol_len"], dtype=float),
        mol_leg=np.array(mol_leg, dtype=float),
        fan_start=np.concatenate([[0], np.cumsum([len(f) for f in fans])]).astype(np.int64),
        fan_corner=np.array([e[0] for e in flat], dtype=np.int64),
        fan_alpha=np.array([e[1] for e in flat], dtype=float),
        fan_mol=np.array([e[2] for e in flat], dtype=np.int64),
        fan_sign=np.array([e[3] for e in flat], dtype=float),
        poly_on_outline=np.array(on_outline, dtype=bool),
    )
    origin = np.arange(len(mol_p))
    n = mm.n_mol
    for m, k in sorted(parts.items()):
        if k >= 2:
            origin[n:n + k - 1] = m
            n += k - 1
    return new_mm, np.array(theta_l), np.array(w_l), np.concatenate(new_corners), origin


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


def fix_condition_9(mp, delta: float, max_parts: int = 64, before: dict | None = None):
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
    lists = _as_lists(mp.mm, mp.theta, mp.w)
    while True:
        grow = [int(m) for m in bad]
        if not grow or any(parts.get(m, 1) * 2 > max_parts for m in grow):
            break
        for m in grow:
            parts[m] = parts.get(m, 1) * 2
        mm, theta, w, corners, origin = split_molecules(*base, parts, lists=lists)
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
    lists = _as_lists(mp.mm, mp.theta, mp.w)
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
            mm, theta, w, corners, origin = split_molecules(*base, parts, lists=lists)
            result = (mm, theta, w, corners)
            bad = np.unique(origin[condition_10_failures(mm, theta, w, corners, proxy)])
            bad = bad[~whole[bad]]
        return parts, result

    return _split_where_valid(mp, split, lists)


def _split_where_valid(mp, split, lists) -> tuple:
    """(mapping, number of molecules split) of split(whole) -> (parts, (mm, theta, w, corners)),
    called again with molecules left whole (whole: True for them) until its layout fails (9o),
    (9*) and the arcs nowhere: of the split molecules at the disk vertices where it fails, those
    whose split alone makes it fail somewhere, or where none does (they fail together), all of
    them. lists: _as_lists of the layout."""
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
        alone = _failing_alone(mp, parts, at, lists) if sound else at
        whole[alone or at] = True
    mm, theta, w, corners = result
    return replace(mp, mm=mm, theta=theta, w=w, corners=corners), len(parts)


def _failing_alone(mp, parts: dict[int, int], at: list[int], lists) -> list[int]:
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
        split = split_molecules(mm, mp.theta, mp.w, mp.corners, {m: parts[m] for m in members}, lists=lists)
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
    origin = np.asarray(mm.disk.vertex_origin, dtype=np.int64)
    i, j = origin[mm.mol_i[edge]], origin[mm.mol_j[edge]]
    th, wm, ell = theta[edge], w[edge], mm.mol_len[edge]
    k = np.arange(1, max_parts + 1, dtype=float)[:, None]
    small = np.abs(th) < SMALL_THETA
    ratio = np.where(small, 1.0 / k, np.sin(th / (2 * k)) / np.where(small, 1.0, np.sin(th / 2)))
    w_i = wm * ratio
    w_j = w_i + 2 * ell * np.sin(th / (2 * k))
    s_i = tuck_width_slack(w_i, proxy.tau_prime(i, j), th / k, proxy.depth[i])
    s_j = tuck_width_slack(w_j, proxy.tau_prime(j, i), -th / k, proxy.depth[j])
    fits = (s_i >= -tol * mm.mean_edge_length) & (s_j >= -tol * mm.mean_edge_length)
    need = np.where(fits.any(axis=0), fits.argmax(axis=0) + 1, max_parts)
    return {int(m): int(n) for m, n in zip(edge, need) if n > 1}


def fix_condition_11(mp, proxy: TuckProxy, max_parts: int = MAX_PARTS_11):
    """Split the edge molecules where the width condition (11) fails into pieces narrow enough
    for the tuck proxy (Section 7.1: 'sufficiently narrow edge-tucking molecules, which satisfy
    (9) and (11)'). Molecules whose split makes (9o), (9*) or the arcs fail are left whole
    (_split_where_valid). Returns (mapping, number of molecules split)."""
    base = (mp.mm, mp.theta, mp.w, mp.corners)
    lists = _as_lists(mp.mm, mp.theta, mp.w)
    need = condition_11_parts(mp.mm, mp.theta, mp.w, proxy, max_parts)

    def split(whole: np.ndarray) -> tuple[dict[int, int], tuple]:
        parts = {m: k for m, k in need.items() if not whole[m]}
        return parts, (split_molecules(*base, parts, lists=lists)[:4] if parts else base)

    return _split_where_valid(mp, split, lists)

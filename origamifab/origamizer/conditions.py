"""Evaluation of the conditions of the paper on a solved molecule mesh: the 2D ones (1), (2),
(4)-(9), (19), and with the tuck proxy (tuck_proxy.py) the 3D ones (10), (11), (13), (14).

Place in the pipeline: `solve` evaluates every condition on its result (the report, and the
refusal to return a layout that violates one); the paper method and the benchmarks use it too.
(13) and (14) depend on the polygons alone: `solve` checks them (corner_conditions) before any LP.

Each condition gives its minimum slack (>= 0 means satisfied; equalities give minus their largest
residual) and where it occurs, in mesh terms (a vertex, an edge i-j), plus the number of places
that violate it beyond the tolerance. Angles are radians; lengths are mesh units.

The edge splitting (splitting.py) evaluates dozens of trial layouts that differ in a few vertex
molecules: the two costliest measures of a vertex molecule (its Delaunay side angles, its arcs'
clearance) are kept for each molecule's corners and given again (_PerMolecule), exactly.
"""

from __future__ import annotations

import threading

import numpy as np

from .molecules import KIND_BOUNDARY, MoleculeMesh
from .tuck_proxy import TuckProxy, corner_slacks, evaluate_3d, slack_entry

# condition -> (what it says, whether it is required of every returned layout)
CONDITIONS = {
    "1": ("sum of theta around each vertex equals its Gauss area", True),
    "2": ("every vertex-tucking molecule closes", True),
    "4": ("theta(i, o) >= pi at every boundary molecule (convex sheet)", True),
    "5": ("w(i, o) >= 0 at every boundary molecule (convex sheet)", True),
    "6": ("-pi < theta(i, j) < pi at every edge-tucking molecule", True),
    "7": ("w(i, j), w(j, i) >= 0 at every edge-tucking molecule", True),
    "8": ("0 <= Theta < pi at every vertex-tucking corner (convex molecule)", True),
    "9": ("phi <= gamma + pi/2 at each end (the paper's sufficient form of 9*)", False),
    "9*": ("the Voronoi vertices that two vertex molecules push into an edge molecule do not pass "
           "each other on its axis (the crossing that (9) guards against)", True),
    "9o": ("the Delaunay angle over each outline side of a vertex molecule is at most pi/2 (its "
           "Voronoi vertex stays on the sheet)", True),
    "19": ("Delaunay base angles >= -theta/2 (arcs for edge splitting stay inside)", False),
    "10": ("phi - theta/2 <= pi - tau' at both ends of every edge-tucking molecule (tuck angle: "
           "crimps can turn the tuck onto the joint axis of the tuck proxy)", False),
    "11": ("w <= 2 sin(tau' - theta/2) d' at both ends of every edge-tucking molecule (tuck width: "
           "the crease folded onto the joint axis fits its depth d')", False),
    "13": ("tau'(i, j0) + tau'(i, j1) < 2 pi - alpha at every polygon corner (necessary for 10)", True),
    "14": ("max(tau'(i, j0), tau'(i, j1)) < pi at every polygon corner (necessary for 10)", True),
    "arcs": ("a vertex molecule dented by split digons is still a simple polygon (the digon corners "
             "on the arcs cross none of its other sides)", True),
}


def vertex_sides(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray):
    """Per fan entry k (the side after corner k of VTM(v)): theta and width seen from v."""
    m = mm.fan_mol
    s = mm.fan_sign
    theta_v = s * theta[m]
    w_other = w + 2 * mm.mol_len * np.sin(0.5 * theta)
    w_v = np.where(s > 0, w[m], w_other[m])
    return theta_v, w_v


def _where_vertex(mm: MoleculeMesh, v: int) -> str:
    return f"vertex {int(mm.disk.vertex_origin[v])}"


def _where_molecule(mm: MoleculeMesh, m: int) -> str:
    i, j = int(mm.mol_i[m]), int(mm.mol_j[m])
    vi = int(mm.disk.vertex_origin[i])
    if j < 0:
        return f"boundary molecule at vertex {vi}"
    return f"edge {vi}-{int(mm.disk.vertex_origin[j])}"


def _entry(slack: np.ndarray, where, tol: float) -> dict:
    if len(slack) == 0:
        return {"min_slack": None, "where": None, "violations": 0}
    k = int(np.argmin(slack))
    return {"min_slack": float(slack[k]), "where": where(k), "violations": int((slack < -tol).sum())}


class _PerMolecule:
    """What a computation gave on single vertex molecules, kept by the molecule's corners (their
    coordinates in fan order, as bytes): one molecule's result depends on these alone but for
    its tests of lengths against 1e-9 x the mean edge length (which a split changes), so each
    result is kept with the nearest lengths on either side of that threshold, and it holds for
    another mean edge that falls between them. The edge splitting for (10) and (11) evaluates
    its trial layouts some 80 times, each new in a few molecules only (the bunny: 1.1k of 18k
    molecules new to delaunay_side_angles, 0.4k of 3.4k to arc_clearance). At most KEPT
    molecules, the oldest dropped first; a lock for callers on several threads."""

    KEPT = 50_000

    def __init__(self) -> None:
        self.found: dict[bytes, tuple] = {}
        self.lock = threading.Lock()

    @staticmethod
    def keys(mm: MoleculeMesh, corners: np.ndarray, verts: np.ndarray) -> list[bytes]:
        pts = np.ascontiguousarray(corners[mm.fan_corner], dtype=np.float64)
        return [pts[a:b].tobytes() for a, b in zip(mm.fan_start[verts].tolist(), mm.fan_start[verts + 1].tolist())]

    def known(self, keys: list[bytes], holds) -> list:
        """For each key, its kept result where holds(result) (the threshold between its lengths),
        else None."""
        found = [self.found.get(key) for key in keys]
        return [got if got is not None and holds(got) else None for got in found]

    def put(self, items) -> None:
        with self.lock:
            self.found.update(items)
            while len(self.found) > self.KEPT:
                del self.found[next(iter(self.found))]


def _lengths_around(lengths: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """For each row of lengths (nan: none), the largest below t (-inf where none is) and the
    smallest at or above it (inf where none is)."""
    L = lengths.reshape(len(lengths), -1)
    with np.errstate(invalid="ignore"):
        below = np.where(L < t, L, -np.inf).max(axis=1, initial=-np.inf)
        above = np.where(L >= t, L, np.inf).min(axis=1, initial=np.inf)
    return below, above


_SIDE_ANGLES = _PerMolecule()  # molecule -> (phi, beta0, beta1, apex - fan start, lengths below, above)
_ARC_SLACK = _PerMolecule()  # molecule with split corners -> (crossings, distance, lengths below, above)


def delaunay_side_angles(mm: MoleculeMesh, corners: np.ndarray, with_apex: bool = False):
    """For every fan entry k, the triangle of the Delaunay triangulation of VTM(v)'s corners that
    stands on the side after corner k: its apex angle phi and base angles beta0, beta1 (nan where
    the side has zero length), and with_apex the apex's fan entry. For a convex polygon the apex
    is the corner seeing the side under the largest angle. (Vertex molecules are taken in
    groups of similar size: split molecules give a few with many corners; each molecule's
    angles are kept for the next call, _SIDE_ANGLES.)"""
    n = len(mm.fan_corner)
    t = 1e-9 * mm.mean_edge_length
    keys = _SIDE_ANGLES.keys(mm, corners, np.arange(mm.n_vert))
    per = _SIDE_ANGLES.known(keys, lambda got: got[4] < t <= got[5])  # each molecule's, where kept
    missing = np.array([v for v, got in enumerate(per) if got is None], dtype=np.int64)
    if len(missing):
        phi, beta0, beta1 = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
        apex_k = np.full(n, -1, dtype=np.int64)
        below, above = np.zeros(mm.n_vert), np.zeros(mm.n_vert)
        sizes = np.diff(mm.fan_start)[missing]
        group = np.ceil(np.log2(np.maximum(sizes, 8))).astype(np.int64)  # 8, 16, 32, ... corners
        for g in np.unique(group).tolist():
            mine = missing[group == g]
            entries = np.concatenate([np.arange(mm.fan_start[v], mm.fan_start[v + 1]) for v in mine.tolist()])
            below[mine], above[mine] = _side_angles(mm, corners, mine, entries, phi, beta0, beta1, apex_k)
        for v in missing.tolist():
            a, b = int(mm.fan_start[v]), int(mm.fan_start[v + 1])
            per[v] = (phi[a:b].copy(), beta0[a:b].copy(), beta1[a:b].copy(),
                      np.where(apex_k[a:b] >= 0, apex_k[a:b] - a, -1), below[v], above[v])
        _SIDE_ANGLES.put((keys[v], per[v]) for v in missing.tolist())
    if not per:
        return (np.zeros(0), np.zeros(0), np.zeros(0)) + ((np.zeros(0, dtype=np.int64),) if with_apex else ())
    phi, beta0, beta1, apex = (np.concatenate(parts) for parts in list(zip(*per))[:4])  # the fan entries in order
    if with_apex:
        start = np.repeat(mm.fan_start[:-1], np.diff(mm.fan_start))
        return phi, beta0, beta1, np.where(apex >= 0, apex + start, -1)
    return phi, beta0, beta1


def _side_angles(mm: MoleculeMesh, corners: np.ndarray, verts: np.ndarray, entries: np.ndarray,
                 phi_out, beta0_out, beta1_out, apex_out) -> tuple[np.ndarray, np.ndarray]:
    """delaunay_side_angles for the vertex molecules `verts` (their fan entries `entries`); for
    each of them, the lengths it tested nearest below and at or above the threshold
    (_lengths_around)."""
    sizes = np.diff(mm.fan_start)[verts]
    kmax = int(sizes.max())
    V = len(verts)
    row_of = np.full(mm.n_vert, -1, dtype=np.int64)
    row_of[verts] = np.arange(V)
    row = row_of[mm.fan_vertex[entries]]
    col = entries - mm.fan_start[mm.fan_vertex[entries]]
    pad = np.full((V, kmax, 2), np.nan)
    pad[row, col] = corners[mm.fan_corner[entries]]
    a = pad  # side n from corner n ...
    b = np.roll(pad, -1, axis=1)  # ... to corner n+1 (wrapped per vertex below)
    b[np.arange(V), sizes - 1] = pad[np.arange(V), 0]
    scale = mm.mean_edge_length
    # candidate apex c for side n: (V, n, c)
    ca = a[:, :, None, :] - pad[:, None, :, :]
    cb = b[:, :, None, :] - pad[:, None, :, :]
    la = np.linalg.norm(ca, axis=-1)
    lb = np.linalg.norm(cb, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.einsum("vncd,vncd->vnc", ca, cb) / (la * lb)
        ang = np.arccos(np.clip(cos, -1, 1))
    t = 1e-9 * scale
    bad = ~np.isfinite(ang) | (la < t) | (lb < t)
    ang = np.where(bad, -np.inf, ang)
    apex = np.argmax(ang, axis=2)  # (V, n)
    phi = np.take_along_axis(ang, apex[..., None], axis=2)[..., 0]
    c = np.take_along_axis(pad, apex[..., None].repeat(2, -1), axis=1)
    ab = b - a
    side_len = np.linalg.norm(ab, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ac = c - a
        bc = c - b
        beta0 = np.arccos(np.clip(np.einsum("vnd,vnd->vn", ab, ac) / (side_len * np.linalg.norm(ac, axis=-1)), -1, 1))
        beta1 = np.arccos(np.clip(np.einsum("vnd,vnd->vn", -ab, bc) / (side_len * np.linalg.norm(bc, axis=-1)), -1, 1))
    degenerate = (side_len < t) | ~np.isfinite(phi)
    flat = lambda x: np.where(degenerate, np.nan, x)[row, col]
    phi_out[entries] = flat(phi)
    beta0_out[entries] = flat(beta0)
    beta1_out[entries] = flat(beta1)
    # the apex as a fan entry index, -1 where the side is degenerate
    apex_out[entries] = np.where(degenerate, -1, mm.fan_start[verts][:, None] + apex)[row, col]
    return _lengths_around(np.concatenate([la.reshape(V, -1), lb.reshape(V, -1), side_len], axis=1), t)


def outline_failures(mm: MoleculeMesh, corners: np.ndarray,
                     phi: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Disk vertices whose molecule sees its outline side under more than pi / 2 (9o fails),
    and by how much (radians); phi: delaunay_side_angles' apex angles, where the caller has them."""
    phi = delaunay_side_angles(mm, corners)[0] if phi is None else phi
    k = np.flatnonzero((mm.mol_kind[mm.fan_mol] == KIND_BOUNDARY) & (phi > 0.5 * np.pi + 1e-9))
    return mm.fan_vertex[k], phi[k] - 0.5 * np.pi


def axis_room(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """(M,) for each edge-tucking molecule, its axis length minus how far the two neighbouring
    vertex molecules' boundary Voronoi vertices reach into it (inf for boundary molecules).

    The Delaunay triangle on the side A0 A1 (width w) of VTM(i) has its circumcentre on the
    perpendicular bisector of A0 A1, which is the trapezoid's axis, at depth
    d = -(w / 2) / tan(phi) beyond the side when its apex angle phi is obtuse. The two molecules'
    creases stay apart exactly when d_i + d_j <= l cos(theta / 2); (9) at both ends implies it."""
    _, w_v = vertex_sides(mm, theta, w)
    with np.errstate(invalid="ignore", divide="ignore"):
        depth = np.where(np.isfinite(phi) & (phi > 0.5 * np.pi), -0.5 * w_v / np.tan(phi), 0.0)
    reach = np.zeros(mm.n_mol)
    np.add.at(reach, mm.fan_mol, depth)
    room = mm.mol_len * np.cos(0.5 * theta) - reach
    return np.where(mm.mol_kind == KIND_BOUNDARY, np.inf, room)


def _split_corner(mm: MoleculeMesh) -> np.ndarray:
    """(F,) True at the fan entries whose corner belongs to a digon inserted by edge splitting."""
    p = mm.corner_poly[mm.fan_corner]
    digon = np.array([k == "digon" for k in mm.poly_kind], dtype=bool)
    return digon[p] & ~mm.poly_on_outline[p]


def _cross(o: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The z of (p - o) x (q - o), over the last axis (2D points)."""
    return (p[..., 0] - o[..., 0]) * (q[..., 1] - o[..., 1]) - (p[..., 1] - o[..., 1]) * (q[..., 0] - o[..., 0])


def _point_side(p: np.ndarray, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
    """Distance from points p to the segments s0-s1 ((m, n, 2) arrays)."""
    d = s1 - s0
    t = np.clip(np.einsum("mnd,mnd->mn", p - s0, d) / np.maximum(np.einsum("mnd,mnd->mn", d, d), 1e-300), 0, 1)
    return np.linalg.norm(s0 + t[..., None] * d - p, axis=2)


def arc_clearance(mm: MoleculeMesh, corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, slack) for every vertex molecule with split-digon corners (the others are
    convex by (7) and (8)) that has more than three distinct corners: the smallest distance
    between two non-adjacent sides, in mean edge lengths, or minus the number of pairs of sides
    that cross. (No entries, and a None slack in the report, when nothing is split.) The
    molecules with the same number of corners are measured together; each molecule's slack is
    kept for the next call (_ARC_SLACK)."""
    has = np.zeros(mm.n_vert, dtype=bool)
    has[mm.fan_vertex[_split_corner(mm)]] = True
    verts = np.flatnonzero(has)
    scale = mm.mean_edge_length
    t = 1e-9 * scale
    keys = _ARC_SLACK.keys(mm, corners, verts)
    per = _ARC_SLACK.known(keys, lambda got: got[2] <= t < got[3])
    missing = [k for k, got in enumerate(per) if got is None]
    if missing:
        found = _arc_slacks(mm, corners, verts[missing], t)
        for k, got in zip(missing, found):
            per[k] = got
        _ARC_SLACK.put((keys[k], per[k]) for k in missing)
    mine = [k for k, got in enumerate(per) if got[1] is not None]  # None: a triangle (or less), which is simple
    return (verts[mine].astype(np.int64),
            np.array([-float(per[k][0]) if per[k][0] else per[k][1] / scale for k in mine], dtype=float))


def _arc_slacks(mm: MoleculeMesh, corners: np.ndarray, verts: np.ndarray, t: float) -> list[tuple]:
    """For each of the vertex molecules `verts`, (how many pairs of its sides cross, the smallest
    distance between two non-adjacent ones, the lengths it tested nearest at or below and above
    t, _PerMolecule), the distance None where it has three distinct corners or fewer (a corner
    is distinct more than t from the one before it)."""
    # every molecule's corners in order, less each that repeats the one before it (cyclically)
    size = mm.fan_start[verts + 1] - mm.fan_start[verts]
    owner = np.repeat(np.arange(len(verts)), size)
    entry = mm.fan_start[verts][owner] + np.arange(int(size.sum())) - np.repeat(np.cumsum(size) - size, size)
    previous = entry - 1
    first = np.cumsum(size) - size
    previous[first] = entry[first + size - 1]  # the first corner's previous one is the last
    pts = corners[mm.fan_corner[entry]]
    step = np.linalg.norm(pts - corners[mm.fan_corner[previous]], axis=1)
    keep = step > t
    below, above = np.full(len(verts), -np.inf), np.full(len(verts), np.inf)
    np.maximum.at(below, owner[~keep], step[~keep])
    np.minimum.at(above, owner[keep], step[keep])
    none = np.bincount(owner, weights=keep, minlength=len(verts)) == 0
    keep[first[none]] = True  # all repeats: the first alone
    kept = np.bincount(owner[keep], minlength=len(verts))
    out: list[tuple] = [(0, None, lo, hi) for lo, hi in zip(below.tolist(), above.tolist())]
    for k in np.unique(kept[kept >= 4]).tolist():  # a triangle (or less) is simple
        mine = kept[owner] == k
        group = np.flatnonzero(kept == k)
        a = pts[keep & mine].reshape(len(group), k, 2)  # (molecules, k, 2)
        b = np.roll(a, -1, axis=1)  # side q runs from a[:, q] to b[:, q]
        i, j = np.triu_indices(k, 2)
        ok = ~((i == 0) & (j == k - 1))  # sides sharing a corner are adjacent
        i, j = i[ok], j[ok]
        d1, d2 = _cross(a[:, i], b[:, i], a[:, j]), _cross(a[:, i], b[:, i], b[:, j])
        d3, d4 = _cross(a[:, j], b[:, j], a[:, i]), _cross(a[:, j], b[:, j], b[:, i])
        crossings = ((d1 * d2 < 0) & (d3 * d4 < 0)).sum(axis=1)
        dist = np.minimum.reduce([_point_side(a[:, i], a[:, j], b[:, j]), _point_side(b[:, i], a[:, j], b[:, j]),
                                  _point_side(a[:, j], a[:, i], b[:, i]), _point_side(b[:, j], a[:, i], b[:, i])])
        for g, n, near in zip(group.tolist(), crossings.tolist(), dist.min(axis=1).tolist()):
            out[g] = (n, near, out[g][2], out[g][3])
    return out


def evaluate(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, corners: np.ndarray,
             tol: float = 1e-9) -> dict:
    """Every condition's minimum slack and where; `corners` are the placed polygon corners."""
    report: dict = {}
    bmol = mm.mol_kind == KIND_BOUNDARY
    inner = ~bmol
    # (1)
    res1 = np.abs(mm.theta_rows @ theta - mm.gauss_area)
    report["1"] = _entry(-res1, lambda k: _where_vertex(mm, k), tol)
    # (2), from theta and w alone (independent of the placed coordinates)
    theta_v, w_v = vertex_sides(mm, theta, w)
    big = mm.fan_alpha + mm.exterior_rows @ theta
    # direction of the side after corner k: cumulative turning within the vertex
    cum = np.cumsum(big)
    start_cum = np.concatenate([[0.0], cum])[mm.fan_start[:-1]][mm.fan_vertex]
    phi = cum - start_cum
    vec = w_v[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    closure = np.zeros((mm.n_vert, 2))
    np.add.at(closure, mm.fan_vertex, vec)
    res2 = np.linalg.norm(closure, axis=1) / mm.mean_edge_length
    report["2"] = _entry(-res2, lambda k: _where_vertex(mm, k), tol)
    ib, ii = np.flatnonzero(bmol), np.flatnonzero(inner)
    report["4"] = _entry(theta[ib] - np.pi, lambda k: _where_molecule(mm, ib[k]), tol)
    report["5"] = _entry(w[ib] / mm.mean_edge_length, lambda k: _where_molecule(mm, ib[k]), tol)
    report["6"] = _entry(np.pi - np.abs(theta[ii]), lambda k: _where_molecule(mm, ii[k]), tol)
    w_other = w + 2 * mm.mol_len * np.sin(0.5 * theta)
    report["7"] = _entry(np.minimum(w, w_other)[ii] / mm.mean_edge_length,
                         lambda k: _where_molecule(mm, ii[k]), tol)
    # corners of digons inserted by edge splitting lie on arcs: only the upper side of (8) there
    split_corner = _split_corner(mm)
    slack8 = np.where(split_corner, np.pi - big, np.minimum(big, np.pi - big))
    report["8"] = _entry(slack8, lambda k: _where_vertex(mm, mm.fan_vertex[k]), tol)
    # (9) and (19) on every vertex-molecule side that borders an edge-tucking molecule
    phi_d, beta0, beta1 = delaunay_side_angles(mm, corners)
    m = mm.fan_mol
    etm_side = (mm.mol_kind[m] != KIND_BOUNDARY) & np.isfinite(phi_d)
    wsum = w[m] + w_other[m]
    gamma = np.arctan2(2 * mm.mol_len[m] * np.cos(0.5 * theta[m]), wsum)
    s9 = (gamma + 0.5 * np.pi - phi_d)
    s19 = np.minimum(beta0, beta1) + 0.5 * theta_v
    ks = np.flatnonzero(etm_side)
    where_side = lambda k: f"{_where_molecule(mm, m[ks[k]])} at {_where_vertex(mm, mm.fan_vertex[ks[k]])}"
    report["9"] = _entry(s9[ks], where_side, tol)
    ko = np.flatnonzero((mm.mol_kind[m] == KIND_BOUNDARY) & np.isfinite(phi_d))
    report["9o"] = _entry(0.5 * np.pi - phi_d[ko], lambda k: _where_molecule(mm, m[ko[k]]), tol)
    s9x = axis_room(mm, theta, w, phi_d)
    ii9 = np.flatnonzero(np.isfinite(s9x))
    report["9*"] = _entry(s9x[ii9] / mm.mean_edge_length, lambda k: _where_molecule(mm, ii9[k]), tol)
    report["19"] = _entry(s19[ks], where_side, tol)
    av, aslack = arc_clearance(mm, corners)
    report["arcs"] = _entry(aslack, lambda k: _where_vertex(mm, av[k]), tol)
    for key, entry in report.items():
        entry["condition"] = CONDITIONS[key][0]
        entry["required"] = CONDITIONS[key][1]
    return report


def failing(report: dict, tol: float = 1e-9) -> list[str]:
    """Names of the required conditions that the report shows violated."""
    return [k for k, e in report.items()
            if e["required"] and e["min_slack"] is not None and e["min_slack"] < -tol]


def corner_conditions(mm: MoleculeMesh, proxy: TuckProxy, tol: float = 1e-9) -> dict:
    """(13) and (14) at every corner of the surface polygons the molecule mesh uses (faces, or
    their pieces where a face is triangulated), with the corner angle of the unfolded polygon.
    Both inequalities are strict: zero slack is a violation. They depend on no LP variable."""
    surface = np.array([k == "surface" for k in mm.poly_kind], dtype=bool)
    c = np.flatnonzero(surface[mm.corner_poly])
    p = mm.corner_poly[c]
    start, size = mm.corner_start[p], np.diff(mm.corner_start)[p]
    local = c - start
    nxt, prv = start + (local + 1) % size, start + (local - 1) % size
    to_next = mm.corner_uv[nxt] - mm.corner_uv[c]
    to_prev = mm.corner_uv[prv] - mm.corner_uv[c]
    alpha = (np.arctan2(to_prev[:, 1], to_prev[:, 0]) - np.arctan2(to_next[:, 1], to_next[:, 0])) % (2 * np.pi)
    origin = np.asarray(mm.disk.vertex_origin, dtype=np.int64)
    i, j0, j1 = origin[mm.corner_vertex[c]], origin[mm.corner_vertex[nxt]], origin[mm.corner_vertex[prv]]
    s13, s14 = corner_slacks(proxy, i, j0, j1, alpha)
    where = lambda k: f"vertex {int(i[k])} in face {int(mm.poly_element[p[k]])}"  # noqa: E731
    report = {"13": slack_entry(s13, where, tol, strict=True), "14": slack_entry(s14, where, tol, strict=True)}
    for key, entry in report.items():
        entry["condition"] = CONDITIONS[key][0]
        entry["required"] = CONDITIONS[key][1]
    return report


def tuck_sides(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, corners: np.ndarray) -> dict:
    """The sides of the vertex molecules that (10) and (11) are evaluated at (see tuck_conditions):
    fan entries ks, their vertex v and the molecule's other vertex (disk numbering), theta, w
    as seen from v and the Delaunay apex angle phi over the side."""
    theta_v, w_v = vertex_sides(mm, theta, w)
    phi_d, _, _ = delaunay_side_angles(mm, corners)
    m = mm.fan_mol
    ks = np.flatnonzero((mm.mol_kind[m] != KIND_BOUNDARY) & np.isfinite(phi_d))
    other = np.where(mm.fan_sign[ks] > 0, mm.mol_j[m[ks]], mm.mol_i[m[ks]])
    return {"ks": ks, "v": mm.fan_vertex[ks], "other": other, "theta": theta_v[ks], "w": w_v[ks], "phi": phi_d[ks]}


def tuck_conditions(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray, corners: np.ndarray,
                    proxy: TuckProxy, tol: float = 1e-9) -> dict:
    """(10), (11), (13), (14) in the format of `evaluate`. (10) and (11) at every side of a vertex
    molecule VTM(i) that borders an edge-tucking molecule ETM(i, j) (both ends of each, the
    pieces of a split molecule each on its own, the molecules on the disk's boundary edges too;
    not the boundary molecules ETM(i, o), which stand on no mesh edge; sides of zero width are
    skipped, as in (9)): theta, w as seen from i, phi the apex angle of the Delaunay triangle of
    VTM(i)'s corners on that side (delaunay_side_angles), tau'(i, j) and d'(i) of the proxy."""
    sides = tuck_sides(mm, theta, w, corners)
    origin = np.asarray(mm.disk.vertex_origin, dtype=np.int64)
    m, ks, v = mm.fan_mol, sides["ks"], sides["v"]
    where = lambda k: f"{_where_molecule(mm, m[ks[k]])} at {_where_vertex(mm, v[k])}"  # noqa: E731
    report = evaluate_3d(proxy, origin[v], origin[sides["other"]], sides["theta"], sides["phi"], sides["w"],
                         scale=mm.mean_edge_length, tol=tol, where=where)
    report.update(corner_conditions(mm, proxy, tol))
    for key, entry in report.items():
        entry["condition"] = CONDITIONS[key][0]
        entry["required"] = CONDITIONS[key][1]
    return report

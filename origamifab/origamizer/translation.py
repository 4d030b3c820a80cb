"""The translation step (paper Section 6.3) as a linear program in the polygons' translations and
the widths w, with theta fixed; the sheet is kept compact.

Place in the pipeline: `solve` calls `place_rotations` and `solve_translation` after the rotation
step.

With theta fixed, every polygon's rotation rho_p follows from theta along a spanning tree of the
polygon-molecule graph (consistent around every vertex because (1) holds exactly). A molecule m
between p0 and p1 is then an isosceles trapezoid exactly when the copy of its vertex i in p1
minus the copy in p0 equals w(i, j) n_m, n_m the unit normal of the trapezoid's axis:
    t_p1 - t_p0 - w_m n_m = R_p0 u_p0(i) - R_p1 u_p1(i)        (two rows per molecule).
These rows are equation (2) written per molecule (each VTM closes because its corners are
placed points). (5) and (7) are bounds on w: w(i, o) >= 0, and w(i, j) >= delta,
w(j, i) = w(i, j) + 2 l sin(theta / 2) >= delta with delta the width margin. The objective is the
side of the axis-aligned square holding every outline corner (the digons' corners), plus a small
term on the total width, so the sheet is as compact as the margins allow. Elastic rows (paid for
in the objective) keep each boundary vertex molecule tall enough over its outline side for its
Voronoi vertex there to stay on the sheet (condition 9o). The LP's solution is projected onto the
molecule equations so every trapezoid is exact to rounding.

The LP is solved in its widths-only form (reduced_translation_lp): the polygons and molecules
make a planar graph whose bounded faces are the vertex-tucking molecules, so translations exist
for given widths exactly when every VTM closes (equation (2), two rows per disk vertex, in w
alone); only the digons' translations, which carry the outline, stay as variables, chained by
the boundary molecules. Same feasible set and optimum as the full LP in (t, w) with about half
the columns and a third of the rows (bunny 3x faster, 3000 faces 2x); the surface polygons'
translations then follow from w along a spanning tree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog
from scipy.sparse.csgraph import breadth_first_order
from scipy.sparse.linalg import splu

from .molecules import KIND_BOUNDARY, MoleculeMesh


@dataclass
class Placement:
    offsets: np.ndarray  # (C, 2) R_p u for every corner (rotated canonical coordinates)
    normals: np.ndarray  # (M, 2) unit vector n_m along each trapezoid's VTM(i) side


@dataclass
class TranslationSolution:
    t: np.ndarray  # (P, 2) translation of each polygon
    w: np.ndarray  # (M,) w(i, j) per molecule
    corners: np.ndarray  # (C, 2) placed coordinates of every polygon corner
    side: float  # side of the axis-aligned bounding square of the outline corners
    status: int  # 0 solved, 2 infeasible, other: HiGHS status
    message: str


def place_rotations(mm: MoleculeMesh, theta: np.ndarray) -> Placement:
    """Rotation of every polygon from theta by breadth-first search from the root polygon."""
    P, M = mm.n_poly, mm.n_mol
    p0, p1 = mm.mol_p[:, 0], mm.mol_p[:, 1]
    # rho[p1] = rho[p0] + delta_m
    delta = theta + mm.mol_leg[:, 0] - mm.mol_leg[:, 1]
    graph = sp.csr_matrix((np.ones(2 * M), (np.concatenate([p0, p1]), np.concatenate([p1, p0]))),
                          shape=(P, P))
    order, pred = breadth_first_order(graph, mm.root_poly, directed=False)
    # the molecule joining each node to its BFS parent, and the sign of delta along that step
    link = {(a, b): (m, 1.0) for m, (a, b) in enumerate(zip(p0.tolist(), p1.tolist()))}
    link.update({(b, a): (m, -1.0) for m, (a, b) in enumerate(zip(p0.tolist(), p1.tolist()))})
    rho = np.zeros(P)
    pred_l = pred.tolist()
    delta_l = delta.tolist()
    for node in order[1:].tolist():
        parent = pred_l[node]
        m, sign = link[(parent, node)]
        rho[node] = rho[parent] + sign * delta_l[m]
    c, s = np.cos(rho[mm.corner_poly]), np.sin(rho[mm.corner_poly])
    u = mm.corner_uv
    offsets = np.stack([c * u[:, 0] - s * u[:, 1], s * u[:, 0] + c * u[:, 1]], axis=1)
    ang = rho[p0] + mm.mol_leg[:, 0] + 0.5 * theta + 0.5 * np.pi
    normals = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return Placement(offsets=offsets, normals=normals)


def width_lower_bounds(mm: MoleculeMesh, theta: np.ndarray, delta: float | np.ndarray) -> np.ndarray:
    """Lower bound on w(i, j) from (5) and (7) with margin delta on both ends (a boundary
    molecule too: with w(i, o) = 0 its vertex molecule's two outline corners merge into one
    sharp corner, and the Voronoi folding of such a sliver reaches far)."""
    other = delta - 2 * mm.mol_len * np.sin(0.5 * theta)
    return np.where(mm.mol_kind == KIND_BOUNDARY, delta, np.maximum(delta, other))


def molecule_system(mm: MoleculeMesh, pl: Placement) -> tuple[sp.csr_matrix, np.ndarray]:
    """Rows A [t (2P), w (M)] = b of the molecule equations (2 per molecule)."""
    P, M = mm.n_poly, mm.n_mol
    m = np.arange(M)
    p0, p1 = mm.mol_p[:, 0], mm.mol_p[:, 1]
    rows, cols, vals = [], [], []
    for d in (0, 1):
        r = 2 * m + d
        rows += [r, r, r]
        cols += [2 * p1 + d, 2 * p0 + d, 2 * P + m]
        vals += [np.ones(M), -np.ones(M), -pl.normals[:, d]]
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(2 * M, 2 * P + M))
    b = (pl.offsets[mm.mol_ci[:, 0]] - pl.offsets[mm.mol_ci[:, 1]]).reshape(-1)
    return A, b


def outline_corners(mm: MoleculeMesh) -> np.ndarray:
    """Corners that lie on the sheet outline: the boundary digons' corners."""
    digon = np.array([k == "digon" for k in mm.poly_kind])
    return np.flatnonzero(digon[mm.corner_poly])


def project_onto_molecules(A: sp.csr_matrix, b: np.ndarray, x: np.ndarray, root: int) -> np.ndarray:
    """The nearest x (root polygon fixed) satisfying the molecule equations to rounding: the LP
    meets them only to its feasibility tolerance, and trapezoids must be exact."""
    free = np.ones(A.shape[1], dtype=bool)
    free[2 * root: 2 * root + 2] = False
    Af = A[:, free]
    r = b - A @ x
    AAt = (Af @ Af.T).tocsc()
    x = x.copy()
    try:
        lu = splu(AAt)
    except RuntimeError:  # dependent rows (a symmetric mesh): a slightly regularised system
        eps = 1e-12 * float(AAt.diagonal().max())
        lu = splu((AAt + eps * sp.eye(AAt.shape[0])).tocsc())
    for _ in range(3):  # iterative refinement
        x[free] += Af.T @ lu.solve(r)
        r = b - A @ x
    return x


def _with_outline_rows(mm: MoleculeMesh, theta: np.ndarray, A_ub, b_ub, n: int, kappa: float = 0.9):
    """Elastic rows (a slack column each, appended after column n) keeping the Voronoi vertex
    over each outline side of a boundary vertex molecule on the sheet (condition 9o): both neighbours of the outline side stand at least half its length
    above it, w(i, o) / 2 <= kappa sin(psi) w_adjacent (psi the molecule's interior angle at the
    outline corner, w_adjacent seen from i); by convexity every other corner then lies beyond
    the line through the two neighbours, outside the circle on the outline side as diameter."""
    P = mm.n_poly
    big = mm.fan_alpha + mm.exterior_rows @ theta
    k = np.flatnonzero(mm.poly_on_outline[mm.corner_poly[mm.fan_corner]])
    sin_psi = np.sin(np.pi - big[k])
    # the outline side is the bmol next to the corner (before or after it); the other side is
    # the boundary-edge molecule
    m_after, m_before = mm.fan_mol[k], mm.fan_mol[mm.fan_prev[k]]
    after_is_bmol = mm.mol_kind[m_after] == KIND_BOUNDARY
    bmol = np.where(after_is_bmol, m_after, m_before)
    adj = np.where(after_is_bmol, m_before, m_after)
    adj_sign = np.where(after_is_bmol, mm.fan_sign[mm.fan_prev[k]], mm.fan_sign[k])
    offset = np.where(adj_sign < 0, 2 * mm.mol_len[adj] * np.sin(0.5 * theta[adj]), 0.0)
    r = np.arange(len(k))
    coef = kappa * sin_psi
    rows = sp.csr_matrix((np.concatenate([np.full(len(k), 0.5), -coef, -np.ones(len(k))]),
                          (np.concatenate([r, r, r]),
                           np.concatenate([2 * P + bmol, 2 * P + adj, n + r]))),
                         shape=(len(k), n + len(k)))
    A_ub = sp.hstack([A_ub, sp.csr_matrix((A_ub.shape[0], len(k)))]).tocsr()
    return sp.vstack([A_ub, rows]).tocsr(), np.concatenate([b_ub, coef * offset]), len(k)


def solve_translation(mm: MoleculeMesh, theta: np.ndarray, pl: Placement,
                      delta: float, width_weight: float = 0.05,
                      w_upper: np.ndarray | None = None,
                      extra_ub: tuple[sp.csr_matrix, np.ndarray] | None = None,
                      outline_rows: bool = True, outline_penalty: float = 10.0) -> TranslationSolution:
    """Minimise the bounding square of the outline subject to the molecule equations and the
    width bounds; status 2 when no translation exists for this theta.

    w_upper: optional upper bounds on w(i, j). extra_ub: rows G x <= h over [t, w] (G may have
    just the 2P translation columns). outline_rows: add the elastic rows of condition 9o (see
    _with_outline_rows), their violation costing outline_penalty per unit length."""
    P, M = mm.n_poly, mm.n_mol
    A_mol, b_mol = molecule_system(mm, pl)
    if extra_ub is None:
        return _solve_reduced(mm, theta, pl, delta, width_weight, w_upper, outline_rows,
                              outline_penalty, A_mol, b_mol)
    n = 2 * P + M + 3  # ... s, xmin, ymin
    i_s, i_x, i_y = 2 * P + M, 2 * P + M + 1, 2 * P + M + 2
    oc = outline_corners(mm)
    if len(oc) == 0:  # no boundary: cannot happen for a disk
        oc = np.arange(len(mm.corner_poly))
    pc = mm.corner_poly[oc]
    k = len(oc)
    r = np.arange(k)
    rows, cols, vals, rhs = [], [], [], []
    for d, i_min in ((0, i_x), (1, i_y)):
        off = pl.offsets[oc, d]
        base = sum(len(x) for x in rhs)
        # min - t_p <= off
        rows += [base + r, base + r]
        cols += [np.full(k, i_min), 2 * pc + d]
        vals += [np.ones(k), -np.ones(k)]
        rhs.append(off)
        base += k
        # t_p - min - s <= -off
        rows += [base + r, base + r, base + r]
        cols += [2 * pc + d, np.full(k, i_min), np.full(k, i_s)]
        vals += [np.ones(k), -np.ones(k), -np.ones(k)]
        rhs.append(-off)
    A_ub = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(4 * k, n))
    b_ub = np.concatenate(rhs)
    if extra_ub is not None and extra_ub[0].shape[0]:
        G, h = extra_ub
        A_ub = sp.vstack([A_ub, sp.hstack([G, sp.csr_matrix((G.shape[0], n - G.shape[1]))])]).tocsr()
        b_ub = np.concatenate([b_ub, h])
    n_slack = 0
    if outline_rows:
        A_ub, b_ub, n_slack = _with_outline_rows(mm, theta, A_ub, b_ub, n)
    n_all = n + n_slack
    A_eq = sp.hstack([A_mol, sp.csr_matrix((2 * M, n_all - (2 * P + M)))]).tocsr()
    lb = width_lower_bounds(mm, theta, delta)
    bounds = np.empty((n_all, 2))
    bounds[:, 0], bounds[:, 1] = -np.inf, np.inf
    bounds[2 * mm.root_poly: 2 * mm.root_poly + 2] = 0.0
    bounds[2 * P: 2 * P + M, 0] = lb
    if w_upper is not None:
        bounds[2 * P: 2 * P + M, 1] = np.maximum(w_upper, lb)
    bounds[i_s, 0] = 0.0
    bounds[n:, 0] = 0.0
    c = np.zeros(n_all)
    c[i_s] = 1.0
    c[2 * P: 2 * P + M] = width_weight / max(M, 1)
    c[n:] = outline_penalty
    # interior point (with crossover): about twice as fast as simplex here from ~1000 faces on
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_mol, bounds=bounds, method="highs-ipm")
    if res.status != 0:
        return TranslationSolution(np.zeros((P, 2)), np.zeros(M), np.zeros((len(mm.corner_poly), 2)),
                                   np.inf, int(res.status), res.message)
    x = project_onto_molecules(A_mol, b_mol, res.x[: 2 * P + M], mm.root_poly)
    t = x[: 2 * P].reshape(P, 2)
    w = x[2 * P:]
    corners = pl.offsets + t[mm.corner_poly]
    return TranslationSolution(t, w, corners, float(res.x[i_s]), 0, res.message)


def _lp_method(n_columns: int) -> str:
    """HiGHS dual simplex for small LPs (bunny: 900 columns, 0.03 s against 0.05 s), interior
    point (with crossover) from about 1200 columns on (1000 faces: 0.25 s against 0.3-0.47 s)."""
    return "highs-ds" if n_columns < 1200 else "highs-ipm"


def reduced_translation_lp(mm: MoleculeMesh, theta: np.ndarray, pl: Placement, delta: float,
                           width_weight: float = 0.05, w_upper: np.ndarray | None = None,
                           outline_rows: bool = True, outline_penalty: float = 10.0):
    """The translation LP in the widths-only form (module docstring). Columns: w (M), the
    digons' translations (2 D, the first digon fixed at the origin), s, xmin, ymin, then the
    elastic slacks of the 9o rows. Returns (c, A_ub, b_ub, A_eq, b_eq, bounds, digons)."""
    P, M, V = mm.n_poly, mm.n_mol, mm.n_vert
    b = pl.offsets[mm.mol_ci[:, 0]] - pl.offsets[mm.mol_ci[:, 1]]  # t_p1 - t_p0 = w n + b
    fan_poly = mm.corner_poly[mm.fan_corner]
    fm = mm.fan_mol
    sign = np.where(mm.mol_p[fm, 0] == fan_poly, 1.0, -1.0)  # molecule traversed p0 -> p1
    digons = np.flatnonzero(np.array([k == "digon" for k in mm.poly_kind]))
    D = len(digons)
    dpos = np.full(P, -1)
    dpos[digons] = np.arange(D)
    i_s, i_x, i_y = M + 2 * D, M + 2 * D + 1, M + 2 * D + 2
    n = M + 2 * D + 3
    # (2) per vertex: sum around the fan of sign (w n + b) = 0
    rows = np.concatenate([2 * mm.fan_vertex, 2 * mm.fan_vertex + 1])
    closure = sp.csr_matrix((np.concatenate([sign * pl.normals[fm, 0], sign * pl.normals[fm, 1]]),
                             (rows, np.concatenate([fm, fm]))), shape=(2 * V, n))
    closure_rhs = -np.bincount(rows, np.concatenate([sign * b[fm, 0], sign * b[fm, 1]]), minlength=2 * V)
    # the digons chained by the boundary molecules (all but one: the last closes by (2))
    bm = np.flatnonzero(mm.mol_kind == KIND_BOUNDARY)[:-1]
    r = np.arange(len(bm))
    q0, q1 = dpos[mm.mol_p[bm, 0]], dpos[mm.mol_p[bm, 1]]
    chain = sp.csr_matrix((np.concatenate([np.ones(2 * len(bm)), -np.ones(2 * len(bm)),
                                           -pl.normals[bm, 0], -pl.normals[bm, 1]]),
                           (np.concatenate([2 * r, 2 * r + 1, 2 * r, 2 * r + 1, 2 * r, 2 * r + 1]),
                            np.concatenate([M + 2 * q1, M + 2 * q1 + 1, M + 2 * q0, M + 2 * q0 + 1, bm, bm]))),
                          shape=(2 * len(bm), n))
    A_eq = sp.vstack([closure, chain]).tocsr()
    b_eq = np.concatenate([closure_rhs, b[bm].reshape(-1)])
    # the bounding square of the outline corners (the digons' corners)
    oc = outline_corners(mm)
    dc = dpos[mm.corner_poly[oc]]
    k = len(oc)
    rk = np.arange(k)
    rows, cols, vals, rhs = [], [], [], []
    for d, i_min in ((0, i_x), (1, i_y)):
        off = pl.offsets[oc, d]
        base = 2 * k * d
        rows += [base + rk, base + rk]  # min - t_d <= off
        cols += [np.full(k, i_min), M + 2 * dc + d]
        vals += [np.ones(k), -np.ones(k)]
        rows += [base + k + rk] * 3  # t_d - min - s <= -off
        cols += [M + 2 * dc + d, np.full(k, i_min), np.full(k, i_s)]
        vals += [np.ones(k), -np.ones(k), -np.ones(k)]
        rhs += [off, -off]
    A_ub = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(4 * k, n))
    b_ub = np.concatenate(rhs)
    n_slack = 0
    if outline_rows:
        # the same elastic rows as the full LP, over its columns 2P + m (w) and n_full + r
        n_full = 2 * P + M + 3
        A_o, b_o, n_slack = _with_outline_rows(mm, theta, sp.csr_matrix((0, n_full)), np.zeros(0), n_full)
        A_o = A_o.tocoo()
        col = np.where(A_o.col >= n_full, A_o.col - n_full + n, A_o.col - 2 * P)
        A_o = sp.csr_matrix((A_o.data, (A_o.row, col)), shape=(A_o.shape[0], n + n_slack))
        A_ub = sp.vstack([sp.hstack([A_ub, sp.csr_matrix((A_ub.shape[0], n_slack))]), A_o]).tocsr()
        b_ub = np.concatenate([b_ub, b_o])
        A_eq = sp.hstack([A_eq, sp.csr_matrix((A_eq.shape[0], n_slack))]).tocsr()
    n_all = n + n_slack
    lb = width_lower_bounds(mm, theta, delta)
    bounds = np.empty((n_all, 2))
    bounds[:, 0], bounds[:, 1] = -np.inf, np.inf
    bounds[:M, 0] = lb
    if w_upper is not None:
        bounds[:M, 1] = np.maximum(w_upper, lb)
    bounds[M: M + 2] = 0.0
    bounds[i_s, 0] = 0.0
    bounds[n:, 0] = 0.0
    c = np.zeros(n_all)
    c[i_s] = 1.0
    c[:M] = width_weight / max(M, 1)
    c[n:] = outline_penalty
    return c, A_ub, b_ub, A_eq, b_eq, bounds, digons


def translations_from_widths(mm: MoleculeMesh, pl: Placement, w: np.ndarray) -> np.ndarray:
    """(P, 2) translations with the root polygon at the origin: t_p1 = t_p0 + w n + b along a
    breadth-first spanning tree of the polygon-molecule graph."""
    P, M = mm.n_poly, mm.n_mol
    p0, p1 = mm.mol_p[:, 0], mm.mol_p[:, 1]
    step = w[:, None] * pl.normals + pl.offsets[mm.mol_ci[:, 0]] - pl.offsets[mm.mol_ci[:, 1]]
    graph = sp.csr_matrix((np.ones(2 * M), (np.concatenate([p0, p1]), np.concatenate([p1, p0]))), shape=(P, P))
    order, pred = breadth_first_order(graph, mm.root_poly, directed=False)
    # the molecule joining each polygon to its parent, and the sign of its step that way
    delta = np.zeros((P, 2))
    forward = pred[p1] == p0
    delta[p1[forward]] = step[forward]
    backward = (pred[p0] == p1) & ~forward
    delta[p0[backward]] = -step[backward]
    t = np.zeros((P, 2))
    tl, dl, pl_ = t.tolist(), delta.tolist(), pred.tolist()
    for node in order[1:].tolist():
        parent = tl[pl_[node]]
        d = dl[node]
        tl[node] = [parent[0] + d[0], parent[1] + d[1]]
    return np.array(tl, dtype=float).reshape(P, 2)


def _solve_reduced(mm, theta, pl, delta, width_weight, w_upper, outline_rows, outline_penalty,
                   A_mol, b_mol) -> TranslationSolution:
    P, M = mm.n_poly, mm.n_mol
    c, A_ub, b_ub, A_eq, b_eq, bounds, digons = reduced_translation_lp(
        mm, theta, pl, delta, width_weight, w_upper, outline_rows, outline_penalty)
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds,
                  method=_lp_method(len(c)))
    if res.status != 0:
        return TranslationSolution(np.zeros((P, 2)), np.zeros(M), np.zeros((len(mm.corner_poly), 2)),
                                   np.inf, int(res.status), res.message)
    w = res.x[:M]
    t = translations_from_widths(mm, pl, w)
    x = project_onto_molecules(A_mol, b_mol, np.concatenate([t.reshape(-1), w]), mm.root_poly)
    t = x[: 2 * P].reshape(P, 2)
    corners = pl.offsets + t[mm.corner_poly]
    return TranslationSolution(t, x[2 * P:], corners, float(res.x[M + 2 * len(digons)]), 0, res.message)

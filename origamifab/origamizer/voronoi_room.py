"""Sequential linearisation of condition (9*) (and its outline form) for the translation LP.

Place in the pipeline: `solve` calls `refine_for_crease_room` after the first translation LP when
a boundary Voronoi vertex of some vertex-tucking molecule reaches too far: across the axis of an
edge-tucking molecule (9*), or out of the sheet across a boundary molecule's side.

With theta fixed every polygon corner is affine in the translations t, and the side directions
are constant, so for the Delaunay triangle (a, b, c) standing on a side a b of VTM(v) (apex c),
with base length L, apex offset x along the side from its midpoint and apex height h, the depth
of its circumcentre beyond the side is d = (L^2 / 4 - x^2 - h^2) / (2 h). (9*) asks
d_i + d_j <= l cos(theta / 2) for each edge-tucking molecule; at a boundary molecule's side the
circumcentre must stay inside the sheet, d <= 0. d is linearised at the current layout, the rows
are added to the translation LP (with a safety factor), and this is repeated a few times; the
exact conditions are evaluated again afterwards.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .conditions import delaunay_side_angles
from .molecules import KIND_BOUNDARY, MoleculeMesh
from .translation import Placement, TranslationSolution, solve_translation


def circumcentre_depths(mm: MoleculeMesh, corners: np.ndarray):
    """For each fan entry (the side after that corner): depth d, its gradient with respect to the
    positions of a, b, c (three (K, 2) arrays), and the corner ids a, b, c (-1: degenerate)."""
    _, _, _, apex_k = delaunay_side_angles(mm, corners, with_apex=True)
    K = len(mm.fan_corner)
    k = np.arange(K)
    nxt = np.empty(K, dtype=np.int64)
    nxt[mm.fan_prev] = k
    ca = mm.fan_corner
    cb = mm.fan_corner[nxt]
    ok = apex_k >= 0
    cc = np.where(ok, mm.fan_corner[np.maximum(apex_k, 0)], -1)
    a, b = corners[ca], corners[cb]
    c = corners[np.maximum(cc, 0)]
    ab = b - a
    L = np.linalg.norm(ab, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = ab / L[:, None]
    nu = np.stack([-u[:, 1], u[:, 0]], axis=1)  # inward normal (the molecule is ccw)
    mid = 0.5 * (a + b)
    x = np.einsum("kd,kd->k", c - mid, u)
    h = np.einsum("kd,kd->k", c - a, nu)
    ok &= (L > 1e-12 * mm.mean_edge_length) & (h > 1e-12 * mm.mean_edge_length)
    with np.errstate(invalid="ignore", divide="ignore"):
        d = (0.25 * L**2 - x**2 - h**2) / (2 * h)
        dL = L / (2 * h)
        dx = -x / h
        dh = -(0.25 * L**2 - x**2) / (2 * h**2) - 0.5
    ga = -(dL + 0.5 * dx)[:, None] * u - dh[:, None] * nu
    gb = (dL - 0.5 * dx)[:, None] * u
    gc = dx[:, None] * u + dh[:, None] * nu
    d = np.where(ok, d, -np.inf)
    return d, ga, gb, gc, np.where(ok, ca, -1), np.where(ok, cb, -1), cc


def room_rows(mm: MoleculeMesh, theta: np.ndarray, corners: np.ndarray, t: np.ndarray,
              safety: float = 0.8):
    """Linearised rows G t <= h over the translations (2P columns) for the molecules whose (9*)
    or outline room is short or nearly so; and how many places are short now."""
    d, ga, gb, gc, ca, cb, cc = circumcentre_depths(mm, corners)
    m = mm.fan_mol
    boundary = mm.mol_kind == KIND_BOUNDARY
    limit = np.where(boundary, 0.0, mm.mol_len * np.cos(0.5 * theta))
    reach = np.zeros(mm.n_mol)
    np.add.at(reach, m[ca >= 0], np.maximum(d[ca >= 0], 0.0))
    short = int((reach > limit + 1e-9 * mm.mean_edge_length).sum())
    # rows for the molecules at or near their limit, one term per end that reaches in (or nearly)
    near = reach > safety * limit - 1e-12
    near &= ~boundary | (reach > 0)
    ent = np.flatnonzero((ca >= 0) & near[m] & (d > -0.25 * np.maximum(limit[m], mm.mean_edge_length)))
    if len(ent) == 0:
        return sp.csr_matrix((0, 2 * mm.n_poly)), np.zeros(0), short
    mols, row = np.unique(m[ent], return_inverse=True)
    pa, pb, pc = mm.corner_poly[ca[ent]], mm.corner_poly[cb[ent]], mm.corner_poly[cc[ent]]
    rows = np.repeat(row, 6)
    cols = np.stack([2 * pa, 2 * pa + 1, 2 * pb, 2 * pb + 1, 2 * pc, 2 * pc + 1], axis=1).ravel()
    vals = np.concatenate([ga[ent], gb[ent], gc[ent]], axis=1).ravel()
    G = sp.csr_matrix((vals, (rows, cols)), shape=(len(mols), 2 * mm.n_poly))
    g_dot_t0 = (np.einsum("kd,kd->k", ga[ent], t[pa]) + np.einsum("kd,kd->k", gb[ent], t[pb])
                + np.einsum("kd,kd->k", gc[ent], t[pc]))
    const = np.zeros(len(mols))
    np.add.at(const, row, d[ent] - g_dot_t0)
    margin = np.where(boundary[mols], 1e-3 * mm.mean_edge_length, 0.0)
    return G, safety * limit[mols] - margin - const, short


def refine_for_crease_room(mm: MoleculeMesh, theta: np.ndarray, pl: Placement, delta: float,
                           tr: TranslationSolution, rounds: int = 6) -> TranslationSolution:
    """Re-solve the translation LP with the linearised rows added, until no place is short (or
    the rows make the LP infeasible: then the last feasible solution is returned)."""
    stack_G, stack_h = [], []
    for _ in range(rounds):
        G, h, short = room_rows(mm, theta, tr.corners, tr.t)
        if short == 0:
            break
        stack_G.append(G)
        stack_h.append(h)
        new = solve_translation(mm, theta, pl, delta, extra_ub=(sp.vstack(stack_G).tocsr(),
                                                                np.concatenate(stack_h)))
        if new.status != 0:
            break
        tr = new
    return tr

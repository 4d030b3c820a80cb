"""The paper's own mapping scheme (Algorithm 1): penalty gradient descent with line search, each
step projected onto the equality constraints through a precomputed factorisation of C C^T.
Selected by solve(disk, method="paper"); kept as the baseline our LP method is measured against.

Place in the pipeline: `solve` calls `map_paper` instead of `map_lp`; everything before
(preprocessing) and after (splitting, the condition report, the sheet's rotation) is shared.

Rotation step: theta = C+ g + (I - C+ C) theta_0 from theta_0 = 0 (the least-norm solution),
then, while (4), (6), (8) fail, theta -= a P grad E_theta, with E_theta the sum of squared
violations, P = I - C+ C the projection, and a found by backtracking line search.
Translation step: the widths alone are the unknowns, C_w w = b being equation (2) at every vertex
(two rows; w(j, i) = w(i, j) + 2 l sin(theta / 2) puts the sine terms into b); w = C_w+ b, then
the same projected descent on E_(5,7), the squared violations of (5) and (7) (with the same
width margin as our method). Deviation from the paper: E_(19) (angles of Delaunay triangles)
is not in the penalty; (19), like every other condition, is evaluated on the result. There is
no compactness objective (the paper has none). The polygons are then placed from theta and w
along a spanning tree.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from ..errors import DesignError
from .molecules import KIND_BOUNDARY, MoleculeMesh
from .translation import place_rotations

MAX_ITERATIONS = 20000
MAX_SECONDS = 60.0


class _Projector:
    """x -> the nearest point of {C x = rhs} and v -> (I - C+ C) v, with C C^T factorised once."""

    def __init__(self, C: sp.csr_matrix, rhs: np.ndarray):
        self.C = C.tocsr()
        CCt = (self.C @ self.C.T).tocsc()
        try:
            self.lu = splu(CCt)
        except RuntimeError:
            eps = 1e-12 * float(CCt.diagonal().max())
            self.lu = splu((CCt + eps * sp.eye(CCt.shape[0])).tocsc())
        self.rhs = rhs

    def particular(self) -> np.ndarray:
        return self.C.T @ self.lu.solve(self.rhs)

    def project(self, x: np.ndarray) -> np.ndarray:
        return x + self.C.T @ self.lu.solve(self.rhs - self.C @ x)

    def tangent(self, v: np.ndarray) -> np.ndarray:
        return v - self.C.T @ self.lu.solve(self.C @ v)


def _descend(energy, x: np.ndarray, proj: _Projector, done, deadline: float) -> tuple[np.ndarray, int]:
    """Projected gradient descent with backtracking (Armijo) line search until done(x)."""
    step = 1.0
    it = 0
    e, g = energy(x)
    while not done(x) and it < MAX_ITERATIONS and time.perf_counter() < deadline:
        d = proj.tangent(g)
        dd = float(d @ d)
        if dd < 1e-30:
            break
        step = min(step * 4.0, 1e6)
        while True:
            x_new = x - step * d
            e_new, g_new = energy(x_new)
            if e_new <= e - 1e-4 * step * dd or step < 1e-14:
                break
            step *= 0.5
        x, e, g = x_new, e_new, g_new
        it += 1
        if step < 1e-14:
            break
    return x, it


def theta_energy(mm: MoleculeMesh, margin: float):
    """E_theta (sum of squared violations of (4), (6), (8)) and its gradient."""
    T = mm.exterior_rows
    TT = T.T.tocsr()
    bmol = mm.mol_kind == KIND_BOUNDARY
    upper = np.pi - margin

    def energy(theta: np.ndarray):
        g = np.zeros_like(theta)
        v4 = np.where(bmol, np.maximum(np.pi - theta, 0.0), 0.0)
        v6 = np.where(bmol, 0.0, np.maximum(np.abs(theta) - upper, 0.0))
        big = mm.fan_alpha + T @ theta
        lo = np.maximum(-big, 0.0)
        hi = np.maximum(big - upper, 0.0)
        e = float(v4 @ v4 + v6 @ v6 + lo @ lo + hi @ hi)
        g += -2 * v4 + 2 * v6 * np.sign(theta)
        g += TT @ (-2 * lo + 2 * hi)
        return e, g

    def satisfied(theta: np.ndarray) -> bool:
        big = mm.fan_alpha + T @ theta
        return bool((theta[bmol] >= np.pi).all() and (np.abs(theta[~bmol]) <= upper).all()
                    and (big >= 0).all() and (big <= upper).all())

    return energy, satisfied


def width_system(mm: MoleculeMesh, theta: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """C_w w = b: equation (2) at every vertex, the side after fan entry k having direction
    phi_k (cumulative exterior angles) and width w_m, or w_m + 2 l sin(theta / 2) seen from j."""
    big = mm.fan_alpha + mm.exterior_rows @ theta
    cum = np.cumsum(big)
    phi = cum - np.concatenate([[0.0], cum])[mm.fan_start[:-1]][mm.fan_vertex]
    m = mm.fan_mol
    rows = np.concatenate([2 * mm.fan_vertex, 2 * mm.fan_vertex + 1])
    cols = np.concatenate([m, m])
    vals = np.concatenate([np.cos(phi), np.sin(phi)])
    C = sp.csr_matrix((vals, (rows, cols)), shape=(2 * mm.n_vert, mm.n_mol))
    extra = np.where(mm.fan_sign < 0, 2 * mm.mol_len[m] * np.sin(0.5 * theta[m]), 0.0)
    b = np.zeros(2 * mm.n_vert)
    np.add.at(b, 2 * mm.fan_vertex, -extra * np.cos(phi))
    np.add.at(b, 2 * mm.fan_vertex + 1, -extra * np.sin(phi))
    return C, b


def width_energy(mm: MoleculeMesh, theta: np.ndarray, delta: float):
    """E_(5,7) (squared violations of w(i, j), w(j, i) >= delta; w(i, o) >= delta) and gradient."""
    other = 2 * mm.mol_len * np.sin(0.5 * theta)
    inner = mm.mol_kind != KIND_BOUNDARY

    def energy(w: np.ndarray):
        a = np.maximum(delta - w, 0.0)
        b = np.where(inner, np.maximum(delta - (w + other), 0.0), 0.0)
        return float(a @ a + b @ b), -2 * a - 2 * b

    def satisfied(w: np.ndarray) -> bool:
        return bool((w >= delta - 1e-12).all() and (w + other >= delta - 1e-12)[inner].all())

    return energy, satisfied


def place_from_widths(mm: MoleculeMesh, theta: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Corner coordinates: polygons rotated by rho (from theta), translated along a spanning tree
    so that every tree molecule is its trapezoid (the others close by (2))."""
    from scipy.sparse.csgraph import breadth_first_order

    pl = place_rotations(mm, theta)
    P = mm.n_poly
    p0, p1 = mm.mol_p[:, 0], mm.mol_p[:, 1]
    graph = sp.csr_matrix((np.ones(2 * mm.n_mol), (np.concatenate([p0, p1]), np.concatenate([p1, p0]))),
                          shape=(P, P))
    order, pred = breadth_first_order(graph, mm.root_poly, directed=False)
    link = {(a, b): m for m, (a, b) in enumerate(zip(p0.tolist(), p1.tolist()))}
    t = np.zeros((P, 2))
    off = pl.offsets
    for node in order[1:].tolist():
        parent = int(pred[node])
        if (parent, node) in link:  # parent is p0: t1 = t0 + w n + off0(i) - off1(i)
            m = link[(parent, node)]
            t[node] = t[parent] + w[m] * pl.normals[m] + off[mm.mol_ci[m, 0]] - off[mm.mol_ci[m, 1]]
        else:
            m = link[(node, parent)]
            t[node] = t[parent] - w[m] * pl.normals[m] - off[mm.mol_ci[m, 0]] + off[mm.mol_ci[m, 1]]
    return off + t[mm.corner_poly]


def map_paper(mm: MoleculeMesh, opts):
    """Algorithm 1: the rotation descent, the translation descent, and while (5) fails the
    remapping of Section 6.5 (barycentric target, theta restarted from it), at most
    `opts.remap_steps` times. Returns a Mapping."""
    from .remap import remap_target
    from .solve import Mapping, outline_points, smallest_square

    deadline = time.perf_counter() + MAX_SECONDS
    margin = 1e-3  # the strict sides of (6) and (8)
    delta = opts.min_width * mm.mean_edge_length
    proj_t = _Projector(mm.theta_rows, mm.gauss_area)
    e_t, ok_t = theta_energy(mm, margin)
    theta = proj_t.particular()
    steps = [0, 0]
    for outer in range(1 + opts.remap_steps):
        theta, it_t = _descend(e_t, theta, proj_t, ok_t, deadline)
        steps[0] += it_t
        theta = proj_t.project(theta)
        if not ok_t(theta):
            raise DesignError("the paper's method found no rotation satisfying (4), (6), (8) "
                              f"(after {steps[0]} steps); try method 'lp'")
        C_w, b = width_system(mm, theta)
        proj_w = _Projector(C_w, b)
        e_w, ok_w = width_energy(mm, theta, delta)
        w, it_w = _descend(e_w, proj_w.particular(), proj_w, ok_w, deadline)
        steps[1] += it_w
        w = proj_w.project(w)
        if ok_w(w):
            corners = place_from_widths(mm, theta, w)
            side, _ = smallest_square(outline_points(mm, corners))
            return Mapping(mm, theta, w, corners, side, outer > 0, float(outer), tuple(steps))
        theta = proj_t.project(remap_target(mm, theta))
    raise DesignError("the paper's method found no widths satisfying (5), (7) even after "
                      f"remapping ({steps[1]} steps); try method 'lp'")

"""Remapping (paper Section 6.5): new target rotations from a barycentric embedding, used when the
translation step has no solution for the rotations found first.

Place in the pipeline: `solve` calls `remap_target` when `solve_translation` is infeasible, then
re-runs the rotation LP near the returned target.

With the polygons shrunk to points, the molecule mesh is a planar graph: one node per polygon
(surface polygons and digons), one segment per molecule, and the vertex-tucking molecules are
its faces. The translation step has a solution when this graph can be drawn without crossings
with the segment directions that theta prescribes (Section 6.4). A barycentric (Tutte) embedding
with the digons pinned on a circle, in boundary order, is such a drawing (i). Its turning angles
at the corners of each face are the targets Theta_target (ii); the theta that best reproduces
them through (3), in the least-squares sense and subject to (1), is the new target (iii), and
the rotation LP then finds the valid theta nearest to it (iv).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from .molecules import KIND_BOUNDARY, MoleculeMesh


def barycentric_embedding(mm: MoleculeMesh, weights: np.ndarray | None = None) -> np.ndarray:
    """(P, 2) node positions: digons pinned on the unit circle in boundary order, spaced by
    edge length, every surface polygon at the weighted mean of its neighbours."""
    P = mm.n_poly
    bmol = np.flatnonzero(mm.mol_kind == KIND_BOUNDARY)
    # the outline cycle: bmol at v joins the digon entering v (p0) to the digon leaving v (p1)
    nxt = dict(zip(mm.mol_p[bmol, 0].tolist(), mm.mol_p[bmol, 1].tolist()))
    start = int(mm.mol_p[bmol[0], 0])
    cycle = [start]
    while nxt[cycle[-1]] != start:
        cycle.append(nxt[cycle[-1]])
    lengths = np.array([np.linalg.norm(mm.poly_uv[d][1] - mm.poly_uv[d][0]) for d in cycle])
    s = np.concatenate([[0.0], np.cumsum(lengths)[:-1]]) + 0.5 * lengths
    ang = 2 * np.pi * s / lengths.sum()
    pos = np.zeros((P, 2))
    pos[cycle] = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    pinned = np.zeros(P, dtype=bool)
    pinned[cycle] = True
    w = np.ones(mm.n_mol) if weights is None else weights
    p0, p1 = mm.mol_p[:, 0], mm.mol_p[:, 1]
    W = sp.csr_matrix((np.concatenate([w, w]), (np.concatenate([p0, p1]), np.concatenate([p1, p0]))),
                      shape=(P, P))
    L = (sp.diags(np.asarray(W.sum(axis=1)).ravel()) - W).tocsr()
    free = np.flatnonzero(~pinned)
    if len(free):
        L_ff = L[free][:, free].tocsc()
        rhs = -(L[free][:, np.flatnonzero(pinned)] @ pos[pinned])
        pos[free] = np.column_stack([spsolve(L_ff, rhs[:, 0]), spsolve(L_ff, rhs[:, 1])])
    return pos


def target_exterior_angles(mm: MoleculeMesh, pos: np.ndarray) -> np.ndarray:
    """(K,) turning angle of each vertex-tucking corner in the embedding (face traversed ccw)."""
    poly = mm.corner_poly[mm.fan_corner]
    nxt = np.empty_like(poly)
    prev = mm.fan_prev
    nxt[prev] = poly  # the corner after entry prev[k] is k
    d_out = pos[nxt] - pos[poly]
    d_in = pos[poly] - pos[poly[prev]]
    a = np.arctan2(d_out[:, 1], d_out[:, 0]) - np.arctan2(d_in[:, 1], d_in[:, 0])
    return (a + np.pi) % (2 * np.pi) - np.pi


def remap_target(mm: MoleculeMesh, reference: np.ndarray, regularisation: float = 1e-3,
                 weights: np.ndarray | None = None) -> np.ndarray:
    """Target theta: least squares of (3) against the embedding's angles, subject to (1), with a
    small pull towards `reference` so the problem is well posed."""
    pos = barycentric_embedding(mm, weights)
    big_theta = target_exterior_angles(mm, pos)
    T = mm.exterior_rows
    C = mm.theta_rows
    M = mm.n_mol
    mu = regularisation
    H = (T.T @ T + mu * sp.eye(M)).tocsr()
    rhs = T.T @ (big_theta - mm.fan_alpha) + mu * reference
    K = sp.bmat([[H, C.T], [C, None]]).tocsc()
    sol = spsolve(K, np.concatenate([rhs, mm.gauss_area]))
    return sol[:M]

"""The rotation step (paper Section 6.2) as linear programs: theta from (1), (4), (6), (8).

Place in the pipeline: `solve` calls `solve_theta` after `build_molecules`; the translation step
then works with theta fixed.

Equality (1) is C_theta theta = g. The inequalities are linear in theta:
(4) theta(i, o) >= pi for boundary molecules, (6) |theta(i, j)| <= pi - t for the others,
(8) 0 <= Theta_m <= pi - t for every vertex-tucking corner (Theta = alpha + T theta, (3)), and
at each boundary vertex the two outline corners' Theta sum to at most 3 pi / 2 - room (a
necessary condition for 9o, see outline_pair_rows). The target is the even spread of (1)
(least-norm theta on the edge-tucking molecules; the boundary molecules take the rest), kept as
it is when it is valid with margin; otherwise the LP finds the valid theta nearest to it (the
largest change first, then the sum of changes), with the margin t at least the target's own
(and at least margin_floor, at most margin_cap); only when that is infeasible is the best
margin found first and a fraction of it asked. The result is projected exactly onto (1) (the
LP meets it to about 1e-9; the projection to 1e-15).

The nearest-theta LP has many optimal solutions (only the largest change and the sum of changes
are priced); which vertex HiGHS returns is arbitrary but deterministic, and the translation's
sheet depends on it: on the bunny's cuts the square's side differs by 5-10 % between two
optimal thetas of equal objective. A tie-break that predicts the sheet would be worth having.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog
from scipy.sparse.linalg import splu

from ..errors import DesignError
from ..mesh.ties import TIE, rounded
from .molecules import KIND_BOUNDARY, MoleculeMesh

# The LP meets bounds to about 1e-7 and the projection onto (1) moves theta by as much: the
# non-strict bounds (4) and the lower side of (8) are asked with this much to spare.
_HAIR = 1e-6
# how far below 3 pi / 2 the two outline corners of a boundary molecule must keep their sum
OUTLINE_ROOM = 0.0


@dataclass
class ThetaSolution:
    theta: np.ndarray  # (M,) theta(i, j) per molecule
    margin: float  # the margin t the returned theta has


def least_squares_theta(mm: MoleculeMesh) -> np.ndarray:
    """The even spread of (1): least-norm theta on the edge-tucking molecules subject to (1) at
    the interior vertices; each boundary molecule then takes what its vertex still needs (so a
    flat disk gets theta = 0 inside)."""
    C = mm.theta_rows.tocsr()
    g = mm.gauss_area
    inner = np.flatnonzero(mm.mol_kind != KIND_BOUNDARY)
    bmol = np.flatnonzero(mm.mol_kind == KIND_BOUNDARY)
    interior_v = np.flatnonzero(~mm.vertex_boundary)
    theta = np.zeros(mm.n_mol)
    if len(interior_v):
        Ci = C[interior_v][:, inner]
        lam = splu((Ci @ Ci.T).tocsc()).solve(g[interior_v])
        theta[inner] = Ci.T @ lam
    bv = mm.mol_i[bmol]
    theta[bmol] = g[bv] - (C[bv][:, inner] @ theta[inner])
    return theta


def project_theta(mm: MoleculeMesh, theta: np.ndarray) -> np.ndarray:
    """The nearest theta (Euclidean) that satisfies (1) exactly."""
    C = mm.theta_rows
    A = (C @ C.T).tocsc()
    return theta + C.T @ splu(A).solve(mm.gauss_area - C @ theta)


def _inequalities(mm: MoleculeMesh, extra_cols: int, room: float | np.ndarray = OUTLINE_ROOM):
    """Rows of the inequalities (6) and (8) in the form A [theta, t, extra...] <= b."""
    M = mm.n_mol
    n = M + 1 + extra_cols
    T = mm.exterior_rows
    K = T.shape[0]
    inner = np.flatnonzero(mm.mol_kind != KIND_BOUNDARY)
    eye_inner = sp.csr_matrix((np.ones(len(inner)), (np.arange(len(inner)), inner)), shape=(len(inner), n))
    t_col = sp.csr_matrix((np.ones(len(inner)), (np.arange(len(inner)), np.full(len(inner), M))), shape=(len(inner), n))
    tk = sp.csr_matrix((np.ones(K), (np.arange(K), np.full(K, M))), shape=(K, n))
    Tn = sp.hstack([T, sp.csr_matrix((K, 1 + extra_cols))]).tocsr()
    R, r = outline_pair_rows(mm, room)
    Rn = sp.hstack([R, sp.csr_matrix((R.shape[0], 1 + extra_cols))]).tocsr()
    A = sp.vstack([
        eye_inner + t_col,  # theta + t <= pi
        -eye_inner + t_col,  # -theta + t <= pi
        Tn + tk,  # Theta + t <= pi  ->  T theta + t <= pi - alpha
        -Tn,  # Theta >= 0  ->  -T theta <= alpha (less a hair, so rounding keeps it >= 0)
        Rn,  # the two outline corners of a boundary molecule (condition 9o)
    ]).tocsr()
    b = np.concatenate([
        np.full(len(inner), np.pi),
        np.full(len(inner), np.pi),
        np.pi - mm.fan_alpha,
        mm.fan_alpha - _HAIR,
        r,
    ])
    return A, b


def outline_pair_rows(mm: MoleculeMesh, room: float | np.ndarray = OUTLINE_ROOM) -> tuple[sp.csr_matrix, np.ndarray]:
    """Rows R theta <= r: at each boundary vertex, the exterior angles at the molecule's two
    outline corners sum to at most 3 pi / 2 - room (room: a number, or one per disk vertex).
    Necessary for condition 9o: a convex
    molecule lies inside the triangle its outline side makes with the two adjacent sides, so it
    sees the outline side under at least pi - psi_a - psi_b (psi = pi - Theta the interior
    angles), and that must not exceed pi / 2. (A one-face boundary vertex's molecule is that
    triangle, so there it is also sufficient.)"""
    T = mm.exterior_rows
    v = np.flatnonzero(mm.vertex_boundary)
    first, last = mm.fan_start[v], mm.fan_start[v + 1] - 1
    R = (T[first] + T[last]).tocsr()
    room_v = np.broadcast_to(np.asarray(room, dtype=float), (mm.n_vert,))[v]
    r = 1.5 * np.pi - room_v - mm.fan_alpha[first] - mm.fan_alpha[last]
    return R, r


def _bounds(mm: MoleculeMesh, extra: list[tuple[float | None, float | None]], t_low: float = 0.0,
            flat: np.ndarray | None = None):
    bounds = [(np.pi + _HAIR, 2 * np.pi) if k == KIND_BOUNDARY else (-np.pi, np.pi) for k in mm.mol_kind]
    for m in ([] if flat is None else flat.tolist()):
        bounds[m] = (0.0, 0.0)
    bounds.append((t_low, np.pi / 2))
    return bounds + extra


def solve_theta(mm: MoleculeMesh, margin_fraction: float = 0.5, margin_cap: float = np.pi / 6,
                target: np.ndarray | None = None, spread_weight: float = 1.0,
                margin_floor: float = np.pi / 12,
                outline_room: float | np.ndarray = OUTLINE_ROOM,
                flat: np.ndarray | None = None) -> ThetaSolution:
    """Solve the rotation step; raise DesignError when (1), (4), (6), (8) have no solution.

    target: the theta to stay close to (default: the even least-squares spread of (1)).
    outline_room: see outline_pair_rows. flat: molecules held at theta = 0 (rectangles, which
    edge splitting can divide without making a vertex molecule concave)."""
    M = mm.n_mol
    C = mm.theta_rows
    g = mm.gauss_area
    ref = least_squares_theta(mm) if target is None else target
    t_ref = max(upper_margin(mm, ref), 0.0)
    flat_ok = flat is None or len(flat) == 0 or np.abs(ref[flat]).max() < 1e-12
    if flat_ok and theta_margin(mm, ref, outline_room) >= -1e-12 and t_ref >= margin_floor:  # the target is valid as it is
        theta = project_theta(mm, ref)
        return ThetaSolution(theta=theta, margin=theta_margin(mm, theta, outline_room))
    # ask for the target's own margin on the sides that take one (the even spread is left alone
    # where it is valid), but at least margin_floor and at most margin_cap; only when that is
    # impossible, find the best margin and ask for margin_fraction of it
    want = min(margin_cap, max(t_ref, margin_floor))
    res2 = _closest(mm, ref, want, spread_weight, outline_room, flat)
    t_max = want
    if res2.status != 0:
        A_eq = sp.hstack([C, sp.csr_matrix((C.shape[0], 1))]).tocsr()
        A_ub, b_ub = _inequalities(mm, 0, outline_room)
        c = np.zeros(M + 1)
        c[M] = -1.0
        res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=g,
                      bounds=_bounds(mm, [], t_low=-np.pi, flat=flat), method="highs")
        if res.status != 0 or res.x[M] < -1e-9:
            raise DesignError(_theta_failure(mm, res))
        t_max = float(res.x[M])
        res2 = _closest(mm, ref, min(margin_fraction * t_max, want), spread_weight, outline_room, flat)
        if res2.status != 0:
            res2 = res
    theta = project_theta(mm, res2.x[:M])
    return ThetaSolution(theta=theta, margin=theta_margin(mm, theta, outline_room))


def _closest(mm: MoleculeMesh, ref: np.ndarray, t_req: float, spread_weight: float,
             room: float | np.ndarray = OUTLINE_ROOM, flat: np.ndarray | None = None):
    """The LP: theta satisfying (1), (4), (6), (8) with margin t_req, nearest to ref.

    theta = ref + p - q with p, q >= 0; minimise z + spread_weight / M * sum(p + q) with
    z >= p + q for every molecule (the largest change first, so a needed change is spread over
    many molecules, not a few). The margin t is a constant here (it only tightens rows, so the
    LP over t would take t = t_req), which turns (4), (6) and the holding into bounds on p and
    q. res.x[:M] is theta, res.x[M] = t_req, as in the margin LP."""
    M = mm.n_mol
    C = mm.theta_rows.tocsr()
    g = mm.gauss_area
    T = mm.exterior_rows.tocsr()
    boundary = mm.mol_kind == KIND_BOUNDARY
    lo = np.where(boundary, np.pi + _HAIR, -np.pi + t_req)
    hi = np.where(boundary, 2 * np.pi, np.pi - t_req)
    if flat is not None and len(flat):
        lo[flat] = hi[flat] = 0.0
    # theta in [lo, hi] <=> p in [max(0, lo - ref), max(0, hi - ref)], q likewise (see above)
    p_bounds = np.stack([np.maximum(0.0, lo - ref), np.maximum(0.0, hi - ref)], axis=1)
    q_bounds = np.stack([np.maximum(0.0, ref - hi), np.maximum(0.0, ref - lo)], axis=1)
    if (lo > hi + 1e-15).any():
        return _Infeasible()
    R, r = outline_pair_rows(mm, room)
    I = sp.eye(M, format="csr")
    big_ref = mm.fan_alpha + T @ ref
    A_ub = sp.vstack([
        sp.hstack([T, -T, sp.csr_matrix((T.shape[0], 1))]),  # Theta <= pi - t_req
        sp.hstack([-T, T, sp.csr_matrix((T.shape[0], 1))]),  # Theta >= hair
        sp.hstack([R, -R, sp.csr_matrix((R.shape[0], 1))]),  # outline pairs
        sp.hstack([I, I, -sp.csr_matrix(np.ones((M, 1)))]),  # p + q <= z
    ]).tocsr()
    b_ub = np.concatenate([np.pi - t_req - big_ref, big_ref - _HAIR, r - R @ ref, np.zeros(M)])
    A_eq = sp.hstack([C, -C, sp.csr_matrix((C.shape[0], 1))]).tocsr()
    b_eq = g - C @ ref
    c = np.concatenate([np.full(2 * M, spread_weight / M), [1.0]])
    bounds = np.vstack([p_bounds, q_bounds, [[0.0, np.inf]]])
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status == 0:
        res.x = np.concatenate([ref + res.x[:M] - res.x[M:2 * M], [t_req]])
    return res


class _Infeasible:
    """What _closest returns when the bounds alone contradict each other."""

    status = 2
    message = "the bounds on theta are contradictory"


def upper_margin(mm: MoleculeMesh, theta: np.ndarray) -> float:
    """The smallest slack of the sides of (6) and (8) that carry the LP's margin t."""
    inner = mm.mol_kind != KIND_BOUNDARY
    big_theta = mm.fan_alpha + mm.exterior_rows @ theta
    return float(min((np.pi - np.abs(theta[inner])).min(initial=np.pi), (np.pi - big_theta).min()))


def theta_margin(mm: MoleculeMesh, theta: np.ndarray, room: float | np.ndarray = OUTLINE_ROOM) -> float:
    """The smallest slack of (4), (6), (8) (upper side margins as in the LP)."""
    inner = mm.mol_kind != KIND_BOUNDARY
    big_theta = mm.fan_alpha + mm.exterior_rows @ theta
    R, r = outline_pair_rows(mm, room)
    parts = [np.pi - np.abs(theta[inner]), theta[~inner] - np.pi, np.pi - big_theta, big_theta,
             r - R @ theta]
    return float(min(p.min() for p in parts if len(p)))


def _theta_failure(mm: MoleculeMesh, res) -> str:
    worst = int(np.argmin(rounded(mm.gauss_area, TIE)))  # the first of those that tie (mesh.ties)
    return (
        "no rotation satisfies conditions (1), (4), (6), (8) (HiGHS: "
        f"{res.message.strip().rstrip('.')}); the Gauss area is most negative at disk vertex {worst} "
        f"(mesh vertex {int(mm.disk.vertex_origin[worst])}): add a cut through that vertex or "
        "choose another root"
    )

"""The exact folded form (issue 4 item 4): CreasePattern + input mesh -> CreasePattern whose
foldedForm frame is isometric face by face, or a DesignError saying where it is not.

Place in the pipeline: after `crease` (which writes an approximate folded form: surface faces
exact, tucks as flat fins) and `crimp.add_crimps` (the crimp creases that give the tucks room to
turn), before the writers.

Method, from the crease pattern and the mesh only:
- Fixed points: every corner of a surface face sits at s * its mesh vertex (snapped to the
  nearest scaled mesh vertex; a corner that is on no mesh vertex keeps crease's exact position).
- Flat valleys: a valley at +180 (ETM axes, Voronoi edges) folds flat, so the two faces beside it
  are mirror images and each corner coincides with its mirror corner. Those corners are merged
  into one unknown (union-find over the reflections). Solving with them apart is singular at the
  solution (a flat fold is a bifurcation point of the distance equations: Gauss-Newton crawls).
- Equations: for every face every pair of corners (sides and diagonals) keeps its length on the
  sheet: r = (|X_a - X_b| - d_ab) / d_ab, a sparse system in the free points' coordinates.
- Tucks behind the surface: every point of an edge tuck stays behind the planes of the faces on
  its edge; every point of a vertex tuck behind the plane of every face around its vertex where
  that vertex is locally convex; at a saddle first behind every face around it too (the cone
  that holds its joint axis: below every plane of the fan is below the surface), and where that
  tuck does not fold, behind the face over each point seen along the joint axis (re-chosen after
  each solve: between two points each behind the face over it, a tuck face can still cross a
  face of the fan, the bunny's vertices 1, 74, 77); first of all with the free points of the
  edge tucks (the fins' crimped ends) behind every face around the nearer end of their edge too,
  where that vertex is convex or has such a cone (a fin's end can cross a face there: the
  bunny's fin of edge 369); all by MARGIN_REL of the mean edge, as one-sided residuals
  max(0, n.X - c) / edge. On a closed mesh a point that still reaches through the solid is held
  behind the face it came out of (an active set, OUTSIDE_ROUNDS rounds). Then a tuck face that
  crosses a mesh face near its molecule (of the fans at its vertex or its edge's ends, or next
  to them: between two points inside the solid a face can still pass out through a concave
  fold of the surface, as at the bunny's vertices 115, 138 and 141) has its points in front of
  that face held behind it too, kept where its group still folds (CROSSING_ROUNDS rounds; a
  crossing farther off reaches through the solid, which the sinks mend).
- Decomposition: the middle of every fin (between its two crimped ends) is held flat in the plane
  bisecting the mesh's dihedral angle (Fins; turned a little where that plane runs in front of
  the surface around the edge's end: the bunny's edges 268, 364, 390; on the diagonal of a face
  that solve triangulated, straight behind that face); that splits the problem into one small
  group of points per vertex tuck, each solved on its own by Levenberg-Marquardt (a group is a
  strip of faces: in reverse Cuthill-McKee order its normal equations are banded, solved by
  banded Cholesky): first the lengths alone from
  crease's approximate form (to START_TOL), then with
  the half-spaces (to `tol`). A group that fails is tried again from an umbrella around its joint
  axis; then held by SMALL_MARGINS behind the surface (a tuck whose exact form lies closer to it
  than MARGIN_REL; the genus-2 slab's vertex 13); then from RESTARTS seeded random
  perturbations, its lengths solved by a dogleg trust
  region (scipy's least_squares, "dogbox"), which escapes the flat folds that trap
  Levenberg-Marquardt (crimps folded fully back; a failing group's local minimum is often one);
  on the disk's boundary (a boundary edge, or a copy of a cut edge, whose fin's far side is
  on the sheet's outline) with those fins turned by BOUNDARY_TURNS towards or away from their
  faces (a cut edge's fin only as far as it stays behind both faces: the bunny's vertex 192,
  whose fins' bisecting planes leave the tuck between them too little paper), the groups at
  the fins' other ends solved again; then with the fins around it free to turn; then with one
  fin next to it, or two, turned about its edge by FIN_TURNS (a fin between two faces only as
  far as it stays behind both; the turns that keep the fins behind the fans at their ends tried
  first), the tucks at the fins' other ends solved again (the bunny's vertex 29: a point of a
  thin split fin's end in front of a face); then fold_exact
  stops with a DesignError
  naming that vertex tuck (keep_going: after trying all, with how many failed).
- Then every group is polished to POLISH_TOL (at most POLISH_ITER steps, lengths alone: the sinks'
  cuts make thin faces whose diagonals magnify length errors 100-fold).
- Then every edge's fold angle is the signed dihedral angle of the folded faces (FOLD's sign), its
  assignment follows the sign (the crimp creases, "U" until now, get theirs here; a Voronoi
  "mountain" the folded form bends the other way becomes a valley), and the result is checked
  (pattern.verify_folded): isometry within 1e-6, surface on the mesh, tucks inside and no tuck
  face crossing a surface face (check_hidden; with hidden=False left to the caller: design runs
  them after the sink folds), each assignment agreeing with its angle (flat_crimp_signs first
  gives one of each fully flat crimp pair its mountain, for Maekawa's theorem).

What works and what does not (measured, tests/bench/bench_folded.py): the designed cube,
octahedron, saddle, bump (0.1-1 s) and torus (~5 s: its layout split for (11) has 1400 faces)
fold exactly, and every tuck is then hidden; so do 11 of 12 random 2 x 2 height fields. The
twelfth fails at a boundary tuck that is a long thin spike between two wide boundary fins
(stretched 60%, from every start tried). design --fold exact splits the edge molecules where
the width condition (11) or the tuck angle condition (10) fails (solve's split_11 and split_10,
Section 7): where (10) fails badly tucks rarely fold (the bunny's 9 failing tucks of 220 were all
at vertices with (10) below -0.3), and an edge tuck wider than (11) allows reaches out of the
proxy. On the bunny every vertex tuck then folds (74 s) and the sinks bring 34 of them within the
proxy (some were 13 d' deep), but 82 tuck faces still cross surface faces: mostly the fin of
edge 390 at vertex 29 (where a fin is turned by the fallback), a few other fins' ends, and
vertex 115's and 138's tucks, which reach faces elsewhere. The half-spaces hold tuck points
behind planes, not tuck faces behind the surface; where the surface is not convex that is not
always enough. A flat crease (+-180) keeps
its designed sign, except in a fully flat crimp pair, where one becomes a mountain (Maekawa);
the layer order that decides which one is not computed, and Maekawa is reported
(check_maekawa), not enforced.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import DesignError
from ..mesh.polymesh import PolyMesh
from ..mesh.topology import Topology
from ..pattern.crease_pattern import CreasePattern
from ..pattern.verify_folded import (check_angles, check_crossing, check_inside, check_isometry, check_surface,
                                     crossing_triangles, face_pairs, fan_triangles, fully_flat_vertices, is_closed,
                                     mesh_triangles, signed_fold_angles, winding_numbers)
from .tuck_proxy import joint_axes, mean_edge_length

MAX_ITER = 20000  # Levenberg-Marquardt steps per solve (slow near flat crimps; a stalled one stops sooner)
TOL = 1e-8  # the solver stops at this largest relative length residual
POLISH_TOL, POLISH_ITER = 1e-10, 100  # then every group is polished to this, in at most so many steps
START_TOL = 1e-2  # the first solve (lengths alone) only needs to get this close
ISOMETRY_TOL = 1e-6  # largest relative length error accepted (issue 4: every side and diagonal within 1e-6)
RESTARTS = 6  # random starts tried for a group that fails from its own
RESTART_NFEV = 2000  # dogleg evaluations per random start
RESTART_MAX_POINTS = 30  # larger groups are not restarted (a start costs seconds there; none helped the bunny)
STALL_STEPS = 200  # a solve that gains less than 1% in this many steps has stalled
SECTOR_ROUNDS = 4  # re-choices of the faces over the tuck points at saddle vertices
OUTSIDE_ROUNDS = 6  # rounds of holding points that reach through a closed solid behind its faces
CROSSING_ROUNDS = 4  # rounds of holding the points of tuck faces that cross a face near them behind it
MARGIN_REL = 1e-3  # tuck points stay this far (x the mean mesh edge) behind the surface planes
SMALL_MARGINS = (3e-4, 1e-4, 3e-5)  # tried for a tuck that fails with MARGIN_REL (it lies closer to the surface)
MERGE_REL = 1e-7  # mirror corners closer than this times the pattern size are the same corner
BOUNDARY_TURNS = (0.5, -0.5, 1.0, -1.0)  # radians: turns tried for the fins on the disk's boundary
FIN_TURNS = (0.45, -0.45, 0.9, -0.9)  # radians: turns tried for one or two fins next to a failed tuck
FIN_CLEARANCE = 0.05  # a fin between two faces turns only while this far behind both (a sine)
MAX_FIN_CHOICES = 32  # turns of the fins next to a failed tuck tried at most (singles first)
TURN_ITER = 3000  # Levenberg-Marquardt steps for a tuck with its fins turned
AUTO_TURNS = (0.0, 0.15, -0.15, 0.3, -0.3, 0.45, -0.45, 0.6, -0.6)  # tried for a fin in front of its ends' fans


def _find(parent: np.ndarray, a: int) -> int:
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


def surface_mask(cp: CreasePattern) -> np.ndarray:
    """True for the corners of surface faces."""
    mask = np.zeros(len(cp.vertices), dtype=bool)
    for face, kind in zip(cp.faces, cp.face_kind):
        if kind == "surface":
            mask[face] = True
    return mask


def flat_classes(cp: CreasePattern, fixed: np.ndarray) -> np.ndarray:
    """Class of every vertex: vertices that a flat valley makes coincide share a class; the root
    of a class holding a fixed vertex is a fixed vertex."""
    V = cp.vertices
    size = float(np.ptp(V, axis=0).max())
    tol = MERGE_REL * size
    left: dict[tuple[int, int], int] = {}
    for f, face in enumerate(cp.faces):
        for a, b in zip(face, face[1:] + face[:1]):
            left[(a, b)] = f
    parent = np.arange(len(V))
    flat = [e for e, (a, ang) in enumerate(zip(cp.assignment, cp.fold_angle)) if a == "V" and abs(ang - 180.0) < 1e-9]
    for e in flat:
        u, v = (int(x) for x in cp.edges[e])
        f1, f2 = left.get((u, v)), left.get((v, u))
        if f1 is None or f2 is None:
            continue
        p = V[u]
        t = (V[v] - p) / np.linalg.norm(V[v] - p)
        A = V[cp.faces[f1]] - p
        mirrored = p + 2 * np.outer(A @ t, t) - A
        dist = np.linalg.norm(mirrored[:, None] - V[cp.faces[f2]][None], axis=2)
        for i, j in zip(*np.nonzero(dist < tol)):
            a, b = _find(parent, cp.faces[f1][i]), _find(parent, cp.faces[f2][j])
            if a != b:
                if fixed[b]:
                    a, b = b, a
                parent[b] = a
    return np.array([_find(parent, a) for a in range(len(V))])


class _Jacobian:
    """The Jacobian of the length residuals and the half-space rows of levenberg_marquardt, its
    nonzeros row by row (CSR layout) in a structure built once per solve (every row of a pair
    holds the three coordinates of each free end; a half-space row the three of its point, zero
    while inactive): each step only refills its values."""

    def __init__(self, P: np.ndarray, col: np.ndarray, hs_col: np.ndarray, n_free: int) -> None:
        ends = col[P]  # (m, 2) unknown of each end, -1 when fixed
        per_row = np.concatenate([3 * (ends >= 0).sum(axis=1), np.full(len(hs_col), 3)])
        self.indptr = np.concatenate([[0], np.cumsum(per_row)])
        cols = np.where(ends >= 0, 3 * ends, -1)[:, :, None] + np.arange(3)  # (m, 2, 3)
        self.pair_mask = np.repeat(ends >= 0, 3, axis=1)  # (m, 6): which of the six entries exist
        hs_cols = 3 * hs_col[:, None] + np.arange(3)
        self.indices = np.concatenate([cols.reshape(len(P), 6)[self.pair_mask], hs_cols.ravel()])
        self.shape = (len(P) + len(hs_col), 3 * n_free)
        self.rows = np.repeat(np.arange(self.shape[0]), per_row)  # the row of every entry
        self.products: list[tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None  # for banded_gram()

    def values(self, D: np.ndarray, L: np.ndarray, d: np.ndarray, hs_values: np.ndarray) -> np.ndarray:
        """The nonzero entries, row by row, at lengths D, L (targets d); hs_values (k, 3): each
        half-space row."""
        g = D / (L * d)[:, None]
        pair = np.concatenate([g, -g], axis=1)[self.pair_mask]
        return np.concatenate([pair, hs_values.ravel()])

    def dense(self, data: np.ndarray) -> np.ndarray:
        """The Jacobian as a dense array (for scipy's least_squares)."""
        J = np.zeros(self.shape)
        J[self.rows, self.indices] = data
        return J

    def banded_gram(self, data: np.ndarray, r: np.ndarray, band: int) -> tuple[np.ndarray, np.ndarray]:
        """J^T J in the upper banded form of scipy.linalg.solveh_banded (row band + i - j, column
        j holds entry (i, j), i <= j; every entry lies within `band` of the diagonal) and J^T r,
        summed row by row from the nonzeros (a row has at most six)."""
        n = self.shape[1]
        if self.products is None:
            self.products = []
            sizes = np.diff(self.indptr)
            for size in np.unique(sizes[sizes > 0]):
                entries = self.indptr[:-1][sizes == size][:, None] + np.arange(size)  # (rows, size)
                p = np.repeat(entries, size, axis=1).ravel()
                q = np.tile(entries, (1, size)).ravel()
                i, j = self.indices[p], self.indices[q]
                upper = i <= j
                self.products.append((p[upper], q[upper], (band + i[upper] - j[upper]) * n + j[upper]))
        ab = np.zeros((band + 1) * n)
        for p, q, flat in self.products:
            ab += np.bincount(flat, weights=data[p] * data[q], minlength=len(ab))
        g = np.bincount(self.indices, weights=data * r[self.rows], minlength=n)
        return ab.reshape(band + 1, n), g

    def times(self, data: np.ndarray, x: np.ndarray) -> np.ndarray:
        """J x."""
        return np.bincount(self.rows, weights=data * x[self.indices], minlength=self.shape[0])


def _band_order(P: np.ndarray, free: np.ndarray, n_points: int) -> tuple[np.ndarray, int]:
    """The free points in reverse Cuthill-McKee order of the bars between them, and the
    bandwidth of J^T J's unknowns in that order (three per point). A tuck group is a strip of
    faces, so the band is narrow (the bunny's groups of up to 313 points: at most 21 points)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    local = -np.ones(n_points, dtype=np.int64)
    local[free] = np.arange(len(free))
    ends = local[P]
    ends = ends[(ends >= 0).all(axis=1)]
    graph = sp.coo_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])), shape=(len(free),) * 2).tocsr()
    order = reverse_cuthill_mckee(graph + graph.T, symmetric_mode=True)
    position = np.empty(len(free), dtype=np.int64)
    position[order] = np.arange(len(free))
    width = int(np.abs(position[ends[:, 0]] - position[ends[:, 1]]).max(initial=0))
    return free[order], 3 * width + 2


@dataclass(frozen=True)
class HalfSpaces:
    """Linear inequalities that keep tuck points behind the surface: for row k, point class
    `point[k]` must satisfy normal[k] . X <= offset[k] (an inward margin included)."""

    point: np.ndarray  # (k,) vertex class
    normal: np.ndarray  # (k, 3) outward unit normal of a mesh face
    offset: np.ndarray  # (k,) normal . (a point of the face) - margin
    scale: float  # residuals are divided by this length (the mesh's mean edge, scaled)

    def extended(self, other: "HalfSpaces") -> "HalfSpaces":
        return HalfSpaces(np.r_[self.point, other.point], np.vstack([self.normal, other.normal]),
                          np.r_[self.offset, other.offset], self.scale)

    @staticmethod
    def none() -> "HalfSpaces":
        return HalfSpaces(np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0), 1.0)


def levenberg_marquardt(X: np.ndarray, free: np.ndarray, P: np.ndarray, d: np.ndarray,
                        tol: float = TOL, max_iter: int = 100,
                        behind: HalfSpaces | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Minimise sum(((|X_a - X_b| - d) / d)^2) + sum(max(0, n.X_p - c) / scale)^2 over the rows
    `free` of X (the second sum over the half-spaces `behind`); return (X, length residuals)."""
    from scipy.linalg import solveh_banded

    behind = behind or HalfSpaces.none()
    if len(free) == 0:
        return X, (np.linalg.norm(X[P[:, 0]] - X[P[:, 1]], axis=1) - d) / d
    free, band = _band_order(P, free, len(X))
    col = -np.ones(len(X), dtype=np.int64)
    col[free] = np.arange(len(free))
    hs_col = col[behind.point]
    hs = np.flatnonzero(hs_col >= 0)
    n = 3 * len(free)
    band = min(band, n - 1)

    def residual(Y):
        D = Y[P[:, 0]] - Y[P[:, 1]]
        L = np.maximum(np.sqrt(np.einsum("ij,ij->i", D, D)), 1e-300)
        over = (np.einsum("ij,ij->i", behind.normal[hs], Y[behind.point[hs]]) - behind.offset[hs]) / behind.scale
        return np.concatenate([(L - d) / d, np.maximum(over, 0.0)]), D, L

    structure = _Jacobian(P, col, hs_col[hs], len(free))
    hs_normal = behind.normal[hs] / behind.scale

    def normal_equations(r, D, L):
        """The Jacobian's nonzeros, J^T J (banded) and J^T r at the current point."""
        active = (r[len(P):] > 0)[:, None]
        data = structure.values(D, L, d, np.where(active, hs_normal, 0.0))
        return (data, *structure.banded_gram(data, r, band))

    r, D, L = residual(X)
    cost = float(r @ r)
    lam, nu = 1e-3, 2.0
    checkpoint = cost
    data, A, g = normal_equations(r, D, L)  # refreshed after every accepted step only
    for it in range(max_iter):
        if np.abs(r).max() < tol:
            break
        if it and it % STALL_STEPS == 0:
            if cost > 0.99 * checkpoint:  # stalled: less than 1% better in STALL_STEPS steps
                break
            checkpoint = cost
        damped = A.copy()  # A + lam * mean(diag A) I, symmetric positive definite: banded Cholesky
        damped[band] += lam * (float(A[band].mean()) or 1.0)
        step = solveh_banded(damped, -g, check_finite=False)
        Y = X.copy()
        Y[free] += step.reshape(-1, 3)
        rn, Dn, Ln = residual(Y)
        cn = float(rn @ rn)
        Js = structure.times(data, step)
        predicted = -float(2 * g @ step + Js @ Js)
        if cn < cost:
            rho = (cost - cn) / max(predicted, 1e-300)
            X, r, D, L, cost = Y, rn, Dn, Ln, cn
            lam = max(lam * max(1 / 3, 1 - (2 * rho - 1) ** 3), 1e-9)
            nu = 2.0
            data, A, g = normal_equations(r, D, L)
        else:
            lam *= nu
            nu *= 2.0
            if lam > 1e12:
                break
    return X, r[: len(P)]


def face_planes(mesh: PolyMesh, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(outward unit normal, normal . centroid) of every mesh face, scaled by `scale`."""
    V = mesh.vertices * scale
    normals = np.zeros((mesh.n_faces, 3))
    for f, face in enumerate(mesh.faces):
        P = V[list(face)]
        n = np.cross(P[1:-1] - P[0], P[2:] - P[0]).sum(axis=0)  # area vector of the polygon's fan
        normals[f] = n / (np.linalg.norm(n) or 1.0)
    offsets = np.einsum("ij,ij->i", normals, np.array([V[list(f)].mean(axis=0) for f in mesh.faces]))
    return normals, offsets


def _triangle_distances(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """(n, t) distance from every point to every triangle (its interior or its sides)."""
    a, b, c = (tris[None, :, k] for k in range(3))
    p = points[:, None]
    n = np.cross(b - a, c - a)
    n = n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300)
    h = np.einsum("ntk,ntk->nt", p - a, n)
    q = p - h[..., None] * n
    inside = np.ones(h.shape, dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ntk,ntk->nt", np.cross(v - u, q - u), n) >= 0
    best = np.where(inside, np.abs(h), np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        d = v - u
        t = np.clip(np.einsum("ntk,ntk->nt", p - u, d) / np.maximum(np.einsum("ntk,ntk->nt", d, d), 1e-300), 0, 1)
        best = np.minimum(best, np.linalg.norm(p - (u + t[..., None] * d), axis=-1))
    return best


def _outside_half_spaces(Y: np.ndarray, cls: np.ndarray, fixed_cls: np.ndarray, mesh: PolyMesh,
                         scale: float, surface: ScaledSurface) -> HalfSpaces | None:
    """For every free point outside the closed solid (winding number < 1/2, off the surface), the
    half-space behind the mesh face nearest to it; None when every point is inside."""
    points = np.unique(cls[~fixed_cls[cls]])
    tris, _ = mesh_triangles(mesh, scale)
    w = winding_numbers(Y[points], tris)
    out = points[w < 0.5 - 1e-9]
    if len(out) == 0:
        return None
    owner = np.array([f for f, face in enumerate(mesh.faces) for _ in range(len(face) - 2)])
    dist = _triangle_distances(Y[out], tris)
    tri = np.argmin(dist, axis=1)
    edge = surface.edge
    far = dist[np.arange(len(out)), tri] > 1e-9 * edge
    if not far.any():
        return None
    faces = owner[tri[far]]
    return HalfSpaces(out[far], surface.normals[faces], surface.offsets[faces] - MARGIN_REL * edge, edge)


@dataclass(frozen=True)
class _TuckTriangles:
    """The tuck faces as triangles of vertex classes, each with the mesh faces near its molecule
    (those of the fans around its mesh vertex, or its edge's two ends, and the faces next to
    them), and the mesh as triangles (vertex indices, face of each)."""

    tris: np.ndarray  # (t, 3) vertex classes
    near: list[frozenset[int]]  # (t) mesh faces
    mesh_tris: np.ndarray  # (m, 3) mesh vertices
    mesh_face: np.ndarray  # (m,) mesh face

    @staticmethod
    def of(cp: CreasePattern, cls: np.ndarray, mesh: PolyMesh) -> "_TuckTriangles":
        tt, tt_face = fan_triangles(cp.faces, np.array(cp.face_kind) != "surface")
        around: list[set[int]] = [set() for _ in range(mesh.n_vertices)]
        for f, face in enumerate(mesh.faces):
            for v in face:
                around[v].add(f)
        near_vertex = [frozenset(g for f in fan for v in mesh.faces[f] for g in around[v]) for fan in around]
        near = []
        for f in tt_face.tolist():
            kind, el = cp.face_kind[f], cp.face_element[f]
            ends = ([el] if kind == "vertex-tuck" and 0 <= el < mesh.n_vertices
                    else mesh.edges[el].tolist() if kind == "edge-tuck" and el is not None and el >= 0 else [])
            near.append(frozenset().union(*(near_vertex[v] for v in ends)))
        mesh_tris = np.array([(face[0], face[k], face[k + 1]) for face in mesh.faces for k in range(1, len(face) - 1)],
                             dtype=np.int64).reshape(-1, 3)
        mesh_face = np.array([f for f, face in enumerate(mesh.faces) for _ in range(len(face) - 2)], dtype=np.int64)
        return _TuckTriangles(cls[tt], near, mesh_tris, mesh_face)

    def half_spaces(self, Y: np.ndarray, fixed_cls: np.ndarray, surface: ScaledSurface) -> HalfSpaces:
        """For every tuck triangle that crosses a mesh face near its molecule (farther ones reach
        through the solid: the sinks' to mend), the half-space MARGIN_REL behind that face for
        each of its free points not already that far behind it."""
        edge = surface.edge
        ia, ib = crossing_triangles(Y[self.tris], surface.vertices[self.mesh_tris], 1e-9 * edge)
        rows = set()
        for t, m in zip(ia.tolist(), self.mesh_face[ib].tolist()):
            if m in self.near[t]:
                rows.update((c, m) for c in self.tris[t].tolist()
                            if not fixed_cls[c] and surface.normals[m] @ Y[c] > surface.offsets[m] - MARGIN_REL * edge)
        arr = np.array(sorted(rows), dtype=np.int64).reshape(-1, 2)
        return HalfSpaces(arr[:, 0], surface.normals[arr[:, 1]], surface.offsets[arr[:, 1]] - MARGIN_REL * edge, edge)


def _edge_faces(mesh: PolyMesh) -> dict[int, list[int]]:
    """The mesh faces on every edge (PolyMesh.edges numbering)."""
    on_edge: dict[int, list[int]] = {}
    for f, face in enumerate(mesh.faces):
        for a, b in zip(face, face[1:] + face[:1]):
            on_edge.setdefault(mesh.edge_index[(min(a, b), max(a, b))], []).append(f)
    return on_edge


def _turned_within(inward: np.ndarray, under: np.ndarray, turn: float, planes: np.ndarray | None) -> np.ndarray:
    """The unit direction `inward` turned towards `under` (both at right angles to a fin's edge) by
    `turn` radians; where planes (outward normals of the two faces a fin lies between) is given,
    by as much of the turn as keeps it FIN_CLEARANCE (a sine) behind both (bisection)."""
    def direction(t: float) -> np.ndarray:
        d = np.cos(t) * inward + np.sin(t) * under
        return d / np.linalg.norm(d)

    def clear(t: float) -> bool:
        return planes is None or bool((planes @ direction(t) < -FIN_CLEARANCE).all())

    if clear(turn):
        return direction(turn)
    low, high = 0.0, turn
    for _ in range(30):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if clear(mid) else (low, mid)
    return direction(low) if clear(low) else inward


class Fins:
    """Exact folded positions of the middle of every fin: an edge-tuck face hinged on its mesh edge
    (a side whose two corners are on that edge's ends) none of whose other corners is in a vertex
    tuck — after add_crimps, the part of the fin between its two crimped ends. It hangs as a flat
    fin in the plane bisecting the mesh's dihedral angle at the edge (behind the face on a
    boundary edge), like crease's approximate form; holding it there leaves each vertex's tuck to
    be solved on its own. A fin on the disk's boundary (on a boundary edge, or on one copy of a
    cut edge: its far side is on the sheet's outline) is keyed (mesh edge, its face), any other
    fin (mesh edge, the first face on the edge). A fin between two faces whose points, held in
    the bisecting plane, are in front of the surface around the nearer end of their edge (where
    below all of that fan is below the surface: _clear_fans; _Fin.front) takes the first of
    AUTO_TURNS that clears them all (where none does, it stays in the plane). Built once per
    fold from the pattern, the classes, which are held (fixed_cls) and their positions X;
    edge_of: the key of every free class of every fin on a mesh edge; boundary: the keys of the
    fins on the disk's boundary."""

    def __init__(self, cp: CreasePattern, mesh: PolyMesh, cls: np.ndarray, fixed_cls: np.ndarray,
                 X: np.ndarray) -> None:
        outline = {tuple(sorted((int(cls[a]), int(cls[b])))) for (a, b), asg in zip(cp.edges.tolist(), cp.assignment)
                   if asg == "B"}
        face_of_side = {}  # the classes of a surface polygon's side -> its mesh face
        for face, kind, el in zip(cp.faces, cp.face_kind, cp.face_element):
            if kind == "surface":
                for a, b in zip(face, face[1:] + face[:1]):
                    face_of_side[tuple(sorted((int(cls[a]), int(cls[b]))))] = el
        normals, _ = face_planes(mesh, float(cp.mesh_scale))
        on_edge = _edge_faces(mesh)
        fans, convex = _clear_fans(mesh, normals, float(cp.mesh_scale))
        edge = mean_edge_length(mesh) * float(cp.mesh_scale)
        self.tol = 1e-9 * edge  # a fin's point this close to a plane is behind it
        surface = ScaledSurface.of(mesh, float(cp.mesh_scale), edge)
        in_vertex_tuck = np.zeros(len(cls), dtype=bool)
        for face, kind in zip(cp.faces, cp.face_kind):
            if kind == "vertex-tuck":
                in_vertex_tuck[cls[face]] = True
        self.diagonal: dict[int, np.ndarray] = {}  # the fins on the diagonals of triangulated faces
        self.edge_of: dict[int, tuple[int, int]] = {}
        self.boundary: set[tuple[int, int]] = set()
        faces_of: dict[tuple[int, int], list] = {}  # key -> (A, e, inward, under, points) of each of its faces
        for face, kind, el in zip(cp.faces, cp.face_kind, cp.face_element):
            if kind != "edge-tuck" or el is None or (el >= 0 and el not in on_edge):
                continue
            if (in_vertex_tuck[cls[face]] & ~fixed_cls[cls[face]]).any():
                continue
            n = len(face)
            hinge = next((k for k in range(n) if fixed_cls[cls[face[k]]] and fixed_cls[cls[face[(k + 1) % n]]]), None)
            if hinge is None:
                continue
            a, b = face[hinge], face[(hinge + 1) % n]
            A, B = X[cls[a]], X[cls[b]]
            e = (B - A) / np.linalg.norm(B - A)
            side = tuple(sorted((int(cls[a]), int(cls[b]))))
            if el < 0:  # on the diagonal of a face that solve triangulated: straight behind that face
                if side not in face_of_side:
                    continue
                inward = -normals[face_of_side[side]]
            else:
                inward = -normals[on_edge[el]].sum(axis=0)
            inward -= (inward @ e) * e
            if np.linalg.norm(inward) < 1e-12:
                continue
            inward /= np.linalg.norm(inward)
            ecp = (cp.vertices[b] - cp.vertices[a]) / np.linalg.norm(cp.vertices[b] - cp.vertices[a])
            p = cp.vertices[face] - cp.vertices[a]
            points = (cls[face], p @ ecp, np.abs(p[:, 0] * ecp[1] - p[:, 1] * ecp[0]))  # classes, along, off
            if el < 0:
                self.diagonal.update(zip(points[0].tolist(), A + points[1][:, None] * e + points[2][:, None] * inward))
                continue
            own = on_edge[el][0] if len(on_edge[el]) == 1 else face_of_side.get(side, on_edge[el][0])
            face_centre = mesh.vertices[list(mesh.faces[own])].mean(axis=0) * float(cp.mesh_scale)
            under = face_centre - A
            under -= (under @ e) * e
            under /= np.linalg.norm(under)
            faces_of.setdefault((int(el), int(own)), []).append((A, e, inward, under, points))
            self.edge_of.update((int(cls[v]), (int(el), int(own))) for v in face if not fixed_cls[cls[v]])
            if len(on_edge[el]) == 1 or side in outline:
                self.boundary.add((int(el), int(own)))
        self.fins: dict[tuple[int, int], _Fin] = {}
        self.auto: dict[tuple[int, int], float] = {}  # the turn each fin takes by itself
        for key, faces in faces_of.items():
            ends = mesh.edges[key[0]]
            between = normals[on_edge[key[0]]] if len(on_edge[key[0]]) > 1 else None
            fin = self.fins[key] = _Fin(faces, between, [int(v) if fans[v] else -1 for v in ends], convex[ends],
                                        surface)
            self.auto[key] = 0.0
            if between is not None and fin.front(0.0) > self.tol:
                self.auto[key] = next((t for t in AUTO_TURNS[1:] if fin.front(t) <= self.tol), 0.0)

    def positions(self, turns: dict[tuple[int, int], float] | None = None,
                  unclear: set[tuple[int, int]] | None = None) -> dict[int, np.ndarray]:
        """{class: position} of every fin, each with its automatic turn; with turns ({key:
        angle}), of only those fins, turned from the bisecting plane towards their face (negative:
        away from it) by the angle: a fin between two faces (a cut edge's too) at most as far as it
        stays behind both (by FIN_CLEARANCE, as a sine). unclear gets the keys of those turned fins
        further in front of the surface at their ends than with their automatic turn."""
        if not turns:
            out = dict(self.diagonal)
            for key, fin in self.fins.items():
                out.update(fin.positions(self.auto[key]))
            return out
        out = {}
        for key, turn in turns.items():
            fin, auto = self.fins[key], self.auto[key]
            if unclear is not None and fin.front(turn) > max(fin.front(auto), self.tol):
                unclear.add(key)
            out.update(fin.positions(turn))
        return out


class _Fin:
    """One fin's faces as Fins places them: each (A, e, inward, under, (classes, along,
    off)), turned about its edge by a turn (towards `under`, within the two faces' planes
    `between`, see _turned_within), and how far it then is in front of the surface at its edge's
    ends (ends: those mesh vertices, -1 where below the fan is not below the surface,
    _clear_fans; convex: which are locally convex)."""

    def __init__(self, faces: list, between: np.ndarray | None, ends: list[int], convex: np.ndarray,
                 surface: "ScaledSurface"):
        self.faces, self.between, self.ends, self.convex, self.surface = faces, between, ends, convex, surface
        self._front: dict[float, float] = {}

    def positions(self, turn: float) -> dict[int, np.ndarray]:
        """{class: position} of its points, turned by `turn`."""
        return {c: x for cs, X, _ in self.placed(turn) for c, x in zip(cs.tolist(), X)}

    def placed(self, turn: float) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(classes, positions, offsets from the edge) of each face, turned by `turn`."""
        out = []
        for A, e, inward, under, (c, along, off) in self.faces:
            d = _turned_within(inward, under, turn, self.between) if turn else inward
            out.append((c, A + along[:, None] * e + off[:, None] * d, off))
        return out

    def front(self, turn: float) -> float:
        """How far the fin turned by `turn` is in front of the surface around the nearer end of its
        edge: the largest n.X - c over its points off the edge, over every face around a convex
        end, over the faces over the point at a saddle (ScaledSurface.over); negative behind
        them all (-inf where neither end's fan is clear)."""
        if turn not in self._front:
            S = self.surface
            P = np.concatenate([X[off > 0] for _, X, off in self.placed(turn)])
            at = S.vertices[[max(v, 0) for v in self.ends]]
            nearer = np.argmin(np.linalg.norm(P[:, None, :] - at[None], axis=2), axis=1)
            worst = -np.inf
            for k, v in enumerate(self.ends):
                mine = P[nearer == k]
                if v < 0 or not len(mine):
                    continue
                if self.convex[k]:
                    fan = [f for f, _, _ in S.corners[v]]
                    worst = max(worst, float((mine @ S.normals[fan].T - S.offsets[fan]).max()))
                else:
                    worst = max(worst, float(S.front_over(v, mine).max()))
            self._front[turn] = worst
        return self._front[turn]


def _clear_fans(mesh: PolyMesh, normals: np.ndarray, scale: float) -> tuple[list[list[int]], np.ndarray]:
    """For every mesh vertex, the faces around it where below all of their planes is below the
    surface near it (locally convex, or a saddle whose joint axis is behind them all; else
    none), and which vertices are locally convex (_locally_convex)."""
    around: list[list[int]] = [[] for _ in range(mesh.n_vertices)]
    for f, face in enumerate(mesh.faces):
        for v in face:
            around[v].append(f)
    convex = _locally_convex(mesh, around, normals, scale)
    axis = joint_axes(Topology(mesh))[0]
    return [fan if fan and (convex[v] or (normals[fan] @ axis[v]).max() < 0) else []
            for v, fan in enumerate(around)], convex


def _locally_convex(mesh: PolyMesh, around_vertex: list[list[int]], normals: np.ndarray, scale: float) -> np.ndarray:
    """True for a vertex whose faces all have every other corner of the fan behind their plane
    (near it the solid is the intersection of the faces' half-spaces)."""
    V = mesh.vertices * scale
    out = np.ones(mesh.n_vertices, dtype=bool)
    for i, faces in enumerate(around_vertex):
        ring = sorted({v for f in faces for v in mesh.faces[f]} - {i})
        if ring:
            h = (V[ring] - V[i]) @ normals[faces].T
            out[i] = bool((h <= 1e-9 * np.abs(V[ring] - V[i]).max()).all())
    return out


def tuck_half_spaces(cp: CreasePattern, mesh: PolyMesh, cls: np.ndarray, margin_rel: float = MARGIN_REL,
                     held: np.ndarray | None = None,
                     start: np.ndarray | None = None) -> tuple[HalfSpaces, np.ndarray, HalfSpaces, HalfSpaces]:
    """The half-spaces that keep each tuck point behind the surface near its element: a point of an
    edge tuck behind the planes of the faces on that edge, a point of a vertex tuck at a locally
    convex vertex behind the plane of every face around it (margin: `margin_rel` x the scaled
    mean edge). At a saddle or concave vertex those planes cut through the solid far off, so its
    tuck points are returned apart, as (class, vertex) rows, for sector_half_spaces, and with the
    cone: the half-spaces of every face around it where its joint axis is behind all of them
    (below every plane of the fan is below the surface there, but a tuck may need more room).
    Last, the ends: with `held` (classes that never move) and `start` (class positions), every
    other point of an edge tuck behind every face around the nearer end of its edge, where that
    vertex is convex or has a cone (a fin's crimped end, which can cross a face there)."""
    s = float(cp.mesh_scale)
    V = mesh.vertices * s
    normals, offsets = face_planes(mesh, s)
    around_vertex: list[list[int]] = [[] for _ in range(mesh.n_vertices)]
    for f, face in enumerate(mesh.faces):
        for v in face:
            around_vertex[v].append(f)
    on_edge = _edge_faces(mesh)
    E = mesh.edges
    scale = float(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1).mean()) if len(E) else 1.0
    fixed_cls = np.zeros(len(cls), dtype=bool)
    fixed_cls[cls[surface_mask(cp)]] = True
    clear, convex = _clear_fans(mesh, normals, s)  # non-empty at a convex vertex, and at a saddle: its cone
    pairs: set[tuple[int, int]] = set()
    saddle: set[tuple[int, int]] = set()
    cone: set[tuple[int, int]] = set()
    ends: set[tuple[int, int]] = set()
    for face, kind, el in zip(cp.faces, cp.face_kind, cp.face_element):
        if el is None or el < 0:
            continue
        free = [int(cls[v]) for v in face if not fixed_cls[cls[v]]]
        if kind == "vertex-tuck" and el < mesh.n_vertices:
            if convex[el]:
                pairs.update((c, f) for c in free for f in around_vertex[el])
            else:
                saddle.update((c, int(el)) for c in free)
                cone.update((c, f) for c in free for f in clear[el])
        elif kind == "edge-tuck":
            pairs.update((c, f) for c in free for f in on_edge.get(el, []))
            if held is not None and start is not None:
                a, b = E[el]
                for c in free:
                    v = a if np.linalg.norm(start[c] - V[a]) <= np.linalg.norm(start[c] - V[b]) else b
                    if not held[c]:
                        ends.update((c, f) for f in clear[v])

    def rows(chosen: set[tuple[int, int]]) -> HalfSpaces:
        arr = np.array(sorted(chosen), dtype=np.int64).reshape(-1, 2)
        return HalfSpaces(arr[:, 0], normals[arr[:, 1]], offsets[arr[:, 1]] - margin_rel * scale, scale)

    return rows(pairs), np.array(sorted(saddle), dtype=np.int64).reshape(-1, 2), rows(cone), rows(ends)


@dataclass(frozen=True)
class ScaledSurface:
    """The scaled mesh as the half-space choices read it, built once per fold_exact: vertices,
    face planes, every vertex's corners (face, side to the next corner, side to the previous
    one), the joint axes and the mean edge length."""

    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    corners: dict[int, list[tuple[int, np.ndarray, np.ndarray]]]
    axis: np.ndarray  # (V, 3) tuck_proxy.joint_axes
    edge: float

    @staticmethod
    def of(mesh: PolyMesh, scale: float, edge: float) -> "ScaledSurface":
        V = mesh.vertices * scale
        normals, offsets = face_planes(mesh, scale)
        corners: dict[int, list[tuple[int, np.ndarray, np.ndarray]]] = {}
        for f, face in enumerate(mesh.faces):
            for k, v in enumerate(face):
                corners.setdefault(v, []).append((f, V[face[(k + 1) % len(face)]] - V[v], V[face[k - 1]] - V[v]))
        return ScaledSurface(V, normals, offsets, corners, joint_axes(Topology(mesh))[0], edge)

    def over(self, i: int, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(faces around vertex i, (n, faces) mask): for each point of X (n, 3), the faces over it
        seen along the vertex's joint axis, those whose corner at i holds its direction (over
        none, the face it is most in front of)."""
        corners = self.corners.get(i, [])
        faces = np.array([f for f, _, _ in corners], dtype=np.int64)
        if not corners:
            return faces, np.zeros((len(X), 0), dtype=bool)
        u = np.atleast_2d(X) - self.vertices[i]
        out = -self.axis[i]
        e_next = np.array([e for _, e, _ in corners])
        e_prev = np.array([e for _, _, e in corners])
        mask = ((np.cross(e_next[None], u[:, None]) @ out >= 0) & (np.cross(u[:, None], e_prev[None]) @ out >= 0))
        none = ~mask.any(axis=1)
        mask[none, np.argmax(u[none] @ self.normals[faces].T, axis=1)] = True
        return faces, mask

    def front_over(self, i: int, X: np.ndarray) -> np.ndarray:
        """How far each point of X (n, 3) is in front of the faces over it at vertex i (over)."""
        faces, mask = self.over(i, X)
        h = X @ self.normals[faces].T - self.offsets[faces]
        return np.where(mask, h, -np.inf).max(axis=1, initial=-np.inf)


def sector_half_spaces(Y: np.ndarray, saddle: np.ndarray, surface: ScaledSurface,
                       margin_rel: float = MARGIN_REL) -> HalfSpaces:
    """For tuck points (class, vertex) at saddle or concave vertices: the half-space of the face
    around the vertex that lies over each point where it is now. Seen along the vertex's joint
    axis (tuck_proxy.joint_axes: every face of the fan faces away from it where its margin is
    positive) the fan is a height field, so the face over a point is the one whose corner holds
    the point's direction projected along the axis (ScaledSurface.over)."""
    if len(saddle) == 0:
        return HalfSpaces.none()
    found = []  # (row of saddle, face)
    for i in np.unique(saddle[:, 1]).tolist():
        at = np.flatnonzero(saddle[:, 1] == i)
        faces, mask = surface.over(i, Y[saddle[at, 0]])
        found += [(int(at[k]), int(faces[j])) for k, j in zip(*np.nonzero(mask))]
    rows = [(int(saddle[k, 0]), f) for k, f in sorted(found)]
    arr = np.array(rows, dtype=np.int64).reshape(-1, 2)
    return HalfSpaces(arr[:, 0], surface.normals[arr[:, 1]], surface.offsets[arr[:, 1]] - margin_rel * surface.edge,
                      surface.edge)


def _snap_surface(cp: CreasePattern, mesh: PolyMesh, X: np.ndarray, fixed: np.ndarray) -> None:
    """Put every surface corner exactly on s * its (nearest) mesh vertex."""
    from scipy.spatial import cKDTree

    target = mesh.vertices * float(cp.mesh_scale)
    size = float(np.ptp(target, axis=0).max()) or 1.0
    dist, idx = cKDTree(target).query(X[fixed])
    near = dist <= 1e-6 * size
    rows = np.flatnonzero(fixed)[near]
    X[rows] = target[idx[near]]


def _molecule(cp: CreasePattern, f: int) -> str:
    kind, el = cp.face_kind[f], cp.face_element[f]
    return {"surface": f"surface face (mesh face {el})", "edge-tuck": f"edge molecule of mesh edge {el}",
            "vertex-tuck": f"vertex molecule of mesh vertex {el}"}.get(kind, f"face {f}")


FLAT_DEG = 1e-4  # a fold within this of +-180 degrees is flat; within this of 0, unfolded


def assignments_from_angles(designed: list[str], angles: np.ndarray) -> list[str]:
    """Each crease's assignment from its folded dihedral angle (FOLD's sign): M below 0, V above,
    F where it stays unfolded; B stays B. A flat fold (+-180: the two faces coincide, and their
    order, which the positions cannot tell, decides the sign) keeps its designed assignment
    unless that was F or U, which become V."""
    out = []
    for a, ang in zip(designed, angles):
        if a == "B":
            out.append("B")
        elif abs(ang) < FLAT_DEG:
            out.append("F")
        elif 180.0 - abs(ang) < FLAT_DEG:
            out.append(a if a in ("M", "V") else "V")
        else:
            out.append("V" if ang > 0 else "M")
    return out


def _tuck_face(cp: CreasePattern, cls: np.ndarray, part: np.ndarray) -> int:
    """A face of the molecule that a group of classes belongs to (a vertex tuck if any)."""
    mine = np.zeros(len(cls), dtype=bool)
    mine[part] = True
    faces = [f for f, face in enumerate(cp.faces) if cp.face_kind[f] != "surface" and mine[cls[face]].any()]
    return next((f for f in faces if cp.face_kind[f] == "vertex-tuck"), faces[0] if faces else 0)


def _umbrella_start(Y: np.ndarray, part: np.ndarray, cp: CreasePattern, cls: np.ndarray, on_mesh: np.ndarray,
                    mesh: PolyMesh, axis: np.ndarray, spread: float = 0.3) -> np.ndarray:
    """Positions for a group's points on an umbrella around the joint axis: each point at its
    distance on the sheet from the nearest corner of its faces that goes to a mesh vertex, in the
    direction of that vertex's axis tilted by `spread` towards the point's direction on the
    sheet (so the pages keep their order around the axis)."""
    Y = Y.copy()
    members: dict[int, int] = {}
    for v, c in enumerate(cls):
        members.setdefault(int(c), v)
    faces_of: dict[int, list[int]] = {}
    mine = set(part.tolist())
    for f, face in enumerate(cp.faces):
        for v in face:
            if int(cls[v]) in mine:
                faces_of.setdefault(v, []).append(f)
    Vm = mesh.vertices * float(cp.mesh_scale)
    for c in part.tolist():
        v = members[c]
        corners = {w for f in faces_of.get(v, []) for w in cp.faces[f] if on_mesh[cls[w]]}
        if not corners:
            continue
        k = min(corners, key=lambda w: float(np.linalg.norm(cp.vertices[w] - cp.vertices[v])))
        i = int(np.argmin(np.linalg.norm(Vm - Y[cls[k]], axis=1)))
        u = axis[i]
        if not np.any(u):
            continue
        e1 = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0, 1.0, 0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(u, e1)
        d = cp.vertices[v] - cp.vertices[k]
        r = float(np.linalg.norm(d))
        phi = float(np.arctan2(d[1], d[0]))
        direction = u + spread * (np.cos(phi) * e1 + np.sin(phi) * e2)
        Y[c] = Y[cls[k]] + r * direction / np.linalg.norm(direction)
    return Y


def _touching(pairs: np.ndarray, classes: np.ndarray) -> np.ndarray:
    """True for the equations (rows of pairs) that involve any of `classes`."""
    mask = np.zeros(int(max(pairs.max(initial=0), np.max(classes, initial=0))) + 1, dtype=bool)
    mask[classes] = True
    return mask[pairs[:, 0]] | mask[pairs[:, 1]]


def _with_neighbours(part: np.ndarray, parts: list[np.ndarray], pairs: np.ndarray, held: np.ndarray) -> np.ndarray:
    """The group `part` with the held fin classes it shares an equation with, and the groups on
    the fins' other ends."""
    touch = _touching(pairs, part)
    fins = np.unique(pairs[touch][held[pairs[touch]]])
    touch = _touching(pairs, fins)
    reached = set(pairs[touch].ravel().tolist())
    out = [part, fins] + [p for p in parts if p is not part and reached.intersection(p.tolist())]
    return np.unique(np.concatenate(out))


def _components(free: np.ndarray, pairs: np.ndarray, fixed: np.ndarray) -> list[np.ndarray]:
    """The free classes split into the groups that share an equation (held fins cut the pattern
    into one group per vertex tuck), so each is solved on its own."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    n = len(fixed)
    both = ~fixed[pairs[:, 0]] & ~fixed[pairs[:, 1]]
    graph = sp.csr_matrix((np.ones(int(both.sum())), (pairs[both, 0], pairs[both, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    order = np.argsort(label[free], kind="stable")
    groups = np.split(free[order], np.flatnonzero(np.diff(label[free][order])) + 1)
    return [g for g in groups if len(g)]


def _levels(behind: HalfSpaces, cone: HalfSpaces, ends: HalfSpaces) -> list[HalfSpaces]:
    """The half-spaces a group is held by at each level: behind alone (0), with the saddles'
    cones (1), with the fins' ends too (2)."""
    with_cone = behind.extended(cone)
    return [behind, with_cone, with_cone.extended(ends)]


def _folds(worst: float, front: float, margin: float = MARGIN_REL) -> bool:
    """Whether a group solved by _solve_part folds exactly: every length within ISOMETRY_TOL and
    every held point at least half its margin behind its plane."""
    return worst <= ISOMETRY_TOL and front <= -0.5 * margin


def _solve_part(Y: np.ndarray, part: np.ndarray, pairs: np.ndarray, target: np.ndarray, behind: HalfSpaces,
                saddle: np.ndarray, surface: ScaledSurface, tol: float,
                max_iter: int, margin: float = MARGIN_REL) -> tuple[np.ndarray, float, float]:
    """Solve one group of free classes: first its lengths alone (from the current positions), then
    with its tuck points held behind the surface (started together, the half-spaces stall the
    solver far from any exact form); tuck points at saddle vertices are held behind the faces
    over them, chosen again after each solve until the choice stays the same. `behind` holds
    them MARGIN_REL (x the mean edge) behind the face planes, here `margin` instead. Returns
    (positions, largest relative length error, how far the point nearest the surface is in
    front of its plane, in mean edges: at most -margin / 2 is behind)."""
    inside = np.zeros(len(Y), dtype=bool)
    inside[part] = True
    rows = _touching(pairs, part)
    mine = inside[behind.point]
    local = HalfSpaces(behind.point[mine], behind.normal[mine],
                       behind.offset[mine] + (MARGIN_REL - margin) * behind.scale, behind.scale)
    my_saddle = saddle[inside[saddle[:, 0]]] if len(saddle) else saddle
    Y, _ = levenberg_marquardt(Y, part, pairs[rows], target[rows], START_TOL, max_iter)
    chosen = None
    for _ in range(SECTOR_ROUNDS):
        sector = sector_half_spaces(Y, my_saddle, surface, margin)
        key = (sector.point.tobytes(), sector.normal.tobytes())
        if key == chosen:
            break
        chosen = key
        held = local.extended(sector)
        Y, r = levenberg_marquardt(Y, part, pairs[rows], target[rows], tol, max_iter, held)
    over = (np.einsum("ij,ij->i", held.normal, Y[held.point]) - held.offset) / held.scale if len(held.point) else np.zeros(1)
    return Y, float(np.abs(r).max()) if len(r) else 0.0, float(over.max()) - margin


def dogleg_lengths(X: np.ndarray, free: np.ndarray, P: np.ndarray, d: np.ndarray,
                   max_nfev: int = RESTART_NFEV) -> tuple[np.ndarray, np.ndarray]:
    """The lengths alone (as levenberg_marquardt without half-spaces) by scipy's dogleg trust-region
    solver (least_squares, method="dogbox"): from a perturbed start it escapes the flat folds
    that trap Levenberg-Marquardt (crimps folded fully back). Returns (X, length residuals)."""
    from scipy.optimize import least_squares

    col = -np.ones(len(X), dtype=np.int64)
    col[free] = np.arange(len(free))
    structure = _Jacobian(P, col, np.zeros(0, dtype=np.int64), len(free))
    base = X.copy()

    def lengths(z):
        Y = base.copy()
        Y[free] = z.reshape(-1, 3)
        D = Y[P[:, 0]] - Y[P[:, 1]]
        return D, np.maximum(np.sqrt(np.einsum("ij,ij->i", D, D)), 1e-300)

    def residual(z):
        _, L = lengths(z)
        return (L - d) / d

    def jacobian(z):
        D, L = lengths(z)
        return structure.dense(structure.values(D, L, d, np.zeros((0, 3))))

    sol = least_squares(residual, X[free].ravel(), jac=jacobian, method="dogbox", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=max_nfev)
    base[free] = sol.x.reshape(-1, 3)
    return base, sol.fun


def _restarted(Y: np.ndarray, part: np.ndarray, pairs: np.ndarray, target: np.ndarray, behind: HalfSpaces,
               saddle: np.ndarray, surface: ScaledSurface, tol: float, max_iter: int,
               seed: int) -> np.ndarray | None:
    """The group solved from RESTARTS random perturbations of its positions (by 1% to 30% of the
    mean edge; seeded, so a design is reproducible): the lengths by dogleg_lengths, then
    _solve_part with the half-spaces. The first start that folds exactly, or None (or at once
    for a group of more than RESTART_MAX_POINTS points)."""
    if len(part) > RESTART_MAX_POINTS:
        return None
    rng = np.random.default_rng(seed)
    rows = _touching(pairs, part)
    for _ in range(RESTARTS):
        Z = Y.copy()
        Z[part] += rng.normal(0.0, rng.uniform(0.01, 0.3) * surface.edge, (len(part), 3))
        Z, r = dogleg_lengths(Z, part, pairs[rows], target[rows])
        if np.abs(r).max() > START_TOL:
            continue
        Z, worst, front = _solve_part(Z, part, pairs, target, behind, saddle, surface, tol, max_iter)
        if _folds(worst, front):
            return Z
    return None


def _fins_of(part: np.ndarray, pairs: np.ndarray, fin_key: dict[int, tuple[int, int]]) -> list[tuple[int, int]]:
    """The keys (fin_key: class -> key) of the fins that share an equation with a group."""
    touch = _touching(pairs, part)
    return sorted({fin_key[c] for c in pairs[touch].ravel().tolist() if c in fin_key})


def _fin_choices(fins: list[tuple[int, int]]) -> list[dict[tuple[int, int], float]]:
    """Turns to try for the fins next to a failed tuck: each fin alone by each of FIN_TURNS, then
    each pair of them by each pair of turns, at most MAX_FIN_CHOICES in all."""
    from itertools import combinations, product

    singles = [{f: t} for f in fins for t in FIN_TURNS]
    pairs = [dict(zip(two, turns)) for two in combinations(fins, 2) for turns in product(FIN_TURNS, repeat=2)]
    return (singles + pairs)[:MAX_FIN_CHOICES]


def _turned_fins(Y: np.ndarray, part: np.ndarray, parts: list[np.ndarray], pairs: np.ndarray,
                 target: np.ndarray, behind: HalfSpaces, saddle: np.ndarray, surface: ScaledSurface,
                 tol: float, max_iter: int, cp: CreasePattern, mesh: PolyMesh, cls: np.ndarray,
                 on_mesh: np.ndarray, start: np.ndarray, fins: Fins,
                 choices: list[dict[tuple[int, int], float]]) -> np.ndarray | None:
    """The folded form with the fins next to a vertex tuck that failed turned by the first of
    `choices` ({fin key: angle}, see Fins.positions) with which the tuck folds and so do the
    other tucks those fins touch (from where they are, then from the umbrella; each solved in at
    most TURN_ITER steps), the choices that keep the fins clear of the surface at their ends
    first (Fins.positions' unclear); None where no choice does."""
    def placed():  # (turns, fin positions), the clear choices first
        later = []
        for turns in choices:
            unclear: set[tuple[int, int]] = set()
            turned = fins.positions(turns, unclear)
            if unclear:
                later.append(turns)
            else:
                yield turns, turned
        for turns in later:
            yield turns, fins.positions(turns)

    for turns, turned in placed():
        moved = {c: pos for c, pos in turned.items() if fins.edge_of.get(c) in turns}
        Z = Y.copy()
        Z[part] = start[part]  # the tuck from crease's form again, not from where it failed
        for c, pos in moved.items():
            Z[c] = pos
        Z, worst, front = _solve_part(Z, part, pairs, target, behind, saddle, surface, tol, min(max_iter, TURN_ITER))
        if not _folds(worst, front):
            continue
        # the tucks at the fins' other ends, solved again with the fins where they are now
        reached = set(pairs[_touching(pairs, np.array(list(moved), dtype=np.int64))].ravel().tolist())
        for other in parts:
            if other is part or not reached.intersection(other.tolist()):
                continue
            Z2, worst, front = _solve_part(Z, other, pairs, target, behind, saddle, surface, tol, min(max_iter, TURN_ITER))
            if not _folds(worst, front):  # from the umbrella, as fold_exact's second try
                umbrella = _umbrella_start(Z, other, cp, cls, on_mesh, mesh, surface.axis)
                Z2, worst, front = _solve_part(umbrella, other, pairs, target, behind, saddle, surface, tol, max_iter)
            if not _folds(worst, front):
                break
            Z = Z2
        else:
            return Z
    return None


def fold_exact(cp: CreasePattern, mesh: PolyMesh, tol: float = TOL, max_iter: int = MAX_ITER,
               hold_fins: bool = True, keep_going: bool = False, hidden: bool = True) -> CreasePattern:
    """The pattern with an exact folded form and fold angles (see the module docstring), or a
    DesignError naming the molecule where no exact folded form was found: the first vertex tuck
    that fails, or with keep_going, after trying every one, also how many failed. hidden=False
    leaves out the checks that the tucks are hidden (check_hidden; design runs them after the
    sink folds, which can hide a tuck that reaches through the surface).

    BLAS runs on one thread here: the groups' banded systems are small, and OpenBLAS's threads
    only cost time on them (the torus's split layout: 5 s on one thread, 21 s on two with another
    job running)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        return _fold_exact(cp, mesh, tol, max_iter, hold_fins, keep_going, hidden)


def _fold_exact(cp: CreasePattern, mesh: PolyMesh, tol: float, max_iter: int, hold_fins: bool,
                keep_going: bool, hidden: bool) -> CreasePattern:
    if cp.folded is None or cp.mesh_scale is None or cp.face_kind is None:
        raise DesignError("the crease pattern has no approximate folded form to start from; run crease first")
    fixed = surface_mask(cp)
    X = np.array(cp.folded, dtype=np.float64)
    _snap_surface(cp, mesh, X, fixed)
    cls = flat_classes(cp, fixed)
    # start: each class at the mean of its members' approximate positions (fixed: the fixed one)
    sums = np.zeros_like(X)
    np.add.at(sums, cls, X)
    counts = np.bincount(cls, minlength=len(X)).astype(float)
    Xc = np.where(counts[:, None] > 0, sums / np.maximum(counts, 1)[:, None], X)
    fixed_cls = np.zeros(len(X), dtype=bool)
    fixed_cls[cls[fixed]] = True
    Xc[cls[fixed]] = X[fixed]
    on_mesh = fixed_cls.copy()  # classes on a mesh vertex: never move
    fins = Fins(cp, mesh, cls, on_mesh, Xc)
    fin_key = fins.edge_of if hold_fins else {}  # class of a fin -> its key
    if hold_fins:
        for c, pos in fins.positions().items():
            if not fixed_cls[c]:
                Xc[c] = pos
                fixed_cls[c] = True
    boundary_fin = {c: key for c, key in fin_key.items() if key in fins.boundary}

    pairs, owner = face_pairs(cp.faces)
    if (cls[pairs[:, 0]] == cls[pairs[:, 1]]).any():
        f = int(owner[np.flatnonzero(cls[pairs[:, 0]] == cls[pairs[:, 1]])[0]])
        raise DesignError(f"two corners of one face must coincide when the valleys fold flat, in the "
                          f"{_molecule(cp, f)}; the molecule is degenerate")
    d = np.linalg.norm(cp.vertices[pairs[:, 0]] - cp.vertices[pairs[:, 1]], axis=1)
    cp_pairs = np.sort(np.stack([cls[pairs[:, 0]], cls[pairs[:, 1]]], axis=1), axis=1)
    keep = ~(on_mesh[cp_pairs[:, 0]] & on_mesh[cp_pairs[:, 1]])
    # one equation per pair of classes; where crease snapped a point (by < 1e-6 of the sheet) two
    # mirror faces differ slightly, and the target is the mean of their lengths
    uniq, inverse = np.unique(cp_pairs[keep], axis=0, return_inverse=True)
    target = np.bincount(inverse.ravel(), weights=d[keep]) / np.bincount(inverse.ravel())
    free = np.flatnonzero((counts > 0) & ~fixed_cls)
    behind, saddle, cone, ends = tuck_half_spaces(cp, mesh, cls, held=fixed_cls, start=Xc)
    in_cone, in_ends = np.zeros(len(Xc), dtype=bool), np.zeros(len(Xc), dtype=bool)
    in_cone[cone.point] = True
    in_ends[ends.point] = True
    scale = float(cp.mesh_scale)
    surface = ScaledSurface.of(mesh, scale, behind.scale)
    parts = _components(free, uniq, fixed_cls)
    Y = Xc.copy()
    failures: list[str] = []
    failed_at: list[str] = []  # the mesh vertex of each failed tuck
    hint = "try another cut or root face, or --fold approximate"
    point_margin = np.full(len(Y), MARGIN_REL)  # how far behind the surface each class is held
    kept = np.zeros(len(Y), dtype=int)  # classes of the groups folded with the ends (2) or the cones (1)
    levels = _levels(behind, cone, ends)
    for part in parts:
        # first with the fins' ends behind the faces around their vertices, and a saddle's tuck
        # within its cone, behind every face around it (else it can cross a face of its own fan
        # between two points each behind the face over it); then with the cone alone
        extra = [(2, levels[2])] if in_ends[part].any() else []
        extra += [(1, levels[1])] if in_cone[part].any() else []
        for level, held in extra:
            Y2, worst, front = _solve_part(Y, part, uniq, target, held, saddle, surface, tol, max_iter)
            if _folds(worst, front):
                Y, kept[part] = Y2, level
                break
        if kept[part[0]]:
            continue
        Y, worst, front = _solve_part(Y, part, uniq, target, behind, saddle, surface, tol, max_iter)
        if not _folds(worst, front):
            # start again from an umbrella around the joint axis
            Y2, worst, front = _solve_part(_umbrella_start(Y, part, cp, cls, on_mesh, mesh, surface.axis), part, uniq,
                                           target, behind, saddle, surface, tol, max_iter)
            if _folds(worst, front):
                Y = Y2
                continue
        if not _folds(worst, front):
            # a tuck that must lie closer to the surface than the margin: smaller margins
            for margin in SMALL_MARGINS:
                Y2, worst2, front2 = _solve_part(Y, part, uniq, target, behind, saddle, surface, tol, max_iter, margin)
                if _folds(worst2, front2, margin):
                    Y, point_margin[part] = Y2, margin
                    break
            if point_margin[part[0]] < MARGIN_REL:
                continue
        if not _folds(worst, front):
            # start again from random perturbations (the failure is often a flat-folded trap)
            Y2 = _restarted(Y, part, uniq, target, behind, saddle, surface, tol, max_iter, seed=int(part[0]))
            if Y2 is not None:
                Y = Y2
                continue
        edges = _fins_of(part, uniq, boundary_fin) if not _folds(worst, front) else []
        if edges:
            # on the disk's boundary: turn the fins on the boundary edges and cut edges around it
            Y2 = _turned_fins(Y, part, parts, uniq, target, behind, saddle, surface, tol, max_iter, cp, mesh, cls,
                              on_mesh, Xc, fins, [dict.fromkeys(edges, turn) for turn in BOUNDARY_TURNS])
            if Y2 is not None:
                Y = Y2
                continue
        if not _folds(worst, front):
            # let the fins around this vertex tuck turn about their edges too, with the vertex
            # tucks at their other ends
            wider = _with_neighbours(part, parts, uniq, fixed_cls & ~on_mesh)
            Y2, worst, front = _solve_part(Y, wider, uniq, target, behind, saddle, surface, tol, max_iter)
            if _folds(worst, front):
                Y = Y2
                continue
        if not _folds(worst, front):
            # turn one or two of the fins next to it (held in its edge's bisecting plane, a fin can
            # hold a point of the tuck in front of a face: the bunny's vertex 29), first with the
            # ends and cones held as in the first attempt
            Y2 = None
            for level, held in [(2, levels[2]), (0, behind)]:
                Y2 = _turned_fins(Y, part, parts, uniq, target, held, saddle, surface, tol, max_iter, cp, mesh, cls,
                                  on_mesh, Xc, fins, _fin_choices(_fins_of(part, uniq, fin_key)))
                if Y2 is not None:
                    kept[part] = level
                    break
            if Y2 is not None:
                Y = Y2
                continue
        if not _folds(worst, front):  # fail fast, naming the vertex tuck
            f = _tuck_face(cp, cls, part)
            what = (f"stays stretched (largest relative length error {worst:.2g})" if worst > ISOMETRY_TOL
                    else f"cannot hide behind the surface (a point stays {front:.2g} edge lengths in front of a face plane)")
            if not failures and edges:
                what += " on the disk's boundary (the cut or the surface's edge), where a tuck has the least room"
                hint = "try a cut that avoids that vertex, another root face, or --fold approximate"
            failures.append(f"the {_molecule(cp, f)} {what}")
            failed_at.append(str(cp.face_element[f]))
            if not keep_going:
                break
    if failures:
        more = (f" (and {len(failures) - 1} other vertex tucks of {len(parts)}, at mesh vertices "
                f"{', '.join(failed_at[1:])})" if len(failures) > 1 else "")
        error = DesignError(f"no exact folded form: {failures[0]}{more}; {hint}")
        error.mesh_vertex = int(failed_at[0])  # design stops trying layouts when this repeats
        raise error
    if is_closed(mesh):
        # tucks that reach through the solid elsewhere: hold each such point behind the face it
        # came out of as well, and solve its part again (an active set, a few rounds)
        for _ in range(OUTSIDE_ROUNDS):
            more = _outside_half_spaces(Y, cls, fixed_cls, mesh, scale, surface)
            if more is None:
                break
            behind = behind.extended(more)
            levels = _levels(behind, cone, ends)
            touched = set(more.point.tolist())
            for part in parts:
                if touched.intersection(part.tolist()):
                    margin = float(point_margin[part[0]])
                    held = levels[kept[part[0]]]
                    Y, worst, front = _solve_part(Y, part, uniq, target, held, saddle, surface, tol, max_iter,
                                                  margin)
                    if not _folds(worst, front, margin):  # fail fast: no later round mends it
                        f = _tuck_face(cp, cls, part)
                        what = (f"stays stretched (largest relative length error {worst:.2g})" if worst > ISOMETRY_TOL
                                else f"stays in front of a face plane (by {front:.2g} edge lengths)")
                        raise DesignError(f"no exact folded form keeps every tuck inside the solid: the "
                                          f"{_molecule(cp, f)} reaches through the surface elsewhere and, held "
                                          f"behind it, {what}; try another cut or root face, or --fold approximate")
    # tuck faces that cross a mesh face near their molecule: hold their points in front of it
    # behind it too and solve the part again, kept only where it still folds (an active set)
    crossing = _TuckTriangles.of(cp, cls, mesh)
    for _ in range(CROSSING_ROUNDS):
        more = crossing.half_spaces(Y, fixed_cls, surface)
        held_more = np.zeros(len(Y), dtype=bool)
        held_more[more.point] = True
        mended = False
        for part in [p for p in parts if held_more[p].any()]:
            margin = float(point_margin[part[0]])
            Y2, worst, front = _solve_part(Y, part, uniq, target, levels[kept[part[0]]].extended(more), saddle,
                                           surface, tol, max_iter, margin)
            if _folds(worst, front, margin):
                Y, mended = Y2, True
                rows = np.isin(more.point, part)
                behind = behind.extended(HalfSpaces(more.point[rows], more.normal[rows], more.offset[rows], more.scale))
                levels = _levels(behind, cone, ends)
        if not mended:
            break
    for part in parts:  # polish: the sinks' cuts make thin faces, whose diagonals magnify errors
        rows = _touching(uniq, part)
        Y, _ = levenberg_marquardt(Y, part, uniq[rows], target[rows], POLISH_TOL, POLISH_ITER)
    behind = behind.extended(sector_half_spaces(Y, saddle, surface))
    out = Y[cls]
    if len(behind.point):
        over = (np.einsum("ij,ij->i", behind.normal, Y[behind.point]) - behind.offset) / behind.scale
        over += 0.5 * point_margin[behind.point] - MARGIN_REL  # > 0: not even half its margin behind the plane
        k = int(np.argmax(over))
        if over[k] > 0:
            f = next(f for f, face in enumerate(cp.faces) if any(cls[v] == behind.point[k] for v in face)
                     and cp.face_kind[f] != "surface")
            raise DesignError(f"no exact folded form hides every tuck: the {_molecule(cp, f)} stays in front of "
                              f"the surface, or on it (by {over[k] - 0.5 * point_margin[behind.point[k]]:.2g} edge lengths); try another cut or root face")

    check = check_isometry(cp, out, rel_tol=ISOMETRY_TOL)
    if not check.ok:
        f = int(check.where.split()[1]) if check.where.startswith("face ") else 0
        raise DesignError(f"no exact folded form: faces stay stretched (largest relative length error "
                          f"{check.worst:.2g}, {check.violations} faces) around the {_molecule(cp, f)}; "
                          "try another cut or root face")
    return with_fold_angles(cp, out, mesh, hidden)


def flat_crimp_signs(cp: CreasePattern, assignment: list[str], flat: np.ndarray) -> list[str]:
    """Assignments that satisfy Maekawa's theorem (|M - V| = 2) at every vertex whose folded
    creases all fold flat, where a flat crimp had kept its designed sign: at such a vertex of
    degree 4 with all four valleys, two of them on one straight line (a Voronoi valley or a fin
    axis) and the other two a crimp crease and its mirror image in the other layer, one of the
    pair must be a mountain (the two layers face opposite ways). The first of the pair,
    counter-clockwise after the line, whose other end is not itself a fully flat vertex is made
    the mountain (where both ends are, nothing is changed: the flip would have to run on along
    the lines). Which layer lies on top is not computed, so this is the local choice, not a
    checked layer order; check_maekawa counts what is left."""
    out = list(assignment)
    V = cp.vertices
    around: dict[int, list[int]] = {}
    for e, (a, b) in enumerate(cp.edges.tolist()):
        around.setdefault(a, []).append(e)
        around.setdefault(b, []).append(e)
    # flipping V to M keeps every crease folded, so which vertices are fully flat stays the same
    all_flat = fully_flat_vertices(cp.edges, np.array(out), flat, len(V))
    for v, edges in around.items():
        folded = [e for e in edges if out[e] in ("M", "V")]
        if len(folded) != 4 or not all_flat[v] or any(out[e] != "V" for e in folded):
            continue
        ends = [int(cp.edges[e][1] if cp.edges[e][0] == v else cp.edges[e][0]) for e in folded]
        d = V[ends] - V[v]
        order = np.argsort(np.arctan2(d[:, 1], d[:, 0]))
        folded, ends = [folded[k] for k in order], [ends[k] for k in order]
        u = d[order] / np.linalg.norm(d[order], axis=1)[:, None]
        lines = [k for k in range(2) if u[k] @ u[k + 2] < -1 + 1e-9]  # creases k, k + 2 on one line
        if len(lines) != 1:
            continue  # no straight line through v, or two crossing: not a crimp pair
        # the pair's crease whose other end is not itself fully flat (flipping one that is would
        # break Maekawa, or a straight valley, there)
        pair = [k for k in (lines[0] + 1, (lines[0] + 3) % 4) if not all_flat[ends[k]]]
        if pair:
            out[folded[pair[0]]] = "M"
    return out


def with_fold_angles(cp: CreasePattern, X: np.ndarray, mesh: PolyMesh, hidden: bool = True) -> CreasePattern:
    """The pattern with the exact folded form X (one 3D point per vertex), every edge's fold angle
    the signed dihedral angle of X and its assignment following the sign (assignments_from_angles),
    after the independent checks (pattern.verify_folded: surface on the mesh, angles and
    assignments agreeing and, unless hidden=False, the tucks hidden: check_hidden); a DesignError
    naming the failed check otherwise."""
    angles = signed_fold_angles(cp.edges, cp.faces, X)
    assignment = assignments_from_angles(cp.assignment, angles)
    angles[np.array([a == "F" or a == "B" for a in assignment], dtype=bool)] = 0.0
    flat = 180.0 - np.abs(angles) < FLAT_DEG  # a flat fold's sign is its assignment's
    assignment = flat_crimp_signs(cp, assignment, flat)
    angles[flat] = np.where(np.array(assignment)[flat] == "V", 180.0, -180.0)
    result = replace(cp, folded=X, fold_angle=angles, assignment=assignment)
    size = float(np.ptp(X, axis=0).max()) or 1.0
    _raise_failed(check_surface(result, X, mesh, 1e-9 * size), check_angles(result, X))
    if hidden:
        check_hidden(result, mesh)
    return result


def check_hidden(cp: CreasePattern, mesh: PolyMesh) -> None:
    """The DesignError of the first failing check of the folded form's tucks: inside a closed mesh
    (check_inside), no tuck face crossing a surface face (check_crossing)."""
    X = np.asarray(cp.folded, dtype=np.float64)
    size = float(np.ptp(X, axis=0).max()) or 1.0
    _raise_failed(check_inside(cp, X, mesh, 1e-9 * size), check_crossing(cp, X, 1e-9 * size))


def _raise_failed(*checks) -> None:
    for c in checks:
        if not c.ok:
            raise DesignError(f"the exact folded form fails the {c.name} check ({c.violations}x) at {c.where}; "
                              "try another cut or root face")

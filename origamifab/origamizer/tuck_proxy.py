"""The tuck proxy (paper Section 4.3.1) and the 3D conditions it gives: (10), (11), (13), (14).

Place in the pipeline: part of `solve`, built from the input mesh alone (pure geometry, no layout;
once per mesh, solve.mesh_tuck_proxy): solve refuses a layout whose polygons fail (13) or (14)
and reports (10) and (11) on its result (conditions.tuck_conditions); the exact folded form
(folded_form.py, tuck_bounds.py) uses the joint axes.

Construction:
- Joint axes: from each vertex a ray is shot inward, in the direction that makes the largest
  smallest angle with the planes of the faces around the vertex (the centre of the smallest cap
  of the sphere holding their inward normals: the direction of the min-norm point of the normals'
  convex hull). At a flat or symmetric convex vertex this is the negative vertex normal; at a saddle
  it is the direction that is most clearly behind every face. Where no direction is behind all the
  faces (a wild saddle) the negative area-weighted normal is used (whichever of the two has the
  larger margin). The min-norm point is found by a projected gradient, exactly (Wolfe) where that
  leaves the margin near zero.
- Trimming: the axis ends on an inward offset of the surface at depth `offset` (locally, at
  distance `offset` from the nearest face plane), capped at `max_stretch * offset` and at
  HIT_SHARE of the way to the first surface triangle it points at (first_hits); then every
  pair of proxy triangles that share no corner (strip against strip, strip against surface) is
  tested for intersection, and the axes of intersecting triangles are shortened until none is left
  (an axis still in an intersection after max_rounds shrinks, which happens where shrunk axis
  ends touch a surface triangle's corners, gets depth 0: no room for a tuck there).
- Strips: edge ij gives the quad v_i, v_j, v_j + d'(j) a_j, v_i + d'(i) a_i, as two triangles.
- d'(i) is the trimmed axis length; tau'(i, j) the angle at v_i between the axis and edge ij.

Surfaces with a boundary: the tucks go behind the surface, the side opposite the outward normal
given by the face orientation (Figure 20 (a)); `flip=True` puts them on the other side (Figure 20
(b)) — every axis is reversed and tau' becomes pi - tau'.

Conditions (angles in radians, lengths in mesh units; slack >= 0 means satisfied), for the
edge-tucking molecule ETM(i, j) seen from vertex i (theta, w as seen from i: the trapezoid widens
away from i when theta > 0):
- (10) phi(i, j) - theta(i, j) / 2 <= pi - tau'(i, j): the potential tuck angle
  tau = pi - phi + theta / 2 (the angle at the corner A of VTM(i) between the leg A B, on edge ij,
  and the crease from A to the Voronoi vertex O of the Delaunay triangle over ETM(i, j)'s side:
  pi / 2 + theta / 2 inside the trapezoid plus pi / 2 - phi inside that triangle) is at least
  tau'(i, j), because crimps can only reduce it.
- (11) w(i, j) <= 2 sin(tau'(i, j) - theta(i, j) / 2) d'(i). The paper prints alpha(i, j) where
  we put theta(i, j); derivation (tuck_width_slack): after the crimps the crease of the tuck flap
  that leaves A at angle tau' from the leg lies on the joint axis; it ends where it meets the
  flap's folded edge, the trapezoid's axis line (at distance w / 2 from A, at angle theta / 2 to
  the leg), so its length is d_edge = (w / 2) / sin(tau' - theta / 2), and d_edge <= d'(i) is
  (11). Where (10) holds the crease meets that line inside the flap (on the trapezoid's axis, or
  on the Voronoi valley M O that continues it into VTM(i)). A flat vertex (tau' = pi / 2,
  theta = 0) gives w / 2 <= d': the fin of depth w / 2 fits the proxy.
- (13) tau'(i, j0) + tau'(i, j1) < 2 pi - alpha, (14) max(tau'(i, j0), tau'(i, j1)) < pi, at the
  corner of a polygon at vertex i between its edges ij0 and ij1 (alpha its corner angle). By the
  triangle inequality on the sphere tau'(i, j0) + tau'(i, j1) >= 2 pi - alpha at a reflex corner
  (alpha > pi), so (13) fails at every concave corner (why Section 5.2 triangulates them); at a
  convex corner it fails only when the axis lies in the polygon's plane.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..mesh.polymesh import PolyMesh
from ..mesh.topology import Topology

OFFSET = 1.0  # default offset depth, in mean edge lengths
MAX_STRETCH = 3.0  # an axis is at most this many offsets long
SHRINK = 0.6  # factor applied to the axes of intersecting triangles per trimming round
HIT_SHARE = 0.5  # an axis starts at most this share of the way to the surface it points at


@dataclass(frozen=True)
class TuckProxy:
    """The joint axes and strips of a mesh."""

    mesh: PolyMesh
    flip: bool
    offset: float  # depth of the inward offset surface the axes end on
    axis: np.ndarray  # (V, 3) unit joint-axis direction (zero for a vertex no face uses)
    depth: np.ndarray  # (V,) d'(i), the trimmed axis length
    margin: np.ndarray  # (V,) sine of the smallest angle between the axis and a face plane at i
    tau: np.ndarray  # (E, 2): tau'(a, b) and tau'(b, a) for edge e = (a, b), PolyMesh.edges order
    corner_vertex: np.ndarray  # (C,) vertex i of every face corner
    corner_face: np.ndarray  # (C,) face of the corner
    corner_next: np.ndarray  # (C,) j0: the vertex after i in the face
    corner_prev: np.ndarray  # (C,) j1: the vertex before i in the face
    corner_alpha: np.ndarray  # (C,) corner angle, in (0, 2 pi)
    trim_rounds: int  # how many trimming rounds were needed

    @property
    def ends(self) -> np.ndarray:
        """(V, 3) the inner end of every joint axis."""
        return self.mesh.vertices + self.depth[:, None] * self.axis

    def strips(self) -> np.ndarray:
        """(E, 2, 3, 3): the two triangles of every edge's strip, corners as points."""
        return strip_triangles(self.mesh.vertices, self.ends, self.mesh.edges)

    def tau_prime(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """tau'(i, j) for arrays of vertex pairs: the angle at vertex i between its joint axis and
        the segment towards vertex j (any pair, e.g. a diagonal added by triangulation)."""
        i = np.asarray(i, dtype=np.int64)
        j = np.asarray(j, dtype=np.int64)
        return _angle(self.axis[i], self.mesh.vertices[j] - self.mesh.vertices[i])

    def necessary_conditions(self) -> dict[str, dict]:
        """(13) and (14) at every face corner of the mesh: {"13": entry, "14": entry, ...} in the
        format of conditions.evaluate (min_slack, where, violations; both are strict, so a zero
        slack is a violation), each also restricted to the concave corners ("13 concave",
        "14 concave")."""
        s13, s14 = corner_slacks(self, self.corner_vertex, self.corner_next, self.corner_prev, self.corner_alpha)
        where = self._where_corner
        concave = np.flatnonzero(self.corner_alpha > np.pi)
        report = {"13": slack_entry(s13, where, strict=True), "14": slack_entry(s14, where, strict=True)}
        report["13 concave"] = slack_entry(s13[concave], lambda k: where(int(concave[k])), strict=True)
        report["14 concave"] = slack_entry(s14[concave], lambda k: where(int(concave[k])), strict=True)
        return report

    def _where_corner(self, k: int) -> str:
        return f"vertex {int(self.corner_vertex[k])} in face {int(self.corner_face[k])}"


# --------------------------------------------------------------------------- conditions (10), (11)
def tuck_angle_slack(phi: np.ndarray, theta: np.ndarray, tau_prime: np.ndarray) -> np.ndarray:
    """Slack of (10): (pi - tau') - (phi - theta / 2), elementwise."""
    return (np.pi - np.asarray(tau_prime)) - (np.asarray(phi) - 0.5 * np.asarray(theta))


def tuck_width_slack(w: np.ndarray, tau_prime: np.ndarray, theta: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """Slack of (11): d'(i) - d_edge(i, j) expressed as a width, 2 sin(tau' - theta / 2) d' - w
    (mesh units), elementwise. theta(i, j) and w(i, j) as seen from i.

    Derivation: in the flat-folded flap at the corner A (vertex i) the leg A B runs along edge ij
    and the flap's folded edge is the trapezoid's axis, at angle theta / 2 to the leg and at
    distance w / 2 from A (the midpoint M of the side of width w is on it and A M is perpendicular
    to it). The crimps turn the flap so that the crease leaving A at angle tau' from the leg lies on
    the joint axis; that crease reaches the folded edge after d_edge = (w / 2) / sin(tau' - theta / 2).
    d_edge <= d' is w <= 2 sin(tau' - theta / 2) d' (the paper's (11) with its alpha read as theta:
    with the face's sector angle a flat vertex would give w <= 2 sin(pi / 2 - alpha / 2) d' instead
    of the fin depth w / 2 <= d'). Where sin(tau' - theta / 2) <= 0 the crease never meets the folded
    edge: any width > 0 fails."""
    return 2.0 * np.sin(np.asarray(tau_prime) - 0.5 * np.asarray(theta)) * np.asarray(depth) - np.asarray(w)


def corner_slacks(proxy: "TuckProxy", i: np.ndarray, j0: np.ndarray, j1: np.ndarray,
                  alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Slacks of (13) and (14) at polygon corners: vertex i between its neighbours j0 and j1 (mesh
    vertices; any polygon, e.g. a piece of a triangulated face), corner angle alpha."""
    t0 = proxy.tau_prime(i, j0)
    t1 = proxy.tau_prime(i, j1)
    return 2 * np.pi - np.asarray(alpha) - (t0 + t1), np.pi - np.maximum(t0, t1)


def slack_entry(slack: np.ndarray, where: Callable[[int], str], tol: float = 1e-9, strict: bool = False) -> dict:
    """{"min_slack", "where", "violations"} of a slack array (NaN entries are ignored). A place
    violates the condition when its slack is below -tol, or with `strict` (a strict inequality)
    at most tol."""
    slack = np.asarray(slack, dtype=float)
    ok = np.flatnonzero(np.isfinite(slack))
    if len(ok) == 0:
        return {"min_slack": None, "where": None, "violations": 0}
    k = int(ok[np.argmin(slack[ok])])
    bad = slack[ok] <= tol if strict else slack[ok] < -tol
    return {"min_slack": float(slack[k]), "where": where(k), "violations": int(bad.sum())}


def evaluate_3d(
    proxy: TuckProxy,
    i: np.ndarray,
    j: np.ndarray,
    theta: np.ndarray,
    phi: np.ndarray,
    w: np.ndarray,
    scale: float | None = None,
    tol: float = 1e-9,
    where: Callable[[int], str] | None = None,
) -> dict[str, dict]:
    """Conditions (10) and (11) for edge-tucking molecules ETM(i, j) seen from vertex i: arrays of
    mesh vertices i, j and, per entry, theta(i, j), w(i, j) (both as seen from i), and phi(i, j)
    (the Delaunay apex angle on the side of VTM(i) shared with ETM(i, j)). Width slack is divided
    by `scale` (default: the mean edge length) like the other length conditions. where(k) names
    entry k (default: "edge i-j at vertex i")."""
    i = np.asarray(i, dtype=np.int64)
    j = np.asarray(j, dtype=np.int64)
    tau = proxy.tau_prime(i, j)
    if scale is None:
        scale = mean_edge_length(proxy.mesh)
    s10 = tuck_angle_slack(phi, theta, tau)
    s11 = tuck_width_slack(w, tau, theta, proxy.depth[i]) / scale
    if where is None:
        where = lambda k: f"edge {int(i[k])}-{int(j[k])} at vertex {int(i[k])}"  # noqa: E731
    return {
        "10": {**slack_entry(s10, where, tol), "condition": "phi - theta/2 <= pi - tau' (tuck angle)"},
        "11": {**slack_entry(s11, where, tol), "condition": "w <= 2 sin(tau' - theta/2) d' (tuck width)"},
    }


# --------------------------------------------------------------------------- geometry helpers
def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between row vectors, robust near 0 and pi."""
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    return np.arctan2(cross, np.einsum("...k,...k->...", a, b))


def mean_edge_length(mesh: PolyMesh) -> float:
    e = mesh.edges
    return float(np.linalg.norm(mesh.vertices[e[:, 1]] - mesh.vertices[e[:, 0]], axis=1).mean())


def strip_triangles(vertices: np.ndarray, ends: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(E, 2, 3, 3): triangles (v_a, v_b, end_b) and (v_a, end_b, end_a) of each edge (a, b)."""
    a, b = edges[:, 0], edges[:, 1]
    t1 = np.stack([vertices[a], vertices[b], ends[b]], axis=1)
    t2 = np.stack([vertices[a], ends[b], ends[a]], axis=1)
    return np.stack([t1, t2], axis=1)


def _project_simplex(y: np.ndarray) -> np.ndarray:
    """Euclidean projection of each row onto the probability simplex."""
    n = y.shape[1]
    u = -np.sort(-y, axis=1)
    css = np.cumsum(u, axis=1) - 1.0
    idx = np.arange(1, n + 1)
    cond = u - css / idx > 0
    rho = n - 1 - np.argmax(cond[:, ::-1], axis=1)
    tau = css[np.arange(len(y)), rho] / (rho + 1)
    return np.maximum(y - tau[:, None], 0.0)


def _min_norm_points(points: np.ndarray, iterations: int = 300) -> np.ndarray:
    """(N, 3): the point of smallest norm in the convex hull of each row's points (N, k, 3), by
    accelerated projected gradient on the barycentric weights; a row whose result fails the
    optimality test (x is the min-norm point iff p . x >= |x|^2 for every point p) while its
    direction is hardly or not at all behind every point's plane is solved again exactly
    (_wolfe): a very flat convex corner converges too slowly for the gradient."""
    x = _min_norm_gradient(points, iterations)
    sq = np.einsum("nd,nd->n", x, x)
    worst = np.einsum("nkd,nd->nk", points, x).min(axis=1)
    # only where the direction's margin (worst / |x|) is near zero or negative does the slow
    # convergence matter (the bunny has none: most of its rows are 1e-5 from converged)
    unsure = (worst < sq - 1e-9) & (worst < 1e-3 * np.sqrt(sq))
    for r in np.flatnonzero(unsure).tolist():  # the points are unit normals
        exact = _wolfe(points[r])
        if 1e-18 < exact @ exact < sq[r]:  # (the origin in the hull: no direction; left alone)
            x[r] = exact
    return x


def _wolfe(points: np.ndarray, max_steps: int = 100) -> np.ndarray:
    """The point of smallest norm in the convex hull of a few points (k, 3): Wolfe's algorithm
    (1976): grow a corral S by the point most opposed to x, move x to the affine minimum of S,
    and where that leaves the hull step back to its border and drop the points at zero weight."""
    pts = np.unique(points, axis=0)
    S = [int(np.argmin(np.einsum("kd,kd->k", pts, pts)))]
    lam = np.array([1.0])
    x = pts[S[0]].copy()
    scale = max(float(np.einsum("kd,kd->k", pts, pts).max()), 1e-300)
    for _ in range(max_steps):
        j = int(np.argmin(pts @ x))
        if x @ x - pts[j] @ x <= 1e-15 * scale or j in S:
            break
        S.append(j)
        lam = np.append(lam, 0.0)
        while True:
            P = pts[S]
            m = len(S)
            A = np.zeros((m + 1, m + 1))
            A[:m, :m] = P @ P.T
            A[:m, m] = A[m, :m] = 1.0
            rhs = np.zeros(m + 1)
            rhs[m] = 1.0
            mu = np.linalg.lstsq(A, rhs, rcond=None)[0][:m]
            if (mu > 1e-15).all():
                lam = mu
                break
            neg = mu <= 1e-15
            step = np.min(lam[neg] / np.maximum(lam[neg] - mu[neg], 1e-300))
            lam = lam + step * (mu - lam)
            keep = lam > 1e-15
            S = [v for v, k in zip(S, keep) if k]
            lam = lam[keep] / lam[keep].sum()
        x = lam @ pts[S]
    return x


def _min_norm_gradient(points: np.ndarray, iterations: int) -> np.ndarray:
    """The accelerated projected gradient of _min_norm_points, all rows at once."""
    n, k, _ = points.shape
    lam = np.full((n, k), 1.0 / k)
    gram = np.einsum("nid,njd->nij", points, points)
    step = 1.0 / np.maximum(np.linalg.norm(gram, ord=2, axis=(1, 2)), 1e-12)
    y = lam.copy()
    t = 1.0
    for _ in range(iterations):
        grad = np.einsum("nij,nj->ni", gram, y)
        new = _project_simplex(y - step[:, None] * grad)
        t_next = 0.5 * (1 + np.sqrt(1 + 4 * t * t))
        y = new + ((t - 1) / t_next) * (new - lam)
        lam, t = new, t_next
    return np.einsum("ni,nid->nd", lam, points)


def joint_axes(topo: Topology, flip: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) unit joint-axis directions and (V,) margins (sine of the smallest angle between the
    axis and the plane of a face at the vertex; negative if the axis is in front of some face)."""
    nv = topo.n_vertices
    normals = topo.face_vector_areas
    unit = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    inward = unit if flip else -unit
    fans = topo.vertex_faces
    kmax = max((len(f) for f in fans), default=0)
    axis = np.zeros((nv, 3))
    margin = np.zeros(nv)
    used = np.array([len(f) > 0 for f in fans], dtype=bool)
    if kmax == 0:
        return axis, margin
    pad = np.zeros((nv, kmax, 3))
    for v, fan in enumerate(fans):
        if fan:
            idx = list(fan) + [fan[0]] * (kmax - len(fan))
            pad[v] = inward[idx]
    x = _min_norm_points(pad[used])
    norm = np.linalg.norm(x, axis=1)
    direction = x / np.maximum(norm, 1e-300)[:, None]
    # Fallback: the area-weighted inward normal.
    area_normal = np.zeros((nv, 3))
    he = topo.he
    np.add.at(area_normal, he.he_from, (normals if flip else -normals)[he.he_face])
    fallback = area_normal[used] / np.maximum(np.linalg.norm(area_normal[used], axis=1, keepdims=True), 1e-300)
    best = np.einsum("nkd,nd->nk", pad[used], direction).min(axis=1)
    other = np.einsum("nkd,nd->nk", pad[used], fallback).min(axis=1)
    take = (norm > 1e-12) & (best >= other)
    axis[used] = np.where(take[:, None], direction, fallback)
    margin[used] = np.where(take, best, other)
    return axis, margin


# --------------------------------------------------------------------------- intersection tests
def _triangle_pairs_overlap(ta: np.ndarray, tb: np.ndarray, tol: float) -> np.ndarray:
    """(P,) True where triangles ta[p] and tb[p] (P, 3, 3) intersect or touch (separating-axis
    test: face normals, edge-edge cross products, and in-plane axes for coplanar pairs). Pairs that
    one triangle's plane already separates skip the full test."""
    hit = np.zeros(len(ta), dtype=bool)
    if len(ta) == 0:
        return hit
    na = np.cross(ta[:, 1] - ta[:, 0], ta[:, 2] - ta[:, 0])
    nb = np.cross(tb[:, 1] - tb[:, 0], tb[:, 2] - tb[:, 0])
    db = np.einsum("pvd,pd->pv", tb - ta[:, :1], na)
    da = np.einsum("pvd,pd->pv", ta - tb[:, :1], nb)
    la = tol * np.linalg.norm(na, axis=1)[:, None]
    lb = tol * np.linalg.norm(nb, axis=1)[:, None]
    apart = (db > la).all(axis=1) | (db < -la).all(axis=1) | (da > lb).all(axis=1) | (da < -lb).all(axis=1)
    rest = np.flatnonzero(~apart)
    hit[rest] = _sat_overlap(ta[rest], tb[rest], tol)
    return hit


def _sat_overlap(ta: np.ndarray, tb: np.ndarray, tol: float) -> np.ndarray:
    """The separating-axis test behind _triangle_pairs_overlap."""
    ea = np.roll(ta, -1, axis=1) - ta  # (P, 3, 3) edges
    eb = np.roll(tb, -1, axis=1) - tb
    na = np.cross(ea[:, 0], ea[:, 1])
    nb = np.cross(eb[:, 0], eb[:, 1])
    axes = [na[:, None], nb[:, None]]
    axes.append(np.cross(ea[:, :, None, :], eb[:, None, :, :]).reshape(-1, 9, 3))
    axes.append(np.cross(na[:, None, :], ea))
    axes.append(np.cross(nb[:, None, :], eb))
    ax = np.concatenate(axes, axis=1)  # (P, 17, 3)
    length = np.linalg.norm(ax, axis=2, keepdims=True)
    scale = max(float(np.abs(ea).max(initial=0.0)), float(np.abs(eb).max(initial=0.0)), 1e-300)
    valid = length[..., 0] > 1e-12 * scale * scale
    ax = ax / np.maximum(length, 1e-300)
    pa = np.einsum("pkd,pvd->pkv", ax, ta)
    pb = np.einsum("pkd,pvd->pkv", ax, tb)
    separated = (pa.max(axis=2) < pb.min(axis=2) - tol) | (pb.max(axis=2) < pa.min(axis=2) - tol)
    return ~(separated & valid).any(axis=1)


def _group_pairs(sorted_keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions (p, q), p < q, of every two equal entries of a sorted key array."""
    n = len(sorted_keys)
    starts = np.flatnonzero(np.r_[True, sorted_keys[1:] != sorted_keys[:-1]])
    ends = np.r_[starts[1:], n]
    group_end = np.repeat(ends, ends - starts)
    count = group_end - np.arange(n) - 1
    first = np.repeat(np.arange(n), count)
    second = first + 1 + (np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count))
    return first, second


def _box_pairs(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(P, 2) index pairs (a < b) of axis-aligned boxes that overlap, found through a uniform grid
    whose cells are about the size of a typical box."""
    n = len(lo)
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    extent = (hi - lo).max(axis=1)
    cell = max(float(np.median(extent)), 1e-12 * max(float(extent.max()), 1e-300))
    c_lo = np.floor((lo - lo.min(axis=0)) / cell).astype(np.int64)
    c_hi = np.floor((hi - lo.min(axis=0)) / cell).astype(np.int64)
    span = c_hi - c_lo + 1
    count = span.prod(axis=1)
    box = np.repeat(np.arange(n), count)
    k = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    sx, sy = span[box, 0], span[box, 1]
    cx = c_lo[box, 0] + k % sx
    cy = c_lo[box, 1] + (k // sx) % sy
    cz = c_lo[box, 2] + k // (sx * sy)
    size = int(c_hi.max()) + 2
    key = (cx * size + cy) * size + cz
    order = np.argsort(key, kind="stable")
    p, q = _group_pairs(key[order])
    a, b = box[order[p]], box[order[q]]
    keep = ((lo[a] <= hi[b]) & (lo[b] <= hi[a])).all(axis=1)
    # Two overlapping boxes share every cell their overlap covers; keep the pair only in the cell
    # that holds the overlap's lowest corner, so that each pair is found once.
    corner = np.maximum(c_lo[a], c_lo[b])
    cell_key = (corner[:, 0] * size + corner[:, 1]) * size + corner[:, 2]
    keep &= cell_key == key[order[p]]
    a, b = a[keep], b[keep]
    return np.stack([np.minimum(a, b), np.maximum(a, b)], axis=1)


def surface_triangles(mesh: PolyMesh) -> np.ndarray:
    """(T, 3) vertex triples: every face fan-triangulated from its first corner."""
    tris = [(f[0], f[k], f[k + 1]) for f in mesh.faces for k in range(1, len(f) - 1)]
    return np.array(tris, dtype=np.int64).reshape(-1, 3)


def proxy_triangles(mesh: PolyMesh) -> tuple[np.ndarray, np.ndarray]:
    """Point ids of every proxy and surface triangle: (T, 3) ids (vertex v is v, the end of the
    axis of v is V + v) and (T,) True for strip triangles."""
    nv = mesh.n_vertices
    e = mesh.edges
    a, b = e[:, 0], e[:, 1]
    strips = np.concatenate([np.stack([a, b, nv + b], 1), np.stack([a, nv + b, nv + a], 1)])
    surf = surface_triangles(mesh)
    ids = np.concatenate([strips, surf])
    is_strip = np.concatenate([np.ones(len(strips), bool), np.zeros(len(surf), bool)])
    return ids, is_strip


def first_hits(mesh: PolyMesh, axis: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """(V,) distance along each joint axis, within its first `depth`, to the first surface
    triangle that does not touch its vertex (inf where there is none). An axis that reaches the
    far side of a thin part would be trimmed anyway; stopping it short of that surface first
    leaves the trimming fewer pairs and rounds (bunny: 25k candidate pairs instead of 36k, 6
    rounds instead of 9)."""
    nv = mesh.n_vertices
    p = mesh.vertices
    q = p + depth[:, None] * axis
    tri_ids = surface_triangles(mesh)
    tris = p[tri_ids]
    lo = np.concatenate([np.minimum(p, q), tris.min(axis=1)])
    hi = np.concatenate([np.maximum(p, q), tris.max(axis=1)])
    pairs = _box_pairs(lo, hi)
    a, b = pairs[:, 0], pairs[:, 1]  # a < b: a segment (a < nv) against a triangle (b >= nv)
    keep = (a < nv) & (b >= nv)
    v, t = a[keep], b[keep] - nv
    keep = (tri_ids[t] != v[:, None]).all(axis=1)
    v, t = v[keep], t[keep]
    hit = np.full(nv, np.inf)
    if len(v) == 0:
        return hit
    d = axis[v]
    e1 = tris[t, 1] - tris[t, 0]
    e2 = tris[t, 2] - tris[t, 0]
    h = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > 1e-12 * np.einsum("ij,ij->i", e1, e1)
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    sv = p[v] - tris[t, 0]
    u = inv * np.einsum("ij,ij->i", sv, h)
    qv = np.cross(sv, e1)
    w = inv * np.einsum("ij,ij->i", d, qv)
    dist = inv * np.einsum("ij,ij->i", e2, qv)
    inside = ok & (u >= 0) & (w >= 0) & (u + w <= 1) & (dist > 0)
    np.minimum.at(hit, v[inside], dist[inside])
    return hit


def _strip_pairs(strip_lo: np.ndarray, strip_hi: np.ndarray, surf_lo: np.ndarray, surf_hi: np.ndarray,
                 ids: np.ndarray) -> np.ndarray:
    """(P, 2) triangle pairs whose boxes overlap, that share no corner and are not both surface
    triangles, for the trimming, where both triangles of a strip have the strip's box:
    the boxes are paired once per strip (E strip boxes and the surface triangles' boxes), then
    every pair of strips gives its four triangle pairs and a strip and a surface triangle two.
    Triangle t < E is the first triangle of strip t, E + t its second, 2E + k surface triangle k
    (proxy_triangles)."""
    n_e = len(strip_lo)
    pairs = _box_pairs(np.concatenate([strip_lo, surf_lo]), np.concatenate([strip_hi, surf_hi]))
    a, b = pairs[:, 0], pairs[:, 1]
    a, b = a[a < n_e], b[a < n_e]  # a < b: a strip, b a strip or a surface triangle
    strip_b = b < n_e
    sa, sb = a[strip_b], b[strip_b]
    fa, fb = a[~strip_b], b[~strip_b] + n_e  # unit n_e + k is triangle 2 n_e + k
    first = np.concatenate([sa, sa, sa + n_e, sa + n_e, fa, fa + n_e])
    second = np.concatenate([sb, sb + n_e, sb, sb + n_e, fb, fb])
    share = (ids[first][:, :, None] == ids[second][:, None, :]).any(axis=(1, 2))
    return np.stack([first[~share], second[~share]], axis=1)


def _trim(mesh: PolyMesh, axis: np.ndarray, depth: np.ndarray, max_rounds: int) -> tuple[np.ndarray, int]:
    """Shorten the axes of intersecting triangles until no two triangles that share no corner
    intersect. Shortening an axis only shrinks a strip within the hull of its first extent, so the
    candidate pairs are found once, and after the first round only pairs whose triangles changed
    are tested again."""
    nv = mesh.n_vertices
    ids, is_strip = proxy_triangles(mesh)
    strip_of = np.concatenate([np.arange(len(mesh.edges))] * 2)
    first = np.concatenate([mesh.vertices, mesh.vertices + depth[:, None] * axis])
    lo = first[ids].min(axis=1)
    hi = first[ids].max(axis=1)
    # A strip triangle may move anywhere within its strip's first extent.
    n_strip = len(strip_of)
    strip_lo = np.full((len(mesh.edges), 3), np.inf)
    strip_hi = np.full((len(mesh.edges), 3), -np.inf)
    np.minimum.at(strip_lo, strip_of, lo[:n_strip])
    np.maximum.at(strip_hi, strip_of, hi[:n_strip])
    pairs = _strip_pairs(strip_lo, strip_hi, lo[n_strip:], hi[n_strip:], ids)
    ends_of = np.where(ids >= nv, ids - nv, -1)  # (T, 3) vertex whose axis end each corner is
    test = np.ones(len(pairs), dtype=bool)
    depth = depth.copy()
    for rounds in range(max_rounds + 1):
        points = np.concatenate([mesh.vertices, mesh.vertices + depth[:, None] * axis])
        tris = points[ids]
        lo_now, hi_now = tris.min(axis=1), tris.max(axis=1)
        sub = pairs[test]
        near = ((lo_now[sub[:, 0]] <= hi_now[sub[:, 1]]) & (lo_now[sub[:, 1]] <= hi_now[sub[:, 0]])).all(axis=1)
        sub = sub[near]
        hit = _triangle_pairs_overlap(tris[sub[:, 0]], tris[sub[:, 1]], 0.0)
        if not hit.any():
            return depth, rounds
        bad = sub[hit]
        # Shorten, per intersecting pair, the longest axis among its corners (the one that spears
        # through; the others are left alone unless they are as long).
        corners = np.concatenate([ends_of[bad[:, 0]], ends_of[bad[:, 1]]], axis=1)  # (B, 6)
        length = np.where(corners >= 0, depth[np.maximum(corners, 0)], -1.0)
        longest = length >= length.max(axis=1, keepdims=True) * (1 - 1e-9)
        shrink = np.unique(corners[longest & (corners >= 0)])
        # still touching after max_rounds shrinks (a strip whose axis ends have shrunk onto the
        # corners of a surface triangle it shares no corner with): no proxy depth there
        depth[shrink] = depth[shrink] * SHRINK if rounds < max_rounds else 0.0
        changed = np.zeros(nv + 1, dtype=bool)
        changed[shrink] = True
        touched = changed[ends_of].any(axis=1)  # (T,) triangles with a shortened axis
        test = touched[pairs[:, 0]] | touched[pairs[:, 1]]
    return depth, max_rounds


# --------------------------------------------------------------------------- the proxy
def _corners(topo: Topology) -> tuple[np.ndarray, ...]:
    he = topo.he
    verts = topo.mesh.vertices
    i = he.he_from
    j0 = he.he_to
    j1 = he.he_from[he.he_prev]
    a = verts[j0] - verts[i]
    b = verts[j1] - verts[i]
    angle = _angle(a, b)
    normal = topo.face_vector_areas[he.he_face]
    # Faces are ccw seen from outside, so at a convex corner (j0 - i) x (j1 - i) points outward.
    reflex = np.einsum("ij,ij->i", np.cross(a, b), normal) < 0
    alpha = np.where(reflex, 2 * np.pi - angle, angle)
    return i, he.he_face, j0, j1, alpha


def tuck_proxy(
    mesh: PolyMesh,
    offset: float | None = None,
    flip: bool = False,
    max_stretch: float = MAX_STRETCH,
    max_rounds: int = 60,
) -> TuckProxy:
    """Build the tuck proxy of `mesh` (see the module docstring). `offset` is the depth of the
    inward offset surface in mesh units (default OFFSET mean edge lengths)."""
    topo = Topology(mesh)
    if offset is None:
        offset = OFFSET * mean_edge_length(mesh)
    axis, margin = joint_axes(topo, flip)
    depth = offset / np.maximum(margin, 1.0 / max_stretch)
    depth = np.where(np.linalg.norm(axis, axis=1) > 0, depth, 0.0)
    depth = np.minimum(depth, HIT_SHARE * first_hits(mesh, axis, depth))
    depth, rounds = _trim(mesh, axis, depth, max_rounds)
    e = mesh.edges
    tau = np.stack(
        [
            _angle(axis[e[:, 0]], mesh.vertices[e[:, 1]] - mesh.vertices[e[:, 0]]),
            _angle(axis[e[:, 1]], mesh.vertices[e[:, 0]] - mesh.vertices[e[:, 1]]),
        ],
        axis=1,
    )
    ci, cf, c0, c1, alpha = _corners(topo)
    return TuckProxy(
        mesh=mesh,
        flip=flip,
        offset=float(offset),
        axis=axis,
        depth=depth,
        margin=margin,
        tau=tau,
        corner_vertex=ci,
        corner_face=cf,
        corner_next=c0,
        corner_prev=c1,
        corner_alpha=alpha,
        trim_rounds=rounds,
    )

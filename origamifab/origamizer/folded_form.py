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
  into one unknown (mirror_corners.flat_classes: solving with them apart is singular at the
  solution).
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
  behind the face it came out of, kept where its group still folds (an active set, OUTSIDE_ROUNDS
  rounds; what does not fold so is left to the sinks and the checks after them). Then a tuck face that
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
  banded Cholesky within each column's envelope): first the lengths alone from
  crease's approximate form (to START_TOL), then with
  the half-spaces (to `tol`); these first attempts of the groups run WORKERS at a time, a few
  groups ahead (LOOKAHEAD; a group whose points or fins an earlier group's fallbacks moved is
  solved again, so the result is the same as one at a time), and so do the held rounds and the
  polish below. A group that fails is tried again from an umbrella around its joint
  axis; then held by SMALL_MARGINS behind the surface (a tuck whose exact form lies closer to it
  than MARGIN_REL; the genus-2 slab's vertex 13; at a flat vertex or one on a straight edge a
  tuck can lie against the surface, as at the refined L's vertex (4, 2, 1), which folds with
  1e-5); then from RESTARTS seeded random
  perturbations, its lengths solved by a dogleg trust
  region (scipy's least_squares, "dogbox"), which escapes the flat folds that trap
  Levenberg-Marquardt (crimps folded fully back; a failing group's local minimum is often one)
  (the umbrella and the margins read the group's own points only: the worker that made its first
  attempts makes them too, ahead, _Rescue); then on the disk's boundary (a boundary edge, or a
  copy of a cut edge, whose fin's far side is on the sheet's outline) with those fins turned by
  BOUNDARY_TURNS towards or away from their faces (a cut edge's fin only as far as it stays behind both faces: the bunny's vertex 192,
  whose fins' bisecting planes leave the tuck between them too little paper), the groups at
  the fins' other ends solved again; then with the fins around it free to turn; then with one
  fin next to it, or two, turned about its edge by FIN_TURNS (a fin between two faces only as
  far as it stays behind both; the turns that keep the fins behind the fans at their ends tried
  first), the tucks at the fins' other ends solved again (the bunny's vertex 29: a point of a
  thin split fin's end in front of a face; fewer turns for a tuck of many points, each turn
  solving it again: FIN_CHOICE_POINTS); the boundary turns and these start the tuck from the form
  it failed in (from crease's form where its lengths alone stalled); then fold_exact
  stops with a DesignError
  naming that vertex tuck (keep_going: after trying all, with how many failed).
- Sides shorter than NEAR_REL of the pattern (the valley between the two Voronoi vertices of
  nearly cocircular corners) are closed for all of the above: their ends are one point, and
  every length is taken with them closed (_short_sides_closed; such a side is stiff and stalls
  the solver). Then they are set apart and the groups holding them solved again (_set_apart).
- Then every group is polished to POLISH_TOL (at most POLISH_ITER steps, lengths alone: the sinks'
  cuts make thin faces whose diagonals magnify length errors 100-fold).
- Then the result is checked for isometry within 1e-6 (pattern.verify_folded), and
  fold_angles.with_fold_angles gives every edge the signed dihedral angle of the folded faces and
  the assignment that follows it, and runs the other checks (surface on the mesh, angles and
  assignments agreeing, tucks hidden: with hidden=False left to the caller, as design runs them
  after the sink folds).

The parts: mirror_corners (the classes), group_solve (the equations and one group's solve), tuck_fallbacks
(what a group that fails tries next), lm_solver (the solvers), tuck_bounds (the half-spaces behind the
surface), fins (the fins' middles), fold_angles (angles, assignments, checks); this module sets the
problem up, runs the groups and their fallbacks in turn, and checks the result.

What works and what does not (measured, tests/bench/bench_folded.py): every example folds
exactly with its tucks hidden: the cube, octahedron, saddle, bump (0.1-0.4 s), torus (~0.5 s: its
layout split for (11) has 1400 faces), the genus-2 double torus (~3 s with its crimps, then ~0.8 s
of sinks) and the bunny (2-3 s with its crimps, then 0.7-1 s of sinks, by the machine's load;
bench_folded, twenty-first session); so do 11 of
12 random 2 x 2 height fields. The twelfth fails at a boundary tuck that is a long thin spike
between two wide boundary fins (stretched 60%, from every start tried). An L of three cubes
with every face split 2 x 2 folds (tests); the L of three plain cubes only in the third layout
design tries (its tucks are up to three edges wide against a proxy depth of half an edge). The
6- and 12-sided cones fold with three crimp creases a flap (design's second try), not with two
(the apex's tuck cannot hide behind the faces around it even with no margin). The sharp-edged
voxel slab 5 x 3 with two holes, its faces split 2 x 2, has an exact folded form (tests; ~75 s), but tucks at
the holes' rims cross the hole walls and the sinks leave 18 tuck faces crossing; the plain
slabs 5 x 3 and larger fail at boundary tucks with too little room.
design --fold exact splits the edge molecules where the width condition (11) or the tuck angle
condition (10) fails (solve's split_11 and split_10, Section 7): where (10) fails badly tucks
rarely fold, and an edge tuck wider than (11) allows reaches out of the proxy (the bunny's
vertex 115). The half-spaces hold tuck points behind planes, not tuck
faces behind the surface; where the surface is not convex the crossing rounds add the planes a
face crosses.
"""

from __future__ import annotations

import math
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np

from ..errors import DesignError
from ..mesh.polymesh import PolyMesh
from ..pattern.crease_pattern import CreasePattern, FaceCorners, face_corners, molecule_name
from ..pattern.verify_folded import KnownWindings, check_isometry, face_pairs, is_closed, surface_corners
from .fins import Fins
from .fold_angles import with_fold_angles
from . import group_solve
from .group_solve import (ISOMETRY_TOL, Equations, First, components, first_attempts, folds_exactly,
                          held_levels, held_rounds, side_by_side, solve_part)
from .lm_solver import MAX_ITER, TOL, HalfSpaces, levenberg_marquardt
from .mirror_corners import flat_classes
from .solve import mesh_tuck_proxy
from .tuck_bounds import (MARGIN_REL, ScaledSurface, TuckTriangles, distinct_pairs, outside_half_spaces,
                          sector_half_spaces, tuck_half_spaces)
from .tuck_fallbacks import (Umbrella, boundary_choices, fin_choices, fins_of, restarted, turned_fins,
                             with_neighbours)
from .tuck_proxy import mean_edge_length

POLISH_TOL, POLISH_ITER = 1e-10, 100  # then every group is polished to this, in at most so many steps
OUTSIDE_ROUNDS = 6  # rounds of holding points that reach through a closed solid behind its faces
CROSSING_ROUNDS = 4  # rounds of holding the points of tuck faces that cross a face near them behind it
SMALL_MARGINS = (3e-4, 1e-4, 3e-5, 1e-5, 3e-6)  # tried for a tuck that fails with MARGIN_REL (it lies closer to the surface)
NEAR_REL = 1e-6  # sides shorter than this times the pattern size are closed at first (_short_sides_closed)
SHARP_DEFECT = 2.0  # radians of angle defect (115 degrees): a boundary tuck failing there is sharp (_sharp_angle_sum)
LOOKAHEAD = 8  # groups started ahead of the one fold_exact is at, per thread (the threads keep busy
# while fold_exact runs a group's fallbacks: the bunny's waits for results 4.8 -> 3.4 s, none made again)


def _snap_surface(cp: CreasePattern, mesh: PolyMesh, X: np.ndarray, fixed: np.ndarray) -> None:
    """Put every surface corner exactly on s * its (nearest) mesh vertex."""
    from scipy.spatial import cKDTree

    target = mesh.vertices * float(cp.mesh_scale)
    size = float(np.ptp(target, axis=0).max()) or 1.0
    dist, idx = cKDTree(target).query(X[fixed])
    near = dist <= 1e-6 * size
    rows = np.flatnonzero(fixed)[near]
    X[rows] = target[idx[near]]


def _tuck_face(cp: CreasePattern, cls: np.ndarray, part: np.ndarray) -> int:
    """A face of the molecule that a group of classes belongs to (a vertex tuck if any)."""
    mine = np.zeros(len(cls), dtype=bool)
    mine[part] = True
    faces = [f for f, face in enumerate(cp.faces) if cp.face_kind[f] != "surface" and mine[cls[face]].any()]
    return next((f for f in faces if cp.face_kind[f] == "vertex-tuck"), faces[0] if faces else 0)


def _short_sides_closed(cp: CreasePattern, fine: np.ndarray, on_mesh: np.ndarray, pairs: np.ndarray,
                        d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The classes with the tuck points that a side shorter than NEAR_REL of the pattern joins
    merged, and every pair's length on the sheet with those sides closed (each end moved onto the
    smallest vertex its short sides reach). Such a side is the valley between the two Voronoi
    vertices of nearly cocircular corners (voronoi.EXACT_REL): stiff (its relative residual
    weighs 1e5 times the others'), it stalls the solver, so fold_exact first solves the pattern
    with it closed (what crease used to snap), then sets its ends apart (_set_apart)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    short = (d < NEAR_REL * float(np.ptp(cp.vertices, axis=0).max())) & ~on_mesh[fine[pairs]].any(axis=1)
    if not short.any():
        return fine, d
    n = len(fine)
    a, b = pairs[short, 0], pairs[short, 1]
    _, at = connected_components(sp.csr_matrix((np.ones(len(a)), (a, b)), shape=(n, n)), directed=False)
    first = np.full(n, n)
    np.minimum.at(first, at, np.arange(n))
    V = cp.vertices[first[at]]
    closed = np.linalg.norm(V[pairs[:, 0]] - V[pairs[:, 1]], axis=1)
    _, label = connected_components(sp.csr_matrix((np.ones(len(a)), (fine[a], fine[b])), shape=(n, n)),
                                    directed=False)
    root = np.full(n, n)
    np.minimum.at(root, label[fine], fine)
    return root[label[fine]], closed


def _equations(classes: np.ndarray, on_mesh: np.ndarray, pairs: np.ndarray, d: np.ndarray) -> Equations:
    """One equation per pair of classes (not both on the mesh, not one class) and its target
    length: where crease snapped a point (by < 1e-6 of the sheet) two mirror faces differ
    slightly, and the target is the mean of their lengths."""
    ends = np.sort(classes[pairs], axis=1)
    keep = ~(on_mesh[ends[:, 0]] & on_mesh[ends[:, 1]]) & (ends[:, 0] != ends[:, 1])
    uniq, inverse = distinct_pairs(ends[keep])
    return Equations.of(uniq, np.bincount(inverse, weights=d[keep]) / np.bincount(inverse))


@dataclass(frozen=True)
class _Rescue:
    """What fold_exact's first two fallbacks made of a group whose first attempts fail (the
    umbrella start, then smaller margins; they read the group's own inputs only): made with its
    first attempts, side by side with the other groups', not while fold_exact waits. (Not the
    random restarts: mostly Python, they would hold up fold_exact's own work, and where the fold
    stops at an earlier group, a refused design, they are made for nothing.)"""

    positions: np.ndarray | None  # the group's positions from the first of them that folds, or None
    margin: float  # the margin it folds with (MARGIN_REL unless one of SMALL_MARGINS)


def _sharp_angle_sum(mesh: PolyMesh, vertex: int) -> float | None:
    """The sum, in degrees, of the face angles at an interior mesh vertex whose angle defect is at
    least SHARP_DEFECT; None at any other vertex (and for vertex -1). Where a vertex tuck on the
    disk's boundary fails at such a vertex, the refusal says so: another cut or root face is
    rarely a way out there, since the automatic cut runs through the sharpest vertices
    (mesh.cut), and where the tuck there failed, it failed in every layout tried (the
    twenty-sixth session's census of 13 random convex hulls of 20 to 50 points: 11 refused, 10
    of them at a vertex with a defect of 129 to 200 degrees, in up to 12 layouts each; one of
    them also from 9 root faces and with its faces split 2 x 2, and 40 cut files of two edges
    that leave its sharpest vertex off the cut give it no layout at all). Splitting the faces
    sometimes helps (the twenty-seventh's: a wedge, refused at its vertices of 225 degrees, folds
    split 2 x 2 but not 4 x 4, a square pyramid 3 x 3 and 4 x 4, a tetrahedron 4 x 4 only, a
    random hull of 30 points 4 x 4 only; the 16-sided cone and three other hulls neither 2 x 2
    nor 4 x 4), so the refusal mentions it."""
    from ..mesh.cut import angle_defects
    from ..mesh.topology import Topology

    if vertex < 0:
        return None
    topo = Topology(mesh)
    defect = float(angle_defects(topo)[vertex])
    if defect < SHARP_DEFECT or topo.boundary_vertex_mask[vertex]:
        return None
    return math.degrees(2 * math.pi - defect)


def _set_apart(Y: np.ndarray, coarse: np.ndarray, fine: np.ndarray, fixed_cls: np.ndarray,
               eqs: Equations, behind: HalfSpaces, saddle: np.ndarray,
               point_margin: np.ndarray, surface: ScaledSurface, tol: float, max_iter: int, cp: CreasePattern,
               ) -> tuple[np.ndarray, list[np.ndarray], HalfSpaces, np.ndarray, np.ndarray]:
    """The folded form with the short sides that _short_sides_closed closed open again: every
    class merged there starts where its merged class is, the half-spaces and saddle rows of a
    merged class hold each of its classes, and the groups holding them are solved again with
    the pattern's own lengths (the refined genus-2 slab: its 9 such groups fold from there; from
    crease's form its vertex 0 stalls stretched 10x). Returns (positions, groups, half-spaces,
    saddle rows, margins) on the fine classes (`eqs`: theirs); a DesignError names a group that
    does not fold."""
    apart = np.flatnonzero((fine == np.arange(len(fine))) & (coarse != np.arange(len(fine))))  # merged roots
    into = coarse[apart]
    Y, point_margin = Y.copy(), point_margin.copy()
    Y[apart], point_margin[apart] = Y[into], point_margin[into]
    members: dict[int, list[int]] = {}
    for a, b in zip(into.tolist(), apart.tolist()):
        members.setdefault(a, []).append(b)

    def spread(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, merged class) for every merged class of each row's point."""
        found = np.array([(k, q) for k, p in enumerate(points.tolist()) for q in members.get(p, [])],
                         dtype=np.int64).reshape(-1, 2)
        return found[:, 0], found[:, 1]

    rows, points = spread(behind.point)
    behind = behind.extended(HalfSpaces(points, behind.normal[rows], behind.offset[rows], behind.scale))
    if len(saddle):
        rows, points = spread(saddle[:, 0])
        saddle = np.vstack([saddle, np.stack([points, saddle[rows, 1]], axis=1)])
    fixed = fixed_cls.copy()
    fixed[apart] = False
    free = np.flatnonzero((np.bincount(fine, minlength=len(fine)) > 0) & ~fixed)
    parts = components(free, eqs.pairs, fixed)
    touched = np.zeros(len(fine), dtype=bool)
    touched[apart] = touched[into] = True
    for part in parts:
        if not touched[part].any():
            continue
        margin = float(point_margin[part].min())
        Y2, worst, front = solve_part(Y, part, eqs, behind, saddle, surface, tol, max_iter, margin)
        if not folds_exactly(worst, front, margin):
            f = _tuck_face(cp, fine, part)
            raise DesignError(f"no exact folded form: the {molecule_name(cp, f)} does not fold with its Voronoi "
                              f"vertices that nearly coincide set apart (largest relative length error {worst:.2g}); "
                              "try another cut or root face")
        Y = Y2
    return Y, parts, behind, saddle, point_margin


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


@dataclass(frozen=True)
class _Failure:
    """A group that no attempt folds: its largest relative length error and how far its point
    nearest the surface is in front of its plane (in the attempt with the fins around it free to
    turn), and whether it is on the disk's boundary."""

    part: np.ndarray
    worst: float
    front: float
    on_boundary: bool


@dataclass(frozen=True)
class _Groups:
    """fold_exact's problem, set up once from the pattern and the mesh (_Groups.of): the classes and
    their start, the held fins, the distance equations, the half-spaces and the groups of free
    classes (`parts`, one per vertex tuck), with the attempts and fallbacks that solve one group.
    `stopped` is set once the fold has stopped: the solves still running stop at their next step."""

    cp: CreasePattern
    mesh: PolyMesh
    tol: float
    max_iter: int
    corners: FaceCorners
    fine: np.ndarray  # each vertex's class (mirror_corners.flat_classes)
    cls: np.ndarray  # ... with the short sides closed (_short_sides_closed), solved first, then set apart
    on_mesh: np.ndarray  # classes on a mesh vertex: never move
    fixed_cls: np.ndarray  # ... and those of the held fins
    pairs: np.ndarray  # every face's pairs of corners (sides and diagonals) ...
    d: np.ndarray  # ... and their lengths on the sheet
    start: np.ndarray  # a point per class: crease's form, the held fins in their planes
    fins: Fins
    fin_key: dict[int, tuple[int, int]]  # class of a held fin -> its key
    boundary_fin: dict[int, tuple[int, int]]  # ... of those on the disk's boundary
    eqs: Equations
    behind: HalfSpaces
    saddle: np.ndarray
    cone: HalfSpaces  # the saddles' cones
    ends: HalfSpaces  # the fins' ends behind the faces around their vertices
    levels: list[HalfSpaces]  # held_levels(behind, cone, ends)
    in_cone: np.ndarray  # classes the cones hold
    in_ends: np.ndarray  # classes the fins' ends' half-spaces hold
    surface: ScaledSurface
    parts: list[np.ndarray]
    umbrellas: Umbrella
    stopped: np.ndarray

    @staticmethod
    def of(cp: CreasePattern, mesh: PolyMesh, tol: float, max_iter: int, hold_fins: bool) -> "_Groups":
        """Set up from crease's approximate folded form (a DesignError where there is none, or where
        a flat fold makes two corners of one face one point)."""
        if cp.folded is None or cp.mesh_scale is None or cp.face_kind is None:
            raise DesignError("the crease pattern has no approximate folded form to start from; run crease first")
        fixed = surface_corners(cp)
        X = np.array(cp.folded, dtype=np.float64)
        _snap_surface(cp, mesh, X, fixed)
        fc = face_corners(cp.faces)  # for each of the steps below
        fine = flat_classes(cp, fixed, fc)
        pairs, owner = face_pairs(cp.faces, fc)
        if (fine[pairs[:, 0]] == fine[pairs[:, 1]]).any():
            f = int(owner[np.flatnonzero(fine[pairs[:, 0]] == fine[pairs[:, 1]])[0]])
            raise DesignError(f"two corners of one face must coincide when the valleys fold flat, in the "
                              f"{molecule_name(cp, f)}; the molecule is degenerate")
        d = np.linalg.norm(cp.vertices[pairs[:, 0]] - cp.vertices[pairs[:, 1]], axis=1)
        on_mesh = np.zeros(len(X), dtype=bool)
        on_mesh[fine[fixed]] = True
        cls, closed = _short_sides_closed(cp, fine, on_mesh, pairs, d)
        # start: each class at the mean of its members' approximate positions (fixed: the fixed one)
        sums = np.zeros_like(X)
        np.add.at(sums, cls, X)
        counts = np.bincount(cls, minlength=len(X)).astype(float)
        Xc = np.where(counts[:, None] > 0, sums / np.maximum(counts, 1)[:, None], X)
        fixed_cls = on_mesh.copy()
        Xc[cls[fixed]] = X[fixed]
        scale = float(cp.mesh_scale)
        fin_surface = ScaledSurface.of(mesh, scale, mean_edge_length(mesh) * scale, mesh_tuck_proxy(mesh).axis)
        fins = Fins(cp, mesh, cls, on_mesh, Xc, fin_surface, fc)
        fin_key = fins.edge_of if hold_fins else {}
        if hold_fins:
            for c, pos in fins.positions().items():
                if not fixed_cls[c]:
                    Xc[c] = pos
                    fixed_cls[c] = True
        boundary_fin = {c: key for c, key in fin_key.items() if key in fins.boundary}

        eqs = _equations(cls, on_mesh, pairs, closed)
        free = np.flatnonzero((counts > 0) & ~fixed_cls)
        behind, saddle, cone, ends = tuck_half_spaces(cp, mesh, cls, held=fixed_cls, start=Xc, surface=fin_surface,
                                                      corners=fc)
        in_cone, in_ends = np.zeros(len(Xc), dtype=bool), np.zeros(len(Xc), dtype=bool)
        in_cone[cone.point] = True
        in_ends[ends.point] = True
        surface = replace(fin_surface, edge=behind.scale)  # the half-spaces' mean edge
        return _Groups(cp, mesh, tol, max_iter, fc, fine, cls, on_mesh, fixed_cls, pairs, d, Xc, fins, fin_key,
                       boundary_fin, eqs, behind, saddle, cone, ends, held_levels(behind, cone, ends), in_cone, in_ends,
                       surface, components(free, eqs.pairs, fixed_cls),
                       Umbrella.of(cp, cls, on_mesh, mesh, surface.axis, fc), np.zeros(1, dtype=np.bool_))

    def first_attempts(self, Y: np.ndarray, part: np.ndarray) -> tuple[First, _Rescue | None]:
        """A group's first attempts, and where they fail, own_fallbacks (None where they fold)."""
        # first with the fins' ends behind the faces around their vertices, and a saddle's tuck
        # within its cone, behind every face around it (else it can cross a face of its own fan
        # between two points each behind the face over it); then with the cone alone
        extra = [(2, self.levels[2])] if self.in_ends[part].any() else []
        extra += [(1, self.levels[1])] if self.in_cone[part].any() else []
        first = first_attempts(Y, part, self.eqs, extra + [(0, self.behind)], self.saddle, self.surface, self.tol,
                               self.max_iter, self.stopped)
        return first, None if folds_exactly(first.worst, first.front) else self.own_fallbacks(Y, part, first)

    def solve(self, Y: np.ndarray, part: np.ndarray, margin: float = MARGIN_REL,
              cancel: np.ndarray | None = None) -> tuple[np.ndarray, float, float]:
        """solve_part with this fold's equations, half-spaces and settings."""
        return solve_part(Y, part, self.eqs, self.behind, self.saddle, self.surface, self.tol, self.max_iter, margin,
                          cancel)

    def own_fallbacks(self, Y: np.ndarray, part: np.ndarray, first: First) -> _Rescue:
        """The fallbacks that read the group's own inputs only, in order (given up once the fold
        has stopped: a refusal does not wait for the groups ahead of the one that failed)."""
        Y = Y.copy()
        Y[part] = first.positions
        # start again from an umbrella around the joint axis
        Y2, worst, front = self.solve(self.umbrellas.start(Y, part), part, cancel=self.stopped)
        if folds_exactly(worst, front):
            return _Rescue(Y2[part], MARGIN_REL)
        if not first.stalled:
            # a tuck that must lie closer to the surface than the margin: smaller margins
            for margin in SMALL_MARGINS:
                if self.stopped[0]:
                    return _Rescue(None, MARGIN_REL)
                Y2, worst2, front2 = self.solve(Y, part, margin, self.stopped)
                if folds_exactly(worst2, front2, margin):
                    return _Rescue(Y2[part], margin)
        return _Rescue(None, MARGIN_REL)

    def later_fallbacks(self, Y: np.ndarray, part: np.ndarray, first: First) -> tuple[np.ndarray, int | None] | _Failure:
        """The fallbacks of a group whose first attempts and own fallbacks fail, in order: random
        restarts, the boundary fins turned, the fins around it free, one or two fins next to it
        turned. (positions, the level it folds at where that changed) from the first that folds,
        or the _Failure."""
        eqs, behind, saddle, surface = self.eqs, self.behind, self.saddle, self.surface
        tol, max_iter = self.tol, self.max_iter
        # start again from random perturbations (the failure is often a flat-folded trap)
        Y2 = restarted(Y, part, eqs, behind, saddle, surface, tol, max_iter, seed=int(part[0]))
        if Y2 is not None:
            return Y2, None
        # the fin turns start the tuck from its failed form (only the turned fins' neighbours
        # move much: the bunny's fold 51k -> 46k steps, hull20's refusal 198k -> 122k), or
        # where its lengths alone stalled, from crease's form again (from a stalled form
        # they stall again, and for longer)
        turn_from = self.start if first.stalled else Y
        edges = fins_of(part, eqs, self.boundary_fin)
        if edges:
            # on the disk's boundary: turn the fins on the boundary edges and cut edges around it
            Y2 = turned_fins(Y, part, self.parts, eqs, behind, saddle, surface, tol, max_iter, self.umbrellas,
                             turn_from, self.fins, boundary_choices(edges))
            if Y2 is not None:
                return Y2, None
        # let the fins around this vertex tuck turn about their edges too, with the vertex tucks
        # at their other ends
        wider = with_neighbours(part, self.parts, eqs, self.fixed_cls & ~self.on_mesh)
        Y2, worst, front = self.solve(Y, wider)
        if folds_exactly(worst, front):
            return Y2, None
        # turn one or two of the fins next to it (held in its edge's bisecting plane, a fin can
        # hold a point of the tuck in front of a face: the bunny's vertex 29), first with the
        # ends and cones held as in the first attempt
        for level, held in [(2, self.levels[2]), (0, behind)]:
            Y2 = turned_fins(Y, part, self.parts, eqs, held, saddle, surface, tol, max_iter, self.umbrellas,
                             turn_from, self.fins, fin_choices(fins_of(part, eqs, self.fin_key), len(part)))
            if Y2 is not None:
                return Y2, level
        return _Failure(part, worst, front, bool(edges))


def _fold_groups(groups: _Groups, keep_going: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every group solved in turn, its first attempts WORKERS at a time a few groups ahead
    (LOOKAHEAD), its fallbacks where they fail. Returns (positions, each class's level, each
    class's margin), or raises the refusal (_refusal) at the first group that fails (keep_going:
    after trying them all)."""
    parts = groups.parts
    Y = groups.start.copy()
    point_margin = np.full(len(Y), MARGIN_REL)  # how far behind the surface each class is held
    kept = np.zeros(len(Y), dtype=int)  # classes of the groups folded with the ends (2) or the cones (1)
    failures: list[_Failure] = []
    workers = group_solve.WORKERS  # (one setting, group_solve's, for every pool of the fold)
    pool = ThreadPoolExecutor(workers)  # the groups are independent: their first attempts run side by side
    try:
        # group -> (the positions it started from, its attempts); Y is never written in place (a
        # group's result goes into a copy), so the array a task was given stays as it was
        ahead: dict[int, tuple[np.ndarray, Future]] = {}
        for k, part in enumerate(parts):
            for j in range(k, min(k + LOOKAHEAD * workers, len(parts))):
                if j not in ahead:
                    ahead[j] = Y, pool.submit(groups.first_attempts, Y, parts[j])
            started, future = ahead.pop(k)
            first, rescue = future.result()
            if not np.array_equal(Y[first.inputs], started[first.inputs]):
                first, rescue = groups.first_attempts(Y, part)  # an earlier group's fallbacks moved its inputs
            Y = Y.copy()
            Y[part] = first.positions
            if rescue is None:  # it folds
                kept[part] = first.level
                continue
            if rescue.positions is not None:
                Y[part], point_margin[part] = rescue.positions, rescue.margin
                continue
            found = groups.later_fallbacks(Y, part, first)
            if isinstance(found, _Failure):
                failures.append(found)
                if not keep_going:
                    break
                continue
            Y, level = found
            if level is not None:
                kept[part] = level
    finally:
        groups.stopped[0] = True  # after a failure: those started ahead stop at their next step, the others do not start
        pool.shutdown(cancel_futures=True)
    if failures:
        raise _refusal(groups, failures)
    return Y, kept, point_margin


def _refusal(groups: _Groups, failures: list[_Failure]) -> DesignError:
    """The DesignError naming the first vertex tuck that failed (and how many others did): on the
    disk's boundary, whether its vertex is sharp (_sharp_angle_sum) and what to try then. Its
    mesh_vertex is that vertex (design stops trying layouts when it repeats), its `sharp` whether
    the hint is the sharp vertex's own (design then leaves out the coarse mesh's advice)."""
    cp, cls = groups.cp, groups.cls
    hint = "try another cut or root face, or --fold approximate"
    sharp = None  # the angle sum at the sharp mesh vertex whose boundary tuck failed first
    said, failed_at = [], []
    for failure in failures:
        f = _tuck_face(cp, cls, failure.part)
        what = (f"stays stretched (largest relative length error {failure.worst:.2g})" if failure.worst > ISOMETRY_TOL
                else f"cannot hide behind the surface (a point stays {failure.front:.2g} edge lengths in front of a face plane)")
        if not said and failure.on_boundary:
            what += " on the disk's boundary (the cut or the surface's edge), where a tuck has the least room"
            sharp = _sharp_angle_sum(groups.mesh, int(cp.face_element[f]) if cp.face_kind[f] == "vertex-tuck" else -1)
            hint = ("try a cut that avoids that vertex, another root face, or --fold approximate" if sharp is None
                    else f"mesh vertex {cp.face_element[f]} is sharp (its faces' angles sum to {sharp:.0f} "
                    "degrees), so the cut runs through it and its tuck must fit the narrow solid behind it, "
                    "which the exact folded form does not manage at every sharp vertex yet (another cut "
                    "or root face rarely helps there; its faces split, --subdivide auto tries 2 to 6, sometimes do); "
                    "--fold approximate designs it with its tucks folded approximately")
        said.append(f"the {molecule_name(cp, f)} {what}")
        failed_at.append(str(cp.face_element[f]))
    more = (f" (and {len(said) - 1} other vertex tucks of {len(groups.parts)}, at mesh vertices "
            f"{', '.join(failed_at[1:])})" if len(said) > 1 else "")
    error = DesignError(f"no exact folded form: {said[0]}{more}; {hint}")
    error.mesh_vertex = int(failed_at[0])
    error.sharp = sharp is not None
    return error


def _fold_exact(cp: CreasePattern, mesh: PolyMesh, tol: float, max_iter: int, hold_fins: bool,
                keep_going: bool, hidden: bool) -> CreasePattern:
    groups = _Groups.of(cp, mesh, tol, max_iter, hold_fins)
    Y, kept, point_margin = _fold_groups(groups, keep_going)
    cls, fixed_cls, surface, parts, eqs = groups.cls, groups.fixed_cls, groups.surface, groups.parts, groups.eqs
    behind, saddle, cone, ends = groups.behind, groups.saddle, groups.cone, groups.ends
    # tuck points that reach through a closed solid elsewhere, then tuck faces that cross a mesh
    # face near their molecule: held behind that face too, kept where the part still folds
    crossing = TuckTriangles.of(cp, cls, mesh, surface, groups.corners)
    windings = KnownWindings(surface.vertices[surface.tris])  # a round moves a few groups' points only
    rounds = ([(OUTSIDE_ROUNDS, lambda Y: outside_half_spaces(Y, cls, fixed_cls, surface, windings))]
              if is_closed(mesh) else [])
    rounds.append((CROSSING_ROUNDS, lambda Y: crossing.half_spaces(Y, fixed_cls, surface)))
    for count, more_of in rounds:
        Y, behind = held_rounds(Y, parts, eqs, behind, cone, ends, kept, point_margin, saddle, surface,
                                tol, max_iter, more_of, count)
    if cls is not groups.fine:  # the short sides closed so far: set their ends apart
        eqs = _equations(groups.fine, groups.on_mesh, groups.pairs, groups.d)
        Y, parts, behind, saddle, point_margin = _set_apart(
            Y, cls, groups.fine, fixed_cls, eqs, behind, saddle, point_margin, surface,
            tol, max_iter, cp)
        cls = groups.fine
    start = Y

    def polished(part: np.ndarray) -> np.ndarray:  # the sinks' cuts make thin faces, whose diagonals magnify errors
        rows = eqs.touching(part)
        return levenberg_marquardt(start, part, eqs.pairs[rows], eqs.target[rows], POLISH_TOL, POLISH_ITER)[0][part]

    Y = start.copy()
    for part, rows in zip(parts, side_by_side(polished, parts)):
        Y[part] = rows
    behind = behind.extended(sector_half_spaces(Y, saddle, surface))
    out = Y[cls]
    if len(behind.point):
        over = (np.einsum("ij,ij->i", behind.normal, Y[behind.point]) - behind.offset) / behind.scale
        over += 0.5 * point_margin[behind.point] - MARGIN_REL  # > 0: not even half its margin behind the plane
        k = int(np.argmax(over))
        if over[k] > 0:
            f = next(f for f, face in enumerate(cp.faces) if any(cls[v] == behind.point[k] for v in face)
                     and cp.face_kind[f] != "surface")
            raise DesignError(f"no exact folded form hides every tuck: the {molecule_name(cp, f)} stays in front of "
                              f"the surface, or on it (by {over[k] - 0.5 * point_margin[behind.point[k]]:.2g} edge lengths); try another cut or root face")

    check = check_isometry(cp, out, rel_tol=ISOMETRY_TOL)
    if not check.ok:
        f = check.face if check.face is not None else 0
        raise DesignError(f"no exact folded form: faces stay stretched (largest relative length error "
                          f"{check.worst:.2g}, {check.violations} faces) around the {molecule_name(cp, f)}; "
                          "try another cut or root face")
    return with_fold_angles(cp, out, mesh, hidden, groups.corners)

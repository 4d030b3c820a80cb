"""Choosing among cuts by what the solver makes of them (the cut stage's automatic refinement).

Place in the pipeline: between `cut` and `solve`, for a caller (the `design` command) that wants
the most efficient pattern rather than the first cut's. The paper's designer moved cuts by hand
until the bunny's efficiency rose from 0.007 to 0.172 (Figure 24); this does the same by trial:
it scores the cuts of several settings (cut.CANDIDATE_SETTINGS), other root faces, the cut also
through the vertices the solver names when it fails ("add a cut through vertex N"), where all of
those fail the cuts one edge swap away from theirs, small changes to the best cut so far
(its swaps among them), and then the plain cut with one more path through a vertex spread over
the mesh.

Scoring a cut (a full solve) is the expensive part, so the search is a fixed number of trials
(no wall-clock budget: the same mesh gives the same result on a loaded machine) and the cut
settings are tried best-predicted first: a cheap `rank` (for the design command, the margin
that the even spread of the rotation step leaves, solve.rotation_margin) orders them, ties
keeping the order of cut.CANDIDATE_SETTINGS.

The scoring and ranking functions are passed in (score solves the disk, returning the
efficiency and raising DesignError when there is no valid pattern), so this module does not
depend on the solver.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import DesignError
from .cut import CANDIDATE_SETTINGS, _UnionFind, angle_defects, cut
from .disk import Disk
from .polymesh import PolyMesh
from .ties import TIE, rounded
from .topology import Topology

MAX_SWAPS = 48  # cuts one edge swap away from a cut (the best, or the failed ones where none laid out) made at most

_HINT = re.compile(r"cut through (?:mesh )?vertex (\d+)")
_WHERE = re.compile(r"at (?:edge (\d+)-(\d+)|vertex (\d+))")


@dataclass(frozen=True)
class Trial:
    """One cut that was tried: its settings, and the efficiency or why it failed."""

    settings: dict
    n_cut_edges: int
    efficiency: float | None
    error: str | None
    seconds: float


@dataclass
class SearchResult:
    """The best disk found (None if every trial failed), its score, and every trial."""

    best: Disk | None
    efficiency: float | None
    trials: list[Trial] = field(default_factory=list)


def hint_vertices(error: Exception) -> list[int]:
    """Vertices a DesignError asks to cut through (its `vertices` attribute, else the ones its
    message names: "cut through vertex N" first, then where conditions fail, "at edge A-B" or
    "at vertex N"), without repeats."""
    given = getattr(error, "vertices", None)
    if given:
        return list(dict.fromkeys(int(v) for v in given))
    text = str(error)
    found = [int(m) for m in _HINT.findall(text)]
    for a, b, v in _WHERE.findall(text):
        found += [int(x) for x in (a, b, v) if x]
    return list(dict.fromkeys(found))


def _neighbours(disk: Disk, settings: dict, defect, count: int = 3) -> list[dict]:
    """Settings near `settings`: the cut also through one of the `count` most curved interior
    vertices (largest |angle defect|) not on it yet, or without one of its `through` vertices."""
    through = tuple(settings["through"])
    on_cut = {int(disk.vertex_origin[v]) for v in disk.boundary}
    order = [int(v) for v in np.argsort(-np.abs(defect), kind="stable") if int(v) not in on_cut and np.isfinite(defect[v])]
    more = [{**settings, "through": through + (v,)} for v in order[:count]]
    fewer = [{**settings, "through": through[:k] + through[k + 1 :]} for k in range(len(through))]
    return more + fewer


def diverse_roots(mesh: PolyMesh, count: int) -> list[int]:
    """`count` faces spread over the mesh (farthest-point sampling of face centroids, starting
    from the face farthest from the centroid of all), as file face numbers."""
    centres = np.array([mesh.vertices[list(f)].mean(axis=0) for f in mesh.faces])
    spread = centres - centres.mean(axis=0)
    unit = TIE * max(float(np.abs(spread).max()), 1e-300)  # ties as in cut: the same faces on every CPU

    def distances(to: np.ndarray) -> np.ndarray:
        return rounded(np.linalg.norm(centres - to, axis=1), unit)

    chosen = [int(np.argmax(distances(centres.mean(axis=0))))]
    dist = distances(centres[chosen[0]])
    while len(chosen) < min(count, mesh.n_faces):
        chosen.append(int(np.argmax(dist)))
        dist = np.minimum(dist, distances(centres[chosen[-1]]))
    return list(dict.fromkeys(mesh.file_face(f) for f in chosen))


def search_cuts(
    mesh: PolyMesh,
    score: Callable[[Disk], float],
    max_trials: int = 8,
    time_budget: float | None = None,
    root: int | None = None,
    follow_hints: int = 2,
    roots: int = 12,
    rank: Callable[[Disk], float] | None = None,
) -> SearchResult:
    """Try up to `max_trials` cuts (within `time_budget` seconds if given: that makes the result
    depend on the machine's speed, so the design command gives none) and return the one with
    the highest score. In order: the settings of cut.CANDIDATE_SETTINGS (highest `rank` of their
    disks first, when given); if none succeeded, the
    first two of them with each of `roots` root faces spread over the mesh; the same settings
    with the cut also through a vertex that a failure named (up to `follow_hints` vertices added
    per starting setting); if still none succeeded, the cuts one edge swap away from those that
    failed (_swaps, at most MAX_SWAPS, highest `rank` first); then, while trials remain, cuts
    near the best so far: through one more strongly curved vertex, or one fewer, or with
    another of the spread roots, each followed by one of the best cut's swaps (highest `rank`
    first; on small meshes, whose default search has the trials for them, they raise the sheet's
    efficiency: a box of 12 triangles in 8 vertex orders from 0.122 to 0.142 on average with 36
    trials, an 8-sided cone 0.263 -> 0.268, a flat hexagonal prism 0.131 -> 0.136); once there
    are as many swaps tried as neighbours, the swaps left in turn with the plain cut through one
    more vertex (_one_paths; with 100 trials the bunny's efficiency 0.157 -> 0.175, the double
    torus's with 60 0.095 -> 0.103). A root given
    by the caller is kept throughout. (On the bunny the solver is very sensitive to the root:
    3 roots in 94 gave valid patterns, efficiency 0.12 to 0.14.)"""
    search = _CutSearch(mesh, score, rank, root, follow_hints, roots)
    start = time.perf_counter()
    result = search.result
    while len(result.trials) < max_trials:
        if time_budget is not None and result.trials and time.perf_counter() - start > time_budget:
            break
        if not search.queue:
            if not search.refill():
                break
            continue
        search.trial(search.queue.pop(0))
    return result


class _CutSearch:
    """search_cuts' state: the settings still to try (`queue`), the disks made, the phases
    explored, the failures (and the retries their hints ask for) and the result so far."""

    def __init__(self, mesh: PolyMesh, score: Callable[[Disk], float], rank: Callable[[Disk], float] | None,
                 root: int | None, follow_hints: int, roots: int) -> None:
        self.mesh, self.score, self.rank, self.follow_hints = mesh, score, rank, follow_hints
        self.made: dict[str, Disk] = {}
        self.queue = self.ranked([{**settings, "through": (), "root": root} for settings in CANDIDATE_SETTINGS])
        self.seen: set[tuple] = set()
        self.result = SearchResult(best=None, efficiency=None)
        self.best_settings: dict | None = None
        self.explored: set[object] = set()
        self.hinted: list[dict] = []  # retries through the vertices failures named, tried after the roots
        self.failed: list[tuple[Disk, dict]] = []  # the cuts that failed and their settings, in the order tried
        self.topo = Topology(mesh)
        self.defect = _interior_defects(self.topo)
        self.spread = diverse_roots(mesh, roots) if root is None else []

    def make(self, settings: dict) -> Disk:
        key = repr(sorted(settings.items()))
        if key not in self.made:
            self.made[key] = cut(self.mesh, **settings)
        return self.made[key]

    def ranked(self, queue: list[dict]) -> list[dict]:
        return _ranked(queue, self.make, self.rank) if self.rank is not None else queue

    def refill(self) -> bool:
        """The next phase's settings into the queue (it may come out empty: then call again);
        False when the search has nothing left to try."""
        best = self.result.best
        if best is None and "roots" not in self.explored and self.spread:
            self.explored.add("roots")
            self.queue = [{**s, "through": (), "root": r} for r in self.spread for s in CANDIDATE_SETTINGS[1::-1]]
            return True
        if self.hinted:
            self.queue, self.hinted = self.hinted, []
            return True
        if best is None:
            if "swaps" in self.explored:
                return False
            self.explored.add("swaps")  # every setting failed: the cuts one edge swap away from theirs
            self.queue = self.ranked(_at_most(_swaps(self.topo, self.failed), MAX_SWAPS))
            return True
        settings = self.best_settings
        key = tuple(sorted((k, str(v)) for k, v in settings.items()))
        if key in self.explored:
            return False
        self.explored.add(key)
        near = _neighbours(best, settings, self.defect)
        near += [{**settings, "root": r} for r in self.spread if r != settings["root"]]
        swaps = self.ranked(_at_most(_swaps(self.topo, [(best, settings)]), MAX_SWAPS))
        plain = self.make({**CANDIDATE_SETTINGS[0], "through": (), "root": settings["root"]})
        paths = _one_paths(self.mesh, plain, self.defect, settings["root"], MAX_SWAPS)
        # the refinement around the best cut first, then the swaps left and the plain cut with
        # one more path in turn
        self.queue = _alternating(near, swaps[:len(near)]) + _alternating(swaps[len(near):], paths)
        return True

    def trial(self, settings: dict) -> None:
        """Score the disk of `settings` (unless that disk was tried already), noting the trial,
        and a failure's hint as a retry through the vertex it names."""
        disk = self.make(settings)
        if (disk.cut_edges, disk.root_face) in self.seen:
            return
        self.seen.add((disk.cut_edges, disk.root_face))
        result = self.result
        t0 = time.perf_counter()
        try:
            value = float(self.score(disk))
        except DesignError as exc:
            result.trials.append(Trial(settings, len(disk.cut_edges), None, str(exc), time.perf_counter() - t0))
            self.failed.append((disk, settings))
            through = tuple(settings["through"])
            on_cut = {int(disk.vertex_origin[v]) for v in disk.boundary}
            fresh = [v for v in hint_vertices(exc) if v not in on_cut and 0 <= v < self.mesh.n_vertices]
            if fresh and len(through) < self.follow_hints:
                self.hinted.append({**settings, "through": through + (fresh[0],)})
            return
        result.trials.append(Trial(settings, len(disk.cut_edges), value, None, time.perf_counter() - t0))
        if result.efficiency is None or value > result.efficiency:
            result.best, result.efficiency, self.best_settings = disk, value, settings


def _ranked(queue: list[dict], make: Callable[[dict], Disk], rank: Callable[[Disk], float]) -> list[dict]:
    """The settings whose disks are distinct, highest rank first (stable: ties keep their order;
    a disk whose rank cannot be computed goes last)."""
    seen: set[tuple] = set()
    scored = []
    for k, settings in enumerate(queue):
        disk = make(settings)
        key = (disk.cut_edges, disk.root_face)
        if key in seen:
            continue
        seen.add(key)
        try:
            value = float(rank(disk))
        except DesignError:
            value = -np.inf
        scored.append((-value if np.isfinite(value) else np.inf, k, settings))
    return [settings for _, _, settings in sorted(scored, key=lambda item: item[:2])]


def _at_most(items: list, count: int) -> list:
    """`count` of `items` spread evenly over them, in their order (all where there are no more):
    each swap is a cut and, to rank it, a molecule mesh, so a large mesh's hundreds are not all
    made."""
    if len(items) <= count:
        return items
    return [items[k * len(items) // count] for k in range(count)]


def _alternating(*lists: list) -> list:
    """Their first items in turn, then their second ones, ...: a[0], b[0], a[1], b[1], ..., and
    the rest of the longer ones so."""
    out = []
    for k in range(max(map(len, lists), default=0)):
        out += [items[k] for items in lists if k < len(items)]
    return out


def _one_paths(mesh: PolyMesh, plain: Disk, defect: np.ndarray, root: int | None, count: int) -> list[dict]:
    """Settings for the plain cut (CANDIDATE_SETTINGS[0], the disk `plain`) with one more path,
    through an interior vertex not on it, for `count` such vertices spread over the mesh: the
    one farthest from the plain cut first, then the one farthest from the cut and it, and so on
    (farthest-point order). Each such cut is a small change from the plain one, yet where the
    search's settings lay out poorly they often lay out better: the bunny's 121 distinct ones
    lay out in 93 cases, up to efficiency 0.177 (the default search's 0.124), and the double
    torus's best, 0.109, against its 0.071."""
    from scipy.spatial import cKDTree

    cut_at = {int(plain.vertex_origin[v]) for v in plain.boundary}
    on_cut = sorted(cut_at)
    free = np.array([v for v in range(mesh.n_vertices) if v not in cut_at and np.isfinite(defect[v])], dtype=np.int64)
    if not len(free) or not on_cut:
        return []
    P = mesh.vertices[free]
    unit = TIE * max(float(np.ptp(mesh.vertices, axis=0).max()), 1e-300)  # ties as in cut: the same order on every CPU
    far = rounded(cKDTree(mesh.vertices[on_cut]).query(P)[0], unit)
    order = []
    for _ in range(min(count, len(free))):
        k = int(np.argmax(far))
        order.append(int(free[k]))
        far = np.minimum(far, rounded(np.linalg.norm(P - P[k], axis=1), unit))
        far[k] = -1.0
    return [{**CANDIDATE_SETTINGS[0], "through": (v,), "root": root} for v in order]


def _swaps(topo: Topology, tried: list[tuple[Disk, dict]]) -> list[dict]:
    """Settings for the cuts one swap away from each tried disk's (in their order): one cut edge
    left out and another mesh edge put in that joins again the two pieces it leaves (a spanning
    tree's neighbours; the surface's own edges join the vertices on its boundary, and a cut edge
    on a cycle, round a handle, is kept), as given edges (cut's `given`), with the disk's root.
    Where no setting gives a valid layout, such a swap often does: the regular tetrahedron's
    six-edge paths lay out in one handedness and not in the other, whichever the root, and in
    one vertex order of its file in three every setting gave the wrong one."""
    edges = [tuple(e) for e in topo.edges.tolist()]
    on_boundary = [e for e, b in zip(edges, topo.boundary_edge_mask.tolist()) if b]
    found: list[dict] = []
    seen: set[tuple] = set()
    for disk, settings in tried:
        cut_edges = [tuple(e) for e in disk.cut_edges]
        for k, left_out in enumerate(cut_edges):
            rest = cut_edges[:k] + cut_edges[k + 1:]
            piece = _pieces(topo.n_vertices, rest + on_boundary)
            a, b = left_out
            if piece[a] == piece[b]:
                continue
            for e in edges:
                if e != left_out and {piece[e[0]], piece[e[1]]} == {piece[a], piece[b]}:
                    given = tuple(sorted(rest + [e]))
                    if (given, settings["root"]) not in seen:
                        seen.add((given, settings["root"]))
                        found.append({"given": given, "through": (), "root": settings["root"]})
    return found


def _pieces(n: int, edges: list[tuple[int, int]]) -> list[int]:
    """The connected piece of each of n vertices joined by `edges` (a vertex alone is its own)."""
    pieces = _UnionFind(n)
    for a, b in edges:
        pieces.union(a, b)
    return [pieces.find(v) for v in range(n)]


def _interior_defects(topo: Topology):
    """Angle defect of every interior vertex; NaN on the boundary and where no face is."""
    defect = angle_defects(topo)
    used = np.bincount(topo.he.he_from, minlength=topo.n_vertices) > 0
    return np.where(topo.boundary_vertex_mask | ~used, np.nan, defect)

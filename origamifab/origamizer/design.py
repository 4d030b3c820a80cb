"""The design pipeline: mesh (or mesh file) -> CreasePattern, chaining load -> cut -> solve -> crease.

Place in the pipeline: what `origamifab design` runs, and what a library user calls to go from a
mesh to a pattern in one step (each stage is also callable alone: load, cut, solve, crease).

When the user fixes neither cut edges nor a cut file, the automatic cut is chosen for
efficiency by trial (mesh.cut_search.search_cuts): the candidate cuts are ranked by the room
their even rotation spread leaves (solve.rotation_margin, no LP), solved in that order (one
pass, without holding tilted molecules), then the best valid ones are solved again holding
them (solve.SolveOptions.hold) while trials remain; the most efficient layout that creases
wins. A trial is one solve: the count is fixed (default_trials; wider_trials where the default
search gives no valid layout or only a poor one, WIDER_TRIALS and then wider_trials where with
the exact folded form none folds), never a wall-clock budget, so a mesh always gives the same
pattern on one machine. (On another CPU the last bits of the arithmetic can differ: the comparisons that choose the
cut and the layout are rounded so that those do not move (mesh.ties), but the folded form's
solves are floating point, and its points, rarely whether a hard mesh folds exactly, can
differ.) The report holds the figures the command prints (faces, molecules, sheet, efficiency,
per-step times) and every condition's slack.
"""

from __future__ import annotations

import functools
import gc
import os
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Iterable

from ..errors import DesignError, UserError
from ..mesh.polymesh import PolyMesh
from ..pattern.crease_pattern import FOLDED_KEY, SUBDIVIDE_KEY, TUCKS_KEY
from .crimp import FINE_FRACTIONS, FRACTIONS
from .layout import Layout


# the default search solves about this many faces in all (bunny, 374 faces: 2 trials; a 1000-face
# mesh: 1; small meshes: MAX_DEFAULT_TRIALS)
DEFAULT_TRIAL_FACES = 800
MAX_DEFAULT_TRIALS = 36
EXACT_LAYOUTS = 3  # design(fold="exact") folds at most this many layouts (a failing one costs seconds) ...
# ... and, where none of them folds (nor one tuck in a row), searches wider_trials(mesh) and
# folds at most wider_exact_layouts(mesh) in all: WIDER_EXACT_FACES // faces, at least
# MIN_WIDER_EXACT_LAYOUTS, at most MAX_WIDER_EXACT_LAYOUTS (a box of 12 triangles folds its 4th
# layout, a flattened one its 10th, an 8-sided cone its 7th, a flat 12-sided cylinder (48 faces)
# after more than 6; a 96-face torus's failing layouts take 20 s each)
WIDER_EXACT_FACES, MIN_WIDER_EXACT_LAYOUTS, MAX_WIDER_EXACT_LAYOUTS = 600, 6, 12
# ... and stops where the tuck at one mesh vertex failed in this many layouts in a row (at a sharp
# vertex it fails in every layout; with two, a flattened box and a flat 12-sided cylinder, whose
# nearly equal layouts fail at one vertex two by two, stopped short of the layout that folds)
SAME_TUCK_FAILURES = 3
WIDER_TRIALS = 12  # trials of the wider search, where the default one gives no layout (that folds)
# where it gives no valid layout at all, about this many faces are solved in all (at most
# MAX_WIDER_TRIALS trials): failing solves are quick, and a 128-face capsule's first valid
# layout was its 18th cut (before the cut's ties were rounded; now its 3-edge slit lays out at
# 1e-4, and its 6th cut at 0.058)
WIDER_TRIAL_FACES = 4000
MAX_WIDER_TRIALS = 36
# a valid layout that covers less of the sheet than this (a 10 cm model's surface on a 1 m square)
# sends the default search on to the wider one too (on one machine, before the cut's ties were
# rounded, a 128-face capsule's default search gave only its 3-edge slit, laid out at 5e-5; the
# wider search found 0.05)
POOR_EFFICIENCY = 0.01
COARSE_SLACK = 1.0  # (11) short by more than this many edge lengths: the refusal suggests a finer mesh
# a mesh of more faces than this gets a status line before its search (a 20k-face scan takes a
# minute, its faces about 1 mm on the sheet: `origamifab simplify` makes a coarser one), the face
# size told by TYPICAL_EFFICIENCY (the examples' layouts cover 0.13 to 0.2 of the sheet)
LARGE_FACES, TYPICAL_EFFICIENCY = 5000, 0.17
AUTO = "auto"  # subdivide=AUTO: the least split of AUTO_SPLITS that designs (folds, with fold="exact")
# ... tried while the split mesh has at most AUTO_MAX_FACES faces: the refused shapes that a split
# folds are small (a wedge and a flat hexagonal prism 2 x 2, a tetrahedron 3 x 3 or, in another
# vertex order, 4 x 4; a square of two triangles 3 x 3), and a bunny split 4 x 4 (6000 faces)
# takes minutes
AUTO_SPLITS, AUTO_MAX_FACES = (1, 2, 3, 4, 5, 6), 2000
CRIMP_TRIES = (FRACTIONS, FINE_FRACTIONS)  # the crimps a layout is folded with, in turn, until one folds


def default_trials(mesh: PolyMesh) -> int:
    """How many solves the automatic cut search makes when the caller does not say:
    DEFAULT_TRIAL_FACES // faces, at least 1, at most MAX_DEFAULT_TRIALS."""
    return max(1, min(MAX_DEFAULT_TRIALS, DEFAULT_TRIAL_FACES // max(mesh.n_faces, 1)))


def wider_exact_layouts(mesh: PolyMesh) -> int:
    """How many layouts design(fold="exact") folds at most once its search widens for one that
    folds (see EXACT_LAYOUTS)."""
    return max(MIN_WIDER_EXACT_LAYOUTS, min(MAX_WIDER_EXACT_LAYOUTS, WIDER_EXACT_FACES // max(mesh.n_faces, 1)))


def wider_trials(mesh: PolyMesh) -> int:
    """How many solves the wider search makes where the default one finds no valid layout:
    WIDER_TRIAL_FACES // faces, at least WIDER_TRIALS, at most MAX_WIDER_TRIALS."""
    return max(WIDER_TRIALS, min(MAX_WIDER_TRIALS, WIDER_TRIAL_FACES // max(mesh.n_faces, 1)))


def _best_efficiency(made: dict) -> float:
    """The highest efficiency of the layouts in `made` ({key: (disk, layout)}), 0 if none."""
    return max((layout.report["efficiency"] for _, layout in made.values()), default=0.0)


def _disk_key(disk) -> tuple:
    """What makes two cuts the same disk: the root face and the cut edges."""
    return int(disk.root_face), tuple(sorted(tuple(e) for e in disk.cut_edges))


def split_trials(trials: int) -> tuple[int, int]:
    """(screening solves, held re-solves) of a search of `trials` solves: a third of what is
    left after two screening solves is kept for solving the best cuts again holding tilted
    molecules (3 -> (3, 0), 8 -> (6, 2), 24 -> (17, 7))."""
    holds = max(0, (trials - 2) // 3)
    return trials - holds, holds


def flipped_tucks(mesh: PolyMesh) -> PolyMesh:
    """The mesh with every face's orientation reversed: its design puts the tucks on the other
    side of the surface. A closed mesh is a UserError (its tucks must go inside the solid)."""
    from ..mesh.topology import Topology

    if not Topology(mesh).boundary_edge_mask.any():
        raise UserError("flipped tucks need a surface with a boundary: a closed mesh folds its tucks "
                        "inside; leave out --flip-tucks")
    return mesh.reversed()


def _coarse_hint(layout: Layout | None, reached_out: bool = False) -> str:
    """Where the layout's edge tucks are far wider than the tuck proxy allows (condition (11) short
    by more than COARSE_SLACK mean edge lengths, as on an L of three plain cubes: 3.2), what to do
    about it: the tucks scale with the faces, the proxy with the solid's thickness. reached_out:
    the layout's tucks reached out of the solid (the inside check failed); then any shortfall of
    (11) is named (the tetrahedron's 0.94: it folds split 3 x 3; the cube folds with (11) short by
    0.25, so the plain hint asks for more)."""
    entry = layout.report["conditions"].get("11") if layout is not None else None
    if not entry or entry["min_slack"] is None or entry["min_slack"] >= (0.0 if reached_out else -COARSE_SLACK):
        return ""
    wider = (f"; its edge tucks are up to {-entry['min_slack']:.2g} edge lengths wider than the tuck proxy "
             f"allows (condition (11) fails at {entry['violations']} edges)")
    if reached_out:
        return (wider + ", so they reach out of the solid: the mesh is coarse for its thickness; split its faces "
                "(--subdivide auto tries 2 to 6: the finer, the narrower its tucks)")
    return wider + ": the mesh is coarse for its thickness, so split its faces (--subdivide 2, say) and try again"


def _fold_exactly(cp, mesh: PolyMesh, status: Callable[[str], None]):
    """The pattern with crimps, its exact folded form and sink folds, and the report's
    folded_form entry (with the fully flat vertices where Maekawa's theorem fails, which the
    signs of flat creases leave: pattern.verify_folded.check_maekawa); DesignError where it does
    not fold exactly. The crimps are those of CRIMP_TRIES in turn: crimp.FRACTIONS (two creases a
    flap), and where that does not fold, crimp.FINE_FRACTIONS (three: the flaps bend in more
    places, as the tucks at sharp cones' apexes need); where none folds, the first one's
    DesignError. status gets a line before each fold."""
    from ..pattern.verify_folded import check_maekawa

    first = None
    for k, fractions in enumerate(CRIMP_TRIES):
        status(f"folding with {len(fractions)} crimp creases a flap" if not k else
               f"it does not fold so ({_first_words(first)}); folding with {len(fractions)} crimp creases a flap")
        try:
            out, sink = _crimped_and_folded(cp, mesh, fractions)
            break
        except DesignError as exc:
            first = first or exc
    else:
        raise first
    out = replace(out, extra={**out.extra, FOLDED_KEY: "exact"})
    maekawa = check_maekawa(out)
    return out, {"form": "exact", "edges_added": len(out.edges) - len(cp.edges), "sunk": sink["sunk"],
                 "crimp_creases": len(fractions), "conditions": {"12": sink["12"]},
                 "maekawa": {"violations": maekawa.violations, "where": maekawa.where}}


def _first_words(error: Exception, count: int = 12) -> str:
    """The start of an error's message, for a status line."""
    words = str(error).split()
    return " ".join(words[:count]) + (" ..." if len(words) > count else "")


def _crimped_and_folded(cp, mesh: PolyMesh, fractions: tuple[float, ...]):
    """(the pattern with crimps at `fractions`, its exact folded form and sink folds, the sinks'
    report), its tucks hidden; DesignError where it does not fold so."""
    from .crimp import add_crimps
    from .fold_angles import check_hidden
    from .folded_form import fold_exact
    from .sink import sink_folds

    out, sink = sink_folds(fold_exact(add_crimps(cp, fractions), mesh, hidden=False), mesh)
    check_hidden(out, mesh)  # after the sinks, which hide tucks that reach through the surface
    return out, sink


def _subdivided(mesh: PolyMesh, n: int, cuts: Iterable[object], cut_file: str | None) -> tuple[PolyMesh, list]:
    """The mesh split n x n (mesh.subdivide), and the cut edges (those given and those of the cut
    file) that name the original mesh's vertices mapped onto it (a root face needs no mapping:
    it is a file face, and every piece keeps its file face)."""
    from ..mesh.cut import CutEdge, as_cut_edges, read_cut_file
    from ..mesh.subdivide import subdivided

    if n < 1:
        raise UserError(f"--subdivide {n}: give a whole number of at least 1 (2 splits each face 2 x 2)")
    try:
        sub = subdivided(mesh, n)
    except ValueError as exc:
        raise UserError(f"--subdivide {n}: {exc}") from None
    given = as_cut_edges(cuts) + (read_cut_file(cut_file) if cut_file is not None else [])
    mapped = [CutEdge(a, b, edge.source) for edge in given for a, b in sub.edge_pieces(edge.i, edge.j)]
    return sub.mesh, mapped


def _least_split(mesh: PolyMesh, fold: str, status: Callable[[str], None] | None,
                 attempt: Callable[[int], tuple]) -> tuple:
    """attempt(n) (a design with the faces split n x n) for the first n of AUTO_SPLITS that gives
    no DesignError, each while mesh split so has at most AUTO_MAX_FACES faces (n = 1 always);
    where none does, the first one's DesignError with what was tried. status gets a line before
    each split."""
    what = "fold exactly" if fold == "exact" else "lay out"
    first = last = None
    tried: list[int] = []
    for n in AUTO_SPLITS:
        if n > 1 and mesh.n_faces * n * n > AUTO_MAX_FACES:
            break
        if n > 1 and status is not None:
            was = "as it is" if tried[-1] == 1 else f"split {tried[-1]} x {tried[-1]}"
            status(f"it does not {what} {was} ({_first_words(last)}); splitting its faces {n} x {n}")
        tried.append(n)
        try:
            return attempt(n)
        except DesignError as exc:
            first, last = first or exc, exc
    splits = ", ".join(f"{n} x {n}" for n in tried[1:])
    raise DesignError(f"{first}" + (f"; split {splits} (--subdivide auto) it does not {what} either" if splits else
                                    f"; --subdivide auto splits a mesh only up to {AUTO_MAX_FACES} faces"))


def _collector_paused(run):
    """run with Python's cyclic garbage collector paused (and enabled again after, if it was):
    a design makes millions of small objects and few cycles, and the collector's full passes
    over everything the search keeps cost the bunny's exact design 0.6 s of its 11 s (its 11k
    cyclic objects, freed at the next collection after, take no memory to speak of)."""
    @functools.wraps(run)
    def paused(*args, **kwargs):
        was = gc.isenabled()
        gc.disable()
        try:
            return run(*args, **kwargs)
        finally:
            if was:
                gc.enable()
    return paused


@dataclass
class _Search:
    """The layouts of a design's cut search, with what they cost: every valid one in `made`
    ({_disk_key(disk): (disk, layout)}), each solve once per disk and hold (`solved`: a wider
    search repeats the first one's trials), the trials for the report (`tried`)."""

    mesh: PolyMesh
    method: str
    solve_options: dict
    root: int | None
    time_budget: float | None
    started: float  # perf_counter() when the search began (for time_budget)
    made: dict = field(default_factory=dict)
    solved: dict = field(default_factory=dict)  # (_disk_key(disk), hold) -> its layout or its DesignError
    molecules: dict = field(default_factory=dict)  # id(disk) -> its molecule mesh (built to rank it)
    tried: list = field(default_factory=list)
    solve_time: float = 0.0

    @property
    def two_step(self) -> bool:
        """Whether the search screens cuts in one pass and holds tilted molecules for the best ones after."""
        return self.method == "lp" and "hold" not in self.solve_options

    def run_solve(self, disk, **extra):
        """solve, once per disk and hold."""
        from .solve import solve

        key = (_disk_key(disk), extra.get("hold"))
        if key not in self.solved:
            ts = time.perf_counter()
            try:
                self.solved[key] = solve(disk, method=self.method, molecules=self.molecules.get(id(disk)),
                                         **self.solve_options, **extra)
            except DesignError as exc:
                self.solved[key] = exc
            finally:
                self.solve_time += time.perf_counter() - ts
        if isinstance(self.solved[key], DesignError):
            raise self.solved[key]
        return self.solved[key]

    def rank(self, disk) -> float:
        from .molecules import build_molecules
        from .solve import rotation_margin

        mm = build_molecules(disk)
        self.molecules[id(disk)] = mm
        return rotation_margin(disk, mm)

    def given(self, disk) -> None:
        """The layout of a cut the caller gave (raises DesignError when there is no valid pattern)."""
        self.made[_disk_key(disk)] = (disk, self.run_solve(disk))
        self.tried = [{"cut_edges": len(disk.cut_edges), "valid": True}]

    def search(self, trials: int) -> None:
        """Search `trials` solves (search_cuts, then holds); every valid layout goes to `made`, the
        trials to `tried` (a wider search replaces them)."""
        from ..mesh.cut_search import search_cuts

        failed: list = []  # disks that failed in the first pass where holding could change that
        made, two_step = self.made, self.two_step

        def score(disk) -> float:
            """Solve one disk; its efficiency, or DesignError (the search goes on)."""
            try:
                layout = self.run_solve(disk, **({"hold": False} if two_step else {}))
            except DesignError as exc:
                if getattr(exc, "hold_would_change", False):
                    failed.append(disk)
                raise
            made.setdefault(_disk_key(disk), (disk, layout))
            return layout.report["efficiency"]

        screen, holds = split_trials(trials) if two_step else (trials, 0)
        result = search_cuts(self.mesh, score, max_trials=screen, time_budget=self.time_budget, root=self.root,
                             rank=self.rank)
        self.tried = [{"cut_edges": tr.n_cut_edges, "valid": tr.efficiency is not None,
                       "efficiency": tr.efficiency, "seconds": tr.seconds} for tr in result.trials]
        # the trials left: the best layouts again, then the cuts that failed, holding tilted
        # molecules at theta = 0 where the first pass saw (9*) fail at them
        left = holds + screen - len(result.trials)
        if self.time_budget is not None and time.perf_counter() - self.started > self.time_budget:
            left = 0
        ranked = sorted(made.items(), key=lambda kv: -kv[1][1].report["efficiency"])
        again = [(key, disk) for key, (disk, layout) in ranked if layout.report.get("hold_would_change")]
        again += [(_disk_key(disk), disk) for disk in failed]
        for key, disk in again[:max(left, 0)]:
            ts = time.perf_counter()
            try:
                held = self.run_solve(disk, hold=True)
            except DesignError:
                self.tried.append({"cut_edges": len(disk.cut_edges), "valid": False, "efficiency": None,
                                   "seconds": time.perf_counter() - ts, "held": True})
                continue
            self.tried.append({"cut_edges": len(disk.cut_edges), "valid": True, "seconds": time.perf_counter() - ts,
                               "efficiency": held.report["efficiency"], "held": True})
            if key not in made or held.report["efficiency"] > made[key][1].report["efficiency"]:
                made[key] = (disk, held)
        if not made:
            errors = [tr.error for tr in result.trials if tr.error]
            more = f" (and {len(errors) - 1} other cut(s) failed too)" if len(errors) > 1 else ""
            raise DesignError((errors[0] if errors else "no cut could be tried") + more)


@dataclass
class _Creasing:
    """The layouts of a search creased (and with fold="exact", folded exactly) in order of
    efficiency until one works (first_that_folds), with why the others did not: the crease stage
    checks the whole planar crease graph (no crossing anywhere), so a layout it refuses is not
    valid either, and the next most efficient one is creased; with the exact folded form, so is
    a layout that does not fold exactly (at most layout_cap of them, and not after the tuck at
    one mesh vertex failed in SAME_TUCK_FAILURES layouts in a row)."""

    search: _Search
    mesh: PolyMesh
    fold: str
    sheet: float
    say: Callable[[str], None]
    layout_cap: int  # EXACT_LAYOUTS, more where the search widens for one that folds
    refused: list = field(default_factory=list)  # why each layout did not crease or fold
    crease_time: float = 0.0
    fold_time: float = 0.0
    folded: dict = field(default_factory=lambda: {"form": "approximate"})  # the report's folded_form entry
    last_vertex: int | None = None  # the mesh vertex of the last layout's failing tuck
    in_a_row: int = 0  # how many layouts in a row failed at that vertex's tuck
    stopped: str | None = None  # why the layouts stopped
    one_tuck_fails: bool = False  # they stopped where the tuck at one mesh vertex failed SAME_TUCK_FAILURES times in a row
    fold_failures: int = 0
    # the most efficient layout that creased but did not fold exactly (None where it failed at a
    # sharp vertex, folded_form._sharp_angle_sum: that refusal says itself what splitting does there)
    first_unfolded: Layout | None = None
    reached_out: bool = False  # whether that layout's tucks reached out of the solid (the inside check failed)
    done: set = field(default_factory=set)  # id() of the layouts creased (and folded) so far

    def first_that_folds(self) -> tuple:
        """(pattern, layout) of the most efficient layout in the search not tried yet that creases
        (and folds exactly, with fold="exact"), or (None, None)."""
        from .crease import crease

        for disk, layout in sorted(self.search.made.values(), key=lambda dl: -dl[1].report["efficiency"]):
            if id(layout) in self.done:
                continue
            self.done.add(id(layout))
            tc = time.perf_counter()
            try:
                flat = crease(layout, sheet_mm=self.sheet)
            except DesignError as exc:
                self.refused.append(str(exc))
                continue
            finally:
                self.crease_time += time.perf_counter() - tc
            if self.fold == "exact":
                tf = time.perf_counter()
                what = f"layout {len(self.done)} (efficiency {layout.report['efficiency']:.3f})"
                try:
                    flat, self.folded = _fold_exactly(flat, self.mesh, lambda line: self.say(f"{what}: {line}"))
                except DesignError as exc:
                    if self.fold_failed(exc, layout):
                        return None, None
                    continue
                finally:
                    self.fold_time += time.perf_counter() - tf
            return flat, layout
        return None, None

    def fold_failed(self, exc: DesignError, layout: Layout) -> bool:
        """Note a layout that does not fold exactly; whether the layouts stop here."""
        self.refused.append(str(exc))
        self.fold_failures += 1
        if self.fold_failures == 1 and not getattr(exc, "sharp", False):
            self.first_unfolded, self.reached_out = layout, getattr(exc, "check", None) == "inside"
        at = getattr(exc, "mesh_vertex", None)
        self.in_a_row = self.in_a_row + 1 if at is not None and at == self.last_vertex else 1
        if at is not None and self.in_a_row >= SAME_TUCK_FAILURES:
            self.stopped = f"the tuck at mesh vertex {at} failed in the last {self.in_a_row}"  # the mesh's vertex
            self.one_tuck_fails = True
            return True
        if self.fold_failures >= self.layout_cap:
            self.stopped = f"{self.layout_cap} layouts failed"
            return True
        self.last_vertex = at
        return False

    def refusal(self) -> DesignError:
        """The DesignError where no layout creased (or folded): the first one's reason, how many
        others failed, why the layouts stopped, and the coarse mesh's advice where it applies."""
        refused = self.refused
        more = f" (and {len(refused) - 1} other layout(s) too)" if len(refused) > 1 else ""
        if self.stopped is not None:
            more += f"; {self.stopped}, so no more layouts were tried"
        return DesignError(refused[0] + more + _coarse_hint(self.first_unfolded, self.reached_out))


@_collector_paused
def design(mesh_or_path: PolyMesh | str | os.PathLike[str], sheet_mm: float | None = None,
           root: int | None = None, cuts: Iterable[object] = (), cut_file: str | None = None,
           method: str = "lp", max_trials: int | None = None, time_budget: float | None = None,
           fold: str = "approximate", flip_tucks: bool = False, subdivide: int | str = 1,
           status: Callable[[str], None] | None = None, **solve_options):
    """Run load -> cut -> solve -> crease; return (CreasePattern, report).

    sheet_mm: side of the square sheet the pattern is scaled to (default: crease's default,
    300 mm). root, cuts, cut_file: as in mesh.cut.cut. method: "lp" (ours) or "paper".
    max_trials: how many solves the automatic cut search makes when no cuts are given (default
    default_trials(mesh)); see the module docstring. time_budget: an optional wall-clock limit
    on the search in seconds (None, the default, keeps the result deterministic). fold:
    "approximate" keeps crease's folded form (surface exact, tucks as flat fins); "exact" adds
    the crimp creases (crimp.add_crimps), solves the exact folded form (folded_form.fold_exact),
    and sinks the tucks deeper than the tuck proxy (sink.sink_folds; the report's folded_form
    gets condition (12)), and splits the edge molecules where (11) or (10) fails (solve's
    split_11 and split_10, unless given); a layout that does not fold exactly (with two crimp creases
    a flap, nor then with three: _fold_exactly) gives way to the next most
    efficient one (at most EXACT_LAYOUTS of them, and not after the tuck at the same mesh vertex
    failed in SAME_TUCK_FAILURES in a row); where every layout of the default search fails so, the search goes
    on to WIDER_TRIALS trials for more, and then (unless one tuck failed so) to wider_trials(mesh),
    folding at most wider_exact_layouts(mesh) layouts in all; where it finds no valid layout at all (or
    none of POOR_EFFICIENCY at least), to wider_trials(mesh) too, and where that finds none
    either, to MAX_WIDER_TRIALS (each only when neither
    max_trials, time_budget nor a cut is given); when none folds the DesignError names the
    molecule of the first. flip_tucks: for
    a surface with a boundary, put the tucks on the side its face normals point to (the paper's
    Figure 20 (b)): the design of the mesh with its orientation reversed (flipped_tucks), so the
    pattern is the mirror image and its other side shows. Other keyword options go to solve (see
    origamizer.solve.SolveOptions). subdivide: split every face of the mesh n x n first
    (mesh.subdivide; root and cuts still name the original mesh's face and edges, and the
    pattern records n as "origamifab:subdivide", which verify applies to the mesh too); "auto":
    the first of AUTO_SPLITS with which it designs (with fold="exact": folds exactly), each while
    the split mesh has at most AUTO_MAX_FACES faces (_least_split). status:
    called with a line as each layout is folded exactly (which one, with which crimps; an exact
    fold takes seconds to minutes), for the command to show. Raises
    DesignError when no cut gives a valid layout, UserError for bad input."""
    from ..mesh.cut import cut
    from ..mesh.load import load_mesh
    from .crease import DEFAULT_SHEET_MM
    from .tuck_proxy import mean_edge_length

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if fold == "exact":  # split the edge molecules where (11) or (10) fails: such tucks rarely fit
        solve_options.setdefault("split_11", True)
        solve_options.setdefault("split_10", True)
    mesh = mesh_or_path if isinstance(mesh_or_path, PolyMesh) else load_mesh(mesh_or_path)
    if subdivide == AUTO:
        cuts = list(cuts)
        return _least_split(mesh, fold, status, lambda n: design(
            mesh, sheet_mm, root, cuts, cut_file, method, max_trials, time_budget, fold, flip_tucks, n, status,
            **solve_options))
    if subdivide != 1:
        mesh, cuts = _subdivided(mesh, subdivide, cuts, cut_file)
        cut_file = None
    if flip_tucks:
        mesh = flipped_tucks(mesh)
    timings["load"] = time.perf_counter() - t0
    sheet = DEFAULT_SHEET_MM if sheet_mm is None else sheet_mm
    if status is not None and mesh.n_faces > LARGE_FACES:
        across = (TYPICAL_EFFICIENCY * sheet ** 2 / mesh.n_faces) ** 0.5
        status(f"{mesh.n_faces} faces: the design takes a while (a minute for 20,000), and on a {sheet:g} mm sheet its faces come out "
               f"about {across:.2g} mm across; `origamifab simplify MESH --faces 500 -o smaller.obj` makes a "
               "coarser mesh of the same shape")

    t1 = time.perf_counter()
    cuts = list(cuts)
    trials = default_trials(mesh) if max_trials is None else max_trials
    search = _Search(mesh, method, solve_options, root, time_budget, t1)
    wider = max_trials is None and time_budget is None and not (cuts or cut_file is not None)  # may search wider
    if cuts or cut_file is not None:
        disk = cut(mesh, root=root, cuts=cuts, cut_file=cut_file)
        timings["cut"] = time.perf_counter() - t1
        search.given(disk)
    else:
        try:
            search.search(trials)
        except DesignError:
            if not wider or trials >= wider_trials(mesh):
                raise
        if wider and trials < wider_trials(mesh) and _best_efficiency(search.made) < POOR_EFFICIENCY:
            trials = wider_trials(mesh)
            try:
                search.search(trials)  # no valid layout in the default search, or only a poor one: a wider one (a few seconds)
            except DesignError:
                if trials >= MAX_WIDER_TRIALS:
                    raise
                trials = MAX_WIDER_TRIALS  # still none at all: as wide as it goes (a 200-face capsule's 24th)
                search.search(trials)
    if fold not in ("approximate", "exact"):
        raise UserError(f"fold={fold!r}: give 'approximate' or 'exact'")
    creasing = _Creasing(search, mesh, fold, sheet, status or (lambda line: None), EXACT_LAYOUTS)
    cp, best = creasing.first_that_folds()
    if cp is None and creasing.stopped is None and fold == "exact" and wider and trials < WIDER_TRIALS:
        # every layout of the default search failed to fold (a few solves, where one fold costs
        # tens of seconds): search wider for more (the double torus unrounded folds the 8th trial's)
        search.search(WIDER_TRIALS)
        cp, best = creasing.first_that_folds()
    if (cp is None and fold == "exact" and wider and not creasing.one_tuck_fails
            and creasing.fold_failures < wider_exact_layouts(mesh)):
        # none of those folds, and not by one tuck that fails in every layout: a small mesh's
        # solves are quick, so search as wide as for a layout at all (where the default search
        # was not as wide already), and fold more of them
        creasing.layout_cap, creasing.stopped = wider_exact_layouts(mesh), None
        if trials < wider_trials(mesh):
            trials = wider_trials(mesh)
            search.search(trials)
        cp, best = creasing.first_that_folds()
    if "cut" not in timings:
        timings["cut"] = time.perf_counter() - t1 - search.solve_time - creasing.crease_time - creasing.fold_time
    if cp is None:
        raise creasing.refusal()
    timings["solve"] = search.solve_time
    timings["crease"] = creasing.crease_time
    folded = creasing.folded
    if fold == "exact":
        timings["fold"] = creasing.fold_time
        folded["layouts_refused"] = len(creasing.refused)
    if flip_tucks:
        cp.extra[TUCKS_KEY] = "flipped"
    if subdivide != 1:
        cp.extra[SUBDIVIDE_KEY] = subdivide
    timings["total"] = time.perf_counter() - t0
    r = best.report
    lo_x, lo_y, hi_x, hi_y = cp.bounds()
    report = {
        "mesh": mesh.name,
        "method": method,
        "faces": mesh.n_faces,
        "subdivide": subdivide,
        "cut_edges": [list(e) for e in best.disk.cut_edges],
        "root_face": mesh.file_face(int(best.disk.root_face)),  # as --root takes it
        "molecules": {
            "edge_tucking": r["counts"]["edge_tucking"],
            "vertex_tucking": r["counts"]["vertex_tucking"],
            "boundary": r["counts"]["boundary_molecules"],
            "splits": r["counts"]["splits"],
        },
        "sheet_mm": sheet,
        "pattern_size_mm": [hi_x - lo_x, hi_y - lo_y],
        "mesh_scale": cp.mesh_scale,
        "mean_edge_mm": mean_edge_length(mesh) * cp.mesh_scale,
        "efficiency": r["efficiency"],
        "conditions": r["conditions"],
        "remapped": r["remapped"],
        "cuts_tried": search.tried,
        "folded_form": folded,
        "tuck_proxy": {**r["tuck_proxy"], "side": "flipped (to the side the face normals point to)"
                       if flip_tucks else r["tuck_proxy"]["side"]},
        "timings": {**timings, "solve_steps": r["timings"]},
    }
    return cp, report

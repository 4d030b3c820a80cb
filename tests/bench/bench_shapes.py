"""Benchmark of robustness on shapes a user brings (issues 1 to 4): generated meshes (trimesh's
primitives at several resolutions, random convex hulls, a squashed sphere), each written to an
.obj file and designed from it as the `design` command does (the vertex order matters: the same
capsule built in memory lays out, loaded from its file it does not), with the approximate folded form and with --fold exact; per shape, whether
each succeeds, its time, and the first words of the refusal where it does not. The examples are
in bench_folded; this table is where the method still gives up.

Fourteenth session, on a 2-core machine: approximate 13 of 13 shapes, 8 at the session's start
(the capsules since the wider search grew to wider_trials; the icospheres and the uv sphere
since the cut settings take the most curved vertices however little); exact 7 of 13, 4 at the
start. Fifteenth: exact 8 of 13, the 1280-face icosphere too (72 s): its nearly cocircular
vertex molecule put a Voronoi vertex 4e-6 of the faces' sides off an edge molecule's axis, and
flat_classes merged those faces' corners with their not quite mirror images (now only within
MIRROR_REL = ISOMETRY_TOL of the shortest side). The exact refusals: the cones' and the coarse
hull's apex tucks on the cut stay stretched (by 6e-5 to 7e-5: a local minimum, not the step
budget); the 12-sided cone and the 72-face capsule leave a tuck point outside the solid; the
twice-split box is coarse for its thickness (its tuck at vertex 4 stays stretched by 4e-4). The
uv sphere folds in 56 to 85 s. Sixteenth: exact 11 of 13: where a layout does not fold with two
crimp creases a flap, design tries three (crimp.FINE_FRACTIONS), and the 6- and 12-sided cones
and the twice-split box fold so (6.4, 5.5, 8.8 s; the 6-sided cone's apex tuck, with two, could
not hide behind its faces even with no margin). Refused still: the coarse random hull (its apex
tuck on the cut stretched 6e-5 with either crimps; 52 s, twice what it took, each layout now
folded twice) and the 72-face capsule (coarse: edge tucks 6.4 edge lengths wider than the
proxy allows, 197 tuck points outside the solid).
Seventeenth: the same 11 of 13, faster (failing solves stop sooner, the pattern's checks
compiled): cone6 6.4 -> 4.7-5.0 s, box_sub2 8.8 -> 6.6-9.4, capsule8 12.0 -> 10.5-13.9, ico2
10.4 -> 8.1-11.5, uv12 64.8 -> 56-70, ico3 71.5 -> 56-62 (two runs, a quiet and a busy hour); the
refusals: hull20 52 -> 21 s, capsule6 8-10 s.
Eighteenth: the same 11 of 13 and the same refusals, faster again (design pauses Python's
garbage collector, the splitting's condition checks keep each vertex molecule's result, the
sinks take back a failed sink instead of doing the trial again): cone6 3.2 s, box_sub2 3.6,
capsule8 6.0, torus_12x8 8.5, ico2 4.7, uv12 23.9 (56-70), ico3 27.6 (56-62); the refusals
hull20 13.9 s, capsule6 4.8 s (one run).
Nineteenth: the same 11 of 13 and the same refusals (the fold's bookkeeping by index, fallbacks
made ahead); run after the session's start at the same hour: cone6 3.1 -> 2.4 s, capsule8 4.5 ->
3.7, box_sub2 2.4 -> 2.2, torus_12x8 5.9 -> 5.2, ico2 3.6 -> 3.0, ellipsoid 1.7 -> 1.4, uv12
22.6 -> 19.1, ico3 27.3 -> 24.3; the refusals hull20 11-13 s either way (3 runs each), capsule6
3.5 -> 3.3 s.
Twenty-third, on another kind of 2-core machine (an AMD EPYC, znver3, without AVX-512): at the
session's start (85b2856) exact 8 of 13 here (cone6, cone12, cyl12, hull20 and capsule6
refused; capsule8 folded in 3.2 s): the cones' and the cylinder's symmetric vertices, whose angle
defects and edge costs are equal in exact arithmetic, tied otherwise than on the machine before,
and the cut went elsewhere. With those values rounded before they are compared (mesh.cut.TIE)
and the wider search also where the default one's best layout is poor (design.POOR_EFFICIENCY):
11 of 13 (cone6 2.4 s, cone12 1.6, cyl12 1.9, capsule6 5.3, box_sub2 2.6, torus_12x8 5.5, ico2
1.8, ellipsoid 1.7, uv12 14.4, ico3 22.1); refused: hull20 (vertex 0, 9.2 s, as before) and now
capsule8 (16.5 s: its one good layout, 0.051, leaves a tuck point outside the solid, the others
are 5e-5 slits whose tuck at vertex 4 stays stretched; the 15-edge cut whose 0.041 layout folded
before is no longer among its candidates). Then the other ties the search breaks rounded too (the
spread roots' and the middle face's distances and areas, the layouts' efficiency and rank, the
vertex a failure asks to cut through: its |Gauss area|; with 2e-16 noise on their vertices a
12-sided cylinder's and a 72-face capsule's trials had still gone two to four ways, now one, and
their exact outcomes are the same for four noises): 11 of 13 (cone6 1.8 s, cone12 1.7, capsule6
5.6, capsule8 2.2, box_sub2 2.8, torus_12x8 5.8, ico2 2.0, ellipsoid 2.1, uv12 20.1, ico3 22.6);
refused: hull20 (8.6 s) and cyl12 (one tuck point outside the solid, 4.5 s).
Twenty-fifth (the same kind of machine): seven shapes added of the kind a user brings first
(trimesh's 12-triangle box, a flattened box 2 x 2 x 0.5, an 8- and a 16-sided cone, random hulls
of 30 and 50 points, a 12-sided cylinder of height 0.4): at the session's start all seven were
refused exactly, and cyl12. Now: cyl12 folds (2.3 s: splitting only the edge molecules whose
split keeps the layout valid had left its edge tucks 2.4 edge lengths too wide for the proxy,
(11); the widths are now solved again with all of them split, splitting.fix_condition_11), and
box (4.4 s), box_flat (18.9 s), cone8 (3.4 s), hull30 (5.8 s) and cyl12_flat (12.8 s) fold in a
later layout of the widest search (design.wider_exact_layouts: the more efficient layouts leave a
fin through the solid or a boundary tuck stretched); refused: hull20 (7.9 s), hull50 (5.8 s) and
cone16 (4.6 s), each by one tuck that stays stretched in two layouts in a row (the 16-sided
cone's apex: 1% even with four crimp creases a flap). uv12 14 -> 34 s: its first layout is now
the widened one (efficiency 0.029 -> 0.046), which does not fold; the wider search's 0.108 does
(50k pattern vertices where the old one had 84k). Outside this table: a flattened box split 2 x
2 folds (its tuck had stayed stretched by 1.000001e-6: crease's merge tolerance had moved a small
molecule's Voronoi vertex; crease.MERGE_REL); a 96-face torus is refused after six layouts
(about 2.5 minutes), a 256-face one folds its fourth (90 s); trimesh's capsule of radius 0.5,
count 10 x 10, has no valid layout at all ((9o)).

Twenty-sixth: random convex hulls are where exact designs give up most. Of 13 (20 to 50 normal
points, seeds 0 to 5 and 8), 2 folded (hull20 seed 5, 15.9 s; hull50 seed 0, 1.4 s); 10 of the 11
refusals were at one of the mesh's two sharpest vertices (angle defect 129 to 200 degrees, its
faces' angles summing to as little as 160), on the cut (the eleventh at a vertex of 81). Allowing
up to 12 layouts with no stop at one tuck failing twice: none more folded, the last layout of each
failing at that vertex; for hull20 seed 0 also none of 9 root faces, nor its faces split 2 x 2, nor 2 to 8
crimp creases a flap; 40 cut files of two edges that leave its sharpest vertex off the cut give no
layout at all ((9o), or no rotation or translation). There its lengths alone solve exactly (to
1e-11) but then 121 of the tuck's 422 half-spaces are violated, by up to 0.07 edge lengths, along
the whole Voronoi tree of the tuck; with the half-spaces (even with no margin) the solves stop
stretched by 1e-3. Condition (11) fails at that vertex's edge tucks by up to 1.4 edge lengths:
their split spoils (9o) at the boundary vertex, and fix_condition_11's widened layout fails (9o)
too (its LP's elastic outline rows pay for it; a penalty of 1000 instead of 10 changes nothing). So
such refusals now say the vertex is sharp and to use --fold approximate
(folded_form._sharp_angle_sum), not to cut around it or split the faces. The same run: hull20 (7.2
s), hull50 (5.6 s) and cone16 (4.4 s) refused as before.
Twenty-seventh, why the widened layout fails (9o) (cone16, experiments not kept): (9o) asks every
corner of a boundary vertex molecule to lie outside the circle on its outline side (length L) as
diameter. Where the molecule's interior angle psi at an outline corner is acute, the corner next
to it must lie at least L cos(psi) from it; that neighbour is the first piece of a split edge
molecule, whose width (11) caps at about 0.5 edge lengths, while the molecule's closure keeps L at
3 to 9 (the rest of its sides are pieces at their (11) caps or at (7)'s lower bound). Rows that
say exactly this in the widened LP (each corner beyond the tangent of that circle) leave it
infeasible, each violated row alone too. Asking the rotation step for psi >= 93 degrees at both
outline corners: at every boundary vertex it has no solution; at the sharp vertex's copies (11)
then fails at 2 places instead of 6 (by 0.68 instead of 1.21 edge lengths), but (9o) fails at the
next vertex on the cut, and adding that one moves it to the next again. Leaving the outline
side's two neighbours uncapped by (11) where (9o) fails lets 2 of the 7 widened layouts hold
every 2D condition (one of them with (11) short only at its uncapped neighbour, by 0.63 edge
lengths, where before six failed by up to 1.21); the cone is still refused at its apex (its
first two layouts, 0.105 and 0.085, stretched there by 1%). What keeps the sharp vertex's
molecules wide there is theta: an edge molecule whose wide end is at it needs 2 l sin(theta / 2)
more width there, split or not. Holding theta >= 0 as seen from the sharp vertex (the rotation
LP's bounds): the cone's (11) then holds everywhere (slack +0.01) and its sheet is better (0.105
-> 0.199), but its apex tuck still stays stretched, by 2.6e-4 (with 2, 3, 5 or 8 crimp creases a
flap); of six refused hulls, three then stay stretched far more (0.036 to 0.14 instead of 2e-5
to 5e-4), two about as much, and hull20 seed 0 gets no valid layout. So (11), the paper's sufficient condition for the
tuck proxy, is not what the exact fold lacks at a sharp vertex.
Also the twenty-seventh: five shapes added that a user tries first (a square of two triangles, a
tetrahedron, a square pyramid, a wedge, a flat hexagonal prism). The square has no layout at
all: (9o) at its corners asks the tucks for more turn than its four corners give together (the
refusal says to split its faces, and split 3 x 3 it folds exactly, as do a strip of triangles
and a triangle). The four solids design approximately; exactly, the tetrahedron (every vertex
defect 180 degrees) and the pyramid leave tuck points outside the solid, by up to 0.16 and 0.04
edge lengths after the fold's own active-set rounds for such points, the wedge and the prism a
boundary tuck stretched 1% (7.6 and 22.5 s). Split 2 x 2 the wedge folds (35.7 s, 0.380) and
the prism (3.0 s, 0.108), split 3 x 3 the pyramid (10.1 s, 0.164); the tetrahedron only split
4 x 4 (3.5 s, 0.262), and the wedge not so (a tuck point outside). Of nine random hulls and the
16-sided cone split 2 x 2, only hull30 folds, as it does unsplit; split 4 x 4, a hull of 30
points (seed 0) folds (21.5 s), not the cone, hull20 (seeds 0 and 3) nor hull50. The whole
table at the session's end: approximate 24 of 25 (not square2), exact 17 (the older shapes as
before: cone6 0.96 s, box 3.1, box_flat 13.8, cyl12_flat 9.7, uv12 30.0, ico3 17.4; refused
hull20 5.6 s, cone16 3.2, hull50 5.0, and the four new solids).
Twenty-eighth: small meshes get up to 36 default trials (design.MAX_DEFAULT_TRIALS, was 12),
the refinement around the best cut alternates its neighbours with its edge swaps (cut_search:
the cuts one mesh edge away), and where no setting's cut lays out at all the failed cuts' swaps
are tried (the regular tetrahedron in a third of its vertex orders had no layout). The sheets
of the small shapes, approximately (from 0.6-1 s to 1.6-3 s a design): box 0.098 -> 0.138,
cone6 0.246 -> 0.286, cone8 0.241 -> 0.256, hull30 0.102 -> 0.153, hull40 0.122 -> 0.135,
hull50 0.054 -> 0.074, cyl12 0.090 -> 0.116, cyl12_flat 0.191 -> 0.202, none worse; in 8
vertex orders each, the box's mean 0.113 -> 0.142, cone8 0.232 -> 0.268, prism6 0.105 ->
0.136. Exactly, the pyramid now folds unsplit (4.4 s), and box_flat and cyl12_flat, whose
nearly equal layouts fail at one vertex two by two, fold once design stops only after three
layouts in a row fail at one tuck (design.SAME_TUCK_FAILURES; 27.4 and 15.3 s). The whole
table: approximate 24 of 25, exact 18 (refused: tetra, wedge, prism6, hull20, cone16, hull50,
and square2 with no layout). --subdivide auto (the least split of 1 to 6 that folds) folds the
tetrahedron split 3 x 3 (13.8 s, 0.289), the wedge 2 x 2 (21.8 s, 0.380), the prism 2 x 2 (37.2
s, 0.108) and the square 3 x 3 (20.8 s, 0.589); hull20 it refused after 85 s, split up to 6 x 6
(before the trials' change).

Run: /tmp/venv/bin/python tests/bench/bench_shapes.py [--approximate] [shape names...]   (not
collected by CI; all shapes with --fold exact take about 6 minutes).
"""

from __future__ import annotations

import os
import platform
import sys
import time


def shapes() -> dict:
    """name -> trimesh.Trimesh, the small ones first."""
    import numpy as np
    import trimesh

    c = trimesh.creation
    hull = trimesh.convex.convex_hull
    ring = [[np.cos(t), np.sin(t)] for t in 2 * np.pi * np.arange(6) / 6]
    return {
        "square2": trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]]),
        "tetra": hull([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]),
        "pyr4": hull([[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0, 0, 1]]),
        "wedge": hull([[0, 0, 0], [2, 0, 0], [0, 1, 0], [2, 1, 0], [0, 0, 1], [2, 0, 1]]),
        "prism6": hull([[x, y, z] for x, y in ring for z in (0.0, 0.5)]),
        "box": c.box(),
        "box_flat": c.box(extents=[2.0, 2.0, 0.5]),
        "cone6": c.cone(radius=1.0, height=1.5, sections=6),
        "cone8": c.cone(radius=1.0, height=1.0, sections=8),
        "hull20": trimesh.convex.convex_hull(np.random.default_rng(3).normal(size=(20, 3))),
        "hull30": trimesh.convex.convex_hull(np.random.default_rng(7).normal(size=(30, 3))),
        "hull40": trimesh.convex.convex_hull(np.random.default_rng(4).normal(size=(40, 3))),
        "cone12": c.cone(radius=1.0, height=1.0, sections=12),
        "cone16": c.cone(radius=1.0, height=2.0, sections=16),
        "hull50": trimesh.convex.convex_hull(np.random.default_rng(8).normal(size=(50, 3))),
        "cyl12": c.cylinder(radius=1.0, height=1.0, sections=12),
        "cyl12_flat": c.cylinder(radius=1.0, height=0.4, sections=12),
        "capsule6": c.capsule(height=1.0, radius=1.0, count=[6, 6]),
        "capsule8": c.capsule(height=2.0, radius=1.0, count=[8, 8]),
        "box_sub2": c.box().subdivide().subdivide(),
        "torus_12x8": c.torus(major_radius=2, minor_radius=0.8, major_sections=12, minor_sections=8),
        "ico2": c.icosphere(2),
        "ellipsoid": c.icosphere(2).apply_scale([2.0, 1.0, 0.6]),
        "uv12": c.uv_sphere(radius=1.0, count=[12, 12]),
        "ico3": c.icosphere(3),
    }


def _attempt(mesh, fold: str) -> tuple[str, float, str]:
    from origamifab.errors import DesignError
    from origamifab.origamizer.design import design

    t = time.perf_counter()
    try:
        design(mesh, fold=fold)
        return "yes", time.perf_counter() - t, ""
    except DesignError as exc:
        return "no", time.perf_counter() - t, str(exc)[:110]


def main(names: list[str], exact: bool = True) -> None:
    import tempfile
    from pathlib import Path

    from origamifab.mesh.load import load_mesh

    made = shapes()
    folder = Path(tempfile.mkdtemp())
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    print(f"{'shape':<12}{'faces':>6}  {'approx':<7}{'s':>7}  {'exact':<6}{'s':>7}  refusal")
    for name in names or list(made):
        path = folder / f"{name}.obj"
        made[name].export(path)  # as a user brings it: a file, loaded as `design` loads it
        mesh = load_mesh(path)
        ok, seconds, why = _attempt(mesh, "approximate")
        row = f"{name:<12}{mesh.n_faces:>6}  {ok:<7}{seconds:>7.2f}  "
        if exact and ok == "yes":
            ok_e, seconds_e, why = _attempt(mesh, "exact")
            row += f"{ok_e:<6}{seconds_e:>7.2f}  "
        else:
            row += f"{'-':<6}{'-':>7}  "
        print(row + why, flush=True)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--approximate"]
    main(args, exact="--approximate" not in sys.argv[1:])

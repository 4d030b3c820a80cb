"""Benchmark of the folded form (issue 4): per example, the layout's design time, the exact folded form
(crimp creases + fold_exact: time, and whether it folds or where it refuses), the sink folds (time,
tucks sunk, condition (12)'s smallest slack and failures), whether the tucks are then hidden
(check_hidden: "no" with the failed check in the note), the folded-form checks and the preview
render time (every face drawn), and "full s": the whole of design --fold exact once more, as the command
runs it (the stages before are run one by one with the garbage collector paused, as design pauses
it). "isometry" is the worst relative length error of the folded form the pattern keeps
(crease's approximate one where fold_exact refuses). Target: the bunny's design including the
folded form within 1.5 s (thirteenth session, on a 2-core machine whose speed varies 2 x by the
hour: 17.8 to 27 s, where the twelfth session's code took 23 to 33 s back to back; about 3 s of
it the layout, 1.2 the crimps, 11 fold_exact and 3.7 the sinks; the solver's steps and the
winding numbers are compiled (numba), the groups solved two at a time). Fourteenth session: the
bunny's .fold byte for byte the same as at its start, A/B 20 to 26 s against 20 to 23 s (within
the machine's noise; its layout 2.6 - 3.1 -> 1.9 - 2.3 s). Sixteenth: the banded Cholesky within
each column's envelope (1.7 x faster factorisations), groups solved further ahead while one runs
its fallbacks, sink trials that flatten only the faces they changed: the same patterns bit for
bit; bunny fold 13.4 -> 11.4 s and sinks 4.5 -> 4.8 s (noise; CPU time 4.3 -> 4.2), the double
torus's sinks 11.2 -> 7.5 s (CPU 10.1 -> 8.3); the bunny's whole design still 21 to 24 s.
Seventeenth: failing solves stop in a short window, a group's band order kept for its next
solves, the crossing and distance tests compiled, the .fold written by orjson (the bunny's .fold
changed once, by the umbrella start's tie-break, and was the same bytes after each other change,
the short-window stop included): bunny design
4.0 -> 3.6-4.5 s, crimps + fold 11.4 -> 6.4-9.1 s, sinks 4.8 -> 2.3-3.6 s (the ranges: a quiet and
a busy hour); the command alternating with the session's start: 23.8 / 26.7 s -> 19.3 / 18.4 s
(user CPU 26.8 / 30.2 -> 21.5 / 21.1 s) at a busy hour, 21.1 / 19.4 s -> 15.6 / 14.0 s (user
23.5 / 21.8 -> 17.8 / 16.0 s) at a quieter one; its design() 18.6 / 17.0 -> 14.2 / 12.8 s.
Eighteenth: design pauses Python's garbage collector (its full passes over the search's objects
took 0.5-0.7 s), the edge splitting's condition checks keep each vertex molecule's result (the
bunny's layout 2.2 -> 1.2 s), the sinks check each sink as they make it and take back one that
fails (the bunny's sink trials 7 -> 3, sinks 1.75 -> 0.85 s), check_angles takes the angles
with_fold_angles computed; every example's .fold the same bytes. The bunny's command alternating
with the session's start at a quiet hour: 8.6 / 8.6 / 8.4 s -> 6.7 / 6.9 / 6.6 s (user CPU 10.0 /
10.2 / 9.9 -> 8.1 / 8.4 / 8.0 s); in-process: layout 1.2 s, crimps 0.4, fold 3.1, sinks 0.8,
hidden check 0.1 (the fold's solver steps are most of what is left: 53k Levenberg-Marquardt
steps, a third of them in the four tucks that need fallbacks).
Nineteenth: the fold's Python between the solver's steps cut down (each group's equations and
half-spaces found by index, not by masks over all 150k: 0.2 and 0.5 ms a solve; the fins'
fronts tested per mesh vertex; the umbrella start made once per fold; the crossing rounds
testing only moved triangles again), the umbrella start and the smaller margins of a group that
fails made ahead with its first attempts, the fin turns streamed, and the solver's normal
equations and Cholesky factorisation doing less with the same sums (all 759 solves of a bunny
design replayed from their recorded inputs: the same bits); every example's .fold the same
bytes. The bunny's fold alternating with the session's start (15 runs each): 3.61 -> 3.07 s
mean (CPU 5.27 -> 4.53) before the solver's change, 2.81 -> 2.04 s (CPU 4.08 -> 2.98) after it,
at a quieter hour; in-process then: layout 1.1 s, crimps 0.4, fold 2.1, sinks 0.7, hidden check
0.1; the command 5.60 / 5.83 / 5.91 -> 5.02 / 4.76 / 5.15 s (user CPU 6.6-7.1 -> 5.5-5.9).
Twentieth: the solver's damping floor 1e-9 -> 1e-12 (lm_kernel.LAM_FLOOR): near a degenerate
solution the solves had crawled at the floor; the exact designs of the examples and
bench_shapes' shapes 1.02M -> 0.70M solver steps (bench_lm_census), the bunny's only 53k -> 51k
(its polishes: 44 -> 9 not reaching 1e-10), the torus's isometry 3.1e-8 -> 5.1e-9; the fin turns
return as soon as one works; five examples' exact .fold files change (folded positions by up to
4e-5 of the model's size). This table, a busy hour, one run each, the session's start -> now:
bunny design 1.57 -> 1.22 s, fold 3.99 -> 3.40, sinks 1.32 -> 1.05; the bunny's command
alternating with the session's start (three runs each, busy): 6.2 / 6.2 / 6.4 -> 5.7 / 6.5 / 7.3
s, within the noise. What is left of the bunny's fold is the steps themselves (two fifths of
them in solves that fail, at a first attempt's level or in the fallbacks of its four tucks that
need them), and the layout's, crimps' and sinks' serial Python.
Twenty-first: the serial Python around the solves (Fins and face_planes by array operations, the
pattern's face_corners made once for all of fold_exact's steps, flat_classes by face width,
TuckTriangles' near triangles per mesh vertex, the assignments as one array, the sinks' tuck
corners once), every example's .fold the same bytes; the bunny's design(fold="exact") alternating
with the session's start (three runs each, three rounds, a quiet hour): 4.29 / 4.10 / 4.13,
4.01 / 3.91 / 4.11, 4.33 / 4.30 / 4.37 -> 3.75 / 3.81 / 3.94, 3.78 / 3.91 / 4.05, 3.75 / 3.88 /
4.14 s (layout 0.8, crimps 0.3, fold 1.8-1.9, sinks 0.7, hidden check 0.12); the command 6.9 /
7.2 / 6.9 -> 6.3 / 7.0 / 6.1 s at a busy one. The fold is now about 0.75 s of serial Python and
2.1 s of compiled solver steps on two cores (its CPU 2.8 s against 1.85 s of wall): two workers
beat three or four. "full s" (added here) times the whole command's work in-process. The
preview draws the crease pattern as one path per assignment (the bunny's 2.8 -> 1.5 s with
every face drawn). Last, the fin turns start the tuck from the form it failed in (not from
crease's form again, except where its lengths stalled): the bunny's solver steps 51k -> 46k, the
20 meshes' 0.70M -> 0.60M (hull20's refusal 198k -> 122k); the bunny's .fold changes there.
Twenty-second (two sessions, the first cut off): the crimps leave out wedges narrower than
crimp.MIN_WEDGE (their short pieces of valley had slowed the solver most: bench_lm_census's
note): the 20 meshes' solver steps 0.58M -> 0.42M, the bunny's 44k -> 34k, its pattern 61155
-> 60043 vertices, the same outcomes; the bunny's .fold changes. On the first session's machine
(OpenBLAS's SkylakeX kernels) the bunny's fold 2.3-2.5 -> 1.9-2.3 s and full 4.1-5.0 -> 3.6-3.9
s; the second's (a noisier one, Haswell kernels), alternating with the session's start, three
runs each: fold 3.35 / 3.30 / 2.92 -> 2.55 / 3.21 / 2.90 s, full 4.61 / 5.69 / 5.16 -> 5.74 /
4.92 / 4.69 s (design() alone 4.2-5.6 s either way: the noise is larger than the change). The
bunny's design there: layout about 0.8 s, crimps 0.4, fold 2.1 (its CPU 3.0 s: 1.7 s of it
the compiled steps, 1.3 s Python), sinks 0.8-1.1, hidden check 0.2. Tried and left out: the
lengths' errors weighed over max(d, 0.3 x the median) (bench_lm_census's note), the damping's
envelope-only copy in the kernel (no faster), a smaller first damping for the polish (3.3k ->
2.4k of the bunny's steps, within the noise).
Twenty-third, on another kind of 2-core machine (an AMD EPYC, znver3, no AVX-512; OpenBLAS's
Haswell kernels): the bunny's design 1.9-2.1 s, fold 4.1-4.3, sinks 1.2-1.3, full 5.4-7.1 s
(two runs); in-process design(fold="exact") 5.1 / 6.3 / 6.4 s (cut 0.2, solve 0.35, crease
0.7, crimps + fold + sinks + checks 3.9-4.9); fold_exact alone, warm, 2.1 s of wall and 3.1 of
CPU, 1.2 s of it waiting on the groups' solves; the same 34,324 solver steps as on the machine
before, and bench_lm_replay's kernel 1.73-1.97 s on one core (1.3-1.5 there): this machine's
steps are slower, not more. The session's work was the cut's ties (mesh.ties: the examples'
.fold files the same bytes but the bump's, whose three near-equal layouts, 0.63266024840847 /
...88453 / ...84641, now tie and the first wins), not the time.
Twenty-fourth, the same kind of machine (noisier: the same run 4.2 to 7 s by the minute): the
crimps' per-face loop compiled (crimp_kernel), the sinks' checks taking the tuck's faces once,
every example's .fold the same bytes; design(fold="exact") in-process, three runs each, 5.9 / 5.4 /
5.2 -> 4.6 / 4.3 / 4.2 s (crimps 0.47 -> 0.10 s, sinks 0.9-1.3 -> 0.7-0.8, fold 2.0-2.6 as
before); this table 6.44 -> 4.75 / 5.53 "full s". The new "cmd s" column times the command in a
new process: 6.1-6.8 s, 1.5-2 s more than "full s": Python's imports (0.9 s with scipy's and
numba's), numba's first compiled call in a process (0.45 s, whatever the kernel; then 6-20 ms
a kernel loaded from its cache), the solver's band orders (0.3 s, kept for the next design in
the same process) and the .fold written. Where the fold's time goes (one thread, its pool made
synchronous: 3.1-3.4 s): the compiled steps 1.74 s, the Python around them 1.6 s in ~550k calls,
none above 0.1 s (the set-up before the first solve 0.35-0.5 s, Fins 0.15-0.2 of it); on two
threads 2.0-2.3 s, both cores busy only part of the time (the Python holds the GIL). The
Cholesky factorisation is ~70% of a step of the larger groups (the 207-point group: residuals
5 us, normal equations 14, factorisation and solve 94 a step, 50k multiply-adds: short inner
loops), and 41% of the steps are in solves that fail (the 207-point tuck's lengths from crease's
form and from the umbrella, 1800 and 2000 steps, stalling at 1.6e-2 against START_TOL 1e-2,
before a fin turn folds it in 300). So the target is not within reach of this design of the
fold: it would need the folded form solved in far fewer steps and its Python compiled, and the
command's fixed 1.4 s of imports and numba. Later the same session: a solve whose answer is no
longer wanted (a fin-turn choice after the one that folded) stops at its next step (the bunny
34,324 -> 33,205 steps). Tried and left out: stopping a solve whose worst residual gains less
than 1% in a window (over the 20 meshes' 9,949 solves it would have stopped some that then
reached tol, and saved at most 4% of the 460k steps); the triangulation of the vertex molecules
compiled (0.1 s of crease's 0.65 s, the same triangles on 31k polygons), because crease runs in
every design and numba's import and first call would have added 0.5 s to an approximate one;
the sinks' split compiled (the same patterns; 0.07 s of CPU a bunny design, for 6.4 s more of
compiling once after installing). What a kernel costs to compile counts: the first exact design
after installing compiles every kernel (numba's cache is empty), 23.5 s at the session's start,
40 s with both new kernels, 31 s with crimp_kernel alone (its 8-10 s for 0.35 s a design).
Thirty-first session: folded_form split into five modules and design() into a search and a
creasing (the same .fold bytes on every example); the bunny here: design 2.00 s, fold 2.52, sinks
1.14, full 4.05, cmd 8.02 (the target not nearer; cProfile finds no hotspot: fold_exact 2.4 s,
1.3 of it waiting for the solver threads, crease 1.2 s over ~9k segments' Python).
Thirty-second session (no change on these paths; the session audited tests, source and simulators):
design 1.18 / 1.76 / 1.23 s, fold 2.05 / 2.61 / 2.16, sinks 0.72 / 0.86 / 0.77, full 3.41 / 4.93 /
4.30, cmd 5.92 / 6.52 / 6.85 (one run at the start, two at the end of a noisier hour); in-process
fold_exact 1.65-1.75 s, its groups 1.1 s of wall for 1.55-1.6 s of thread time on two cores; the
crimps take the pattern from 7.9k to 24k vertices, the sinks to 60k.
Thirty-third session (no change on these paths; plotter streaming and tests): design 1.38 / 1.49 /
1.48 s, fold 2.20 / 2.69 (16.5 at the first run after installing: numba's cache empty), sinks 0.70
/ 0.76 / 0.87, full 3.92 / 3.99 / 3.94, cmd 5.70 / 5.65 / 6.08; in-process design(fold="exact")
3.79 / 3.87 s (cut 0.17, solve 0.29, crease 0.57, crimps + fold + sinks + checks 2.7-2.8), 1.1 s
of it waiting on the solver threads.

Run: /tmp/venv/bin/python tests/bench/bench_folded.py [--keep-going] [mesh names...]   (not collected
by CI). A fold that fails stops at its first failing tuck, as the command does; with --keep-going it
tries every tuck and counts the failures (minutes on a large mesh).
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def main(names: list[str], keep_going: bool = False) -> None:
    import gc

    from origamifab.errors import DesignError
    from origamifab.mesh.load import load_mesh
    from origamifab.origamizer.design import design
    from origamifab.origamizer.crimp import add_crimps
    from origamifab.origamizer.fold_angles import check_hidden
    from origamifab.origamizer.folded_form import fold_exact
    from origamifab.origamizer.preview3d import render_preview
    from origamifab.origamizer.sink import sink_folds
    from origamifab.pattern.verify_folded import verify_folded

    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    print(f"{'mesh':<13}{'faces':>6}{'cp verts':>9}{'design s':>9}{'fold s':>8}  {'exact':<6}"
          f"{'isometry':>9}{'sink s':>7}{'sunk':>5}{'(12) slack':>13}{'preview s':>10}{'full s':>8}{'cmd s':>7}  note")
    for name in names:
        mesh = load_mesh(EXAMPLES / f"{name}.obj")
        gc.disable()  # as design does for all of it (its stages are called one by one here)
        t0 = time.perf_counter()
        try:
            cp, _ = design(mesh, split_10=True, split_11=True)  # the layout design --fold exact folds
        except DesignError as exc:
            print(f"{name:<13}{mesh.n_faces:>6}{'-':>9}{time.perf_counter() - t0:>9.2f}{'-':>8}  {'-':<6}"
                  f"{'-':>9}{'-':>7}{'-':>5}{'-':>13}{'-':>10}{'-':>8}{'-':>7}  design fails: {str(exc)[:70]}")
            continue
        t_design = time.perf_counter() - t0
        t1 = time.perf_counter()
        note, sink = "", ("-", "-", "-")
        try:
            cp = fold_exact(add_crimps(cp), mesh, keep_going=keep_going, hidden=False)
            exact = "yes"
        except DesignError as exc:
            exact, note = "no", str(exc)[:170]
        t_fold = time.perf_counter() - t1
        if exact == "yes":
            t2 = time.perf_counter()
            cp, rep = sink_folds(cp, mesh)
            c12 = rep["12"]
            sink = (f"{time.perf_counter() - t2:.2f}", str(rep["sunk"]), f"{c12['min_slack']:.3g}/{c12['violations']}")
            try:
                check_hidden(cp, mesh)  # as design does, after the sinks
            except DesignError as exc:
                exact, note = "no", str(exc)[:170]
        iso = verify_folded(cp, mesh).check("isometry").worst
        gc.enable()
        with tempfile.TemporaryDirectory() as tmp:
            t_prev = render_preview(cp, Path(tmp) / "p.png")
        full = command = "-"
        if exact == "yes":  # the whole of design --fold exact, as the command runs it (warm: after the above)
            t3 = time.perf_counter()
            design(mesh, fold="exact")
            full = f"{time.perf_counter() - t3:.2f}"
            with tempfile.TemporaryDirectory() as tmp:  # and the command itself, in a new process
                t4 = time.perf_counter()
                subprocess.run([sys.executable, "-m", "origamifab", "design", str(EXAMPLES / f"{name}.obj"),
                                "--fold", "exact", "-o", str(Path(tmp) / "out.fold")], check=True,
                               stdout=subprocess.DEVNULL)
                command = f"{time.perf_counter() - t4:.2f}"
        print(f"{name:<13}{mesh.n_faces:>6}{len(cp.vertices):>9}{t_design:>9.2f}{t_fold:>8.2f}  {exact:<6}"
              f"{iso:>9.2g}{sink[0]:>7}{sink[1]:>5}{sink[2]:>13}{t_prev:>10.2f}{full:>8}{command:>7}  {note}")
    print("target: bunny design + folded form (full s) <= 1.5 s; preview of 374 triangles: a few seconds at most")
    print("cmd s: origamifab design MESH --fold exact -o out.fold in a new process (imports, numba's cached kernels "
          "loaded, the .fold written)")
    print("(12) slack: d'(i) - d_vert(i) in mean edge lengths after the sinks, smallest / how many vertices fail")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--keep-going"]
    main(args or ["cube", "octahedron", "saddle", "torus", "bump", "double_torus", "bunny"], keep_going="--keep-going" in sys.argv[1:])

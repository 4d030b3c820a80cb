"""`cut`, `export` and `preview` of a mesh take design's choices (--fold, --flip-tucks,
--subdivide): the job is the one of the .fold that `design` writes with them; a .fold INPUT
refuses them; a fault's resume command repeats them."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from origamifab.cli import main
from origamifab.pattern.fold import read_fold

from _drivers_fixtures import resumed_run_burned_the_job

OCTAHEDRON = Path(__file__).resolve().parents[1] / "examples" / "octahedron.obj"


def invoke(args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(scope="module")
def exact_fold(tmp_path_factory):
    out = tmp_path_factory.mktemp("choices") / "octahedron.fold"
    r = invoke(["design", OCTAHEDRON, "--fold", "exact", "-o", out])
    assert r.exit_code == 0, r.output
    return out


def test_export_of_a_mesh_with_fold_exact_is_the_export_of_its_exact_design(exact_fold, tmp_path):
    from_mesh, from_fold, approximate = tmp_path / "mesh.hpgl", tmp_path / "fold.hpgl", tmp_path / "approx.hpgl"
    for args, out in (([OCTAHEDRON, "--fold", "exact"], from_mesh), ([exact_fold], from_fold),
                      ([OCTAHEDRON], approximate)):
        r = invoke(["export", *args, "--machine", "hpgl-cutter", "--sides", "one", "-o", out])
        assert r.exit_code == 0, r.output
    assert from_mesh.read_bytes() == from_fold.read_bytes()
    # the exact design adds crimp and sink creases: more to score than the approximate one
    assert read_fold(exact_fold).folded_exact
    assert len(from_mesh.read_bytes()) > len(approximate.read_bytes())


def test_a_mesh_is_designed_on_the_largest_sheet_the_machine_takes(tmp_path):
    """The Silhouette Cameo takes 244.8 mm (its 12" mat less margins), less than design's 300 mm:
    a mesh is designed on a sheet that size without --scale (it was refused), or on --sheet's
    (the pattern's outline lies inside its sheet, 10 mm less here)."""
    from origamifab.fab.machine import get_machine
    from origamifab.fab.plan import usable_area

    side = min(usable_area(get_machine("silhouette-cameo")))
    for args, want in (([], side), (["--sheet", "150"], 150.0)):
        out = tmp_path / f"c{len(args)}.svg"
        r = invoke(["export", OCTAHEDRON, "--machine", "silhouette-cameo", *args, "-o", out])
        assert r.exit_code == 0, r.output
        sheet = re.search(r"sheet +([0-9.]+) x ([0-9.]+) mm", r.output)
        assert sheet, r.output
        assert want - 20 < max(float(sheet.group(1)), float(sheet.group(2))) <= want, r.output  # the outline, inside the sheet


def test_preview_of_a_mesh_takes_the_choices(tmp_path):
    """preview designs the mesh with the choices given: with --subdivide 2 it scores the creases
    of the pattern design makes with subdivide=2 (544 of them; 153 without)."""
    from origamifab.origamizer.design import design

    creases = {}
    for args in ([], ["--subdivide", "2"]):
        out = tmp_path / f"p{len(args)}.svg"
        r = invoke(["preview", OCTAHEDRON, "--machine", "hpgl-cutter", *args, "-o", out])
        assert r.exit_code == 0, r.output
        assert out.exists()
        creases[len(args)] = int(re.search(r"creases +(\d+)", r.output).group(1))
    cp, _ = design(OCTAHEDRON, subdivide=2)
    assert creases[2] == len(cp.edges_with("M", "V")) != creases[0]


@pytest.mark.parametrize("choice", [["--fold", "exact"], ["--subdivide", "2"], ["--flip-tucks"], ["--sheet", "200"]])
@pytest.mark.parametrize("command", ["export", "preview", "cut"])
def test_a_fold_input_refuses_the_design_choices_in_one_line(exact_fold, tmp_path, command, choice):
    out = tmp_path / ("x.svg" if command == "preview" else "x.hpgl")
    tail = (["--device", "sim://hpgl", "--machine", "hpgl-cutter", "--yes", "--preview", tmp_path / "p.png"]
            if command == "cut" else ["--machine", "hpgl-cutter", "-o", out])
    r = invoke([command, exact_fold, *choice, *tail])
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and choice[0] in lines[0] and "designed already" in lines[0], r.output
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_faults_resume_command_repeats_the_choices_and_finishes_the_job(exact_fold, tmp_path):
    first = f"d{time.monotonic_ns()}"
    args = ["cut", OCTAHEDRON, "--fold", "exact", "--machine", "grbl-laser", "--sides", "one", "--yes",
            "--timeout", "0.4", "--preview", tmp_path / "a.png",
            "--device", f"sim://grbl?speed=20000&id={first}&alarm=30:1"]
    r = invoke(args)
    assert r.exit_code == 3
    resume = re.search(r"resume with: (.*)$", r.output.strip()).group(1)
    assert "--fold exact" in resume and "--subdivide" not in resume
    line = int(re.search(r"--start-line (\d+)", resume).group(1))
    second = f"d{time.monotonic_ns()}"
    r = invoke(["cut", OCTAHEDRON, "--fold", "exact", "--machine", "grbl-laser", "--sides", "one", "--yes",
                "--preview", tmp_path / "b.png", "--device", f"sim://grbl?speed=20000&id={second}",
                "--start-side", "front", "--start-line", line])
    assert r.exit_code == 0, r.output
    assert resumed_run_burned_the_job(exact_fold, first, second)


def test_design_status_lines_go_to_a_terminal_only(monkeypatch):
    """The design status (each layout folded exactly, with which crimps) is written to stderr
    where that is a terminal, and not at all into a pipe or a log."""
    import io
    import sys

    from origamifab.cli._design_options import terminal_status

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert terminal_status() is None
    tty = Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    terminal_status()("layout 1 (efficiency 0.181): folding with 2 crimp creases a flap")
    assert tty.getvalue() == "layout 1 (efficiency 0.181): folding with 2 crimp creases a flap\n"


def test_subdivide_auto_splits_as_little_as_designs(tmp_path):
    """--subdivide auto: a square of two triangles, which has no layout as it is, is designed split
    2 x 2 (the summary says so, the .fold records 2, verify accepts it against the square); the
    resume command repeats "auto"; any other word is a usage error."""
    from origamifab.cli._design_options import as_arguments

    square = tmp_path / "square.obj"
    square.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n")
    out = tmp_path / "square.fold"
    r = invoke(["design", square, "--subdivide", "auto", "-o", out])
    assert r.exit_code == 0, r.output
    assert "(each input face split 2 x 2)" in r.output
    assert read_fold(out).extra["origamifab:subdivide"] == 2
    assert invoke(["verify", out, square]).exit_code == 0
    assert as_arguments({"fold": "approximate", "subdivide": "auto"}) == ["--subdivide", "auto"]
    bad = CliRunner().invoke(main, ["design", str(square), "--subdivide", "some", "-o", str(out)])
    assert bad.exit_code == 2 and "'some' is neither a whole number of at least 1 nor 'auto'" in bad.output

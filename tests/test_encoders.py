"""Encoders read back by independent readers: HP-GL by hp2xx, G-code by pygcode, GP-GL by a small
reader here, SVG by an XML parser and DXF by ezdxf; plus the export command's files."""

from __future__ import annotations

import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from click.testing import CliRunner
from pygcode import Line

from origamifab.cli import main
from origamifab.drivers import gpgl, hpgl
from origamifab.drivers.program import join
from origamifab.fab.export import export
from origamifab.fab.machine import get_machine
from origamifab.fab.plan import plan
from origamifab.pattern.fold import from_fold_dict

from _fabcheck import covered, expected_segments, on_creases, solid, strokes_to_segments
from _patterns import miura, square_twist, waterbomb, write

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _side_edges(cp, side):
    """Edges a two-sided job on the built-in cutters/lasers runs on each side (both scores
    prepare mountain): M on the front, V on the back."""
    return cp.edges_with("M") if side == "front" else cp.edges_with("V")


def _sheet_box(job):
    x, y = job.sheet_origin
    w, h = job.sheet_size
    return np.array([x, y]), np.array([x + w, y + h])


def _box(lo, hi):
    """The four sides of the box lo-hi as segments: with hole-flip registration the front cuts
    the piece out around the sheet last."""
    (x0, y0), (x1, y1) = lo, hi
    return np.array([[[x0, y0], [x1, y0]], [[x1, y0], [x1, y1]], [[x1, y1], [x0, y1]], [[x0, y1], [x0, y0]]])


def _laser_allowed(cp, job, machine, side, exp):
    """Where a two-sided laser job may burn on `side`: its creases (exp), the outline on the back
    (the last side cuts it), the hole-flip box on the front."""
    if side == "back":
        return np.concatenate([exp, expected_segments(cp, job, machine, cp.edges_with("B"), side)])
    return np.concatenate([exp, _box(*_sheet_box(job))]) if machine.registration.method == "hole-flip" else exp


# ---- HP-GL through hp2xx -------------------------------------------------------------------

def _hp2xx_segments(path, machine):
    """Pen-down segments (machine mm) as hp2xx reads the file (its -m gpt mode, true size)."""
    out = path.with_suffix(".gpt")
    xmax = machine.bed.width * machine.per_mm
    ymax = machine.bed.height * machine.per_mm
    subprocess.run(["hp2xx", "-q", "-t", "-x", "0", "-X", str(xmax), "-y", "0", "-Y", str(ymax),
                    "-m", "gpt", "-f", str(out), str(path)], stdin=subprocess.DEVNULL,
                   capture_output=True, check=True, timeout=60)
    segs, here, mode = [], None, None
    for line in out.read_text().splitlines():
        line = line.strip()
        if line.startswith("#"):
            mode = line[1:]
            continue
        if not line:
            continue
        p = np.array([float(v) for v in line.split()]) * 40.0 / machine.per_mm  # hp2xx: 40 units/mm
        if mode == "PD" and here is not None:
            segs.append((here, p))
        here = p
    return np.array(segs).reshape(-1, 2, 2)


@pytest.mark.skipif(shutil.which("hp2xx") is None, reason="hp2xx (Debian) not installed")
@pytest.mark.parametrize("machine_name", ["hpgl-cutter", "hp7475a"])
def test_hpgl_read_back_by_hp2xx_covers_every_crease(tmp_path, machine_name):
    cp = from_fold_dict(miura())
    m = solid(get_machine(machine_name))
    job = plan(cp, m, sides="two" if machine_name == "hpgl-cutter" else "one")
    files = export(job, m, tmp_path / "miura.hpgl")
    tol = 1.5 * m.resolution
    lo, hi = _sheet_box(job)
    for side, f in zip(job.sides, files):
        if len(job.sides) > 1:
            assert f.name == f"miura.{side.name}.hpgl"
        drawn = _hp2xx_segments(f, m)
        assert len(drawn)
        pts = drawn.reshape(-1, 2)
        assert (pts >= lo - tol).all() and (pts <= hi + tol).all()  # nothing outside the sheet
        if machine_name == "hp7475a":
            kinds = cp.edges_with("M", "V", "B")
        else:
            kinds = _side_edges(cp, side.name)
            if side.name == "back":
                kinds = np.concatenate([kinds, cp.edges_with("B")])
        exp = expected_segments(cp, job, m, kinds, side.name)
        exp_all = np.concatenate([exp, _box(lo, hi)]) if side.name == "front" and machine_name == "hpgl-cutter" else exp
        assert covered(exp, drawn, tol) <= tol
        assert on_creases(drawn, exp_all) <= tol


def test_hpgl_commands_are_well_formed():
    cp = from_fold_dict(waterbomb())
    m = get_machine("hpgl-cutter")
    job = plan(cp, m, sides="one")
    cmds = hpgl.commands(job, m, 0)
    assert cmds[0] == b"IN;" and all(c.endswith(b";") for c in cmds)
    text = join(cmds).decode()
    assert re.fullmatch(r"([A-Z]{2}[-0-9.,]*;)+", text)
    assert "VS10;" in text and "FS6;" in text and "FS20;" in text


# ---- G-code through pygcode ----------------------------------------------------------------

def _run_gcode(text):
    """Walk a G-code program with pygcode: laser-on segments, and every G0 with its laser state."""
    laser_mode, s_val, feed = None, 0.0, None
    here = np.zeros(2)
    burns, rapids_on = [], 0
    last_m = None
    for raw in text.splitlines():
        line = Line(raw)
        words = {type(g).__name__: g for g in line.block.gcodes}
        if "GCodeSpindleSpeed" in words:
            s_val = words["GCodeSpindleSpeed"].word.value
        if "GCodeFeedRate" in words:
            feed = words["GCodeFeedRate"].word.value
        for g in line.block.gcodes:
            name = type(g).__name__
            if name in ("GCodeStartSpindleCCW", "GCodeStartSpindleCW"):
                laser_mode = name
            elif name == "GCodeStopSpindle":
                laser_mode = None
            elif name == "GCodePauseProgram":
                assert last_m == "off", "M0 without M5 before it"
        if laser_mode is None:
            last_m = "off"
        elif line.block.gcodes:
            last_m = "on"
        for g in line.block.gcodes:
            name = type(g).__name__
            if name in ("GCodeRapidMove", "GCodeLinearMove"):
                target = here.copy()
                if "X" in g.params:
                    target[0] = g.params["X"].value
                if "Y" in g.params:
                    target[1] = g.params["Y"].value
                on = laser_mode is not None and s_val > 0
                if name == "GCodeRapidMove" and on:
                    rapids_on += 1
                if name == "GCodeLinearMove" and on:
                    assert feed is not None
                    burns.append((here.copy(), target.copy(), s_val, feed))
                here = target
    return burns, rapids_on, laser_mode


def test_gcode_read_by_pygcode_covers_creases_and_never_burns_on_g0(tmp_path):
    cp = from_fold_dict(miura())
    m = solid(get_machine("grbl-laser"))
    job = plan(cp, m, sides="two")
    files = export(job, m, tmp_path / "bunny.gcode")
    assert [f.name for f in files] == ["bunny.front.gcode", "bunny.back.gcode"]
    lo, hi = _sheet_box(job)
    for side, f in zip(job.sides, files):
        text = f.read_text()
        assert text.splitlines()[0].startswith("; origamifab") and f"{side.name} side" in text
        if side.name == "back":
            assert "; BEFORE RUNNING: FLIP" in text
        assert max(len(ln) for ln in text.splitlines()) <= 80  # GRBL's line buffer
        lines = [ln for ln in text.splitlines() if not ln.startswith(";")]
        assert lines[:3] == ["G21", "G90", "M5"] and lines[-1] == "M5"
        burns, rapids_on, final = _run_gcode(text)
        assert rapids_on == 0 and final is None
        drawn = np.array([(a, b) for a, b, _, _ in burns])
        assert ((drawn >= lo - 1e-3) & (drawn <= hi + 1e-3)).all()
        kinds = _side_edges(cp, side.name)
        exp = expected_segments(cp, job, m, kinds, side.name)
        assert covered(exp, drawn, 1e-3) <= 1e-3
        assert on_creases(drawn, _laser_allowed(cp, job, m, side.name, exp)) <= 1e-3  # no burn elsewhere
        # power: S from the profile's power and $30; feed in mm/min
        for a, b, s, feed in burns:
            assert s in {m.operations[k].power * 1000 for k in ("score-mountain", "score-valley", "cut")}
            assert feed in {m.operations[k].speed * 60 for k in ("score-mountain", "score-valley", "cut")}


def test_gcode_single_file_pauses_with_the_laser_off(tmp_path):
    cp = from_fold_dict(waterbomb())
    m = get_machine("grbl-laser")
    job = plan(cp, m, sides="two")
    (f,) = export(job, m, tmp_path / "wb.nc", pause=True)
    text = f.read_text()
    assert text.count("M0\n") == 1 and "PAUSE (M0): FLIP" in text
    _, rapids_on, final = _run_gcode(text)  # asserts M5 before the M0
    assert rapids_on == 0 and final is None


# ---- GP-GL through a reader here -----------------------------------------------------------

def _read_gpgl(data: bytes, per_mm: float):
    """Decode an ETX-framed GP-GL program: tool-down segments (x, y mm) and the settings seen."""
    assert data.endswith(b"\x03")
    segs, here, settings = [], None, []
    for cmd in data.split(b"\x03")[:-1]:
        text = cmd.decode("ascii")
        op, args = re.match(r"(TB|FN|FX|FC|[!JMDH])(.*)", text).groups()
        if op in ("M", "D"):
            y, x = (int(v) for v in args.split(","))
            p = np.array([x, y]) / per_mm
            if op == "D":
                segs.append((here, p))
            here = p
        elif op in ("!", "FX", "J", "FC"):
            settings.append((op, int(args)))
    return np.array(segs).reshape(-1, 2, 2), settings


@pytest.mark.parametrize("machine_name", ["silhouette-cameo", "graphtec-ce"])
def test_gpgl_decodes_to_the_planned_geometry(tmp_path, machine_name):
    cp = from_fold_dict(waterbomb())
    m = solid(get_machine(machine_name))
    job = plan(cp, m, sides="two")
    files = export(job, m, tmp_path / "wb.gpgl")
    assert [f.name for f in files] == ["wb.front.gpgl", "wb.back.gpgl"]
    for i, (side, f) in enumerate(zip(job.sides, files)):
        data = f.read_bytes()
        assert data == join(gpgl.commands(job, m, i))
        drawn, settings = _read_gpgl(data, m.per_mm)
        assert (b"TB123," in data) == (m.registration.method == "marks")  # reads the printed marks
        kinds = _side_edges(cp, side.name)
        exp = expected_segments(cp, job, m, kinds, side.name)
        tol = m.resolution
        assert covered(exp, drawn, tol) <= tol
        planned = strokes_to_segments([s for p in side.passes for s in p.runs()])
        assert on_creases(drawn, planned) <= tol
        forces = {v for k, v in settings if k == "FX"}
        assert forces == {int(m.operations[p.operation].force) for p in side.passes}


# ---- SVG / DXF -----------------------------------------------------------------------------

def test_svg_has_one_inkscape_layer_per_pass_in_mm(tmp_path):
    cp = from_fold_dict(miura())
    m = get_machine("silhouette-cameo")
    job = plan(cp, m, sides="one")
    (f,) = export(job, m, tmp_path / "m.svg")
    root = ET.parse(f).getroot()
    assert root.get("width").endswith("mm") and root.get("viewBox") == f"0 0 {m.bed.width:g} {m.bed.height:g}"
    ns = "{http://www.inkscape.org/namespaces/inkscape}"
    layers = [g for g in root.iter("{http://www.w3.org/2000/svg}g") if g.get(f"{ns}groupmode") == "layer"]
    assert [g.get(f"{ns}label") for g in layers] == [f"front {i + 1} {p.operation}" for i, p in enumerate(job.sides[0].passes)]
    for g, p in zip(layers, job.sides[0].passes):
        assert len(list(g)) == len(p.strokes)
    assert len({g.get("stroke") for g in layers}) == len(layers)


def test_dxf_has_one_layer_per_pass(tmp_path):
    cp = from_fold_dict(waterbomb())
    m = get_machine("grbl-laser")
    job = plan(cp, m, sides="two")
    files = export(job, m, tmp_path / "w.dxf")
    for side, f in zip(job.sides, files):
        doc = ezdxf.readfile(f)
        assert doc.units == ezdxf.units.MM
        msp = doc.modelspace()
        for i, p in enumerate(side.passes):
            layer = f"{side.name} {i + 1} {p.operation}"
            polys = msp.query(f'LWPOLYLINE[layer=="{layer}"]')
            assert len(polys) == len(p.strokes)
            first = np.array([q[:2] for q in polys[0].get_points()])
            assert np.allclose(first, m.to_view(p.strokes[0]))


# ---- the command ---------------------------------------------------------------------------

def test_export_command_writes_one_file_per_side(tmp_path):
    fold = write(square_twist(), tmp_path / "twist.fold")
    out = tmp_path / "twist.gcode"
    r = CliRunner().invoke(main, ["export", str(fold), "--machine", "grbl-laser", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "twist.front.gcode").exists() and (tmp_path / "twist.back.gcode").exists()
    assert "sheet" in r.output and "twist.back.gcode" in r.output
    r = CliRunner().invoke(main, ["export", str(fold), "--machine", "grbl-laser", "--sides", "one",
                                  "-o", str(tmp_path / "one.gcode")])
    assert r.exit_code == 0 and (tmp_path / "one.gcode").exists()


@pytest.mark.parametrize("args,words", [
    (["--machine", "grbl-laser", "-o", "x.hpgl"], ["speaks gcode"]),
    (["--machine", "hpgl-cutter", "-o", "x.doc"], ["unknown output format"]),
    (["--machine", "hpgl-cutter", "--scale", "9", "-o", "x.hpgl"], ["takes at most", "--scale"]),
    (["--machine", "hpgl-cutter", "--scale", "big", "-o", "x.hpgl"], ["--scale"]),
    (["--machine", "nope", "-o", "x.hpgl"], ["no machine profile named 'nope'"]),
])
def test_export_errors_are_one_line_exit_2_and_write_nothing(tmp_path, args, words):
    fold = write(miura(), tmp_path / "m.fold")
    r = CliRunner().invoke(main, ["export", str(fold)] + [a if not a.startswith("x.") else str(tmp_path / a) for a in args])
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and all(w in lines[0] for w in words), r.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.fold"]


def test_mesh_input_goes_through_the_design_pipeline(tmp_path):
    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    r = CliRunner().invoke(main, ["export", str(mesh), "--machine", "hpgl-cutter", "-o", str(tmp_path / "c.hpgl")])
    # one triangle: the design pipeline refuses it (exit 1 or 2), in one line, writing nothing
    assert r.exit_code in (1, 2) and len(r.output.strip().splitlines()) == 1, r.output
    assert not (tmp_path / "c.hpgl").exists()
    r = CliRunner().invoke(main, ["export", str(EXAMPLES / "saddle.obj"), "--machine", "hpgl-cutter",
                                  "-o", str(tmp_path / "s.hpgl")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "s.front.hpgl").exists() and (tmp_path / "s.back.hpgl").exists()


def test_designed_pattern_end_to_end_through_gcode(tmp_path):
    """A real origamifab pattern (the design pipeline's, for examples/saddle.obj): both sides
    written, read back by pygcode, every M crease burnt on the front and every V on the back."""
    from origamifab.origamizer.design import design

    cp, _ = design(EXAMPLES / "saddle.obj")
    m = solid(get_machine("grbl-laser"))
    job = plan(cp, m, sides="two")
    files = export(job, m, tmp_path / "saddle.gcode")
    assert len(files) == 2
    for side, f in zip(job.sides, files):
        burns, rapids_on, final = _run_gcode(f.read_text())
        assert rapids_on == 0 and final is None
        drawn = np.array([(a, b) for a, b, _, _ in burns])
        exp = expected_segments(cp, job, m, _side_edges(cp, side.name), side.name)
        assert covered(exp, drawn, 1e-3) <= 1e-3
        assert on_creases(drawn, _laser_allowed(cp, job, m, side.name, exp)) <= 1e-3  # flat creases not burnt
    assert len(cp.edges_with("F")) and job.meta["creases"] == len(cp.edges_with("M", "V"))


def test_export_warns_about_stale_files_of_another_side_count(tmp_path):
    fold = write(waterbomb(), tmp_path / "w.fold")
    out = tmp_path / "w.gcode"
    r1 = CliRunner().invoke(main, ["export", str(fold), "-m", "grbl-laser", "--sides", "one", "-o", str(out)])
    assert r1.exit_code == 0 and "warning" not in r1.output
    r2 = CliRunner().invoke(main, ["export", str(fold), "-m", "grbl-laser", "--sides", "two", "-o", str(out)])
    assert r2.exit_code == 0 and f"warning: {out} is left from an earlier export" in r2.output

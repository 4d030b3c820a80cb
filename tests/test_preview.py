"""Preview: the summary's numbers agree with the job, and a 600-crease pattern renders fast."""

from __future__ import annotations

import time

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from origamifab.cli import main
from origamifab.fab.machine import get_machine
from origamifab.fab.plan import plan
from origamifab.fab.preview import move_time, render, summarize, travel_moves
from origamifab.pattern.fold import from_fold_dict

from _patterns import miura, waterbomb, write


def test_summary_matches_the_job():
    cp = from_fold_dict(waterbomb())
    m = get_machine("grbl-laser")
    job = plan(cp, m, sides="two")
    s = summarize(job, m)
    assert s.sides == 2 and s.creases == 8 and s.sheet_size == pytest.approx((150, 150))
    tool = sum(p.length() * p.settings.repeats for side in job.sides for p in side.passes)
    assert s.scored_length == pytest.approx(tool)
    travel = sum(np.linalg.norm(mv[:, 1] - mv[:, 0], axis=1).sum()
                 for mv in (travel_moves(side, np.zeros(2))[0] for side in job.sides))
    assert s.travel_length == pytest.approx(travel)
    lower = sum(p.length() * p.settings.repeats / p.settings.speed for side in job.sides for p in side.passes)
    assert s.run_time > lower + s.travel_length / m.travel_speed - 1e-9  # accelerating costs time
    assert "run time" in s.text()


def test_move_time_trapezoid_and_triangle():
    assert move_time(np.array([100.0]), 10.0, 0.0) == pytest.approx(10.0)
    assert move_time(np.array([100.0]), 10.0, 100.0) == pytest.approx(10.0 + 0.1)  # ramps add v/a
    assert move_time(np.array([0.25]), 10.0, 100.0) == pytest.approx(2 * np.sqrt(0.25 / 100))


def test_600_crease_preview_renders_fast(tmp_path):
    cp = from_fold_dict(miura(20, 17))
    assert len(cp.edges_with("M", "V")) >= 600
    m = get_machine("silhouette-cameo")
    job = plan(cp, m, sides="two", scale="fit")
    t = time.perf_counter()
    render(job, m, tmp_path / "p.png")
    took = time.perf_counter() - t
    assert took < 4.0  # target ~1-2 s on a quiet machine
    img = np.asarray(Image.open(tmp_path / "p.png").convert("RGB")).astype(int)
    red = ((img[..., 0] > 180) & (img[..., 1] < 80) & (img[..., 2] < 80)).sum()
    blue = ((img[..., 2] > 150) & (img[..., 0] < 80)).sum()
    assert red > 100 and blue > 100  # both passes drawn in their colours


def test_preview_command_svg_and_bad_suffix(tmp_path):
    fold = write(waterbomb(), tmp_path / "w.fold")
    r = CliRunner().invoke(main, ["preview", str(fold), "--machine", "hpgl-cutter", "-o", str(tmp_path / "p.svg")])
    assert r.exit_code == 0, r.output
    assert "creases      8" in r.output and (tmp_path / "p.svg").read_text().lstrip().startswith("<?xml")
    r = CliRunner().invoke(main, ["preview", str(fold), "--machine", "hpgl-cutter", "-o", str(tmp_path / "p.gif")])
    assert r.exit_code == 2 and not (tmp_path / "p.gif").exists()

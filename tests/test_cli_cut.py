"""`origamifab cut` end to end against each simulated device, and `origamifab devices`."""

from __future__ import annotations

import re
import time

import pytest
from click.testing import CliRunner

import origamifab.drivers.sim as sim
from origamifab.cli import main
from origamifab.fab.machine import get_machine
from origamifab.fab.plan import plan
from origamifab.fab.source import load_pattern

from _drivers_fixtures import device_segments, job_segments, pleat_fold, resumed_run_burned_the_job, same_geometry


@pytest.fixture(scope="module")
def fold(tmp_path_factory):
    return pleat_fold(tmp_path_factory.mktemp("cut") / "pleat.fold")


def run(args, tmp_path):
    return CliRunner().invoke(main, args + ["--preview", str(tmp_path / f"{uid()}.png")],
                              catch_exceptions=False)


def uid() -> str:
    return f"c{time.monotonic_ns()}"


@pytest.mark.parametrize("kind, machine", [("grbl", "grbl-laser"), ("hpgl", "hpgl-cutter"),
                                           ("gpgl", "graphtec-ce")])
def test_cut_runs_both_sides_as_planned(fold, tmp_path, kind, machine):
    name = uid()
    result = run(["cut", str(fold), "--machine", machine, "--device", f"sim://{kind}?speed=500&id={name}",
                  "--yes", "--sides", "two"], tmp_path)
    assert result.exit_code == 0, result.output
    out = result.output
    assert "preview" in out and "flip:" in out and "job done" in out
    m = get_machine(machine)
    job = plan(load_pattern(fold), m, sides="two")
    dev = sim.device(name)
    dev.finish()
    done = device_segments(dev.burns if kind == "grbl" else dev.segments)
    planned = device_segments([row for side in job.sides for row in job_segments(side)])
    assert max(same_geometry(planned, done, m.resolution)) <= 2 * m.resolution
    if kind == "grbl":
        assert dev.rx_dropped == 0 and dev.errors == [] and dev.oks == dev.lines_received
        assert dev.is_laser_off()
    else:
        assert dev.dropped == 0


def test_cut_without_terminal_or_yes_refuses(fold, tmp_path):
    result = run(["cut", str(fold), "--machine", "grbl-laser", "--device", "sim://grbl"], tmp_path)
    assert result.exit_code == 2
    assert "pass --yes" in result.output


def test_cut_identifies_the_machine(fold, tmp_path):
    result = run(["cut", str(fold), "--device", f"sim://grbl?speed=500&id={uid()}", "--yes"], tmp_path)
    assert result.exit_code == 0, result.output
    assert "machine profile grbl-laser" in result.output


@pytest.mark.parametrize("query, words", [("error=20:20", "error:20"), ("alarm=20:1", "ALARM:1"),
                                          ("silence=20", "stopped answering"), ("garbage=20", "not GRBL"),
                                          ("disconnect=700", "disconnected")])
def test_cut_fault_exits_3_with_what_happened_and_how_to_resume(fold, tmp_path, query, words):
    name = uid()
    args = ["cut", str(fold), "--machine", "grbl-laser", "--device", f"sim://grbl?speed=500&id={name}&{query}",
            "--yes", "--timeout", "0.4"]
    result = run(args, tmp_path)
    assert result.exit_code == 3
    assert words in result.output
    dev = sim.device(name)
    burns = len(dev.burns)
    if query.startswith("disconnect"):
        # no reset reaches it after the one at connect: the controller runs on through its
        # planner (whether it is still burning when the test looks is the machine's timing)
        assert dev.resets == 1 and "switch the machine off now" in result.output
    else:  # stopped as the fault came: the laser off, nothing left to run (checked before the sim drains)
        assert dev.is_laser_off() and not dev.planner and not dev.pending and dev.resets >= 1
        dev.finish()
        assert len(dev.burns) == burns
    m = re.search(r"resume with: (.*)$", result.output.strip())
    assert m and "--start-line" in m.group(1) and re.search(r"--start-side (front|back)", m.group(1))


def test_resume_command_finishes_the_job(fold, tmp_path):
    first = uid()
    args = ["cut", str(fold), "--machine", "grbl-laser", "--sides", "one", "--yes", "--timeout", "0.4",
            "--device", f"sim://grbl?speed=500&id={first}&alarm=30:1"]
    result = run(args, tmp_path)
    assert result.exit_code == 3
    line = int(re.search(r"--start-line (\d+)", result.output).group(1))
    second = uid()
    result = run(["cut", str(fold), "--machine", "grbl-laser", "--sides", "one", "--yes",
                  "--device", f"sim://grbl?speed=500&id={second}", "--start-side", "front",
                  "--start-line", str(line)], tmp_path)
    assert result.exit_code == 0, result.output
    assert resumed_run_burned_the_job(fold, first, second)


def test_laser_mode_off_is_refused_before_anything_runs(fold, tmp_path):
    name = uid()
    result = run(["cut", str(fold), "--machine", "grbl-laser", "--yes",
                  "--device", f"sim://grbl?speed=500&id={name}&laser=0"], tmp_path)
    assert result.exit_code == 3
    assert '"$32=1"' in result.output and "nothing was run" in result.output
    assert sim.device(name).burns == []


def test_check_and_frame_options(fold, tmp_path):
    name = uid()
    result = run(["cut", str(fold), "--machine", "grbl-laser", "--yes", "--check", "--frame", "--sides", "one",
                  "--device", f"sim://grbl?speed=500&id={name}"], tmp_path)
    assert result.exit_code == 0, result.output
    assert "check mode   no errors" in result.output and "framing" in result.output


def test_devices_lists_the_simulators():
    result = CliRunner().invoke(main, ["devices"])
    assert result.exit_code == 0
    for url in ("sim://grbl", "sim://hpgl", "sim://gpgl"):
        assert url in result.output


def test_ctrl_c_without_terminal_aborts_with_laser_off(fold, tmp_path, monkeypatch):
    from origamifab.drivers import progress

    def interrupt(self, p):
        if p.done >= 10:
            raise KeyboardInterrupt

    monkeypatch.setattr(progress.Bar, "__call__", interrupt)
    name = uid()
    result = run(["cut", str(fold), "--machine", "grbl-laser", "--yes", "--sides", "one",
                  "--device", f"sim://grbl?speed=200&id={name}"], tmp_path)
    assert result.exit_code == 3
    assert "stopped by you (Ctrl-C)" in result.output and "--start-line" in result.output
    dev = sim.device(name)
    dev.finish()
    assert dev.is_laser_off() and dev.alarms == []


def test_cut_without_machine_on_a_plotter_uses_its_units(fold, tmp_path):
    """sim://hpgl answers OI with 7475A: the HP 7475A profile (1021 units per inch) is picked
    and what the plotter drew matches the plan within its resolution."""
    name = uid()
    result = run(["cut", str(fold), "--device", f"sim://hpgl?speed=500&id={name}", "--yes"], tmp_path)
    assert result.exit_code == 0, result.output
    assert "machine profile hp7475a" in result.output
    m = get_machine("hp7475a")
    job = plan(load_pattern(fold), m)
    dev = sim.device(name)
    dev.finish()
    planned = device_segments([row for side in job.sides for row in job_segments(side)])
    assert max(same_geometry(planned, device_segments(dev.segments), m.resolution)) <= m.resolution
    assert dev.outside == 0 and dev.dropped == 0


def test_prompts_start_then_flip(fold, tmp_path, monkeypatch):
    import origamifab.cli.cut as cut_cli

    monkeypatch.setattr(cut_cli, "_interactive", lambda: True)
    name = uid()
    args = ["cut", str(fold), "--machine", "grbl-laser", "--sides", "two",
            "--device", f"sim://grbl?speed=500&id={name}", "--preview", str(tmp_path / "p.png")]
    result = CliRunner().invoke(main, args, input="n\n")
    assert result.exit_code == 0 and "Start? [y/N]" in result.output and "not started" in result.output
    assert sim.device(name).burns == []
    name = uid()
    args[args.index("--device") + 1] = f"sim://grbl?speed=500&id={name}"
    result = CliRunner().invoke(main, args, input="y\nn\n")
    assert result.exit_code == 3
    assert "Ready? [y/N]" in result.output and "stopped before the back side at your request" in result.output
    assert "nothing of the back side was run; resume with:" in result.output
    assert "--start-side back --start-line 1" in result.output
    assert sim.device(name).burns  # the front side ran


def test_the_resume_command_keeps_the_run_options(fold, tmp_path):
    """A run started with --ignore-laser-mode, --home and --timeout says to resume with them (a
    resume without --ignore-laser-mode is refused on a board whose $32 is 0)."""
    name = uid()
    result = run(["cut", str(fold), "--machine", "grbl-laser", "--yes", "--timeout", "0.4", "--home",
                  "--ignore-laser-mode", "--device", f"sim://grbl?speed=500&id={name}&laser=0&error=20:20"], tmp_path)
    assert result.exit_code == 3, result.output
    resume = re.search(r"resume with: (.*)$", result.output.strip()).group(1)
    assert "--home" in resume and "--ignore-laser-mode" in resume and "--timeout 0.4" in resume
    assert "--set-laser-mode" not in resume

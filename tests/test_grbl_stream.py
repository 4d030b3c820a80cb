"""The GRBL streamer against the simulated controller: geometry, buffer, faults, Ctrl-C, resume."""

from __future__ import annotations

import time

import pytest
import serial
from hypothesis import given, settings
from hypothesis import strategies as st

import origamifab.drivers.sim as sim
from origamifab.drivers.gcode import commands
from origamifab.drivers.grbl import Grbl
from origamifab.errors import StreamFault
from origamifab.drivers.session import GrblSession, SessionOptions
from origamifab.drivers.transport import open_port
from origamifab.errors import DeviceError
from origamifab.fab.machine import get_machine
from origamifab.fab.plan import plan
from origamifab.fab.source import load_pattern

from _drivers_fixtures import device_segments, job_segments, pleat_fold, same_geometry

MACHINE = get_machine("grbl-laser")


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    path = pleat_fold(tmp_path_factory.mktemp("grbl") / "pleat.fold")
    return plan(load_pattern(path), MACHINE, sides="two")


def session(query: str = "", **options) -> tuple[GrblSession, sim.SimDevice]:
    name = f"g{time.monotonic_ns()}"
    port = open_port(f"sim://grbl?speed=1000&id={name}&{query}", MACHINE)
    s = GrblSession(port, MACHINE, SessionOptions(timeout=options.pop("timeout", 1.0), **options))
    return s, sim.device(name)


def test_stream_executes_the_plan_with_every_line_acknowledged(job):
    s, dev = session()
    s.prepare()
    for i, side in enumerate(job.sides):
        dev.burns.clear()
        program = commands(job, MACHINE, i)
        s.run(program, side=side.name)
        dev.finish()
        planned, done = job_segments(side), device_segments(dev.burns)
        assert max(same_geometry(planned, done, tol=MACHINE.resolution)) <= 2 * MACHINE.resolution
    assert dev.rx_dropped == 0 and dev.max_rx_used <= 127
    assert dev.errors == [] and dev.oks == dev.lines_received
    assert dev.rapid_burns == 0 and dev.is_laser_off()


@settings(max_examples=12, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 390), st.floats(0, 390), st.integers(0, 30)), min_size=1, max_size=80))
def test_character_counting_never_overflows(moves):
    """Random line lengths (padding comments keep the lines up to 79 characters)."""
    lines = ["G21 G90", "M4 S0", "G1 F6000"]
    lines += [f"G1 X{x:.3f} Y{y:.3f} S300 ({'x' * pad})" for x, y, pad in moves] + ["M5"]
    name = f"h{time.monotonic_ns()}"
    port = serial.serial_for_url(f"sim://grbl?speed=5000&id={name}", baudrate=115200, timeout=0.1)
    g = Grbl(port, timeout=1.0)
    g.reset()
    stats = g.stream(lines)
    dev = sim.device(name)
    dev.finish()
    assert stats.lines == len(lines) == dev.oks
    assert dev.rx_dropped == 0 and dev.max_rx_used <= 127


@pytest.mark.parametrize("query, words", [
    ("error=12:20", "error:20 (unsupported"),
    ("alarm=12:1", "ALARM:1 (hard limit"),
    ("garbage=12", "not GRBL"),
    ("silence=12", "stopped answering"),
    ("disconnect=400", "disconnected"),
])
def test_every_fault_stops_with_the_laser_off(job, query, words):
    s, dev = session(query, timeout=0.4)
    s.prepare()
    with pytest.raises(StreamFault) as info:
        s.run(commands(job, MACHINE, 0))
    dev.finish()
    assert words in str(info.value)
    assert 1 <= info.value.resume_line <= info.value.total
    assert dev.is_laser_off()
    # resuming where it says completes the job: nothing planned is left out
    s2, dev2 = session()
    s2.prepare()
    s2.run(commands(job, MACHINE, 0), first=info.value.resume_line - 1)
    dev2.finish()
    planned = job_segments(job.sides[0])
    assert same_geometry(planned, device_segments(dev.burns + dev2.burns), 0.01)[0] <= 0.01


def test_refuses_without_laser_mode_and_can_set_it():
    s, dev = session("laser=0")
    with pytest.raises(DeviceError, match=r'send "\$32=1"'):
        s.prepare()
    s, dev = session("laser=0", set_laser_mode=True)
    s.prepare()
    assert dev.settings[32] == 1 and dev.eeprom_dropped == 0  # written with send-response


def test_locked_controller_needs_home(job):
    s, dev = session("lock=1")
    with pytest.raises(DeviceError, match="--home"):
        s.prepare()
    s, dev = session("lock=1", home=True)
    s.prepare()
    assert dev.state == "Idle"


def test_power_is_scaled_to_the_controllers_s_range(job):
    s, dev = session("smax=255")
    s.prepare()
    s.run(commands(job, MACHINE, 0))
    dev.finish()
    power = job.sides[0].passes[0].settings.power
    assert max(b[4] for b in dev.burns) <= 255
    assert any(abs(b[4] - power * 255) < 0.5 for b in dev.burns)


def test_check_mode_finds_the_error_before_anything_moves(job):
    s, dev = session("error=5:33")
    s.prepare()
    with pytest.raises(DeviceError, match="check mode found 1 error"):
        s.check(commands(job, MACHINE, 0))
    dev.finish()
    assert dev.burns == [] and not dev.check_mode


def test_frame_traces_the_bounding_box_with_the_laser_off(job):
    s, dev = session()
    s.prepare()
    s.frame(commands(job, MACHINE, 0))
    dev.finish()
    assert dev.burns == [] and dev.rapid_burns == 0
    planned = job_segments(job.sides[0])
    assert dev.mpos[0] == pytest.approx(planned[:, [0, 2]].min(), abs=1e-3)


def test_a_board_that_boots_as_the_port_opens_is_waited_for():
    """The host's first reset is lost in the bootloader; the board's own banner is the answer."""
    s, dev = session("boot=1500")
    assert s.prepare().startswith("Grbl 1.1h") and dev.boot_lost >= 1


def test_a_fault_resumes_at_the_same_line_whether_grbl_reports_machine_or_work_positions(job):
    """$10=1 (MPos in the reports, with WCO) and $10=0 (WPos) give the same position, so the same
    line to resume at after an error (the session's reset clears any G92 offset: the job runs in
    machine coordinates)."""
    lines = []
    for report in (1, 0):
        s, dev = session("error=40:20")
        s.prepare()
        s.grbl.command(f"$10={report}")
        with pytest.raises(StreamFault) as info:
            s.run(commands(job, MACHINE, 0))
        lines.append((info.value.resume_line, s.grbl.status_now.work_xy))
    assert lines[0][0] == lines[1][0] and 1 < lines[0][0] <= 46, lines


def test_ctrl_c_resume_finishes_the_job(job):
    s, dev = session()
    s.prepare()
    program = commands(job, MACHINE, 0)
    fired = []

    def progress(p):
        if p.done >= 15 and not fired:
            fired.append(p.done)
            raise KeyboardInterrupt

    asked = []
    s.run(program, progress=progress, on_interrupt=lambda st: asked.append(st.state) or "resume")
    dev.finish()
    assert asked and asked[0].startswith(("Hold", "Idle"))
    assert max(same_geometry(job_segments(job.sides[0]), device_segments(dev.burns), 0.01)) <= 0.01


@pytest.mark.parametrize("laser", [1, 0])
def test_ctrl_c_asks_with_the_beam_off_even_without_laser_mode(job, laser):
    """While the user is asked what to do the beam is off: in laser mode GRBL's hold turns it off,
    without it (--ignore-laser-mode) only the spindle stop the driver sends; resumed, the job is
    burnt whole."""
    s, dev = session(f"laser={laser}", ignore_laser_mode=True)
    s.prepare()
    program = commands(job, MACHINE, 0)
    firing = []

    def progress(p):
        if p.done >= 15 and not firing:
            raise KeyboardInterrupt

    def asked(status):
        firing.append(dev.laser_firing())
        return "resume"

    s.run(program, progress=progress, on_interrupt=asked)
    dev.finish()
    assert firing == [False]
    assert max(same_geometry(job_segments(job.sides[0]), device_segments(dev.burns), 0.01)) <= 0.01


def test_ctrl_c_abort_leaves_laser_off_and_resume_covers_the_rest(job):
    s, dev = session()
    s.prepare()
    program = commands(job, MACHINE, 0)

    def progress(p):
        if p.done >= 25:
            raise KeyboardInterrupt

    with pytest.raises(StreamFault, match="Ctrl-C") as info:
        s.run(program, progress=progress, on_interrupt=lambda st: "abort")
    dev.finish()
    assert dev.is_laser_off() and dev.alarms == []  # stopped in a hold: no ALARM:3
    first_part = list(dev.burns)
    s2, dev2 = session()
    s2.prepare()
    s2.run(program, first=info.value.resume_line - 1)
    dev2.finish()
    done = device_segments(first_part + dev2.burns)
    assert max(same_geometry(job_segments(job.sides[0]), done, 0.01)) <= 0.01


def test_soft_limit_alarm_is_reported_at_once_with_the_laser_off():
    name = f"sl{time.monotonic_ns()}"
    port = serial.serial_for_url(f"sim://grbl?speed=1000&id={name}&bed=100x100", baudrate=115200, timeout=0.1)
    g = Grbl(port, timeout=3.0)
    g.reset()
    lines = ["G21", "G90", "M4 S0", "G1 X50 Y10 S400 F3000", "G1 X150 Y10", "G1 X50 Y50", "M5"]
    t0 = time.monotonic()
    with pytest.raises(StreamFault, match=r"ALARM:2 \(soft limit") as info:
        g.stream(lines)
    assert time.monotonic() - t0 < 2.0  # no waiting for a status a critical alarm never sends
    dev = sim.device(name)
    dev.finish()
    assert dev.is_laser_off() and dev.state == "Alarm" and not dev.critical  # reset, locked
    assert info.value.resume_line <= 5


def test_resume_line_of_a_stop_just_before_a_line_end_is_that_line():
    """Stopped 0.014 mm before the end of line 2: within reach of line 3's start, but line 2 is
    not finished, so resuming must start at line 2 (nothing left out)."""
    from origamifab.drivers.gcode_track import line_at

    lines = ["G21 G90", "G0 X0 Y0", "G1 X10 Y0 S500", "G1 X10 Y10 S500", "M5"]
    assert line_at(lines, (9.986, 0.0), last=4) == 2
    assert line_at(lines, (10.0, 0.0), last=4) == 3  # line 2 done: resume at line 3
    assert line_at(lines, (10.0, 5.0), last=4) == 3


def test_resume_line_where_a_later_pass_crosses_the_same_place_is_the_earlier_line():
    """The outline cut twice: a machine stopped on the first stroke's line 3, with lines of the
    second stroke already sent, resumes at line 3, not at the second stroke's line through the
    same place (which left the rest of the first stroke out: a flaky fault test under load)."""
    from origamifab.drivers.gcode_track import line_at

    square = ["G1 X0 Y10", "G1 X10 Y10", "G1 X10 Y0", "G1 X0 Y0"]
    lines = ["G21 G90", "G0 X0 Y0", *square, *square, "M5"]  # line 2 .. 5, again 6 .. 9
    assert line_at(lines, (5.0, 10.0), last=9) == 3
    assert line_at(lines, (5.0, 10.0), last=9, first=4) == 7  # the first stroke's line done
    assert line_at(lines, (3.0, 3.0), last=9, first=4) == 4  # nowhere on a move: the first that may run

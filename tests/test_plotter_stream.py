"""HP-GL and GP-GL streamers against the simulated plotters: flow control, geometry, faults."""

from __future__ import annotations

import dataclasses
import math
import time

import pytest

import origamifab.drivers.gpgl_stream as gpgl_stream
import origamifab.drivers.hpgl_stream as hpgl_stream
import origamifab.drivers.plotter_stream as plotter_stream
import origamifab.drivers.sim as sim
from origamifab.drivers.gpgl import commands as gpgl_commands
from origamifab.drivers.hpgl import commands as hpgl_commands
from origamifab.drivers.identify import identify, pick_machine
from origamifab.errors import StreamFault
from origamifab.drivers.session import GpglSession, HpglSession, SessionOptions
from origamifab.drivers.transport import open_port
from origamifab.errors import DeviceError
from origamifab.fab.machine import get_machine
from origamifab.fab.plan import plan
from origamifab.fab.source import load_pattern

from _drivers_fixtures import device_segments, job_segments, pleat_fold, same_geometry

HPGL = get_machine("hpgl-cutter")
GRAPHTEC = get_machine("graphtec-ce")
CAMEO = get_machine("silhouette-cameo")


@pytest.fixture(scope="module")
def fold(tmp_path_factory):
    return pleat_fold(tmp_path_factory.mktemp("plot") / "pleat.fold")


def with_flow(machine, flow: str, polling: bool = False, buffer: int | None = None):
    serial = dataclasses.replace(machine.serial, flow_control=flow, buffer_polling=polling,
                                 buffer_size=buffer or machine.serial.buffer_size)
    return dataclasses.replace(machine, serial=serial)


def open_session(kind, machine, query="", speed=400):
    name = f"p{time.monotonic_ns()}"
    port = open_port(f"sim://{kind}?speed={speed}&id={name}&{query}", machine)
    cls = HpglSession if kind == "hpgl" else GpglSession
    return cls(port, machine, SessionOptions(timeout=0.5)), sim.device(name)


@pytest.mark.parametrize("flow, polling", [("xonxoff", False), ("rtscts", False), ("none", True)])
def test_hpgl_flow_control_delivers_the_plan(fold, flow, polling):
    m = with_flow(HPGL, flow, polling, buffer=256)
    job = plan(load_pattern(fold), m, sides="one")
    s, dev = open_session("hpgl", m)
    assert s.prepare() == "7475A"
    s.run(hpgl_commands(job, m, 0))
    dev.finish()
    assert dev.dropped == 0 and dev.io_error == 0 and dev.unknown == []
    worst = max(same_geometry(job_segments(job.sides[0]), device_segments(dev.segments), m.resolution))
    assert worst <= m.resolution


def test_hpgl_without_flow_control_overflows_and_says_so(fold):
    m = with_flow(HPGL, "none", False, buffer=128)
    job = plan(load_pattern(fold), m, sides="one")
    s, dev = open_session("hpgl", m)
    s.prepare()
    with pytest.raises(StreamFault, match="error 16"):
        s.run(hpgl_commands(job, m, 0))
    assert dev.dropped > 0


@pytest.mark.parametrize("machine", [GRAPHTEC, CAMEO], ids=["graphtec", "cameo"])
def test_gpgl_delivers_the_plan(fold, machine):
    job = plan(load_pattern(fold), machine, sides="one")
    s, dev = open_session("gpgl", machine)
    assert "CAMEO" in s.prepare()
    s.run(gpgl_commands(job, machine, 0))
    dev.finish()
    assert dev.dropped == 0 and dev.inits == 1
    worst = max(same_geometry(job_segments(job.sides[0]), device_segments(dev.segments), machine.resolution))
    assert worst <= machine.resolution


def test_gpgl_no_media_is_reported_as_such():
    s, dev = open_session("gpgl", GRAPHTEC, "media=0")
    with pytest.raises(DeviceError, match="no media loaded"):
        s.prepare()


@pytest.mark.parametrize("kind, query, words", [
    ("hpgl", "silence=20", "did not answer|stopped taking data"),
    ("hpgl", "garbage=20", "unexpected data"),
    ("hpgl", "disconnect=300", "disconnected"),
    ("gpgl", "silence=20", "did not answer ESC ENQ"),
    ("gpgl", "garbage=20", "unexpected data"),
    ("gpgl", "disconnect=300", "disconnected"),
    ("gpgl", "unload=40", "no media loaded"),
    ("gpgl", "stall=40", "has been busy for .* more than the work it was sent takes"),
    ("hpgl", "stall=40", "stopped working through its buffer|stopped taking data"),
])
def test_plotter_faults_end_in_a_clear_message(fold, kind, query, words, monkeypatch):
    """Each fault ends the run in one line, and its resume line leaves nothing out. (A stalled
    cutter is given BUSY_FACTOR 0.05 here, not 3, so the test does not wait for minutes.)"""
    monkeypatch.setattr(plotter_stream, "BUSY_FACTOR", 0.05)
    m = with_flow(HPGL, "xonxoff", buffer=128) if kind == "hpgl" else GRAPHTEC
    job = plan(load_pattern(fold), m, sides="one")
    program = hpgl_commands(job, m, 0) if kind == "hpgl" else gpgl_commands(job, m, 0)
    s, dev = open_session(kind, m, query)
    s.prepare()
    with pytest.raises(StreamFault, match=words) as info:
        s.run(program)
    assert 1 <= info.value.resume_line <= info.value.total
    dev.finish()
    if kind == "hpgl" and not dev.silent and "disconnect" not in query and "stall" not in query:
        # ESC.K then PU: buffer discarded, tool up (a stalled one's full buffer holds its CTS
        # low, so they stay in the line behind the data, as on a real port)
        assert not dev.down and not dev.buffer
    # resuming where it says leaves nothing planned out
    s2, dev2 = open_session(kind, m)
    s2.prepare()
    s2.run(program, first=info.value.resume_line - 1)
    dev2.finish()
    done = device_segments(dev.segments + dev2.segments)
    assert same_geometry(job_segments(job.sides[0]), done, m.resolution)[0] <= m.resolution


@pytest.mark.parametrize("kind, machine", [("hpgl", HPGL), ("gpgl", GRAPHTEC)])
def test_resume_from_a_command_completes_the_plan(fold, kind, machine):
    job = plan(load_pattern(fold), machine, sides="one")
    program = hpgl_commands(job, machine, 0) if kind == "hpgl" else gpgl_commands(job, machine, 0)
    half = len(program) // 2
    s1, dev1 = open_session(kind, machine)
    s1.prepare()
    s1.run(program[:half])
    s2, dev2 = open_session(kind, machine)
    s2.prepare()
    s2.run(program, first=half)
    dev1.finish()
    dev2.finish()
    done = device_segments(dev1.segments + dev2.segments)
    assert max(same_geometry(job_segments(job.sides[0]), done, machine.resolution)) <= machine.resolution
    assert dev2.segments and dev2.segments[0][:2] != (0.0, 0.0)  # moved tool-up to the resume point


@pytest.mark.parametrize("url, protocol, profile", [
    ("sim://grbl?speed=100", "gcode", "grbl-laser"),
    ("sim://hpgl?speed=100", "hpgl", "hp7475a"),
    ("sim://gpgl?speed=100", "gpgl", "silhouette-cameo"),
])
def test_identify_picks_the_profile(url, protocol, profile):
    got, said = identify(url, timeout=0.5)
    assert got == protocol
    assert pick_machine(got, said, url).name == profile


def test_gpgl_command_times_follow_the_pass_speed():
    """A draw of 10 mm at !5 (5 cm/s) takes 0.2 s, a move back home at !1 1 s (plus each
    command's setting time); a command the encoder does not write takes its setting time."""
    program = [b"!5\x03", b"M0,0\x03", b"D200,0\x03", b"!1\x03", b"H\x03", b"XYZ\x03"]
    times = gpgl_stream.command_times(program, per_mm=20.0)
    extra = plotter_stream.COMMAND_TIME
    assert times == pytest.approx([extra, extra, 0.2 + extra, extra, 1.0 + extra, extra])


def test_hpgl_command_times_follow_the_pen_speed():
    """At 40 units/mm: 10 mm at VS5 (5 cm/s) takes 0.2 s, a relative 30 mm pen-up move at VS1 3 s,
    two points in one PD both count; IN sets absolute again; other commands their setting time."""
    program = ["IN;", "VS5;", "PU0,0;", "PD400,0;", "VS1;", "PR;", "PU0,1200;", "IN;", "VS2;",
               "PD0,0,400,0;", "XY;"]
    times = hpgl_stream.command_times(program, per_mm=40.0)
    extra = plotter_stream.COMMAND_TIME
    assert times == pytest.approx([extra, extra, extra, 0.2 + extra, extra, extra, 3.0 + extra, extra,
                                   extra, (math.hypot(10, 30) + 10) / 20 + extra, extra])


def _slow_strokes(kind: str, per_mm: float) -> list[bytes]:
    """500 mm along x at the slowest speed, 40 short strokes up at a fast one (more bytes than
    a 256-byte buffer holds), 500 mm back at the slowest speed, home: HP-GL (VS0.1, 1 mm/s) or
    GP-GL (!1, 10 mm/s; y before x)."""
    def u(v: float) -> int:
        return round(v * per_mm)
    fast = [(500, k) for k in range(1, 41)]
    if kind == "hpgl":
        hpgl = ["IN;", "PA;", "SP1;", "VS0.1;", "PU0,0;", f"PD{u(500)},0;", "VS50;",
                *(f"PD{u(x)},{u(y)};" for x, y in fast), "VS0.1;", f"PD0,{u(40)};", "PU0,0;", "SP0;"]
        return [c.encode() for c in hpgl]
    gpgl = ["!1", "M0,0", f"D0,{u(500)}", "!30", *(f"D{u(y)},{u(x)}" for x, y in fast), "!1", f"D{u(40)},0", "M0,0"]
    return [(c + "\x03").encode() for c in gpgl]


@pytest.mark.parametrize("kind, machine, flow, polling, speed, slow", [
    ("hpgl", HPGL, "xonxoff", False, 400, 1.0), ("hpgl", HPGL, "none", True, 400, 1.0),
    ("gpgl", GRAPHTEC, "rtscts", False, 50, 10.0)], ids=["hpgl-xonxoff", "hpgl-poll", "gpgl-rtscts"])
def test_a_long_slow_stroke_is_no_stall(kind, machine, flow, polling, speed, slow):
    """A stroke that takes longer than the timeout (500 mm at `slow` mm/s: 1.25 s (HP-GL) or 1 s
    (GP-GL) of the test's wall clock at the sim's `speed`, against a 0.5 s timeout) is work, not
    a stall: the buffer staying as it is while the tool moves is no fault, neither while more
    commands wait to go in than the 256-byte buffer holds nor at the end (a stroke as long and
    slow back, the last commands held behind it)."""
    m = with_flow(machine, flow, polling, buffer=256)
    s, dev = open_session(kind, m, speed=speed)
    s.prepare()
    t0 = time.monotonic()
    s.run(_slow_strokes(kind, m.per_mm))
    assert time.monotonic() - t0 > 0.8 * 2 * 500 / slow / speed  # it did wait for the two strokes
    dev.finish()
    assert [tuple(round(v) for v in seg) for seg in dev.segments] == \
        [(0, 0, 500, 0)] + [(500, k - 1, 500, k) for k in range(1, 41)] + [(500, 40, 0, 40)]

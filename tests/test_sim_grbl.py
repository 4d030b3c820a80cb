"""The simulated GRBL 1.1h answers as the firmware does (codes from gnea/grbl's tables)."""

from __future__ import annotations

import re
import time

import pytest
import serial

import origamifab.drivers.sim as sim


def open_grbl(query: str = "", baud: int = 115200):
    name = f"t{time.monotonic_ns()}"
    port = serial.serial_for_url(f"sim://grbl?speed=1000&id={name}&{query}", baudrate=baud, timeout=0.2)
    return port, sim.device(name)


_pending: dict[int, bytes] = {}  # bytes read past the last line returned, per port


def lines_until(port, stop=("ok", "error"), wait: float = 2.0) -> list[str]:
    out = []
    buf = _pending.pop(id(port), b"")
    deadline = time.monotonic() + wait
    while True:
        while b"\n" in buf:
            line, buf = buf.split(b"\n", 1)
            text = line.strip().decode("latin-1")
            if text:
                out.append(text)
                if any(text.startswith(s) for s in stop):
                    _pending[id(port)] = buf
                    return out
        if time.monotonic() >= deadline:
            _pending[id(port)] = buf
            return out
        buf += port.read(port.in_waiting or 1)


def ask(port, text: str) -> list[str]:
    port.write(text.encode() + b"\n")
    return lines_until(port)


def test_banner_build_info_and_settings():
    port, dev = open_grbl("bed=300x200&smax=255")
    assert lines_until(port, stop=("Grbl",)) == ["Grbl 1.1h ['$' for help]"]
    assert ask(port, "$I") == ["[VER:1.1h.20190830:]", "[OPT:V,15,128]", "ok"]
    dump = ask(port, "$$")
    assert dump[-1] == "ok"
    settings = dict(line[1:].split("=") for line in dump[:-1])
    assert float(settings["130"]) == 300 and float(settings["131"]) == 200
    assert float(settings["30"]) == 255 and settings["32"] == "1" and "132" in settings


@pytest.mark.parametrize("line, code", [
    ("G99", 20), ("M7.5", 23), ("M98", 20), ("G1 X", 2), ("G1 X10", 22), ("G0 X1 G1 Y1", 24), ("G0 X1 G17 G18", 21), ("G4", 28),
    ("$99=1", 3), ("$Q", 2), ("$$$", 3), ("$X1", 3), ("G0 " + "X1.000 " * 14, 11), ("G1 X1 X2 F100", 25), ("G2 F100 I1", 26), ("G2 F100 Z1 I1", 32),
])
def test_every_line_answers_the_real_error_code(line, code):
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    assert ask(port, line)[-1] == f"error:{code}"
    assert ask(port, "G0 X1")[-1] == "ok"  # the next line is unaffected


def test_status_report_format_and_feed_hold_resume_reset():
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    reports = []
    for _ in range(12):
        port.write(b"?")
        reports += lines_until(port, stop=("<",))
    # as the firmware: WCO on the first report, overrides on the next, then every 10 when idle
    assert reports[0] == "<Idle|MPos:0.000,0.000,0.000|FS:0,0|WCO:0.000,0.000,0.000>"
    assert reports[1] == "<Idle|MPos:0.000,0.000,0.000|FS:0,0|Ov:100,100,100>"
    assert reports[2] == "<Idle|MPos:0.000,0.000,0.000|FS:0,0>"
    assert "WCO:" in reports[10] and "Ov:" in reports[11]
    assert ask(port, "G1 X300 F60")[-1] == "ok"  # 300 s of virtual motion
    port.write(b"!")
    time.sleep(0.01)
    port.write(b"?")
    report = lines_until(port, stop=("<",))[-1]
    assert re.fullmatch(r"<Hold:[01]\|MPos:[\d.]+,0\.000,0\.000\|FS:\d+,0(\|WCO:[\d.,]+)?(\|Ov:[\d,]+)?>", report)
    x = float(report.split("MPos:")[1].split(",")[0])
    assert 0 < x < 300
    port.write(b"~")
    time.sleep(0.005)
    port.write(b"?")
    assert lines_until(port, stop=("<",))[-1].startswith("<Run|")
    port.write(b"\x18")  # reset while moving: position may be lost
    assert lines_until(port, stop=("Grbl",))[-2:] == ["ALARM:3", "Grbl 1.1h ['$' for help]"]
    assert ask(port, "G0 X1")[-1] == "error:9"
    assert ask(port, "$X")[-2:] == ["[MSG:Caution: Unlocked]", "ok"]


def test_soft_limit_alarm_needs_reset_then_unlock():
    port, dev = open_grbl("bed=100x100")
    lines_until(port, stop=("Grbl",))
    port.write(b"G0 X150\n")
    assert lines_until(port, stop=("[MSG",)) == ["ALARM:2", "[MSG:Reset to continue]"]
    port.write(b"G0 X1\n")
    assert lines_until(port, wait=0.2) == []  # a critical alarm hears nothing but a reset
    port.write(b"\x18")  # as on the firmware, the line that hit the limit is answered now
    assert lines_until(port, stop=("[MSG",)) == ["ok", "Grbl 1.1h ['$' for help]", "[MSG:'$H'|'$X' to unlock]"]
    assert ask(port, "G0 X1")[-1] == "error:9"
    ask(port, "$X")
    assert ask(port, "G0 X1")[-1] == "ok"
    assert dev.alarms == [2]


def test_check_mode_parses_without_moving_and_leaving_resets():
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    assert ask(port, "$C") == ["[MSG:Enabled]", "ok"]
    assert ask(port, "M4 S500")[-1] == "ok"
    assert ask(port, "G1 X50 Y50 F600")[-1] == "ok"
    assert ask(port, "G99")[-1] == "error:20"
    assert ask(port, "$C") == ["[MSG:Disabled]", "ok"]
    assert lines_until(port, stop=("Grbl",))[-1].startswith("Grbl 1.1h")
    dev.finish()
    assert dev.burns == [] and dev.mpos == [0.0, 0.0, 0.0]


def test_laser_mode_records_burns_only_in_feed_moves():
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    for line in ["G21 G90", "M4 S0", "G0 X10 Y10 S0", "G1 X20 Y10 S400 F3000", "G0 X30 Y30", "G1 X30 Y40", "M5"]:
        assert ask(port, line)[-1] == "ok"
    dev.finish()
    assert [b[:4] for b in dev.burns] == [(10, 10, 20, 10), (30, 30, 30, 40)]
    assert dev.rapid_burns == 0 and not dev.laser_firing()


def test_without_laser_mode_m3_burns_during_rapids():
    port, dev = open_grbl("laser=0")
    lines_until(port, stop=("Grbl",))
    for line in ["M3 S500", "G0 X10", "M5"]:
        ask(port, line)
    dev.finish()
    assert dev.rapid_burns == 1


def _held(port, dev):
    """Feed hold, and wait for Hold:0 (the status report's)."""
    port.write(b"!")
    for _ in range(50):
        port.write(b"?")
        if lines_until(port, stop=("<",))[-1].startswith("<Hold:0"):
            return
    raise AssertionError("no Hold:0")


@pytest.mark.parametrize("laser", [0, 1])
def test_a_hold_leaves_the_beam_on_without_laser_mode_until_the_spindle_stop(laser):
    """As the firmware (DISABLE_LASER_DURING_HOLD acts in laser mode only): without $32 the M4
    output stays on while the head stands in a hold; the spindle stop override (0x9E) turns it
    off, ignored before Hold:0, and cycle start turns it on again."""
    port, dev = open_grbl(f"laser={laser}")
    lines_until(port, stop=("Grbl",))
    for line in ["G21 G90", "M4 S500", "G1 X300 F60"]:
        assert ask(port, line)[-1] == "ok"
    assert dev.laser_firing()
    _held(port, dev)
    assert dev.laser_firing() == (laser == 0)
    port.write(b"\x9e")
    port.write(b"?")
    lines_until(port, stop=("<",))
    assert not dev.laser_firing()
    port.write(b"~")
    port.write(b"?")
    assert lines_until(port, stop=("<",))[-1].startswith("<Run|") and dev.laser_firing()


def test_a_hold_with_nothing_planned_holds_and_cycle_start_waits_for_hold_0():
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    port.write(b"!?")
    assert lines_until(port, stop=("<",))[-1].startswith("<Hold:0")  # idle: at once
    port.write(b"~?")
    assert lines_until(port, stop=("<",))[-1].startswith("<Idle")
    assert ask(port, "G1 X300 F600")[-1] == "ok"
    port.write(b"!~?")  # cycle start during Hold:1 (decelerating) is ignored
    assert lines_until(port, stop=("<",))[-1].startswith("<Hold")


def test_every_line_end_is_answered_and_m0_holds_until_cycle_start():
    """CR LF is two line ends (an empty line is answered ok); M0 waits for what is before it,
    holds, and answers once cycle start resumes; M2 ends the program with a message."""
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    port.write(b"G21\r\n")
    assert lines_until(port) == ["ok"] and lines_until(port) == ["ok"]
    assert ask(port, "G1 X5 F600 M4 S100")[-1] == "ok"
    port.write(b"M0\n")
    assert lines_until(port, wait=0.3) == []  # held: no answer yet
    port.write(b"?")
    assert lines_until(port, stop=("<",))[-1].startswith("<Hold:0|MPos:5.000")
    port.write(b"~")
    assert lines_until(port) == ["ok"]
    assert ask(port, "M2")[-2:] == ["[MSG:Pgm End]", "ok"]


def test_status_reports_the_work_position_when_10_says_so():
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    for line in ["G0 X10 Y20", "G92 X0 Y0", "$10=0"]:
        assert ask(port, line)[-1] == "ok"
    dev.finish()
    port.write(b"?")
    assert lines_until(port, stop=("<",))[-1].startswith("<Idle|WPos:0.000,0.000,0.000|")
    assert ask(port, "$10=1")[-1] == "ok"
    port.write(b"?")
    assert lines_until(port, stop=("<",))[-1].startswith("<Idle|MPos:10.000,20.000,0.000|")


def test_a_booting_board_loses_what_comes_before_its_banner():
    port, dev = open_grbl("boot=1500")
    port.write(b"\x18$I\n")  # at once: the bootloader hears neither
    assert lines_until(port, stop=("Grbl",)) == ["Grbl 1.1h ['$' for help]"]
    assert dev.boot_lost == 4 and dev.resets == 0
    assert ask(port, "$I")[-1] == "ok"


def test_naive_sender_overflows_the_receive_buffer():
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    program = "G1 F600\n" + "".join(f"G1 X{i % 50 + 1}.000 Y{i % 7 + 1}.000\n" for i in range(200))
    port.write(program.encode())  # everything at once, as a naive sender does
    time.sleep(0.05)
    dev.finish()
    assert dev.rx_dropped > 0
    assert dev.oks + len(dev.errors) < 201  # lines were lost or mangled


def test_eeprom_write_loses_bytes_sent_behind_it():
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    port.write(b"$120=400\nG0 X5\nG0 X6\n")
    time.sleep(0.05)
    dev.finish()
    assert dev.eeprom_dropped > 0 and dev.settings[120] == 400


def test_wrong_baud_rate_gives_noise():
    port, dev = open_grbl(baud=9600)
    data = port.read(30)
    assert data and b"Grbl" not in data


def test_soft_reset_flushes_what_arrives_before_its_banner():
    port, dev = open_grbl()
    lines_until(port, stop=("Grbl",))
    port.write(b"\x18G0 X5\n")  # no wait for the banner: the line is lost, as on the board
    assert lines_until(port, stop=("Grbl",))[-1].startswith("Grbl 1.1h")
    assert lines_until(port, wait=0.1) == []
    assert dev.reset_flushed == len(b"G0 X5\n") and dev.lines_received == 0


def test_reset_sent_before_the_critical_message_is_forgotten():
    port, dev = open_grbl("bed=100x100&speed=1")  # real time: the 50 ms window is wide enough
    lines_until(port, stop=("Grbl",))
    port.write(b"G0 X150\n")
    assert lines_until(port, stop=("ALARM",)) == ["ALARM:2"]
    port.write(b"\x18")  # too early
    assert lines_until(port, stop=("Grbl",), wait=0.3) == ["[MSG:Reset to continue]"]
    port.write(b"\x18")
    assert lines_until(port, stop=("Grbl",))[-1].startswith("Grbl 1.1h")
    assert dev.resets_ignored == 1

"""A simulated GRBL 1.1h laser controller (URL sim://grbl), modelled on the firmware.

Place in the pipeline: the far end of the `send` stage in tests. It answers the GRBL streamer
(drivers/grbl.py) as a board running Grbl 1.1h does (gnea/grbl doc/markdown/interface.md,
commands.md, settings.md, laser_mode.md):

- a 128-byte serial receive ring (127 usable) filled at the baud rate; bytes arriving when it
  is full are DROPPED and counted (`rx_dropped`). While the line parser is free it moves bytes
  out of the ring into its 80-byte line buffer; it stops while a line waits for room in the
  15-block planner, for a spindle change to sync, or for a dwell.
- exactly one `ok` or `error:N` for every line (every CR or LF ends one: an empty line is answered
  ok), with GRBL's codes; real-time bytes `?` `!` `~` 0x18 0x9E acted on at arrival, never
  buffered; M0 holds once what is before it has run, and its line is answered after `~`.
- a soft reset (0x18, or leaving check mode) flushes what arrives before its banner: a driver
  must wait for the banner before it sends again (`reset_flushed` counts the bytes lost).
- motion in virtual time: each block takes length / feed (G0 at the $110/$111 rate;
  acceleration is not modelled); feed hold stops after a deceleration time (Hold:1, then
  Hold:0; with nothing planned at once), and `~` resumes only from Hold:0; a soft reset while
  moving raises ALARM:3.
- soft limits ($20=1, a build with HOMING_FORCE_SET_ORIGIN: machine travel 0..$130 by 0..$131);
  a target outside is ALARM:2, which needs a reset (one sent before "[MSG:Reset to continue]"
  is forgotten, as on the firmware), then $X or $H.
- laser mode $32: in laser mode the laser fires only in G1/G2/G3 with M3/M4 and S > 0 (M4 off
  when stopped) and never in a hold; without it M3 or M4 with S > 0 fires everywhere, even in G0
  (`rapid_burns` counts) and standing still in a hold, until the spindle stop override (0x9E,
  heard in Hold:0 only) turns it off; cycle start (`~`) turns it back on.
- records what it executed: `burns` are laser-on segments (x0, y0, x1, y1, S) in machine mm.

URL query options: speed (time factor), baud (default 115200), laser=0|1 ($32, default 1),
bed=WxH ($130/$131, default 400x400), smax ($30, default 1000), soft=0|1 (soft limits and
homing enabled, default 1), lock=1 (start locked in alarm, as with homing init lock), boot
(ms a board takes to boot when the port opens, its input lost meanwhile; default 0),
parse_ms (time to parse and plan a line, default 0.2), latency (ms before the host sees a byte,
e.g. USB frames; default 0), id (name in the registry). Not modelled: acceleration, jogging
($J= answers error:3), probing (error:20), the overrides but the spindle stop (accepted, no effect).
Faults: error=K:N (line K answers error:N), alarm=K:N (ALARM:N at line K), garbage=K (noise
bytes before line K's answer), silence=K (the firmware hangs at line K), disconnect=N bytes.
K counts G-code lines (not $ commands) since power-up, from 1.
"""

from __future__ import annotations

import copy
import math
from collections import deque
from dataclasses import dataclass, field
from .gcode_block import Block, BlockError, clean, parse
from .port import SimDevice, float_option, int_option, pair_option

RX_BUFFER_USABLE = 127
PLANNER_BLOCKS = 15
BANNER = "Grbl 1.1h ['$' for help]"
VERSION = "[VER:1.1h.20190830:]"
OPTIONS = "[OPT:V,15,128]"
GARBAGE = bytes([0xFE, 0x7F, 0xA5, 0x12, 0xD3, 0x3F, 0x0D, 0x0A])

DEFAULT_SETTINGS: dict[int, float] = {
    0: 10, 1: 25, 2: 0, 3: 0, 4: 0, 5: 0, 6: 0, 10: 1, 11: 0.010, 12: 0.002, 13: 0,
    20: 0, 21: 0, 22: 0, 23: 0, 24: 25.0, 25: 500.0, 26: 250, 27: 1.0,
    30: 1000, 31: 0, 32: 0,
    100: 80.0, 101: 80.0, 102: 250.0, 110: 6000.0, 111: 6000.0, 112: 500.0,
    120: 500.0, 121: 500.0, 122: 10.0, 130: 400.0, 131: 400.0, 132: 50.0,
}
INTEGER_SETTINGS = {0, 1, 2, 3, 4, 5, 6, 10, 13, 20, 21, 22, 23, 26, 30, 31, 32}
BOOLEAN_SETTINGS = {4, 5, 6, 13, 20, 21, 22, 32}
SETTING_WRITE_TIME = 0.025  # EEPROM write: reception paused (bytes lost)
RESET_TIME = 0.002  # a soft reset re-initialises for this long; input meanwhile is flushed
SPINDLE_STOP = 0x9E  # real-time: toggle the spindle stop override (in Hold:0 only)
CRITICAL_ENTRY = 0.05  # from ALARM:1/2 to [MSG:Reset to continue]; a reset in between is lost


@dataclass
class Motion:
    """One planner block."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]
    duration: float  # s
    rapid: bool
    spindle: int  # 3, 4 or 5 (M-code) at this block
    power: float  # S
    feed: float  # mm/min
    remaining: float = 0.0

    def __post_init__(self) -> None:
        self.remaining = self.duration

    def point(self, fraction: float) -> tuple[float, float, float]:
        return tuple(a + (b - a) * fraction for a, b in zip(self.start, self.end))  # type: ignore


@dataclass
class Modal:
    """The parser's modal state (gc_state)."""

    motion: float = 0
    absolute: bool = True
    inches: bool = False
    feed: float = 0.0
    spindle: int = 5
    power: float = 0.0
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # work coords
    offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # G92 (WCO)


Step = tuple  # ("sync",) ("block", Motion) ("dwell", s) ("apply", fn) ("reply", text) ("home",) ("resumed",)


class GrblDevice(SimDevice):
    """The firmware model."""

    default_baud = 115200

    def __init__(self, options: dict[str, str]):
        super().__init__(options)
        self.settings = dict(DEFAULT_SETTINGS)
        self.settings[32] = int_option(options, "laser", 1)
        self.settings[30] = float_option(options, "smax", 1000.0)
        if int_option(options, "soft", 1):
            self.settings[20] = 1
            self.settings[22] = 1
        bed = options.get("bed", "400x400")
        try:
            w, h = (float(v) for v in bed.lower().split("x"))
        except ValueError:
            from serial import SerialException

            raise SerialException(f"sim option bed={bed!r}: expected WIDTHxHEIGHT in mm") from None
        self.settings[130], self.settings[131] = w, h
        self.parse_time = float_option(options, "parse_ms", 0.2) / 1000.0
        self.latency = float_option(options, "latency", 0.0) / 1000.0
        self.fault_error = pair_option(options, "error")
        self.fault_alarm = pair_option(options, "alarm")
        self.fault_garbage = int_option(options, "garbage", None)
        self.fault_silence = int_option(options, "silence", None)
        self.locked_at_start = bool(int_option(options, "lock", 0))
        self.boot_time = float_option(options, "boot", 0.0) / 1000.0  # ms on the URL
        self.booted_at = 0.0
        self.boot_lost = 0  # bytes sent while it booted
        # machine state
        self.mpos = [0.0, 0.0, 0.0]
        self.state = "Idle"
        self.alarm_code = 0
        self.critical = False
        self.check_mode = False
        self.hold = False
        self.hold_done_at = 0.0
        self.spindle_stop = False  # the spindle stop override (0x9E) holds the output off until `~`
        self.silent = False
        self.spindle_out = 5
        self.power_out = 0.0
        self.planner: deque[Motion] = deque()
        self.exec_since = 0.0
        self.modal = Modal()
        # serial input
        self.rx = bytearray()
        self.line = bytearray()
        self.pending: deque[Step] = deque()
        self.pending_line = ""
        self.busy_until = math.inf  # parse of a complete line ends
        self.wait_until = math.inf  # dwell / homing / EEPROM write ends
        self.eeprom_until = -1.0
        # records
        self.burns: list[tuple[float, float, float, float, float]] = []
        self.rapid_burns = 0
        self.rx_dropped = 0
        self.eeprom_dropped = 0
        self.max_rx_used = 0
        self.gcode_lines = 0
        self.lines_received = 0
        self.oks = 0
        self.errors: list[tuple[int, str, int]] = []  # (gcode line no, text, code)
        self.alarms: list[int] = []
        self.resets = 0
        self.deaf_until = -1.0  # a soft reset is under way until then
        self.ok_after_reset = False  # a soft-limit line is answered when the reset comes
        self.critical_from = -1.0  # a critical alarm hears a reset only from then on
        self.resets_ignored = 0
        self.reset_flushed = 0  # bytes lost to it
        self.report_wco = 0  # reports until WCO: is sent again (first report after a reset has it)
        self.report_ovr = 0  # reports until Ov: is sent again

    # -- power-up and reset ------------------------------------------------------------------
    def on_open(self, t: float) -> None:
        if self.locked_at_start:
            self.state = "Alarm"
            self.alarm_code = 0
        # a board that resets when the port opens (DTR) runs its bootloader first: what comes
        # meanwhile is lost, then it sends its banner
        self.booted_at = t + self.boot_time
        self._banner(self.booted_at)

    def _banner(self, t: float) -> None:
        self._say(f"\r\n{BANNER}\r\n", t)
        if self.state == "Alarm":
            self._say("[MSG:'$H'|'$X' to unlock]\r\n", t)

    def _say(self, text: str | bytes, t: float) -> None:
        if self.silent:
            return
        data = text.encode("ascii") if isinstance(text, str) else text
        self.emit(data, t + self.latency)

    def _soft_reset(self, t: float) -> None:
        moving = bool(self.planner) and (not self.hold or t < self.hold_done_at) or self.state == "Home"
        self._stop_motion(t)
        self.resets += 1
        self.report_wco, self.report_ovr = 0, 0
        self.rx.clear()
        self.line.clear()
        self.pending.clear()
        self.busy_until = self.wait_until = math.inf
        self.check_mode = False
        self.hold = self.spindle_stop = False
        self.critical = False
        self.modal = Modal()
        self.modal.position = list(self.mpos)
        self.spindle_out, self.power_out = 5, 0.0
        if moving:
            self._say("ALARM:3\r\n", t)
            self.alarms.append(3)
            self.state, self.alarm_code = "Alarm", 3
        elif self.state not in ("Alarm",):
            self.state = "Idle"
        self.deaf_until = t + RESET_TIME  # input that arrives while it re-initialises is flushed
        if self.ok_after_reset:
            self.ok_after_reset = False
            self._say("ok\r\n", t)
        self._banner(self.deaf_until)

    def _stop_motion(self, t: float) -> None:
        """Kill the planner at time t, recording the part of the head block already done."""
        if self.planner:
            head = self.planner[0]
            done = head.duration - head.remaining
            if not self.hold:
                done += max(0.0, t - self.exec_since)
            frac = min(done / head.duration, 1.0) if head.duration > 0 else 1.0
            end = head.point(frac)
            self._record(head, end)
            self.mpos = list(end)
        self.planner.clear()

    def _raise_alarm(self, code: int, t: float, critical: bool) -> None:
        self._stop_motion(t)
        self.alarms.append(code)
        self.state, self.alarm_code = "Alarm", code
        self.hold = self.spindle_stop = False
        self.spindle_out, self.power_out = 5, 0.0
        self.pending.clear()
        self.busy_until = self.wait_until = math.inf
        self.rx.clear()
        self.line.clear()
        self._say(f"ALARM:{code}\r\n", t)
        if critical:
            self.critical = True
            # a reset that comes before this message is cleared and forgotten, as on the firmware
            self.critical_from = t + CRITICAL_ENTRY
            self._say("[MSG:Reset to continue]\r\n", self.critical_from)

    # -- bytes from the host -----------------------------------------------------------------
    def receive(self, byte: int, t: float) -> None:
        self.now = max(self.now, t)
        if self.silent:
            return
        if t < self.booted_at:  # the bootloader hears nothing, a reset neither
            self.boot_lost += 1
            return
        if byte == 0x18:
            if self.critical and t < self.critical_from:
                self.resets_ignored += 1
                return
            self._soft_reset(t)
            return
        if t < self.deaf_until:
            self.reset_flushed += 1
            return
        if self.critical:
            return  # only a reset is heard in a critical alarm
        if byte == ord("?"):
            self._say(self.status_report(t) + "\r\n", t)
            return
        if byte == ord("!"):
            if not self.hold and self.state in ("Run", "Idle"):
                self._feed_hold(t)
            return
        if byte == ord("~"):
            if self.hold and t >= self.hold_done_at:  # during Hold:1 it is ignored
                self.hold = self.spindle_stop = False
                self.exec_since = t
                self.state = "Run" if self.planner else "Idle"
            return
        if byte == SPINDLE_STOP:
            if self.hold and t >= self.hold_done_at:
                self.spindle_stop = not self.spindle_stop
            return
        if byte >= 0x80:
            return  # the other override and jog-cancel commands: accepted, not modelled
        if t < self.eeprom_until:
            self.eeprom_dropped += 1
            return
        if self._parser_free() and not self.rx:
            self._take_byte(byte, t)
            return
        if len(self.rx) >= RX_BUFFER_USABLE:
            self.rx_dropped += 1
            return
        self.rx.append(byte)
        self.max_rx_used = max(self.max_rx_used, len(self.rx))

    def _parser_free(self) -> bool:
        return not self.pending and self.busy_until == math.inf and self.wait_until == math.inf

    def _take_byte(self, byte: int, t: float) -> None:
        if byte in (0x0A, 0x0D):  # every line end ends a line: an empty one is answered ok (CR LF: two)
            text = self.line.decode("latin-1")
            self.line.clear()
            self.pending_line = text
            self.busy_until = t + self.parse_time
            return
        if len(self.line) < 255:
            self.line.append(byte)

    def _drain_rx(self, t: float) -> None:
        while self.rx and self._parser_free():
            self._take_byte(self.rx.pop(0), t)

    def _feed_hold(self, t: float) -> None:
        self.hold = True
        self.state = "Hold"
        self.hold_done_at = t  # nothing moving: Hold:0 at once
        if self.planner:
            head = self.planner[0]
            head.remaining = max(head.remaining - max(0.0, t - self.exec_since), 0.0)
            self.hold_done_at = t + head.feed / 60.0 / self.settings[120]

    # -- the clock ---------------------------------------------------------------------------
    def next_event(self) -> float:
        if self.silent:
            return math.inf
        t = min(self.busy_until, self.wait_until)
        if self.planner and not self.hold:
            t = min(t, self.exec_since + self.planner[0].remaining)
        if self.pending and self.busy_until == math.inf and self.wait_until == math.inf:
            if self._step_ready():
                t = min(t, self.now)
        return t

    def run_until(self, t: float) -> None:
        while True:
            nxt = self.next_event()
            if nxt > t:
                break
            self.now = max(self.now, nxt)
            self._process(self.now)
        self.now = max(self.now, t)

    def _process(self, t: float) -> None:
        if self.planner and not self.hold and self.exec_since + self.planner[0].remaining <= t:
            head = self.planner.popleft()
            done_at = self.exec_since + head.remaining
            self._record(head, head.end)
            self.mpos = list(head.end)
            self.exec_since = done_at
            if not self.planner and self.state == "Run":
                self.state = "Check" if self.check_mode else "Idle"
            return
        if self.busy_until <= t:
            self.busy_until = math.inf
            self._evaluate(self.pending_line, t)
            return
        if self.wait_until <= t:
            self.wait_until = math.inf
            if self.state == "Home":
                self.state = "Idle"
                self.mpos = [0.0, 0.0, 0.0]
                self.modal.position = [0.0, 0.0, 0.0]
        self._run_steps(t)
        self._drain_rx(t)

    def _step_ready(self) -> bool:
        kind = self.pending[0][0]
        if kind == "sync":
            return not self.planner
        if kind == "resumed":
            return not self.hold
        if kind == "block":
            return len(self.planner) < PLANNER_BLOCKS
        return True

    def _run_steps(self, t: float) -> None:
        while self.pending and self.wait_until == math.inf and self._step_ready():
            step = self.pending.popleft()
            kind = step[0]
            if kind == "block":
                if not self.planner:
                    self.exec_since = t
                self.planner.append(step[1])
                if not self.hold:
                    self.state = "Run"
            elif kind == "dwell":
                self.wait_until = t + step[1]
            elif kind == "home":
                self.state = "Home"
                self.wait_until = t + 0.5
            elif kind == "apply":
                step[1]()
            elif kind == "reply":
                self._say(step[1], t)
        self._drain_rx(t)

    # -- recording ---------------------------------------------------------------------------
    def _record(self, m: Motion, end: tuple[float, float, float]) -> None:
        firing = m.spindle in (3, 4) and m.power > 0
        if not firing:
            return
        if m.rapid:
            if not self.settings[32]:
                self.rapid_burns += 1
                self.burns.append((m.start[0], m.start[1], end[0], end[1], m.power))
            return
        if (end[0], end[1]) != (m.start[0], m.start[1]):
            self.burns.append((m.start[0], m.start[1], end[0], end[1], m.power))

    def laser_firing(self) -> bool:
        """Is the beam on right now? In laser mode M4 only while moving, and never in a hold;
        without laser mode whenever the spindle output is on (a hold too, unless the spindle stop
        override holds it off); never in an alarm."""
        if self.silent or self.state == "Alarm":
            return False
        laser_mode = bool(self.settings[32])
        if self.hold:
            return not laser_mode and not self.spindle_stop and self.spindle_out in (3, 4) and self.power_out > 0
        if self.planner:
            head = self.planner[0]
            if head.spindle in (3, 4) and head.power > 0 and (not head.rapid or not laser_mode):
                return True
        return self.spindle_out in ((3,) if laser_mode else (3, 4)) and self.power_out > 0

    # -- status ------------------------------------------------------------------------------
    def position(self, t: float) -> list[float]:
        if not self.planner:
            return list(self.mpos)
        head = self.planner[0]
        done = head.duration - head.remaining
        if not self.hold:
            done += max(0.0, t - self.exec_since)
        return list(head.point(min(done / head.duration, 1.0) if head.duration else 1.0))

    def status_report(self, t: float) -> str:
        if self.hold:
            state = "Hold:0" if t >= self.hold_done_at else "Hold:1"
        elif self.state == "Run" and not self.planner:
            state = "Check" if self.check_mode else "Idle"
        else:
            state = "Check" if self.check_mode and self.state != "Alarm" else self.state
        pos = self.position(t)
        feed = self.planner[0].feed if self.planner and not self.hold else 0
        power = self.planner[0].power if self.planner else self.power_out
        if int(self.settings[10]) & 1:
            fields = [state, "MPos:" + ",".join(f"{v:.3f}" for v in pos)]
        else:  # $10 bit 0 clear: work position (machine position less the work offset)
            fields = [state, "WPos:" + ",".join(f"{v - o:.3f}" for v, o in zip(pos, self.modal.offset))]
        if int(self.settings[10]) & 2:
            fields.append(f"Bf:{PLANNER_BLOCKS - len(self.planner)},{RX_BUFFER_USABLE - len(self.rx)}")
        fields.append(f"FS:{feed:.0f},{power:.0f}")
        busy = bool(self.planner) or self.state == "Home"
        # WCO: on the first report after a reset, then every 10 (idle) or 30 (busy) reports;
        # Ov: on the report after a WCO, then every 10 or 20; A: with the overrides when on
        if self.report_wco > 0:
            self.report_wco -= 1
        else:
            self.report_wco = 29 if busy else 9
            if self.report_ovr == 0:
                self.report_ovr = 1
            fields.append("WCO:" + ",".join(f"{v:.3f}" for v in self.modal.offset))
        if self.report_ovr > 0:
            self.report_ovr -= 1
        else:
            self.report_ovr = 19 if busy else 9
            fields.append("Ov:100,100,100")
            if self.spindle_out in (3, 4):
                fields.append("A:S" if self.spindle_out == 3 else "A:C")
        return "<" + "|".join(fields) + ">"

    # -- lines -------------------------------------------------------------------------------
    def _evaluate(self, raw: str, t: float) -> None:
        self.lines_received += 1
        text, overflow = clean(raw)
        if not text:
            self.pending.append(("reply", "ok\r\n"))
            self.oks += 1
            self._run_steps(t)
            return
        if not text.startswith("$"):
            self.gcode_lines += 1
            k = self.gcode_lines
            if self.fault_silence is not None and k >= self.fault_silence:
                self.silent = True
                self._stop_motion(t)
                return
            if self.fault_garbage == k:
                self._say(GARBAGE, t)
            if self.fault_alarm and self.fault_alarm[0] == k:
                code = self.fault_alarm[1] or 1
                self._raise_alarm(code, t, critical=code in (1, 2))
                return
            if self.fault_error and self.fault_error[0] == k:
                self._error(self.fault_error[1] or 20, text, t)
                return
        if overflow:
            self._error(11, text, t)
            return
        try:
            if text.startswith("$"):
                steps = self._system_command(text, t)
            else:
                if self.state == "Alarm":
                    raise BlockError(9)
                steps = self._gcode(parse(text), t)
        except BlockError as exc:
            self._error(exc.code, text, t)
            return
        if steps is None:
            return  # an alarm was raised
        self.oks += 1
        if steps and steps[-1][0] == "noack":
            self.pending.extend(steps[:-1])  # the step list sends its own ok
        else:
            self.pending.extend(steps)
            self.pending.append(("reply", "ok\r\n"))
        self._run_steps(t)

    def _error(self, code: int, text: str, t: float) -> None:
        self.errors.append((self.gcode_lines, text, code))
        self.pending.append(("reply", f"error:{code}\r\n"))
        self._run_steps(t)

    def _system_command(self, text: str, t: float) -> list[Step]:
        cmd = text[1:]
        idle = self.state in ("Idle", "Alarm") and not self.planner and not self.hold
        if cmd == "":
            return [("reply", "[HLP:$$ $# $G $I $N $x=val $Nx=line $J=line $SLP $C $X $H ~ ! ? ctrl-x]\r\n")]
        if cmd[:1] in ("$", "G", "C", "X") and len(cmd) > 1 and not cmd[0].isdigit():
            raise BlockError(3)  # these take nothing after the letter
        if cmd[:1] in ("#", "H", "I", "N", "S", "R", "J") and not idle:
            raise BlockError(8)  # only when idle (or in an alarm)
        if cmd[:1] == "J":
            raise BlockError(3)  # jogging ($J=) is not modelled
        if cmd == "$":
            if self.planner or self.hold:
                raise BlockError(8)  # blocked during a cycle: it takes too long to print
            lines = []
            for k in sorted(self.settings):
                v = self.settings[k]
                lines.append(f"${k}={int(v)}" if k in INTEGER_SETTINGS else f"${k}={v:.3f}")
            return [("reply", "\r\n".join(lines) + "\r\n")]
        if cmd == "I":
            return [("reply", f"{VERSION}\r\n{OPTIONS}\r\n")]
        if cmd == "G":
            m = self.modal
            return [("reply", f"[GC:G{int(m.motion)} G54 G17 {'G20' if m.inches else 'G21'} "
                              f"{'G90' if m.absolute else 'G91'} G94 M{m.spindle} M9 T0 "
                              f"F{m.feed:g} S{m.power:g}]\r\n")]
        if cmd == "#":
            off = ",".join(f"{v:.3f}" for v in self.modal.offset)
            return [("reply", f"[G54:0.000,0.000,0.000]\r\n[G92:{off}]\r\n[TLO:0.000]\r\n[PRB:0.000,0.000,0.000:0]\r\n")]
        if cmd == "C":
            if self.check_mode:
                # leaving check mode soft-resets after the ok
                def leave() -> None:
                    self._soft_reset(self.now)
                return [("reply", "[MSG:Disabled]\r\n"), ("reply", "ok\r\n"), ("apply", leave), ("noack",)]
            if self.state != "Idle" or self.planner:
                raise BlockError(8)
            self.check_mode = True
            self.state = "Check"
            return [("reply", "[MSG:Enabled]\r\n")]
        if cmd == "X":
            if self.state == "Alarm":
                self.state = "Idle"
                self.alarm_code = 0
                return [("reply", "[MSG:Caution: Unlocked]\r\n")]
            return []
        if cmd == "H":
            if not self.settings[22]:
                raise BlockError(5)
            if not idle:
                raise BlockError(8)
            self.alarm_code = 0
            return [("home",)]
        if not cmd[0].isdigit():
            raise BlockError(2)  # GRBL reads a setting number here
        if "=" in cmd:
            key, _, value = cmd.partition("=")
            try:
                k = int(key)
            except ValueError:
                raise BlockError(3) from None
            if k not in self.settings:
                raise BlockError(3)
            try:
                v = float(value)
            except ValueError:
                raise BlockError(2) from None
            if v < 0:
                raise BlockError(4)
            if not idle:
                raise BlockError(8)
            if k in BOOLEAN_SETTINGS and v not in (0, 1):
                raise BlockError(3)
            if k == 20 and v and not self.settings[22]:
                raise BlockError(10)
            self.settings[k] = int(v) if k in INTEGER_SETTINGS else v
            self.eeprom_until = t + SETTING_WRITE_TIME
            return [("dwell", SETTING_WRITE_TIME)]
        raise BlockError(3)

    def _gcode(self, block: Block, t: float) -> list[Step] | None:
        m = copy.deepcopy(self.modal)  # committed only if the whole block is valid
        steps: list[Step] = []
        words = block.words
        for code in block.g:
            if code in (20, 21):
                m.inches = code == 20
            elif code in (90, 91):
                m.absolute = code == 90
        scale = 25.4 if m.inches else 1.0
        if "F" in words:
            m.feed = words["F"] * scale
        if "S" in words:
            m.power = words["S"]
        spindle_change = [c for c in block.m if c in (3, 4, 5)]
        if spindle_change and spindle_change[0] != m.spindle:
            new = spindle_change[0]
            m.spindle = new
            power = m.power

            def apply_spindle(new: int = new, power: float = power) -> None:
                if not self.check_mode:
                    self.spindle_out, self.power_out = new, power
            steps += [("sync",), ("apply", apply_spindle)]
        elif "S" in words and m.spindle in (3, 4) and m.power != self.modal.power and not (
                self.settings[32] and (block.motion() or m.motion) in (1, 2, 3) and any(a in words for a in "XYZ")):
            # an S change with the spindle on: synced and set at once (the motion stops: burnt
            # dots), except in laser mode where a feed move carries its own power
            def apply_power(power: float = m.power) -> None:
                if not self.check_mode:
                    self.power_out = power
            steps += [("sync",), ("apply", apply_power)]
        if 4 in block.g:
            if "P" not in words:
                raise BlockError(28)
            steps += [("sync",), ("dwell", words["P"])]
        if 92 in block.g:
            axes = [a for a in "XYZ" if a in words]
            if not axes:
                raise BlockError(26)
            for i, a in enumerate("XYZ"):
                if a in words:
                    machine = m.position[i] + m.offset[i]
                    m.offset[i] = machine - words[a] * scale
                    m.position[i] = words[a] * scale

            def offset_changed() -> None:  # the next report carries the new WCO, as the firmware's
                self.report_wco = 0
            self.modal = m
            return steps + [("sync",), ("apply", offset_changed)]
        motion = block.motion()
        if motion is not None:
            m.motion = motion
        axes = {a: words[a] * scale for a in "XYZ" if a in words}
        if 53 in block.g:
            target_work = [axes.get(a, m.position[i] + m.offset[i]) - m.offset[i] for i, a in enumerate("XYZ")]
        elif m.absolute:
            target_work = [axes.get(a, m.position[i]) for i, a in enumerate("XYZ")]
        else:
            target_work = [m.position[i] + axes.get(a, 0.0) for i, a in enumerate("XYZ")]
        if motion in (1, 2, 3) and m.feed <= 0:
            raise BlockError(22)
        if motion in (2, 3) and not axes:
            raise BlockError(26)
        if motion in (2, 3) and "X" not in axes and "Y" not in axes:
            raise BlockError(32)
        if not axes:
            if any(k in words for k in "IJR"):
                raise BlockError(36)
        else:
            if m.motion == 80:
                raise BlockError(31)
            if m.motion in (1, 2, 3) and m.feed <= 0:
                raise BlockError(22)
            if m.motion in (38.2, 38.3, 38.4, 38.5):
                raise BlockError(20)  # probing is not modelled
            points = self._path(m.motion, list(m.position), target_work, words, scale)
            start_machine = [p + o for p, o in zip(m.position, m.offset)]
            for p in points:
                machine = [p[i] + m.offset[i] for i in range(3)]
                if self.settings[20] and self._outside(machine):
                    self._raise_alarm(2, t, critical=True)
                    self.ok_after_reset = True  # the line finishes (ok) once the reset ends the alarm loop
                    return None
            m.position = list(target_work)
            if not self.check_mode:
                prev = start_machine
                rapid = m.motion == 0
                rate = min(self.settings[110], self.settings[111]) if rapid else m.feed
                for p in points:
                    machine = tuple(p[i] + m.offset[i] for i in range(3))
                    length = math.dist(prev, machine)
                    if length > 1e-9:
                        steps.append(("block", Motion(tuple(prev), machine, length / (rate / 60.0), rapid,
                                                      m.spindle, m.power, rate)))
                    prev = list(machine)
        if 0 in block.m and not self.check_mode:  # program pause: a feed hold once all before it has run
            steps += [("sync",), ("apply", lambda: self._feed_hold(self.now)), ("resumed",)]
        if any(c in (2, 30) for c in block.m):
            def end_program() -> None:
                self.spindle_out, self.power_out = 5, 0.0
            m.spindle, m.absolute, m.motion = 5, True, 1
            steps += [("sync",), ("apply", end_program), ("reply", "[MSG:Pgm End]\r\n")]
        self.modal = m
        return steps

    def _outside(self, machine: list[float]) -> bool:
        eps = 1e-6
        return not (-eps <= machine[0] <= self.settings[130] + eps
                    and -eps <= machine[1] <= self.settings[131] + eps
                    and abs(machine[2]) <= self.settings[132] + eps)

    def _path(self, motion: float, start: list[float], end: list[float], words: dict, scale: float) -> list[list[float]]:
        if motion not in (2, 3):
            return [end]
        if "R" in words:
            r = words["R"] * scale
            dx, dy = end[0] - start[0], end[1] - start[1]
            d = math.hypot(dx, dy)
            if d == 0 or abs(r) < d / 2 - 1e-9:
                raise BlockError(33)
            h = math.sqrt(max(r * r - d * d / 4, 0.0))
            sign = -1 if (motion == 2) == (r > 0) else 1
            cx = start[0] + dx / 2 - sign * h * dy / d
            cy = start[1] + dy / 2 + sign * h * dx / d
        else:
            if "I" not in words and "J" not in words:
                raise BlockError(35)
            cx = start[0] + words.get("I", 0.0) * scale
            cy = start[1] + words.get("J", 0.0) * scale
            r0 = math.hypot(start[0] - cx, start[1] - cy)
            r1 = math.hypot(end[0] - cx, end[1] - cy)
            if abs(r0 - r1) > 0.005 and abs(r0 - r1) > 0.001 * r0:
                raise BlockError(33)
        r = math.hypot(start[0] - cx, start[1] - cy)
        a0 = math.atan2(start[1] - cy, start[0] - cx)
        a1 = math.atan2(end[1] - cy, end[0] - cx)
        sweep = a1 - a0
        if motion == 2 and sweep >= -1e-12:
            sweep -= 2 * math.pi
        if motion == 3 and sweep <= 1e-12:
            sweep += 2 * math.pi
        tol = self.settings[12]
        n = max(1, int(abs(sweep) * r / math.sqrt(tol * (2 * r - tol))) if r > tol else 1)
        pts = []
        for i in range(1, n):
            a = a0 + sweep * i / n
            pts.append([cx + r * math.cos(a), cy + r * math.sin(a), start[2] + (end[2] - start[2]) * i / n])
        pts.append(end)
        return pts

    def is_laser_off(self) -> bool:
        """No beam now and none programmed to come on: spindle off (M5 or reset) or nothing queued."""
        return not self.laser_firing() and (self.modal.spindle == 5 or (not self.planner and not self.pending))


def make_device(options: dict[str, str]) -> GrblDevice:
    return GrblDevice(options)


"""Stream G-code to a GRBL 1.1 controller: reset, settings, check mode, character counting, faults.

Place in the pipeline: the `send` stage for GRBL lasers. The G-code itself comes from the encoder
(drivers/gcode.py); this module only talks to the controller (gnea/grbl
doc/markdown/interface.md):

- `reset` sends a soft reset and waits for the banner; `settings` reads `$$`.
- `stream` keeps the bytes of lines sent but not yet answered <= 127 (character counting: the
  receive buffer is 128 bytes and drops what overflows). Only `ok` and `error:N` answer a line;
  status reports `<...>`, `[MSG:...]`, `ALARM:N` and the banner are pushed and answer nothing.
  It polls `?` for state and position and calls a progress callback.
- `error:N` or `ALARM:N` stops the job: feed hold, soft reset (GRBL's reset turns the laser
  off), and a StreamFault naming the line, its text, the code and its meaning, and the line to
  resume from. Ctrl-C is a feed hold; `on_interrupt` decides to resume or abort.
- `command` is send-response (one line, wait for its answer), required for `$` setting writes
  (GRBL stops receiving while it writes EEPROM).
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field
from typing import Callable

import serial

from ..errors import DeviceError, StreamFault
from .gcode_track import RESUME_WINDOW, line_at, strip_line
from .grbl_codes import alarm_meaning, error_meaning
from .progress import Progress, ProgressCallback
from .serial_io import DeviceIO

RX_BUFFER_SIZE = 128
SOFT_RESET = b"\x18"
SPINDLE_STOP = b"\x9e"  # real-time: the spindle stop override, heard in Hold:0; cycle start undoes it


class CommandError(DeviceError):
    """A send-response command answered error:N."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


@dataclass
class Status:
    state: str = ""
    mpos: tuple[float, float, float] | None = None
    wco: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def work_xy(self) -> tuple[float, float] | None:
        if self.mpos is None:
            return None
        return (self.mpos[0] - self.wco[0], self.mpos[1] - self.wco[1])


def classify(text: str) -> str:
    """The kind of a line GRBL sent: ok, error, alarm, status, message, banner, startup, setting, garbage."""
    if any(not (" " <= c <= "~") for c in text):
        return "garbage"
    if text == "ok":
        return "ok"
    if text.startswith("error:") and text[6:].isdigit():
        return "error"
    if text.startswith("ALARM:") and text[6:].isdigit():
        return "alarm"
    if text.startswith("<") and text.endswith(">"):
        return "status"
    if text.startswith("[") and text.endswith("]"):
        return "message"
    if text.startswith("Grbl ") or text.startswith("GrblHAL "):
        return "banner"
    if text.startswith(">") and text.endswith(":ok"):
        return "startup"
    if text.startswith("$") and "=" in text:
        return "setting"
    return "garbage"


def parse_status(text: str, previous: Status) -> Status:
    fields = text[1:-1].split("|")
    st = Status(state=fields[0], mpos=previous.mpos, wco=previous.wco)
    wpos = None
    for f in fields[1:]:
        key, _, value = f.partition(":")
        try:
            nums = tuple(float(v) for v in value.split(","))
        except ValueError:
            continue
        if key == "MPos" and len(nums) >= 2:
            st.mpos = (nums + (0.0,))[:3]  # type: ignore[assignment]
        elif key == "WPos" and len(nums) >= 2:
            wpos = (nums + (0.0,))[:3]
        elif key == "WCO" and len(nums) >= 2:
            st.wco = (nums + (0.0,))[:3]  # type: ignore[assignment]
    if wpos is not None:
        st.mpos = tuple(w + o for w, o in zip(wpos, st.wco))  # type: ignore[assignment]
    return st


@dataclass
class StreamStats:
    """What a stream did: lines answered, bytes written, wall time."""

    lines: int = 0
    bytes: int = 0
    seconds: float = 0.0
    errors: list[tuple[int, str, int]] = field(default_factory=list)  # (line 1-based, text, code)


Interrupt = Callable[[Status], str]  # returns "resume" or "abort"


class Grbl:
    """A connection to a GRBL controller on an open pyserial port."""

    def __init__(self, port: serial.SerialBase, *, name: str = "GRBL", timeout: float = 5.0,
                 poll: float = 0.2):
        self.io = DeviceIO(port, name)
        self.name = name
        self.timeout = timeout
        self.poll = poll
        self.status_now = Status()
        self.banner = ""
        self.messages: list[str] = []
        self._backlog: deque[tuple[str, str]] = deque()  # answers read while waiting for a status

    # -- answers -----------------------------------------------------------------------------
    def _read(self, wait: float) -> tuple[str, str] | None:
        text = self.io.readline(wait)
        if text is None:
            return None
        kind = classify(text.strip())
        text = text.strip()
        if kind == "status":
            self.status_now = parse_status(text, self.status_now)
        elif kind == "message":
            self.messages.append(text)
        elif kind == "banner":
            self.banner = text
        return kind, text

    def _silent(self, what: str) -> DeviceError:
        return DeviceError(f"{self.name} stopped answering ({what}; nothing received for "
                           f"{self.timeout:g} s); check the cable and power, then run again")

    def _garbage(self, text: str) -> DeviceError:
        shown = text.encode("latin-1").hex(" ") if any(not (" " <= c <= "~") for c in text) else repr(text)
        return DeviceError(f"{self.name} sent something that is not GRBL ({shown}); check the baud "
                           f"rate in the machine profile (GRBL uses 115200) and the cable")

    # -- basic operations --------------------------------------------------------------------
    def reset(self) -> str:
        """Soft reset and wait for the banner; returns it ('Grbl 1.1h ['$' for help]')."""
        self.io.discard_input()
        self._backlog.clear()
        self.banner = ""
        deadline = time.monotonic() + self.timeout
        again = 0.0
        while (now := time.monotonic()) < deadline:
            if now >= again:
                # again each second: GRBL forgets a reset that comes while it enters a critical
                # alarm (between ALARM:1/2 and [MSG:Reset to continue]), and a booting board too
                self.io.write(SOFT_RESET)
                again = now + 1.0
            got = self._read(max(min(again, deadline) - now, 0.0))
            if got and got[0] == "banner":
                # a board that resets when the port opens sends its own banner first: ours may
                # follow; GRBL flushes its input when the reset takes effect, so wait for quiet
                banner = got[1]
                while (more := self._read(0.3)) is not None:
                    if more[0] == "banner":
                        banner = more[1]
                return banner
        raise DeviceError(f"no GRBL banner within {self.timeout:g} s after a reset on {self.name}; "
                          f"check the port, the baud rate (115200 for GRBL) and that the controller "
                          f"runs GRBL")

    def status(self) -> Status:
        """Ask `?` and wait for the report (asking again every 0.5 s: GRBL may drop a `?`)."""
        deadline = time.monotonic() + self.timeout
        ask = 0.0
        while (now := time.monotonic()) < deadline:
            if now >= ask:
                self.io.write(b"?")
                ask = now + 0.5
            got = self._read(max(min(ask, deadline) - now, 0.0))
            if got is None:
                continue
            kind, text = got
            if kind == "status":
                return self.status_now
            if kind in ("ok", "error", "alarm", "garbage"):
                self._backlog.append((kind, text))  # the stream reads them in order
        raise self._silent("no status report")

    def command(self, line: str, wait: float | None = None) -> list[str]:
        """Send-response: send one line, wait for its ok; returns the lines it printed before."""
        self.io.write(line.strip().encode("ascii") + b"\n")
        printed: list[str] = []
        deadline = time.monotonic() + (wait if wait is not None else self.timeout)
        while True:
            left = deadline - time.monotonic()
            got = self._read(max(left, 0.0)) if left > 0 else None
            if got is None:
                raise self._silent(f"no answer to {line.strip()!r}")
            kind, text = got
            if kind == "ok":
                return printed
            if kind == "error":
                code = int(text[6:])
                raise CommandError(f"{self.name} refused {line.strip()!r}: error:{code} "
                                   f"({error_meaning(code)})", code)
            if kind == "alarm":
                code = int(text[6:])
                raise DeviceError(f"{self.name} raised ALARM:{code} ({alarm_meaning(code)}) "
                                  f"on {line.strip()!r}")
            if kind == "garbage":
                raise self._garbage(text)
            if kind in ("setting", "message", "startup"):
                printed.append(text)

    def settings(self) -> dict[int, float]:
        """`$$`: every setting as a number."""
        out: dict[int, float] = {}
        for text in self.command("$$"):
            if text.startswith("$") and "=" in text:
                key, _, value = text[1:].partition("=")
                try:
                    out[int(key)] = float(value)
                except ValueError:
                    continue
        return out

    def wait_idle(self, what: str = "finishing the moves") -> Status:
        """Poll until the planner has drained (Idle)."""
        while True:
            st = self.status()
            if st.state.startswith(("Idle", "Check")):
                return st
            if st.state.startswith("Alarm"):
                raise DeviceError(f"{self.name} went into alarm while {what}")
            time.sleep(self.poll)

    # -- stopping ----------------------------------------------------------------------------
    def hold(self) -> Status | None:
        """Feed hold and wait until motion has stopped, then the spindle stop override: in laser
        mode GRBL turns the laser off in a hold by itself, without it ($32=0, --ignore-laser-mode)
        the beam stays on where the head stands until the override turns it off (cycle start, `~`,
        turns it back on)."""
        try:
            self.io.write(b"!")
            deadline = time.monotonic() + self.timeout
            while time.monotonic() < deadline:
                st = self.status()
                if st.state == "Hold:0":
                    self.io.write(SPINDLE_STOP)
                    return self.status()  # answered after the override is applied: the output is off
                if st.state in ("Hold:0", "Idle", "Check") or st.state.startswith(("Alarm", "Door")):
                    return st
                time.sleep(0.02)
        except DeviceError:
            return None
        return None

    def stop(self, hold: bool = True) -> Status | None:
        """Stop now with the laser off: feed hold until still, then soft reset (M5, planner flushed).

        Returns the status after the reset (its position is where the machine stopped), or None.
        hold=False after an alarm: motion has stopped already (and a critical alarm answers no `?`).
        Best effort: a device that is gone is left as it is (the caller reports the first fault)."""
        st = self.hold() if hold else None
        try:
            self.reset()
            return self.status()  # where it stopped: GRBL keeps the position through a reset
        except DeviceError:
            return st

    # -- streaming ---------------------------------------------------------------------------
    def stream(self, lines: list[str], *, first: int = 0, side: str = "A",
               progress: ProgressCallback | None = None, on_interrupt: Interrupt | None = None,
               check: bool = False) -> StreamStats:
        """Character-counting stream of lines[first:]; returns when every line is answered.

        With check=True (the controller in $C mode) errors are collected, not fatal."""
        run = _Run(self, lines, first, side, progress, on_interrupt, check)
        try:
            while run.k < len(run.todo) or run.sent:
                try:
                    run.step()
                except KeyboardInterrupt:
                    run.interrupted()
        except StreamFault:
            raise
        except DeviceError as exc:  # the port itself failed: nothing more can be sent, not even a reset
            held = ("; GRBL runs on through the moves it has taken in (up to 15, with the laser on): "
                    "switch the machine off now if it is still moving" if run.sent else "")
            raise run.fault(f"{exc}{held}", "connection lost", run.done, stop=False) from None
        run.done = run.total  # lines after the last one sent are comments or blank
        run.report()
        run.stats.seconds = time.monotonic() - run.t0
        return run.stats

    def stream_send_response(self, lines: list[str], *, progress: ProgressCallback | None = None,
                             side: str = "A") -> StreamStats:
        """The slow, simple protocol: one line, wait for ok, next (for $ writes and comparison)."""
        stats = StreamStats()
        t0 = time.monotonic()
        total = len(lines)
        for i, line in enumerate(lines):
            text = strip_line(line)
            if not text:
                continue
            try:
                self.command(text)
            except CommandError as exc:
                self.stop()
                raise StreamFault(f"{exc} at line {i + 1} of {total}", said=f"error:{exc.code}",
                                  resume_line=i + 1, done=i, total=total) from None
            stats.lines += 1
            stats.bytes += len(text) + 1
            if progress is not None:
                progress(Progress(side=side, done=i + 1, total=total, elapsed=time.monotonic() - t0))
        stats.seconds = time.monotonic() - t0
        return stats

    def check(self, lines: list[str]) -> list[tuple[int, str, int]]:
        """Run the program in check mode ($C: parsed, nothing moves); returns its errors.

        Leaving check mode soft-resets GRBL; this waits for the banner."""
        self.command("$C")
        try:
            stats = self.stream(lines, check=True, side="check")
        except StreamFault as exc:
            raise StreamFault(f"check mode: {exc}", said=exc.said, resume_line=exc.resume_line,
                              done=exc.done, total=exc.total) from None
        self.command("$C")
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            got = self._read(deadline - time.monotonic())
            if got and got[0] == "banner":
                break
        return stats.errors


class _Run:
    """One character-counting stream: what is sent, what is answered, what to do with each answer."""

    def __init__(self, grbl: Grbl, lines: list[str], first: int, side: str,
                 progress: ProgressCallback | None, on_interrupt: Interrupt | None, check: bool):
        self.g = grbl
        self.lines = lines
        self.prepared = [strip_line(line) for line in lines]
        self.total = len(lines)
        for i, text in enumerate(self.prepared):
            if len(text) >= 80:
                raise DeviceError(f"line {i + 1} has {len(text)} characters; GRBL takes at most 79: "
                                  f"{text[:40]}...")
        self.todo = [i for i in range(first, self.total) if self.prepared[i]]
        self.side, self.progress, self.on_interrupt, self.check = side, progress, on_interrupt, check
        self.stats = StreamStats()
        self.sent: deque[tuple[int, int]] = deque()  # (line index, bytes) sent, not yet answered
        self.inflight = 0  # their bytes: kept <= RX_BUFFER_SIZE - 1
        self.k = 0  # next entry of todo to send
        self.done = first  # lines[:done] are answered
        self.t0 = time.monotonic()
        self.next_poll = self.t0
        grbl.io.last_rx = self.t0

    def oldest(self) -> int:
        """Index of the first line not yet answered."""
        return self.sent[0][0] if self.sent else self.done

    def report(self) -> None:
        if self.progress is not None:
            st = self.g.status_now
            self.progress(Progress(side=self.side, done=self.done, total=self.total,
                                   elapsed=time.monotonic() - self.t0, state=st.state, position=st.work_xy))

    def fault(self, message: str, said: str, line_index: int, stop: bool = True,
              hold: bool = True) -> StreamFault:
        """Stop the machine (laser off) and say where to resume: the line it was on when it stopped
        (GRBL answers a line when it enters the planner, up to 15 moves before it runs)."""
        st = (self.g.stop(hold) if stop else None) or self.g.status_now  # else the last report: stale, so earlier
        resume = line_index
        if st is not None and st.work_xy is not None:
            # GRBL goes on after an error:N, so the machine may be past the line that failed
            newest = self.sent[-1][0] if self.sent else max(self.done - 1, 0)
            first = max(line_index - RESUME_WINDOW, 0)
            resume = min(line_at(self.lines, st.work_xy, newest, first), line_index)
        return StreamFault(message, said=said, resume_line=resume + 1, done=self.done, total=self.total)

    def fill(self) -> None:
        while self.k < len(self.todo):
            i = self.todo[self.k]
            data = self.prepared[i].encode("ascii", "replace") + b"\n"
            if self.inflight + len(data) > RX_BUFFER_SIZE - 1:
                return
            self.g.io.write(data)
            self.sent.append((i, len(data)))
            self.inflight += len(data)
            self.stats.bytes += len(data)
            self.k += 1

    def step(self) -> None:
        """Send what fits, poll the status when due, handle one answer."""
        g = self.g
        self.fill()
        now = time.monotonic()
        if now >= self.next_poll:
            g.io.write(b"?")
            self.next_poll = now + g.poll
        got = g._backlog.popleft() if g._backlog else g._read(max(min(0.05, self.next_poll - now), 0.0))
        if got is None:
            if time.monotonic() - g.io.last_rx > g.timeout:
                at = self.oldest()
                raise self.fault(str(g._silent(f"at line {at + 1} of {self.total}")), "nothing", at)
            return
        kind, text = got
        where = f"near line {self.oldest() + 1} of {self.total}"
        if kind in ("ok", "error"):
            self.answer(kind, text)
        elif kind == "alarm":
            code = int(text[6:])
            raise self.fault(f"{g.name} raised ALARM:{code} ({alarm_meaning(code)}) {where}", text, self.oldest(),
                             hold=False)
        elif kind == "status":
            if g.status_now.state.startswith("Alarm"):
                raise self.fault(f"{g.name} is in alarm {where}", text, self.oldest())
            self.report()
        elif kind == "banner":
            raise self.fault(f"{g.name} reset itself during the job (power or USB glitch?) {where}", text,
                             self.oldest())
        elif kind == "garbage":
            raise self.fault(f"{g._garbage(text)} ({where})", text, self.oldest())

    def answer(self, kind: str, text: str) -> None:
        """An ok or error:N: it answers the oldest line sent."""
        g = self.g
        if not self.sent:
            raise self.fault(f"{g.name} answered {text!r} with no line waiting; the stream is out of step",
                             text, self.done)
        i, n = self.sent.popleft()
        self.inflight -= n
        self.stats.lines += 1
        if kind == "error":
            code = int(text[6:])
            if not self.check:
                raise self.fault(f"{g.name} answered error:{code} ({error_meaning(code)}) to line {i + 1} "
                                 f"of {self.total}: {self.prepared[i]}", text, i)
            self.stats.errors.append((i + 1, self.prepared[i], code))
        self.done = i + 1
        self.report()

    def interrupted(self) -> None:
        """Ctrl-C: feed hold (the laser goes off), then resume or abort as `on_interrupt` says."""
        st = self.g.hold()
        choice = self.on_interrupt(st or self.g.status_now) if self.on_interrupt else "abort"
        if choice == "resume":
            self.g.io.write(b"~")
            self.g.io.last_rx = time.monotonic()
            return
        at = self.oldest()
        raise self.fault(f"stopped by you (Ctrl-C) near line {at + 1} of {self.total}", "Ctrl-C", at)

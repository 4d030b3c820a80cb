"""Stream GP-GL to a Graphtec or Silhouette cutter: ESC EOT init, ESC ENQ readiness, ETX chunks.

Place in the pipeline: the `send` stage for GP-GL machines; the commands come from the GP-GL
encoder (drivers/gpgl.py). ESC EOT initialises; ESC ENQ is answered 0 ready, 1 moving, 2 no
media (each followed by ETX). The job is written in chunks split at ETX; on a line with flow
control (RTS/CTS, XON/XOFF, or USB, whose writes wait for the device) they follow each other as
the flow control allows, without it each waits until the cutter is ready (its buffer drained).
"no media" is reported as such. FG names the firmware. A cutter that stays busy for much longer
than the work it holds takes (plotter_stream.BUSY_FACTOR x that work at its pass's speed, plus
twice the timeout: a paper jam, the pause key) is a fault, not a wait without end.
"""

from __future__ import annotations

import math
import time
from typing import Any

from ..errors import DeviceError, StreamFault
from .plotter_stream import (COMMAND_TIME, Delivery, PlotterStats, count_batch, device_fault, queued, take_batch,
                             stopped_by_user, unexpected_input, wait_drained)
from .progress import Progress, ProgressCallback
from .serial_io import DeviceIO

ESC, EOT, ENQ, ETX = b"\x1b", b"\x04", b"\x05", b"\x03"
READY, MOVING, NO_MEDIA = 0, 1, 2
MARKS_TIME = 60.0  # s reading the registration marks (TB123) may take


def commands_of(program: list[str] | list[bytes] | str | bytes) -> list[bytes]:
    """Split GP-GL into commands, each ending with ETX (a list item without one gets one)."""
    if isinstance(program, (str, bytes)):
        items = [program]
    else:
        items = [c if c[-1:] in ("\x03", b"\x03") else c + ("\x03" if isinstance(c, str) else b"\x03")
                 for c in program if c]
    data = b"".join(c.encode("latin-1") if isinstance(c, str) else c for c in items)
    return [c + ETX for c in data.split(ETX) if c.strip()]


def command_times(commands: list[bytes], per_mm: float) -> list[float]:
    """Each command's run time at most (s): a move or draw at the pass's speed (`!`, cm/s; 1 before
    the first), reading the marks MARKS_TIME, COMMAND_TIME for every command besides."""
    speed, here, out = 10.0, (0.0, 0.0), []
    for c in commands:
        text = c.rstrip(ETX).decode("latin-1")
        seconds = COMMAND_TIME
        try:
            if text[:1] == "!":
                speed = 10.0 * max(float(text[1:]), 1.0)
            elif text[:1] in ("M", "D") and "," in text:
                y, x = (float(v) / per_mm for v in text[1:].split(",")[:2])
                seconds += math.dist(here, (x, y)) / speed
                here = (x, y)
            elif text[:1] == "H":
                seconds += math.dist(here, (0.0, 0.0)) / speed
                here = (0.0, 0.0)
            elif text.startswith("TB"):
                seconds += MARKS_TIME
        except ValueError:
            pass  # not a command of the encoder's: its setting time only
        out.append(seconds)
    return out


class GpglStreamer:
    def __init__(self, port: Any, *, name: str = "GP-GL cutter", timeout: float = 5.0,
                 chunk: int = 1024, flow: str = "none", poll: float = 0.5, per_mm: float = 20.0):
        self.io = DeviceIO(port, name)
        self.name = name
        self.timeout = timeout
        self.chunk = chunk
        # "rtscts" / "xonxoff" (serial) and "usb" (bulk writes wait for the device) hold the
        # host back by themselves; with "none" each chunk waits until the cutter is ready
        self.flow = flow
        self.poll = poll  # s between ESC ENQ checks while flow control paces the stream
        self.per_mm = per_mm  # device units per mm
        self.delivery = Delivery([], 0)

    def init(self) -> None:
        self.io.discard_input()
        self.io.write(ESC + EOT)

    def status(self) -> int:
        """ESC ENQ: 0 ready, 1 moving, 2 no media."""
        self.io.write(ESC + ENQ)
        rec = self.io.read_record(ETX, self.timeout)
        if rec is None:
            raise DeviceError(f"{self.name} did not answer ESC ENQ within {self.timeout:g} s; check "
                              f"the cable and that the cutter is on")
        text = bytes(b for b in rec if b not in (0x11, 0x13)).decode("latin-1").strip()
        if text not in ("0", "1", "2", "3"):
            raise DeviceError(f"{self.name} sent unexpected data ({rec.hex(' ')}) instead of a status "
                              f"for ESC ENQ; check the baud rate and the cable")
        return int(text)

    def identify(self) -> str:
        self.io.write(b"FG" + ETX)
        rec = self.io.read_record(ETX, self.timeout)
        if rec is None:
            raise DeviceError(f"{self.name} did not answer FG within {self.timeout:g} s")
        return rec.decode("latin-1").strip()

    def wait_ready(self) -> None:
        """Until ESC ENQ says ready; DeviceError where the cutter stays busy far longer than what
        it holds takes."""
        start = time.monotonic()
        held = self.delivery.held_seconds()
        limit = self.delivery.stall_window(2 * self.timeout)
        while True:
            code = self.check()
            if code == READY:
                return
            if time.monotonic() - start > limit:
                raise DeviceError(f"{self.name} has been busy for {time.monotonic() - start:.0f} s, more than the "
                                  f"work it was sent takes (about {held:.0f} s); check it for a paper jam, the "
                                  f"pause key or an error light")
            time.sleep(0.02)

    def check(self) -> int:
        """ESC ENQ; "ready" means everything written so far has run; "no media" is a fault."""
        while True:
            code = self.status()
            if code == READY:
                self.delivery.device_holds(queued(self.io, 0))
                return code
            if code == NO_MEDIA:
                raise DeviceError(f"{self.name}: no media loaded (it answered 2 to ESC ENQ); load the "
                                  f"sheet on the mat and press the load button, then run again")
            return code

    def abort(self) -> None:
        try:
            self.io.write(ESC + EOT)
        except DeviceError:
            pass

    def run(self, program: list[str] | str | bytes, *, first: int = 0, side: str = "A",
            progress: ProgressCallback | None = None, on_interrupt: Any = None,
            preamble: list = ()) -> PlotterStats:
        """Send commands[first:] (after `preamble`, the state a resumed job needs)."""
        commands = commands_of(program)
        total = len(commands)
        stats = PlotterStats()
        t0 = time.monotonic()
        self.delivery = Delivery([len(c) for c in commands], first, command_times(commands, self.per_mm))
        i = first
        try:
            if preamble:
                self.wait_ready()
                self.io.write(b"".join(commands_of(list(preamble))))
            self.wait_ready()
            next_check = time.monotonic() + self.poll
            while i < total:
                try:
                    if self.flow == "none":
                        self.wait_ready()
                    elif time.monotonic() >= next_check:
                        self.check()
                        next_check = time.monotonic() + self.poll
                    noise = unexpected_input(self.io, allowed=b"\x11\x13")
                    if noise:
                        raise DeviceError(f"{self.name} sent unexpected data ({noise[:16].hex(' ')}); "
                                          f"check the baud rate and the cable")
                    batch, j = take_batch(commands, i, self.chunk)
                    self.io.write(batch)
                    self.delivery.wrote(len(batch))
                    if self.flow != "none":
                        wait_drained(self.io, self.chunk, self.delivery.stall_window(self.timeout), "flow control")
                    count_batch(stats, batch, i, j)
                    i = j
                    if progress is not None:
                        progress(Progress(side=side, done=i, total=total, elapsed=time.monotonic() - t0))
                except KeyboardInterrupt:
                    choice = on_interrupt(None) if on_interrupt else "abort"
                    if choice != "resume":
                        raise stopped_by_user(self, i, total) from None
            self.wait_ready()
        except StreamFault:
            raise
        except DeviceError as exc:
            raise device_fault(self, exc, i, total) from None
        stats.seconds = time.monotonic() - t0
        return stats

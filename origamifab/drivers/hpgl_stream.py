"""Stream HP-GL to a plotter or cutter: XON/XOFF, RTS/CTS or ESC.B polling, chunked writes.

Place in the pipeline: the `send` stage for HP-GL machines; the commands come from the HP-GL
encoder (drivers/hpgl.py). Flow control, as the profile says:
- "xonxoff" / "rtscts": the port was opened with it, so the OS holds bytes back while the device
  is full; we write in chunks and wait for the OS queue to drain, with a timeout.
- "poll": ask ESC.B (free buffer bytes) and send at most half of it, the classic safe scheme
  (REFERENCES.md, HPGL). Works on any line, even without handshake wires.
With flow control it still asks ESC.B every `poll` seconds: the answer shows the device is alive
and how much of what was written it has taken, which is where a stopped job resumes. At the end
it waits for the buffer to empty and asks ESC.E: error 16 means bytes were lost. A buffer that
stays as it is means a stall only after BUSY_FACTOR x the work it holds (command_times, at the
VS speed) plus the timeout: a long stroke at a slow speed keeps it so for as long as it draws.
Identification: OI answers the model (e.g. 7475A).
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

ESC = b"\x1b"
FLOW_CONTROL = ("xonxoff", "rtscts", "poll", "none")


def commands_of(program: list[str] | str) -> list[str]:
    """Split HP-GL text into commands, each ending with ';'."""
    text = program if isinstance(program, str) else ";".join(program)
    return [c.strip() + ";" for c in text.replace("\n", ";").split(";") if c.strip()]


def command_times(commands: list[str], per_mm: float) -> list[float]:
    """Each command's run time at most (s): the PU/PD moves (absolute after PA or IN, relative
    after PR) at the VS speed (cm/s; the pen-up travel is taken as slow as the pen-down speed, and 1
    cm/s before the first VS), COMMAND_TIME for every command besides."""
    speed, here, relative, out = 10.0, (0.0, 0.0), False, []
    for c in commands:
        name, args = c[:2].upper(), c[2:].rstrip(";")
        seconds = COMMAND_TIME
        try:
            values = [float(v) for v in args.split(",")] if args.strip() else []
            if name == "VS" and values:
                speed = 10.0 * max(values[0], 0.1)
            elif name in ("PA", "PR", "IN"):
                relative = name == "PR"
            if name in ("PU", "PD", "PA", "PR"):
                for x, y in zip(values[::2], values[1::2]):
                    x, y = x / per_mm, y / per_mm
                    to = (here[0] + x, here[1] + y) if relative else (x, y)
                    seconds += math.dist(here, to) / speed
                    here = to
        except ValueError:
            pass  # not a command of the encoder's: its setting time only
        out.append(seconds)
    return out


class HpglStreamer:
    def __init__(self, port: Any, *, flow: str = "xonxoff", name: str = "HP-GL device",
                 timeout: float = 5.0, chunk: int = 64, poll: float = 0.5, per_mm: float = 40.0):
        if flow not in FLOW_CONTROL:
            raise DeviceError(f"unknown flow control {flow!r}; use one of {', '.join(FLOW_CONTROL)}")
        self.io = DeviceIO(port, name)
        self.name = name
        self.flow = flow
        self.timeout = timeout
        self.chunk = chunk
        self.poll = poll  # s between ESC.B checks when the line has flow control
        self.per_mm = per_mm  # device units per mm
        self.buffer_size: int | None = None  # from ESC.L
        self.delivery = Delivery([], 0)
        self.last_batch = 0

    # -- questions ---------------------------------------------------------------------------
    def _answer(self, question: bytes, what: str) -> str:
        self.io.write(question)
        deadline = time.monotonic() + self.timeout
        while True:
            rec = self.io.read_record(b"\r", max(deadline - time.monotonic(), 0.0))
            if rec is None:
                raise DeviceError(f"{self.name} did not answer {what} within {self.timeout:g} s; "
                                  f"check the cable, the baud rate and that it speaks HP-GL")
            text = bytes(b for b in rec if b not in (0x11, 0x13, 0x0A)).decode("latin-1").strip()
            if text:
                if any(not (" " <= c <= "~") for c in text):
                    raise DeviceError(f"{self.name} sent unexpected data ({text.encode('latin-1').hex(' ')}) "
                                      f"in answer to {what}; check the baud rate and the cable")
                return text

    def _number(self, question: bytes, what: str) -> int:
        text = self._answer(question, what)
        try:
            return int(text.split(",")[0])
        except ValueError:
            raise DeviceError(f"{self.name} answered {what} with {text!r}, not a number; check the "
                              f"baud rate and that the device speaks HP-GL") from None

    def identify(self) -> str:
        """The model the device reports to OI (e.g. '7475A')."""
        return self._answer(b"OI;", "OI (identify)")

    def free_space(self) -> int:
        return self._number(ESC + b".B", "ESC.B (free buffer)")

    def io_error(self) -> int:
        return self._number(ESC + b".E", "ESC.E (I/O error)")

    # -- streaming ---------------------------------------------------------------------------
    def abort(self) -> None:
        """Discard what the device holds and lift the tool (best effort)."""
        try:
            self.io.write(ESC + b".K")
            self.io.write(b"PU;")
        except DeviceError:
            pass

    def run(self, program: list[str] | str, *, first: int = 0, side: str = "A",
            progress: ProgressCallback | None = None,
            on_interrupt: Any = None, preamble: list = ()) -> PlotterStats:
        """Send commands[first:] (after `preamble`, the state a resumed job needs)."""
        commands = commands_of(program)
        total = len(commands)
        stats = PlotterStats()
        t0 = time.monotonic()
        self.delivery = Delivery([len(c) for c in commands], first, command_times(commands, self.per_mm))
        i = first
        try:
            self.buffer_size = self._number(ESC + b".L", "ESC.L (buffer size)")
            if preamble:
                self._budget()
                self.io.write("".join(commands_of(list(preamble))).encode("ascii"))
            next_check = time.monotonic() + self.poll
            while i < total:
                try:
                    budget = self._budget()
                    if self.flow != "poll" and time.monotonic() >= next_check:
                        self._free()  # alive, and how far it got
                        next_check = time.monotonic() + self.poll
                    batch, j = take_batch(commands, i, budget)
                    if self.flow != "poll":
                        noise = unexpected_input(self.io)
                        if noise:
                            raise DeviceError(f"{self.name} sent unexpected data ({noise[:16].hex(' ')}); "
                                              f"check the baud rate and the cable")
                    self.io.write(batch)
                    self.delivery.wrote(len(batch))
                    self.last_batch = len(batch)
                    if self.flow in ("xonxoff", "rtscts"):
                        wait_drained(self.io, self.chunk, self.delivery.stall_window(self.timeout),
                                     "flow control")
                    count_batch(stats, batch, i, j)
                    i = j
                    if progress is not None:
                        progress(Progress(side=side, done=i, total=total, elapsed=time.monotonic() - t0))
                except KeyboardInterrupt:
                    choice = on_interrupt(None) if on_interrupt else "abort"
                    if choice != "resume":
                        raise stopped_by_user(self, i, total) from None
            self._finish()
        except StreamFault:
            raise
        except DeviceError as exc:
            raise device_fault(self, exc, i, total) from None
        stats.seconds = time.monotonic() - t0
        return stats

    def _free(self) -> int:
        """ESC.B, noting how much of what was written the device still holds."""
        free = self.free_space()
        if self.buffer_size:
            self.delivery.device_holds(self.buffer_size - free + queued(self.io, self.last_batch))
        return free

    def _budget(self) -> int:
        if self.flow != "poll":
            return self.chunk
        need = min(2 * self.chunk, self.buffer_size // 2) if self.buffer_size else 2 * self.chunk
        free, still = self._wait_free(need)
        if free < need:
            raise DeviceError(f"{self.name} buffer stayed full for {still:.0f} s, longer than the work it "
                              f"holds takes; check the device for a paper jam, an error or a pause")
        return max(free // 2, 1)

    def _wait_free(self, need: int) -> tuple[int, float]:
        """ESC.B until `need` bytes are free, or until the free space has stayed as it is for the
        stall window (plotter_stream.Delivery.stall_window): (free bytes, seconds it stayed so)."""
        free, since = self._free(), time.monotonic()
        while free < need and time.monotonic() - since <= self.delivery.stall_window(self.timeout):
            time.sleep(0.01)
            now_free = self._free()
            if now_free != free:
                free, since = now_free, time.monotonic()
        return free, time.monotonic() - since

    def _finish(self) -> None:
        """Wait until the device has taken everything, then check for lost bytes."""
        size = self.buffer_size or self._number(ESC + b".L", "ESC.L (buffer size)")
        free, still = self._wait_free(size)
        code = self.io_error()
        if code == 16:
            raise DeviceError(f"{self.name} lost data (ESC.E error 16: buffer overflow); use XON/XOFF, "
                              f"RTS/CTS or ESC.B polling in the machine profile's serial settings")
        if code:
            raise DeviceError(f"{self.name} reported I/O error {code} (ESC.E; 15 is a framing or "
                              f"parity error: check the baud rate and parity)")
        if free < size:
            raise DeviceError(f"{self.name} stopped working through its buffer ({size - free} bytes left "
                              f"for {still:.0f} s, longer than their work takes); check "
                              f"the device for a paper jam, an error or a pause")

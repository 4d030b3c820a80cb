"""Common model of a plotter/cutter firmware: a finite input buffer, a command executor, flow control.

Place in the pipeline: base of the simulated HP-GL and GP-GL devices (sim/hpgl.py, sim/gpgl.py).
Bytes arrive at the baud rate into a buffer of `buffer` bytes (URL query); a byte that arrives
when it is full is lost and counted (`dropped`), as on the real machines. The executor takes one
complete command at a time out of the buffer and runs it for as long as its moves take (tool-down
at the pass speed, tool-up at the travel speed). When the free space falls to `xoff_at` bytes the
device sends XOFF and drops CTS; when it has drained to `xon_at` free bytes it sends XON and
raises CTS (the host's UART honours whichever the port was opened with). Tool-down moves are
recorded in machine millimetres (`segments`).
Faults in the URL query: silence=K (the firmware hangs at command K), stall=K (it stops at
command K, a paper jam or the pause key, but goes on answering the status queries: busy, the
buffer as full as it was), garbage=K (noise bytes sent at command K); disconnect=N is handled by
the port.
"""

from __future__ import annotations

import math

from .port import SimDevice, float_option, int_option

NOISE = bytes([0xFE, 0x7F, 0xA5, 0x12, 0xD3, 0x0D])


class PlotterDevice(SimDevice):
    """Buffer + executor; subclasses split and execute their protocol's commands."""

    default_buffer = 1024
    default_flow = "xon"  # query flow=xon|none: whether XON/XOFF bytes are sent (CTS always follows)

    def __init__(self, options: dict[str, str]):
        super().__init__(options)
        self.capacity = int_option(options, "buffer", self.default_buffer) or self.default_buffer
        self.xoff_at = int_option(options, "xoff_at", max(16, self.capacity // 8))
        self.xon_at = int_option(options, "xon_at", self.capacity // 2)
        self.send_xon = options.get("flow", self.default_flow) == "xon"
        self.fault_silence = int_option(options, "silence", None)
        self.fault_stall = int_option(options, "stall", None)
        self.stalled = False
        self.fault_garbage = int_option(options, "garbage", None)
        w, _, h = options.get("bed", "600x600").lower().partition("x")
        try:
            self.bed = (float(w), float(h))
        except ValueError:
            from serial import SerialException

            raise SerialException(f"sim option bed={options.get('bed')!r}: expected WIDTHxHEIGHT in mm") from None
        self.travel_speed = float_option(options, "travel", 300.0)  # mm/s tool up
        self.buffer = bytearray()
        self.busy_until = math.inf  # current command ends
        self.free_at = 0.0
        self.xoff_sent = False
        self.silent = False
        self.commands = 0
        self.dropped = 0
        self.max_used = 0
        self.segments: list[tuple[float, float, float, float]] = []
        self.outside = 0  # tool-down points outside the bed
        self.pos = (0.0, 0.0)

    # -- subclass hooks ----------------------------------------------------------------------
    def intercept(self, byte: int, t: float) -> bool:
        """Handle bytes that bypass the buffer (device-control escapes). True if consumed."""
        return False

    def split(self) -> tuple[bytes, int] | None:
        """(command, bytes consumed) of the first complete command in the buffer, or None."""
        raise NotImplementedError

    def execute(self, command: bytes, t: float) -> float:
        """Run one command at time t; returns how long it takes."""
        raise NotImplementedError

    # -- helpers for subclasses --------------------------------------------------------------
    def move(self, x: float, y: float, down: bool, speed: float) -> float:
        """Move to (x, y) mm; record it when the tool is down; returns the time it takes."""
        x0, y0 = self.pos
        if down:
            if not (0 <= x <= self.bed[0] and 0 <= y <= self.bed[1]):
                self.outside += 1
            if (x, y) != (x0, y0):
                self.segments.append((x0, y0, x, y))
        self.pos = (x, y)
        return math.hypot(x - x0, y - y0) / max(speed if down else self.travel_speed, 1e-6)

    def say(self, data: bytes, t: float) -> None:
        if not self.silent:
            self.emit(data, t)

    def free(self) -> int:
        return self.capacity - len(self.buffer)

    def idle(self) -> bool:
        return not self.buffer and self.busy_until == math.inf and not self.stalled

    # -- the port's interface ----------------------------------------------------------------
    def receive(self, byte: int, t: float) -> None:
        self.now = max(self.now, t)
        if self.silent:
            return
        if self.intercept(byte, t):
            return
        if len(self.buffer) >= self.capacity:
            self.dropped += 1
            self.on_overflow()
            return
        self.buffer.append(byte)
        self.max_used = max(self.max_used, len(self.buffer))
        self._flow(t)
        if self.busy_until == math.inf:
            self.busy_until = max(t, self.free_at)  # look for a complete command now

    def on_overflow(self) -> None:
        """A byte was lost to a full buffer."""

    def _flow(self, t: float) -> None:
        free = self.free()
        if not self.xoff_sent and free <= self.xoff_at:
            self.xoff_sent = True
            if self.send_xon:
                self.say(b"\x13", t)
            self.set_cts(False, t)
        elif self.xoff_sent and free >= self.xon_at:
            self.xoff_sent = False
            if self.send_xon:
                self.say(b"\x11", t)
            self.set_cts(True, t)

    def next_event(self) -> float:
        return math.inf if self.silent or self.stalled else self.busy_until

    def run_until(self, t: float) -> None:
        while not self.silent and not self.stalled and self.busy_until <= t:
            start = self.busy_until
            self.now = max(self.now, start)
            got = self.split()
            if got is None:
                self.busy_until = math.inf
                self.free_at = start
                break
            command, used = got
            if self.fault_stall is not None and self.commands + 1 >= self.fault_stall:
                self.stalled = True  # command K stays in the buffer, not run, and all after it
                break
            del self.buffer[:used]
            self._flow(start)
            self.commands += 1
            if self.fault_silence is not None and self.commands >= self.fault_silence:
                self.silent = True
                self.busy_until = math.inf
                break
            if self.fault_garbage == self.commands:
                self.say(NOISE, start)
            duration = self.execute(command, start)
            self.busy_until = start + duration
            self.free_at = self.busy_until
        self.now = max(self.now, t)

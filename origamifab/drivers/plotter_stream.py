"""Shared parts of the HP-GL and GP-GL streamers: the OS queue, how far a stream got, faults.

Place in the pipeline: the `send` stage for plotters and cutters (drivers/hpgl_stream.py,
drivers/gpgl_stream.py). Plotters keep their own buffer; the host must not write faster than
the flow control allows, and must say clearly when the device stops taking data. A device
that keeps its buffer as it is for far longer than the work it holds takes (BUSY_FACTOR x that
work at its pass's speed, plus the timeout) has stalled (a paper jam, the pause key); one that
is only drawing a long, slow stroke has not.
"""

from __future__ import annotations

import bisect
import itertools
import time
from dataclasses import dataclass

from ..errors import DeviceError, StreamFault
from .serial_io import DeviceIO

BUSY_FACTOR = 3.0  # a device busy for this many times the work it holds (at its speeds) has stalled
COMMAND_TIME = 0.05  # s a command takes besides its move (settings, tool changes)


@dataclass
class PlotterStats:
    commands: int = 0
    bytes: int = 0
    seconds: float = 0.0


def take_batch(commands: list[str] | list[bytes], i: int, limit: int) -> tuple[bytes, int]:
    """commands[i:j] as bytes, as many whole commands as fit in `limit` bytes (at least one),
    and j."""
    batch = bytearray()
    j = i
    while j < len(commands) and (not batch or len(batch) + len(commands[j]) <= limit):
        c = commands[j]
        batch += c.encode("ascii") if isinstance(c, str) else c
        j += 1
    return bytes(batch), j


def count_batch(stats: PlotterStats, batch: bytes, i: int, j: int) -> None:
    """Add a written batch (commands i..j-1) to the stream's figures."""
    stats.bytes += len(batch)
    stats.commands += j - i


def wait_drained(io: DeviceIO, keep: int, timeout: float, what: str) -> None:
    """Wait until at most `keep` bytes wait in the OS output queue (the device's flow control
    holds them back); DeviceError after `timeout` s without progress."""
    port = io.port
    try:
        queued = port.out_waiting
    except (AttributeError, NotImplementedError, OSError):
        return  # transports without a queue count (sockets, USB) block in write instead
    last, since = queued, time.monotonic()
    while queued > keep:
        time.sleep(0.002)
        try:
            queued = port.out_waiting
        except OSError as exc:
            raise DeviceError(f"{io.name}: connection lost ({exc}); check the cable and power") from None
        if queued < last:
            last, since = queued, time.monotonic()
        elif time.monotonic() - since > timeout:
            raise DeviceError(f"{io.name} stopped taking data ({what}: {queued} bytes held back for "
                              f"{timeout:g} s); check the device (paper, error light, pause) and the cable")


def unexpected_input(io: DeviceIO, allowed: bytes = b"\x11\x13") -> bytes:
    """Bytes the device sent on its own (plotters only answer questions): noise or a fault."""
    try:
        n = io.port.in_waiting
        data = io.port.read(n) if n else b""
    except OSError as exc:
        raise DeviceError(f"{io.name}: connection lost ({exc}); check the cable and power") from None
    return bytes(b for b in data if b not in allowed)


class Delivery:
    """How far a plotter stream got: bytes written, and bytes the device is known to have taken.

    Offsets count the program's commands only. A stream that stops resumes at `resume_index`:
    the command the device may have been running when it was last seen taking data (every
    command after the last confirmed byte is redone: some tool-down work may run twice, none is
    left out). `seconds`, each command's run time at most, gives how long what the device
    holds may take (`held_seconds`)."""

    def __init__(self, lengths: list[int], first: int, seconds: list[float] | None = None):
        self.ends = list(itertools.accumulate(lengths))
        self.work = [0.0, *itertools.accumulate(seconds if seconds is not None else [0.0] * len(lengths))]
        self.first = first
        self.written = self.ends[first - 1] if first > 0 else 0
        self.confirmed = self.written

    def wrote(self, n: int) -> None:
        self.written += n

    def device_holds(self, held: int) -> None:
        """The device (with the OS queue) holds at most `held` of the bytes written."""
        self.confirmed = max(self.confirmed, self.written - held)

    def held_seconds(self) -> float:
        """How long the commands written and not known to be done may take: those after the
        last confirmed byte, and the one that may still be running."""
        return self.work[bisect.bisect_right(self.ends, self.written)] - self.work[self._running()]

    def stall_window(self, timeout: float) -> float:
        """Seconds without progress after which the device has stalled: BUSY_FACTOR x the work
        it holds, plus `timeout`."""
        return BUSY_FACTOR * self.held_seconds() + timeout

    def resume_index(self) -> int:
        return max(self.first, min(self._running(), len(self.ends) - 1))

    def _running(self) -> int:
        """The command the device may be running: the last one wholly taken in (0 before any)."""
        return max(bisect.bisect_right(self.ends, self.confirmed) - 1, 0)


def stopped_by_user(streamer, i: int, total: int) -> StreamFault:
    """Abort `streamer` after Ctrl-C at command i (0-based); the fault says where to resume."""
    streamer.abort()
    j = streamer.delivery.resume_index()
    return StreamFault(f"stopped by you (Ctrl-C) at command {i + 1} of {total}",
                        said="Ctrl-C", resume_line=j + 1, done=j, total=total)


def device_fault(streamer, exc: DeviceError, i: int, total: int) -> StreamFault:
    """Abort `streamer` after the device failed at command i; the fault says where to resume."""
    streamer.abort()
    where = f"at command {i + 1} of {total}" if i < total else f"after all {total} commands were sent"
    j = streamer.delivery.resume_index()
    return StreamFault(f"{exc} ({where})", said=str(exc), resume_line=j + 1, done=j, total=total)


def queued(io: DeviceIO, default: int) -> int:
    """Bytes still in the OS output queue (`default` when the transport cannot tell)."""
    try:
        return int(io.port.out_waiting)
    except (AttributeError, NotImplementedError, OSError):
        return default

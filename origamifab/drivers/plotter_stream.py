"""Shared parts of the HP-GL and GP-GL streamers: waiting for the OS queue, stops, results.

Place in the pipeline: the `send` stage for plotters and cutters (drivers/hpgl_stream.py,
drivers/gpgl_stream.py). Plotters keep their own buffer; the host must not write faster than
the flow control allows, and must say clearly when the device stops taking data.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from ..errors import DeviceError
from .serial_io import DeviceIO


class PlotterFault(DeviceError):
    """A plotter stream that stopped early; `resume_line` is the 1-based command to start from."""

    def __init__(self, message: str, *, said: str, resume_line: int, done: int, total: int):
        super().__init__(message)
        self.said = said
        self.resume_line = resume_line
        self.done = done
        self.total = total


@dataclass
class PlotterStats:
    commands: int = 0
    bytes: int = 0
    seconds: float = 0.0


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

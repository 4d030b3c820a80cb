"""Reading answers and writing commands on an open port, with deadlines and one-line errors.

Place in the pipeline: shared by the GRBL, HP-GL and GP-GL streamers of the `send` stage. A
port error (cable pulled, device gone) becomes a DeviceError that says so; reads never block
past their deadline, so a device that stops answering ends in a clear message, not a hang.
"""

from __future__ import annotations

import time

from typing import Any

from serial import SerialTimeoutException

from ..errors import DeviceError


class DeviceIO:
    """Line-oriented access to a pyserial port. `name` is used in messages."""

    def __init__(self, port: Any, name: str):
        self.port = port
        self.name = name
        self.buffer = bytearray()
        self.last_rx = time.monotonic()  # when the device last sent anything

    def write(self, data: bytes) -> None:
        try:
            self.port.write(data)
        except SerialTimeoutException:
            raise DeviceError(f"{self.name} did not take data within the write timeout (its flow "
                              f"control held the line); check the device for an error or a pause") from None
        except OSError as exc:  # serial.SerialException is an OSError
            raise DeviceError(f"{self.name}: connection lost while writing ({exc}); check the cable and power") from None

    def _fill(self, wait: float) -> bool:
        """Read what is waiting, or wait up to `wait` s for one byte. True if bytes came."""
        try:
            step = 0.0 if wait < 0.005 else 0.02  # the caller loops to its deadline
            if self.port.timeout != step:  # on a real port each change is a tcsetattr
                self.port.timeout = step
            n = self.port.in_waiting
            data = self.port.read(n if n else 1)
        except OSError as exc:  # serial.SerialException is an OSError
            raise DeviceError(f"{self.name}: connection lost while reading ({exc}); check the cable and power") from None
        if data:
            self.buffer += data
            self.last_rx = time.monotonic()
            return True
        return False

    def read_record(self, terminators: bytes, wait: float) -> bytes | None:
        """One record ended by any byte of `terminators` (terminator stripped), or None after `wait` s."""
        deadline = time.monotonic() + wait
        while True:
            for i, b in enumerate(self.buffer):
                if b in terminators:
                    record = bytes(self.buffer[:i])
                    del self.buffer[: i + 1]
                    return record
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            self._fill(min(left, 0.05))

    def readline(self, wait: float) -> str | None:
        """One line (CR/LF stripped; empty lines skipped) or None after `wait` s."""
        deadline = time.monotonic() + wait
        while True:
            rec = self.read_record(b"\n", max(deadline - time.monotonic(), 0.0))
            if rec is None:
                return None
            text = rec.rstrip(b"\r").decode("latin-1")
            if text.strip():
                return text

    def discard_input(self) -> None:
        self.buffer.clear()
        try:
            self.port.reset_input_buffer()
        except OSError:
            pass

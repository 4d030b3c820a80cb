"""The serial line of a simulated device: a pyserial port with baud-rate timing and a virtual clock.

Place in the pipeline: the `send` stage talks to a device through a pyserial port; for tests
and for users without a machine that port is one of these (URLs sim://grbl, sim://hpgl,
sim://gpgl, see protocol_sim). The port models what a real UART and its driver do and a pty
does not: each byte takes (start + data + parity + stop bits) / baud seconds on the wire in each
direction, XON/XOFF and RTS/CTS pause the host's transmitter when the port was opened with that
flow control, and a device configured for another baud rate sees (and sends) garbage.

Time is virtual: virtual seconds = wall-clock seconds since open x `speed` (URL query `speed`,
default 1), so tests run a device a thousand times faster than life with the same timing model.
Nothing runs in the background: every call into the port first advances the device to "now",
processing byte arrivals and the device's own events (moves finishing, lines parsed) in time
order. Generic fault injection in the query: `disconnect=N` (the cable is pulled after the host
wrote N bytes; the device goes on with what it holds). Device-specific options are documented
with each device model.
"""

from __future__ import annotations

import math
import time
import urllib.parse
from collections import deque
from typing import Callable

from serial.serialutil import PortNotOpenError, SerialBase, SerialException

XON = 0x11
XOFF = 0x13


class SimDevice:
    """Base of a firmware model. The port calls `receive`, `next_event` and `run_until`."""

    #: baud rate the firmware is configured for (query `baud` overrides)
    default_baud = 9600

    def __init__(self, options: dict[str, str]):
        self.options = options
        self.link: Link | None = None
        self.now = 0.0

    # -- called by the port ------------------------------------------------------------------
    def receive(self, byte: int, t: float) -> None:
        """A byte from the host finished arriving at virtual time t."""
        raise NotImplementedError

    def next_event(self) -> float:
        """Virtual time of the device's next internal event (math.inf if none)."""
        return math.inf

    def run_until(self, t: float) -> None:
        """Process internal events up to virtual time t."""
        self.now = max(self.now, t)

    def on_open(self, t: float) -> None:
        """The host opened the port (a DTR reset on many boards)."""

    # -- used by the models ------------------------------------------------------------------
    def emit(self, data: bytes, t: float) -> None:
        """Send bytes to the host, starting at virtual time t."""
        if self.link is not None:
            self.link.device_send(data, t)

    def set_cts(self, ready: bool, t: float) -> None:
        """Raise or drop the clear-to-send line towards the host."""
        if self.link is not None:
            self.link.flow_event(t, not ready, "cts")

    def finish(self) -> None:
        """Deliver what is still on the wire and run until nothing is left to do (for tests)."""
        if self.link is not None:
            self.link.settle()


def int_option(options: dict[str, str], key: str, default: int | None) -> int | None:
    value = options.get(key)
    if value is None or value == "":
        return default
    try:
        return int(value)
    except ValueError:
        raise SerialException(f"sim option {key}={value!r} is not an integer") from None


def float_option(options: dict[str, str], key: str, default: float) -> float:
    value = options.get(key)
    if value is None or value == "":
        return default
    try:
        return float(value)
    except ValueError:
        raise SerialException(f"sim option {key}={value!r} is not a number") from None


def pair_option(options: dict[str, str], key: str) -> tuple[int, int] | None:
    """Parse 'k:n' (e.g. error=12:20: error 20 at line 12)."""
    value = options.get(key)
    if not value:
        return None
    try:
        k, _, n = value.partition(":")
        return int(k), int(n or 0)
    except ValueError:
        raise SerialException(f"sim option {key}={value!r}: expected LINE:CODE, e.g. 12:20") from None


class Link:
    """Both directions of the wire between host and device, in virtual time."""

    def __init__(self, device: SimDevice, bits_per_byte: int, baud: int, host_baud: int,
                 xonxoff: bool, rtscts: bool):
        self.device = device
        self.byte_time = bits_per_byte / float(baud)
        self.garbled = host_baud != baud
        self.xonxoff = xonxoff
        self.rtscts = rtscts
        self.tx: deque[int] = deque()  # host -> device, not yet on the wire
        self.tx_clock = 0.0  # when the last byte put on the wire finished
        self.rx: deque[tuple[float, int]] = deque()  # device -> host: (available at, byte)
        self.rx_clock = 0.0
        self.flow: deque[tuple[float, bool, str]] = deque()  # (time, paused, source)
        self.paused = {"xon": False, "cts": False}
        self.busy_time = 0.0  # host -> device seconds the line carried data
        self.bytes_to_device = 0
        self.bytes_to_host = 0

    # -- device side -------------------------------------------------------------------------
    def device_send(self, data: bytes, t: float) -> None:
        for b in data:
            if self.xonxoff and b in (XON, XOFF):
                # the host's UART driver consumes flow-control bytes when they arrive
                start = max(t, self.rx_clock)
                self.rx_clock = start + self.byte_time
                self.flow.append((self.rx_clock, b == XOFF, "xon"))
                continue
            if self.garbled:
                b = (b * 37 + 0x8B) & 0xFF
            start = max(t, self.rx_clock)
            self.rx_clock = start + self.byte_time
            self.rx.append((self.rx_clock, b))
            self.bytes_to_host += 1

    def flow_event(self, t: float, paused: bool, source: str) -> None:
        if source == "cts" and not self.rtscts:
            return
        self.flow.append((t, paused, source))

    # -- host side ---------------------------------------------------------------------------
    def host_write(self, data: bytes, now: float) -> None:
        if not self.tx:
            self.tx_clock = max(self.tx_clock, now)
        self.tx.extend(data)

    def _is_paused(self) -> bool:
        return self.paused["xon"] or self.paused["cts"]

    def advance(self, now: float) -> None:
        """Deliver bytes and run the device, in time order, up to virtual time `now`."""
        dev = self.device
        while True:
            t_byte = self.tx_clock + self.byte_time if self.tx and not self._is_paused() else math.inf
            t_flow = self.flow[0][0] if self.flow else math.inf
            t_dev = dev.next_event()
            t_next = min(t_byte, t_flow, t_dev)
            if t_next > now:
                break
            if t_flow <= t_byte and t_flow <= t_dev:
                _, paused, source = self.flow.popleft()
                was = self._is_paused()
                self.paused[source] = paused
                if was and not self._is_paused():
                    self.tx_clock = max(self.tx_clock, t_flow)
                continue
            if t_dev <= t_byte:
                dev.run_until(t_dev)
                continue
            dev.run_until(t_byte)
            b = self.tx.popleft()
            self.tx_clock = t_byte
            self.busy_time += self.byte_time
            self.bytes_to_device += 1
            if self.garbled:
                b = (b * 53 + 0x2D) & 0xFF
            dev.receive(b, t_byte)
        dev.run_until(now)

    def _next_internal(self) -> float:
        t_byte = self.tx_clock + self.byte_time if self.tx and not self._is_paused() else math.inf
        t_flow = self.flow[0][0] if self.flow else math.inf
        return min(t_byte, t_flow, self.device.next_event())

    def settle(self) -> None:
        """Advance until no byte is in flight and the device has nothing left to do."""
        while (t := self._next_internal()) < math.inf:
            self.advance(t)

    def take(self, now: float, size: int) -> bytes:
        out = bytearray()
        while self.rx and self.rx[0][0] <= now and len(out) < size:
            out.append(self.rx.popleft()[1])
        return bytes(out)

    def available(self, now: float) -> int:
        n = 0
        for when, _ in self.rx:
            if when > now:
                break
            n += 1
        return n

    def next_wakeup(self) -> float:
        candidates = [self.device.next_event()]
        if self.rx:
            candidates.append(self.rx[0][0])
        if self.tx and not self._is_paused():
            candidates.append(self.tx_clock + self.byte_time)
        if self.flow:
            candidates.append(self.flow[0][0])
        return min(candidates)


#: every device opened, by its `id` query value (or the whole URL); tests read them back
REGISTRY: dict[str, SimDevice] = {}


def device(name: str) -> SimDevice:
    """The device last opened with ?id=name (or with exactly this URL)."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise KeyError(f"no simulated device was opened with id={name!r}") from None


class SimSerial(SerialBase):
    """A pyserial port whose far end is a firmware model (subclasses set `make_device`)."""

    make_device: Callable[[dict[str, str]], SimDevice]

    def __init__(self, *args, **kwargs):
        self.device: SimDevice | None = None
        self.link: Link | None = None
        self._t0 = 0.0
        self._speed = 1.0
        self._disconnect_after: int | None = None
        self._written = 0
        self._unplugged = False
        super().__init__(*args, **kwargs)

    # -- pyserial API ------------------------------------------------------------------------
    def open(self) -> None:
        if self.is_open:
            raise SerialException("Port is already open.")
        if self._port is None:
            raise SerialException("Port must be configured before it can be used.")
        parts = urllib.parse.urlsplit(self._port)
        options = {k: v[-1] for k, v in urllib.parse.parse_qs(parts.query, True).items()}
        self._speed = float_option(options, "speed", 1.0)
        if self._speed <= 0:
            raise SerialException("sim option speed must be > 0")
        self._disconnect_after = int_option(options, "disconnect", None)
        self.device = type(self).make_device(options)
        baud = int_option(options, "baud", self.device.default_baud)
        bits = 1 + int(self._bytesize) + (0 if self._parity == "N" else 1) + int(math.ceil(self._stopbits))
        self.link = Link(self.device, bits, baud, int(self._baudrate), bool(self._xonxoff),
                         bool(self._rtscts))
        self.device.link = self.link
        self._t0 = time.monotonic()
        self._written = 0
        self._unplugged = False
        self.is_open = True
        REGISTRY[options.get("id", self._port)] = self.device
        self.device.on_open(0.0)

    def close(self) -> None:
        if self.is_open and self.link is not None and not self._unplugged:
            self.link.advance(self._vnow())
        self.is_open = False

    def _reconfigure_port(self) -> None:
        pass  # settings are read at open; a changed baud rate needs a reopen, as on real ports

    def _vnow(self) -> float:
        return (time.monotonic() - self._t0) * self._speed

    def _check(self) -> Link:
        if not self.is_open or self.link is None:
            raise PortNotOpenError()
        if self._unplugged:
            raise SerialException("device disconnected (the cable was pulled)")
        return self.link

    def virtual_time(self) -> float:
        """Seconds of device time since open (advances `speed` times faster than the wall clock)."""
        return self._vnow()

    @property
    def in_waiting(self) -> int:
        link = self._check()
        now = self._vnow()
        link.advance(now)
        return link.available(now)

    def read(self, size: int = 1) -> bytes:
        link = self._check()
        deadline = None if self._timeout is None else time.monotonic() + self._timeout
        out = bytearray()
        while len(out) < size:
            now = self._vnow()
            link.advance(now)
            out += link.take(now, size - len(out))
            if len(out) >= size or self._timeout == 0:
                break
            real = time.monotonic()
            if deadline is not None and real >= deadline:
                break
            wake = (link.next_wakeup() - self._vnow()) / self._speed
            wait = min(max(wake, 0.0), 0.005)
            if deadline is not None:
                wait = min(wait, max(deadline - real, 0.0))
            time.sleep(wait)
            self._check()
        return bytes(out)

    def write(self, data) -> int:
        link = self._check()
        data = bytes(data)
        if self._disconnect_after is not None and self._written + len(data) >= self._disconnect_after:
            keep = max(self._disconnect_after - self._written, 0)
            link.host_write(data[:keep], self._vnow())
            link.advance(self._vnow())
            self._written += keep
            self._unplugged = True
            raise SerialException("device disconnected (the cable was pulled)")
        now = self._vnow()
        link.advance(now)
        link.host_write(data, now)
        self._written += len(data)
        return len(data)

    def flush(self) -> None:
        """Wait until every byte written is on the wire (as tcdrain does)."""
        link = self._check()
        while True:
            now = self._vnow()
            link.advance(now)
            if not link.tx:
                return
            if link._is_paused():
                time.sleep(0.001)
                continue
            time.sleep(min(len(link.tx) * link.byte_time / self._speed, 0.005))

    def reset_input_buffer(self) -> None:
        link = self._check()
        now = self._vnow()
        link.advance(now)
        while link.rx and link.rx[0][0] <= now:
            link.rx.popleft()

    def reset_output_buffer(self) -> None:
        link = self._check()
        link.advance(self._vnow())
        link.tx.clear()

    @property
    def out_waiting(self) -> int:
        link = self._check()
        link.advance(self._vnow())
        return len(link.tx)

    @property
    def cts(self) -> bool:
        link = self._check()
        link.advance(self._vnow())
        return not link.paused["cts"]

    @property
    def dsr(self) -> bool:
        return True

    @property
    def ri(self) -> bool:
        return False

    @property
    def cd(self) -> bool:
        return True

    def _update_rts_state(self) -> None:
        pass

    def _update_dtr_state(self) -> None:
        pass

    def _update_break_state(self) -> None:
        pass

"""Open the connection to a machine: a serial device, socket://, rfc2217://, sim://, or usb://.

Place in the pipeline: the first step of the `send` stage. Every URL pyserial knows goes through
serial.serial_for_url with the serial settings of the machine profile (baud, data bits, parity,
stop bits, XON/XOFF or RTS/CTS); the simulated devices (sim://grbl, sim://hpgl, sim://gpgl) are
registered with pyserial by importing origamifab.drivers.sim, and get the profile's units, bed,
baud and buffer size as defaults, so a simulated machine is the profile's machine. usb:// reaches
Silhouette cutters over USB bulk transfers through pyusb (the optional `usb` extra).
"""

from __future__ import annotations

import urllib.parse
from typing import Any

import serial

from ..errors import DeviceError, UserError
from ..fab.machine import Machine, SerialSettings
from . import sim  # noqa: F401  (registers sim:// with pyserial)

PARITY = {"none": "N", "even": "E", "odd": "O", "mark": "M", "space": "S"}
READ_TIMEOUT = 0.1  # s per read call; the drivers keep their own deadlines
DEFAULT_SERIAL = {"gcode": 115200, "hpgl": 9600, "gpgl": 9600}


def default_serial(protocol: str) -> SerialSettings:
    """Settings for a machine profile without a serial block (a USB machine on a test URL)."""
    return SerialSettings(baud=DEFAULT_SERIAL.get(protocol, 9600), bytesize=8, parity="none",
                          stopbits=1, flow_control="none", buffer_polling=protocol == "hpgl",
                          buffer_size=1024, timeout=10.0)


def sim_url(url: str, machine: Machine | None, settings: SerialSettings) -> str:
    """A sim:// URL with the profile's facts added where the query does not give them."""
    parts = urllib.parse.urlsplit(url)
    query = dict(urllib.parse.parse_qsl(parts.query, keep_blank_values=True))
    kind = (parts.hostname or "").lower()
    if machine is not None:
        query.setdefault("bed", f"{machine.bed.width!r}x{machine.bed.height!r}")
        if kind in ("hpgl", "gpgl"):
            query.setdefault("units", repr(float(machine.per_mm)))
        if kind == "grbl" and machine.laser is not None:
            query.setdefault("smax", repr(float(machine.laser.s_max)))
    query.setdefault("baud", str(settings.baud))
    if kind in ("hpgl", "gpgl"):
        query.setdefault("buffer", str(settings.buffer_size))
    return urllib.parse.urlunsplit(parts._replace(query=urllib.parse.urlencode(query)))


def serial_settings(machine: Machine | None, protocol: str) -> SerialSettings:
    if machine is not None and machine.serial is not None:
        return machine.serial
    return default_serial(machine.protocol if machine is not None else protocol)


def open_port(url: str, machine: Machine | None = None, *, protocol: str = "gcode",
              settings: SerialSettings | None = None) -> Any:
    """Open `url` for `machine` (its serial settings, or `settings`); DeviceError says what to check."""
    if url.lower().startswith("usb://"):
        from .usb_port import UsbPort

        return UsbPort.open_url(url, timeout=READ_TIMEOUT, profile=machine.usb if machine is not None else None)
    s = settings or serial_settings(machine, protocol)
    if url.lower().startswith("sim://"):
        url = sim_url(url, machine, s)
    try:
        return serial.serial_for_url(
            url, baudrate=s.baud, bytesize=s.bytesize, parity=PARITY.get(s.parity, "N"),
            stopbits=s.stopbits, xonxoff=s.flow_control == "xonxoff",
            rtscts=s.flow_control == "rtscts", timeout=READ_TIMEOUT, write_timeout=max(s.timeout, 1.0))
    except ValueError as exc:
        raise UserError(f"cannot open {url}: {exc}; use a device path (/dev/ttyUSB0, COM3), "
                        f"socket://HOST:PORT, rfc2217://HOST:PORT, sim://grbl|hpgl|gpgl or usb://") from None
    except serial.SerialException as exc:
        if url.lower().startswith("sim://"):  # a bad simulator name or option
            raise UserError(f"cannot open {url}: {exc}") from None
        raise DeviceError(f"cannot open {url}: {exc}; check that the machine is connected and on, "
                          f"that no other program holds the port, and your permission to use it "
                          f"(on Linux: the dialout group)") from None

"""pyserial URL handler for the scheme sim:// (sim://grbl, sim://hpgl, sim://gpgl).

pyserial's serial_for_url imports `protocol_<scheme>` from every package in
serial.protocol_handler_packages; origamifab.drivers.sim appends itself there on import, and
`serial_class_for_url` below picks the device model from the URL's host part.
"""

from __future__ import annotations

import urllib.parse

from serial.serialutil import SerialException

from .port import SimSerial

KINDS = ("grbl", "hpgl", "gpgl")


def _port_class(kind: str) -> type[SimSerial]:
    if kind == "grbl":
        from .grbl import make_device
    elif kind == "hpgl":
        from .hpgl import make_device
    elif kind == "gpgl":
        from .gpgl import make_device
    else:
        raise SerialException(f"unknown simulated device {kind!r}: use sim://grbl, sim://hpgl or sim://gpgl")
    return type(f"Sim{kind.upper()}Serial", (SimSerial,), {"make_device": staticmethod(make_device)})


def serial_class_for_url(url: str) -> tuple[str, type[SimSerial]]:
    """pyserial's hook: (url to open, class to instantiate)."""
    parts = urllib.parse.urlsplit(url)
    return url, _port_class((parts.hostname or parts.netloc or "").lower())

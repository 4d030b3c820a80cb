"""Simulated devices (GRBL, HP-GL, GP-GL) as pyserial URL handlers: sim://grbl, sim://hpgl, sim://gpgl.

Place in the pipeline: the far end of the `send` stage for tests and for users without a
machine (DESIGN.md). Importing this package registers the scheme with pyserial, so
serial.serial_for_url("sim://grbl?speed=1000") opens a simulated GRBL controller. Each model
records what it executed in machine millimetres; `device(id)` returns the one opened with ?id=.
"""

from __future__ import annotations

import serial

from .port import REGISTRY, SimDevice, device

URLS = {
    "sim://grbl": "GRBL 1.1h laser controller (115200 baud, 400 x 400 mm bed, laser mode on)",
    "sim://hpgl": "HP-GL plotter/cutter (OI answers 7475A; 9600 baud, XON/XOFF, ESC.B, finite buffer)",
    "sim://gpgl": "GP-GL cutter, Silhouette dialect (FG answers CAMEO 4; ETX framing, ESC ENQ status)",
}

if __name__ not in serial.protocol_handler_packages:
    serial.protocol_handler_packages.append(__name__)

__all__ = ["REGISTRY", "SimDevice", "URLS", "device"]

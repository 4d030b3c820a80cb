"""Transports: sim:// takes the profile's facts, socket:// reaches a network controller, bad URLs fail clearly."""

from __future__ import annotations

import socket
import threading
import time

import pytest
import serial

import origamifab.drivers.sim as sim
from origamifab.drivers.grbl import Grbl
from origamifab.drivers.transport import open_port
from origamifab.errors import DeviceError, UserError
from origamifab.fab.machine import get_machine


def bridge(server: socket.socket, url: str, stop: threading.Event) -> None:
    """A network-attached controller: a TCP socket in front of a simulated GRBL."""
    conn, _ = server.accept()
    conn.settimeout(0.005)
    port = serial.serial_for_url(url, baudrate=115200, timeout=0)
    with conn:
        while not stop.is_set():
            try:
                data = conn.recv(4096)
                if not data:
                    break
                port.write(data)
            except socket.timeout:
                pass
            waiting = port.in_waiting
            if waiting:
                conn.sendall(port.read(waiting))


def test_socket_url_streams_to_a_network_controller():
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    stop = threading.Event()
    name = f"s{time.monotonic_ns()}"
    thread = threading.Thread(target=bridge, args=(server, f"sim://grbl?speed=1000&id={name}", stop), daemon=True)
    thread.start()
    try:
        port = open_port(f"socket://127.0.0.1:{server.getsockname()[1]}", get_machine("grbl-laser"))
        g = Grbl(port, timeout=2.0)
        assert g.reset().startswith("Grbl 1.1h")
        lines = ["G21", "G90", "M4 S0", "G0 X10 Y10", "G1 X30 Y10 S500 F3000", "G1 X30 Y20", "M5"]
        stats = g.stream(lines)
        g.wait_idle()
        port.close()
    finally:
        stop.set()
        thread.join(2)
        server.close()
    dev = sim.device(name)
    assert stats.lines == len(lines)
    assert [b[:4] for b in dev.burns] == [(10, 10, 30, 10), (30, 10, 30, 20)]


def test_sim_url_gets_the_profiles_bed_units_and_baud():
    name = f"u{time.monotonic_ns()}"
    m = get_machine("hp7475a")
    port = open_port(f"sim://hpgl?id={name}", m)
    dev = sim.device(name)
    assert dev.units == pytest.approx(m.per_mm)
    assert dev.bed == (m.bed.width, m.bed.height)
    assert not dev.link.garbled  # the device runs at the profile's baud rate
    port.close()


def test_bad_urls_fail_with_what_to_do():
    with pytest.raises(UserError, match="use a device path"):
        open_port("nosuch://x", get_machine("grbl-laser"))
    with pytest.raises(DeviceError, match="check that the machine is connected"):
        open_port("/dev/does-not-exist-origamifab", get_machine("grbl-laser"))
    with pytest.raises(UserError, match="simulated device"):
        open_port("sim://plasma", get_machine("grbl-laser"))


def test_usb_without_pyusb_says_how_to_install(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "usb", None)
    monkeypatch.setitem(sys.modules, "usb.core", None)
    with pytest.raises(UserError, match=r"pip install 'origamifab\[usb\]'"):
        open_port("usb://", get_machine("silhouette-cameo"))


class _FakeUsb:
    """A stand-in for pyusb whose one device is a simulated GP-GL cutter behind a bulk pipe."""

    def __init__(self, url: str | None):
        import types

        self.port = serial.serial_for_url(url, baudrate=9600, timeout=0.05) if url else None
        self.found: dict = {}
        core = types.ModuleType("usb.core")
        core.USBError = type("USBError", (Exception,), {})
        core.USBTimeoutError = type("USBTimeoutError", (core.USBError,), {})
        core.NoBackendError = type("NoBackendError", (Exception,), {})
        core.find = self.find
        util = types.ModuleType("usb.util")
        util.dispose_resources = lambda dev: None
        self.usb = types.ModuleType("usb")
        self.usb.core, self.usb.util = core, util
        self.core = core
        self.idVendor, self.idProduct = 0x0B4D, 0x1121

    def find(self, **query):
        self.found = query
        return self if self.port is not None else None

    def is_kernel_driver_active(self, interface):
        return False

    def set_configuration(self):
        pass

    def write(self, endpoint, data, timeout=None):
        assert endpoint == 0x01
        return self.port.write(data)

    def read(self, endpoint, size, timeout=None):
        assert endpoint == 0x82
        self.port.timeout = (timeout or 1) / 1000
        data = self.port.read(size)
        if not data:
            raise self.core.USBTimeoutError("timed out")
        return data

    def install(self, monkeypatch):
        import sys

        monkeypatch.setitem(sys.modules, "usb", self.usb)
        monkeypatch.setitem(sys.modules, "usb.core", self.usb.core)
        monkeypatch.setitem(sys.modules, "usb.util", self.usb.util)


def test_usb_reaches_a_silhouette_with_the_profiles_ids(monkeypatch):
    from origamifab.drivers.session import GpglSession, SessionOptions

    name = f"usb{time.monotonic_ns()}"
    fake = _FakeUsb(f"sim://gpgl?speed=500&id={name}")
    fake.install(monkeypatch)
    m = get_machine("silhouette-cameo")
    port = open_port("usb://", m)
    assert fake.found == {"idVendor": m.usb.vendor_id, "idProduct": m.usb.product_id}
    session = GpglSession(port, m, SessionOptions(timeout=1.0))
    assert session.prepare().startswith("CAMEO")
    session.run([b"!5\x03", b"FX10\x03", b"M100,200\x03", b"D100,400,300,400\x03"])
    dev = sim.device(name)
    dev.finish()
    assert dev.segments == [(10.0, 5.0, 20.0, 5.0), (20.0, 5.0, 20.0, 15.0)]


def test_usb_device_missing_is_a_device_error(monkeypatch):
    _FakeUsb(None).install(monkeypatch)
    with pytest.raises(DeviceError, match="is the cutter on and plugged in"):
        open_port("usb://", get_machine("silhouette-cameo"))

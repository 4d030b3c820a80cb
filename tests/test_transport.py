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

"""Benchmark: streaming G-code to sim://grbl at 115200 baud with its timing model, in real time.

Run:  python tests/bench/bench_stream.py      (or: python -m pytest tests/bench/bench_stream.py -s)

A program of short moves (0.05 mm at 3000 mm/min: 1 ms of motion each, less than the 1.6 ms one
line takes on the wire, so the serial line is the bottleneck) is streamed twice, with character
counting and with send-response, on the simulator at speed 1 (real time). Reported per mode: the
device time taken, lines per second, and the line utilisation: the fraction of that time the
host-to-device line carried bytes. Also with 1 ms of USB latency on answers (USB-serial bridges
deliver in 1 ms frames). Goal: character counting keeps the line >= 90 % busy, and beats
send-response by the ratio shown.
"""

from __future__ import annotations

import math
import os
import platform
import time

import serial

import origamifab.drivers.sim as sim
from origamifab.drivers.grbl import Grbl

LINES = 400


def program() -> list[str]:
    out = ["G21", "G90", "M4 S0", "G1 F3000"]
    for i in range(LINES):
        a = i * 0.05 / 20.0
        out.append(f"G1 X{20 - 20 * math.cos(a):.3f} Y{20 * math.sin(a):.3f} S300")  # from the origin
    return out + ["M5"]


def run(mode: str, latency: float) -> dict:
    name = f"bench{time.monotonic_ns()}"
    port = serial.serial_for_url(f"sim://grbl?speed=1&latency={latency}&id={name}", baudrate=115200,
                                 timeout=0.1)
    dev = sim.device(name)
    g = Grbl(port, timeout=5.0, poll=0.2)
    g.reset()
    lines = program()
    link = dev.link
    t0, busy0 = port.virtual_time(), link.busy_time
    stats = g.stream(lines) if mode == "character counting" else g.stream_send_response(lines)
    t1, busy1 = port.virtual_time(), link.busy_time
    port.close()
    assert dev.rx_dropped == 0 and not dev.errors
    seconds = t1 - t0
    return {"mode": mode, "latency": latency, "lines": stats.lines, "seconds": seconds,
            "rate": stats.lines / seconds, "busy": (busy1 - busy0) / seconds}


def test_bench_stream() -> None:
    print(f"\nmachine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}")
    print(f"{LINES} moves of 0.05 mm at 3000 mm/min, sim://grbl at 115200 baud, real time")
    print(f"{'mode':<20} {'USB latency':>11} {'lines':>6} {'time s':>7} {'lines/s':>8} {'line busy':>9}")
    results = []
    for latency in (0.0, 1.0):
        pair = [run(mode, latency) for mode in ("character counting", "send-response")]
        for r in pair:
            print(f"{r['mode']:<20} {r['latency']:>9.0f}ms {r['lines']:>6} {r['seconds']:>7.3f} "
                  f"{r['rate']:>8.0f} {r['busy'] * 100:>8.1f}%")
        ratio = pair[0]["rate"] / pair[1]["rate"]
        print(f"{'':<20} {'':>11} character counting / send-response = {ratio:.2f}x")
        results.append((pair, ratio))
    for pair, ratio in results:
        assert pair[0]["busy"] >= 0.90, f"character counting kept the line only {pair[0]['busy']:.0%} busy"
        assert ratio > 1.0


if __name__ == "__main__":
    test_bench_stream()

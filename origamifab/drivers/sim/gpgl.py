"""A simulated GP-GL cutter, Graphtec / Silhouette dialect (URL sim://gpgl).

Place in the pipeline: the far end of the GP-GL streamer (drivers/gpgl_stream.py) in tests.
On top of the buffer and executor of sim/plotter.py:
- ESC EOT (1b 04) initialises (buffer cleared); ESC ENQ (1b 05) asks the status, answered at
  once, never buffered: "0" ready, "1" moving (or commands still buffered), "2" no media loaded,
  each followed by ETX (03).
- commands end with ETX: FG (firmware name, answered with ETX), M y,x (move), D y,x[,y,x...]
  (draw: tool down), !n (speed, cm/s), FX n (force), FC n (blade offset), J n (tool), H (home),
  and page set-up commands (FN, FU, TB, \\, Z, FE, FF...) accepted. Coordinates are y first, 20 units
  per mm. Tool-down moves are recorded in mm as (x, y).
URL query: media=0 (no media loaded), name (FG answer), buffer (4096), baud (9600), bed=WxH,
flow=none|xon (default none),
travel (mm/s), silence=K, garbage=K, unload=K (media gone from command K on), disconnect=N;
`units` (default 20 per mm).
"""

from __future__ import annotations

from .plotter import PlotterDevice
from .port import float_option, int_option

ESC, EOT, ENQ, ETX = 0x1B, 0x04, 0x05, 0x03


class GpglDevice(PlotterDevice):
    default_baud = 9600
    default_buffer = 4096
    default_flow = "none"  # Silhouette (USB) and Graphtec on RTS/CTS send no XON/XOFF

    def __init__(self, options: dict[str, str]):
        super().__init__(options)
        self.units = float_option(options, "units", 20.0)
        self.media = bool(int_option(options, "media", 1))
        self.fault_unload = int_option(options, "unload", None)
        self.firmware = options.get("name", "CAMEO 4 V1.10")
        self.after_esc = False
        self.speed = 100.0  # mm/s (!10)
        self.force: float | None = None
        self.offset = 0.0
        self.tool = 1
        self.inits = 0
        self.ignored: list[str] = []

    def intercept(self, byte: int, t: float) -> bool:
        if self.after_esc:
            self.after_esc = False
            if byte == EOT:
                self.buffer.clear()
                self.inits += 1
                self.pos = (0.0, 0.0)
                return True
            if byte == ENQ:
                code = 2 if not self.media else (0 if self.idle() else 1)
                self.say(f"{code}".encode() + bytes([ETX]), t)
                return True
            return True
        if byte == ESC:
            self.after_esc = True
            return True
        return False

    def split(self) -> tuple[bytes, int] | None:
        i = self.buffer.find(bytes([ETX]))
        if i < 0:
            return None
        return bytes(self.buffer[:i]), i + 1

    def execute(self, command: bytes, t: float) -> float:
        if self.fault_unload is not None and self.commands >= self.fault_unload:
            self.media = False  # the sheet was pulled out / the mat unloaded
        text = command.decode("latin-1").strip()
        if not text:
            return 0.0
        if text.startswith("FG"):
            self.say(self.firmware.ljust(17).encode() + bytes([ETX]), t)
            return 0.0
        head = text[0]
        if head in "MD" and not text[:2] in ("MO",):
            if not self.media:
                return 0.0
            try:
                nums = [float(v) for v in text[1:].split(",") if v.strip()]
            except ValueError:
                self.ignored.append(text)
                return 0.0
            duration = 0.0
            for k in range(0, len(nums) - 1, 2):
                y, x = nums[k] / self.units, nums[k + 1] / self.units
                duration += self.move(x, y, head == "D", self.speed)
            return duration
        if head == "!":
            try:
                self.speed = float(text[1:].split(",")[0]) * 10.0
            except ValueError:
                self.ignored.append(text)
        elif text.startswith("FX"):
            self.force = float(text[2:].split(",")[0] or 0)
        elif text.startswith("FC"):
            self.offset = float(text[2:].split(",")[0] or 0)
        elif head == "J":
            self.tool = int(float(text[1:] or 1))
        elif head == "H":
            return self.move(0.0, 0.0, False, self.travel_speed)
        else:
            self.ignored.append(text)
        return 0.0002


def make_device(options: dict[str, str]) -> GpglDevice:
    return GpglDevice(options)

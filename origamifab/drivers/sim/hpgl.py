"""A simulated HP-GL plotter/cutter (URL sim://hpgl), modelled on HP's and Graphtec's firmware.

Place in the pipeline: the far end of the HP-GL streamer (drivers/hpgl_stream.py) in tests.
On top of the buffer, executor and XON/XOFF of sim/plotter.py it understands:
- device-control escapes, acted on at arrival, never buffered: ESC.B (free buffer bytes),
  ESC.L (buffer size), ESC.E (last I/O error, then cleared: 16 = buffer overflow, bytes lost),
  ESC.O (status: 8 when idle and empty), ESC.K (discard the buffer), ESC.R (reset),
  ESC.@ / ESC.P / ESC.M / ESC.N / ESC.H / ESC.I (handshake setup, accepted);
  answers end with CR.
- HP-GL: IN, SP, PU, PD, PA, PR, VS (cm/s), FS, DF, and the output commands OI (model id),
  OS, OE, OA; unknown mnemonics set error 1 (read with OE).
Coordinates are plotter units (`units` per mm, default 40); tool-down moves are recorded in mm.
URL query: units, buffer (1024), baud (9600), model (OI answer, default 7475A), bed=WxH,
flow=xon|none, xoff_at, xon_at, travel (mm/s), silence=K, garbage=K, disconnect=N.
"""

from __future__ import annotations

from .plotter import PlotterDevice
from .port import float_option

ESC = 0x1B


class HpglDevice(PlotterDevice):
    default_baud = 9600

    def __init__(self, options: dict[str, str]):
        super().__init__(options)
        self.units = float_option(options, "units", 40.0)
        self.model = options.get("model", "7475A")
        self.io_error = 0
        self.hpgl_error = 0
        self.escape: bytearray | None = None
        self.pen = 0
        self.absolute = True
        self.down = False
        self.speed = 100.0  # mm/s (VS 10)
        self.force: float | None = None
        self.unknown: list[str] = []
        self.continuing: bytes | None = None  # mnemonic of a command whose rest is still coming

    # -- device control ----------------------------------------------------------------------
    def intercept(self, byte: int, t: float) -> bool:
        if self.escape is None:
            if byte == ESC:
                self.escape = bytearray()
                return True
            return False
        self.escape.append(byte)
        seq = bytes(self.escape)
        if seq == b".":
            return True
        if len(seq) >= 2 and seq[0:1] == b".":
            letter = chr(seq[1])
            if letter in "@PMNHIST":  # take parameters up to ':'
                if byte != ord(":") and len(seq) < 40:
                    return True
            self.escape = None
            self._device_control(letter, t)
            return True
        self.escape = None
        self.io_error = 11  # invalid byte after ESC
        return True

    def _device_control(self, letter: str, t: float) -> None:
        if letter == "B":
            self.say(f"{self.free()}\r".encode(), t)
        elif letter == "L":
            self.say(f"{self.capacity}\r".encode(), t)
        elif letter == "E":
            self.say(f"{self.io_error}\r".encode(), t)
            self.io_error = 0
        elif letter == "O":
            self.say(f"{8 if self.idle() else 0}\r".encode(), t)
        elif letter == "K":
            self.buffer.clear()
            self.continuing = None
        elif letter == "R":
            self.buffer.clear()
            self.continuing = None
            self._init()

    def on_overflow(self) -> None:
        self.io_error = 16

    def _init(self) -> None:
        self.absolute, self.down, self.speed, self.pen = True, False, 100.0, 0

    # -- buffered HP-GL ----------------------------------------------------------------------
    def split(self) -> tuple[bytes, int] | None:
        """The next command, or its first complete coordinate pair: the firmware parses as bytes
        come, so a PD longer than the buffer still runs (the rest continues as the same command)."""
        buf = self.buffer
        i = 0
        if self.continuing is None:
            while i < len(buf) and buf[i] in b" \r\n\t;":
                i += 1
            if i + 2 > len(buf):
                return (b"", i) if i and i == len(buf) else None
            name = bytes(buf[i:i + 2])
            i += 2
        else:
            name = self.continuing
        j = i
        while j < len(buf):
            c = buf[j]
            if c == ord(";") or c == 0x0A or chr(c).isalpha():
                self.continuing = None
                end = j + 1 if c in (ord(";"), 0x0A) else j
                return name + bytes(buf[i:j]), end
            j += 1
        if name.upper() in (b"PU", b"PD", b"PA", b"PR"):
            commas = [k for k in range(i, len(buf)) if buf[k] == ord(",")]
            if len(commas) >= 2:  # one complete pair "x,y," can run now
                cut = commas[1]
                self.continuing = name
                return name + bytes(buf[i:cut]), cut + 1
        return None

    def execute(self, command: bytes, t: float) -> float:
        if not command:
            return 0.0
        text = command.decode("latin-1")
        name = text[:2].upper()
        try:
            params = [float(v) for v in text[2:].replace(" ", ",").split(",") if v.strip()]
        except ValueError:
            self.hpgl_error = 3
            return 0.0
        duration = 0.0002
        if name == "IN":
            self._init()
        elif name == "DF":
            self.absolute = True
        elif name == "SP":
            self.pen = int(params[0]) if params else 0
        elif name == "VS":
            if params:
                self.speed = params[0] * 10.0
        elif name == "FS":
            if params:
                self.force = params[0]
        elif name in ("PA", "PR"):
            self.absolute = name == "PA"
            duration += self._moves(params, self.down)
        elif name in ("PU", "PD"):
            self.down = name == "PD"
            duration += self._moves(params, self.down)
        elif name == "OI":
            self.say(f"{self.model}\r".encode(), t)
        elif name == "OS":
            self.say(f"{8 + (32 if self.hpgl_error else 0)}\r".encode(), t)
        elif name == "OE":
            self.say(f"{self.hpgl_error}\r".encode(), t)
            self.hpgl_error = 0
        elif name == "OA":
            x, y = (round(v * self.units) for v in self.pos)
            self.say(f"{x},{y},{1 if self.down else 0}\r".encode(), t)
        else:
            self.unknown.append(name)
            self.hpgl_error = 1
        return duration

    def _moves(self, params: list[float], down: bool) -> float:
        if len(params) % 2:
            self.hpgl_error = 2
            params = params[:-1]
        duration = 0.0
        for k in range(0, len(params), 2):
            x, y = params[k] / self.units, params[k + 1] / self.units
            if not self.absolute:
                x, y = self.pos[0] + x, self.pos[1] + y
            duration += self.move(x, y, down and self.pen != 0, self.speed)
        return duration


def make_device(options: dict[str, str]) -> HpglDevice:
    return HpglDevice(options)

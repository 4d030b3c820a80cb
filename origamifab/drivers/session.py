"""One connection to one machine, the same way for every protocol: prepare, check, frame, run.

Place in the pipeline: the `send` stage as the CLI (`origamifab cut`) and library users drive it.
A Session wraps a streamer (grbl.Grbl, hpgl_stream.HpglStreamer, gpgl_stream.GpglStreamer) with
what the machine profile says: flow control, the laser's S range, the bed. Programs are what the
encoders return (lists of commands as bytes); `first` (0-based) resumes a program part-way, after
re-sending the state in force there. Faults are StreamFault (a DeviceError) with the
line to resume from.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from ..errors import DeviceError, StreamFault, UserError
from ..fab.machine import Machine
from . import gcode_track
from .gpgl_stream import GpglStreamer
from .gpgl_stream import commands_of as gpgl_commands
from .grbl import CommandError, Grbl
from .hpgl_stream import HpglStreamer
from .hpgl_stream import commands_of as hpgl_commands
from .progress import ProgressCallback
from .resume import gpgl_preamble, hpgl_preamble
from .serial_io import DeviceIO

Interrupt = Callable[[Any], str]


@dataclass
class SessionOptions:
    timeout: float = 10.0  # s without an answer before a fault
    home: bool = False  # GRBL: home ($H) when the controller is locked after reset
    set_laser_mode: bool = False  # GRBL: write $32=1 when laser mode is off
    ignore_laser_mode: bool = False  # GRBL: run a laser job without laser mode


def _close_quietly(io: DeviceIO) -> None:
    """Close a session's port; a port that is already gone is not an error at this point."""
    try:
        io.port.close()
    except OSError:
        pass


class GrblSession:
    """A GRBL laser."""

    unit = "line"

    def __init__(self, port: Any, machine: Machine, options: SessionOptions):
        self.machine = machine
        self.options = options
        self.grbl = Grbl(port, name=f"GRBL ({machine.name})", timeout=options.timeout)
        self.settings: dict[int, float] = {}

    def prepare(self) -> str:
        banner = self.grbl.reset()
        st = self.grbl.status()
        if st.state.startswith("Alarm"):
            if not self.options.home:
                raise DeviceError("GRBL is locked in alarm after a reset (homing is enabled): home it "
                                  "with --home, or, if you know the position is right, unlock it with "
                                  "$X in a terminal; then run again")
            self.grbl.command("$H", wait=120.0)
        self.settings = self.grbl.settings()
        if self.machine.laser is not None and self.settings.get(32, 0) != 1:
            if self.options.set_laser_mode:
                self.grbl.command("$32=1")  # send-response: GRBL pauses reception to write EEPROM
                self.settings = self.grbl.settings()
            elif not self.options.ignore_laser_mode:
                raise DeviceError("GRBL laser mode is off ($32=0): the laser would stop at every power "
                                  "change and burn dots; send \"$32=1\" (or run again with "
                                  "--set-laser-mode), or pass --ignore-laser-mode to run anyway")
        return banner

    def lines(self, program: list[bytes]) -> list[str]:
        text = [c.decode("ascii", "replace").rstrip("\r\n") for c in program]
        if self.machine.laser is not None and 30 in self.settings:
            text = gcode_track.rescale_power(text, self.machine.laser.s_max, self.settings[30])
        return text

    def _check_travel(self, lines: list[str]) -> None:
        box = gcode_track.all_bounds(lines)
        if box is None or 130 not in self.settings:
            return
        w, h = self.settings[130], self.settings[131]
        x0, y0, x1, y1 = box
        if x0 < -1e-6 or y0 < -1e-6 or x1 > w + 1e-6 or y1 > h + 1e-6:
            raise DeviceError(f"the job reaches X{x0:.1f}..{x1:.1f} Y{y0:.1f}..{y1:.1f} mm but the "
                              f"machine travels 0..{w:g} x 0..{h:g} ($130/$131); fix the profile's bed "
                              f"or the placement")

    def check(self, program: list[bytes]) -> None:
        lines = self.lines(program)
        self._check_travel(lines)
        errors = self.grbl.check(lines)
        if errors:
            n, text, code = errors[0]
            from .grbl_codes import error_meaning

            raise DeviceError(f"check mode found {len(errors)} error(s); first: line {n}: {text}: "
                              f"error:{code} ({error_meaning(code)}); nothing was run")

    def frame(self, program: list[bytes]) -> None:
        box = gcode_track.burn_bounds(self.lines(program))
        if box is None:
            return
        x0, y0, x1, y1 = box
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
        feed = self.machine.travel_speed * 60
        frame = ["M5", "G21", "G90"] + [f"G0X{x:.3f}Y{y:.3f}" if i == 0 else f"G1X{x:.3f}Y{y:.3f}S0F{feed:g}"
                                        for i, (x, y) in enumerate(corners)]
        self.grbl.stream(frame, side="frame")
        self.grbl.wait_idle("tracing the frame")

    def run(self, program: list[bytes], *, first: int = 0, side: str = "A",
            progress: ProgressCallback | None = None, on_interrupt: Interrupt | None = None) -> None:
        lines = self.lines(program)
        self._check_travel(lines)
        if first > 0:
            state = gcode_track.states(lines)[first]
            self.grbl.stream(gcode_track.resume_preamble(state), side=side)
        self.grbl.stream(lines, first=first, side=side, progress=progress, on_interrupt=on_interrupt)
        try:
            self.grbl.wait_idle()
        except DeviceError as exc:
            self.grbl.stop()
            raise StreamFault(str(exc), said=self.grbl.status_now.state, resume_line=len(lines),
                              done=len(lines), total=len(lines)) from None

    def close(self) -> None:
        _close_quietly(self.grbl.io)


class HpglSession:
    """An HP-GL plotter or cutter."""

    unit = "command"

    def __init__(self, port: Any, machine: Machine, options: SessionOptions):
        s = machine.serial
        flow = "poll" if (s is None or s.buffer_polling) else s.flow_control
        self.machine = machine
        self.streamer = HpglStreamer(port, flow=flow, name=f"HP-GL ({machine.name})",
                                     timeout=options.timeout, per_mm=machine.per_mm)

    def prepare(self) -> str:
        return self.streamer.identify()

    def check(self, program: list[bytes]) -> None:
        """HP-GL has no check mode (GRBL's $C is the only one): a UserError, not a silent pass."""
        raise UserError("HP-GL has no check mode (only GRBL has one, $C); run the job without it")

    def frame(self, program: list[bytes]) -> None:
        xs, ys = [], []
        for c in hpgl_commands([p.decode("ascii") for p in program]):
            if c[:2] == "PD":
                nums = [float(v) for v in c[2:-1].split(",") if v]
                xs += nums[0::2]
                ys += nums[1::2]
        if not xs:
            return
        x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
        moves = [f"PU{x:g},{y:g};" for x, y in [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]]
        self.streamer.run(["IN;", "PA;", *moves, "PU0,0;"], side="frame")

    def run(self, program: list[bytes], *, first: int = 0, side: str = "A",
            progress: ProgressCallback | None = None, on_interrupt: Interrupt | None = None) -> None:
        commands = hpgl_commands([p.decode("ascii") for p in program])
        pre = hpgl_preamble(commands, first) if first > 0 else []
        self.streamer.run(commands, first=first, preamble=pre, side=side, progress=progress,
                          on_interrupt=on_interrupt)

    def close(self) -> None:
        _close_quietly(self.streamer.io)


class GpglSession:
    """A GP-GL cutter (Graphtec, Silhouette)."""

    unit = "command"

    def __init__(self, port: Any, machine: Machine, options: SessionOptions):
        self.machine = machine
        from .usb_port import UsbPort

        chunk = min(1024, machine.serial.buffer_size // 2) if machine.serial else 1024
        flow = "usb" if isinstance(port, UsbPort) else (machine.serial.flow_control if machine.serial else "none")
        self.streamer = GpglStreamer(port, name=f"GP-GL ({machine.name})", timeout=options.timeout,
                                     chunk=chunk, flow=flow, per_mm=machine.per_mm)

    def prepare(self) -> str:
        self.streamer.init()
        self.streamer.wait_ready()
        return self.streamer.identify()

    def check(self, program: list[bytes]) -> None:
        """GP-GL has no check mode (GRBL's $C is the only one): a UserError, not a silent pass."""
        raise UserError("GP-GL has no check mode (only GRBL has one, $C); run the job without it")

    def frame(self, program: list[bytes]) -> None:
        ys, xs = [], []
        for c in gpgl_commands(program):
            if c[:1] == b"D":
                nums = [float(v) for v in c[1:-1].split(b",") if v]
                ys += nums[0::2]
                xs += nums[1::2]
        if not xs:
            return
        y0, y1, x0, x1 = min(ys), max(ys), min(xs), max(xs)
        moves = [f"M{y:g},{x:g}" for y, x in [(y0, x0), (y0, x1), (y1, x1), (y1, x0), (y0, x0)]]
        self.streamer.run(moves + ["M0,0"], side="frame")

    def run(self, program: list[bytes], *, first: int = 0, side: str = "A",
            progress: ProgressCallback | None = None, on_interrupt: Interrupt | None = None) -> None:
        commands = gpgl_commands(program)
        pre = gpgl_preamble(commands, first) if first > 0 else []
        self.streamer.run(commands, first=first, preamble=pre, side=side, progress=progress,
                          on_interrupt=on_interrupt)

    def close(self) -> None:
        _close_quietly(self.streamer.io)


SESSIONS = {"gcode": GrblSession, "hpgl": HpglSession, "gpgl": GpglSession}


def open_session(url: str, machine: Machine, options: SessionOptions | None = None):
    """Open the device at `url` for `machine` and return its Session (not yet prepared)."""
    from .transport import open_port

    opts = options or SessionOptions(timeout=machine.serial.timeout if machine.serial else 10.0)
    port = open_port(url, machine)
    return SESSIONS[machine.protocol](port, machine, opts)


__all__ = ["CommandError", "GpglSession", "GrblSession", "HpglSession", "SessionOptions",
           "StreamFault", "open_session"]

"""Machine profiles: the Machine type and its strict TOML loader (DESIGN.md, plan stage input).

A profile is one TOML file (schema: origamifab/machines/README.md). Profiles come from three
places, later ones overriding earlier ones of the same name: the built-ins shipped in
`origamifab/machines/`, the user's `$XDG_CONFIG_HOME/origamifab/machines/*.toml` (default
`~/.config/origamifab/machines/`), and a path given directly. Loading is strict: an unknown key,
a missing key, a wrong type or a value out of range is a UserError naming the file, the key and
what was expected (with the closest known key for a typo).

The Machine also owns the one coordinate change every later stage needs: between the *view*
frame (the bed seen from above, origin at its lower-left corner, x right, y up, mm) in which
`plan` lays the sheet out, and the machine's own frame (origin corner and axis directions of the
profile) in which a Job's strokes are given.
"""

from __future__ import annotations

import difflib
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..errors import UserError

OPERATIONS = ("score-mountain", "score-valley", "perforate", "cut", "draw")
PROTOCOLS = ("hpgl", "gpgl", "gcode")
CORNERS = ("lower-left", "upper-left", "lower-right", "upper-right")
REGISTRATION = ("marks", "hole-flip", "corner", "none")
BAUDS = (300, 600, 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 250000, 460800,
         921600, 1000000)


@dataclass(frozen=True)
class Operation:
    """One operation block: how the tool runs for scoring, perforating, cutting or drawing."""

    name: str
    speed: float  # mm/s, tool down
    passes: int  # times each stroke is run
    tool: int  # pen / tool holder number
    dash_on: float  # mm of each dash; 0 = solid
    dash_off: float  # mm gap between dashes
    stop_short: float  # mm kept free each side of a crease intersection
    prepares: str | None  # fold the scored side becomes: "mountain", "valley", "either"; None for cut/draw
    force: float | None = None  # plotters / cutters, device units
    power: float | None = None  # lasers, 0..1
    offset: float = 0.0  # blade offset, mm (GPGL FC)

    @property
    def dashed(self) -> bool:
        return self.dash_on > 0 and self.dash_off > 0


@dataclass(frozen=True)
class Bed:
    width: float
    height: float
    origin: str  # corner of the machine origin, seen from above
    x_axis: str  # "right" | "left"
    y_axis: str  # "up" | "down"
    margin: float  # mm kept free along the bed's edges


@dataclass(frozen=True)
class SerialSettings:
    baud: int
    bytesize: int
    parity: str  # "none" | "even" | "odd"
    stopbits: float
    flow_control: str  # "none" | "xonxoff" | "rtscts"
    buffer_polling: bool  # HP-GL ESC.B free-buffer polling
    buffer_size: int  # device receive buffer, bytes
    timeout: float  # s without an answer before the driver gives up


@dataclass(frozen=True)
class UsbSettings:
    vendor_id: int
    product_id: int
    endpoint_out: int
    endpoint_in: int


@dataclass(frozen=True)
class Registration:
    method: str  # "marks" | "hole-flip" | "corner" | "none"
    sides: str  # default: "one" or "two"
    tolerance: float  # mm: how far the back side may land from the front
    clearance: float  # mm of bed kept free around the sheet (marks, hole frame)
    mark_size: float = 0.0  # marks: L-mark leg length, mm
    mark_square: float = 0.0  # marks: filled square side, mm
    mark_inset: float = 0.0  # marks: distance of the marks outside the sheet's edge, mm


@dataclass(frozen=True)
class Laser:
    s_max: float  # GRBL $30
    s_min: float  # GRBL $31
    mode: str  # "M4" dynamic or "M3" constant power


@dataclass(frozen=True)
class Machine:
    """A machine profile, validated."""

    name: str
    description: str
    protocol: str
    connection: str  # "serial" | "usb"
    per_mm: float  # device units per mm (G-code: 1/per_mm is the coordinate rounding)
    bed: Bed
    travel_speed: float  # mm/s tool up
    acceleration: float  # mm/s^2, 0 when unknown
    speed_range: tuple[float, float]  # mm/s the device accepts
    flip_axis: str  # "x" or "y": the sheet turns over about its centre line parallel to this axis
    registration: Registration
    operations: dict[str, Operation]
    serial: SerialSettings | None = None
    usb: UsbSettings | None = None
    laser: Laser | None = None
    source: str = ""  # file the profile came from

    @property
    def resolution(self) -> float:
        """Smallest step the device resolves, mm."""
        return 1.0 / self.per_mm

    def to_machine(self, pts: np.ndarray) -> np.ndarray:
        """View frame (bed from above, lower-left origin, x right, y up) -> machine frame, mm."""
        pts = np.asarray(pts, dtype=np.float64)
        out = pts.copy()
        if self.bed.x_axis == "left":
            out[..., 0] = self.bed.width - pts[..., 0]
        if self.bed.y_axis == "down":
            out[..., 1] = self.bed.height - pts[..., 1]
        return out

    def to_view(self, pts: np.ndarray) -> np.ndarray:
        """Machine frame -> view frame (the change is its own inverse)."""
        return self.to_machine(pts)


# --- schema -------------------------------------------------------------------------------------

Check = Callable[[Any], str | None]  # returns what was expected, or None if the value is fine


@dataclass(frozen=True)
class Key:
    kind: type | tuple[type, ...]
    required: bool = True
    check: Check | None = None
    expect: str = ""


def _num_range(lo: float | None = None, hi: float | None = None, lo_open: bool = False) -> Check:
    def check(v: Any) -> str | None:
        if lo is not None and (v <= lo if lo_open else v < lo):
            return f"a number {'>' if lo_open else '>='} {lo}" + (f" and <= {hi}" if hi is not None else "")
        if hi is not None and v > hi:
            return f"a number <= {hi}" + (f" and {'>' if lo_open else '>='} {lo}" if lo is not None else "")
        return None
    return check


def _choice(*options: Any) -> Check:
    def check(v: Any) -> str | None:
        return None if v in options else "one of " + ", ".join(repr(o) for o in options)
    return check


def _pair(lo: float = 0.0) -> Check:
    def check(v: Any) -> str | None:
        if len(v) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            return "a list of two numbers [min, max]"
        if v[0] < lo or v[1] < v[0]:
            return f"[min, max] with {lo} <= min <= max"
        return None
    return check


def _dash(v: Any) -> str | None:
    if len(v) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        return "a list [on, off] of two lengths in mm"
    on, off = v
    if on < 0 or off < 0 or ((on == 0) != (off == 0)):
        return "[on, off] with both > 0 for a dashed line, or [0, 0] for a solid one"
    return None


NUM = (int, float)
POS = _num_range(0, lo_open=True)
NONNEG = _num_range(0)

TOP = {
    "name": Key(str), "description": Key(str), "protocol": Key(str, check=_choice(*PROTOCOLS)),
    "connection": Key(str, check=_choice("serial", "usb")),
    "units": Key(dict), "bed": Key(dict), "motion": Key(dict), "limits": Key(dict),
    "serial": Key(dict, required=False), "usb": Key(dict, required=False),
    "laser": Key(dict, required=False), "flip": Key(dict), "registration": Key(dict),
    "operations": Key(dict),
}
SECTIONS: dict[str, dict[str, Key]] = {
    "units": {"per_mm": Key(NUM, check=POS, expect="device units per mm")},
    "bed": {
        "width": Key(NUM, check=POS), "height": Key(NUM, check=POS),
        "origin": Key(str, check=_choice(*CORNERS)),
        "x_axis": Key(str, check=_choice("right", "left")),
        "y_axis": Key(str, check=_choice("up", "down")),
        "margin": Key(NUM, check=NONNEG),
    },
    "motion": {
        "travel_speed": Key(NUM, check=POS, expect="mm/s"),
        "acceleration": Key(NUM, check=NONNEG, expect="mm/s^2 (0 if unknown)"),
    },
    "limits": {"speed": Key(list, check=_pair(0)), "force": Key(list, required=False, check=_pair(0))},
    "serial": {
        "baud": Key(int, check=_choice(*BAUDS)), "bytesize": Key(int, check=_choice(5, 6, 7, 8)),
        "parity": Key(str, check=_choice("none", "even", "odd", "mark", "space")),
        "stopbits": Key(NUM, check=_choice(1, 1.5, 2)),
        "flow_control": Key(str, check=_choice("none", "xonxoff", "rtscts")),
        "buffer_polling": Key(bool), "buffer_size": Key(int, check=_num_range(16, 1 << 24)),
        "timeout": Key(NUM, check=POS, expect="seconds"),
    },
    "usb": {
        "vendor_id": Key(int, check=_num_range(0, 0xFFFF)), "product_id": Key(int, check=_num_range(0, 0xFFFF)),
        "endpoint_out": Key(int, check=_num_range(0, 0xFF)), "endpoint_in": Key(int, check=_num_range(0, 0xFF)),
    },
    "laser": {
        "s_max": Key(NUM, check=POS, expect="the $30 value"), "s_min": Key(NUM, check=NONNEG, expect="the $31 value"),
        "mode": Key(str, check=_choice("M4", "M3")),
    },
    "flip": {"axis": Key(str, check=_choice("x", "y"))},
    "registration": {
        "method": Key(str, check=_choice(*REGISTRATION)),
        "sides": Key(str, check=_choice("one", "two"), expect="the default of --sides"),
        "tolerance": Key(NUM, check=POS, expect="mm"),
        "clearance": Key(NUM, check=NONNEG, expect="mm"),
        "mark_size": Key(NUM, required=False, check=POS), "mark_square": Key(NUM, required=False, check=POS),
        "mark_inset": Key(NUM, required=False, check=NONNEG),
    },
}
OPERATION_KEYS = {
    "speed": Key(NUM, check=POS, expect="mm/s"), "passes": Key(int, check=_num_range(1, 20)),
    "tool": Key(int, check=_num_range(0, 16)), "dash": Key(list, check=_dash),
    "stop_short": Key(NUM, check=_num_range(0, 50), expect="mm"),
    "prepares": Key(str, required=False, check=_choice("mountain", "valley", "either")),
    "force": Key(NUM, required=False, check=POS), "power": Key(NUM, required=False, check=_num_range(0, 1, lo_open=True)),
    "offset": Key(NUM, required=False, check=_num_range(0, 5), expect="mm"),
}


def _type_name(kind: type | tuple[type, ...]) -> str:
    names = {str: "a string", int: "an integer", float: "a number", bool: "true or false",
             dict: "a table", list: "a list"}
    if kind == NUM:
        return "a number"
    return names.get(kind, str(kind)) if isinstance(kind, type) else " or ".join(names[k] for k in kind)


class _Checker:
    """Validates one parsed profile against the schema, raising UserError on the first problem."""

    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, where: str, message: str) -> None:
        raise UserError(f"{self.file}: {where}: {message}")

    def table(self, data: dict, schema: dict[str, Key], where: str) -> dict:
        for key in data:
            if key not in schema:
                close = difflib.get_close_matches(key, list(schema), n=1)
                hint = f"; did you mean {close[0]!r}?" if close else f"; expected one of {', '.join(schema)}"
                self.fail(_join(where, key), f"unknown key{hint}")
        for key, spec in schema.items():
            path = _join(where, key)
            if key not in data:
                if spec.required:
                    self.fail(path, f"missing; expected {spec.expect or _type_name(spec.kind)}")
                continue
            value = data[key]
            ok_type = isinstance(value, spec.kind) and not (isinstance(value, bool) and spec.kind is not bool)
            if not ok_type:
                self.fail(path, f"is {value!r}; expected {_type_name(spec.kind)}"
                          + (f" ({spec.expect})" if spec.expect else ""))
            if spec.check is not None:
                problem = spec.check(value)
                if problem:
                    self.fail(path, f"is {value!r}; expected {problem}" + (f" ({spec.expect})" if spec.expect else ""))
        return data


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def parse_profile(data: dict, file: str) -> Machine:
    """Validate a parsed TOML profile and build its Machine; UserError on any problem."""
    ck = _Checker(file)
    ck.table(data, TOP, "")
    for section, schema in SECTIONS.items():
        if section in data:
            ck.table(data[section], schema, section)
    _check_sections(ck, data)
    ops_data = data["operations"]
    for op in ops_data:
        if op not in OPERATIONS:
            close = difflib.get_close_matches(op, OPERATIONS, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; expected one of {', '.join(OPERATIONS)}"
            ck.fail(f"operations.{op}", f"unknown operation{hint}")
    operations: dict[str, Operation] = {}
    for op in OPERATIONS:
        where = f"operations.{op}"
        if op not in ops_data:
            ck.fail(where, f"missing; every profile needs the blocks {', '.join(OPERATIONS)}")
        block = ops_data[op]
        if not isinstance(block, dict):
            ck.fail(where, "expected a table")
        ck.table(block, OPERATION_KEYS, where)
        _check_operation(ck, op, block, data["limits"], data["protocol"])
        operations[op] = _operation(op, block)
    return _machine(data, operations, file)


def _check_sections(ck: "_Checker", data: dict) -> None:
    """The rules between a profile's sections: the connection's table, [laser] for G-code lasers
    only, GPGL's force limits, axes that point into the bed, registration that a two-sided job
    can use."""
    protocol, connection = data["protocol"], data["connection"]
    if connection not in data:
        ck.fail(connection, f"missing; a profile with connection = {connection!r} needs a [{connection}] table")
    if protocol == "gcode" and "laser" not in data:
        ck.fail("laser", "missing; a G-code laser profile needs [laser] with s_max, s_min and mode")
    if protocol != "gcode" and "laser" in data:
        ck.fail("laser", f"not used by protocol {protocol!r}; remove the [laser] table")
    if protocol == "gpgl" and "force" not in data["limits"]:
        ck.fail("limits.force", "missing; GPGL cutters need the device's [min, max] force (FX)")
    bed = data["bed"]
    want_x = "right" if bed["origin"].endswith("left") else "left"
    want_y = "up" if "lower" in bed["origin"] else "down"
    if bed["x_axis"] != want_x or bed["y_axis"] != want_y:
        ck.fail("bed", f"axes x_axis={bed['x_axis']!r}, y_axis={bed['y_axis']!r} do not point into the bed "
                f"from origin {bed['origin']!r}; expected x_axis={want_x!r}, y_axis={want_y!r}")
    reg = data["registration"]
    if reg["method"] == "none" and reg["sides"] == "two":
        ck.fail("registration.sides", "is 'two' but method is 'none'; a two-sided job needs registration")
    if reg["method"] == "marks":
        for key in ("mark_size", "mark_square", "mark_inset"):
            if key not in reg:
                ck.fail(f"registration.{key}", "missing; method 'marks' needs mark_size, mark_square and mark_inset (mm)")
        if reg["mark_inset"] + reg["mark_square"] > reg["clearance"]:
            ck.fail("registration.mark_inset", f"is {reg['mark_inset']}; expected mark_inset + mark_square <= "
                    f"clearance ({reg['clearance']}), so the marks fit beside the sheet")
        if protocol != "gpgl":
            ck.fail("registration.method", "is 'marks' but only GPGL cutters read registration marks; "
                    "expected 'hole-flip', 'corner' or 'none'")


def _check_operation(ck: "_Checker", op: str, block: dict, limits: dict, protocol: str) -> None:
    """One [operations.*] block against the limits and the protocol: speed in range, power for a
    laser and force for a cutter that sets it, what a score prepares."""
    where = f"operations.{op}"
    has_force = "force" in limits
    lo, hi = limits["speed"]
    if not lo <= block["speed"] <= hi:
        ck.fail(f"{where}.speed", f"is {block['speed']}; expected {lo}..{hi} mm/s (limits.speed)")
    if protocol == "gcode":
        if "power" not in block:
            ck.fail(f"{where}.power", "missing; a laser operation needs power (0..1 of full scale)")
        if "force" in block:
            ck.fail(f"{where}.force", "not used by a laser; give power (0..1) instead")
    else:
        if "power" in block:
            ck.fail(f"{where}.power", "only lasers have power; give force instead")
        if has_force and "force" not in block:
            ck.fail(f"{where}.force", f"missing; expected {limits['force'][0]}..{limits['force'][1]} (limits.force)")
        if not has_force and "force" in block:
            ck.fail(f"{where}.force", "this device sets no force (no limits.force); remove it")
        if has_force:
            flo, fhi = limits["force"]
            if not flo <= block["force"] <= fhi:
                ck.fail(f"{where}.force", f"is {block['force']}; expected {flo}..{fhi} (limits.force)")
    if op.startswith("score-") and "prepares" not in block:
        ck.fail(f"{where}.prepares", "missing; expected 'mountain' or 'valley': the fold the scored side becomes")
    if op.startswith("score-") and block["prepares"] == "either":
        ck.fail(f"{where}.prepares", "is 'either'; a score prepares 'mountain' or 'valley'")
    if op in ("cut", "draw") and "prepares" in block:
        ck.fail(f"{where}.prepares", f"not used by {op!r}; remove it")


def _operation(op: str, block: dict) -> Operation:
    """The Operation of a checked [operations.*] block."""
    on, off = block["dash"]
    return Operation(
        name=op, speed=float(block["speed"]), passes=int(block["passes"]), tool=int(block["tool"]),
        dash_on=float(on), dash_off=float(off), stop_short=float(block["stop_short"]),
        prepares=block.get("prepares", "either" if op == "perforate" else None),
        force=None if "force" not in block else float(block["force"]),
        power=None if "power" not in block else float(block["power"]),
        offset=float(block.get("offset", 0.0)),
    )


def _machine(data: dict, operations: dict[str, Operation], file: str) -> Machine:
    """The Machine of a checked profile."""
    protocol, connection = data["protocol"], data["connection"]
    bed, reg, limits = data["bed"], data["registration"], data["limits"]
    ser = data.get("serial")
    usb = data.get("usb")
    laser = data.get("laser")
    return Machine(
        name=data["name"], description=data["description"], protocol=protocol, connection=connection,
        per_mm=float(data["units"]["per_mm"]),
        bed=Bed(width=float(bed["width"]), height=float(bed["height"]), origin=bed["origin"],
                x_axis=bed["x_axis"], y_axis=bed["y_axis"], margin=float(bed["margin"])),
        travel_speed=float(data["motion"]["travel_speed"]),
        acceleration=float(data["motion"]["acceleration"]),
        speed_range=(float(limits["speed"][0]), float(limits["speed"][1])),
        flip_axis=data["flip"]["axis"],
        registration=Registration(
            method=reg["method"], sides=reg["sides"], tolerance=float(reg["tolerance"]), clearance=float(reg["clearance"]),
            mark_size=float(reg.get("mark_size", 0.0)), mark_square=float(reg.get("mark_square", 0.0)),
            mark_inset=float(reg.get("mark_inset", 0.0))),
        operations=operations,
        serial=None if ser is None else SerialSettings(
            baud=ser["baud"], bytesize=ser["bytesize"], parity=ser["parity"], stopbits=float(ser["stopbits"]),
            flow_control=ser["flow_control"], buffer_polling=ser["buffer_polling"],
            buffer_size=ser["buffer_size"], timeout=float(ser["timeout"])),
        usb=None if usb is None else UsbSettings(**usb),
        laser=None if laser is None else Laser(s_max=float(laser["s_max"]), s_min=float(laser["s_min"]),
                                               mode=laser["mode"]),
        source=file,
    )


# --- loading ------------------------------------------------------------------------------------

def builtin_dir() -> Path:
    """Folder of the profiles shipped with the package."""
    return Path(__file__).resolve().parent.parent / "machines"


def user_dir() -> Path:
    """Folder of the user's own profiles ($XDG_CONFIG_HOME/origamifab/machines)."""
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "origamifab" / "machines"


def load_profile(path: str | os.PathLike[str]) -> Machine:
    """Read and validate one profile file."""
    p = Path(path)
    shown = str(p)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise UserError(f"{shown}: cannot read machine profile ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{shown}: not valid TOML ({exc})") from None
    return parse_profile(data, shown)


def _profile_files() -> list[Path]:
    files = sorted(builtin_dir().glob("*.toml"))
    if user_dir().is_dir():
        files += sorted(user_dir().glob("*.toml"))
    return files


def list_machines() -> list[Machine]:
    """Every built-in and user profile, by name (a user profile replaces a built-in of its name)."""
    found: dict[str, Machine] = {}
    for f in _profile_files():
        m = load_profile(f)
        found[m.name] = m
    return [found[k] for k in sorted(found)]


def get_machine(name_or_path: str | os.PathLike[str]) -> Machine:
    """A profile by name (user profiles first, then built-ins) or by the path of a .toml file."""
    text = str(name_or_path)
    if text.endswith(".toml") or os.sep in text or Path(text).is_file():
        return load_profile(text)
    names: dict[str, Path] = {}
    for f in _profile_files():
        try:
            with open(f, "rb") as handle:
                name = tomllib.load(handle).get("name", f.stem)
        except (OSError, tomllib.TOMLDecodeError):
            name = f.stem
        names[str(name)] = f
    if text in names:
        return load_profile(names[text])
    close = difflib.get_close_matches(text, list(names), n=1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    raise UserError(f"no machine profile named {text!r}; {hint}known: {', '.join(sorted(names))} "
                    "(or pass the path of a .toml profile)")

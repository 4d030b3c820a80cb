"""Resume a plotter program from a command: re-send the settings in force there, move tool-up.

Place in the pipeline: the `send` stage's --start-line for HP-GL and GP-GL (GRBL's own resume
lives in gcode_track.resume_preamble). A plotter program is a list of commands; before command
N the machine must be in the state the earlier commands left it: initialised, the same tool,
speed and force, the tool up at the position where command N starts.
"""

from __future__ import annotations

HPGL_SETTINGS = ("IN", "DF", "PA", "PR", "SP", "VS", "FS")
GPGL_SETTINGS = ("FN", "TB", "J", "FC", "!", "FX", "\\", "Z")


def _numbers(text: str) -> list[float]:
    out = []
    for v in text.replace(" ", ",").split(","):
        try:
            out.append(float(v))
        except ValueError:
            continue
    return out


def hpgl_preamble(commands: list[str], first: int) -> list[str]:
    """Commands that put an HP-GL device where commands[first] expects it (absolute mode only)."""
    latest: dict[str, str] = {}
    pos: tuple[float, float] | None = None
    for c in commands[:first]:
        name = c[:2].upper()
        if name in HPGL_SETTINGS:
            latest[name] = c
        if name in ("PU", "PD", "PA"):
            nums = _numbers(c.rstrip(";")[2:])
            if len(nums) >= 2:
                pos = (nums[-2], nums[-1])
    out = [latest[n] for n in HPGL_SETTINGS if n in latest]
    if pos is not None:
        out.append(f"PU{pos[0]:g},{pos[1]:g};")
    else:
        out.append("PU;")
    return out


def _gpgl_name(c: str) -> str:
    for n in sorted(GPGL_SETTINGS, key=len, reverse=True):
        if c.startswith(n):
            return n
    return c[:1]


def gpgl_preamble(commands: list[bytes], first: int) -> list[bytes]:
    """Commands that put a GP-GL cutter where commands[first] expects it (M moves tool-up)."""
    latest: dict[str, bytes] = {}
    order: list[str] = []
    pos: bytes | None = None
    for raw in commands[:first]:
        c = raw.decode("latin-1").rstrip("\x03")
        name = _gpgl_name(c)
        if name in GPGL_SETTINGS:
            key = c if name == "TB" else name  # each TB mode is its own setting
            if key not in latest:
                order.append(key)
            latest[key] = raw
        if c[:1] in ("M", "D"):
            nums = _numbers(c[1:])
            if len(nums) >= 2:
                pos = f"M{nums[-2]:g},{nums[-1]:g}\x03".encode()
    return [latest[k] for k in order] + ([pos] if pos else [])

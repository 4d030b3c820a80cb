"""Find out what is at the end of a URL: a GRBL banner, an HP-GL OI answer, a GP-GL FG answer.

Place in the pipeline: before the `send` stage, when `origamifab cut` is run without --machine:
the answer picks the machine profile (or checks the one given). Probes are tried in turn, each
with its protocol's usual serial settings; a sim:// URL names its kind, which is tried first.
"""

from __future__ import annotations

import urllib.parse

from ..errors import DeviceError, UserError
from ..fab.machine import Machine, list_machines
from .gpgl_stream import GpglStreamer
from .grbl import Grbl
from .hpgl_stream import HpglStreamer
from .transport import open_port

ORDER = ("gcode", "gpgl", "hpgl")
SIM_KINDS = {"grbl": "gcode", "hpgl": "hpgl", "gpgl": "gpgl"}


def _probe(protocol: str, port, timeout: float) -> str:
    if protocol == "gcode":
        return Grbl(port, timeout=timeout).reset()
    if protocol == "gpgl":
        g = GpglStreamer(port, timeout=timeout)
        g.init()
        return g.identify()
    return HpglStreamer(port, flow="poll", timeout=timeout).identify()


def identify(url: str, timeout: float = 2.5) -> tuple[str, str]:
    """(protocol, what the device said); DeviceError when nothing answers."""
    order = list(ORDER)
    if url.lower().startswith("sim://"):
        hint = SIM_KINDS.get((urllib.parse.urlsplit(url).hostname or "").lower())
        if hint:
            order.remove(hint)
            order.insert(0, hint)
    for protocol in order:
        port = open_port(url, None, protocol=protocol)
        try:
            return protocol, _probe(protocol, port, timeout)
        except DeviceError:
            continue
        finally:
            try:
                port.close()
            except OSError:
                pass
    raise DeviceError(f"nothing at {url} answered as GRBL (banner), GP-GL (FG) or HP-GL (OI); check "
                      f"the connection, or name the machine with --machine")


def _matching(candidates: list[Machine], said: str) -> list[Machine]:
    words = [w.lower() for w in said.replace("[", " ").replace("]", " ").split() if len(w) >= 4]
    return [m for m in candidates
            if any(w in (m.name + " " + m.description).lower().replace("-", "") for w in words)]


def mismatch(machine: Machine, said: str) -> str | None:
    """A note when the device's own name fits other profiles and not the one chosen."""
    others = _matching([m for m in list_machines() if m.protocol == machine.protocol], said)
    if others and machine.name not in [m.name for m in others]:
        return (f"the device says {said!r}, which fits the profile {', '.join(m.name for m in others)} "
                f"better than {machine.name}; check --machine")
    return None


def pick_machine(protocol: str, said: str, url: str) -> Machine:
    """The profile for a device that speaks `protocol` and identified itself as `said`."""
    candidates = [m for m in list_machines() if m.protocol == protocol]
    matching = _matching(candidates, said)
    if len(matching) == 1:
        return matching[0]
    if len(candidates) == 1:
        return candidates[0]
    names = ", ".join(m.name for m in (matching or candidates)) or "none"
    raise UserError(f"the device at {url} speaks {protocol} ({said!r}); profiles that fit: {names}; "
                    f"choose one with --machine NAME")

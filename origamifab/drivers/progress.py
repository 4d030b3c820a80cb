"""Progress of a running job, reported through callbacks (percent, lines, time left, position).

Place in the pipeline: the streamers of the `send` stage call a ProgressCallback after every
acknowledged line and status report; the CLI shows it (`bar`), tests use it to watch or to
interrupt a job (raising KeyboardInterrupt from a callback acts as Ctrl-C).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Callable, TextIO


@dataclass
class Progress:
    """Where a stream is: `done` of `total` lines acknowledged on side `side`."""

    side: str
    done: int
    total: int
    elapsed: float  # s since the stream started
    state: str = ""  # device state when known (GRBL: Idle, Run, Hold:0 ...)
    position: tuple[float, float] | None = None  # machine mm when known

    @property
    def fraction(self) -> float:
        return self.done / self.total if self.total else 1.0

    @property
    def remaining(self) -> float | None:
        """Seconds left, extrapolated from the rate so far (None before the first line)."""
        if self.done <= 0 or self.elapsed <= 0:
            return None
        return self.elapsed / self.done * (self.total - self.done)


ProgressCallback = Callable[[Progress], None]


def _clock(seconds: float | None) -> str:
    if seconds is None:
        return "--:--"
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60:02d}:{s % 60:02d}"


def format_progress(p: Progress, width: int = 30) -> str:
    filled = int(round(p.fraction * width))
    where = f" at {p.position[0]:.1f},{p.position[1]:.1f}" if p.position else ""
    return (f"side {p.side} [{'#' * filled}{'.' * (width - filled)}] {p.fraction * 100:5.1f}% "
            f"line {p.done}/{p.total} left {_clock(p.remaining)}{where}")


class Bar:
    """A one-line progress bar on a terminal, redrawn at most `rate` times a second.

    On anything that is not a terminal it draws nothing (logs stay clean)."""

    def __init__(self, stream: TextIO | None = None, rate: float = 10.0):
        self.stream = stream or sys.stderr
        self.enabled = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.interval = 1.0 / rate
        self._last = 0.0
        self._shown = False

    def __call__(self, p: Progress) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.interval and p.done < p.total:
            return
        self._last = now
        self.stream.write("\r" + format_progress(p))
        self.stream.flush()
        self._shown = True

    def close(self) -> None:
        if self._shown:
            self.stream.write("\n")
            self.stream.flush()
            self._shown = False

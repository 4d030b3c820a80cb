"""Progress reports: fraction, time left, and the bar that only draws on a terminal."""

from __future__ import annotations

import io

from origamifab.drivers.progress import Bar, Progress, format_progress


def test_time_left_is_extrapolated_from_the_rate_so_far():
    p = Progress(side="front", done=25, total=100, elapsed=10.0, position=(12.0, 3.5))
    assert p.fraction == 0.25 and p.remaining == 30.0
    text = format_progress(p)
    assert "25.0%" in text and "line 25/100" in text and "left 00:30" in text and "12.0,3.5" in text
    assert Progress(side="a", done=0, total=10, elapsed=1.0).remaining is None


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_bar_draws_on_a_terminal_only():
    plain = io.StringIO()
    bar = Bar(plain)
    bar(Progress(side="front", done=10, total=10, elapsed=1.0))
    bar.close()
    assert plain.getvalue() == ""
    tty = _Tty()
    bar = Bar(tty)
    bar(Progress(side="front", done=10, total=10, elapsed=1.0))
    bar.close()
    assert tty.getvalue().startswith("\rside front [") and tty.getvalue().endswith("\n")

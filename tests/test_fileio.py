"""fileio: outputs are written whole or not at all, and a path that cannot be written gets a
one-line UserError (the commands check their outputs before the work)."""

from __future__ import annotations

import errno
import os

import pytest
from click.testing import CliRunner

from origamifab.cli import main
from origamifab.errors import UserError
from origamifab.fileio import atomic_open, check_writable, write_text

EXAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "examples")


def test_a_write_replaces_the_file_whole(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_open(target) as handle:
            handle.write("new, half")
            raise RuntimeError("stopped")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
    write_text(target, "new")
    assert target.read_text() == "new" and sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_paths_that_cannot_be_written_are_named(tmp_path):
    with pytest.raises(UserError, match=r"x\.fold: cannot write it, the folder .*missing does not exist"):
        check_writable(tmp_path / "missing" / "x.fold")
    with pytest.raises(UserError, match="it is a folder"):
        write_text(tmp_path, "x")
    (tmp_path / "file").write_text("")
    with pytest.raises(UserError, match="does not exist"):  # a file where the folder should be
        write_text(tmp_path / "file" / "x.txt", "x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_a_full_disk_is_said_and_leaves_nothing(tmp_path, monkeypatch):
    real = os.fdopen

    class Full:
        def __init__(self, handle):
            self.handle = handle

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

        def write(self, data):
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fdopen", lambda fd, *a, **k: Full(real(fd, *a, **k)))
    with pytest.raises(UserError, match=r"out\.fold: cannot write it \(the disk is full\); nothing was written"):
        write_text(tmp_path / "out.fold", "{}")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args", [
    ["design", os.path.join(EXAMPLES, "cube.obj"), "-o", "{tmp}/ok.fold", "-o", "{tmp}/no/x.svg"],
    ["design", os.path.join(EXAMPLES, "cube.obj"), "-o", "{tmp}/ok.fold", "--report", "{tmp}/no/r.json"],
    ["simplify", os.path.join(EXAMPLES, "cube.obj"), "--faces", "100", "-o", "{tmp}/no/x.obj"],
    ["export", os.path.join(EXAMPLES, "cube.obj"), "--machine", "hpgl-cutter", "-o", "{tmp}/no/x.hpgl"],
])
def test_the_commands_refuse_an_output_folder_that_is_missing_before_the_work(tmp_path, args):
    r = CliRunner().invoke(main, [a.format(tmp=tmp_path) for a in args])
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and "does not exist" in lines[0] and "Traceback" not in r.output, r.output
    assert list(tmp_path.iterdir()) == []  # not even the outputs that could be written

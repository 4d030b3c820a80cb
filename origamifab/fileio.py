"""Atomic file writing: every output goes to a temporary name in the same folder, then is renamed.

Nothing in origamifab leaves a half-written file behind (DESIGN.md, Conventions).
"""

from __future__ import annotations

import errno
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Iterator

from .errors import UserError

FULL = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)  # a write that fails for want of room


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w") -> Iterator[IO]:
    """Open a temporary file beside `path`; rename it to `path` only if the block succeeds."""
    target = Path(path)
    check_writable(target)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=_folder(target))
    except OSError as exc:
        raise _cannot_write(target, exc) from None
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it 0600; outputs get the usual mode
        encoding = None if "b" in mode else "utf-8"
        with os.fdopen(fd, mode, encoding=encoding) as handle:
            yield handle
        os.replace(tmp, target)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and (exc.errno in FULL or exc.filename in (tmp, str(target))):
            raise _cannot_write(target, exc) from None
        raise


def check_writable(path: str | os.PathLike[str]) -> None:
    """UserError, in one line, where `path` cannot be written: its folder is missing, is not a
    folder or is not writable, or the path is a folder (the commands check their outputs so
    before a long design)."""
    target = Path(path)
    folder = _folder(target)
    if not folder.is_dir():
        raise UserError(f"{target}: cannot write it, the folder {folder} does not exist; create it or write elsewhere")
    if target.is_dir():
        raise UserError(f"{target}: cannot write it, it is a folder; give a file name")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UserError(f"{target}: cannot write it, the folder {folder} is not writable; write elsewhere")


def _folder(target: Path) -> Path:
    return target.parent if str(target.parent) else Path(".")


def _cannot_write(target: Path, exc: OSError) -> UserError:
    why = "the disk is full" if exc.errno in FULL else (exc.strerror or str(exc)).lower()
    return UserError(f"{target}: cannot write it ({why}); nothing was written there")


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write `text` to `path` atomically."""
    with atomic_open(path, "w") as handle:
        handle.write(text)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write `data` to `path` atomically."""
    with atomic_open(path, "wb") as handle:
        handle.write(data)

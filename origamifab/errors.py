"""Error types shared by every stage; the CLI maps each to its exit status.

- UserError (exit 2): a bad file, option or mesh; the message says what is wrong and what to do.
- DesignError (exit 1): the solver found no valid pattern; the message names the failing
  conditions and where.
- DeviceError (exit 3): a device fault; the message says what the device said and how far the
  job got.
"""

from __future__ import annotations


class OrigamifabError(Exception):
    """Base class: an error whose message is meant for the user, as one line."""

    exit_code = 2


class UserError(OrigamifabError):
    """Bad input from the user: file, option, profile or mesh."""

    exit_code = 2


class DesignError(OrigamifabError):
    """No crease pattern satisfying the conditions was found."""

    exit_code = 1


class DeviceError(OrigamifabError):
    """The device failed, stopped answering or reported a fault."""

    exit_code = 3


class StreamFault(DeviceError):
    """A stream to a device that stopped before its end (any protocol): what the device said,
    how far it got, and `resume_line`, the 1-based line or command to start again from."""

    def __init__(self, message: str, *, said: str, resume_line: int, done: int, total: int):
        super().__init__(message)
        self.said = said
        self.resume_line = resume_line
        self.done = done
        self.total = total

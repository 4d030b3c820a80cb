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

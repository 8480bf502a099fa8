"""The runtime's user-facing errors: every bad input it can meet, as a `BnetError` subclass.

The CLI prints these as one line; a traceback means a bug in bnet, never a mistake of the user.
"""

from __future__ import annotations

from bnet.common.errors import BnetError


class RuntimeInputError(BnetError):
    """Base of every problem the runtime finds in what it is given."""


class ProgramError(RuntimeInputError):
    """The program asks for something this runtime cannot provide (an unknown schema or sensor,
    a network that references a missing fusion, a table of the wrong size)."""


class UnknownSchemaError(ProgramError):
    """A behavior names a motor schema that is neither in std nor registered as a plugin."""


class SnapshotError(RuntimeInputError):
    """A sensor snapshot lacks something the program reads, or holds values of the wrong shape."""


class PostureEventError(RuntimeInputError):
    """A posture event names a user or posture the program does not declare."""


class StateError(RuntimeInputError):
    """A saved runtime state is of another version, of another program, or corrupt."""

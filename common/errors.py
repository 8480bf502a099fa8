"""The one exception type the CLI reports as a user's mistake rather than a bug.

Every room (compiler, runtime, perception, robots) raises a subclass of `BnetError` for bad
input: a corrupt model file, a broken world, a wrong IR version.  The CLI prints it as one
line naming the file, line and column where there is one, and exits non-zero; anything else
that escapes is a bug and is reported as such.
"""

from __future__ import annotations

from pathlib import Path


class BnetError(Exception):
    """A problem with something the user wrote, recorded or asked for."""

    exit_code = 1

    def __init__(
        self,
        message: str,
        *,
        path: str | Path | None = None,
        line: int | None = None,
        column: int | None = None,
        hint: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.path = None if path is None else str(path)
        self.line = line
        self.column = column
        self.hint = hint

    def location(self) -> str:
        """`file:line:col` as far as it is known, or an empty string."""
        if self.path is None:
            return ""
        parts = [self.path]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)

    def __str__(self) -> str:
        where = self.location()
        text = f"{where}: {self.message}" if where else self.message
        return f"{text}\n  hint: {self.hint}" if self.hint else text


class UsageError(BnetError):
    """The command line itself is wrong (exit code 2)."""

    exit_code = 2

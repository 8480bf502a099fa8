"""Silencing what native libraries print past Python's streams.

pybullet's C code prints its build time to descriptor 2 when it is imported, and `argv[0]=`
to descriptor 1 when it connects.  The commands that run the simulator keep their own
output on standard error, so they point descriptor 1 elsewhere while they work, and import
pybullet with descriptor 2 pointed elsewhere too (only for the import: an error raised by it
is a Python exception, printed after descriptor 2 is back).
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from typing import TextIO


@contextlib.contextmanager
def _descriptor_silenced(fd: int, stream: TextIO) -> Iterator[None]:
    stream.flush()
    try:
        saved = os.dup(fd)
    except OSError:  # no such descriptor at all: nothing to silence
        yield
        return
    with open(os.devnull, "w") as devnull:
        os.dup2(devnull.fileno(), fd)
        try:
            yield
        finally:
            stream.flush()
            os.dup2(saved, fd)
            os.close(saved)


@contextlib.contextmanager
def native_stdout_silenced() -> Iterator[None]:
    """Descriptor 1 on /dev/null for the block, pybullet imported quietly first."""
    with _descriptor_silenced(1, sys.stdout):
        if "pybullet" not in sys.modules:
            with _descriptor_silenced(2, sys.stderr):
                import pybullet  # noqa: F401
        yield

"""Silencing what native libraries print on the process's standard output.

pybullet's C code prints its build time and `argv[0]=` straight to file descriptor 1 when it
loads and connects; the commands that run the simulator keep their own output on standard
error, so they point descriptor 1 elsewhere while they work.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def native_stdout_silenced() -> Iterator[None]:
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no descriptor 1 at all: nothing to silence
        yield
        return
    with open(os.devnull, "w") as devnull:
        os.dup2(devnull.fileno(), 1)
        try:
            yield
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)

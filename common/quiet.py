"""Keeping native libraries' chatter off the terminal.

pybullet's C code prints its build time to descriptor 2 when it is imported and
``argv[0]=`` to descriptor 1 whenever a client connects, past `sys.stdout` and `sys.stderr`.
The commands that run the simulator keep their own output on standard error, so they point
descriptor 1 elsewhere while they work and import pybullet with descriptor 2 pointed
elsewhere too (only for the import: an error raised by it is a Python exception, printed
after descriptor 2 is back).

A renderer child process prints both as it starts, and it imports pybullet before any code
of ours runs in it (the spawn start method imports the parent's main module and the target's
module first), so the parent starts it with both descriptors on /dev/null.  The child keeps
descriptor 1 there for good and gets the parent's standard error back once it is past its
imports (`restore_stderr`), so its tracebacks still show.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from multiprocessing import reduction
from multiprocessing.connection import Connection


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(ValueError, OSError, AttributeError):  # closed or detached
            stream.flush()


@contextlib.contextmanager
def descriptors_silenced(*fds: int) -> Iterator[None]:
    """Point descriptors `fds` (default 1) at /dev/null for the block, and so for every
    process started in it; Python's streams are flushed first so nothing written before is
    lost."""
    fds = fds or (1,)
    _flush()
    saved: list[tuple[int, int]] = []
    try:
        with open(os.devnull, "w") as devnull:
            for fd in fds:
                try:
                    saved.append((fd, os.dup(fd)))
                except OSError:  # no such descriptor: nothing to silence
                    continue
                os.dup2(devnull.fileno(), fd)
        yield
    finally:
        _flush()
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)


@contextlib.contextmanager
def native_stdout_silenced() -> Iterator[None]:
    """Descriptor 1 on /dev/null for the block, pybullet imported quietly first."""
    with descriptors_silenced(1):
        if "pybullet" not in sys.modules:
            with descriptors_silenced(2):
                import pybullet  # noqa: F401
        yield


def send_stderr(conn: Connection, pid: int) -> None:
    """Hand this process's standard error to the child `pid` at the other end of `conn` (a
    duplex pipe, i.e. a Unix socket: the descriptor itself travels, not its number)."""
    reduction.send_handle(conn, 2, pid)


def restore_stderr(conn: Connection) -> None:
    """In the child: take the standard error `send_stderr` sent and use it from now on."""
    fd = reduction.recv_handle(conn)
    os.dup2(fd, 2)
    os.close(fd)

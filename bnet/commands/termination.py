"""SIGTERM and SIGHUP handled as Ctrl-C is: an exception in the main thread, so that a
command can flush and write up what it has done, and the conventional exit code 128+signum
(143 for SIGTERM, 129 for SIGHUP; 130 for SIGINT)."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any

TERMINATING = (signal.SIGTERM, signal.SIGHUP)

Handler = Callable[[int, FrameType | None], Any] | int | None


class Terminated(BaseException):
    """A terminating signal arrived.  A BaseException, like KeyboardInterrupt, so that no
    `except Exception` on the way up mistakes it for a failure."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def stop_signal(stop: BaseException) -> int:
    """The signal number behind a Terminated or KeyboardInterrupt."""
    return stop.signum if isinstance(stop, Terminated) else int(signal.SIGINT)


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated(signum)


@contextlib.contextmanager
def terminating_signals_raise() -> Iterator[None]:
    """Within the block SIGTERM and SIGHUP raise `Terminated`; the previous handlers are
    restored after it.  Outside the main thread (where Python cannot take signals) the
    block runs unchanged."""
    previous: dict[signal.Signals, Handler] = {}
    try:
        for terminating in TERMINATING:
            previous[terminating] = signal.signal(terminating, _raise_terminated)
    except ValueError:  # not the main thread
        pass
    try:
        yield
    finally:
        for terminating, handler in previous.items():
            signal.signal(terminating, handler)

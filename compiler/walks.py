"""Deep walks without deep recursion.

A network may contain a network that contains a network, thousands deep, and a file may
import a file that imports a file: written as plain recursion, such walks overflow Python's
stack.  Written as generators they keep their shape: a frame yields the frame of a sub-walk
and is resumed with what that sub-walk returned, while `run_frames` keeps the frames on a
list of its own.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any, TypeVar

T = TypeVar("T")

Frame = Generator["Frame", Any, Any]


def run_frames(root: Generator[Frame, Any, T]) -> T:
    """Run `root` to its end, running each frame it (or a sub-frame) yields first."""
    stack: list[Frame] = [root]
    reply: Any = None
    while True:
        try:
            child = stack[-1].send(reply)
        except StopIteration as done:
            stack.pop()
            if not stack:
                result: T = done.value
                return result
            reply = done.value
            continue
        stack.append(child)
        reply = None

"""Deep walks without deep recursion.

A network may contain a network that contains a network, thousands deep, and a file may
import a file that imports a file: written as plain recursion, such walks overflow Python's
stack.  Written as generators they keep their shape: a frame yields the frame of a sub-walk
and is resumed with what that sub-walk returned, while `run_frames` keeps the frames on a
list of its own.  `cyclic_components` finds the cycles of such a graph without recursion.
"""

from __future__ import annotations

from collections.abc import Generator, Hashable, Mapping, Sequence
from typing import Any, TypeVar

T = TypeVar("T")
N = TypeVar("N", bound=Hashable)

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


def cyclic_components(graph: Mapping[N, Sequence[N]]) -> dict[N, set[N]]:
    """Each node that lies on a cycle, in the graph's order, with its strongly connected
    component (Tarjan's algorithm, iterative so that a deep hierarchy cannot overflow)."""
    index: dict[N, int] = {}
    low: dict[N, int] = {}
    on_stack: set[N] = set()
    stack: list[N] = []
    component_of: dict[N, set[N]] = {}
    for root in graph:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        work = [(root, iter(graph[root]))]
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(graph[child])))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                members: set[N] = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    members.add(member)
                    if member is node:
                        break
                if len(members) > 1 or node in graph[node]:
                    component_of.update(dict.fromkeys(members, members))
    return {node: component_of[node] for node in graph if node in component_of}

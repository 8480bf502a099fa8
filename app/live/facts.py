"""What the watchers (status line, GUI overlay, recorder) read off a running loop, read the
same way for all of them."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from bnet.app.loop.closed_loop import ClosedLoop


def table_queue(current: str | None, waiting: Sequence[str], idle: str | None) -> tuple[str, ...]:
    """The queue as the paper's tables print it: the waiting tasks in service order, then the
    idle task whenever it is not the current one."""
    return (*waiting, idle) if idle is not None and current != idle else tuple(waiting)


def driving_fusion(loop: ClosedLoop) -> str | None:
    """The id of the fusion primitive that drives the robot now, or None."""
    runtime = loop.runtime
    task = runtime.current_task
    if task is None:
        return None
    leaf = runtime.progress[task].current_leaf()
    return None if leaf is None else runtime.graphs[task].fusion_of[leaf]


def bac_text(loop: ClosedLoop) -> str | None:
    """The BAC row in use, as "visit(desk) 011 -> 0, 1, 0", or None."""
    fusion_id = driving_fusion(loop)
    output = loop.runtime.last_fusion
    if fusion_id is None or output is None:
        return None
    fusion = next((f for f in loop.program.fusions if f.id == fusion_id), None)
    if fusion is None:
        return None
    bits = format(output.bac, f"0{len(fusion.behaviors)}b")
    weights = ", ".join(f"{w:g}" for w in fusion.weights[output.bac])
    return f"{fusion_id} {bits} -> {weights}"


def current_target(loop: ClosedLoop) -> str | None:
    """The map target the driving fusion primitive heads for (a behavior parameter naming one
    of the world's targets), or None."""
    fusion_id = driving_fusion(loop)
    fusion = next((f for f in loop.program.fusions if f.id == fusion_id), None)
    if fusion is None:
        return None
    targets = {target.name for target in loop.world.targets}
    behaviors = {behavior.id: behavior for behavior in loop.program.behaviors}
    for name in fusion.behaviors:
        behavior = behaviors.get(name)
        for value in behavior.params.values() if behavior else ():
            if isinstance(value, str) and value in targets:
                return value
    return None

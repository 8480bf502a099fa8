"""`Runtime.view()`: what the loop reads of the runtime, as a frozen copy."""

from __future__ import annotations

import dataclasses

import pytest
from runtime_builders import office_program, snapshot

from bnet.runtime import AttentionMode, PostureEvent, Runtime, StepStatus


def test_the_view_before_any_tick() -> None:
    view = Runtime(office_program()).view()
    assert view.time is None and view.command is None and view.fusion is None
    assert view.task == view.idle_task == "T0" and view.queue == () and view.idle


def test_the_view_follows_the_current_task_its_step_and_the_queue() -> None:
    runtime = Runtime(office_program())
    runtime.request_task("T5", 0.0, user="user2")
    runtime.request_task("T2", 0.0, user="user1")
    command = runtime.tick(0.0, snapshot(targets=("target1", "target2", "target3", "requester")))
    view = runtime.view()
    assert view.time == 0.0 and view.command == command and view.fusion == runtime.last_fusion
    assert view.task == runtime.current_task and view.requester == runtime.requester
    assert view.queue == runtime.scheduler.waiting() and len(view.queue) == 1 and not view.idle
    assert view.step is not None and view.step.is_leaf
    statuses = runtime.step_statuses(view.task)
    assert statuses[view.step.path] is StepStatus.ACTIVE
    first_active = next(
        s for s in runtime.graphs[view.task].steps
        if s.is_leaf and statuses[s.path] is StepStatus.ACTIVE
    )  # fmt: skip
    assert view.step == first_active


def test_the_view_says_whom_attention_is_on_and_where_they_were_seen() -> None:
    runtime = Runtime(office_program())
    runtime.tick(0.0, snapshot(), [PostureEvent("user1", "standing", 0.0, 0.7, 3.0)])
    view = runtime.view()
    assert view.attention is AttentionMode.WAITING
    assert (view.attended, view.attended_bearing) == ("user1", 0.7)
    runtime.tick(2.0, snapshot())  # not seen for longer than the gap: gone
    view = runtime.view()
    assert view.attention is AttentionMode.NONE and view.attended_bearing is None


def test_the_view_is_a_copy_that_cannot_be_written() -> None:
    runtime = Runtime(office_program())
    runtime.tick(0.0, snapshot())
    view = runtime.view()
    with pytest.raises(dataclasses.FrozenInstanceError):
        view.task = "T1"  # type: ignore[misc]
    runtime.request_task("T1", 0.1, user="user1")
    runtime.tick(0.1, snapshot(targets=("target1", "target2", "target3", "requester")))
    assert view.task == "T0" and runtime.view().task == "T1"

"""A request for a task already running or queued is not taken, but the robot answers it with
a sound of its own (`already_requested`), so that the person knows they were heard; one inside
the requester's ignore window is not heard at all, and gets no sound."""

from __future__ import annotations

from collections.abc import Callable

from runtime_builders import office_program, snapshot
from test_attention import DT, script

from bnet.runtime import EventKind, PostureEvent, Runtime, SensorSnapshot


def run(
    frames: dict[int, list[PostureEvent]],
    until: float,
    sense: Callable[[float], SensorSnapshot] = lambda _t: snapshot(),
) -> Runtime:
    rt = Runtime(office_program())
    for k in range(round(until / DT)):
        t = round(k * DT, 9)
        rt.tick(t, sense(t), frames.get(k, []))
    return rt


def sounds(rt: Runtime) -> list[tuple[float, str | None, str | None, str | None]]:
    return [(e.t, e.cue, e.user, e.request) for e in rt.trace if e.event is EventKind.SOUND_CUE]


def ignored(rt: Runtime) -> list[tuple[float, str | None, str | None]]:
    return [(e.t, e.request, e.reason) for e in rt.trace if e.event is EventKind.REQUEST_IGNORED]


def test_asking_again_for_the_running_task_gets_its_own_sound() -> None:
    # user1 kneels (T1, taken at 3 s), then kneels again after ignore_requester (15 s).
    frames = script(("user1", "kneeling", 1.0, 4.0, 2.0, 0.0),
                    ("user1", "kneeling", 19.0, 22.0, 2.0, 0.0))  # fmt: skip
    rt = run(frames, until=23.0)
    assert ignored(rt) == [(21.0, "T1", "already_running")]
    assert sounds(rt) == [
        (3.0, "request_received", "user1", "T1"),
        (21.0, "already_requested", "user1", "T1"),
    ]
    assert rt.current_task == "T1" and rt.scheduler.waiting() == ()


def test_asking_again_for_a_queued_task_gets_its_own_sound() -> None:
    # T1 runs (medium); user2's T5 (medium) waits; user2 asks for T5 again 18 s later.
    frames = script(("user1", "kneeling", 1.0, 4.0, 2.0, 0.0),
                    ("user2", "arms_up", 6.0, 9.0, 2.5, 0.3),
                    ("user2", "arms_up", 24.0, 27.0, 2.5, 0.3))  # fmt: skip
    rt = run(frames, until=28.0)
    assert ignored(rt) == [(26.0, "T5", "already_queued")]
    assert sounds(rt) == [
        (3.0, "request_received", "user1", "T1"),
        (8.0, "request_received", "user2", "T5"),
        (26.0, "already_requested", "user2", "T5"),
    ]
    assert rt.scheduler.waiting() == ("T5",)  # queued once, not twice


def test_a_duplicate_inside_the_requester_window_is_not_heard_and_gets_no_sound() -> None:
    frames = script(("user1", "kneeling", 1.0, 4.0, 2.0, 0.0),
                    ("user1", "kneeling", 6.0, 9.0, 2.0, 0.0))  # fmt: skip
    rt = run(frames, until=10.0)
    assert ignored(rt) == [(8.0, "T1", "requester_cooldown")]
    assert sounds(rt) == [(3.0, "request_received", "user1", "T1")]


def test_asking_again_after_the_task_is_done_is_a_new_request() -> None:
    # From 10 s every target is within reach: T1's visits are all achieved and it completes
    # (the robot says so); user1's second request (21 s) starts a new T1 with the ordinary
    # sound.
    frames = script(("user1", "kneeling", 1.0, 4.0, 2.0, 0.0),
                    ("user1", "kneeling", 19.0, 22.0, 2.0, 0.0))  # fmt: skip
    near = {name: 0.5 for name in ("target1", "target2", "target3")}

    def sense(t: float) -> SensorSnapshot:
        return snapshot(near if 10.0 <= t < 15.0 else None)

    rt = run(frames, until=23.0, sense=sense)
    completed = [e.t for e in rt.trace if e.event is EventKind.TASK_COMPLETED]
    started = [e.t for e in rt.trace if e.event is EventKind.TASK_STARTED and e.task == "T1"]
    assert completed == [10.0] and started == [3.0, 21.0]
    assert ignored(rt) == []
    assert sounds(rt) == [
        (3.0, "request_received", "user1", "T1"),
        (10.0, "task_done", "user1", "T1"),
        (21.0, "request_received", "user1", "T1"),
    ]
    assert rt.current_task == "T1"

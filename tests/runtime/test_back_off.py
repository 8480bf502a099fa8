"""The robot reverses out of trouble: after letting an object go, out of it (with the open
paddles round it, driving on pushes it along and turning catches a paddle on it: a run of
Table IV in the classroom stood 300 s behind a parcel nobody took); and out of a wedge, after
driving forward for a while without moving (a run of Table V pressed its front corner
against the lab's door jamb until its task failed)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from runtime_builders import SONAR, office_program, snapshot

from bnet.runtime import EventKind, GripperCommand, Runtime
from bnet.runtime.snapshot import Pose

TARGETS = ("target1", "target2", "target3", "requester")


def dropped_t1() -> Runtime:
    """T1 under way: the robot, holding the object, reaches the requester and opens."""
    runtime = Runtime(office_program())
    runtime.request_task("T1", 0.0, user="user1")
    command = runtime.tick(0.0, snapshot({"requester": 0.5}, holding=True, targets=TARGETS))
    assert command.gripper is GripperCommand.OPEN
    return runtime


def test_the_robot_backs_out_of_what_it_let_go_then_drives_on() -> None:
    runtime = dropped_t1()
    # Let go (the break-beam clears): 2 s straight back, then the next step (visit target1)
    # drives forward again.
    forward = []
    for i in range(1, 40):
        command = runtime.tick(
            i * 0.1, snapshot({"requester": 0.5}, in_reach=True, targets=TARGETS)
        )
        forward.append(command.forward)
        if command.forward < 0:
            assert command.turn == 0.0  # straight back
    backing = [i for i, f in enumerate(forward) if f < 0]
    assert backing == list(range(len(backing))) and len(backing) == pytest.approx(20, abs=1)
    assert min(forward[len(backing) :]) >= 0


def test_no_backing_into_what_is_behind() -> None:
    runtime = dropped_t1()
    wall_behind = np.full(SONAR.size, 0.2)
    command = runtime.tick(
        0.1, snapshot({"requester": 0.5}, in_reach=True, sonar=wall_behind, targets=TARGETS)
    )
    assert command.forward >= 0  # no room behind: the behaviors drive as they would


def test_a_robot_driving_without_moving_backs_out_then_drives_again() -> None:
    """A visit drives forward; the pose does not change (a door jamb against the bumper)."""
    runtime = Runtime(office_program())
    runtime.request_task("T5", 0.0, user="user2")  # visit target2, 5 m straight ahead
    commands = []
    for i in range(130):  # 13 s at 10 Hz, standing still
        commands.append(runtime.tick(i * 0.1, snapshot(targets=TARGETS)))
    forward = np.array([c.forward for c in commands])
    backing = np.flatnonzero(forward < 0)
    assert backing.size > 0
    # After 8 s of trying, 2 s straight back, then the behaviors drive again.
    assert 80 <= backing[0] <= 82 and backing.size == pytest.approx(20, abs=1)
    assert forward[backing[-1] + 1 :].min() > 0
    assert all(commands[i].turn == 0.0 for i in backing)
    events = [e for e in runtime.trace.events if e.event is EventKind.BACKING_OUT]
    assert len(events) == 1 and events[0].task == "T5"


def test_a_robot_that_moves_never_backs_out() -> None:
    runtime = Runtime(office_program())
    runtime.request_task("T5", 0.0, user="user2")
    for i in range(130):
        pose = Pose(0.03 * i, 0.0, 0.0)  # 0.3 m/s forward
        command = runtime.tick(i * 0.1, replace(snapshot(targets=TARGETS), pose=pose))
        assert command.forward >= 0

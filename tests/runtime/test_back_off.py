"""After letting an object go, the robot reverses out of it before driving on: with the open
paddles round it, driving on pushes it along and turning catches a paddle on it (a run of
Table IV in the classroom stood 300 s behind a parcel nobody took)."""

from __future__ import annotations

import numpy as np
from runtime_builders import SONAR, office_program, snapshot

from bnet.runtime import GripperCommand, Runtime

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
    # Let go: the object lies between the paddles; the next step (visit target1) waits.
    command = runtime.tick(0.1, snapshot({"requester": 0.5}, in_reach=True, targets=TARGETS))
    assert command.forward < 0 and command.turn == 0.0
    command = runtime.tick(0.2, snapshot({"requester": 0.6}, in_reach=True, targets=TARGETS))
    assert command.forward < 0
    # Clear of it: the visit drives forward again, and a new object in reach is no reason to
    # reverse.
    command = runtime.tick(0.3, snapshot({"requester": 0.7}, targets=TARGETS))
    assert command.forward >= 0
    command = runtime.tick(0.4, snapshot(in_reach=True, targets=TARGETS))
    assert command.forward >= 0


def test_no_backing_into_what_is_behind() -> None:
    runtime = dropped_t1()
    wall_behind = np.full(SONAR.size, 0.2)
    command = runtime.tick(0.1, snapshot({"requester": 0.5}, in_reach=True, sonar=wall_behind,
                                         targets=TARGETS))
    assert command.forward == 0.0

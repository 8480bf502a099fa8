"""Fusion primitives (eq. 1), the sensor predicates, and the drive mapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from runtime_builders import (
    LASER,
    behavior,
    chain,
    flag,
    fusion,
    less,
    near,
    program,
    sensor,
    snapshot,
    task,
    visible,
)
from test_schemas import wall

from bnet.runtime import DriveConfig, GripperCommand, Runtime
from bnet.runtime.drive import drive
from bnet.runtime.sensors import SensorColumns

B1, B2 = 0.4, -1.0  # bearings of target1 and target2


def fused(rows: dict[int, tuple[float, float, float]], default=(0.0, 0.0, 0.0), **snap):
    """Run one tick of a three-behavior fusion: seek target1, seek target2, grab."""
    behaviors = [
        behavior("seek1", "goal_attraction", visible("target1"), goal="target1"),
        behavior("seek2", "goal_attraction", visible("target2"), goal="target2"),
        behavior("grab", "pick_up", flag("object_in_reach")),
    ]
    fusions = [fusion("F", ["seek1", "seek2", "grab"], near("target3", 1.0), rows, default)]
    prog = program(behaviors=behaviors, fusions=fusions, networks=[chain("N", ["F"])],
                   tasks=[task("T", "medium", "N")])  # fmt: skip
    rt = Runtime(prog)
    rt.request_task("T", 0.0)
    command = rt.tick(0.0, snapshot(bearings={"target1": B1, "target2": B2}, **snap))
    return rt.last_fusion, command


def test_bac_index_has_the_first_behavior_as_most_significant_bit() -> None:
    output, _ = fused({}, visible=("target1",))
    assert output.bac == 0b100
    output, _ = fused({}, visible=("target2",), in_reach=True)
    assert output.bac == 0b011


def test_the_row_of_the_bac_weights_the_vectors() -> None:
    rows = {0b110: (0.25, 0.75, 0.0), 0b100: (0.0, 1.0, 0.0)}
    output, _ = fused(rows, visible=("target1", "target2"))
    expected = (
        0.25 * math.cos(B1) + 0.75 * math.cos(B2),
        0.25 * math.sin(B1) + 0.75 * math.sin(B2),
    )
    assert output.vector == pytest.approx(expected)
    assert math.hypot(*output.heading) == pytest.approx(1.0)
    assert math.atan2(output.heading[1], output.heading[0]) == pytest.approx(
        math.atan2(expected[1], expected[0])
    )


def test_an_inapplicable_behavior_contributes_nothing_whatever_its_weight() -> None:
    output, command = fused({0b100: (0.5, 1.0, 0.0)}, visible=("target1",))
    assert math.atan2(output.heading[1], output.heading[0]) == pytest.approx(B1)
    assert command.turn > 0  # target1 is to the left


def test_no_applicable_weighted_behavior_gives_no_heading_and_a_stop() -> None:
    output, command = fused({}, default=(1.0, 1.0, 0.0))
    assert output.heading == (0.0, 0.0)
    assert command.forward == 0.0 and command.turn == 0.0


def test_an_action_outputs_its_gripper_command_only_when_weighted_and_applicable() -> None:
    _, command = fused({0b001: (0.0, 0.0, 1.0)}, in_reach=True)
    assert command.gripper is GripperCommand.CLOSE
    _, command = fused({0b001: (0.0, 0.0, 0.0)}, in_reach=True)
    assert command.gripper is GripperCommand.HOLD
    _, command = fused({0b000: (0.0, 0.0, 1.0)}, in_reach=False)
    assert command.gripper is GripperCommand.HOLD


def test_std_sensor_predicates_from_the_snapshot() -> None:
    keys = [
        ("nearest_obstacle", ()), ("front_obstacle", ()), ("rear_obstacle", ()),
        ("wall_distance", ()), ("open_space", ()), ("holding", ()), ("object_in_reach", ()),
        ("visible", ("target1",)), ("distance_to", ("target2",)), ("bearing_to", ("target2",)),
    ]  # fmt: skip
    columns = SensorColumns(keys)
    laser = wall(+1, 1.5)
    laser[np.abs(LASER) < 0.05] = 2.0  # something 2 m straight ahead
    snap = snapshot({"target2": 3.5}, laser=laser, sonar=np.array([5, 5, 5, 0.3, 5, 5, 5, 5.0]),
                    holding=True, visible=("target1",), bearings={"target2": -0.5})  # fmt: skip
    vector = columns.fill(columns.view(snap, dict(snap.targets)))
    values = {key: vector[columns.column[key]] for key in keys}
    assert values["nearest_obstacle", ()] == pytest.approx(1.5, abs=0.01)
    assert values["front_obstacle", ()] == pytest.approx(2.0)
    assert values["rear_obstacle", ()] == pytest.approx(0.3)
    assert values["wall_distance", ()] == pytest.approx(1.5, abs=1e-6)
    assert values["open_space", ()] == pytest.approx(8.0)
    assert values["holding", ()] == 1.0 and values["object_in_reach", ()] == 0.0
    assert values["visible", ("target1",)] == 1.0
    assert values["distance_to", ("target2",)] == 3.5
    assert values["bearing_to", ("target2",)] == -0.5


def test_preconditions_on_sensor_comparisons_set_the_bits() -> None:
    behaviors = [
        behavior("avoid", "laser_avoid",
                 less(sensor("nearest_obstacle"), 0.9)),
        behavior("explore", "space_attraction"),
    ]  # fmt: skip
    prog = program(behaviors=behaviors,
                   fusions=[fusion("F", ["avoid", "explore"], flag("holding"))],
                   networks=[chain("N", ["F"])], tasks=[task("T", "medium", "N")])  # fmt: skip
    rt = Runtime(prog)
    rt.request_task("T", 0.0)
    rt.tick(0.0, snapshot())
    assert rt.last_fusion.bac == 0b01
    rt.tick(0.1, snapshot(laser=np.where(np.abs(LASER) < 0.2, 0.5, 8.0)))
    assert rt.last_fusion.bac == 0b11


def test_drive_slows_down_with_heading_error() -> None:
    config = DriveConfig(max_forward=0.5, max_turn=1.0, turn_gain=2.0)
    assert drive((1.0, 0.0), config) == (0.5, 0.0)
    forward, turn = drive((math.cos(0.4), math.sin(0.4)), config)
    assert 0.0 < forward < 0.5 and turn == pytest.approx(0.8)
    forward, turn = drive((0.0, -1.0), config)
    assert forward == 0.0 and turn == -1.0
    assert drive((0.0, 0.0), config) == (0.0, 0.0)
    assert drive((1.0, 0.0), config, speed_scale=0.3)[0] == pytest.approx(0.15)

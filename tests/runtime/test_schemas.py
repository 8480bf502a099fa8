"""Each std motor schema's vector direction on simple geometries (robot frame: x ahead,
y left)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from runtime_builders import LASER, SONAR, snapshot

from bnet.runtime import GripperCommand, ProgramError, TargetObservation
from bnet.runtime.schemas import (
    CircularAvoid,
    Drop,
    GoalAttraction,
    LaserAvoid,
    PickUp,
    RearSonarAvoid,
    SpaceAttraction,
    WallAttraction,
    WallFollow,
)
from bnet.runtime.sensors import SensorColumns


def view(laser=None, sonar=None, targets=None):
    snap = snapshot(laser=laser, sonar=sonar)
    return SensorColumns([]).view(snap, targets or dict(snap.targets))


def wall(side: float, distance: float) -> np.ndarray:
    """Laser ranges for a straight wall parallel to the heading, on the left (side=+1) or
    the right (side=-1), `distance` away."""
    with np.errstate(divide="ignore"):
        ranges = np.where(np.sign(LASER) == side, distance / np.abs(np.sin(LASER)), 8.0)
    return np.minimum(ranges, 8.0)


def blob(bearing: float, distance: float, width: float = 0.2) -> np.ndarray:
    """An obstacle `width` rad wide at `bearing`, `distance` away, in open space."""
    return np.where(np.abs(LASER - bearing) <= width / 2, distance, 8.0)


def angle(vector) -> float:
    return math.atan2(vector[1], vector[0])


def test_laser_avoid_pushes_away_from_a_close_obstacle() -> None:
    schema = LaserAvoid("avoid", {"safe_distance": 0.6})
    left = schema.vector(view(laser=blob(math.radians(45), 0.3)))
    assert left[1] < 0 and left[0] < 0  # away from front-left: back and to the right
    assert abs(angle(left) - math.radians(45 - 180)) < 0.05
    assert schema.vector(view(laser=blob(0.0, 1.5))) == (0.0, 0.0)  # outside safe distance
    assert math.hypot(*schema.vector(view(laser=np.full(LASER.size, 0.1)))) <= 1.0 + 1e-9


def test_rear_sonar_avoid_pushes_forward() -> None:
    schema = RearSonarAvoid("rear", {"safe_distance": 0.5})
    sonar = np.where(np.abs(SONAR - math.pi) < 0.3, 0.2, 5.0)
    x, y = schema.vector(view(sonar=sonar))
    assert x > 0 and abs(y) < 1e-9


def test_goal_attraction_points_at_the_target_with_constant_magnitude() -> None:
    schema = GoalAttraction("seek", {"goal": "target2", "gain": 2.0})
    targets = {"target2": TargetObservation(True, 3.0, 0.7)}
    vector = schema.vector(view(targets=targets))
    assert angle(vector) == pytest.approx(0.7)
    assert math.hypot(*vector) == pytest.approx(2.0)


def test_space_attraction_prefers_open_space() -> None:
    schema = SpaceAttraction("explore", {})
    ranges = np.where(LASER > 0, 8.0, 1.0)  # open to the left, cluttered to the right
    x, y = schema.vector(view(laser=ranges))
    assert y > 0
    assert math.hypot(x, y) == pytest.approx(1.0)
    corridor = np.where(np.abs(LASER) < 0.3, 8.0, 1.0)
    assert abs(angle(schema.vector(view(laser=corridor)))) < 0.05


def test_wall_attraction_holds_a_distance() -> None:
    schema = WallAttraction("walls", {"distance": 0.8})
    assert schema.vector(view(laser=wall(+1, 2.0)))[1] > 0  # far: toward the left wall
    assert schema.vector(view(laser=wall(+1, 0.4)))[1] < 0  # too close: away from it
    assert schema.vector(view(laser=wall(-1, 2.0)))[1] < 0  # right wall: toward the right


def test_wall_follow_runs_along_the_wall() -> None:
    schema = WallFollow("follow", {"distance": 0.7})
    for side in (+1, -1):
        along = schema.vector(view(laser=wall(side, 0.7)))
        assert abs(angle(along)) < 0.05  # tangent: straight ahead
    close = schema.vector(view(laser=wall(+1, 0.35)))
    assert close[0] > 0 and close[1] < 0  # too close to the left wall: ahead and away
    far = schema.vector(view(laser=wall(-1, 1.4)))
    assert far[0] > 0 and far[1] < 0  # too far from the right wall: ahead and toward it


def test_circular_avoid_goes_round_an_obstacle_ahead() -> None:
    schema = CircularAvoid("dodge", {"radius": 0.6})
    passes_right = schema.vector(view(laser=blob(0.2, 0.6)))
    passes_left = schema.vector(view(laser=blob(-0.2, 0.6)))
    assert passes_right[1] < 0 and passes_left[1] > 0
    assert abs(angle(passes_right)) > math.radians(60)  # tangent to the circle, not into it


def test_actions_output_a_gripper_command_and_no_vector() -> None:
    assert PickUp("grab", {}).action is GripperCommand.CLOSE
    assert Drop("release", {}).action is GripperCommand.OPEN
    assert PickUp("grab", {}).vector(view()) == (0.0, 0.0)


def test_schema_parameters_are_checked() -> None:
    with pytest.raises(ProgramError, match="no parameter 'radius'"):
        LaserAvoid("avoid", {"radius": 1.0})
    with pytest.raises(ProgramError, match="needs parameter 'goal'"):
        GoalAttraction("seek", {})
    with pytest.raises(ProgramError, match="must be a str"):
        GoalAttraction("seek", {"goal": 3.0})

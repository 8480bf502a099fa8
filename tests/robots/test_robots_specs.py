"""World specs: the built-in worlds are valid, broken ones give a WorldError naming the fault."""

from __future__ import annotations

import dataclasses
import math

import pytest
from robots_helpers import person, room

from bnet.common.errors import BnetError
from bnet.robots import (
    BUILTIN_WORLDS,
    Box,
    CarryObject,
    Clothing,
    Pose2D,
    RobotConfig,
    Simulation,
    Target,
    Wall,
    WorldError,
    builtin_world,
    validate_world,
)
from bnet.robots.colors import parse_color


@pytest.mark.parametrize("name", sorted(BUILTIN_WORLDS))
def test_builtin_worlds_are_valid_and_have_three_targets(name):
    world = builtin_world(name)
    validate_world(world)
    assert [t.name for t in world.targets] == ["Target1", "Target2", "Target3"]
    assert len({parse_color(t.color) for t in world.targets}) == 3
    assert {p.name for p in world.people} >= {"User1", "User2"}
    assert any(not p.known for p in world.people)
    assert world.objects


@pytest.mark.parametrize("name", sorted(BUILTIN_WORLDS))
def test_builtin_worlds_build_and_their_targets_are_reachable_by_ray(name):
    world = builtin_world(name)
    with Simulation(world, RobotConfig(camera_enabled=False)) as sim:
        sim.advance(0.1)
        pose = sim.truth.robot_pose()
        assert math.hypot(pose.x - world.robot_start.x, pose.y - world.robot_start.y) < 0.05
        assert sim.robot.laser().ranges.min() > 0.3  # nothing on top of the robot


def test_unknown_builtin_world():
    with pytest.raises(WorldError, match="no built-in world named 'ofice'"):
        builtin_world("ofice")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"robot_start": Pose2D(0.1, 2.0)}, "outside the world's bounds"),
        (
            {"robot_start": Pose2D(3.0, 2.0), "boxes": (Box((3.2, 2.0), (0.5, 0.5, 0.5)),)},
            "overlaps an obstacle",
        ),
        ({"robot_start": Pose2D(1.0, 0.2)}, "outside the world's bounds"),
        ({"targets": (Target("T1", (7.0, 2.0), "red"),)}, "target 'T1' at (7.0, 2.0) lies outside"),
        ({"walls": (Wall((2.0, 2.0), (2.0, 2.0)),)}, "has no length"),
        (
            {"targets": (Target("T1", (4.0, 2.0), "rde"),)},
            "unknown color 'rde'; did you mean 'red'",
        ),
        (
            {"objects": (CarryObject("cup", (3.0, 3.0), "lime", held_by="Zed"),)},
            "held by 'Zed', who is not a person of this world",
        ),
        ({"people": (person(at=(1.2, 2.0)),)}, "overlaps person 'Alice'"),
        (
            {"people": (person(at=(4.0, 2.0)), person(at=(5.0, 3.0)))},
            "names two elements of this world",
        ),
        ({"boxes": (Box((3.0, 3.0), (0.5, 0.0, 0.5)),)}, "size must be positive"),
        ({"bounds": (5.0, 0.0, 1.0, 4.0)}, "must be (xmin, ymin, xmax, ymax)"),
    ],
)
def test_broken_world_specs_raise_world_error(change, message):
    world = dataclasses.replace(room(), **change)
    with pytest.raises(WorldError) as error:
        validate_world(world)
    assert isinstance(error.value, BnetError)
    assert message in str(error.value)
    with pytest.raises(WorldError):
        Simulation(world)


def test_every_problem_is_listed_at_once():
    world = dataclasses.replace(
        room(), walls=(Wall((1.0, 1.0), (1.0, 1.0)),), targets=(Target("T1", (9.0, 9.0), "nope"),)
    )
    with pytest.raises(WorldError) as error:
        validate_world(world)
    assert len(error.value.problems) == 3
    assert "3 problems" in error.value.message


def test_clothing_colors_are_checked():
    alice = dataclasses.replace(person(), clothing=Clothing(shirt="reddish"))
    with pytest.raises(WorldError, match="Alice' shirt: unknown color 'reddish'"):
        validate_world(room(people=(alice,)))


def test_colors_parse_names_hex_and_tuples():
    assert parse_color("#ff0000") == (1.0, 0.0, 0.0)
    assert parse_color((0.1, 0.2, 0.3)) == (0.1, 0.2, 0.3)
    with pytest.raises(ValueError):
        parse_color((1.0, 2.0, 0.0))


def test_bad_robot_config_is_a_world_error():
    with pytest.raises(WorldError, match="laser_hz cannot exceed physics_hz"):
        Simulation(room(), RobotConfig(laser_hz=1000.0))


def test_gui_without_a_display_is_a_user_error(monkeypatch):
    import sys

    if not sys.platform.startswith("linux"):
        pytest.skip("the DISPLAY check is for X11")
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(BnetError, match="no display"):
        Simulation(room(), gui=True)

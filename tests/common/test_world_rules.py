"""The world rules the compiler and the simulator share: each finds its fault, or None."""

from __future__ import annotations

import math

import pytest

from bnet.common import world_rules as rules

BOUNDS = (0.0, 0.0, 10.0, 5.0)


@pytest.mark.parametrize(
    ("bounds", "broken"),
    [
        (BOUNDS, False),
        ((5.0, 0.0, 1.0, 4.0), True),
        ((0.0, 0.0, 0.0, 4.0), True),
        ((0.0, 0.0, math.inf, 4.0), True),
        ((0.0, math.nan, 3.0, 4.0), True),
    ],
)
def test_bounds_span_a_finite_positive_area(bounds: rules.Bounds, broken: bool) -> None:
    problem = rules.bounds_problem(bounds)
    assert (problem is not None) is broken
    if broken:
        assert problem == "must be (xmin, ymin, xmax, ymax) with xmax > xmin and ymax > ymin"


def test_a_wall_needs_two_different_ends() -> None:
    assert rules.length_problem((1.0, 1.0), (1.0, 1.0)) == "has no length"
    assert rules.length_problem((1.0, 1.0), (1.0, 1.0 + rules.MIN_LENGTH / 2)) == "has no length"
    assert rules.length_problem((1.0, 1.0), (1.0, 1.1)) is None


def test_lengths_and_sizes_are_positive() -> None:
    assert rules.positive_problem(0.0, "'height'") == "'height' must be positive"
    assert rules.positive_problem(-1.0, "its radius") == "its radius must be positive"
    assert rules.positive_problem(0.1, "'height'") is None
    assert rules.size_problem((0.5, 0.0, 0.5)) == "size must be positive"
    assert rules.size_problem((0.5, 0.4)) is None


@pytest.mark.parametrize(
    ("point", "margin", "inside"),
    [
        ((5.0, 2.5), 0.0, True),
        ((0.0, 0.0), 0.0, True),  # on the bounds
        ((10.0 + 1e-12, 5.0), 0.0, True),  # rounding of a unit conversion
        ((10.1, 2.0), 0.0, False),
        ((0.2, 2.0), 0.3, False),  # within the margin of a side
        ((-0.05, 2.0), -0.1, True),  # a negative margin lets a wall's end stick out
    ],
)
def test_points_lie_within_the_bounds(point: rules.Point, margin: float, inside: bool) -> None:
    problem = rules.outside_problem(point, BOUNDS, margin)
    assert problem == (None if inside else "lies outside the world's bounds")


def test_the_robot_may_not_start_inside_a_box_turned_or_not() -> None:
    assert rules.inside_box_problem((3.1, 2.0), (3.0, 2.0), (1.0, 0.4), 0.0, "desk") == (
        "starts inside box 'desk'"
    )
    assert rules.inside_box_problem((3.0, 2.4), (3.0, 2.0), (1.0, 0.4), 0.0, "desk") is None
    # Turned a quarter, the box's long side runs along y.
    turned = rules.inside_box_problem((3.0, 2.4), (3.0, 2.0), (1.0, 0.4), math.pi / 2, "desk")
    assert turned == "starts inside box 'desk'"


def test_an_object_is_held_by_a_person_of_the_world() -> None:
    assert rules.holder_problem(None, {"ann"}) is None
    assert rules.holder_problem("ann", {"ann"}) is None
    assert rules.holder_problem("zed", {"ann"}) == (
        "is held by 'zed', who is not a person of this world"
    )


def test_no_two_elements_share_a_name() -> None:
    assert rules.duplicate_problem("desk", {"desk"}) == "'desk' names two elements of this world"
    assert rules.duplicate_problem("desk", set()) is None


@pytest.mark.parametrize(("size", "fits"), [(0.08, True), (0.3, True), (30 * 0.01, True)])
def test_objects_that_fit_the_gripper(size: float, fits: bool) -> None:
    assert (rules.gripper_problem(size) is None) is fits


@pytest.mark.parametrize("size", [0.005, 0.31, 2.0])
def test_objects_that_do_not_fit_the_gripper(size: float) -> None:
    assert rules.gripper_problem(size) == "must lie in [0.01 m, 0.3 m] to fit the gripper"


def test_a_person_may_hold_several_objects() -> None:
    assert not hasattr(rules, "holdings_problem")

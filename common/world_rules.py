"""The rules a world keeps, shared by the compiler and the simulator.

The compiler reports a broken rule as a diagnostic at its place in the source; the simulator,
for a world built directly through its API, raises a `WorldError` with the same rule's text.
Each rule takes plain numbers and returns what is wrong, as a phrase that completes a
sentence about the element it was asked of ("this wall" + "has no length"), or None.
"""

from __future__ import annotations

import math
from collections.abc import Container, Iterable

Point = tuple[float, float]
Bounds = tuple[float, float, float, float]  # xmin, ymin, xmax, ymax

# Shorter than this, two points are one: a wall between them has no length.
MIN_LENGTH = 1e-6
# Points on the bounds themselves are inside, whatever the rounding of a unit conversion.
BOUNDS_TOLERANCE = 1e-9
# The sizes of object the Pioneer's gripper paddles close on, in metres.
GRIPPER_MIN, GRIPPER_MAX = 0.01, 0.3


def bounds_problem(bounds: Bounds) -> str | None:
    """The bounds are finite and span a positive area."""
    xmin, ymin, xmax, ymax = bounds
    if not all(math.isfinite(value) for value in bounds) or xmax <= xmin or ymax <= ymin:
        return "must be (xmin, ymin, xmax, ymax) with xmax > xmin and ymax > ymin"
    return None


def length_problem(start: Point, end: Point) -> str | None:
    """A wall runs between two different points."""
    return "has no length" if math.dist(start, end) < MIN_LENGTH else None


def positive_problem(value: float, what: str) -> str | None:
    """A length (thickness, height, radius, door width, size) is above zero."""
    return f"{what} must be positive" if value <= 0 else None


def size_problem(sizes: Iterable[float]) -> str | None:
    """Every extent of a box is above zero."""
    return "size must be positive" if any(size <= 0 for size in sizes) else None


def outside_problem(point: Point, bounds: Bounds, margin: float = 0.0) -> str | None:
    """A point lies within the bounds, `margin` in from each side (a negative margin lets it
    stick out, as a wall's end may by its thickness)."""
    xmin, ymin, xmax, ymax = bounds
    x, y = point
    inside = (
        xmin + margin - BOUNDS_TOLERANCE <= x <= xmax - margin + BOUNDS_TOLERANCE
        and ymin + margin - BOUNDS_TOLERANCE <= y <= ymax - margin + BOUNDS_TOLERANCE
    )
    return None if inside else "lies outside the world's bounds"


def inside_box_problem(
    point: Point, center: Point, size: Point, yaw: float, name: str
) -> str | None:
    """The robot does not start inside a box (its footprint, turned by `yaw`)."""
    cos, sin = math.cos(-yaw), math.sin(-yaw)
    dx, dy = point[0] - center[0], point[1] - center[1]
    along, across = cos * dx - sin * dy, sin * dx + cos * dy
    if abs(along) < size[0] / 2 and abs(across) < size[1] / 2:
        return f"starts inside box '{name}'"
    return None


def gripper_problem(size: float) -> str | None:
    """An object to carry fits between the gripper's paddles (30 cm is 0.3 m, rounding aside)."""
    if GRIPPER_MIN - BOUNDS_TOLERANCE <= size <= GRIPPER_MAX + BOUNDS_TOLERANCE:
        return None
    return f"must lie in [{GRIPPER_MIN:g} m, {GRIPPER_MAX:g} m] to fit the gripper"


def holder_problem(holder: str | None, people: Container[str]) -> str | None:
    """An object held at the start is held by a person of the same world."""
    if holder is not None and holder not in people:
        return f"is held by '{holder}', who is not a person of this world"
    return None


def duplicate_problem(name: str, taken: Container[str]) -> str | None:
    """No two elements of a world share a name."""
    return f"'{name}' names two elements of this world" if name in taken else None

"""Behavior primitives as potential-field motor schemas (Arkin), and the std set of VI.B.

A schema turns the sensor view into a heading vector in the robot frame (x ahead, y left),
whose length is at most its `gain`.  Action schemas (pick up, drop) output no vector but a
gripper command.  Whether a schema is applicable is decided by its behavior's IR
precondition, never by the schema itself, so the BAC index always matches the program.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from .errors import ProgramError
from .sensors import SensorView
from .status import GripperCommand

ParamValue = float | bool | str
Vector = tuple[float, float]
ZERO: Vector = (0.0, 0.0)


class MotorSchema(ABC):
    """Base class of every behavior primitive implementation, std or plugin.

    Subclasses set `name` (the schema name a .bnet file uses) and `parameters` (name ->
    Python type: float, bool or str for targets), override `vector`, and optionally set
    `action` to make the schema an action that outputs a gripper command instead.
    `defaults` fill parameters the behavior leaves out (the program's own schema
    signature defaults are applied first, by the runtime).
    """

    name: ClassVar[str]
    parameters: ClassVar[Mapping[str, type]] = {}
    defaults: ClassVar[Mapping[str, ParamValue]] = {}
    action: ClassVar[GripperCommand | None] = None

    def __init__(self, behavior_id: str, params: Mapping[str, ParamValue]) -> None:
        self.behavior_id = behavior_id
        params = {**self.defaults, **params}
        unknown = set(params) - set(self.parameters)
        if unknown:
            raise ProgramError(
                f"behavior {behavior_id!r}: schema {self.name!r} has no parameter "
                + ", ".join(repr(u) for u in sorted(unknown)),
                hint="parameters: " + ", ".join(self.parameters) if self.parameters else None,
            )
        missing = [p for p in self.parameters if p not in params]
        if missing:
            raise ProgramError(
                f"behavior {behavior_id!r}: schema {self.name!r} needs parameter "
                + ", ".join(repr(m) for m in missing)
            )
        self.params = dict(params)
        for key, kind in self.parameters.items():
            value = params[key]
            ok = isinstance(value, str) if kind is str else (
                isinstance(value, bool) if kind is bool else
                isinstance(value, int | float) and not isinstance(value, bool)
            )  # fmt: skip
            if not ok:
                raise ProgramError(
                    f"behavior {behavior_id!r}: parameter {key!r} of schema {self.name!r} "
                    f"must be a {kind.__name__}, got {value!r}"
                )

    def initialise(self) -> None:  # noqa: B027 - an optional hook, empty by design
        """Called when a fusion using this schema starts driving the robot (a step starts or
        resumes).  Stateless potential fields need nothing; stateful plugins reset here."""

    def terminate(self) -> None:  # noqa: B027 - an optional hook, empty by design
        """Called when that fusion stops driving (its step ended or its task was suspended)."""

    def number(self, key: str) -> float:
        return float(self.params[key])

    @abstractmethod
    def vector(self, view: SensorView) -> Vector:
        """The desired heading, robot frame; length at most the gain.  (0, 0) for none."""


class ActionSchema(MotorSchema):
    """An action: no heading, a gripper command when applicable and weighted."""

    def vector(self, view: SensorView) -> Vector:
        return ZERO


def _clip_length(x: float, y: float, limit: float) -> Vector:
    length = math.hypot(x, y)
    if length > limit > 0.0:
        return x * limit / length, y * limit / length
    return x, y


def _unit(x: float, y: float, gain: float) -> Vector:
    length = math.hypot(x, y)
    if length < 1e-12:
        return ZERO
    return gain * x / length, gain * y / length


def _repulsion(ranges: np.ndarray, cos: np.ndarray, sin: np.ndarray, safe: float) -> Vector:
    """Sum of unit vectors away from every return closer than `safe`, each weighted by how
    deep inside the safe distance it is; clipped to length 1."""
    inside = ranges < safe
    if not inside.any():
        return ZERO
    depth = (safe - ranges[inside]) / safe
    return _clip_length(-float(depth @ cos[inside]), -float(depth @ sin[inside]), 1.0)


class _RangeRepulsion(MotorSchema):
    """Repulsion from the returns of one range sensor within `safe_distance`, scaled by
    `gain`; subclasses say which sensor."""

    parameters: ClassVar[Mapping[str, type]] = {"safe_distance": float, "gain": float}

    @abstractmethod
    def returns(self, view: SensorView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ranges, cos of bearings, sin of bearings) of the sensor this schema avoids with."""

    def vector(self, view: SensorView) -> Vector:
        x, y = _repulsion(*self.returns(view), self.number("safe_distance"))
        return self.number("gain") * x, self.number("gain") * y


class LaserAvoid(_RangeRepulsion):
    """Laser obstacle avoidance: repulsion from laser returns within `safe_distance`."""

    name = "laser_avoid"
    defaults: ClassVar[Mapping[str, ParamValue]] = {"safe_distance": 0.8, "gain": 1.0}

    def returns(self, view: SensorView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return view.snapshot.laser_ranges, view.laser.cos, view.laser.sin


class RearSonarAvoid(_RangeRepulsion):
    """Rear sonar obstacle avoidance: repulsion from rear-ring echoes within `safe_distance`."""

    name = "rear_sonar_avoid"
    defaults: ClassVar[Mapping[str, ParamValue]] = {"safe_distance": 0.5, "gain": 1.0}

    def returns(self, view: SensorView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return view.snapshot.sonar_ranges, view.sonar.cos, view.sonar.sin


class GoalAttraction(MotorSchema):
    """Attraction to a goal object: a constant-magnitude pull toward the target's bearing
    (the dynamic target `requester` included)."""

    name = "goal_attraction"
    parameters: ClassVar[Mapping[str, type]] = {"goal": str, "gain": float}
    defaults: ClassVar[Mapping[str, ParamValue]] = {"gain": 1.0}

    def vector(self, view: SensorView) -> Vector:
        observation = view.target(str(self.params["goal"]))
        if not math.isfinite(observation.bearing):
            return ZERO
        gain = self.number("gain")
        return gain * math.cos(observation.bearing), gain * math.sin(observation.bearing)


class SpaceAttraction(MotorSchema):
    """Attraction to unoccupied space: toward the range-weighted mean of the free
    directions, which points down corridors and out of corners."""

    name = "space_attraction"
    parameters: ClassVar[Mapping[str, type]] = {"gain": float}
    defaults: ClassVar[Mapping[str, ParamValue]] = {"gain": 1.0}

    def vector(self, view: SensorView) -> Vector:
        ranges = view.snapshot.laser_ranges
        if ranges.size == 0:
            return self.number("gain"), 0.0
        weights = ranges * ranges  # long free beams dominate short cluttered ones
        return _unit(float(weights @ view.laser.cos), float(weights @ view.laser.sin),
                     self.number("gain"))  # fmt: skip


class WallAttraction(MotorSchema):
    """Attraction to walls: toward the nearest side wall when farther than `distance`,
    away from it when closer, proportionally to the error."""

    name = "wall_attraction"
    parameters: ClassVar[Mapping[str, type]] = {"distance": float, "gain": float}
    defaults: ClassVar[Mapping[str, ParamValue]] = {"distance": 0.8, "gain": 1.0}

    def vector(self, view: SensorView) -> Vector:
        wall, angle = view.side_wall()
        if not math.isfinite(wall):
            return ZERO
        desired = self.number("distance")
        pull = max(-1.0, min(1.0, (wall - desired) / desired)) * self.number("gain")
        return pull * math.cos(angle), pull * math.sin(angle)


class WallFollow(MotorSchema):
    """Tangent wall following: along the nearest side wall, corrected toward `distance`."""

    name = "wall_follow"
    parameters: ClassVar[Mapping[str, type]] = {"distance": float, "gain": float}
    defaults: ClassVar[Mapping[str, ParamValue]] = {"distance": 0.7, "gain": 1.0}

    def vector(self, view: SensorView) -> Vector:
        wall, angle = view.side_wall()
        if not math.isfinite(wall):
            return ZERO
        # `angle` is the perpendicular toward the wall; its tangent keeps the wall on the
        # same side while heading forward.
        tangent = angle - math.pi / 2 if angle > 0 else angle + math.pi / 2
        desired = self.number("distance")
        correction = max(-1.0, min(1.0, (wall - desired) / desired))
        x = math.cos(tangent) + 0.5 * correction * math.cos(angle)
        y = math.sin(tangent) + 0.5 * correction * math.sin(angle)
        return _unit(x, y, self.number("gain"))


class CircularAvoid(MotorSchema):
    """Circular avoidance: circle around the nearest obstacle ahead at `radius`, passing it
    on the side with more free space."""

    name = "circular_avoid"
    parameters: ClassVar[Mapping[str, type]] = {"radius": float, "gain": float}
    defaults: ClassVar[Mapping[str, ParamValue]] = {"radius": 0.6, "gain": 1.0}

    def vector(self, view: SensorView) -> Vector:
        front = view.laser.front
        if front.size == 0:
            return ZERO
        ranges = view.snapshot.laser_ranges
        nearest = front[int(np.argmin(ranges[front]))]
        bearing = float(view.laser.angles[nearest])
        distance = float(ranges[nearest])
        if abs(bearing) > 1e-6:
            pass_right = bearing > 0  # obstacle on the left: pass it on the right
        else:
            angles = view.laser.angles[front]
            left = ranges[front][angles > 0]
            right = ranges[front][angles < 0]
            right_free = right.mean() if right.size else 0.0
            pass_right = right_free >= (left.mean() if left.size else 0.0)
        tangent = bearing - math.pi / 2 if pass_right else bearing + math.pi / 2
        radius = self.number("radius")
        # Positive when too far (close in on the circle), negative when inside it.
        radial = max(-1.0, min(1.0, (distance - radius) / radius))
        x = math.cos(tangent) + 0.5 * radial * math.cos(bearing)
        y = math.sin(tangent) + 0.5 * radial * math.sin(bearing)
        return _unit(x, y, self.number("gain"))


class PickUp(ActionSchema):
    """Pick up: close the gripper on the object between the paddles.  `reach` documents the
    gripper geometry behind the snapshot's `object_in_reach`; the decision is the IR's."""

    name = "pick_up"
    parameters: ClassVar[Mapping[str, type]] = {"reach": float}
    defaults: ClassVar[Mapping[str, ParamValue]] = {"reach": 0.45}
    action = GripperCommand.CLOSE


class Drop(ActionSchema):
    """Drop: open the gripper."""

    name = "drop"
    parameters: ClassVar[Mapping[str, type]] = {"reach": float}
    defaults: ClassVar[Mapping[str, ParamValue]] = {"reach": 0.6}
    action = GripperCommand.OPEN


STD_SCHEMAS: tuple[type[MotorSchema], ...] = (
    LaserAvoid, GoalAttraction, SpaceAttraction, WallAttraction, RearSonarAvoid, WallFollow,
    CircularAvoid, PickUp, Drop,
)  # fmt: skip

"""The typed interfaces between the runtime and the world: what comes in, what goes out.

A simulator (or a real robot) adapter fills a `SensorSnapshot` each control tick — mostly by
handing over arrays it already has — and the posture detector reports `PostureEvent`s.  The
runtime answers with a `MotionCommand`.  Frames: robot frame, x ahead, y to the left, angles
in radians with left positive; map frame for the pose.  Units are SI throughout.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .status import AttentionMode, GripperCommand


@dataclass(frozen=True, slots=True)
class Pose:
    """The robot's pose estimate in the map frame (m, m, rad)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True, slots=True)
class TargetObservation:
    """What the robot knows of one target this tick: whether the camera sees it, and its
    range and bearing (robot frame) from the map and pose even when it is not seen."""

    visible: bool
    distance: float
    bearing: float


@dataclass(frozen=True, slots=True)
class SensorSnapshot:
    """Everything the program's sensor predicates are computed from, for one tick.

    `laser_angles` and `sonar_angles` are usually the same array object every tick; the
    runtime caches per-geometry work on them, so an adapter should not copy them.
    `targets` holds one observation per program target; `requester` may be omitted, in
    which case the runtime places the requester from the posture events it has received.
    """

    laser_ranges: np.ndarray
    """(n,) float, metres; a beam that hits nothing reads the laser's max range."""
    laser_angles: np.ndarray
    """(n,) float, radians, robot frame, left positive."""
    sonar_ranges: np.ndarray
    """(m,) float, metres: the rear sonar ring."""
    sonar_angles: np.ndarray
    """(m,) float, radians, robot frame (around pi for a rear ring)."""
    holding: bool
    """The gripper's break-beam: an object is held."""
    object_in_reach: bool
    """An object is between the open paddles."""
    pose: Pose
    targets: Mapping[str, TargetObservation] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class PostureEvent:
    """One detector output: a known `user` seen in `posture` at sim `time`, at `bearing`
    (robot frame, left positive) and `distance` from the robot (inf when the detector could
    not range the person).  One event per person per detector frame; the runtime filters
    the noise (missed and wrong frames).  `user` None is an unknown person: ignored.
    `posture` None: the person was recognised but their posture is not to be believed (the
    figure was cut by the frame's edge, too near the camera); the event only places them."""

    user: str | None
    posture: str | None
    time: float
    bearing: float
    distance: float


@dataclass(frozen=True, slots=True)
class MotionCommand:
    """The runtime's answer for one tick: differential-drive speeds and the gripper."""

    forward: float
    """m/s, positive ahead."""
    turn: float
    """rad/s, positive to the left (counter-clockwise)."""
    gripper: GripperCommand = GripperCommand.HOLD
    heading: tuple[float, float] = (0.0, 0.0)
    """The fused unit heading (robot frame) the speeds were made from; (0, 0) for none."""
    attention: AttentionMode = AttentionMode.NONE

    @property
    def heading_angle(self) -> float:
        return math.atan2(self.heading[1], self.heading[0])


STOP = MotionCommand(0.0, 0.0)

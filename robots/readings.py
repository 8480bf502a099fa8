"""Typed sensor readings: what the robot's decision path may read.  No ground truth here."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LaserScan:
    """One SICK LMS-200 sweep in the laser frame: `angles` (rad, 0 straight ahead, positive
    to the left) and `ranges` (m); a beam that hits nothing reads `max_range`."""

    stamp: float
    angles: np.ndarray
    ranges: np.ndarray
    max_range: float
    height: float


@dataclass(frozen=True)
class SonarReadings:
    """The two 8-transducer rings, each as ranges (m) with their bearings (rad, robot frame,
    positive to the left).  A transducer that hears no echo reads `max_range`."""

    stamp: float
    front_angles: np.ndarray
    front: np.ndarray
    rear_angles: np.ndarray
    rear: np.ndarray
    max_range: float


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics in pixels (OpenCV convention: pixel centres at integer coordinates)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def hfov(self) -> float:
        return float(2.0 * np.arctan(self.width / (2.0 * self.fx)))

    @property
    def vfov(self) -> float:
        return float(2.0 * np.arctan(self.height / (2.0 * self.fy)))


@dataclass(frozen=True)
class CameraFrame:
    """One PTZ frame: `rgb` is H x W x 3 uint8; `pan`/`tilt` (rad) are the PTZ head's angle
    readings, relative to the robot's body, when the frame was exposed at `stamp`; `height` is
    the optical centre's calibrated mount height above the floor (m).  What the robot knows,
    not the camera's true pose: the body's pitch is not in `tilt` (docs/robots.md)."""

    stamp: float
    rgb: np.ndarray
    intrinsics: CameraIntrinsics
    pan: float
    tilt: float
    height: float


@dataclass(frozen=True)
class Odometry:
    """Wheel odometry integrated from the start pose (odom frame): metres, radians, and the
    velocities measured from the wheel encoders."""

    stamp: float
    x: float
    y: float
    yaw: float
    forward: float
    turn: float


@dataclass(frozen=True)
class PoseEstimate:
    """What a localization stack would report in the map frame, with its standard deviations."""

    stamp: float
    x: float
    y: float
    yaw: float
    std_xy: float
    std_yaw: float


@dataclass(frozen=True)
class GripperState:
    """The gripper: `holding` (the inner break-beam), whether the paddles are `moving` or
    `closed`, and `in_reach` (an object is between the open paddles' reach, so closing now
    would pick it up; sampled at the odometry rate)."""

    stamp: float
    holding: bool
    moving: bool
    closed: bool
    in_reach: bool = False
    """An object is between the open paddles: closing them now would pick it up."""


@dataclass(frozen=True)
class PtzState:
    """The camera head's current pan, tilt (rad) and horizontal field of view (rad)."""

    pan: float
    tilt: float
    hfov: float

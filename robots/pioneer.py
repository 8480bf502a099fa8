"""The Pioneer 3DX body: its URDF, wheel joints, differential drive and wheel odometry."""

from __future__ import annotations

import math
from importlib import resources

import numpy as np
from pybullet_utils.bullet_client import BulletClient

from bnet.common.angles import wrap_angle

from .readings import Odometry, PoseEstimate
from .specs import DriveLimits, NoiseConfig, Pose2D

WHEEL_RADIUS = 0.0975
WHEEL_TRACK = 0.33
URDF_NAME = "pioneer3dx.urdf"


def urdf_path() -> str:
    """The packaged Pioneer 3DX URDF file."""
    return str(resources.files("bnet.robots").joinpath("assets", URDF_NAME))


def _ramp(current: float, target: float, up: float, down: float, dt: float) -> float:
    """Move `current` toward `target`, accelerating at most `up` and braking at most `down`."""
    speeding_up = abs(target) > abs(current) and target * current >= 0
    limit = (up if speeding_up else down) * dt
    return current + max(-limit, min(limit, target - current))


DROP_HEIGHT = 0.002  # m above the floor the robot is placed at, to settle onto its wheels


class Pioneer3DX:
    """The robot body in one physics client.  It owns its URDF and joints; the `World` owns
    time and calls `apply_drive` once per physics step."""

    def __init__(self, client: BulletClient, start: Pose2D, limits: DriveLimits) -> None:
        self.client = client
        self.limits = limits
        orientation = client.getQuaternionFromEuler((0.0, 0.0, start.yaw))
        self.body = client.loadURDF(
            urdf_path(),
            (start.x, start.y, DROP_HEIGHT),
            orientation,
            flags=client.URDF_USE_INERTIA_FROM_FILE,
        )
        self.links: dict[str, int] = {"base_link": -1}
        self.joints: dict[str, int] = {}
        for index in range(client.getNumJoints(self.body)):
            info = client.getJointInfo(self.body, index)
            self.joints[info[1].decode()] = index
            self.links[info[12].decode()] = index
        self.wheels = (self.joints["left_wheel_joint"], self.joints["right_wheel_joint"])
        for wheel in self.wheels:
            client.changeDynamics(
                self.body, wheel, lateralFriction=1.0, rollingFriction=0.0, spinningFriction=0.0
            )
        client.changeDynamics(
            self.body,
            self.links["caster"],
            lateralFriction=0.0,
            rollingFriction=0.0,
            spinningFriction=0.0,
        )
        # Free the wheels from pybullet's default velocity motors before driving them.
        client.setJointMotorControlArray(
            self.body,
            list(self.wheels),
            client.VELOCITY_CONTROL,
            targetVelocities=[0.0, 0.0],
            forces=[0.0, 0.0],
        )
        self._target = (0.0, 0.0)
        self._command = (0.0, 0.0)
        self._wheel_targets = (math.nan, math.nan)
        # The optical centre's height with the wheels on a flat floor and the body level: the
        # calibrated mount height a real robot's camera model carries (0.477 m), not the
        # physics' reading, which rocks by a millimetre or so as the body pitches.
        self.camera_mount_height = self.link_pose("camera_frame")[0][2] - DROP_HEIGHT

    # ------------------------------------------------------------------ commands

    def set_velocity(self, forward_m_s: float, turn_rad_s: float) -> None:
        """Command a forward speed (m/s) and turn rate (rad/s, positive = left), clamped to
        the platform's limits and reached under its acceleration limits."""
        lim = self.limits
        forward = max(-lim.max_speed, min(lim.max_speed, float(forward_m_s)))
        turn = max(-lim.max_turn_rate, min(lim.max_turn_rate, float(turn_rad_s)))
        if not (math.isfinite(forward) and math.isfinite(turn)):
            forward, turn = 0.0, 0.0
        self._target = (forward, turn)

    @property
    def target(self) -> tuple[float, float]:
        """The (forward, turn) last asked for, clamped to the limits: what the ramp heads for."""
        return self._target

    @property
    def commanded(self) -> tuple[float, float]:
        """The ramped (forward, turn) the wheels are being driven at right now."""
        return self._command

    def apply_drive(self, dt: float) -> None:
        lim = self.limits
        v = _ramp(self._command[0], self._target[0], lim.accel, lim.decel, dt)
        w = _ramp(self._command[1], self._target[1], lim.turn_accel, lim.turn_accel, dt)
        self._command = (v, w)
        left = (v - w * WHEEL_TRACK / 2.0) / WHEEL_RADIUS
        right = (v + w * WHEEL_TRACK / 2.0) / WHEEL_RADIUS
        if (left, right) != self._wheel_targets:
            self._wheel_targets = (left, right)
            force = lim.wheel_max_torque
            self.client.setJointMotorControlArray(
                self.body,
                list(self.wheels),
                self.client.VELOCITY_CONTROL,
                targetVelocities=[left, right],
                forces=[force, force],
            )

    # ------------------------------------------------------------------ state

    def true_pose(self) -> Pose2D:
        """Ground truth: for the World, the renderer and evaluation, never the decision path."""
        position, orientation = self.client.getBasePositionAndOrientation(self.body)
        yaw = self.client.getEulerFromQuaternion(orientation)[2]
        return Pose2D(position[0], position[1], yaw)

    def wheel_states(self) -> tuple[float, float, float, float]:
        """(left angle, right angle, left rate, right rate) in radians and rad/s."""
        left, right = self.client.getJointStates(self.body, list(self.wheels))
        return left[0], right[0], left[1], right[1]

    def link_pose(self, link: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """World position and orientation quaternion of a named link's frame."""
        index = self.links[link]
        if index < 0:
            return self.client.getBasePositionAndOrientation(self.body)
        state = self.client.getLinkState(self.body, index, computeForwardKinematics=True)
        return state[4], state[5]


class WheelOdometry:
    """Dead reckoning from the wheel encoders, with error proportional to the distance each
    wheel rolled (`noise.odometry_per_meter`)."""

    def __init__(self, robot: Pioneer3DX, noise: NoiseConfig, rng: np.random.Generator) -> None:
        self.robot = robot
        self.sigma = noise.odometry_per_meter
        self.rng = rng
        self.x = self.y = self.yaw = 0.0
        left, right, _, _ = robot.wheel_states()
        self._last = (left, right)
        self.latest = Odometry(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def update(self, stamp: float) -> Odometry:
        left, right, left_rate, right_rate = self.robot.wheel_states()
        d_left = (left - self._last[0]) * WHEEL_RADIUS
        d_right = (right - self._last[1]) * WHEEL_RADIUS
        self._last = (left, right)
        if self.sigma > 0:
            d_left += self.rng.normal(0.0, self.sigma * abs(d_left) + 1e-12)
            d_right += self.rng.normal(0.0, self.sigma * abs(d_right) + 1e-12)
        ds = (d_left + d_right) / 2.0
        dyaw = (d_right - d_left) / WHEEL_TRACK
        mid = self.yaw + dyaw / 2.0
        self.x += ds * math.cos(mid)
        self.y += ds * math.sin(mid)
        self.yaw = wrap_angle(self.yaw + dyaw)
        forward = (left_rate + right_rate) * WHEEL_RADIUS / 2.0
        turn = (right_rate - left_rate) * WHEEL_RADIUS / WHEEL_TRACK
        self.latest = Odometry(stamp, self.x, self.y, self.yaw, forward, turn)
        return self.latest


class PoseEstimator:
    """A localization stack's output: the true pose plus Gaussian noise."""

    def __init__(self, robot: Pioneer3DX, noise: NoiseConfig, rng: np.random.Generator) -> None:
        self.robot = robot
        self.std_xy = noise.pose_xy
        self.std_yaw = noise.pose_yaw
        self.rng = rng
        self.latest: PoseEstimate | None = None

    def update(self, stamp: float) -> PoseEstimate:
        pose = self.robot.true_pose()
        dx, dy = self.rng.normal(0.0, 1.0, 2) * self.std_xy
        dyaw = self.rng.normal(0.0, 1.0) * self.std_yaw
        self.latest = PoseEstimate(
            stamp,
            pose.x + float(dx),
            pose.y + float(dy),
            wrap_angle(pose.yaw + float(dyaw)),
            self.std_xy,
            self.std_yaw,
        )
        return self.latest

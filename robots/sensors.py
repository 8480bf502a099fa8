"""The Pioneer's sensors: SICK LMS-200 laser, two sonar rings, the PTZ camera head, gripper.

Each sensor reads the physics client when the `World` says it is due and returns a typed
reading from `readings.py`.  Range sensors use pybullet's batched ray casts.
"""

from __future__ import annotations

import math

import numpy as np
from pybullet_utils.bullet_client import BulletClient

from .pioneer import Pioneer3DX
from .readings import CameraIntrinsics, GripperState, LaserScan, PtzState, SonarReadings

LASER_BEAMS = 181
LASER_FOV = math.pi

# Bearings of the P3DX sonar transducers (degrees, positive to the left), left to right.
FRONT_SONAR_DEG = (90.0, 50.0, 30.0, 10.0, -10.0, -30.0, -50.0, -90.0)
REAR_SONAR_DEG = (-90.0, -130.0, -150.0, -170.0, 170.0, 150.0, 130.0, 90.0)
SONAR_HEIGHT = 0.20
SONAR_RING_RADIUS = 0.21
FRONT_RING_CENTRE = 0.04
REAR_RING_CENTRE = -0.08
SONAR_CONE_HALF = math.radians(12.0)
SONAR_CONE_RAYS = 5
# pybullet casts a batch's rays on all cores (0) rather than one (its default, 1): each ray
# is cast on its own, so the hits are the same either way, and a laser scan takes about half
# the time on two cores.
RAY_THREADS = 0


def _yaw_of(client: BulletClient, orientation: tuple[float, ...]) -> float:
    return client.getEulerFromQuaternion(orientation)[2]


class Laser:
    """SICK LMS-200: 181 beams over 180 degrees at 1 degree, `max_range` metres, Gaussian
    range noise."""

    def __init__(
        self,
        client: BulletClient,
        robot: Pioneer3DX,
        max_range: float,
        sigma: float,
        rng: np.random.Generator,
    ) -> None:
        self.client = client
        self.robot = robot
        self.max_range = max_range
        self.sigma = sigma
        self.rng = rng
        self.angles = np.linspace(-LASER_FOV / 2, LASER_FOV / 2, LASER_BEAMS)
        self.latest: LaserScan | None = None

    def scan(self, stamp: float) -> LaserScan:
        position, orientation = self.robot.link_pose("laser_frame")
        yaw = _yaw_of(self.client, orientation)
        directions = np.stack(
            [np.cos(self.angles + yaw), np.sin(self.angles + yaw), np.zeros_like(self.angles)],
            axis=1,
        )
        origin = np.asarray(position)
        ends = origin + directions * self.max_range
        hits = self.client.rayTestBatch(
            [tuple(position)] * LASER_BEAMS, ends.tolist(), numThreads=RAY_THREADS
        )
        fractions = np.fromiter((h[2] if h[0] >= 0 else 1.0 for h in hits), float, LASER_BEAMS)
        ranges = fractions * self.max_range
        hit = fractions < 1.0
        if self.sigma > 0:
            ranges = np.where(hit, ranges + self.rng.normal(0.0, self.sigma, LASER_BEAMS), ranges)
        ranges = np.clip(ranges, 0.0, self.max_range)
        ranges.setflags(write=False)
        self.latest = LaserScan(stamp, self.angles, ranges, self.max_range, float(position[2]))
        return self.latest


class SonarRings:
    """Front and rear rings of 8 transducers; each is a fan of rays over its cone and reads the
    nearest echo."""

    def __init__(
        self,
        client: BulletClient,
        robot: Pioneer3DX,
        max_range: float,
        sigma: float,
        rng: np.random.Generator,
    ) -> None:
        self.client = client
        self.robot = robot
        self.max_range = max_range
        self.sigma = sigma
        self.rng = rng
        self.front_angles = np.radians(FRONT_SONAR_DEG)
        self.rear_angles = np.radians(REAR_SONAR_DEG)
        bearings = np.concatenate([self.front_angles, self.rear_angles])
        centres = np.array([FRONT_RING_CENTRE] * 8 + [REAR_RING_CENTRE] * 8)
        offsets = np.linspace(-SONAR_CONE_HALF, SONAR_CONE_HALF, SONAR_CONE_RAYS)
        # Per ray, in the robot frame: start point (x, y) and direction angle.
        self._bearing = np.repeat(bearings, SONAR_CONE_RAYS)
        self._dir = self._bearing + np.tile(offsets, 16)
        self._start = np.stack(
            [
                np.repeat(centres, SONAR_CONE_RAYS) + SONAR_RING_RADIUS * np.cos(self._bearing),
                SONAR_RING_RADIUS * np.sin(self._bearing),
            ],
            axis=1,
        )
        self.latest: SonarReadings | None = None

    def ping(self, stamp: float) -> SonarReadings:
        pose = self.robot.true_pose()
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        sx = pose.x + c * self._start[:, 0] - s * self._start[:, 1]
        sy = pose.y + s * self._start[:, 0] + c * self._start[:, 1]
        z = np.full_like(sx, SONAR_HEIGHT)
        starts = np.stack([sx, sy, z], axis=1)
        angle = self._dir + pose.yaw
        ends = (
            starts
            + np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=1)
            * self.max_range
        )
        hits = self.client.rayTestBatch(starts.tolist(), ends.tolist(), numThreads=RAY_THREADS)
        fractions = np.fromiter((h[2] if h[0] >= 0 else 1.0 for h in hits), float, len(hits))
        per_sonar = fractions.reshape(16, SONAR_CONE_RAYS).min(axis=1) * self.max_range
        hit = per_sonar < self.max_range
        if self.sigma > 0:
            per_sonar = np.where(hit, per_sonar + self.rng.normal(0.0, self.sigma, 16), per_sonar)
        per_sonar = np.clip(per_sonar, 0.0, self.max_range)
        front, rear = per_sonar[:8].copy(), per_sonar[8:].copy()
        front.setflags(write=False)
        rear.setflags(write=False)
        self.latest = SonarReadings(
            stamp, self.front_angles, front, self.rear_angles, rear, self.max_range
        )
        return self.latest


class PtzHead:
    """Pan-tilt-zoom head after the Canon VC-C4 fitted to Pioneers: pan +-100 deg at up to
    90 deg/s, tilt -30..+90 deg at up to 70 deg/s, zoom as horizontal field of view 3..48 deg
    changing at up to 25 deg/s."""

    PAN_LIMIT = math.radians(100.0)
    TILT_MIN = math.radians(-30.0)
    TILT_MAX = math.radians(90.0)
    PAN_SPEED = math.radians(90.0)
    TILT_SPEED = math.radians(70.0)
    HFOV_MIN = math.radians(3.0)
    HFOV_MAX = math.radians(48.0)
    ZOOM_SPEED = math.radians(25.0)

    def __init__(self, hfov: float) -> None:
        self.pan = 0.0
        self.tilt = 0.0
        self.hfov = min(max(hfov, self.HFOV_MIN), math.radians(120.0))
        self._widest = self.hfov  # a wider lens than the VC-C4's, if configured
        self._target = (0.0, 0.0, self.hfov)

    def point(self, pan: float, tilt: float) -> None:
        self._target = (
            max(-self.PAN_LIMIT, min(self.PAN_LIMIT, pan)),
            max(self.TILT_MIN, min(self.TILT_MAX, tilt)),
            self._target[2],
        )

    def zoom(self, hfov: float) -> None:
        widest = max(self.HFOV_MAX, self._widest)
        self._target = (self._target[0], self._target[1], max(self.HFOV_MIN, min(widest, hfov)))

    def update(self, dt: float) -> None:
        def toward(value: float, target: float, speed: float) -> float:
            return value + max(-speed * dt, min(speed * dt, target - value))

        self.pan = toward(self.pan, self._target[0], self.PAN_SPEED)
        self.tilt = toward(self.tilt, self._target[1], self.TILT_SPEED)
        self.hfov = toward(self.hfov, self._target[2], self.ZOOM_SPEED)

    def state(self) -> PtzState:
        return PtzState(self.pan, self.tilt, self.hfov)


def intrinsics_for(width: int, height: int, hfov: float) -> CameraIntrinsics:
    """Square-pixel pinhole intrinsics of a `width` x `height` image with horizontal FOV."""
    fx = (width / 2.0) / math.tan(hfov / 2.0)
    return CameraIntrinsics(width, height, fx, fx, width / 2.0 - 0.5, height / 2.0 - 0.5)


def camera_pose(
    client: BulletClient, robot: Pioneer3DX, pan: float, tilt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(eye, forward, up) unit vectors of the optical frame in world coordinates."""
    position, orientation = robot.link_pose("camera_frame")
    rotation = np.asarray(client.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    ct, st, cp, sp = math.cos(tilt), math.sin(tilt), math.cos(pan), math.sin(pan)
    forward = rotation @ np.array([ct * cp, ct * sp, st])
    up = rotation @ np.array([-st * cp, -st * sp, ct])
    return np.asarray(position), forward, up


def camera_matrices(
    client: BulletClient,
    eye: np.ndarray,
    forward: np.ndarray,
    up: np.ndarray,
    intrinsics: CameraIntrinsics,
    *,
    near: float = 0.05,
    far: float = 30.0,
) -> tuple[list[float], list[float]]:
    """pybullet view and projection matrices for a camera pose and intrinsics."""
    view = client.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist())
    projection = client.computeProjectionMatrixFOV(
        math.degrees(intrinsics.vfov), intrinsics.width / intrinsics.height, near, far
    )
    return list(view), list(projection)


class Gripper:
    """The P3DX gripper: `pick_up` closes the paddles and, once closed, holds the nearest
    object within `reach` in front; `drop` opens them.  Each takes `actuation_time`."""

    LATERAL_TOLERANCE = 0.15
    MAX_HEIGHT = 1.0
    # A user holding something out for the robot puts it between the paddles when they come
    # this near (m): people hand things over; they do not wait for a robot to line its
    # 0.3 m-wide gripper up with their hands by itself.
    HANDOVER_REACH = 0.6

    def __init__(
        self, client: BulletClient, robot: Pioneer3DX, reach: float, actuation_time: float
    ) -> None:
        self.client = client
        self.robot = robot
        self.reach = reach
        self.actuation_time = actuation_time
        self.closed = False
        self.held: str | None = None
        self.held_offset = 0.0
        self._pending: tuple[str, float] | None = None

    @property
    def moving(self) -> bool:
        return self._pending is not None

    def request(self, action: str, now: float) -> bool:
        """Start closing (`"pick_up"`) or opening (`"drop"`); False when already moving."""
        if self._pending is not None:
            return False
        self._pending = (action, now + self.actuation_time)
        return True

    def due(self, now: float) -> str | None:
        """The action whose actuation completes at `now`, if any (cleared when returned)."""
        if self._pending is not None and now >= self._pending[1] - 1e-9:
            action = self._pending[0]
            self._pending = None
            return action
        return None

    def candidate(self, objects: dict[str, int]) -> str | None:
        """The name of the nearest object inside the grasp region, or None."""
        position, orientation = self.robot.link_pose("gripper_frame")
        yaw = _yaw_of(self.client, orientation)
        c, s = math.cos(yaw), math.sin(yaw)
        best: tuple[float, str] | None = None
        for name, body in objects.items():
            (ox, oy, oz), _ = self.client.getBasePositionAndOrientation(body)
            dx, dy = ox - position[0], oy - position[1]
            ahead = c * dx + s * dy
            lateral = -s * dx + c * dy
            if (
                -0.05 <= ahead <= self.reach
                and abs(lateral) <= self.LATERAL_TOLERANCE
                and oz <= self.MAX_HEIGHT
                and (best is None or ahead < best[0])
            ):
                best = (ahead, name)
        return None if best is None else best[1]

    def attach(self, name: str, size: float) -> None:
        """Hold `name`; the World then keeps it between the paddles every physics step (a
        kinematic attach: a fixed constraint to the light object made the robot nose-dive
        when braking)."""
        self.held = name
        self.held_offset = size / 2 + 0.01
        self.closed = True

    def held_pose(self) -> tuple[tuple[float, float, float], tuple[float, ...]]:
        """Where the held object sits: between the paddles, `size / 2` ahead of the grasp
        point."""
        position, orientation = self.robot.link_pose("gripper_frame")
        yaw = _yaw_of(self.client, orientation)
        offset = self.held_offset
        return (
            (
                position[0] + math.cos(yaw) * offset,
                position[1] + math.sin(yaw) * offset,
                position[2],
            ),
            orientation,
        )

    def offer_pose(
        self, held_at: tuple[float, float, float], holder_at: tuple[float, float]
    ) -> tuple[tuple[float, float, float], tuple[float, ...]] | None:
        """Where a person at `holder_at` holding something out at `held_at` puts it when
        this empty gripper comes within `HANDOVER_REACH` of it, the person before it:
        between the paddles, at the height it is held; None when the gripper is not there to
        take it."""
        # Closed on nothing is no refusal (`pick_up` opens and closes the paddles again), and
        # while the paddles move the person keeps it there.
        if self.held is not None:
            return None
        position, orientation = self.robot.link_pose("gripper_frame")
        if math.dist(position[:2], held_at[:2]) > self.HANDOVER_REACH:
            return None
        yaw = _yaw_of(self.client, orientation)
        # The person must stand before the paddles (the hands may be above the robot's
        # body: it drove up under the parcel).
        dx, dy = holder_at[0] - position[0], holder_at[1] - position[1]
        if dx * math.cos(yaw) + dy * math.sin(yaw) < 0:
            return None  # the gripper's opening faces away: nothing to put it in
        ahead = self.reach / 2
        return (
            (
                position[0] + math.cos(yaw) * ahead,
                position[1] + math.sin(yaw) * ahead,
                min(held_at[2], self.MAX_HEIGHT - 0.05),
            ),
            orientation,
        )

    def release(self) -> str | None:
        name, self.held = self.held, None
        self.closed = False
        return name

    def state(self, stamp: float, in_reach: bool) -> GripperState:
        return GripperState(stamp, self.held is not None, self.moving, self.closed, in_reach)

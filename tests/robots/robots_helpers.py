"""Worlds and configs the simulator tests share: a plain walled room, no noise."""

from __future__ import annotations

from bnet.robots import (
    Clothing,
    NoiseConfig,
    PersonSpec,
    Pose2D,
    RobotConfig,
    Wall,
    WorldSpec,
)

QUIET = NoiseConfig(
    laser_range=0.0,
    sonar_range=0.0,
    odometry_per_meter=0.0,
    pose_xy=0.0,
    pose_yaw=0.0,
    camera_pixel=0.0,
)
ROOM = (0.0, 0.0, 6.0, 4.0)
WALL_HALF = 0.05


def room(
    *,
    people: tuple[PersonSpec, ...] = (),
    start: Pose2D | None = None,
    extra_walls: tuple[Wall, ...] = (),
    **extra: object,
) -> WorldSpec:
    """A 6 x 4 m room with 0.1 m walls on its bounds (plus `extra_walls`); the robot starts
    at (1, 2) by default."""
    start = start or Pose2D(1.0, 2.0, 0.0)
    walls = (
        Wall((0.0, 0.0), (6.0, 0.0)),
        Wall((6.0, 0.0), (6.0, 4.0)),
        Wall((6.0, 4.0), (0.0, 4.0)),
        Wall((0.0, 4.0), (0.0, 0.0)),
        *extra_walls,
    )
    return WorldSpec(
        name="room", bounds=ROOM, robot_start=start, walls=walls, people=people, **extra
    )  # type: ignore[arg-type]


def quiet_config(**overrides: object) -> RobotConfig:
    options: dict[str, object] = {"noise": QUIET, "camera_enabled": False}
    options.update(overrides)
    return RobotConfig(**options)  # type: ignore[arg-type]


def person(
    name: str = "Alice",
    shirt: str = "red",
    at: tuple[float, float] = (4.0, 2.0),
    yaw: float = 3.14159,
    **extra: object,
) -> PersonSpec:
    return PersonSpec(name, Clothing(shirt=shirt), at, yaw=yaw, **extra)  # type: ignore[arg-type]

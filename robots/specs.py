"""Plain dataclass specs of a world and of the robot's configuration, with validation.

These are what the lead maps the compiled language IR onto: a `WorldSpec` (walls, boxes,
cylinders, visit targets, objects to carry, people, the robot's start pose) and a
`RobotConfig` (sensor rates, noise levels, drive limits).  Nothing here touches pybullet.
`validate_world` collects every problem and raises one `WorldError` listing them all.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

from bnet.common import world_rules as rules

from .colors import ColorError, parse_color
from .errors import WorldError

Color = str | tuple[float, float, float]
Point = tuple[float, float]

# Footprint radius of the Pioneer 3DX (half its 45 x 38 cm diagonal) used for overlap checks.
ROBOT_RADIUS = 0.30
# Who draws camera frames (`RobotConfig.renderer`).
RENDERERS = ("tiny", "raster")
# Footprint radius of a standing person, for overlap checks.
PERSON_RADIUS = 0.25


@dataclass(frozen=True)
class Wall:
    """A straight wall segment from `start` to `end` (metres, floor plane)."""

    start: Point
    end: Point
    thickness: float = 0.1
    height: float = 2.5
    color: Color = "wall"


@dataclass(frozen=True)
class Box:
    """A box obstacle (desk, cabinet) standing on the floor; `size` is full x, y, z extent."""

    center: Point
    size: tuple[float, float, float]
    yaw: float = 0.0
    color: Color = "wood"
    name: str = ""


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder obstacle (pillar, bin, chair stem) standing on the floor."""

    center: Point
    radius: float
    height: float
    color: Color = "gray"
    name: str = ""


@dataclass(frozen=True)
class Target:
    """A visit target: a tall colored post the camera can see and the laser can range."""

    name: str
    position: Point
    color: Color
    height: float = 1.6
    radius: float = 0.08


@dataclass(frozen=True)
class CarryObject:
    """An object the gripper can carry.  `held_by` names a person who holds it at start."""

    name: str
    position: Point
    color: Color
    size: float = 0.08
    mass: float = 0.15
    held_by: str | None = None


@dataclass(frozen=True)
class Clothing:
    """The five color regions the posture detector models, top to bottom (paper, sec. V)."""

    hair: Color = "hair_brown"
    skin: Color = "skin_light"
    shirt: Color = "red"
    trousers: Color = "denim"
    shoes: Color = "black"


@dataclass(frozen=True)
class PersonSpec:
    """A person in the world.  `known` is ground truth only: a user or an unknown passer-by."""

    name: str
    clothing: Clothing
    start: Point
    yaw: float = 0.0
    height: float = 1.75
    known: bool = True
    present: bool = True


@dataclass(frozen=True)
class Pose2D:
    """A pose on the floor: metres and radians (counter-clockwise from +x)."""

    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class WorldSpec:
    """Everything needed to build a world; `bounds` is (xmin, ymin, xmax, ymax)."""

    name: str
    bounds: tuple[float, float, float, float]
    robot_start: Pose2D
    walls: tuple[Wall, ...] = ()
    boxes: tuple[Box, ...] = ()
    cylinders: tuple[Cylinder, ...] = ()
    targets: tuple[Target, ...] = ()
    objects: tuple[CarryObject, ...] = ()
    people: tuple[PersonSpec, ...] = ()
    exits: tuple[Point, ...] = ()
    floor_color: Color = "floor"

    def target(self, name: str) -> Target:
        for target in self.targets:
            if target.name == name:
                return target
        raise WorldError(f"world {self.name!r} has no target named {name!r}")

    def person(self, name: str) -> PersonSpec:
        for person in self.people:
            if person.name == name:
                return person
        raise WorldError(f"world {self.name!r} has no person named {name!r}")


@dataclass(frozen=True)
class DriveLimits:
    """Pioneer 3DX drive limits.  Speeds from the P3DX data sheet (1.2 m/s, 300 deg/s);
    accelerations are ARIA-like defaults, deliberately gentle for indoor service work."""

    max_speed: float = 1.2
    max_turn_rate: float = math.radians(300.0)
    accel: float = 0.5
    decel: float = 0.8
    turn_accel: float = math.radians(200.0)
    wheel_max_torque: float = 6.0


@dataclass(frozen=True)
class NoiseConfig:
    """Standard deviations of every noise source (all zero gives a noise-free robot)."""

    laser_range: float = 0.01
    sonar_range: float = 0.03
    odometry_per_meter: float = 0.02
    pose_xy: float = 0.05
    pose_yaw: float = math.radians(2.0)
    camera_pixel: float = 0.0


@dataclass(frozen=True)
class RobotConfig:
    """Sensor rates (Hz), camera settings and noise of the simulated Pioneer 3DX.

    A camera frame is exposed at `camera_hz` and delivered `camera_latency` seconds later
    (0.1 s: about what a PTZ camera, frame grabber and Player gave on the real robot); the
    frame's `stamp` is its exposure time.  `async_render` renders frames in
    `render_workers` child processes while physics runs (same pixels; faster only when a
    core is free — on a loaded machine in-process rendering wins, see docs/robots.md; a
    script using it needs the usual ``if __name__ == "__main__":`` guard, since workers are
    spawned); with `render_in_main` this process renders one band in three too.
    `renderer` picks who draws the frames: "tiny" (pybullet's TinyRenderer, the default, which
    every posture model and paper run so far was made with) or "raster" (`raster.py`: the
    world's own boxes and cylinders in TinyRenderer's colours, nearly every pixel identical,
    several times faster, in-process only; docs/robots.md, "Two renderers").
    """

    physics_hz: float = 240.0
    laser_hz: float = 10.0
    sonar_hz: float = 10.0
    camera_hz: float = 10.0
    odometry_hz: float = 10.0
    pose_hz: float = 5.0
    people_hz: float = 60.0
    camera_width: int = 320
    camera_height: int = 240
    camera_hfov_deg: float = 48.0
    camera_enabled: bool = True
    camera_latency: float = 0.1
    async_render: bool = False
    render_workers: int = 1
    render_in_main: bool = True
    renderer: Literal["tiny", "raster"] = "tiny"
    laser_max_range: float = 8.0
    sonar_max_range: float = 5.0
    gripper_reach: float = 0.4
    gripper_time: float = 0.5
    drive: DriveLimits = field(default_factory=DriveLimits)
    noise: NoiseConfig = field(default_factory=NoiseConfig)

    def validate(self) -> None:
        problems: list[str] = []
        for name in (
            "physics_hz",
            "laser_hz",
            "sonar_hz",
            "camera_hz",
            "odometry_hz",
            "pose_hz",
            "people_hz",
        ):
            if getattr(self, name) <= 0:
                problems.append(f"robot config: {name} must be positive")
        for name in ("laser_hz", "sonar_hz", "camera_hz", "odometry_hz", "pose_hz", "people_hz"):
            if getattr(self, name) > self.physics_hz:
                problems.append(f"robot config: {name} cannot exceed physics_hz")
        if self.camera_width < 16 or self.camera_height < 16:
            problems.append("robot config: the camera image must be at least 16x16 pixels")
        if not 1.0 <= self.camera_hfov_deg <= 120.0:
            problems.append("robot config: camera_hfov_deg must lie in [1, 120]")
        if self.render_workers < 1:
            problems.append("robot config: render_workers must be at least 1")
        if self.renderer not in RENDERERS:
            problems.append(
                f"robot config: renderer must be one of {', '.join(RENDERERS)}, "
                f"got {self.renderer!r}"
            )
        elif self.renderer == "raster" and self.async_render:
            problems.append(
                "robot config: async_render needs the tiny renderer; the raster renderer "
                "draws in-process"
            )
        if self.camera_latency < 0:
            problems.append("robot config: camera_latency cannot be negative")
        if problems:
            raise WorldError(problems)


# --------------------------------------------------------------------------- validation


def _check_color(problems: list[str], what: str, color: Color) -> None:
    try:
        parse_color(color)
    except ColorError as error:
        problems.append(f"{what}: {error}")


def _point_segment_distance(p: Point, a: Point, b: Point) -> float:
    ax, ay = a
    bx, by = b
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(p[0] - (ax + t * dx), p[1] - (ay + t * dy))


def _point_box_distance(p: Point, box: Box) -> float:
    c, s = math.cos(-box.yaw), math.sin(-box.yaw)
    lx = c * (p[0] - box.center[0]) - s * (p[1] - box.center[1])
    ly = s * (p[0] - box.center[0]) + c * (p[1] - box.center[1])
    dx = max(abs(lx) - box.size[0] / 2, 0.0)
    dy = max(abs(ly) - box.size[1] / 2, 0.0)
    return math.hypot(dx, dy)


def clearance(spec: WorldSpec, p: Point) -> float:
    """Distance from `p` to the nearest wall, box, cylinder or target surface (floor plane)."""
    best = math.inf
    for wall in spec.walls:
        best = min(best, _point_segment_distance(p, wall.start, wall.end) - wall.thickness / 2)
    for box in spec.boxes:
        best = min(best, _point_box_distance(p, box))
    for cyl in spec.cylinders:
        best = min(best, math.hypot(p[0] - cyl.center[0], p[1] - cyl.center[1]) - cyl.radius)
    for target in spec.targets:
        best = min(
            best, math.hypot(p[0] - target.position[0], p[1] - target.position[1]) - target.radius
        )
    return best


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


def validate_world(spec: WorldSpec) -> None:
    """Raise a `WorldError` listing every problem with `spec`, or return quietly.

    The rules a compiled world already keeps are bnet.common.world_rules, the compiler's
    own; the rest (finite numbers, colors, what the gripper can hold, the robot's
    footprint) matter only to a world built directly through this API."""
    wrong = rules.bounds_problem(spec.bounds)
    if wrong is not None:
        raise WorldError(f"world {spec.name!r}: bounds {spec.bounds} {wrong}")
    problems: list[str] = []
    _check_color(problems, "floor", spec.floor_color)
    for i, wall in enumerate(spec.walls):
        problems += _wall_problems(spec, i, wall)
    for i, box in enumerate(spec.boxes):
        what = f"box {box.name or i} at {box.center}"
        problems += _said(what, rules.size_problem(box.size), f", got {box.size}")
        problems += _placement(spec, what, box.center)
        _check_color(problems, what, box.color)
    for i, cyl in enumerate(spec.cylinders):
        what = f"cylinder {cyl.name or i} at {cyl.center}"
        problems += _said(what, rules.positive_problem(cyl.radius, "its radius"))
        problems += _said(what, rules.positive_problem(cyl.height, "its height"))
        problems += _placement(spec, what, cyl.center)
        _check_color(problems, what, cyl.color)
    taken: set[str] = set()
    for target in spec.targets:
        what = f"target {target.name!r}"
        problems += _claim(taken, target.name, "target")
        problems += _placement(spec, f"{what} at {target.position}", target.position)
        problems += _said(what, rules.positive_problem(target.height, "its height"))
        problems += _said(what, rules.positive_problem(target.radius, "its radius"))
        _check_color(problems, what, target.color)
    for obj in spec.objects:
        problems += _claim(taken, obj.name, "object")
        problems += _object_problems(spec, obj)
    for person in spec.people:
        problems += _claim(taken, person.name, "person")
        problems += _person_problems(spec, person)
    for exit_point in spec.exits:
        problems += _placement(spec, f"exit {exit_point}", exit_point)
    problems += _robot_problems(spec)
    if problems:
        raise WorldError(problems, hint="fix the world spec; every problem is listed above")


def _said(what: str, problem: str | None, detail: str = "") -> list[str]:
    """A shared rule's finding about `what`, as one problem line (or none)."""
    return [] if problem is None else [f"{what}: {problem}{detail}"]


def _placement(spec: WorldSpec, what: str, point: Point, margin: float = 0.0) -> list[str]:
    problem = rules.outside_problem(point, spec.bounds, margin)
    return [] if problem is None else [f"{what} {problem} {spec.bounds}"]


def _claim(taken: set[str], name: str, kind: str) -> list[str]:
    if not name:
        return [f"a {kind} needs a name"]
    problem = rules.duplicate_problem(name, taken)
    taken.add(name)
    return [] if problem is None else [f"{kind} {problem}"]


def _wall_problems(spec: WorldSpec, index: int, wall: Wall) -> list[str]:
    what = f"wall {index} from {wall.start} to {wall.end}"
    if not _finite((*wall.start, *wall.end, wall.thickness, wall.height)):
        return [f"{what}: coordinates must be finite numbers"]
    problems = _said(what, rules.length_problem(wall.start, wall.end))
    problems += _said(what, rules.positive_problem(wall.thickness, "its thickness"))
    problems += _said(what, rules.positive_problem(wall.height, "its height"))
    for end in (wall.start, wall.end):
        outside = _placement(spec, f"{what}: end {end}", end, -wall.thickness)
        if outside:
            problems += outside
            break
    _check_color(problems, what, wall.color)
    return problems


def _object_problems(spec: WorldSpec, obj: CarryObject) -> list[str]:
    what = f"object {obj.name!r}"
    problems = _placement(spec, f"{what} at {obj.position}", obj.position)
    size = rules.gripper_problem(obj.size)
    if size is not None:
        problems.append(f"{what}: size {obj.size:g} m {size}")
    problems += _said(what, rules.positive_problem(obj.mass, "its mass"))
    people = {person.name for person in spec.people}
    holder = rules.holder_problem(obj.held_by, people)
    if holder is not None:
        problems.append(f"{what} {holder} ({', '.join(sorted(people)) or 'no people'})")
    _check_color(problems, what, obj.color)
    return problems


def _person_problems(spec: WorldSpec, person: PersonSpec) -> list[str]:
    what = f"person {person.name!r}"
    problems = _placement(spec, f"{what} at {person.start}", person.start)
    if not 1.0 <= person.height <= 2.2:
        problems.append(f"{what}: height {person.height} m must lie in [1.0, 2.2]")
    for part in ("hair", "skin", "shirt", "trousers", "shoes"):
        _check_color(problems, f"{what} {part}", getattr(person.clothing, part))
    return problems


def _robot_problems(spec: WorldSpec) -> list[str]:
    start = spec.robot_start
    p = (start.x, start.y)
    if not _finite((start.x, start.y, start.yaw)):
        return ["robot start: coordinates must be finite numbers"]
    outside = _placement(spec, f"robot start {p}", p, ROBOT_RADIUS)
    if outside:
        return outside
    problems = []
    gap = clearance(spec, p)
    if gap < ROBOT_RADIUS:
        problems.append(
            f"robot start {p} overlaps an obstacle (clearance {gap:.2f} m, the "
            f"robot needs {ROBOT_RADIUS:.2f} m)"
        )
    for person in spec.people:
        if person.present and math.dist(p, person.start) < ROBOT_RADIUS + PERSON_RADIUS:
            problems.append(f"robot start {p} overlaps person {person.name!r}")
    return problems

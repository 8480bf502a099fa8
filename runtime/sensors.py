"""The std sensor predicates, computed from a `SensorSnapshot`.

Each predicate instance (`distance_to(target1)`) is a `SensorKey` and owns one column of a
float vector the conditions are evaluated on; booleans are 0.0/1.0.  Column 0 is the
constant 1.0 so that constant conditions need no special case.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .errors import ProgramError, SnapshotError
from .snapshot import SensorSnapshot, TargetObservation

SensorKey = tuple[str, tuple[str, ...]]
"""A sensor predicate and its (entity-name) arguments: ("distance_to", ("target1",))."""

FRONT_HALF_WIDTH = math.pi / 2  # nearest_obstacle: the front 180 degrees
AHEAD_HALF_WIDTH = math.radians(30)  # front_obstacle: within 30 degrees of ahead
SIDE_SECTOR = (math.radians(60), math.radians(120))  # where a wall beside the robot is seen


class LaserGeometry:
    """Per-beam trigonometry and sector masks for one laser's angle array, computed once and
    reused while the adapter passes the same angles (the usual case)."""

    def __init__(self, angles: np.ndarray) -> None:
        self.angles = angles
        self.cos = np.cos(angles)
        self.sin = np.sin(angles)
        absolute = np.abs(angles)
        self.front = np.flatnonzero(absolute <= FRONT_HALF_WIDTH + 1e-9)
        self.ahead = np.flatnonzero(absolute <= AHEAD_HALF_WIDTH + 1e-9)
        in_sector = (absolute >= SIDE_SECTOR[0]) & (absolute <= SIDE_SECTOR[1])
        self.sides = (  # (left, right)
            np.flatnonzero(in_sector & (angles > 0)),
            np.flatnonzero(in_sector & (angles < 0)),
        )
        self.abs_sin = np.abs(self.sin)


class _GeometryCache:
    def __init__(self) -> None:
        self._cached: tuple[np.ndarray, LaserGeometry] | None = None  # angles, geometry

    def get(self, angles: np.ndarray) -> LaserGeometry:
        cached = self._cached
        if cached is None or (angles is not cached[0] and not np.array_equal(angles, cached[0])):
            cached = self._cached = (angles, LaserGeometry(angles))
        return cached[1]


@dataclass(slots=True)
class SensorView:
    """What schemas and predicates read in one tick: the snapshot, the cached geometry of its
    scanners, and every target's observation (including the runtime-placed requester)."""

    snapshot: SensorSnapshot
    laser: LaserGeometry
    sonar: LaserGeometry
    targets: Mapping[str, TargetObservation]
    _wall: tuple[float, float] | None = None

    def target(self, name: str) -> TargetObservation:
        observation = self.targets.get(name)
        if observation is None:
            raise SnapshotError(
                f"the snapshot has no observation of target {name!r}, which the program reads",
                hint="fill SensorSnapshot.targets with one TargetObservation per program target",
            )
        return observation

    # -- derived quantities shared by predicates and schemas

    def side_wall(self) -> tuple[float, float]:
        """(perpendicular distance, direction of the perpendicular) of the nearest wall beside
        the robot, from a line fitted through that side's returns; (inf, 0) when none.
        Computed once per tick: both a predicate and schemas read it."""
        if self._wall is None:
            self._wall = self._fit_side_wall()
        return self._wall

    def _fit_side_wall(self) -> tuple[float, float]:
        ranges = self.snapshot.laser_ranges
        best: tuple[float, np.ndarray, float] | None = None
        for side, sign in zip(self.laser.sides, (1.0, -1.0), strict=True):
            if side.size == 0:
                continue
            perpendicular = ranges[side] * self.laser.abs_sin[side]
            nearest = float(perpendicular.min())
            if best is None or nearest < best[0]:
                best = (nearest, side[perpendicular <= 2.0 * nearest + 1e-9], sign)
        if best is None or not math.isfinite(best[0]) or ranges.size == 0:
            return math.inf, 0.0
        nearest, beams, sign = best
        if nearest >= 0.95 * float(ranges.max()):
            return math.inf, 0.0  # every side beam is at max range: no wall seen
        if beams.size < 3:
            return nearest, sign * math.pi / 2
        x = ranges[beams] * self.laser.cos[beams]
        y = ranges[beams] * self.laser.sin[beams]
        cx, cy = float(x.mean()), float(y.mean())
        dx, dy = x - cx, y - cy
        direction = 0.5 * math.atan2(2.0 * float(dx @ dy), float(dx @ dx - dy @ dy))
        nx, ny = -math.sin(direction), math.cos(direction)
        distance = nx * cx + ny * cy
        if distance < 0:  # orient the normal from the robot toward the wall
            nx, ny, distance = -nx, -ny, -distance
        return distance, math.atan2(ny, nx)


def _min_over(ranges: np.ndarray, indices: np.ndarray) -> float:
    return float(ranges[indices].min()) if indices.size else math.inf


def rear_obstacle(snapshot: SensorSnapshot) -> float:
    """Nearest rear sonar echo in metres (inf without a rear ring)."""
    ranges = snapshot.sonar_ranges
    return float(ranges.min()) if ranges.size else math.inf


def _scalar_sensors() -> dict[str, Callable[[SensorView], float]]:
    return {
        "nearest_obstacle": lambda v: _min_over(v.snapshot.laser_ranges, v.laser.front),
        "front_obstacle": lambda v: _min_over(v.snapshot.laser_ranges, v.laser.ahead),
        "rear_obstacle": lambda v: rear_obstacle(v.snapshot),
        "wall_distance": lambda v: v.side_wall()[0],
        "open_space": lambda v: (
            float(v.snapshot.laser_ranges.max()) if v.snapshot.laser_ranges.size else 0.0
        ),
        "holding": lambda v: 1.0 if v.snapshot.holding else 0.0,
        "object_in_reach": lambda v: 1.0 if v.snapshot.object_in_reach else 0.0,
    }


_TARGET_SLOT = {"visible": 0, "distance_to": 1, "bearing_to": 2}
_TARGET_SENSORS = frozenset(_TARGET_SLOT)

PROVIDED_SENSORS = frozenset(_scalar_sensors()) | frozenset(_TARGET_SENSORS)


class SensorColumns:
    """Assigns each sensor key the program reads a column, and fills the vector each tick."""

    def __init__(self, keys: Iterable[SensorKey]) -> None:
        scalar = _scalar_sensors()
        self.keys: list[SensorKey] = []
        self.column: dict[SensorKey, int] = {}
        self._readers: list[tuple[int, Callable[[SensorView], float]]] = []
        # target -> [visible, distance, bearing] columns (-1: not read): one lookup per target
        self._per_target: dict[str, list[int]] = {}
        for key in keys:
            if key in self.column:
                continue
            name, args = key
            column = len(self.keys) + 1
            if name in scalar:
                if args:
                    raise ProgramError(f"sensor {name!r} takes no arguments, got {args}")
                self._readers.append((column, scalar[name]))
            elif name in _TARGET_SENSORS:
                if len(args) != 1:
                    raise ProgramError(f"sensor {name!r} takes one target, got {args}")
                slots = self._per_target.setdefault(args[0], [-1, -1, -1])
                slots[_TARGET_SLOT[name]] = column
            else:
                raise ProgramError(
                    f"the program reads sensor {name!r}, which this runtime does not provide",
                    hint="provided: " + ", ".join(sorted(PROVIDED_SENSORS)),
                )
            self.column[key] = column
            self.keys.append(key)
        self._targets = [(name, s[0], s[1], s[2]) for name, s in self._per_target.items()]
        self._vector = np.ones(len(self.keys) + 1)
        self._laser = _GeometryCache()
        self._sonar = _GeometryCache()

    @property
    def size(self) -> int:
        return len(self.keys) + 1

    def view(
        self,
        snapshot: SensorSnapshot,
        targets: Mapping[str, TargetObservation],
        *,
        check: bool = True,
    ) -> SensorView:
        if check:
            check_snapshot(snapshot)
        laser = self._laser.get(snapshot.laser_angles)
        return SensorView(snapshot, laser, self._sonar.get(snapshot.sonar_angles), targets)

    def fill(self, view: SensorView) -> np.ndarray:
        """The sensor vector for this view (a fresh array: callers may keep it)."""
        vector = self._vector.copy()
        for column, reader in self._readers:
            vector[column] = reader(view)
        for name, seen, distance, bearing in self._targets:
            observation = view.target(name)
            if seen > 0:
                vector[seen] = 1.0 if observation.visible else 0.0
            if distance > 0:
                vector[distance] = observation.distance
            if bearing > 0:
                vector[bearing] = observation.bearing
        return vector


def check_snapshot(snapshot: SensorSnapshot) -> None:
    """Raise SnapshotError unless the scanner arrays are 1-D numpy arrays of matching sizes."""
    for name in ("laser_ranges", "laser_angles", "sonar_ranges", "sonar_angles"):
        value = getattr(snapshot, name)
        if not isinstance(value, np.ndarray) or value.ndim != 1:
            raise SnapshotError(f"SensorSnapshot.{name} must be a 1-D numpy array")
    if snapshot.laser_ranges.shape != snapshot.laser_angles.shape:
        raise SnapshotError(
            f"laser_ranges has {snapshot.laser_ranges.size} beams but laser_angles "
            f"{snapshot.laser_angles.size}"
        )
    if snapshot.sonar_ranges.shape != snapshot.sonar_angles.shape:
        raise SnapshotError(
            f"sonar_ranges has {snapshot.sonar_ranges.size} readings but sonar_angles "
            f"{snapshot.sonar_angles.size}"
        )


def check_signatures(declared: Sequence[tuple[str, int]]) -> None:
    """Every sensor the program declares (name, number of params) must be one we provide."""
    scalar = _scalar_sensors()
    for name, arity in declared:
        if name in scalar and arity == 0:
            continue
        if name in _TARGET_SENSORS and arity == 1:
            continue
        raise ProgramError(
            f"the program declares sensor {name!r} with {arity} parameter(s), which this "
            "runtime does not provide",
            hint="provided: " + ", ".join(sorted(PROVIDED_SENSORS)),
        )

"""A tiny deterministic 2-D world for closed-loop runtime tests: a unicycle robot, a laser
ray-cast against the room's walls and round obstacles, targets, one object, and people who
show postures on a script.  No physics, no noise unless asked: the same commands give the
same snapshots, so traces can be compared byte for byte."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bnet.runtime import Pose, PostureEvent, SensorSnapshot, TargetObservation
from bnet.runtime.snapshot import MotionCommand
from bnet.runtime.status import GripperCommand

LASER_ANGLES = np.linspace(-math.pi / 2, math.pi / 2, 91)
SONAR_ANGLES = np.linspace(math.pi - 0.8, math.pi + 0.8, 8)
MAX_RANGE = 8.0
CAMERA_HALF_FOV = math.radians(35)
REACH_DISTANCE = 1.3  # m: people see the robot come up to a target (robots.scenario's rule)


@dataclass
class PostureShow:
    """`user` at `position` shows `posture` from `start` for `duration` s."""

    user: str
    position: tuple[float, float]
    posture: str
    start: float
    duration: float


@dataclass
class World:
    width: float = 20.0
    height: float = 12.0
    pose: list[float] = field(default_factory=lambda: [2.0, 6.0, 0.0])
    targets: dict[str, tuple[float, float]] = field(default_factory=lambda: {
        "target1": (5.5, 2.0), "target2": (16.0, 2.5), "target3": (10.0, 10.0),
    })  # fmt: skip
    obstacles: list[tuple[float, float, float]] = field(default_factory=list)  # x, y, radius
    object_at: tuple[float, float] | None = None
    holding: bool = False
    shows: list[PostureShow] = field(default_factory=list)
    detector_period: float = 0.2

    def _rays(self, angles: np.ndarray) -> np.ndarray:
        x, y, yaw = self.pose
        directions = yaw + angles
        dx, dy = np.cos(directions), np.sin(directions)
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(dx > 0, (self.width - x) / dx, np.where(dx < 0, -x / dx, np.inf))
            ty = np.where(dy > 0, (self.height - y) / dy, np.where(dy < 0, -y / dy, np.inf))
        ranges = np.minimum(tx, ty)
        for ox, oy, radius in self.obstacles:
            fx, fy = x - ox, y - oy
            b = fx * dx + fy * dy
            c = fx * fx + fy * fy - radius * radius
            disc = b * b - c
            hit = -b - np.sqrt(np.maximum(disc, 0.0))
            ranges = np.where((disc >= 0) & (hit > 0), np.minimum(ranges, hit), ranges)
        return np.minimum(ranges, MAX_RANGE)

    def _observe(self, position: tuple[float, float]) -> TargetObservation:
        x, y, yaw = self.pose
        dx, dy = position[0] - x, position[1] - y
        bearing = math.atan2(math.sin(math.atan2(dy, dx) - yaw), math.cos(math.atan2(dy, dx) - yaw))
        distance = math.hypot(dx, dy)
        return TargetObservation(abs(bearing) <= CAMERA_HALF_FOV and distance < 9.0, distance,
                                 bearing)  # fmt: skip

    def snapshot(self) -> SensorSnapshot:
        in_reach = False
        if self.object_at is not None and not self.holding:
            observation = self._observe(self.object_at)
            in_reach = observation.distance < 0.35 and abs(observation.bearing) < 0.5
        return SensorSnapshot(
            laser_ranges=self._rays(LASER_ANGLES), laser_angles=LASER_ANGLES,
            sonar_ranges=self._rays(SONAR_ANGLES), sonar_angles=SONAR_ANGLES,
            holding=self.holding, object_in_reach=in_reach,
            pose=Pose(*self.pose),
            targets={name: self._observe(p) for name, p in self.targets.items()},
        )  # fmt: skip

    def postures(self, time: float) -> list[PostureEvent]:
        """Detector frames every `detector_period` s for the shows under way."""
        frames = time / self.detector_period
        if abs(frames - round(frames)) > 1e-6:
            return []
        events = []
        for show in self.shows:
            if show.start <= time < show.start + show.duration:
                observation = self._observe(show.position)
                events.append(PostureEvent(show.user, show.posture, time,
                                           observation.bearing, observation.distance))  # fmt: skip
        return events

    def apply(self, command: MotionCommand, dt: float) -> None:
        x, y, yaw = self.pose
        yaw += command.turn * dt
        x += command.forward * math.cos(yaw) * dt
        y += command.forward * math.sin(yaw) * dt
        self.pose = [min(max(x, 0.2), self.width - 0.2), min(max(y, 0.2), self.height - 0.2),
                     math.atan2(math.sin(yaw), math.cos(yaw))]  # fmt: skip
        if command.gripper is GripperCommand.CLOSE and self.snapshot().object_in_reach:
            self.holding = True
            self.object_at = None
        elif command.gripper is GripperCommand.OPEN and self.holding:
            self.holding = False
            self.object_at = (self.pose[0], self.pose[1])


def run(runtime, world: World, *, start: float, stop: float, dt: float = 0.1) -> float:
    """Tick the runtime in the world from `start` until `stop` (exclusive); returns the time
    the next tick would have."""
    steps = round((stop - start) / dt)
    time = start
    for k in range(steps):
        time = round(start + k * dt, 9)
        command = runtime.tick(time, world.snapshot(), world.postures(time))
        world.apply(command, dt)
    return round(start + steps * dt, 9)


Watch = tuple[str, str | None, tuple[int, ...] | None]  # event, task, path (None: any)


@dataclass
class Cue:
    """When the trace reports `event` for `task` (and `path`), and every `also` has been
    reported, `user` walks up to the robot (`distance` ahead of it) `delay` s later and shows
    `posture` for `duration` s."""

    event: str
    task: str | None
    user: str
    posture: str
    delay: float = 0.0
    path: tuple[int, ...] | None = None
    at: float | None = None  # or at a fixed time
    duration: float = 6.0
    distance: float = 1.5
    also: tuple[Watch, ...] = ()
    # What people perceive (`("sound", cue, user)`, `("at", target)`, `("carries",
    # object)`), for cues of an IR scenario: watched from when the cue before fired.
    perceived: tuple[tuple[str, ...], ...] = ()
    shows: bool = True  # False: the cue's person shows nothing (walks, receives)

    @property
    def watches(self) -> tuple[Watch, ...]:
        return ((self.event, self.task, self.path), *self.also)


def _watched_as(event) -> set[Watch]:
    """The watches a trace event satisfies (`task_requested` is the scenario's name for a
    received request)."""
    if event.event == "request_received":
        return {("task_requested", event.request, None)}
    if event.event == "sound_cue":
        return {("sound", event.cue, event.user)}  # type: ignore[dict-item]
    return {(event.event, event.task, None), (event.event, event.task, event.path)}


@dataclass
class Scenario:
    """Cues that fire on trace events, like the IR scenario's `on` triggers."""

    world: World
    cues: list[Cue]
    fired: set[int] = field(default_factory=set)
    pending: list[tuple[float, int]] = field(default_factory=list)
    reported: set[Watch] = field(default_factory=set)
    held_by: dict[str, str] = field(default_factory=dict)  # user -> the object they hold out
    perceived: dict[int, set] = field(default_factory=dict)  # armed cue -> seen since armed
    holding: bool = False
    offered_by: str | None = None  # whose object lies to be taken

    def __post_init__(self) -> None:
        if self.cues:
            self._arm(0)

    def _arm(self, index: int) -> None:
        if self.cues[index].perceived:
            self.perceived[index] = set()

    def perceive(self, event: tuple[str, ...], time: float) -> None:
        for index, seen in list(self.perceived.items()):
            cue = self.cues[index]
            if event in cue.perceived:
                seen.add(event)
                if seen.issuperset(cue.perceived):
                    del self.perceived[index]
                    self._fire(index, time + cue.delay)

    def _fire(self, index: int, due: float) -> None:
        """Cue `index` fires at `due`; the next cue is watched from then."""
        self.fired.add(index)
        self.pending.append((due, index))

    def listen(self, event) -> None:
        now = _watched_as(event)
        if event.event == "sound_cue":
            self.perceive(("sound", event.cue, event.user), event.t)
        self.reported |= now
        for index, cue in enumerate(self.cues):
            if index in self.fired or cue.at is not None or cue.perceived:
                continue
            if now.intersection(cue.watches) and self.reported.issuperset(cue.watches):
                self.fired.add(index)
                self.pending.append((event.t + cue.delay, index))

    def advance(self, time: float) -> None:
        x, y, _ = self.world.pose
        for name, (tx, ty) in self.world.targets.items():
            if math.hypot(tx - x, ty - y) <= REACH_DISTANCE:  # there, whenever armed
                self.perceive(("at", name), time)
        if self.world.holding and not self.holding and self.offered_by in self.held_by:
            for show in self.world.shows:  # what they held out was taken: they stand up
                if show.user == self.offered_by and show.posture == "kneeling_with_object":
                    show.duration = min(show.duration, time - show.start)
            self.perceive(("carries", self.held_by[self.offered_by]), time)
        self.holding = self.world.holding
        for index, cue in enumerate(self.cues):
            if cue.at is not None and index not in self.fired and time >= cue.at - 1e-9:
                self._fire(index, cue.at)
        for due, index in sorted(self.pending):
            if due <= time + 1e-9:
                self.pending.remove((due, index))
                if index + 1 < len(self.cues):
                    self._arm(index + 1)
                cue = self.cues[index]
                if not cue.shows:
                    continue
                x, y, yaw = self.world.pose
                spot = (x + cue.distance * math.cos(yaw), y + cue.distance * math.sin(yaw))
                self.world.shows.append(PostureShow(cue.user, spot, cue.posture, time,
                                                    cue.duration))  # fmt: skip
                if cue.posture == "kneeling_with_object":
                    self.world.object_at = spot  # they hold out the object to be taken
                    self.offered_by = cue.user


def run_scenario(runtime, scenario: Scenario, *, start: float, stop: float, dt: float = 0.1):
    steps = round((stop - start) / dt)
    for k in range(steps):
        time = round(start + k * dt, 9)
        scenario.advance(time)
        command = runtime.tick(time, scenario.world.snapshot(), scenario.world.postures(time))
        scenario.world.apply(command, dt)
    return round(start + steps * dt, 9)


def cues_from_ir(scenario) -> list[Cue]:
    """An IR scenario's cues as kinematic-world cues: each person walks up (approach), shows
    the posture for its duration, and leaves; a cue showing nothing still fires, in turn."""
    cues = []
    for cue in scenario.cues:
        show = next((a for a in cue.actions if a.kind == "show"), None)
        approach = next((a for a in cue.actions if a.kind == "approach"), None)
        distance = approach.distance if approach is not None else 1.5
        posture, duration = (show.posture, show.duration) if show else ("standing", 0.0)
        trigger = cue.trigger
        if trigger.kind == "at":
            cues.append(Cue("at", None, cue.person, posture, at=trigger.time, duration=duration,
                            distance=distance, shows=show is not None))  # fmt: skip
        else:
            cues.append(Cue("perceived", None, cue.person, posture, delay=trigger.delay,
                            duration=duration, distance=distance, shows=show is not None,
                            perceived=tuple(_perceived(e) for e in trigger.events)))  # fmt: skip
    return cues


def _perceived(event) -> tuple[str, ...]:
    if event.kind == "sound":
        return ("sound", event.sound, event.user)
    if event.kind == "at":
        return ("at", event.target)
    return ("carries", event.object)

"""The robot in the loop: simulator sensors -> runtime, camera frames -> detector -> runtime,
runtime commands -> simulator, runtime events -> scenario.

What the runtime is told comes only from the robot's own sensors and its map: laser and
sonar ranges, the gripper's break-beams, the localisation estimate, the map's target
positions seen through that estimate, and the posture detector's reading of camera frames.
The simulator's ground truth (who is where doing what) is written beside the trace for
evaluation and never read here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np

from bnet import ir
from bnet.app.training.models import CameraSetup
from bnet.app.wiring.camera import ground_camera
from bnet.app.wiring.mapping import scenario_spec, world_spec
from bnet.common.angles import wrap_angle
from bnet.perception.model import PostureModel
from bnet.perception.recognizer import PostureRecognizer
from bnet.robots import specs
from bnet.robots.readings import LaserScan
from bnet.robots.simulation import Simulation
from bnet.robots.walkable import RouteField, WalkableGrid
from bnet.runtime.runtime import Runtime
from bnet.runtime.snapshot import Pose, PostureEvent, SensorSnapshot, TargetObservation
from bnet.runtime.status import GripperCommand
from bnet.runtime.trace import EventKind, Trace, TraceEvent

if TYPE_CHECKING:
    from bnet.perception.detector import Detection
    from bnet.robots.readings import CameraFrame

CONTROL_HZ = 10.0
# Physics at 120 Hz: docs/robots.md measured drive accuracy as good as at 240 Hz.
PHYSICS_HZ = 120.0
# The camera runs at CAMERA_HZ while it sees anyone and IDLE_CAMERA_HZ after IDLE_AFTER
# seconds of empty frames (a rendered frame is most of a tick's cost).
CAMERA_HZ = 10.0
IDLE_CAMERA_HZ = 5.0
IDLE_AFTER = 2.0
MAX_PAN = math.radians(90.0)  # the PTZ head follows an attended person this far aside
# A target counts as seen when it is inside the camera's field of view and the laser beam
# toward it is not cut short by something nearer (people, furniture, walls).
VISIBILITY_MARGIN = 0.4
# The robot's map: walls and furniture grown by this much (its half width and a margin), on
# which the way to each target is planned.
MAP_CLEARANCE = 0.3
ROUTE_LOOKAHEAD = 3.0  # m down the planned way the robot heads for
# A person the camera cannot range (cut by the frame's edge, too near) is ranged by the
# nearest laser return within this angle of their bearing (their legs, at 1-4 m).
LEG_WINDOW = math.radians(3.0)
LEG_MIN_RANGE = 0.3  # m: nothing nearer is a person standing before the robot
LEG_MARGIN = 0.3  # m a cut figure's laser range may exceed the camera's bound by


@dataclass
class LoopStatus:
    time: float
    current: str | None
    step: str | None
    queue: tuple[str, ...]
    people: list[tuple[str, str]]  # (user, posture) recognised in the last frame


@dataclass
class FrameLog:
    """Per camera frame: what the detector reported (for the run's recognition rates)."""

    time: float
    detections: list[dict[str, object]] = field(default_factory=list)


class LoopObserver(Protocol):
    """Watches the loop without acting on it (the run's recorder, app/record/)."""

    def frame(self, loop: ClosedLoop, frame: CameraFrame, detections: Sequence[Detection]) -> None:
        """A camera frame the detector read, with what it found."""

    def tick(self, loop: ClosedLoop) -> None:
        """A control tick is over: the runtime has decided and the robot was commanded."""


# A figure whose box comes this near the frame's top or bottom edge is cut by it.
EDGE_ROWS = 2


def _whole_figure(box: tuple[float, float, float, float], width: int, height: int) -> bool:
    """Whether the detector saw the figure whole: a person cut by the frame's top or bottom
    edge (too near the camera, or arms raised out of it) has a wrong shape and, without the
    feet on the floor, a wrong range; such readings are logged but not believed (a kneeling
    person 2 m away, the feet out of view, read as arms up)."""
    x0, y0, x1, y1 = box
    centre = (x0 + x1) / 2
    return y0 > EDGE_ROWS and y1 < height - EDGE_ROWS and 0 <= centre < width


def _leg_range(bearing: float, laser: LaserScan | None) -> float:
    """The nearest laser return within `LEG_WINDOW` of `bearing` (robot frame), or inf."""
    if laser is None:
        return math.inf
    near = np.abs(np.asarray(laser.angles) - bearing) <= LEG_WINDOW
    ranges = np.asarray(laser.ranges)[near]
    ranges = ranges[(ranges >= LEG_MIN_RANGE) & (ranges < laser.max_range)]
    return float(ranges.min()) if ranges.size else math.inf


def person_range(camera: float | None, whole: bool, legs: float) -> float | None:
    """The range to report for a recognised person: the camera's (`camera`, from the feet on
    the floor) for a whole figure, else the laser's along their bearing (`legs`, inf for no
    return; for a whole figure inf means unranged).  A figure cut by the frame's edge is
    nearer than the floor its lowest row shows, which `camera` is then: a return beyond it
    is whatever the beam met past the person (a wall, as they slide out of the view), and
    the person is not placed (None)."""
    if whole:
        return camera if camera is not None else legs
    bound = math.inf if camera is None else camera + LEG_MARGIN
    return legs if legs <= bound else None


class ClosedLoop:
    def __init__(
        self,
        program: ir.Program,
        scenario: ir.Scenario,
        world: ir.World,
        models: list[PostureModel],
        *,
        seed: int,
        camera: CameraSetup,
        trace: Trace,
        truth_path: Path | None = None,
        gui: bool = False,
        camera_enabled: bool = True,
    ) -> None:
        self.program = program
        self.scenario = scenario
        self.world = world_spec(world)
        self.camera_setup = camera
        config = specs.RobotConfig(
            camera_width=camera.width,
            camera_height=camera.height,
            camera_hfov_deg=camera.hfov_deg,
            camera_enabled=camera_enabled,
            physics_hz=PHYSICS_HZ,
            camera_hz=CAMERA_HZ,
            renderer=camera.renderer,
        )
        self.sim = Simulation(
            self.world,
            config,
            scenario=scenario_spec(scenario, program=program, world=world, seed=seed),
            seed=seed,
            gui=gui,
            truth_path=truth_path,
        )
        # The scenario's queue policy (Table IV is LIFO among equals, Table V FIFO).
        self.runtime = Runtime(
            replace(program, queue=scenario.queue),
            trace=trace,
            navigator=self._way_to,
        )
        self.runtime.trace.subscribe(self._forward_event)
        self.recognizer = PostureRecognizer.from_models(models) if models else None
        self.frames: list[FrameLog] = []
        self.observers: list[LoopObserver] = []
        self._last_frame_stamp: float | None = None
        self._last_seen_anyone = 0.0
        self._pan = 0.0
        self._camera_hz = CAMERA_HZ
        self._people: list[tuple[str, str]] = []
        self._targets = {target.name: target.position for target in self.world.targets}
        # The static map (walls, furniture, target posts; nobody in it): the way to each target.
        self._grid = WalkableGrid(self.world, clearance=MAP_CLEARANCE)
        self._routes = {name: RouteField(self._grid, xy) for name, xy in self._targets.items()}
        self._people_routes: dict[tuple[int, int], RouteField] = {}
        self.sim.robot.point_camera(0.0, math.radians(camera.tilt_deg))

    def close(self) -> None:
        self.sim.close()

    # ------------------------------------------------------------------ events

    def _forward_event(self, event: TraceEvent) -> None:
        """Let the people hear the robot's sounds: all they learn of what it does, beyond
        what they see of it in the simulation."""
        if event.event is EventKind.SOUND_CUE and event.cue:
            # The robot turns to whoever it plays the sound for: they know it is theirs (a
            # sound for nobody in particular, "excuse me", is for whoever is in its way).
            self.sim.notify(("sound", event.cue, event.user))

    # ------------------------------------------------------------------ sensing

    def _pose(self) -> Pose:
        estimate = self.sim.robot.pose_estimate()
        assert estimate is not None  # sampled at time 0
        return Pose(estimate.x, estimate.y, estimate.yaw)

    def _targets_seen(
        self, pose: Pose, laser_angles: np.ndarray, laser_ranges: np.ndarray
    ) -> dict[str, TargetObservation]:
        """Per target: seen by the camera (inside its field of view, the laser beam toward it
        not cut short), with its bearing; else, when the map has a way to it, "seen" through
        that way: the bearing is the one of the farthest point down the planned route in a
        straight free line (a door, a corridor's corner), so that `seek` leads out of rooms
        and around walls instead of waiting for the target to come into view.  The distance
        is always the straight one, which `near(t, d)` judges."""
        ptz = self.sim.robot.ptz()
        observations = {}
        for name, (x, y) in self._targets.items():
            dx, dy = x - pose.x, y - pose.y
            distance = math.hypot(dx, dy)
            bearing = wrap_angle(math.atan2(dy, dx) - pose.yaw)
            in_view = abs(bearing - ptz.pan) <= ptz.hfov / 2
            if in_view:
                beam = int(np.argmin(np.abs(laser_angles - bearing)))
                in_view = laser_ranges[beam] >= distance - VISIBILITY_MARGIN
            if not in_view:
                waypoint = self._routes[name].waypoint((pose.x, pose.y), ROUTE_LOOKAHEAD)
                if waypoint is not None:
                    in_view = True
                    bearing = wrap_angle(
                        math.atan2(waypoint[1] - pose.y, waypoint[0] - pose.x) - pose.yaw
                    )
            observations[name] = TargetObservation(in_view, distance, bearing)
        return observations

    def _way_to(self, pose: Pose, goal: tuple[float, float]) -> tuple[float, float] | None:
        """The runtime's navigator: a point on the map's way to a remembered position (a
        requester out of sight), planned once per goal cell."""
        cell = self._grid.cell(goal)
        field = self._people_routes.get(cell)
        if field is None:
            if len(self._people_routes) > 16:
                self._people_routes.clear()
            field = self._people_routes[cell] = RouteField(self._grid, goal)
        return field.waypoint((pose.x, pose.y), ROUTE_LOOKAHEAD)

    def _snapshot(self) -> SensorSnapshot:
        robot = self.sim.robot
        laser = robot.laser()
        sonar = robot.sonar()
        assert laser is not None and sonar is not None  # sampled at time 0
        gripper = robot.gripper()
        pose = self._pose()
        return SensorSnapshot(
            laser_ranges=laser.ranges,
            laser_angles=laser.angles,
            sonar_ranges=sonar.rear,
            sonar_angles=sonar.rear_angles,
            holding=gripper.holding,
            object_in_reach=gripper.in_reach,
            pose=pose,
            targets=self._targets_seen(pose, laser.angles, laser.ranges),
        )

    def _postures(self, now: float) -> list[PostureEvent]:
        frame = self.sim.robot.camera()
        if self.recognizer is None or frame is None or frame.stamp == self._last_frame_stamp:
            return []
        if frame.height <= 0.0:  # the camera is not above the floor: nothing can be ranged
            self._last_frame_stamp = frame.stamp
            return []
        self._last_frame_stamp = frame.stamp
        self.recognizer.camera = ground_camera(frame)
        detections = self.recognizer.process(frame.rgb)
        events = []
        laser = self.sim.robot.laser()
        log = FrameLog(frame.stamp)
        height, width = frame.rgb.shape[:2]
        for detection in detections:
            whole = _whole_figure(detection.box, width, height)
            log.detections.append(
                {
                    "user": detection.user,
                    "posture": detection.posture,
                    "score": round(float(detection.score), 4),
                    "bearing": None
                    if detection.bearing is None
                    else round(detection.bearing + frame.pan, 4),
                    "distance": None
                    if detection.distance is None
                    else round(detection.distance, 3),
                    "track": detection.track_id,
                    **({} if whole else {"partial": True}),
                }
            )
            if detection.bearing is None:
                continue
            bearing = detection.bearing + frame.pan
            distance = detection.distance
            if distance is None or not whole:
                distance = person_range(detection.distance, whole, _leg_range(bearing, laser))
                if distance is None:
                    continue
            # A figure cut by the frame's edge only places the person: its posture is not
            # believed (the robot closing in on someone to hand them something).
            events.append(
                PostureEvent(
                    user=detection.user,
                    posture=detection.posture if whole else None,
                    time=now,
                    bearing=bearing,
                    distance=distance,
                )
            )
        self.frames.append(log)
        for observer in self.observers:
            observer.frame(self, frame, detections)
        self._pace_camera(frame.stamp, bool(detections))
        self._people = [
            (d.user, d.posture) for d in detections if _whole_figure(d.box, width, height)
        ]
        return events

    def _pace_camera(self, stamp: float, someone: bool) -> None:
        """Full frame rate while the detector finds anyone, a lower one once it has found
        nobody for a while; the first detection brings the full rate back."""
        if someone:
            self._last_seen_anyone = stamp
        wanted = (
            CAMERA_HZ
            if someone or stamp - self._last_seen_anyone < IDLE_AFTER
            else (IDLE_CAMERA_HZ)
        )
        if wanted != self._camera_hz:
            self._camera_hz = wanted
            self.sim.robot.set_camera_rate(wanted)

    # ------------------------------------------------------------------ acting

    def tick(self) -> None:
        self.sim.advance(1.0 / CONTROL_HZ)
        now = self.sim.time
        command = self.runtime.tick(now, self._snapshot(), self._postures(now))
        robot = self.sim.robot
        self._point_camera()
        robot.set_velocity(command.forward, command.turn)
        if command.gripper is GripperCommand.CLOSE:
            robot.pick_up()
        elif command.gripper is GripperCommand.OPEN:
            robot.drop()
        for observer in self.observers:
            observer.tick(self)

    def _point_camera(self) -> None:
        """Keep the person the runtime attends to in the frame: the PTZ head pans to their
        last bearing (robot frame) while the robot turns with its task, and back ahead
        when nobody is attended.  Only the runtime's own belief is used."""
        bearing = self.runtime.view().attended_bearing
        pan = 0.0 if bearing is None else max(-MAX_PAN, min(MAX_PAN, bearing))
        if abs(pan - self._pan) > 0.02:
            self._pan = pan
            self.sim.robot.point_camera(pan, math.radians(self.camera_setup.tilt_deg))

    def status(self) -> LoopStatus:
        view = self.runtime.view()
        # The step being executed, as "2 visit(target3)" (top-level steps numbered from 1).
        step = None if view.step is None else f"{view.step.path[0] + 1} {view.step.label}"
        return LoopStatus(
            time=self.sim.time,
            current=view.task,
            step=step,
            queue=view.queue,
            people=list(self._people),
        )

    def finished(self) -> bool:
        """Every cue has played and the robot is back to its idle task with nothing queued."""
        return self.sim.scenario_finished and self.runtime.view().idle

    def run(
        self,
        until: float,
        on_tick: Callable[[ClosedLoop], None] | None = None,
        *,
        to_the_end: bool = False,
    ) -> None:
        """Run until sim time `until`, or until the scenario is over and the robot idle
        (`to_the_end`: until `until` all the same, as a soak of so many hours does)."""
        while self.sim.time < until and (to_the_end or not self.finished()):
            self.tick()
            if on_tick is not None:
                on_tick(self)

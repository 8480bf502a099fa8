"""Table II in the simulator: filming the users of a program and measuring the detector.

Section VI.A of the paper: after training, each of five users showed each posture "for about
30 seconds, while they moved through the camera's field of view"; measurement started 10
frames after each change of posture and lasted 200 frames. Here a stationary robot (or, with
`moving`, one that drives slowly back and forth) films the users of a program one at a time in
a world of that program, the unknown people of the world passing behind them now and then:

* standing, the user walks 1-2 m legs between random spots in view and now and then stops
  to face the robot;
* kneeling and arms up, the user takes the posture at a new random spot every 1-2 s (as in
  training, but at other spots and headings, in a room the models were not trained in);
* the unknown people cross the view farther away, stopping once to face the robot.

Every camera frame (10 Hz) is labelled from the simulator's ground truth at the moment of
exposure: each person in view with their image box, posture and distance, and whether they
are a user. A user counts only while the whole figure is inside the image (a figure cut by
the image border is not a posture to recognise; those frames are counted apart); an unknown
person counts whenever any part of them is in view. `bnet.perception.evaluate` then measures
the frames with the paper's protocol. Distance estimates of correctly recognised users are
compared with the true floor distance and with the laser's range at the detection's bearing
(Table I's ground truth).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bnet.compiler import ir
from bnet.errors import BnetError
from bnet.mapping import world_spec
from bnet.models import CameraSetup
from bnet.perception.detector import Detection
from bnet.perception.evaluation import Evaluation, LabelledFrame, TruthPerson, evaluate, match
from bnet.perception.geometry import GroundCamera
from bnet.perception.model import PostureModel
from bnet.perception.recognizer import PostureRecognizer
from bnet.robots import scenario as sim_scenario
from bnet.robots import specs
from bnet.robots.people import Posture
from bnet.robots.readings import CameraFrame, LaserScan
from bnet.robots.simulation import Simulation

FPS = 10.0
# The camera's pan/tilt centre and the laser's scan origin both sit 0.13 m ahead of the axle
# (robots/assets/pioneer3dx.urdf: laser_mount 0.10 m + camera_frame / laser_frame 0.03 m).
SENSOR_AHEAD_OF_AXLE = 0.13
# Where users are filmed: floor distance from the camera and a margin to the image's sides.
NEAR, FAR = 3.8, 5.8
FACING_SPREAD = 0.25  # rad either way from facing the camera, as the training moves turn
SIDE_MARGIN = 0.45  # m: half the width of a figure with raised arms, plus room to spare
# The unknown people cross the view on a line this far from the camera, behind the users.
PASSER_RANGE = 6.8
PASSER_HALF_WIDTH = 3.8  # m either side of the camera axis: they enter and leave out of view
SETTLE_SECONDS = 1.0  # the PTZ head tilts before the first user enters
GAP_SECONDS = 4.0  # between one user leaving and the next entering
# With `moving`: the robot backs away and returns at this speed, turning gently.
DRIVE_SPEED = 0.15  # m/s
DRIVE_HALF_PERIOD = 5.0  # s of backing, then as long forward: 0.75 m each way
TURN_RATE = 0.04  # rad/s at most, over a 14 s period: about 5 deg either way
TURN_PERIOD = 14.0

# The targets of the issue (per cell of Table II, and over all frames).
TARGETS = {
    "cell_percent_stationary": 97.0,
    "cell_percent_moving": 93.0,
    "false_recognition_percent": 1.0,
    "distance_error_percent": 5.0,
}


@dataclass(frozen=True)
class Plan:
    """What to film.

    Attributes:
        users: the users, in the order they are filmed.
        postures: the postures each shows, in order (standing is walked, others posed).
        seconds: sim time per posture.
        moving: the robot drives slowly back and forth while people pose.
        seed: fixes the spots, headings, timings and every noise source.
        settle_frames, measure_frames: the paper's protocol (10 and 200).
    """

    users: tuple[str, ...]
    postures: tuple[str, ...]
    seconds: float = 30.0
    moving: bool = False
    seed: int = 0
    settle_frames: int = 10
    measure_frames: int = 200


@dataclass
class DistanceStats:
    """Errors of the distance estimates of correctly recognised users, over all such frames.

    Attributes:
        truth: |d - d_true| / d_true, d_true the floor distance from the camera to the
            person's centre.
        laser: |d - r| / r, r the nearest laser return within the person's width at the
            detection's bearing (frames where the laser saw something there).
        truth_m, laser_m: the signed errors d - d_true and d - r in metres.
    """

    truth: list[float] = field(default_factory=list)
    laser: list[float] = field(default_factory=list)
    truth_m: list[float] = field(default_factory=list)
    laser_m: list[float] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        def mean(values: list[float]) -> float | None:
            return float(np.mean(values)) if values else None

        def mean_abs(values: list[float]) -> float | None:
            return float(np.mean(np.abs(values))) if values else None

        return {
            "vs_truth_relative": mean(self.truth),
            "vs_truth_m": mean_abs(self.truth_m),
            "vs_truth_bias_m": mean(self.truth_m),
            "vs_truth_frames": len(self.truth),
            "vs_laser_relative": mean(self.laser),
            "vs_laser_m": mean_abs(self.laser_m),
            "vs_laser_bias_m": mean(self.laser_m),
            "vs_laser_frames": len(self.laser),
        }


@dataclass
class Footage:
    """Bookkeeping of the filmed stream besides what `evaluate` measures."""

    frames: int = 0
    users_cut_by_border: int = 0  # user-frames left out: the figure touched the image border
    frames_with_two_users: int = 0
    # Detections matched to nobody in frames where no user was left out for touching the
    # border (there, the detector finding the cut figure is no false alarm).
    unmatched_without_cut: int = 0
    log: list[dict[str, Any]] = field(default_factory=list)


FACING_LIMIT_DEG = 30.0


def by_view(log: Sequence[dict[str, Any]]) -> dict[str, dict[str, dict[str, Any]]]:
    """A diagnostic beside Table II, over every frame a user is in view (not only the
    measured windows): per user and posture, the frames and % correct when the person faces
    the camera (within FACING_LIMIT_DEG) and when turned further away (walking across)."""
    counts: dict[tuple[str, str, str], list[int]] = {}
    for entry in log:
        for p in entry["people"]:
            if p["user"] is None:
                continue
            view = "facing" if p["facing_away_deg"] <= FACING_LIMIT_DEG else "turned"
            cell = counts.setdefault((p["user"], p["posture"], view), [0, 0])
            cell[0] += 1
            cell[1] += p["seen"] == f"{p['user']}/{p['posture']}"
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for (user, posture, view), (n, ok) in sorted(counts.items()):
        out.setdefault(user, {}).setdefault(posture, {})[view] = {
            "frames": n, "percent": 100.0 * ok / n,
        }
    return out


@dataclass
class Result:
    plan: Plan
    evaluation: Evaluation
    distances: DistanceStats
    footage: Footage
    world: str
    group: GroupScene | None = None

    def targets(self) -> dict[str, dict[str, Any]]:
        """Each target of the issue with the measured value and whether it is met."""
        ev = self.evaluation
        cell_target = TARGETS["cell_percent_moving" if self.plan.moving else
                              "cell_percent_stationary"]  # fmt: skip
        cells = [ev.percent(u, p) for u in ev.users for p in ev.postures]
        worst = min((c for c in cells if c is not None), default=None)
        fr = ev.false_recognition_rate
        de = self.distances.summary()["vs_laser_relative"]
        out = {
            "every_cell_percent_at_least": {"target": cell_target, "measured": worst},
            "false_recognition_percent_below": {
                "target": TARGETS["false_recognition_percent"],
                "measured": None if fr is None else 100.0 * fr,
            },
            "distance_error_vs_laser_percent_below": {
                "target": TARGETS["distance_error_percent"],
                "measured": None if de is None else 100.0 * de,
            },
        }
        for name, item in out.items():
            measured = item["measured"]
            if measured is None:
                item["met"] = False
            elif name.startswith("every_cell"):
                item["met"] = measured >= item["target"]
            else:
                item["met"] = measured < item["target"]
        return out

    def to_dict(self) -> dict[str, Any]:
        ev = self.evaluation
        table = {
            u: {p: ev.percent(u, p) for p in ev.postures} for u in ev.users
        }
        return {
            "plan": dataclasses.asdict(self.plan),
            "world": self.world,
            "table_ii_percent": table,
            "evaluation": ev.to_dict(),
            "distance": self.distances.summary(),
            "frames": self.footage.frames,
            "user_frames_cut_by_border": self.footage.users_cut_by_border,
            "frames_with_two_users": self.footage.frames_with_two_users,
            "unmatched_detections_without_cut_users": self.footage.unmatched_without_cut,
            "targets": self.targets(),
            "all_frames_by_view": by_view(self.footage.log),
            "fig6": None if self.group is None else self.group.to_dict(),
        }


# ---------------------------------------------------------------------------- the script


def choose_world(program: ir.Program, users: Sequence[str], name: str | None) -> ir.World:
    """The named world, or the first that places every filmed user."""
    worlds = {world.name: world for world in program.worlds}
    if name is not None:
        if name not in worlds:
            raise BnetError(
                f"the program has no world '{name}'",
                hint=f"its worlds are: {', '.join(worlds) or 'none'}",
            )
        chosen = worlds[name]
    else:
        chosen = next(
            (w for w in program.worlds if set(users) <= {p.name for p in w.people}), None
        )
        if chosen is None:
            raise BnetError(
                "no world of the program places every user to be filmed: "
                + ", ".join(users),
                hint="add a world with a `person` for each user (see tasks/posture_eval.bnet)",
            )
    missing = sorted(set(users) - {p.name for p in chosen.people})
    if missing:
        raise BnetError(
            f"world '{chosen.name}' does not place user(s) {', '.join(missing)}",
            hint="add a `person` for each user to the world",
        )
    return chosen


def check_world(world: ir.World) -> None:
    """A world to film in needs someone for the detector to ignore (Fig. 6)."""
    if all(person.user is not None for person in world.people):
        raise BnetError(
            f"world '{world.name}' has no unknown person to ignore",
            hint="add a `person` with its own clothing that is not a user (Fig. 6)",
        )


@dataclass(frozen=True)
class _Stage:
    """Floor coordinates in front of the robot's start: the camera point and its heading."""

    x: float
    y: float
    yaw: float
    half_fov: float
    bounds: tuple[float, float, float, float]

    def point(self, distance: float, bearing: float) -> tuple[float, float]:
        a = self.yaw + bearing
        return (self.x + distance * math.cos(a), self.y + distance * math.sin(a))

    def spot(self, rng: np.random.Generator) -> tuple[float, float]:
        """A random floor point NEAR-FAR m ahead where a whole figure fits the image."""
        distance = rng.uniform(NEAR, FAR)
        limit = self.half_fov - math.atan2(SIDE_MARGIN, distance)
        return self.point(distance, rng.uniform(-limit, limit))

    def facing(self, where: tuple[float, float], rng: np.random.Generator) -> float:
        """A heading toward the robot, give or take 15 degrees (as in training)."""
        toward = math.atan2(self.y - where[1], self.x - where[0])
        return toward + rng.uniform(-FACING_SPREAD, FACING_SPREAD)

    def check(self, points: Sequence[tuple[float, float]], world: str) -> None:
        xmin, ymin, xmax, ymax = self.bounds
        outside = [p for p in points if not (xmin < p[0] < xmax and ymin < p[1] < ymax)]
        if outside:
            x, y = outside[0]
            raise BnetError(
                f"world '{world}' is too small to film in: the evaluation needs floor "
                f"{NEAR}-{PASSER_RANGE} m ahead of the robot and {PASSER_HALF_WIDTH} m to its "
                f"sides, but ({x:.1f} m, {y:.1f} m) lies outside its bounds",
                hint="give the robot open floor ahead of it, as in tasks/posture_eval.bnet",
            )


def _stage(world: specs.WorldSpec, camera: CameraSetup) -> _Stage:
    start = world.robot_start
    return _Stage(
        x=start.x + SENSOR_AHEAD_OF_AXLE * math.cos(start.yaw),
        y=start.y + SENSOR_AHEAD_OF_AXLE * math.sin(start.yaw),
        yaw=start.yaw,
        half_fov=math.radians(camera.hfov_deg) / 2,
        bounds=world.bounds,
    )


def _posture(name: str) -> Posture:
    known = {p.value: p for p in Posture}
    if name not in known:
        raise BnetError(
            f"the simulator cannot show posture '{name}'; it shows {', '.join(known)}"
        )
    return known[name]


def _standing_block(stage: _Stage, rng: np.random.Generator, seconds: float
                    ) -> tuple[list[sim_scenario.Action], float]:
    """Walk 1-2 m legs between spots in view, now and then stopping to face the robot."""
    actions: list[sim_scenario.Action] = []
    here = stage.spot(rng)
    actions.append(sim_scenario.Appear(position=here, yaw=stage.facing(here, rng)))
    actions.append(sim_scenario.Stand())
    planned = 0.0
    while planned < seconds:
        for _ in range(20):  # a next spot 1-2 m away
            there = stage.spot(rng)
            if 1.0 <= math.dist(here, there) <= 2.0:
                break
        # Walking at 1 m/s, with up to half a second of turning.
        actions.append(sim_scenario.WalkTo(points=(there,)))
        planned += math.dist(here, there) + 0.5
        here = there
        if rng.random() < 0.4:
            pause = float(rng.uniform(1.0, 2.0))
            actions += [sim_scenario.FaceRobot(), sim_scenario.Wait(pause)]
            planned += pause + 0.5
    return actions, planned


def _posed_block(stage: _Stage, rng: np.random.Generator, posture: Posture, seconds: float
                 ) -> tuple[list[sim_scenario.Action], float]:
    """Take the posture at a new spot every 1-2 s. The person never stands in between: the
    scenario plays the end of one hold and the next Appear and hold in one update."""
    actions: list[sim_scenario.Action] = []
    planned = 0.0
    while planned < seconds:
        where = stage.spot(rng)
        hold = float(rng.uniform(1.0, 2.0))
        actions.append(sim_scenario.Appear(position=where, yaw=stage.facing(where, rng)))
        actions.append(sim_scenario.ShowPosture(posture, hold))
        planned += hold
    return actions, planned


def _offstage(person: specs.PersonSpec) -> tuple[sim_scenario.Action, ...]:
    """Out of view at once: back to the waiting place, and gone."""
    return (
        sim_scenario.Appear(position=person.start, yaw=person.yaw),
        sim_scenario.Leave(exit=person.start),
    )


def script(world: specs.WorldSpec, plan: Plan, camera: CameraSetup
           ) -> tuple[sim_scenario.Scenario, float]:
    """The scenario that films `plan` in `world`, and the sim time it takes."""
    rng = np.random.default_rng(plan.seed)
    stage = _stage(world, camera)
    stage.check(
        [stage.point(PASSER_RANGE, math.atan2(side, PASSER_RANGE))
         for side in (-PASSER_HALF_WIDTH, PASSER_HALF_WIDTH)]
        + [stage.point(FAR, b) for b in (-stage.half_fov, stage.half_fov)],
        world.name,
    )
    people = {person.name: person for person in world.people}
    unknown = [person for person in world.people if not person.known]
    cues: list[sim_scenario.Cue] = []
    start = SETTLE_SECONDS
    passes = 0
    for user in plan.users:
        actions: list[sim_scenario.Action] = []
        planned = 0.0
        for name in plan.postures:
            posture = _posture(name)
            if posture is Posture.STANDING:
                block, seconds = _standing_block(stage, rng, plan.seconds)
            else:
                block, seconds = _posed_block(stage, rng, posture, plan.seconds)
            actions += block
            planned += seconds
        actions += _offstage(people[user])
        cues.append(sim_scenario.Cue(user, sim_scenario.At(start), tuple(actions)))
        # The unknown people cross once each per user's turn, at random moments.
        for person in unknown:
            when = start + float(rng.uniform(0.0, max(planned - 8.0, 0.0)))
            cues.append(sim_scenario.Cue(person.name, sim_scenario.At(when),
                                         _crossing(stage, rng, passes)))
            passes += 1
        start += planned + GAP_SECONDS
    return sim_scenario.Scenario(cues=tuple(cues), name="eval-perception"), start


def _crossing(stage: _Stage, rng: np.random.Generator, index: int
              ) -> tuple[sim_scenario.Action, ...]:
    """Across the view behind the users, stopping once to face the robot."""
    side = PASSER_HALF_WIDTH if index % 2 else -PASSER_HALF_WIDTH
    distance = PASSER_RANGE + float(rng.uniform(-0.3, 0.3))

    def at(lateral: float) -> tuple[float, float]:
        return stage.point(math.hypot(distance, lateral), math.atan2(lateral, distance))

    middle = at(float(rng.uniform(-1.0, 1.0)))
    return (
        sim_scenario.Appear(position=at(side)),
        sim_scenario.WalkTo(points=(middle,)),
        sim_scenario.FaceRobot(),
        sim_scenario.Wait(float(rng.uniform(1.0, 3.0))),
        sim_scenario.WalkTo(points=(at(-side),)),
        sim_scenario.Leave(exit=at(-side)),
    )


# ---------------------------------------------------------------------------- the footage


def ground_camera(frame: CameraFrame) -> GroundCamera:
    """The floor geometry of a frame (the simulator's tilt is positive up, the model's down)."""
    intrinsics = frame.intrinsics
    return GroundCamera(
        width=intrinsics.width,
        height_px=intrinsics.height,
        focal=intrinsics.fx,
        height=frame.height,
        tilt=-frame.tilt,
        cx=intrinsics.cx,
        cy=intrinsics.cy,
    )


def laser_range(scan: LaserScan, bearing: float, distance: float) -> float | None:
    """The nearest laser return within a person's half-width (0.25 m) of `bearing` (robot
    frame, rad) at about `distance`; None when every beam there ran out of range."""
    spread = math.atan2(0.25, max(distance, 0.5))
    near = np.abs(scan.angles - bearing) <= spread
    if not near.any():
        near = np.abs(scan.angles - bearing) == np.min(np.abs(scan.angles - bearing))
    ranges = scan.ranges[near]
    ranges = ranges[ranges < scan.max_range - 1e-6]
    return float(ranges.min()) if ranges.size else None


def _camera_xy(sim: Simulation) -> tuple[float, float, float]:
    """The floor point below the camera (and the laser's origin: both sit 0.13 m ahead of
    the axle), and the camera's true pitch (rad, up positive: the PTZ tilt plus the body's
    own pitch, which the frame's `tilt` leaves out). `GroundTruth` has no public camera
    pose, and its `robot_pose` is the base's centre of mass, about 2 cm behind the axle, so
    this asks the simulation directly."""
    eye, forward, _ = sim._camera_pose()
    return float(eye[0]), float(eye[1]), math.asin(max(-1.0, min(1.0, float(forward[2]))))


def _drive(sim: Simulation) -> None:
    """With `moving`: back away for DRIVE_HALF_PERIOD, return as long, turning gently."""
    t = sim.time
    backing = (t // DRIVE_HALF_PERIOD) % 2 == 0
    turn = TURN_RATE * math.sin(2 * math.pi * t / TURN_PERIOD)
    sim.robot.set_velocity(-DRIVE_SPEED if backing else DRIVE_SPEED, turn)


@dataclass
class _Context:
    """What the recognizer wrapper needs to know about the frame `evaluate` is handing it."""

    frame: CameraFrame | None = None
    scan: LaserScan | None = None
    people: tuple[TruthPerson, ...] = ()
    # Per person in view: how far (deg) they face away from the camera, and what they do.
    facing: dict[str, float] = field(default_factory=dict)
    activity: dict[str, str] = field(default_factory=dict)
    cut: list[str] = field(default_factory=list)  # users left out: cut by the image border
    robot: list[float] = field(default_factory=list)  # true x, y, yaw
    pitch: float = 0.0  # the camera's true pitch, deg up


def _frames(sim: Simulation, plan: Plan, until: float, context: _Context, footage: Footage,
            progress: Callable[[float], None] | None) -> Iterator[LabelledFrame]:
    truth = sim.truth
    width, height = sim.config.camera_width, sim.config.camera_height
    last = None
    while sim.time < until:
        if plan.moving:
            _drive(sim)
        sim.advance(1.0 / FPS)
        frame = sim.robot.camera()
        if frame is None or frame.stamp == last:
            continue
        last = frame.stamp
        cam_x, cam_y, pitch = _camera_xy(sim)
        pose = truth.robot_pose()
        context.robot = [round(pose.x, 3), round(pose.y, 3), round(pose.yaw, 4)]
        context.pitch = round(math.degrees(pitch), 3)
        people = []
        users = 0
        context.facing, context.activity, context.cut = {}, {}, []
        for person in truth.people():
            if not person.present:
                continue
            box = truth.image_box(person.name)
            if box is None:
                continue
            if person.known:
                x0, y0, x1, y1 = box
                if x0 <= 0 or y0 <= 0 or x1 >= width or y1 >= height:
                    footage.users_cut_by_border += 1
                    context.cut.append(person.name)
                    continue
                users += 1
            toward = math.atan2(cam_y - person.y, cam_x - person.x)
            away = (person.yaw - toward + math.pi) % (2 * math.pi) - math.pi
            context.facing[person.name] = math.degrees(abs(away))
            context.activity[person.name] = person.activity
            people.append(
                TruthPerson(
                    person=person.name,
                    user=person.name if person.known else None,
                    posture=person.posture.value,
                    box=box,
                    distance=math.hypot(person.x - cam_x, person.y - cam_y),
                )
            )
        footage.frames += 1
        footage.frames_with_two_users += users > 1
        context.frame, context.scan, context.people = frame, sim.robot.laser(), tuple(people)
        if progress is not None:
            progress(min(1.0, sim.time / until))
        yield LabelledFrame(frame.rgb, context.people)


def _recognize(recognizer: PostureRecognizer, context: _Context, distances: DistanceStats,
               footage: Footage) -> Callable[[np.ndarray], list[Detection]]:
    def recognize(rgb: np.ndarray) -> list[Detection]:
        frame = context.frame
        assert frame is not None and frame.rgb is rgb
        recognizer.camera = ground_camera(frame)
        found = recognizer.process(rgb)
        people = context.people
        pairs = match(found, people)
        record: list[dict[str, Any]] = []
        for pi, p in enumerate(people):
            d = found[pairs[pi]] if pi in pairs else None
            record.append({
                "person": p.person, "user": p.user, "posture": p.posture, "box": list(p.box),
                "distance": round(p.distance or 0.0, 3),
                "facing_away_deg": round(context.facing.get(p.person, 0.0), 1),
                "activity": context.activity.get(p.person, ""),
                "score": None if d is None else round(float(d.score), 3),
                "estimate": None if d is None or d.distance is None else round(d.distance, 3),
                "seen_box": None if d is None else list(d.box),
                "feet_row": None if d is None else round(float(d.feet_row), 1),
                "seen": None if d is None else f"{d.user}/{d.posture}",
            })
            ok = d is not None and p.user is not None and (d.user, d.posture) == (p.user,
                                                                                  p.posture)
            if not ok or d.distance is None or not p.distance:
                continue
            distances.truth.append(abs(d.distance - p.distance) / p.distance)
            distances.truth_m.append(d.distance - p.distance)
            if context.scan is not None and d.bearing is not None:
                r = laser_range(context.scan, d.bearing + frame.pan, d.distance)
                if r is not None:
                    distances.laser.append(abs(d.distance - r) / r)
                    distances.laser_m.append(d.distance - r)
        unmatched = [
            f"{d.user}/{d.posture}" for i, d in enumerate(found) if i not in pairs.values()
        ]
        if not context.cut:
            footage.unmatched_without_cut += len(unmatched)
        footage.log.append({"t": round(frame.stamp, 3), "people": record, "unmatched": unmatched,
                            "cut_by_border": context.cut, "robot": context.robot,
                            "camera_pitch_deg": context.pitch, "camera_tilt_deg":
                            round(math.degrees(frame.tilt), 3)})
        return found

    return recognize


def film_and_measure(
    program: ir.Program,
    world: ir.World,
    models: Sequence[PostureModel],
    plan: Plan,
    *,
    camera: CameraSetup,
    progress: Callable[[float], None] | None = None,
) -> Result:
    """Film `plan` in `world` and measure the detector compiled from `models` on it."""
    check_world(world)
    spec = world_spec(world)
    modelled = {(m.user, m.posture) for m in models}
    missing = [f"{u}/{p}" for u in plan.users for p in plan.postures if (u, p) not in modelled]
    if missing:
        raise BnetError(f"no posture model for {', '.join(missing)}")
    # Everyone waits out of view until the script calls them in.
    spec = dataclasses.replace(
        spec, people=tuple(dataclasses.replace(p, present=False) for p in spec.people)
    )
    scenario, until = script(spec, plan, camera)
    config = specs.RobotConfig(
        camera_width=camera.width,
        camera_height=camera.height,
        camera_hfov_deg=camera.hfov_deg,
        camera_hz=FPS,
        # The label of a frame is the ground truth at its exposure, read right after it.
        camera_latency=0.0,
    )
    recognizer = PostureRecognizer.from_models(list(models))
    context = _Context()
    distances = DistanceStats()
    footage = Footage()
    with Simulation(spec, config, scenario=scenario, seed=plan.seed) as sim:
        sim.robot.point_camera(0.0, math.radians(camera.tilt_deg))
        stream = _frames(sim, plan, until, context, footage, progress)
        evaluation = evaluate(
            stream,
            _recognize(recognizer, context, distances, footage),
            settle_frames=plan.settle_frames,
            measure_frames=plan.measure_frames,
        )
    group = group_scene(spec, plan, models, camera=camera)
    return Result(plan, evaluation, distances, footage, world.name, group)


# ---------------------------------------------------------------------------- Fig. 6

GROUP_SECONDS = 3.0
GROUP_SETTLE_FRAMES = 5
# (distance from the camera m, bearing deg) of up to three users, then two unknown people
# standing behind them in the gaps.
GROUP_USER_SPOTS = ((4.6, 0.0), (5.0, 13.0), (4.3, -13.0))
GROUP_UNKNOWN_SPOTS = ((6.4, 6.5), (6.4, -6.5))


@dataclass
class GroupScene:
    """Fig. 6: up to three users, each in a posture, and the unknown people, all at once.

    Attributes:
        evaluation: the scene measured from GROUP_SETTLE_FRAMES frames on.
        shown: {user: posture} as staged.
        image: the last frame, annotated, (2H, 2W, 3) uint8 BGR for PNG writing.
    """

    evaluation: Evaluation
    shown: dict[str, str]
    image: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        ev = self.evaluation
        fr = ev.false_recognition_rate
        return {
            "shown": self.shown,
            "users_percent": {u: ev.percent(u, p) for u, p in self.shown.items()},
            "unknown_frames": ev.unknown_frames,
            "unknown_false_percent": None if fr is None else 100.0 * fr,
            "frames": ev.frames,
        }


def group_scene(spec: specs.WorldSpec, plan: Plan, models: Sequence[PostureModel], *,
                camera: CameraSetup) -> GroupScene:
    """Stage Fig. 6 in `spec` (everyone starting out of view) and measure it."""
    stage = _stage(spec, camera)
    users = plan.users[: len(GROUP_USER_SPOTS)]
    shown = {u: plan.postures[(i + 1) % len(plan.postures)] for i, u in enumerate(users)}
    unknown = [p.name for p in spec.people if not p.known][: len(GROUP_UNKNOWN_SPOTS)]
    hold = sim_scenario.Wait(GROUP_SECONDS + 10.0)
    cues = []
    for (distance, bearing), user in zip(GROUP_USER_SPOTS, users, strict=False):
        where = stage.point(distance, math.radians(bearing))
        toward = math.atan2(stage.y - where[1], stage.x - where[0])
        posture = _posture(shown[user])
        pose = (sim_scenario.Stand() if posture is Posture.STANDING
                else sim_scenario.ShowPosture(posture, GROUP_SECONDS + 10.0))  # fmt: skip
        cues.append(sim_scenario.Cue(user, sim_scenario.At(SETTLE_SECONDS), (
            sim_scenario.Appear(position=where, yaw=toward), pose, hold)))
    for (distance, bearing), name in zip(GROUP_UNKNOWN_SPOTS, unknown, strict=False):
        where = stage.point(distance, math.radians(bearing))
        toward = math.atan2(stage.y - where[1], stage.x - where[0])
        cues.append(sim_scenario.Cue(name, sim_scenario.At(SETTLE_SECONDS), (
            sim_scenario.Appear(position=where, yaw=toward), hold)))
    config = specs.RobotConfig(camera_width=camera.width, camera_height=camera.height,
                               camera_hfov_deg=camera.hfov_deg, camera_hz=FPS,
                               camera_latency=0.0)  # fmt: skip
    recognizer = PostureRecognizer.from_models(list(models))
    context = _Context()
    footage = Footage()
    still = dataclasses.replace(plan, moving=False)
    scenario = sim_scenario.Scenario(cues=tuple(cues), name="fig6")
    with Simulation(spec, config, scenario=scenario, seed=plan.seed) as sim:
        sim.robot.point_camera(0.0, math.radians(camera.tilt_deg))
        sim.advance(SETTLE_SECONDS)
        stream = _frames(sim, still, SETTLE_SECONDS + GROUP_SECONDS, context, footage, None)
        recognize = _recognize(recognizer, context, DistanceStats(), footage)
        evaluation = evaluate(stream, recognize, settle_frames=GROUP_SETTLE_FRAMES,
                              measure_frames=10**6)  # fmt: skip
    assert context.frame is not None
    return GroupScene(evaluation, shown, _annotate(context.frame.rgb, footage.log[-1]))


def _annotate(rgb: np.ndarray, entry: dict[str, Any]) -> np.ndarray:
    """The frame at twice its size: each person's true box, green when recognised as who
    and what they are, orange for an unknown person correctly ignored, red otherwise."""
    import cv2

    image = cv2.resize(cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2BGR), None,
                       fx=2, fy=2, interpolation=cv2.INTER_NEAREST)  # fmt: skip
    for p in entry["people"]:
        x0, y0, x1, y1 = (2 * v for v in p["box"])
        if p["user"] is None:
            ok = p["seen"] is None
            text = "unknown: ignored" if ok else f"unknown taken for {p['seen']}"
            color = (0, 140, 255) if ok else (0, 0, 255)
        else:
            ok = p["seen"] == f"{p['user']}/{p['posture']}"
            text = f"{p['seen'] or 'not seen'}" + ("" if ok else f" (is {p['posture']})")
            color = (0, 200, 0) if ok else (0, 0, 255)
        cv2.rectangle(image, (x0, y0), (x1 - 1, y1 - 1), color, 2)
        cv2.putText(image, text, (x0, max(12, y0 - 6)), cv2.FONT_HERSHEY_SIMPLEX, 0.4, color, 1,
                    cv2.LINE_AA)  # fmt: skip
    return image


# ---------------------------------------------------------------------------- writing


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f} %"


def markdown(result: Result) -> str:
    """The results as a markdown page: Table II, confusions, rates, distance errors."""
    ev = result.evaluation
    plan = result.plan
    lines = [
        "# Posture recognition in the simulator (Table II)",
        "",
        f"World `{result.world}`, seed {plan.seed}, robot "
        f"{'moving back and forth' if plan.moving else 'stationary'}; each user shows each "
        f"posture for {plan.seconds:g} s; measured from {plan.settle_frames} frames after "
        f"each change of posture for {plan.measure_frames} frames; {result.footage.frames} "
        "frames at 10 frames/s.",
        "",
        "| posture | " + " | ".join(ev.users) + " |",
        "|---|" + "---:|" * len(ev.users),
    ]
    for p in ev.postures:
        cells = []
        for u in ev.users:
            n = ev.measured.get((u, p), 0)
            cells.append(f"{_pct(ev.percent(u, p))} ({ev.correct[(u, p)]}/{n})")
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    lines += ["", f"Overall: {_pct(ev.accuracy)} of measured frames correct.", ""]
    wrong = sorted(
        ((n, t, p) for (t, p), n in ev.confusion.items() if t != p), reverse=True
    )
    lines.append("## Confusions (measured frames)")
    lines.append("")
    if wrong:
        lines += ["| true | recognised as | frames |", "|---|---|---:|"]
        lines += [f"| {t} | {p} | {n} |" for n, t, p in wrong]
    else:
        lines.append("None: every measured frame was recognised correctly.")
    views = by_view(result.footage.log)
    lines += [
        "",
        "## By view (diagnostic, every frame in view)",
        "",
        f"% correct over all frames of each posture, facing the camera (within "
        f"{FACING_LIMIT_DEG:g} deg) or turned further away, e.g. walking across the view; "
        "frames in brackets.",
        "",
        "| user | posture | facing | turned |",
        "|---|---|---:|---:|",
    ]
    for user, postures in views.items():
        for posture, cells in postures.items():
            shown = [
                f"{cells[v]['percent']:.1f} % ({cells[v]['frames']})" if v in cells else "-"
                for v in ("facing", "turned")
            ]
            lines.append(f"| {user} | {posture} | {shown[0]} | {shown[1]} |")
    fr = ev.false_recognition_rate
    dist = result.distances.summary()

    def rel(key: str) -> str:
        v = dist[f"{key}_relative"]
        return "-" if v is None else (
            f"{100 * v:.1f} % of range (mean {dist[key + '_m']:.2f} m, "
            f"bias {dist[key + '_bias_m']:+.2f} m)"
        )

    lines += [
        "",
        "## Rates",
        "",
        f"- unknown people taken for a user: {_pct(None if fr is None else 100 * fr)} of "
        f"{ev.unknown_frames} frames in which one was in view ({ev.unknown_false} frames)",
        f"- detections matched to nobody: {ev.spurious} ({result.footage.unmatched_without_cut} "
        "in frames where no user was left out for touching the border)",
        f"- user frames left out because the figure touched the image border: "
        f"{result.footage.users_cut_by_border}",
        f"- distance error vs the true distance: {rel('vs_truth')}, "
        f"{dist['vs_truth_frames']} frames",
        f"- distance error vs the laser at the detection's bearing: {rel('vs_laser')}, "
        f"{dist['vs_laser_frames']} frames",
        "",
        "## Targets",
        "",
        "| target | wanted | measured | met |",
        "|---|---:|---:|---|",
    ]
    for name, item in result.targets().items():
        wanted = (">= " if name.startswith("every_cell") else "< ") + f"{item['target']:g} %"
        lines.append(
            f"| {name.replace('_', ' ')} | {wanted} | {_pct(item['measured'])} | "
            f"{'yes' if item['met'] else 'no'} |"
        )
    if result.group is not None:
        group = result.group.to_dict()
        lines += ["", "## Fig. 6: users and unknown people at once", "",
                  "| person | shown | recognised correctly |", "|---|---|---:|"]
        for user, posture in group["shown"].items():
            lines.append(f"| {user} | {posture} | {_pct(group['users_percent'][user])} |")
        lines += ["", f"Unknown people taken for a user: {_pct(group['unknown_false_percent'])} "
                  f"of {group['unknown_frames']} frames (`fig6.png`: the last frame)."]
    return "\n".join(lines) + "\n"


def source_version() -> dict[str, Any]:
    """The git commit the evaluated code came from, and whether its tree had local changes
    (None outside a git checkout): the detector, renderer and models change often."""
    import subprocess

    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                                text=True, timeout=10, check=True).stdout.strip()  # fmt: skip
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, capture_output=True, text=True, timeout=10,
                               check=True).stdout  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "local_changes": None}
    # Porcelain lines are two status letters, a space and the path.
    return {"commit": commit, "local_changes": sorted(line[3:] for line in dirty.splitlines()
                                                      if line.strip())}


def write_results(result: Result, folder: Path) -> None:
    """results.json, results.md and frames.jsonl (per frame: truth and what was seen)."""
    document = {**result.to_dict(), "source": source_version()}
    (folder / "results.json").write_text(
        json.dumps(document, indent=2, sort_keys=True) + "\n", encoding="utf-8"
    )
    (folder / "results.md").write_text(markdown(result), encoding="utf-8")
    if result.group is not None:
        import cv2

        cv2.imwrite(str(folder / "fig6.png"), result.group.image)
    with (folder / "frames.jsonl").open("w", encoding="utf-8") as out:
        for entry in result.footage.log:
            out.write(json.dumps(entry, sort_keys=True) + "\n")

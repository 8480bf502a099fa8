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

import dataclasses
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bnet import ir
from bnet.app.evaluation.results import DistanceStats, Footage, GroupScene, Plan, Result
from bnet.app.evaluation.script import (
    SETTLE_SECONDS,
    check_world,
    posture_named,
    script,
    stage_for,
)
from bnet.app.training.models import CameraSetup
from bnet.app.wiring.camera import ground_camera
from bnet.app.wiring.mapping import world_spec
from bnet.common.angles import wrap_angle
from bnet.common.errors import BnetError
from bnet.perception.detector import Detection
from bnet.perception.evaluation import LabelledFrame, TruthPerson, evaluate, match
from bnet.perception.model import PostureModel
from bnet.perception.recognizer import PostureRecognizer
from bnet.robots import scenario as sim_scenario
from bnet.robots import specs
from bnet.robots.people import Posture
from bnet.robots.readings import CameraFrame, LaserScan
from bnet.robots.simulation import Simulation

FPS = 10.0
# With `moving`: the robot backs away and returns at this speed, turning gently.
DRIVE_SPEED = 0.15  # m/s
DRIVE_HALF_PERIOD = 5.0  # s of backing, then as long forward: 0.75 m each way
TURN_RATE = 0.04  # rad/s at most, over a 14 s period: about 5 deg either way
TURN_PERIOD = 14.0

# ---------------------------------------------------------------------------- the footage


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
    own pitch, which the frame's `tilt` leaves out), from the simulation's true camera pose:
    `GroundTruth.robot_pose` is the base's centre of mass, about 2 cm behind the axle."""
    eye, forward, _ = sim.camera_pose()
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


def _frames(
    sim: Simulation,
    plan: Plan,
    until: float,
    context: _Context,
    footage: Footage,
    progress: Callable[[float], None] | None,
) -> Iterator[LabelledFrame]:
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
            away = wrap_angle(person.yaw - toward)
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


def _recognize(
    recognizer: PostureRecognizer, context: _Context, distances: DistanceStats, footage: Footage
) -> Callable[[np.ndarray], list[Detection]]:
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
            record.append(
                {
                    "person": p.person,
                    "user": p.user,
                    "posture": p.posture,
                    "box": list(p.box),
                    "distance": round(p.distance or 0.0, 3),
                    "facing_away_deg": round(context.facing.get(p.person, 0.0), 1),
                    "activity": context.activity.get(p.person, ""),
                    "score": None if d is None else round(float(d.score), 3),
                    "estimate": None if d is None or d.distance is None else round(d.distance, 3),
                    "seen_box": None if d is None else list(d.box),
                    "feet_row": None if d is None else round(float(d.feet_row), 1),
                    "seen": None if d is None else f"{d.user}/{d.posture}",
                }
            )
            ok = d is not None and p.user is not None and (d.user, d.posture) == (p.user, p.posture)
            if d is None or not ok or d.distance is None or not p.distance:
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
        footage.log.append(
            {
                "t": round(frame.stamp, 3),
                "people": record,
                "unmatched": unmatched,
                "cut_by_border": context.cut,
                "robot": context.robot,
                "camera_pitch_deg": context.pitch,
                "camera_tilt_deg": round(math.degrees(frame.tilt), 3),
            }
        )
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
        renderer=camera.renderer,
    )
    recognizer = PostureRecognizer.from_models(list(models))
    context = _Context()
    distances = DistanceStats()
    footage = Footage()
    with Simulation(spec, config, scenario=scenario, seed=plan.seed, lighting=plan.lighting) as sim:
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


def group_scene(
    spec: specs.WorldSpec, plan: Plan, models: Sequence[PostureModel], *, camera: CameraSetup
) -> GroupScene:
    """Stage Fig. 6 in `spec` (everyone starting out of view) and measure it."""
    stage = stage_for(spec, camera)
    users = plan.users[: len(GROUP_USER_SPOTS)]
    shown = {u: plan.postures[(i + 1) % len(plan.postures)] for i, u in enumerate(users)}
    unknown = [p.name for p in spec.people if not p.known][: len(GROUP_UNKNOWN_SPOTS)]
    hold = sim_scenario.Wait(GROUP_SECONDS + 10.0)
    cues = []
    for (distance, bearing), user in zip(GROUP_USER_SPOTS, users, strict=False):
        where = stage.point(distance, math.radians(bearing))
        toward = math.atan2(stage.y - where[1], stage.x - where[0])
        posture = posture_named(shown[user])
        pose = (sim_scenario.Stand() if posture is Posture.STANDING
                else sim_scenario.ShowPosture(posture, GROUP_SECONDS + 10.0))  # fmt: skip
        cues.append(
            sim_scenario.Cue(
                user,
                sim_scenario.At(SETTLE_SECONDS),
                (sim_scenario.Appear(position=where, yaw=toward), pose, hold),
            )
        )
    for (distance, bearing), name in zip(GROUP_UNKNOWN_SPOTS, unknown, strict=False):
        where = stage.point(distance, math.radians(bearing))
        toward = math.atan2(stage.y - where[1], stage.x - where[0])
        cues.append(
            sim_scenario.Cue(
                name,
                sim_scenario.At(SETTLE_SECONDS),
                (sim_scenario.Appear(position=where, yaw=toward), hold),
            )
        )
    config = specs.RobotConfig(camera_width=camera.width, camera_height=camera.height,
                               camera_hfov_deg=camera.hfov_deg, camera_hz=FPS,
                               camera_latency=0.0, renderer=camera.renderer)  # fmt: skip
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

"""Table II in the simulator, the script: where each user stands, walks and poses, and
where the unknown people cross, so that the footage is what section VI.A describes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bnet import ir
from bnet.app.evaluation.results import Plan
from bnet.app.training.models import CameraSetup
from bnet.common.errors import BnetError
from bnet.robots import scenario as sim_scenario
from bnet.robots import specs
from bnet.robots.people import Posture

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
        placing = (w for w in program.worlds if set(users) <= {p.name for p in w.people})
        first = next(placing, None)
        if first is None:
            raise BnetError(
                "no world of the program places every user to be filmed: " + ", ".join(users),
                hint="add a world with a `person` for each user (see tasks/posture_eval.bnet)",
            )
        chosen = first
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
class Stage:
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


def stage_for(world: specs.WorldSpec, camera: CameraSetup) -> Stage:
    start = world.robot_start
    return Stage(
        x=start.x + SENSOR_AHEAD_OF_AXLE * math.cos(start.yaw),
        y=start.y + SENSOR_AHEAD_OF_AXLE * math.sin(start.yaw),
        yaw=start.yaw,
        half_fov=math.radians(camera.hfov_deg) / 2,
        bounds=world.bounds,
    )


def posture_named(name: str) -> Posture:
    known = {p.value: p for p in Posture}
    if name not in known:
        raise BnetError(f"the simulator cannot show posture '{name}'; it shows {', '.join(known)}")
    return known[name]


def _standing_block(
    stage: Stage, rng: np.random.Generator, seconds: float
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


def _posed_block(
    stage: Stage, rng: np.random.Generator, posture: Posture, seconds: float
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


def script(
    world: specs.WorldSpec, plan: Plan, camera: CameraSetup
) -> tuple[sim_scenario.Scenario, float]:
    """The scenario that films `plan` in `world`, and the sim time it takes."""
    rng = np.random.default_rng(plan.seed)
    stage = stage_for(world, camera)
    stage.check(
        [
            stage.point(PASSER_RANGE, math.atan2(side, PASSER_RANGE))
            for side in (-PASSER_HALF_WIDTH, PASSER_HALF_WIDTH)
        ]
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
            posture = posture_named(name)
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
            cues.append(
                sim_scenario.Cue(person.name, sim_scenario.At(when), _crossing(stage, rng, passes))
            )
            passes += 1
        start += planned + GAP_SECONDS
    return sim_scenario.Scenario(cues=tuple(cues), name="eval-perception"), start


def _crossing(
    stage: Stage, rng: np.random.Generator, index: int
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

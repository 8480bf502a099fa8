"""How a scripted person presents themselves to the robot (the `Approach` action), as the
paper's users did: walk into its view, wait to be noticed, step up, face it.

One small state machine per person, advanced at every people update (`Presenter.advance`):

    WALK       walk to a spot `NOTICE_MARGIN` farther than `distance` in front of the robot,
               re-chosen as the robot moves                    -> NOTICED once there
    NOTICED    stand there facing it until it has noticed them (slowed and stopped turning)
               or `NOTICE_WAIT` has passed                     -> STEP_IN
    STEP_IN    walk straight in to `distance` (or back, when nearer than `PRESENTED_BAND`
               allows), face it: done; the robot turned away meanwhile -> WALK
    NEAR       no free spot farther off (the robot faces a wall or a door): stand at a spot
               at `distance` itself, facing it, until noticed or `NOTICE_WAIT` -> done
    BACKING    no spot in front at all and too near to be seen whole (the robot drove up to
               them): step straight back where the way is free  -> CORNERED there
    CORNERED   no spot in front at all: stand `distance` from the robot facing it; done
               once in its view `NOTICE_WAIT` later, else wait for it to turn

From any phase but STEP_IN, someone already in front of a robot that has stopped for them,
within `PRESENTED_BAND` of `distance`, goes to STEP_IN (they are there already, or a straight
step back away).  The state lives as long as the cue: a person asking again starts from the
phase their last approach ended in.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

from bnet.common.angles import wrap_angle

from .people import WALK_SPEED, Person
from .specs import Point
from .stage import Stage, cut_short, segment_distance

# Where an approaching person stands: straight ahead of the robot first, then this much to
# either side (rad) -- inside the camera's 48 deg field of view with the figure's width to
# spare.
FRONT_OFFSETS = (
    0.0,
    math.radians(8.0),
    math.radians(-8.0),
    math.radians(15.0),
    math.radians(-15.0),
)
FRONT_HALF_ANGLE = max(abs(offset) for offset in FRONT_OFFSETS) + math.radians(4.0)
# m kept between two people presenting themselves to the robot (at 4 m, the 15-degree spot
# beside one taken is 1 m away: two separate figures in the image).
PERSONAL_SPACE = 1.0
NOTICE_MARGIN = 1.2  # m farther than `distance` where an approaching person first stands
NOTICED_SPEED = 0.15  # m/s: a robot this slow has noticed the person waiting for it
NOTICED_TURN = 0.3  # rad/s, nor turning faster than this
NOTICE_WAIT = 4.0  # s a person waits to be noticed before stepping up anyway
# A person in front of a robot that has stopped for them, between these fractions of the
# distance, has presented themselves: they do not walk out to the noticing spot and back
# (a robot that drove up to them has noticed them already), nor look for a last step in
# where walls leave none.
PRESENTED_BAND = (0.85, 1.15)
# Distances, as fractions of the noticing distance, at which a spot in front is looked for in
# turn; then, for a person too near with no step back free, fractions of `distance` itself.
FAR_SCALES = (1.0, 1.1, 0.95, 0.85, 0.76)
NEAR_SCALES = (1.1, 1.0, 0.9)
REPLAN_PERIOD = 0.5  # s between two plans of one approaching person's walk
REPLAN = 0.4  # m the spot in front may drift before the person re-plans the walk to it


class Phase(StrEnum):
    WALK = "walk"
    NOTICED = "noticed"
    STEP_IN = "step_in"
    NEAR = "near"
    BACKING = "backing"
    CORNERED = "cornered"


@dataclass
class ApproachState:
    phase: Phase = Phase.WALK
    since: float = 0.0  # when the current phase began (for the waiting phases)
    planned_for: Point | None = None  # the spot (or robot position) the walk aims at
    next_plan: float = 0.0  # the walk is planned again no sooner than this


# Where everyone else stands, and the spot each is walking to stand at (or None).
Claims = Callable[[Person | None], list[tuple[Point, Point | None]]]


class Presenter:
    """Advances approaching people's state machines on a `Stage`."""

    def __init__(self, stage: Stage, claims: Claims) -> None:
        self.stage = stage
        self.claims = claims

    def advance(self, person: Person, distance: float, speed: float, state: ApproachState) -> bool:
        """One update of `person`'s approach to `distance` m in front of the robot; True
        once they have presented themselves."""
        stage = self.stage
        robot = stage.robot_xy()
        if stage.robot_yaw is None:
            return self._walk_toward_robot(person, distance, speed, state, robot)
        far = distance + NOTICE_MARGIN
        noticed = self.robot_noticed()
        if (
            state.phase is not Phase.STEP_IN
            and noticed
            and self.in_front(person, distance, tolerance=(0.0, PRESENTED_BAND[1]))
        ):
            person.stop()
            state.phase = Phase.STEP_IN
        if state.phase is Phase.STEP_IN:
            if self.in_front(person, far, tolerance=(0.0, 1.3)):
                return self._step_in(person, distance, robot)
            person.stop()  # the robot turned away meanwhile: into its view again
            state.phase = Phase.WALK
        if not person.walking and self.in_front(person, far):
            if not stage.facing_robot(person):
                return False
            person.stop()
            if self._noticed_or_waited(state, Phase.NOTICED, noticed):
                state.phase = Phase.STEP_IN
            return False
        spot = self.front_spot(far, person)
        if spot is None:
            spot = self._near_spot(person, distance)
            if spot is None:
                return self._walk_toward_robot(person, distance, speed, state, robot)
            if not person.walking and self.in_front(person, distance, tolerance=PRESENTED_BAND):
                if not stage.facing_robot(person):
                    return False
                person.stop()
                return self._noticed_or_waited(state, Phase.NEAR, noticed)
        state.phase = Phase.WALK
        self._walk_to(person, spot, speed, state)
        return False

    def robot_noticed(self) -> bool:
        """Whether the robot moves as one that has noticed someone: slowed and not turning."""
        return self.stage.robot_speed < NOTICED_SPEED and self.stage.robot_turn < NOTICED_TURN

    # ------------------------------------------------------------------ phases

    def _walk_to(self, person: Person, spot: Point, speed: float, state: ApproachState) -> None:
        """WALK: (re)plan the walk to `spot` when it has drifted or the person stopped."""
        stage = self.stage
        if stage.now < state.next_plan:
            return
        if (
            state.planned_for is None
            or math.dist(state.planned_for, spot) > REPLAN
            or not person.moving
        ):
            state.planned_for = spot
            state.next_plan = stage.now + REPLAN_PERIOD
            route = stage.way_around_robot(person, spot)
            if math.dist((person.x, person.y), spot) < 0.05 or route is None:
                state.planned_for = None  # try again at the next update
                person.face(stage.face_robot_yaw(person))
            else:
                person.walk(route, speed)

    def _step_in(self, person: Person, distance: float, robot: Point) -> bool:
        """STEP_IN and BACKING: walk straight toward the robot until `distance` from it (or
        away from it, when nearer than `PRESENTED_BAND` allows), then face it."""
        stage = self.stage
        gap = math.dist((person.x, person.y), robot)
        too_near = gap < PRESENTED_BAND[0] * distance
        if (gap > distance + 0.05 or too_near) and not person.walking and gap > 1e-6:
            scale = distance / max(gap, 1e-9)
            goal = (
                robot[0] + (person.x - robot[0]) * scale,
                robot[1] + (person.y - robot[1]) * scale,
            )
            if stage.walkable is None or stage.walkable.line_is_free((person.x, person.y), goal):
                person.walk([goal], WALK_SPEED)
                return False
            if too_near and self._walk_to_near_spot(person, distance):
                return False
        if person.walking:
            return False
        # Too near to be seen whole, with no way back: not presented yet; wait, facing the
        # robot, for it to move (or for a spot to come free).
        return stage.facing_robot(person) and not too_near

    def _noticed_or_waited(self, state: ApproachState, phase: Phase, noticed: bool) -> bool:
        """Waiting in `phase` (its clock starts when it is entered): True once the robot
        has noticed the person or `NOTICE_WAIT` has passed."""
        if state.phase is not phase:
            state.phase, state.since = phase, self.stage.now
        return noticed or self.stage.now - state.since >= NOTICE_WAIT

    def _walk_toward_robot(
        self, person: Person, distance: float, speed: float, state: ApproachState, robot: Point
    ) -> bool:
        """No free spot in front: BACKING when too near, else walk toward the robot,
        stopping `distance` from it, and wait there CORNERED for it to turn toward open
        space (without `robot_yaw`, that is the end)."""
        stage = self.stage
        gap = math.hypot(person.x - robot[0], person.y - robot[1])
        if (
            stage.robot_yaw is not None
            and gap < PRESENTED_BAND[0] * distance
            and self.in_front(person, distance, tolerance=(0.0, 1.0))
        ):
            if person.walking and state.phase is not Phase.BACKING:
                person.stop()
            state.phase = Phase.BACKING
            return self._step_in(person, distance, robot)
        if gap <= distance + 0.05 and stage.sees(person, robot):
            if person.walking:
                person.stop()
            if not stage.facing_robot(person):
                return False
            if state.phase is not Phase.CORNERED:
                state.phase, state.since = Phase.CORNERED, stage.now
            # Once in the robot's view and far enough to be seen whole, after a while, this
            # is as good as it gets; out of its view, wait for it to turn.
            return stage.robot_yaw is None or (
                self.in_front(person, distance, tolerance=(PRESENTED_BAND[0], 1.0))
                and stage.now - state.since >= NOTICE_WAIT
            )
        moved = (
            state.planned_for is None
            or math.dist(state.planned_for, robot) > 0.5
            or not person.moving
        )
        if moved and stage.now >= state.next_plan:
            state.planned_for = robot
            state.next_plan = stage.now + REPLAN_PERIOD
            route = stage.route((person.x, person.y), (robot,))
            person.walk(cut_short(route, (person.x, person.y), robot, distance), speed)
        return False

    # ------------------------------------------------------------------ spots

    def front_spot(
        self, distance: float, person: Person | None = None, scales: tuple[float, ...] = FAR_SCALES
    ) -> Point | None:
        """A free spot about `distance` in front of the robot, in plain view of it, or None.
        Straight ahead first, then a little to either side, at each of `scales` times the
        distance in turn; not where someone other than `person` stands, nor behind them."""
        stage = self.stage
        assert stage.robot_yaw is not None
        rx, ry = stage.robot_xy()
        yaw = stage.robot_yaw()
        for scale in scales:
            for offset in FRONT_OFFSETS:
                heading = yaw + offset
                spot = (
                    rx + distance * scale * math.cos(heading),
                    ry + distance * scale * math.sin(heading),
                )
                if not stage.inside(spot) or not stage.is_free(spot):
                    continue
                if stage.sight is not None and not stage.sight.line_is_free((rx, ry), spot):
                    continue
                if self._taken(spot, person):
                    continue
                return spot
        return None

    def _near_spot(self, person: Person, distance: float) -> Point | None:
        """A free spot about `distance` itself in front of the robot (`NEAR_SCALES`)."""
        return self.front_spot(distance, person, scales=NEAR_SCALES)

    def _walk_to_near_spot(self, person: Person, distance: float) -> bool:
        """Walk to a free spot about `distance` in front of the robot, reached around it;
        False when there is none."""
        spot = self._near_spot(person, distance)
        route = None if spot is None else self.stage.way_around_robot(person, spot)
        if route is None:
            return False
        person.walk(route, WALK_SPEED)
        return True

    def _taken(self, spot: Point, person: Person | None) -> bool:
        """Whether someone else stands (or is walking to stand) within `PERSONAL_SPACE` of
        `spot` or in the camera's way to it: two people side by side before the robot are one
        figure to it."""
        robot = self.stage.robot_xy()
        for at, bound in self.claims(person):
            if bound is not None and math.dist(bound, robot) < 0.5:
                bound = None  # walking up to the robot itself, not to a spot before it
            for point in (at, *((bound,) if bound is not None else ())):
                if (
                    math.dist(point, spot) < PERSONAL_SPACE
                    or segment_distance(point, robot, spot) < PERSONAL_SPACE / 2
                ):
                    return True
        return False

    def in_front(
        self, person: Person, distance: float, tolerance: tuple[float, float] = (0.9, 1.2)
    ) -> bool:
        """Whether the person stands where the robot's camera sees them whole."""
        stage = self.stage
        robot = stage.robot_xy()
        if stage.robot_yaw is None:
            return math.hypot(
                person.x - robot[0], person.y - robot[1]
            ) <= distance + 0.05 and stage.sees(person, robot)
        rx, ry = robot
        bearing = math.atan2(person.y - ry, person.x - rx) - stage.robot_yaw()
        bearing = wrap_angle(bearing)
        gap = math.hypot(person.x - rx, person.y - ry)
        return (
            abs(bearing) <= FRONT_HALF_ANGLE
            and tolerance[0] * distance <= gap <= tolerance[1] * distance + 0.05
            and stage.sees(person, robot)
        )

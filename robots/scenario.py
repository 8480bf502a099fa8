"""Scripted people: per-person cues of actions, fired at a sim time or on a robot event.

A `Scenario` is a list of `Cue`s.  A cue names a person, a trigger (`At(time)` or
`On(event, delay)`) and a sequence of actions.  A person plays the cues that have fired one at
a time, in the order they fired.  The runtime reports robot events through
`Simulation.notify(event)`, e.g. ``("task_started", "T1")`` or ``("step_achieved", "T3", 2)``;
an `On` trigger fires on the first event equal to its own.

The executor moves people and writes what happened to the ground-truth recorder; the robot's
decision path never sees any of it.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from dataclasses import dataclass, field

from .errors import ScenarioError
from .people import BRISK_SPEED, WALK_SPEED, Person, Posture
from .specs import Point, WorldSpec
from .walkable import WalkableGrid

Event = tuple[object, ...]

# Where an approaching person stands: straight ahead of the robot first, then this much to
# either side (rad) -- inside the camera's 48 deg field of view with the figure's width to
# spare.
FRONT_OFFSETS = (0.0, math.radians(8.0), math.radians(-8.0), math.radians(15.0),
                 math.radians(-15.0))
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
# A user who asked for something (a task posture shown) listens for the robot's sound that it
# got the request (the paper's robot "produces various motor sounds" for it): unheard this
# long after the posture, they present themselves and ask again, at most this many times.
ACKNOWLEDGE_WAIT = 3.0  # s
ASK_AGAIN = 2
REPLAN_PERIOD = 0.5  # s between two plans of one approaching person's walk
REPLAN = 0.4  # m the spot in front may drift before the person re-plans the walk to it
ROBOT_CLEARANCE = 0.75  # m a person keeps from the robot's centre when walking past it
YIELD_LOOKAHEAD = 0.4  # m ahead a walking person checks for the robot in their way
YIELD_PATIENCE = 2.0  # s a person waits for the robot to pass before going around it
DETOURS = (1.4, 1.1, 0.85)  # m beside the robot of the waypoint that walks a person around it


@dataclass(frozen=True)
class At:
    """Fire at sim time `time` (seconds)."""

    time: float


@dataclass(frozen=True)
class On:
    """Fire `delay` seconds after the robot reports `event`."""

    event: Event
    delay: float = 0.0


Trigger = At | On


@dataclass(frozen=True)
class WalkTo:
    """Walk through `points` at `speed` m/s."""

    points: tuple[Point, ...]
    speed: float = WALK_SPEED


@dataclass(frozen=True)
class Approach:
    """Present oneself to the robot: walk to a spot about `distance` metres in front of it,
    where its camera sees the whole figure, and face it.

    The spot lies along the robot's heading (or up to `FRONT_OFFSETS` to either side when
    something is in the way), is re-chosen as the robot moves, and is reached around
    obstacles and around the robot itself.  When no spot in front is free (the robot faces
    a wall), the person walks toward the robot and waits for one.  The action ends there,
    facing the robot, or after `timeout` seconds."""

    distance: float = 1.2
    speed: float = BRISK_SPEED
    timeout: float = 60.0


@dataclass(frozen=True)
class FaceRobot:
    """Turn on the spot to face the robot."""


@dataclass(frozen=True)
class ShowPosture:
    """Hold `posture` for `duration` seconds, then stand (None: hold until the next action)."""

    posture: Posture
    duration: float | None = None


@dataclass(frozen=True)
class Stand:
    """Stand upright."""


@dataclass(frozen=True)
class Receive:
    """Stand facing the robot, ready to take what it hands over: an object it lets go of
    within `people.RECEIVE_REACH` of the person becomes theirs (put away).  Ends once they have
    been handed something, or after `duration` seconds."""

    duration: float


@dataclass(frozen=True)
class Wait:
    """Do nothing for `duration` seconds."""

    duration: float


@dataclass(frozen=True)
class Leave:
    """Walk to `exit` (default: the world's nearest exit, else the start) and disappear.
    A later action other than `Wait` brings the person back from there."""

    exit: Point | None = None
    speed: float = WALK_SPEED


@dataclass(frozen=True)
class Appear:
    """Step into the scene at `position` (default: where the person last was)."""

    position: Point | None = None
    yaw: float | None = None


Action = (WalkTo | Approach | FaceRobot | ShowPosture | Stand | Receive | Wait | Leave
          | Appear)


@dataclass(frozen=True)
class _AwaitSound:
    """Not a scenario action: after showing a task posture, stand facing the robot until its
    request sound (heard since `since`) or `ACKNOWLEDGE_WAIT` seconds."""

    since: float
    show: ShowPosture  # the posture to show again, unheard


Step = Action | _AwaitSound  # what a person plays: the cue's actions and the runner's own


@dataclass(frozen=True)
class Cue:
    person: str
    trigger: Trigger
    actions: tuple[Action, ...]


@dataclass(frozen=True)
class Scenario:
    """Cues for the people of a world.

    `listening`: users who showed a task posture listen for the robot's request sound for
    them (reported as ``("sound", "request_received", user)``: the robot turns to whoever it
    heard asking); unheard `ACKNOWLEDGE_WAIT` s after the
    posture, they present themselves and show it again, at most `ASK_AGAIN` times.  For runs
    with a runtime that makes the sound; filming and unit scripts play their cues as written.
    """

    cues: tuple[Cue, ...] = ()
    name: str = "scenario"
    listening: bool = False


def walk_through(person: str, trigger: Trigger, entry: Point, points: tuple[Point, ...],
                 exit: Point | None = None, speed: float = WALK_SPEED) -> Cue:
    """A passer-by's cue: appear at `entry`, walk through `points`, leave by `exit`."""
    return Cue(person, trigger, (Appear(entry), WalkTo(points, speed), Leave(exit, speed)))


def validate_scenario(scenario: Scenario, world: WorldSpec) -> None:
    """Raise a `ScenarioError` listing every problem, or return quietly."""
    problems: list[str] = []
    people = [person.name for person in world.people]
    for index, cue in enumerate(scenario.cues):
        what = f"scenario {scenario.name!r} cue {index} ({cue.person!r})"
        if cue.person not in people:
            close = difflib.get_close_matches(cue.person, people, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            problems.append(f"{what}: names unknown person {cue.person!r}{hint} (the world "
                            f"{world.name!r} has {', '.join(people) or 'nobody'})")
        trigger = cue.trigger
        if isinstance(trigger, At) and not trigger.time >= 0:
            problems.append(f"{what}: trigger time must be >= 0, got {trigger.time}")
        elif isinstance(trigger, On) and (not trigger.event or trigger.delay < 0):
            problems.append(f"{what}: an event trigger needs an event and a delay >= 0")
        elif not isinstance(trigger, At | On):
            problems.append(f"{what}: trigger must be At(...) or On(...), got {trigger!r}")
        for action in cue.actions:
            if isinstance(action, Wait) and not action.duration >= 0:
                problems.append(f"{what}: Wait needs a duration >= 0")
            elif isinstance(action, ShowPosture) and (
                    not isinstance(action.posture, Posture)
                    or (action.duration is not None and not action.duration >= 0)):
                problems.append(f"{what}: ShowPosture needs a Posture and a duration >= 0")
            elif isinstance(action, WalkTo | Approach | Leave) and not action.speed > 0:
                problems.append(f"{what}: walking speed must be positive")
            elif isinstance(action, Approach) and not action.distance > 0:
                problems.append(f"{what}: Approach distance must be positive")
            elif not isinstance(action, Action):
                problems.append(f"{what}: unknown action {action!r}")
    if problems:
        raise ScenarioError(problems)


@dataclass
class _Playing:
    cue_index: int
    actions: list[Step]
    started: float = math.nan
    deadline: float = math.inf
    planned_for: Point | None = None  # the spot (or robot position) an approach aims at
    holding: str | None = None  # what the person held when a posture started
    next_plan: float = 0.0  # an approach plans its walk again no sooner than this
    phase: str = "walk"  # an approach: "walk" into view, "noticed" (waiting), "step_in"
    since: float = 0.0  # when the approach's current phase began
    approach: Approach | None = None  # the cue's last approach, to present oneself again
    asked_again: int = 0  # times this cue's request was repeated, unheard
    received: int = 0  # how many objects the person had been handed when `Receive` began


@dataclass
class _PersonQueue:
    cues: list[int] = field(default_factory=list)
    playing: _Playing | None = None


Record = Callable[[dict[str, object]], None]


class ScenarioRunner:
    """Fires cues and plays actions; `update` is called by the World at the people rate."""

    def __init__(self, scenario: Scenario, world: WorldSpec, people: dict[str, Person],
                 robot_xy: Callable[[], tuple[float, float]], record: Record,
                 walkable: WalkableGrid | None = None, sight: WalkableGrid | None = None,
                 robot_yaw: Callable[[], float] | None = None) -> None:
        """`walkable` routes people around obstacles (straight lines without it); `sight`
        (obstacles not grown) decides whether a person can see the robot; `robot_yaw`
        says where the robot faces, so that an approaching person can stand in front of
        it (without it, people walk straight toward the robot)."""
        validate_scenario(scenario, world)
        self.robot_yaw = robot_yaw
        self.walkable = walkable
        self.sight = sight
        self.scenario = scenario
        self.world = world
        self.people = people
        self.robot_xy = robot_xy
        self.record = record
        self._fired = [False] * len(scenario.cues)
        self._due: dict[int, float] = {}
        self._queues = {name: _PersonQueue() for name in people}
        self.events: list[tuple[float, Event]] = []
        self.finished_cues: list[int] = []
        self._yield_since: dict[str, float] = {}
        self._now = 0.0
        self._last_robot = robot_xy()
        self._robot_speed = 0.0  # smoothed, m/s: people see whether the robot slows for them
        self._robot_turn = 0.0  # smoothed, rad/s
        self._last_yaw = robot_yaw() if robot_yaw is not None else 0.0
        self._heard: dict[str, float] = {}  # when each person last heard the request sound

    def notify(self, event: Event, now: float) -> None:
        event = tuple(event)
        if event[:2] == ("sound", "request_received") and len(event) == 3:
            self._heard[str(event[2])] = now
        self.events.append((now, event))
        self.record({"t": now, "kind": "robot_event", "event": list(event)})
        for index, cue in enumerate(self.scenario.cues):
            if (isinstance(cue.trigger, On) and not self._fired[index]
                    and index not in self._due and tuple(cue.trigger.event) == event):
                self._due[index] = now + cue.trigger.delay

    def update(self, now: float) -> None:
        robot = self.robot_xy()
        yaw = self.robot_yaw() if self.robot_yaw is not None else 0.0
        if now > self._now:
            speed = math.dist(robot, self._last_robot) / (now - self._now)
            turn = abs(math.remainder(yaw - self._last_yaw, math.tau)) / (now - self._now)
            self._robot_speed += 0.3 * (speed - self._robot_speed)
            self._robot_turn += 0.3 * (turn - self._robot_turn)
        self._last_robot = robot
        self._last_yaw = yaw
        self._now = now
        for index, cue in enumerate(self.scenario.cues):
            if self._fired[index]:
                continue
            due = cue.trigger.time if isinstance(cue.trigger, At) else self._due.get(index)
            if due is not None and now >= due - 1e-9:
                self._fired[index] = True
                self._queues[cue.person].cues.append(index)
                self.record({"t": now, "kind": "cue_fired", "person": cue.person, "cue": index,
                             "trigger": _describe(cue.trigger)})
        for name, queue in self._queues.items():
            self._play(self.people[name], queue, now)
        robot = self.robot_xy()
        for name, person in self.people.items():
            person.yielding = self._would_bump(person, robot)
            if not person.yielding:
                self._yield_since.pop(name, None)
                continue
            since = self._yield_since.setdefault(name, now)
            if now - since >= YIELD_PATIENCE:
                # The robot is not moving out of the way: go around it, or step back.
                self._yield_since.pop(name, None)
                self._go_around(person, robot)
                person.yielding = self._would_bump(person, robot)

    def _go_around(self, person: Person, robot: Point) -> None:
        destination = person.destination
        if destination is None:
            return
        route = self._way_around_robot(person, destination)
        if route is None:
            away = (person.x - robot[0], person.y - robot[1])
            norm = max(math.hypot(*away), 1e-9)
            back = (person.x + away[0] / norm * 0.8, person.y + away[1] / norm * 0.8)
            if not self._inside(back) or (self.walkable is not None
                                           and not self.walkable.is_free(back)):
                return
            route = [back, *self._route(back, (destination,))]
        self.record({"t": self._now, "kind": "person_rerouted", "person": person.spec.name,
                     "around": "robot"})
        posture = person.posture
        person.walk(route, person.speed)
        person.set_posture(posture)

    def _would_bump(self, person: Person, robot: Point) -> bool:
        """Whether the person's next steps would take them into the robot (people are solid
        and posed kinematically: walking into the robot shoves it).  They then wait."""
        target = person.next_waypoint()
        if target is None or not person.present:
            return False
        here = math.dist((person.x, person.y), robot)
        dx, dy = target[0] - person.x, target[1] - person.y
        length = math.hypot(dx, dy)
        if length < 1e-9:
            return False
        step = min(length, YIELD_LOOKAHEAD)
        ahead = (person.x + dx / length * step, person.y + dy / length * step)
        return (_segment_distance(robot, (person.x, person.y), ahead) < ROBOT_CLEARANCE
                and math.dist(ahead, robot) < here)

    def _play(self, person: Person, queue: _PersonQueue, now: float) -> None:
        for _ in range(16):  # instantaneous actions chain within one update
            if queue.playing is None:
                if not queue.cues:
                    person.activity = "idle"
                    return
                index = queue.cues.pop(0)
                queue.playing = _Playing(index, list(self.scenario.cues[index].actions))
            playing = queue.playing
            if not playing.actions:
                self.record({"t": now, "kind": "cue_done", "person": person.spec.name,
                             "cue": playing.cue_index})
                self.finished_cues.append(playing.cue_index)
                queue.playing = None
                continue
            action = playing.actions[0]
            if math.isnan(playing.started):
                playing.started = now
                self._start(person, action, playing, now)
                self.record({"t": now, "kind": "action_started", "person": person.spec.name,
                             "cue": playing.cue_index, "action": _describe(action)})
            if not self._done(person, action, playing, now):
                return
            self._finish(person, action)
            self.record({"t": now, "kind": "action_done", "person": person.spec.name,
                         "cue": playing.cue_index, "action": type(action).__name__})
            playing.actions.pop(0)
            playing.actions[0:0] = self._follow_up(person, action, playing)
            playing.started = math.nan
            playing.deadline = math.inf

    def _follow_up(self, person: Person, action: Step, playing: _Playing) -> list[Step]:
        """What a finished action leads to before the cue goes on: after a task posture the
        robot did not acknowledge, listening for its sound; unheard, asking again."""
        if not self.scenario.listening:
            return []
        if isinstance(action, Approach):
            playing.approach = action
        elif (isinstance(action, ShowPosture) and action.posture is not Posture.STANDING
              and action.duration is not None and not self._handed_over(person, action, playing)
              and not self._heard_since(person, playing.started)):
            return [_AwaitSound(playing.started, action)]
        elif (isinstance(action, _AwaitSound) and not self._heard_since(person, action.since)
              and playing.asked_again < ASK_AGAIN):
            playing.asked_again += 1
            self.record({"t": self._now, "kind": "asking_again", "person": person.spec.name,
                         "cue": playing.cue_index})
            return [playing.approach or FaceRobot(), action.show]
        return []

    def _heard_since(self, person: Person, since: float) -> bool:
        """Whether the robot's request sound for `person` came at or after `since`."""
        return self._heard.get(person.spec.name, -math.inf) >= since

    def _face_robot_yaw(self, person: Person) -> float:
        rx, ry = self.robot_xy()
        return math.atan2(ry - person.y, rx - person.x)

    def _facing_robot(self, person: Person) -> bool:
        """Whether the person faces the robot; if not, they start turning toward it."""
        heading = self._face_robot_yaw(person)
        if abs((heading - person.yaw + math.pi) % (2 * math.pi) - math.pi) > 0.03:
            person.face(heading)
            return False
        return True

    def _start(self, person: Person, action: Step, playing: _Playing, now: float) -> None:
        person.activity = type(action).__name__
        if not person.present and isinstance(action, WalkTo | Approach | FaceRobot
                                             | ShowPosture | Stand | Receive):
            # Someone who left (or was not there yet) comes back where they left the scene.
            person.set_present(True)
            self.record({"t": now, "kind": "person_returned", "person": person.spec.name,
                         "x": round(person.x, 4), "y": round(person.y, 4)})
        if isinstance(action, WalkTo):
            person.walk(self._around_robot(person, action.points), action.speed)
        elif isinstance(action, Approach):
            playing.deadline = now + action.timeout
        elif isinstance(action, FaceRobot):
            person.face(self._face_robot_yaw(person))
        elif isinstance(action, ShowPosture):
            person.stop()
            person.set_posture(action.posture)
            playing.holding = person.holding
            person.activity = f"showing {action.posture.value}"
            if action.duration is not None:
                playing.deadline = now + action.duration
        elif isinstance(action, Stand):
            person.set_posture(Posture.STANDING)
        elif isinstance(action, Receive):
            person.stop()
            person.set_posture(Posture.STANDING)
            person.face(self._face_robot_yaw(person))
            person.receiving = True
            person.activity = "waiting to be handed something"
            playing.received = len(person.received)
            playing.deadline = now + action.duration
        elif isinstance(action, Wait):
            playing.deadline = now + action.duration
        elif isinstance(action, _AwaitSound):
            person.activity = "listening for the robot"
            person.face(self._face_robot_yaw(person))
            playing.deadline = now + ACKNOWLEDGE_WAIT
        elif isinstance(action, Leave):
            exit_point = action.exit or self._nearest_exit(person)
            person.walk(self._around_robot(person, (exit_point,)), action.speed)
        elif isinstance(action, Appear):
            x, y = action.position or (person.x, person.y)
            person.teleport(x, y, person.yaw if action.yaw is None else action.yaw)
            person.set_present(True)

    def _route(self, start: Point, points: tuple[Point, ...]) -> list[Point]:
        """Waypoints through `points` around obstacles (straight legs where none is found)."""
        route: list[Point] = []
        here = start
        for point in points:
            leg = None if self.walkable is None else self.walkable.plan(here, point)
            route.extend(leg if leg else [point])
            here = point
        return route

    def _sees(self, person: Person, robot: Point) -> bool:
        return self.sight is None or self.sight.line_is_free((person.x, person.y), robot)

    def _handed_over(self, person: Person, action: ShowPosture, playing: _Playing) -> bool:
        """A person holding an object out (kneeling with it) stops once it has been taken."""
        return (action.posture is Posture.KNEELING_WITH_OBJECT and playing.holding is not None
                and person.holding is None)

    def _front_spot(self, distance: float, person: Person | None = None,
                    scales: tuple[float, ...] = FAR_SCALES) -> Point | None:
        """A free spot about `distance` in front of the robot, in plain view of it, or None.
        Straight ahead first, then a little to either side, at each of `scales` times the
        distance in turn; not where someone other than `person` stands, nor behind them."""
        assert self.robot_yaw is not None
        rx, ry = self.robot_xy()
        yaw = self.robot_yaw()
        for scale in scales:
            for offset in FRONT_OFFSETS:
                heading = yaw + offset
                spot = (rx + distance * scale * math.cos(heading),
                        ry + distance * scale * math.sin(heading))
                if not self._inside(spot):
                    continue
                if self.walkable is not None and not self.walkable.is_free(spot):
                    continue
                if self.sight is not None and not self.sight.line_is_free((rx, ry), spot):
                    continue
                if self._taken(spot, person):
                    continue
                return spot
        return None

    def _taken(self, spot: Point, person: Person | None) -> bool:
        """Whether someone else stands (or is walking to stand) within `PERSONAL_SPACE` of
        `spot` or in the camera's way to it: two people side by side before the robot are one
        figure to it."""
        robot = self.robot_xy()
        for name, other in self.people.items():
            if other is person or not other.present:
                continue
            playing = self._queues[name].playing
            bound = playing.planned_for if playing is not None else None
            if bound is not None and math.dist(bound, robot) < 0.5:
                bound = None  # walking up to the robot itself, not to a spot before it
            for at in ((other.x, other.y), *((bound,) if bound is not None else ())):
                if (math.dist(at, spot) < PERSONAL_SPACE
                        or _segment_distance(at, robot, spot) < PERSONAL_SPACE / 2):
                    return True
        return False

    def _inside(self, point: Point) -> bool:
        xmin, ymin, xmax, ymax = self.world.bounds
        return xmin + 0.3 <= point[0] <= xmax - 0.3 and ymin + 0.3 <= point[1] <= ymax - 0.3

    def _in_front(self, person: Person, distance: float,
                  tolerance: tuple[float, float] = (0.9, 1.2)) -> bool:
        """Whether the person stands where the robot's camera sees them whole."""
        robot = self.robot_xy()
        if self.robot_yaw is None:
            return (math.hypot(person.x - robot[0], person.y - robot[1]) <= distance + 0.05
                    and self._sees(person, robot))
        rx, ry = robot
        bearing = math.atan2(person.y - ry, person.x - rx) - self.robot_yaw()
        bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
        gap = math.hypot(person.x - rx, person.y - ry)
        return (abs(bearing) <= FRONT_HALF_ANGLE
                and tolerance[0] * distance <= gap <= tolerance[1] * distance + 0.05
                and self._sees(person, robot))

    def _around_robot(self, person: Person, points: tuple[Point, ...]) -> list[Point]:
        """The route through `points`, its first leg around the robot when it can be (else
        as planned: the person then waits for the robot to pass, see `_would_bump`)."""
        start = (person.x, person.y)
        route = self._route(start, points)
        if self.robot_yaw is None or self._clear_of_robot(start, route):
            return route
        first = self._way_around_robot(person, points[0])
        if first is None:
            return route
        return first + self._route(points[0], points[1:])

    def _clear_of_robot(self, start: Point, route: list[Point]) -> bool:
        """Whether walking `route` from `start` keeps `ROBOT_CLEARANCE` from the robot (or,
        for someone already nearer, comes no nearer than they are)."""
        robot = self.robot_xy()
        limit = min(ROBOT_CLEARANCE, math.dist(robot, start) - 0.05)
        here = start
        for point in route:
            if _segment_distance(robot, here, point) < limit:
                return False
            here = point
        return True

    def _way_around_robot(self, person: Person, spot: Point) -> list[Point] | None:
        """The way to `spot` that keeps clear of the robot (people are solid: walking
        through the robot would shove it): straight or routed, else with a detour beside
        the robot; None when every way passes it (in a doorway, say): then wait."""
        rx, ry = self.robot_xy()
        start = (person.x, person.y)
        route = self._route(start, (spot,))
        if self._clear_of_robot(start, route):
            return route
        dx, dy = spot[0] - start[0], spot[1] - start[1]
        norm = math.hypot(dx, dy)
        if norm < 1e-9:
            return None
        # Pass the robot on the side the line to the spot passes it, or else the other.
        side = math.copysign(1.0, (rx - start[0]) * dy - (ry - start[1]) * dx)
        for reach in DETOURS:
            for sign in (side, -side):
                detour = (rx - sign * dy / norm * reach, ry + sign * dx / norm * reach)
                if not self._inside(detour) or (self.walkable is not None
                                                 and not self.walkable.is_free(detour)):
                    continue
                route = self._route(start, (detour, spot))
                if self._clear_of_robot(start, route):
                    return route
        return None

    def _approach(self, person: Person, action: Approach, playing: _Playing) -> bool:
        """Present oneself as the paper's users did: walk to a spot in front of the robot a
        little farther than `distance` (re-chosen as the robot moves), face it and wait to
        be noticed (the robot slows down, or `NOTICE_WAIT` passes), then step up to
        `distance` and face it.  Someone already in front of a robot that has stopped for
        them, within `PRESENTED_BAND` times `distance`, only turns to face it; one nearer
        steps straight back first.  True once there."""
        robot = self.robot_xy()
        if self.robot_yaw is None:
            return self._walk_toward_robot(person, action, playing, robot)
        far = action.distance + NOTICE_MARGIN
        noticed = self._robot_speed < NOTICED_SPEED and self._robot_turn < NOTICED_TURN
        if (playing.phase != "step_in" and noticed
                and self._in_front(person, action.distance, tolerance=(0.0, PRESENTED_BAND[1]))):
            # In front of a robot that stopped for them: there already, or a straight step
            # back away, not a walk out to the noticing spot.
            person.stop()
            playing.phase = "step_in"
        if playing.phase == "step_in":
            if self._in_front(person, far, tolerance=(0.0, 1.3)):
                return self._step_in(person, action, robot)
            person.stop()  # the robot turned away meanwhile: into its view again
            playing.phase = "walk"
        if not person.walking and self._in_front(person, far):
            if not self._facing_robot(person):
                return False
            person.stop()
            if self._noticed_or_waited(playing, "noticed", noticed):
                playing.phase = "step_in"
            return False
        spot = self._front_spot(far, person)
        if spot is None:
            # No room to wait farther off (the robot faces a wall or a door): present oneself
            # at `distance` straight away.
            spot = self._near_spot(person, action)
            if spot is None:
                return self._walk_toward_robot(person, action, playing, robot)
            if not person.walking and self._in_front(person, action.distance,
                                                     tolerance=PRESENTED_BAND):
                if not self._facing_robot(person):
                    return False
                person.stop()
                return self._noticed_or_waited(playing, "near", noticed)
        playing.phase = "walk"
        if self._now < playing.next_plan:
            return False
        if (playing.planned_for is None or math.dist(playing.planned_for, spot) > REPLAN
                or not person.moving):
            playing.planned_for = spot
            playing.next_plan = self._now + REPLAN_PERIOD
            route = self._way_around_robot(person, spot)
            if math.dist((person.x, person.y), spot) < 0.05 or route is None:
                playing.planned_for = None  # try again at the next update
                person.face(self._face_robot_yaw(person))
            else:
                person.walk(route, action.speed)
        return False

    def _step_in(self, person: Person, action: Approach, robot: Point) -> bool:
        """Walk straight toward the robot until `distance` from it (or away from it, when
        nearer than `PRESENTED_BAND` allows), then face it."""
        gap = math.dist((person.x, person.y), robot)
        too_near = gap < PRESENTED_BAND[0] * action.distance
        if (gap > action.distance + 0.05 or too_near) and not person.walking and gap > 1e-6:
            scale = action.distance / max(gap, 1e-9)
            goal = (robot[0] + (person.x - robot[0]) * scale,
                    robot[1] + (person.y - robot[1]) * scale)
            if self.walkable is None or self.walkable.line_is_free((person.x, person.y), goal):
                person.walk([goal], WALK_SPEED)
                return False
            if too_near and self._walk_to_near_spot(person, action):
                return False
        if person.walking:
            return False
        # Too near to be seen whole, with no way back: not presented yet; wait, facing the
        # robot, for it to move (or for a spot to come free).
        return self._facing_robot(person) and not too_near

    def _noticed_or_waited(self, playing: _Playing, phase: str, noticed: bool) -> bool:
        """Waiting in `phase` (its clock starts when it is entered): True once the robot
        has noticed the person or `NOTICE_WAIT` has passed."""
        if playing.phase != phase:
            playing.phase, playing.since = phase, self._now
        return noticed or self._now - playing.since >= NOTICE_WAIT

    def _near_spot(self, person: Person, action: Approach) -> Point | None:
        """A free spot about `distance` itself in front of the robot (`NEAR_SCALES`)."""
        return self._front_spot(action.distance, person, scales=NEAR_SCALES)

    def _walk_to_near_spot(self, person: Person, action: Approach) -> bool:
        """Walk to a free spot about `distance` in front of the robot, reached around it;
        False when there is none."""
        spot = self._near_spot(person, action)
        route = None if spot is None else self._way_around_robot(person, spot)
        if route is None:
            return False
        person.walk(route, WALK_SPEED)
        return True

    def _walk_toward_robot(self, person: Person, action: Approach, playing: _Playing,
                           robot: Point) -> bool:
        """No free spot in front: walk toward the robot, stopping `distance` from it, and
        wait there for it to turn toward open space (without `robot_yaw`, that is the end)."""
        distance = math.hypot(person.x - robot[0], person.y - robot[1])
        if (self.robot_yaw is not None and distance < PRESENTED_BAND[0] * action.distance
                and self._in_front(person, action.distance, tolerance=(0.0, 1.0))):
            # In front but too near to be seen whole (the robot drove up to them): straight
            # back, where the way is free, then face it.
            if person.walking and playing.phase != "backing":
                person.stop()
            playing.phase = "backing"
            return self._step_in(person, action, robot)
        if distance <= action.distance + 0.05 and self._sees(person, robot):
            if person.walking:
                person.stop()
            if not self._facing_robot(person):
                return False
            if playing.phase != "cornered":
                playing.phase, playing.since = "cornered", self._now
            # Nowhere in front is free: once in the robot's view and far enough to be seen
            # whole, after a while, this is as good as it gets; out of its view, wait for it
            # to turn.
            return self.robot_yaw is None or (
                self._in_front(person, action.distance, tolerance=(PRESENTED_BAND[0], 1.0))
                and self._now - playing.since >= NOTICE_WAIT)
        moved = (playing.planned_for is None
                 or math.dist(playing.planned_for, robot) > 0.5 or not person.moving)
        if moved and self._now >= playing.next_plan:
            playing.planned_for = robot
            playing.next_plan = self._now + REPLAN_PERIOD
            route = self._route((person.x, person.y), (robot,))
            person.walk(_cut_short(route, (person.x, person.y), robot, action.distance),
                        action.speed)
        return False

    def _done(self, person: Person, action: Step, playing: _Playing, now: float) -> bool:
        if isinstance(action, WalkTo | Leave | FaceRobot):
            return not person.moving
        if isinstance(action, Approach):
            if now >= playing.deadline:
                person.stop()
                return True
            return self._approach(person, action, playing)
        if isinstance(action, ShowPosture) and self._handed_over(person, action, playing):
            return True  # the robot took what they held out: nothing left to show
        if isinstance(action, _AwaitSound) and self._heard_since(person, action.since):
            return True
        if isinstance(action, Receive):
            if len(person.received) > playing.received:
                return True
            if now >= playing.deadline - 1e-9:
                return True
            self._facing_robot(person)  # keep turned to it as it comes
            return False
        if isinstance(action, ShowPosture | Wait | _AwaitSound):
            return now >= playing.deadline - 1e-9
        return True

    def _finish(self, person: Person, action: Step) -> None:
        if isinstance(action, Receive):
            person.receiving = False
        elif isinstance(action, ShowPosture) and action.duration is not None:
            person.set_posture(Posture.STANDING)
        elif isinstance(action, Leave):
            person.set_present(False)

    def _nearest_exit(self, person: Person) -> Point:
        exits = self.world.exits or (person.spec.start,)
        return min(exits, key=lambda p: math.hypot(p[0] - person.x, p[1] - person.y))


def _cut_short(route: list[Point], start: Point, goal: Point, distance: float) -> list[Point]:
    """`route` from `start`, ended where it first comes within `distance` of `goal`."""
    kept: list[Point] = []
    here = start
    for point in route:
        if math.dist(point, goal) > distance:
            kept.append(point)
            here = point
            continue
        # Walk in along this leg to the point `distance` from the goal (0.1 m steps).
        length = math.dist(here, point)
        steps = max(1, math.ceil(length / 0.1))
        for i in range(1, steps + 1):
            t = i / steps
            p = (here[0] + (point[0] - here[0]) * t, here[1] + (point[1] - here[1]) * t)
            if math.dist(p, goal) <= distance:
                kept.append(p)
                break
        break
    return kept or [start]


def _segment_distance(p: Point, a: Point, b: Point) -> float:
    """Distance from `p` to the segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length_sq = dx * dx + dy * dy
    t = 0.0 if length_sq < 1e-12 else max(0.0, min(1.0, ((p[0] - a[0]) * dx
                                                        + (p[1] - a[1]) * dy) / length_sq))
    return math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1])


def _describe(item: object) -> str:
    if isinstance(item, ShowPosture):
        return f"ShowPosture({item.posture.value}, {item.duration})"
    return repr(item)

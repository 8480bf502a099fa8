"""Scripted people: per-person cues of actions, fired at a sim time or on what people
perceive of the robot.

A `Scenario` is a list of `Cue`s.  A cue names a person, a trigger (`At(time)` or
`On(events, delay)`) and a sequence of actions.  A person plays the cues that have fired one at
a time, in the order they fired.  People perceive only what a person could (`Event`):

- the robot's sounds, ``("sound", cue, user)``: the loop passes on what the robot plays
  (`Simulation.notify`), e.g. ``("sound", "request_received", "user1")``;
- the robot at a target, ``("at", target)``: within `REACH_DISTANCE` of its marker (seen
  by the runner from the robot's true position; a cue waiting for it is satisfied while the
  robot is there, even if it got there before the cue was armed);
- the robot taking hold of an object, ``("carries", object)`` (reported by the simulation's
  gripper).

A scenario is a story told in order: an `On` cue is watched from the moment the cue before it
has fired, and fires once every one of its events has happened since (`At` cues fire at their
time whatever came before).  So `on robot beeps for user1` means the next such beep.

The executor moves people and writes what happened to the ground-truth recorder; the robot's
decision path never sees any of it.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import ClassVar, cast

from .approach import ApproachState, Presenter
from .errors import ScenarioError
from .human import HUMAN, State
from .people import BRISK_SPEED, WALK_SPEED, Person, Posture
from .specs import Point, WorldSpec
from .stage import ROBOT_CLEARANCE, Stage, segment_distance
from .walkable import WalkableGrid

Event = tuple[object, ...]
"""What people perceive: ``("sound", cue, user)``, ``("at", target)``,
``("carries", object)``."""

REACH_DISTANCE = 1.3  # m from a target's marker within which the robot is at it
# Sounds that tell a user the robot heard their request: taken, or already in hand.
HEARD_SOUNDS = ("request_received", "already_requested")


@dataclass(frozen=True)
class At:
    """Fire at sim time `time` (seconds)."""

    time: float


@dataclass(frozen=True)
class On:
    """Fire `delay` seconds after every one of `events` has been perceived (counted from the
    last of them), counting only what happened once the cue before this one fired."""

    events: tuple[Event, ...]
    delay: float = 0.0


Trigger = At | On


class _Described:
    """An action that can be built from a description of it: its `kind` and fields by name
    (how a compiled scenario gives it; points as (x, y) pairs, names it lacks ignored)."""

    kind: ClassVar[str]

    @classmethod
    def from_fields(cls, fields: Mapping[str, object]) -> Action:
        names = {item.name for item in dataclasses.fields(cls)}  # type: ignore[arg-type]
        given = {k: v for k, v in fields.items() if k in names and v is not None}
        return cls(**given)  # type: ignore[return-value]


@dataclass(frozen=True)
class WalkTo(_Described):
    """Walk through `points` at `speed` m/s."""

    points: tuple[Point, ...]
    speed: float = WALK_SPEED
    kind: ClassVar[str] = "walk"

    @classmethod
    def from_fields(cls, fields: Mapping[str, object]) -> Action:
        return cls((cast(Point, fields["to"]),))


@dataclass(frozen=True)
class Approach(_Described):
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
    kind: ClassVar[str] = "approach"


@dataclass(frozen=True)
class FaceRobot(_Described):
    """Turn on the spot to face the robot."""

    kind: ClassVar[str] = "face"


@dataclass(frozen=True)
class ShowPosture(_Described):
    """Hold `posture` for `duration` seconds, then stand (None: hold until the next action)."""

    posture: Posture
    duration: float | None = None
    kind: ClassVar[str] = "show"

    @classmethod
    def from_fields(cls, fields: Mapping[str, object]) -> Action:
        return cls(
            posture_named(str(fields["posture"])), cast("float | None", fields.get("duration"))
        )


@dataclass(frozen=True)
class Stand:
    """Stand upright."""


@dataclass(frozen=True)
class Receive(_Described):
    """Stand facing the robot, ready to take what it hands over: an object it lets go of
    within `people.RECEIVE_REACH` of the person becomes theirs (put away).  Ends once they have
    been handed something, or after `duration` seconds."""

    duration: float
    kind: ClassVar[str] = "receive"


@dataclass(frozen=True)
class Wait(_Described):
    """Do nothing for `duration` seconds."""

    duration: float
    kind: ClassVar[str] = "wait"


@dataclass(frozen=True)
class Leave(_Described):
    """Walk to `exit` (default: the world's nearest exit, else the start) and disappear.
    A later action other than `Wait` brings the person back from there."""

    exit: Point | None = None
    speed: float = WALK_SPEED
    kind: ClassVar[str] = "leave"

    @classmethod
    def from_fields(cls, fields: Mapping[str, object]) -> Action:
        return cls(exit=cast("Point | None", fields.get("to")))


@dataclass(frozen=True)
class Appear(_Described):
    """Step into the scene at `position` (default: where the person last was)."""

    position: Point | None = None
    yaw: float | None = None
    kind: ClassVar[str] = "enter"

    @classmethod
    def from_fields(cls, fields: Mapping[str, object]) -> Action:
        return cls(position=cast("Point | None", fields.get("at")))


Action = WalkTo | Approach | FaceRobot | ShowPosture | Stand | Receive | Wait | Leave | Appear
# The actions a scenario description names, by kind (`_Described.from_fields`).
ACTIONS: dict[str, type[_Described]] = {
    action.kind: action
    for action in (WalkTo, Approach, FaceRobot, ShowPosture, Receive, Wait, Leave, Appear)
}


def posture_named(name: str) -> Posture:
    """The posture people show by that name; a `ScenarioError` for one they cannot."""
    try:
        return Posture(name)
    except ValueError:
        shown = ", ".join(posture.value for posture in Posture)
        raise ScenarioError([f"posture {name!r} cannot be shown; people show {shown}"]) from None


@dataclass(frozen=True)
class _AwaitSound:
    """Not a scenario action: after showing a task posture, stand facing the robot until its
    request sound (heard since `since`) or `HUMAN.patience` seconds."""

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
    heard asking); unheard `HUMAN.patience` s after the posture (or after `HUMAN.passed_by` s out
    of the camera's view while showing it), they present themselves and show it again, at
    most `HUMAN.repeats` times.  For runs with a runtime that makes the sound; filming and unit
    scripts play their cues as written.
    """

    cues: tuple[Cue, ...] = ()
    name: str = "scenario"
    listening: bool = False


def walk_through(
    person: str,
    trigger: Trigger,
    entry: Point,
    points: tuple[Point, ...],
    exit: Point | None = None,
    speed: float = WALK_SPEED,
) -> Cue:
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
            problems.append(
                f"{what}: names unknown person {cue.person!r}{hint} (the world "
                f"{world.name!r} has {', '.join(people) or 'nobody'})"
            )
        trigger = cue.trigger
        if isinstance(trigger, At) and not trigger.time >= 0:
            problems.append(f"{what}: trigger time must be >= 0, got {trigger.time}")
        elif isinstance(trigger, On) and (
            not trigger.events or not all(trigger.events) or not trigger.delay >= 0
        ):
            problems.append(f"{what}: an event trigger needs events and a delay >= 0")
        elif not isinstance(trigger, At | On):
            problems.append(f"{what}: trigger must be At(...) or On(...), got {trigger!r}")
        for action in cue.actions:
            if isinstance(action, Wait) and not action.duration >= 0:
                problems.append(f"{what}: Wait needs a duration >= 0")
            elif isinstance(action, ShowPosture) and (
                not isinstance(action.posture, Posture)
                or (action.duration is not None and not action.duration >= 0)
            ):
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
    holding: str | None = None  # what the person held when a posture started
    presenting: ApproachState = field(default_factory=ApproachState)  # the cue's approaches
    approach: Approach | None = None  # the cue's last approach, to present oneself again
    asked_again: int = 0  # times this cue's request was repeated, unheard
    received: int = 0  # how many objects the person had been handed when `Receive` began
    seen: float = math.nan  # when the robot's camera last looked at the person showing a posture
    near_since: float = math.nan  # since when the robot has been near someone holding out
    stepping_up: bool = False  # walking up to a robot that did not come for what they hold
    stepped_up: bool = False  # they did, once: a cue steps up no more than that


@dataclass
class _PersonQueue:
    cues: list[int] = field(default_factory=list)
    playing: _Playing | None = None


Record = Callable[[dict[str, object]], None]


class ScenarioRunner:
    """Fires cues and plays actions; `update` is called by the World at the people rate."""

    def __init__(
        self,
        scenario: Scenario,
        world: WorldSpec,
        people: dict[str, Person],
        robot_xy: Callable[[], tuple[float, float]],
        record: Record,
        walkable: WalkableGrid | None = None,
        sight: WalkableGrid | None = None,
        robot_yaw: Callable[[], float] | None = None,
        in_view: Callable[[str], bool] | None = None,
    ) -> None:
        """`walkable` routes people around obstacles (straight lines without it); `sight`
        (obstacles not grown) decides whether a person can see the robot; `robot_yaw`
        says where the robot faces, so that an approaching person can stand in front of
        it (without it, people walk straight toward the robot); `in_view` whether the
        robot's camera looks at the named person, as they see it turned to them (without
        it, a person shows a posture for as long as the cue says)."""
        validate_scenario(scenario, world)
        self.stage = Stage(world, robot_xy, robot_yaw, walkable, sight)
        self.presenter = Presenter(self.stage, self._claims)
        self.scenario = scenario
        self.world = world
        self.people = people
        self.robot_xy = robot_xy
        self.record = record
        self.in_view = in_view
        self._fired = [False] * len(scenario.cues)
        self._due: dict[int, float] = {}
        # What each armed `On` cue has perceived since it was armed (see the module's doc).
        self._perceived: dict[int, set[Event]] = {}
        if scenario.cues:
            self._arm(0)
        self._queues = {name: _PersonQueue() for name in people}
        self.events: list[tuple[float, Event]] = []
        self._near_targets: set[str] = set()
        self.finished_cues: list[int] = []
        self._yield_since: dict[str, float] = {}
        self._heard: dict[str, float] = {}  # when each person last heard the request sound
        self.states = {name: State.IDLE for name in people}  # see `human`

    def notify(self, event: Event, now: float) -> None:
        """People perceive `event` (see `Event`)."""
        event = tuple(event)
        if event[0] == "sound" and len(event) == 3 and event[1] in HEARD_SOUNDS:
            self._heard[str(event[2])] = now
        self.events.append((now, event))
        self.record({"t": now, "kind": "perceived", "event": list(event)})
        if event[:2] == ("sound", "excuse_me"):
            self._make_way(now)
        for index in list(self._perceived):
            self._see(index, event, now)

    def _see(self, index: int, event: Event, now: float) -> None:
        """Armed cue `index` perceives `event`: due once it has perceived all of its own."""
        cue = self.scenario.cues[index]
        assert isinstance(cue.trigger, On)
        seen = self._perceived[index]
        if index in self._due or event not in cue.trigger.events:
            return
        seen.add(event)
        if seen.issuperset(cue.trigger.events):
            self._due[index] = now + cue.trigger.delay

    def _make_way(self, now: float) -> None:
        """Someone standing in the robot's way (within `HUMAN.excuse_reach` ahead of it) who
        hears it say "excuse me" steps `HUMAN.step_aside` to the side they are nearer to,
        unless they are asking it something, handing it something or waiting to be handed
        something: then they are where they mean to be."""
        if self.stage.robot_yaw is None:
            return
        rx, ry = self.robot_xy()
        yaw = self.stage.robot_yaw()
        ahead, left = (math.cos(yaw), math.sin(yaw)), (-math.sin(yaw), math.cos(yaw))
        busy = (State.ASKING, State.HANDING_OVER, State.RECEIVING, State.WAITING)
        for name, person in self.people.items():
            if not person.present or person.walking or self.states[name] in busy:
                continue
            dx, dy = person.x - rx, person.y - ry
            forward = dx * ahead[0] + dy * ahead[1]
            lateral = dx * left[0] + dy * left[1]
            if not 0.0 < forward < HUMAN.excuse_reach or abs(lateral) > ROBOT_CLEARANCE + 0.3:
                continue
            sides = (1.0, -1.0) if lateral >= 0 else (-1.0, 1.0)
            for side in sides:
                spot = (
                    person.x + side * HUMAN.step_aside * left[0],
                    person.y + side * HUMAN.step_aside * left[1],
                )
                if self.stage.inside(spot) and self.stage.is_free(spot):
                    person.walk([spot], HUMAN.walking_speed)
                    self.record({"t": now, "kind": "making_way", "person": name,
                                 "x": round(spot[0], 4), "y": round(spot[1], 4)})  # fmt: skip
                    break

    def _arm(self, index: int) -> None:
        """Start watching cue `index`'s events (an `At` cue needs no watching)."""
        if isinstance(self.scenario.cues[index].trigger, On):
            self._perceived[index] = set()

    def _watch_targets(self, now: float) -> None:
        """People see the robot at a target (within `REACH_DISTANCE` of its marker): a cue
        waiting for that is satisfied while it is there, whenever the cue was armed; each
        arrival is recorded once."""
        robot = self.robot_xy()
        for target in self.world.targets:
            event = ("at", target.name)
            if math.dist(robot, target.position) > REACH_DISTANCE:
                self._near_targets.discard(target.name)
                continue
            if target.name not in self._near_targets:
                self._near_targets.add(target.name)
                self.notify(event, now)
            for index in list(self._perceived):
                self._see(index, event, now)

    def update(self, now: float) -> None:
        self.stage.update(now)
        self._watch_targets(now)
        for index, cue in enumerate(self.scenario.cues):
            if self._fired[index]:
                continue
            due = cue.trigger.time if isinstance(cue.trigger, At) else self._due.get(index)
            if due is not None and now >= due - 1e-9:
                self._fired[index] = True
                self._perceived.pop(index, None)
                if index + 1 < len(self.scenario.cues):
                    self._arm(index + 1)
                self._queues[cue.person].cues.append(index)
                self.record(
                    {
                        "t": now,
                        "kind": "cue_fired",
                        "person": cue.person,
                        "cue": index,
                        "trigger": _describe(cue.trigger),
                    }
                )
        for name, queue in self._queues.items():
            self._play(self.people[name], queue, now)
            self._note_state(self.people[name], queue, now)
        robot = self.robot_xy()
        for name, person in self.people.items():
            person.yielding = self._would_bump(person, robot)
            if not person.yielding:
                self._yield_since.pop(name, None)
                continue
            since = self._yield_since.setdefault(name, now)
            if now - since >= HUMAN.yield_patience:
                # The robot is not moving out of the way: go around it, or step back.
                self._yield_since.pop(name, None)
                self._go_around(person, robot)
                person.yielding = self._would_bump(person, robot)

    def _note_state(self, person: Person, queue: _PersonQueue, now: float) -> None:
        """Record the person's `human.State` when it changes."""
        state = self._state_of(person, queue)
        name = person.spec.name
        if state is not self.states[name]:
            self.states[name] = state
            self.record({"t": now, "kind": "person_state", "person": name, "state": state.value})

    def _state_of(self, person: Person, queue: _PersonQueue) -> State:
        playing = queue.playing
        if playing is None or not playing.actions or math.isnan(playing.started):
            return State.IDLE
        action = playing.actions[0]
        if isinstance(action, Leave):
            return State.LEAVING
        if isinstance(action, WalkTo | Appear):
            return State.WALKING
        if isinstance(action, Approach):
            return State.APPROACHING
        if isinstance(action, _AwaitSound):
            return State.WAITING
        if isinstance(action, Receive):
            return State.RECEIVING
        if isinstance(action, ShowPosture) and action.posture is not Posture.STANDING:
            if action.posture is Posture.KNEELING_WITH_OBJECT and person.holding is not None:
                return State.HANDING_OVER
            return State.ASKING
        return State.IDLE

    def _go_around(self, person: Person, robot: Point) -> None:
        destination = person.destination
        if destination is None:
            return
        route = self.stage.way_around_robot(person, destination)
        if route is None:
            away = (person.x - robot[0], person.y - robot[1])
            norm = max(math.hypot(*away), 1e-9)
            back = (person.x + away[0] / norm * 0.8, person.y + away[1] / norm * 0.8)
            if not self.stage.inside(back) or not self.stage.is_free(back):
                return
            route = [back, *self.stage.route(back, (destination,))]
        self.record(
            {
                "t": self.stage.now,
                "kind": "person_rerouted",
                "person": person.spec.name,
                "around": "robot",
            }
        )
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
        step = min(length, HUMAN.yield_lookahead)
        ahead = (person.x + dx / length * step, person.y + dy / length * step)
        return (
            segment_distance(robot, (person.x, person.y), ahead) < ROBOT_CLEARANCE
            and math.dist(ahead, robot) < here
        )

    def _claims(self, person: Person | None) -> list[tuple[Point, Point | None]]:
        """Where everyone present but `person` stands, and the spot each is walking to."""
        claims = []
        for name, other in self.people.items():
            if other is person or not other.present:
                continue
            playing = self._queues[name].playing
            claims.append(
                (
                    (other.x, other.y),
                    playing.presenting.planned_for if playing is not None else None,
                )
            )
        return claims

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
                self.record(
                    {
                        "t": now,
                        "kind": "cue_done",
                        "person": person.spec.name,
                        "cue": playing.cue_index,
                    }
                )
                self.finished_cues.append(playing.cue_index)
                queue.playing = None
                continue
            action = playing.actions[0]
            if math.isnan(playing.started):
                playing.started = now
                self._start(person, action, playing, now)
                self.record(
                    {
                        "t": now,
                        "kind": "action_started",
                        "person": person.spec.name,
                        "cue": playing.cue_index,
                        "action": _describe(action),
                    }
                )
            if not self._done(person, action, playing, now):
                return
            self._finish(person, action)
            self.record(
                {
                    "t": now,
                    "kind": "action_done",
                    "person": person.spec.name,
                    "cue": playing.cue_index,
                    "action": type(action).__name__,
                }
            )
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
        elif (
            isinstance(action, ShowPosture)
            and action.posture is not Posture.STANDING
            and action.duration is not None
            and not self._handed_over(person, action, playing)
            and not self._heard_since(person, playing.started)
        ):
            return [_AwaitSound(playing.started, action)]
        elif (
            isinstance(action, _AwaitSound)
            and not self._heard_since(person, action.since)
            and playing.asked_again < HUMAN.repeats
        ):
            playing.asked_again += 1
            self.record(
                {
                    "t": self.stage.now,
                    "kind": "asking_again",
                    "person": person.spec.name,
                    "cue": playing.cue_index,
                }
            )
            return [playing.approach or FaceRobot(), action.show]
        return []

    def _heard_since(self, person: Person, since: float) -> bool:
        """Whether the robot's request sound for `person` came at or after `since`."""
        return self._heard.get(person.spec.name, -math.inf) >= since

    def _start(self, person: Person, action: Step, playing: _Playing, now: float) -> None:
        person.activity = type(action).__name__
        if not person.present and isinstance(
            action, WalkTo | Approach | FaceRobot | ShowPosture | Stand | Receive
        ):
            # Someone who left (or was not there yet) comes back where they left the scene.
            person.set_present(True)
            self.record(
                {
                    "t": now,
                    "kind": "person_returned",
                    "person": person.spec.name,
                    "x": round(person.x, 4),
                    "y": round(person.y, 4),
                }
            )
        if isinstance(action, WalkTo):
            person.walk(self.stage.around_robot(person, action.points), action.speed)
        elif isinstance(action, Approach):
            playing.deadline = now + action.timeout
        elif isinstance(action, FaceRobot):
            person.face(self.stage.face_robot_yaw(person))
        elif isinstance(action, ShowPosture):
            person.stop()
            person.set_posture(action.posture)
            playing.holding = person.holding
            person.activity = f"showing {action.posture.value}"
            playing.seen = now
            if action.duration is not None:
                playing.deadline = now + action.duration
        elif isinstance(action, Stand):
            person.set_posture(Posture.STANDING)
        elif isinstance(action, Receive):
            person.stop()
            person.set_posture(Posture.STANDING)
            person.face(self.stage.face_robot_yaw(person))
            person.receiving = True
            person.activity = "waiting to be handed something"
            playing.received = len(person.received)
            playing.deadline = now + action.duration
        elif isinstance(action, Wait):
            playing.deadline = now + action.duration
        elif isinstance(action, _AwaitSound):
            person.activity = "listening for the robot"
            person.face(self.stage.face_robot_yaw(person))
            playing.deadline = now + HUMAN.patience
        elif isinstance(action, Leave):
            exit_point = action.exit or self._nearest_exit(person)
            person.walk(self.stage.around_robot(person, (exit_point,)), action.speed)
        elif isinstance(action, Appear):
            x, y = action.position or (person.x, person.y)
            person.teleport(x, y, person.yaw if action.yaw is None else action.yaw)
            person.set_present(True)

    def _handed_over(self, person: Person, action: ShowPosture, playing: _Playing) -> bool:
        """A person holding an object out (kneeling with it) stops once it has been taken."""
        return (
            action.posture is Posture.KNEELING_WITH_OBJECT
            and playing.holding is not None
            and person.holding is None
        )

    def _stepping_up(
        self, person: Person, action: ShowPosture, playing: _Playing, now: float
    ) -> bool:
        """Step up to the robot with the object held out when it has stayed near without
        taking it (`HUMAN.handover_patience`); True while walking there (standing; the posture is
        shown again on arrival, its time running on meanwhile)."""
        if playing.stepping_up:
            if person.moving:
                return True
            playing.stepping_up = False
            person.face(self.stage.face_robot_yaw(person))
            person.set_posture(action.posture)
            return False
        if (
            playing.stepped_up
            or action.posture is not Posture.KNEELING_WITH_OBJECT
            or person.holding is None
            or not self._heard_since(person, playing.started)
        ):
            return False
        rx, ry = self.robot_xy()
        gap = math.hypot(rx - person.x, ry - person.y)
        if gap > HUMAN.handover_near:
            playing.near_since = math.nan
            return False
        if math.isnan(playing.near_since):
            playing.near_since = now
        if (
            now - playing.near_since < HUMAN.handover_patience - 1e-9
            or gap <= HUMAN.handover_step + 0.1
        ):
            return False  # not yet, or already about as near as the step would bring them
        share = HUMAN.handover_step / gap
        spot = (rx + (person.x - rx) * share, ry + (person.y - ry) * share)
        if not self.stage.is_free(spot):
            return False
        playing.stepped_up = playing.stepping_up = True
        person.set_posture(Posture.STANDING)
        person.walk([spot], HUMAN.handover_speed)
        self.record(
            {
                "t": now,
                "kind": "stepping_up",
                "person": person.spec.name,
                "cue": playing.cue_index,
                "x": round(spot[0], 4),
                "y": round(spot[1], 4),
            }
        )
        return True

    def _passed_by(
        self, person: Person, action: ShowPosture, playing: _Playing, now: float
    ) -> bool:
        """Whether the robot, not having acknowledged the task posture, has had its camera
        off the person for `HUMAN.passed_by` seconds (recorded as `passed_by`)."""
        if (
            self.in_view is None
            or not self.scenario.listening
            or action.posture is Posture.STANDING
            or action.duration is None
            or self._heard_since(person, playing.started)
            or now >= playing.deadline - 1e-9
        ):
            return False  # (at the posture's end it is over anyway)
        if self.in_view(person.spec.name):
            playing.seen = now
            return False
        if now - playing.seen < HUMAN.passed_by - 1e-9:
            return False
        self.record(
            {"t": now, "kind": "passed_by", "person": person.spec.name, "cue": playing.cue_index}
        )
        return True

    def _done(self, person: Person, action: Step, playing: _Playing, now: float) -> bool:
        if isinstance(action, WalkTo | Leave | FaceRobot):
            return not person.moving
        if isinstance(action, Approach):
            if now >= playing.deadline:
                person.stop()
                return True
            return self.presenter.advance(person, action.distance, action.speed, playing.presenting)
        if isinstance(action, ShowPosture):
            if self._handed_over(person, action, playing):
                return True  # the robot took what they held out: nothing left to show
            if self._stepping_up(person, action, playing, now):
                return False
            if self._passed_by(person, action, playing, now):
                return True
            return now >= playing.deadline - 1e-9
        if isinstance(action, _AwaitSound) and self._heard_since(person, action.since):
            return True
        if isinstance(action, Receive):
            if len(person.received) > playing.received:
                return True
            if now >= playing.deadline - 1e-9:
                return True
            self.stage.facing_robot(person)  # keep turned to it as it comes
            return False
        if isinstance(action, Wait | _AwaitSound):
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


def _describe(item: object) -> str:
    if isinstance(item, ShowPosture):
        return f"ShowPosture({item.posture.value}, {item.duration})"
    return repr(item)

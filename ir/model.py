"""The IR's classes: the compiled program as a versioned, typed, immutable runtime graph.

Conventions, so that consumers need no unit logic of their own:
- Every quantity is in SI units as a plain float: metres, seconds, radians, metres/second.
- Parameterised declarations are instantiated by the compiler: `visit(target1)` is its own
  fusion instance with id ``"visit(target1)"``.  Networks are *templates*: a runtime expands
  each use of a network into its own node states, so two tasks that share a network do not
  share progress.
- A fusion primitive's BAC table is dense: ``weights[i]`` is the weight row for the
  applicability vector whose decimal value is ``i``, the *first* listed behavior being the
  most significant bit (as a binary number is written).  Section IV of King et al.
"""

from __future__ import annotations

from typing import Annotated, Literal

from bnet.ir.record import BY_KIND, Bounds, Record

# 2: scenario actions gained `receive`, triggers `task_requested`.  3: an `on` trigger waits
# for several events.  4: cues wait on what people perceive (the robot's sounds, the robot
# at a target, what it carries), and a scenario may describe its people by a `population`.
# A reader takes only its own version: an older bnet would otherwise fail on a newer file's
# trigger or population with a shape error.
SCHEMA_VERSION: Literal[4] = 4

# Fusion tables are compiled dense (2**n rows); past this many behaviors the table would
# stop being a table and become a memory problem.
MAX_FUSION_BEHAVIORS = 16

ValueType = Literal[
    "number", "bool", "length", "time", "angle", "speed",
    "target", "object", "color", "posture", "task", "user",
]  # fmt: skip
Priority = Literal["low", "medium", "high"]
PRIORITY_RANK: dict[str, int] = {"low": 0, "medium": 1, "high": 2}
LinkKind = Literal["ordering", "enabling", "permanent"]
QueueKey = Literal["priority", "fifo", "lifo"]


# ---------------------------------------------------------------------------- expressions


class Const(Record):
    """A literal, already converted to SI units."""

    kind: Literal["const"] = "const"
    type: ValueType
    value: float | bool


class Entity(Record):
    """A named thing of the world: a target, an object, a posture, a user."""

    kind: Literal["entity"] = "entity"
    type: ValueType
    name: str


class SensorRead(Record):
    """The current value of a runtime-provided sensor predicate, e.g. ``distance_to(target1)``."""

    kind: Literal["sensor"] = "sensor"
    type: ValueType
    name: str
    args: tuple[Expr, ...] = ()


class Compare(Record):
    """A comparison of two numbers of one type."""

    kind: Literal["compare"] = "compare"
    op: Literal["<", "<=", ">", ">=", "==", "!="]
    left: Expr
    right: Expr


class Arith(Record):
    """An arithmetic operation on two numbers."""

    kind: Literal["arith"] = "arith"
    type: ValueType
    op: Literal["+", "-", "*", "/"]
    left: Expr
    right: Expr


class Negate(Record):
    """A number's negation."""

    kind: Literal["neg"] = "neg"
    type: ValueType
    operand: Expr


class AllOf(Record):
    """Logical and of its operands."""

    kind: Literal["all"] = "all"
    operands: tuple[Expr, ...]


class AnyOf(Record):
    """Logical or of its operands."""

    kind: Literal["any"] = "any"
    operands: tuple[Expr, ...]


class Not(Record):
    """Logical negation of its operand."""

    kind: Literal["not"] = "not"
    operand: Expr


Expr = Annotated[
    Const | Entity | SensorRead | Compare | Arith | Negate | AllOf | AnyOf | Not, BY_KIND
]

TRUE = Const(type="bool", value=True)

# ---------------------------------------------------------------------------- signatures


class ParamSignature(Record):
    """One parameter of a motor schema; `default` when the source gives one."""

    name: str
    type: ValueType
    default: float | bool | str | None = None


class SchemaSignature(Record):
    """A runtime motor schema (behavior primitive implementation) and its parameters."""

    name: str
    params: tuple[ParamSignature, ...]


class SensorSignature(Record):
    """A sensor predicate the runtime must provide for this program to run."""

    name: str
    params: tuple[ValueType, ...]
    type: ValueType


# ---------------------------------------------------------------------------- behaviors


class Behavior(Record):
    """A behavior primitive instance: a schema, its arguments, and when it is applicable."""

    id: str
    schema: str
    params: dict[str, float | bool | str]
    precondition: Expr = TRUE


class Fusion(Record):
    """A fusion primitive instance (eq. 1): ordered behaviors, dense BAC table, goal."""

    id: str
    behaviors: tuple[str, ...]
    weights: tuple[tuple[float, ...], ...]
    goal: Expr


class MetabehaviorRef(Record):
    """What a network step runs: a fusion primitive or another network, by id."""

    kind: Literal["fusion", "network"]
    id: str


class Node(Record):
    """One step of a network: a use of a fusion primitive or of another network."""

    index: int
    label: str
    metabehavior: MetabehaviorRef


class Link(Record):
    """A precondition-postcondition dependency: `target` depends on `source`'s goal.

    ordering: source's goal was achieved at some time before; enabling: it holds when
    target starts; permanent: it holds for as long as target runs.
    """

    source: int
    target: int
    kind: LinkKind


class Network(Record):
    """A behavior network template.  Its goal is its explicit `goal` if given, otherwise
    that every node no other node depends on (a sink) has achieved its goal."""

    id: str
    nodes: tuple[Node, ...]
    links: tuple[Link, ...]
    goal: Expr | None = None


class Task(Record):
    """A task the robot can be asked for: its network, its priority, whether it is T0."""

    id: str
    title: str
    priority: Priority
    network: str
    idle: bool = False


# ---------------------------------------------------------------------------- people


class Color(Record):
    """An RGB color, each channel 0 to 255."""

    r: Annotated[int, Bounds(ge=0, le=255)]
    g: Annotated[int, Bounds(ge=0, le=255)]
    b: Annotated[int, Bounds(ge=0, le=255)]


class Clothing(Record):
    """The vertical color parts the posture detector models, top to bottom."""

    hair: Color
    skin: Color
    shirt: Color
    trousers: Color
    shoes: Color


class PostureBinding(Record):
    """A user showing `posture` requests `task`."""

    posture: str
    task: str


class User(Record):
    """A person whose postures request tasks, and what they wear."""

    name: str
    title: str
    clothing: Clothing
    requests: tuple[PostureBinding, ...]


class Interaction(Record):
    """The timing rules of section VI.B."""

    attention_posture: str = "standing"
    request_after: float = 2.0
    ignore_requester: float = 30.0
    ignore_passerby: float = 20.0
    attention_timeout: float = 5.0
    approach_distance: float = 1.2


class QueuePolicy(Record):
    """Queue ordering keys, most significant first: ("priority", "lifo") serves the highest
    priority first and, among equals, the latest request first."""

    keys: tuple[QueueKey, ...] = ("priority", "fifo")


# ---------------------------------------------------------------------------- worlds


class Point(Record):
    """A point on the floor, in metres."""

    x: float
    y: float


class Rect(Record):
    """An axis-aligned rectangle on the floor."""

    min: Point
    max: Point


class Wall(Record):
    """A wall from `start` to `end`."""

    start: Point
    end: Point
    thickness: float
    height: float


class Box(Record):
    """A box standing on the floor, `yaw` turned about its center."""

    name: str
    center: Point
    size: Point
    height: float
    yaw: float = 0.0
    color: Color


class Cylinder(Record):
    """A cylinder standing on the floor."""

    name: str
    center: Point
    radius: float
    height: float
    color: Color


class TargetPlacement(Record):
    """Where a declared target stands in a world."""

    name: str
    position: Point
    color: Color


class ObjectPlacement(Record):
    """An object to carry; `held_by` names the person holding it at the start."""

    name: str
    position: Point
    color: Color
    size: float
    held_by: str | None = None


class Place(Record):
    """A named point of a world that scenarios can walk to."""

    name: str
    position: Point


class RobotStart(Record):
    """Where the robot starts, facing `heading`."""

    position: Point
    heading: float


class PersonPlacement(Record):
    """A person in a world; `user` names the program's user they are, if any."""

    name: str
    position: Point
    heading: float
    user: str | None
    clothing: Clothing


class World(Record):
    """Everything the simulator builds: bounds, obstacles, targets, objects, people."""

    name: str
    bounds: Rect
    walls: tuple[Wall, ...]
    boxes: tuple[Box, ...]
    cylinders: tuple[Cylinder, ...]
    targets: tuple[TargetPlacement, ...]
    objects: tuple[ObjectPlacement, ...]
    places: tuple[Place, ...]
    robot: RobotStart
    people: tuple[PersonPlacement, ...]
    exits: tuple[Point, ...] = ()
    """Where people who leave walk to (the nearest one); without any, back to their start."""


# ---------------------------------------------------------------------------- scenarios


class AtTime(Record):
    """Fires at simulated time `time`."""

    kind: Literal["at"] = "at"
    time: float


class Sound(Record):
    """The robot playing `sound` for `user`: "request_received" (it took their request),
    "calling" (it needs them for a step and does not see them) or "task_done" (it completed
    a task they asked for)."""

    kind: Literal["sound"] = "sound"
    sound: Literal["request_received", "calling", "task_done"]
    user: str


class RobotAt(Record):
    """The robot at `target`: within reach of its marker (robots.scenario.REACH_DISTANCE)."""

    kind: Literal["at"] = "at"
    target: str


class Carries(Record):
    """The robot taking hold of `object` in its gripper."""

    kind: Literal["carries"] = "carries"
    object: str


PerceivedEvent = Annotated[Sound | RobotAt | Carries, BY_KIND]
"""Something a person perceives of the robot: what it sounds, where it is, what it holds."""


class OnEvent(Record):
    """Fires `delay` seconds after people have perceived every one of `events`, counted from
    the last of them; only what happens once the cue before it in the scenario has fired
    counts."""

    kind: Literal["on"] = "on"
    events: Annotated[tuple[PerceivedEvent, ...], Bounds(min_length=1)]
    delay: float = 0.0


Trigger = Annotated[AtTime | OnEvent, BY_KIND]


class WalkTo(Record):
    """Walk to `to` (the point of the place named `place`, if one was named)."""

    kind: Literal["walk"] = "walk"
    to: Point
    place: str | None = None


class Approach(Record):
    """Walk toward the robot until within `distance` of it."""

    kind: Literal["approach"] = "approach"
    distance: float


class FaceRobot(Record):
    """Turn to face the robot."""

    kind: Literal["face"] = "face"


class Show(Record):
    """Show `posture` to the robot for `duration` seconds."""

    kind: Literal["show"] = "show"
    posture: str
    duration: float


class Receive(Record):
    """Stand facing the robot, ready to take what it lets go of, for at most `duration`."""

    kind: Literal["receive"] = "receive"
    duration: float


class Wait(Record):
    """Stand still for `duration` seconds."""

    kind: Literal["wait"] = "wait"
    duration: float


class Leave(Record):
    """Walk out of the robot's way, to `to` or to where the person entered."""

    kind: Literal["leave"] = "leave"
    to: Point | None = None


class Enter(Record):
    """Appear at `at`."""

    kind: Literal["enter"] = "enter"
    at: Point


Action = Annotated[WalkTo | Approach | FaceRobot | Show | Receive | Wait | Leave | Enter, BY_KIND]


class Cue(Record):
    """What `person` does, in order, once `trigger` fires."""

    trigger: Trigger
    person: str
    actions: tuple[Action, ...]


class ExpectedRow(Record):
    """One row of a Table IV/V-style expectation.

    event "start": the robot starts with `current` (T0); "request": `user` shows `posture`,
    which requests `request`, and the robot does `action` ("switch" or "continue");
    "finish"/"fail": task `task` ends and the robot switches to `current`.
    """

    event: Literal["start", "request", "finish", "fail"]
    user: str | None = None
    posture: str | None = None
    request: str | None = None
    action: Literal["switch", "continue"] | None = None
    task: str | None = None
    current: str
    queue: tuple[str, ...]


class Asks(Record):
    """`person` (a user) asks for one of their tasks at random times, `every` seconds apart on
    average (exponential gaps): walks up to about `distance` in front of the robot, shows one
    of their task postures, drawn at random, for `hold` seconds, and goes away again."""

    kind: Literal["asks"] = "asks"
    person: str
    every: float
    hold: float
    distance: float


class Passes(Record):
    """`person` crosses the scene at random times, `every` seconds apart on average: in by one
    exit, through random free points, out by another.  Someone the robot does not know."""

    kind: Literal["passes"] = "passes"
    person: str
    every: float


class Stands(Record):
    """`person` comes to stand about `distance` in front of the robot at random times, `every`
    seconds apart on average, for `duration` seconds, asking nothing."""

    kind: Literal["stands"] = "stands"
    person: str
    every: float
    duration: float
    distance: float


Habit = Annotated[Asks | Passes | Stands, BY_KIND]


class Population(Record):
    """People described by their habits instead of cue by cue (free timing): the simulator
    draws their actions from the run's seed."""

    habits: Annotated[tuple[Habit, ...], Bounds(min_length=1)]


class Scenario(Record):
    """A run of the program: a world, the people's cues, the rows expected of it; or, with a
    `population`, people on their own timing, and no rows (such a run is judged)."""

    name: str
    title: str
    world: str
    queue: QueuePolicy
    duration: float | None
    cues: tuple[Cue, ...]
    expected: tuple[ExpectedRow, ...]
    population: Population | None = None


# ---------------------------------------------------------------------------- program


class Program(Record):
    """A whole compiled program: the file `bnet compile` writes and `bnet run` reads."""

    schema_version: Literal[4] = SCHEMA_VERSION
    source: str
    source_sha256: str
    schemas: tuple[SchemaSignature, ...]
    sensors: tuple[SensorSignature, ...]
    postures: tuple[str, ...]
    targets: tuple[str, ...]
    behaviors: tuple[Behavior, ...]
    fusions: tuple[Fusion, ...]
    networks: tuple[Network, ...]
    tasks: tuple[Task, ...]
    users: tuple[User, ...]
    interaction: Interaction
    queue: QueuePolicy
    worlds: tuple[World, ...]
    scenarios: tuple[Scenario, ...]
    default_scenario: str | None

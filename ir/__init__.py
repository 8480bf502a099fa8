"""The compiled program: a versioned, typed, immutable runtime graph.

This module is the contract between the compiler and everything that executes a program
(the runtime, the simulator wiring, reports).  It imports nothing from the rest of bnet.

Conventions, so that consumers need no unit logic of their own:
- Every quantity is in SI units as a plain float: metres, seconds, radians, metres/second.
- Parameterised declarations are instantiated by the compiler: `visit(target1)` is its own
  fusion instance with id ``"visit(target1)"``.  Networks are *templates*: a runtime expands
  each use of a network into its own node states, so two tasks that share a network do not
  share progress.
- A fusion primitive's BAC table is dense: ``weights[i]`` is the weight row for the
  applicability vector whose decimal value is ``i``, the *first* listed behavior being the
  most significant bit (as a binary number is written).  Section IV of King et al.
- Dumping with `dump_json` gives the same bytes for the same program.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

# 2: scenario actions gained `receive`, triggers `task_requested`.  3: an `on` trigger waits
# for several events.  A reader takes only its own version: an older bnet would otherwise fail
# on a newer file's trigger with a shape error.
SCHEMA_VERSION = 3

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


class IRModel(BaseModel):
    # defer_build: `bnet lint` builds only the few models it instantiates, not all of them.
    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)


# ---------------------------------------------------------------------------- expressions


class Const(IRModel):
    """A literal, already converted to SI units."""

    kind: Literal["const"] = "const"
    type: ValueType
    value: float | bool


class Entity(IRModel):
    """A named thing of the world: a target, an object, a posture, a user."""

    kind: Literal["entity"] = "entity"
    type: ValueType
    name: str


class SensorRead(IRModel):
    """The current value of a runtime-provided sensor predicate, e.g. ``distance_to(target1)``."""

    kind: Literal["sensor"] = "sensor"
    type: ValueType
    name: str
    args: tuple[Expr, ...] = ()


class Compare(IRModel):
    kind: Literal["compare"] = "compare"
    op: Literal["<", "<=", ">", ">=", "==", "!="]
    left: Expr
    right: Expr


class Arith(IRModel):
    kind: Literal["arith"] = "arith"
    type: ValueType
    op: Literal["+", "-", "*", "/"]
    left: Expr
    right: Expr


class Negate(IRModel):
    kind: Literal["neg"] = "neg"
    type: ValueType
    operand: Expr


class AllOf(IRModel):
    """Logical and of its operands."""

    kind: Literal["all"] = "all"
    operands: tuple[Expr, ...]


class AnyOf(IRModel):
    """Logical or of its operands."""

    kind: Literal["any"] = "any"
    operands: tuple[Expr, ...]


class Not(IRModel):
    kind: Literal["not"] = "not"
    operand: Expr


Expr = Annotated[
    Const | Entity | SensorRead | Compare | Arith | Negate | AllOf | AnyOf | Not,
    Field(discriminator="kind"),
]

TRUE = Const(type="bool", value=True)

# ---------------------------------------------------------------------------- signatures


class ParamSignature(IRModel):
    name: str
    type: ValueType
    default: float | bool | str | None = None


class SchemaSignature(IRModel):
    """A runtime motor schema (behavior primitive implementation) and its parameters."""

    name: str
    params: tuple[ParamSignature, ...]


class SensorSignature(IRModel):
    """A sensor predicate the runtime must provide for this program to run."""

    name: str
    params: tuple[ValueType, ...]
    type: ValueType


# ---------------------------------------------------------------------------- behaviors


class Behavior(IRModel):
    """A behavior primitive instance: a schema, its arguments, and when it is applicable."""

    id: str
    schema_name: str = Field(alias="schema")
    params: dict[str, float | bool | str]
    precondition: Expr = TRUE

    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True, defer_build=True)


class Fusion(IRModel):
    """A fusion primitive instance (eq. 1): ordered behaviors, dense BAC table, goal."""

    id: str
    behaviors: tuple[str, ...]
    weights: tuple[tuple[float, ...], ...]
    goal: Expr


class MetabehaviorRef(IRModel):
    kind: Literal["fusion", "network"]
    id: str


class Node(IRModel):
    """One step of a network: a use of a fusion primitive or of another network."""

    index: int
    label: str
    metabehavior: MetabehaviorRef


class Link(IRModel):
    """A precondition-postcondition dependency: `target` depends on `source`'s goal.

    ordering: source's goal was achieved at some time before; enabling: it holds when
    target starts; permanent: it holds for as long as target runs.
    """

    source: int
    target: int
    kind: LinkKind


class Network(IRModel):
    """A behavior network template.  Its goal is its explicit `goal` if given, otherwise
    that every node no other node depends on (a sink) has achieved its goal."""

    id: str
    nodes: tuple[Node, ...]
    links: tuple[Link, ...]
    goal: Expr | None = None


class Task(IRModel):
    id: str
    title: str
    priority: Priority
    network: str
    idle: bool = False


# ---------------------------------------------------------------------------- people


class Color(IRModel):
    r: int = Field(ge=0, le=255)
    g: int = Field(ge=0, le=255)
    b: int = Field(ge=0, le=255)


class Clothing(IRModel):
    """The vertical color parts the posture detector models, top to bottom."""

    hair: Color
    skin: Color
    shirt: Color
    trousers: Color
    shoes: Color


class PostureBinding(IRModel):
    posture: str
    task: str


class User(IRModel):
    name: str
    title: str
    clothing: Clothing
    requests: tuple[PostureBinding, ...]


class Interaction(IRModel):
    """The timing rules of section VI.B."""

    attention_posture: str = "standing"
    request_after: float = 2.0
    ignore_requester: float = 30.0
    ignore_passerby: float = 20.0
    attention_timeout: float = 5.0
    approach_distance: float = 1.2


class QueuePolicy(IRModel):
    """Queue ordering keys, most significant first: ("priority", "lifo") serves the highest
    priority first and, among equals, the latest request first."""

    keys: tuple[QueueKey, ...] = ("priority", "fifo")


# ---------------------------------------------------------------------------- worlds


class Point(IRModel):
    x: float
    y: float


class Rect(IRModel):
    min: Point
    max: Point


class Wall(IRModel):
    start: Point
    end: Point
    thickness: float
    height: float


class Box(IRModel):
    name: str
    center: Point
    size: Point
    height: float
    yaw: float = 0.0
    color: Color


class Cylinder(IRModel):
    name: str
    center: Point
    radius: float
    height: float
    color: Color


class TargetPlacement(IRModel):
    name: str
    position: Point
    color: Color


class ObjectPlacement(IRModel):
    """An object to carry; `held_by` names the person holding it at the start."""

    name: str
    position: Point
    color: Color
    size: float
    held_by: str | None = None


class Place(IRModel):
    name: str
    position: Point


class RobotStart(IRModel):
    position: Point
    heading: float


class PersonPlacement(IRModel):
    name: str
    position: Point
    heading: float
    user: str | None
    clothing: Clothing


class World(IRModel):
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


class AtTime(IRModel):
    kind: Literal["at"] = "at"
    time: float


class TaskEvent(IRModel):
    """The robot reporting `event` for `task` (and `step`, for `step_achieved`)."""

    event: Literal["task_requested", "task_started", "task_completed", "step_achieved"]
    task: str
    step: int | None = None


class OnEvent(IRModel):
    """Fires `delay` seconds after the robot has reported every one of `events`, counted from
    the last of them to happen (each counts from its first report)."""

    kind: Literal["on"] = "on"
    events: tuple[TaskEvent, ...] = Field(min_length=1)
    delay: float = 0.0


Trigger = Annotated[AtTime | OnEvent, Field(discriminator="kind")]


class WalkTo(IRModel):
    kind: Literal["walk"] = "walk"
    to: Point
    place: str | None = None


class Approach(IRModel):
    """Walk toward the robot until within `distance` of it."""

    kind: Literal["approach"] = "approach"
    distance: float


class FaceRobot(IRModel):
    kind: Literal["face"] = "face"


class Show(IRModel):
    kind: Literal["show"] = "show"
    posture: str
    duration: float


class Receive(IRModel):
    """Stand facing the robot, ready to take what it lets go of, for at most `duration`."""

    kind: Literal["receive"] = "receive"
    duration: float


class Wait(IRModel):
    kind: Literal["wait"] = "wait"
    duration: float


class Leave(IRModel):
    """Walk out of the robot's way, to `to` or to where the person entered."""

    kind: Literal["leave"] = "leave"
    to: Point | None = None


class Enter(IRModel):
    kind: Literal["enter"] = "enter"
    at: Point


Action = Annotated[
    WalkTo | Approach | FaceRobot | Show | Receive | Wait | Leave | Enter,
    Field(discriminator="kind"),
]


class Cue(IRModel):
    trigger: Trigger
    person: str
    actions: tuple[Action, ...]


class ExpectedRow(IRModel):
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


class Scenario(IRModel):
    name: str
    title: str
    world: str
    queue: QueuePolicy
    duration: float | None
    cues: tuple[Cue, ...]
    expected: tuple[ExpectedRow, ...]


# ---------------------------------------------------------------------------- program


class Program(IRModel):
    schema_version: Literal[3] = SCHEMA_VERSION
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


# ---------------------------------------------------------------------------- serialisation


class IRVersionError(ValueError):
    """The file is an IR of another schema version, or not an IR at all."""


def dump_json(program: Program) -> str:
    """The IR as JSON text: same program, same bytes (key order is the models' field order)."""
    return program.model_dump_json(indent=2, by_alias=True) + "\n"


def json_schema() -> str:
    return json.dumps(Program.model_json_schema(by_alias=True), indent=2) + "\n"


def parse_json(text: str, *, source: str = "<ir>") -> Program:
    """Read an IR document, checking its schema version before its shape.

    Raises IRVersionError with a message naming `source` for a foreign version or a document
    that is not an IR, and ValueError (from pydantic) for a malformed one of this version.
    """
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise IRVersionError(
            f"{source}: not a bnet IR file (invalid JSON at line {error.lineno}, "
            f"column {error.colno}: {error.msg})"
        ) from None
    if not isinstance(document, dict) or "schema_version" not in document:
        raise IRVersionError(f"{source}: not a bnet IR file (no schema_version field)")
    version = document["schema_version"]
    if version != SCHEMA_VERSION:
        raise IRVersionError(
            f"{source}: IR schema version {version!r}, but this bnet reads version "
            f"{SCHEMA_VERSION}; recompile the .bnet file with this bnet"
        )
    try:
        return Program.model_validate(document)
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(part) for part in first["loc"])
        raise IRVersionError(
            f"{source}: malformed IR ({error.error_count()} problems; first at {where}: "
            f"{first['msg']})"
        ) from None


def load(path: str | Path) -> Program:
    path = Path(path)
    return parse_json(path.read_text(encoding="utf-8"), source=str(path))

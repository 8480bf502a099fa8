"""The syntax tree of a .bnet file: plain immutable records, each with its source span.

Named tuples rather than frozen dataclasses: a parse builds one per construct and token, and a
named tuple costs a third as much to define and half as much to build.  Compare nodes by
identity or by their fields, never with ==, which compares plain tuples.

The tree says what was written, not whether it makes sense; the compiler's passes decide
that.  Every node that a diagnostic may point at carries a `Span`.
"""

from __future__ import annotations

from typing import NamedTuple


class Span(NamedTuple):
    """1-based line and column of the first character, and of the one after the last.

    A named tuple rather than a frozen dataclass: the parser makes one per token, and a
    frozen dataclass costs four times as much to build."""

    line: int
    column: int
    end_line: int
    end_column: int

    def merge(self, other: Span) -> Span:
        return Span(self.line, self.column, other.end_line, other.end_column)


NO_SPAN = Span(1, 1, 1, 1)


class Name(NamedTuple):
    text: str
    span: Span


# ---------------------------------------------------------------------------- expressions


class Number(NamedTuple):
    value: float
    span: Span


class Quantity(NamedTuple):
    """A number with a unit of measure, e.g. ``0.8 m``."""

    value: float
    unit: str
    span: Span


class String(NamedTuple):
    value: str
    span: Span


class Bool(NamedTuple):
    value: bool
    span: Span


class Ref(NamedTuple):
    """A possibly qualified name, e.g. ``holding`` or ``std.holding``."""

    parts: tuple[Name, ...]
    span: Span

    @property
    def text(self) -> str:
        return ".".join(part.text for part in self.parts)


class Arg(NamedTuple):
    name: Name | None
    value: Expr
    span: Span


class Call(NamedTuple):
    callee: Ref
    args: tuple[Arg, ...]
    span: Span
    depth: int = 1  # operators and calls nested in this one, itself included


class Unary(NamedTuple):
    op: str  # "-" or "not"
    operand: Expr
    span: Span
    depth: int = 1


class Binary(NamedTuple):
    """Arithmetic (+ - * /), comparison (< <= > >= == !=) or logic (and, or)."""

    op: str
    left: Expr
    right: Expr
    span: Span
    depth: int = 1


class Point(NamedTuple):
    x: Expr
    y: Expr
    span: Span


class Prop(NamedTuple):
    name: Name
    value: Value
    span: Span


class Props(NamedTuple):
    items: tuple[Prop, ...]
    span: Span


class ListValue(NamedTuple):
    items: tuple[Value, ...]
    span: Span


Expr = Number | Quantity | String | Bool | Ref | Call | Unary | Binary
Value = Expr | Point | Props | ListValue


# ---------------------------------------------------------------------------- declarations


class Param(NamedTuple):
    name: Name
    type: Name
    default: Expr | None
    span: Span


class ImportModule(NamedTuple):
    module: String | Name
    alias: Name | None
    span: Span


class ImportNames(NamedTuple):
    module: String | Name
    names: tuple[Name, ...]
    span: Span


class SchemaDecl(NamedTuple):
    name: Name
    params: tuple[Param, ...]
    span: Span


class SensorDecl(NamedTuple):
    name: Name
    params: tuple[Param, ...]
    result_type: Name
    span: Span


class PredicateDecl(NamedTuple):
    name: Name
    params: tuple[Param, ...]
    body: Expr
    span: Span


class PostureDecl(NamedTuple):
    names: tuple[Name, ...]
    span: Span


class TargetDecl(NamedTuple):
    names: tuple[Name, ...]
    span: Span


class BehaviorDecl(NamedTuple):
    name: Name
    params: tuple[Param, ...]
    call: Call
    when: Expr | None
    span: Span


Use = Call | Ref  # a use of a behavior or metabehavior, with or without arguments


class WeightRow(NamedTuple):
    """One BAC table row; `pattern` is None for the default row."""

    pattern: str | None
    pattern_span: Span
    weights: tuple[Number, ...]
    span: Span


class Uses(NamedTuple):
    items: tuple[Use, ...]
    span: Span


class Weights(NamedTuple):
    rows: tuple[WeightRow, ...]
    span: Span


class Goal(NamedTuple):
    condition: Expr
    span: Span


class FusionDecl(NamedTuple):
    name: Name
    params: tuple[Param, ...]
    sections: tuple[Uses | Weights | Goal, ...]
    span: Span


class NodeDecl(NamedTuple):
    label: Name
    use: Use
    span: Span


class LinkToken(NamedTuple):
    arrow: str  # "->", "=>" or "==>"
    span: Span


class Chain(NamedTuple):
    """`a -> b => c`: len(links) == len(steps) - 1."""

    steps: tuple[Use, ...]
    links: tuple[LinkToken, ...]
    span: Span


class PriorityItem(NamedTuple):
    level: Name
    span: Span


class IdleItem(NamedTuple):
    span: Span


NetworkItem = NodeDecl | Chain | Goal


class NetworkDecl(NamedTuple):
    name: Name
    params: tuple[Param, ...]
    items: tuple[NetworkItem, ...]
    span: Span


class TaskDecl(NamedTuple):
    name: Name
    title: String | None
    items: tuple[NetworkItem | PriorityItem | IdleItem, ...]
    span: Span


class ClothingItem(NamedTuple):
    props: Props
    span: Span


class Binding(NamedTuple):
    posture: Name
    arrow: LinkToken
    task: Name
    span: Span


class UserDecl(NamedTuple):
    name: Name
    title: String | None
    items: tuple[ClothingItem | Binding, ...]
    span: Span


class InteractionDecl(NamedTuple):
    props: Props
    span: Span


class QueueDecl(NamedTuple):
    keys: tuple[Name, ...]
    span: Span


class WorldElement(NamedTuple):
    kind: Name
    name: Name | None
    at: Point
    to: Point | None
    props: Props | None
    span: Span


class WorldDecl(NamedTuple):
    name: Name
    elements: tuple[WorldElement, ...]
    span: Span


# ---------------------------------------------------------------------------- scenarios


class AtTime(NamedTuple):
    time: Expr
    span: Span


class CueEvent(NamedTuple):
    """`robot beeps for user1`: who does it, the verb, whether `for` was written, what it
    concerns (a user, a target, an object) and a stray number (`T3 step 2`, refused)."""

    subject: Name
    verb: Name
    has_for: bool
    object: Name | None
    number: Number | None
    span: Span


class OnEvent(NamedTuple):
    """`on robot at target2 and robot beeps for user1 + 5 s`: the events, all of which
    must have happened, and an optional delay after the last of them."""

    events: tuple[CueEvent, ...]
    delay: Expr | None
    span: Span


class ActionArg(NamedTuple):
    preposition: Name
    value: Expr | Point
    span: Span


class Action(NamedTuple):
    verb: Name
    object: Point | Ref | Quantity | None
    args: tuple[ActionArg, ...]
    span: Span


class Cue(NamedTuple):
    trigger: AtTime | OnEvent
    person: Name
    actions: tuple[Action, ...]
    span: Span


class ExpectRow(NamedTuple):
    """`user1 kneeling requests T1: switch -> T1 [T0]` or `finish T1 -> T0 []`."""

    words: tuple[Name, ...]  # ("start",), ("finish", T1), or (user, posture)
    request: Name | None
    action: Name | None
    arrow: LinkToken
    current: Name
    queue: tuple[Name, ...]
    span: Span


class ScenarioWorld(NamedTuple):
    world: Name
    span: Span


class ScenarioQueue(NamedTuple):
    keys: tuple[Name, ...]
    span: Span


class ScenarioDuration(NamedTuple):
    duration: Expr
    span: Span


class Expect(NamedTuple):
    rows: tuple[ExpectRow, ...]
    span: Span


class Habit(NamedTuple):
    """`user1 asks every 6 min for 10 s within 3 m`: who, what they do, how often on
    average, and the verb's arguments."""

    person: Name
    verb: Name
    every: Expr
    args: tuple[ActionArg, ...]
    span: Span


class Population(NamedTuple):
    """`population { ... }`: people described by their habits instead of by cues."""

    habits: tuple[Habit, ...]
    span: Span


class ScenarioDecl(NamedTuple):
    name: Name
    title: String | None
    items: tuple[ScenarioWorld | ScenarioQueue | ScenarioDuration | Cue | Expect | Population, ...]
    span: Span


Declaration = (
    SchemaDecl | SensorDecl | PredicateDecl | PostureDecl | TargetDecl | BehaviorDecl
    | FusionDecl | NetworkDecl | TaskDecl | UserDecl | InteractionDecl | QueueDecl
    | WorldDecl | ScenarioDecl
)  # fmt: skip
Item = ImportModule | ImportNames | Declaration


class Module(NamedTuple):
    path: str
    source: str
    items: tuple[Item, ...] = ()

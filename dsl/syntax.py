"""The syntax tree of a .bnet file: plain immutable records, each with its source span.

The tree says what was written, not whether it makes sense; the compiler's passes decide
that.  Every node that a diagnostic may point at carries a `Span`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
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


@dataclass(frozen=True)
class Name:
    text: str
    span: Span


# ---------------------------------------------------------------------------- expressions


@dataclass(frozen=True)
class Number:
    value: float
    span: Span


@dataclass(frozen=True)
class Quantity:
    """A number with a unit of measure, e.g. ``0.8 m``."""

    value: float
    unit: str
    span: Span


@dataclass(frozen=True)
class String:
    value: str
    span: Span


@dataclass(frozen=True)
class Bool:
    value: bool
    span: Span


@dataclass(frozen=True)
class Ref:
    """A possibly qualified name, e.g. ``holding`` or ``std.holding``."""

    parts: tuple[Name, ...]
    span: Span

    @property
    def text(self) -> str:
        return ".".join(part.text for part in self.parts)


@dataclass(frozen=True)
class Arg:
    name: Name | None
    value: Expr
    span: Span


@dataclass(frozen=True)
class Call:
    callee: Ref
    args: tuple[Arg, ...]
    span: Span
    depth: int = field(default=1, compare=False, repr=False)  # operators and calls, nested


@dataclass(frozen=True)
class Unary:
    op: str  # "-" or "not"
    operand: Expr
    span: Span
    depth: int = field(default=1, compare=False, repr=False)


@dataclass(frozen=True)
class Binary:
    """Arithmetic (+ - * /), comparison (< <= > >= == !=) or logic (and, or)."""

    op: str
    left: Expr
    right: Expr
    span: Span
    depth: int = field(default=1, compare=False, repr=False)


@dataclass(frozen=True)
class Point:
    x: Expr
    y: Expr
    span: Span


@dataclass(frozen=True)
class Prop:
    name: Name
    value: Value
    span: Span


@dataclass(frozen=True)
class Props:
    items: tuple[Prop, ...]
    span: Span


@dataclass(frozen=True)
class ListValue:
    items: tuple[Value, ...]
    span: Span


Expr = Number | Quantity | String | Bool | Ref | Call | Unary | Binary
Value = Expr | Point | Props | ListValue


# ---------------------------------------------------------------------------- declarations


@dataclass(frozen=True)
class Param:
    name: Name
    type: Name
    default: Expr | None
    span: Span


@dataclass(frozen=True)
class ImportModule:
    module: String | Name
    alias: Name | None
    span: Span


@dataclass(frozen=True)
class ImportNames:
    module: String | Name
    names: tuple[Name, ...]
    span: Span


@dataclass(frozen=True)
class SchemaDecl:
    name: Name
    params: tuple[Param, ...]
    span: Span


@dataclass(frozen=True)
class SensorDecl:
    name: Name
    params: tuple[Param, ...]
    result_type: Name
    span: Span


@dataclass(frozen=True)
class PredicateDecl:
    name: Name
    params: tuple[Param, ...]
    body: Expr
    span: Span


@dataclass(frozen=True)
class PostureDecl:
    names: tuple[Name, ...]
    span: Span


@dataclass(frozen=True)
class TargetDecl:
    names: tuple[Name, ...]
    span: Span


@dataclass(frozen=True)
class BehaviorDecl:
    name: Name
    params: tuple[Param, ...]
    call: Call
    when: Expr | None
    span: Span


Use = Call | Ref  # a use of a behavior or metabehavior, with or without arguments


@dataclass(frozen=True)
class WeightRow:
    """One BAC table row; `pattern` is None for the default row."""

    pattern: str | None
    pattern_span: Span
    weights: tuple[Number, ...]
    span: Span


@dataclass(frozen=True)
class Uses:
    items: tuple[Use, ...]
    span: Span


@dataclass(frozen=True)
class Weights:
    rows: tuple[WeightRow, ...]
    span: Span


@dataclass(frozen=True)
class Goal:
    condition: Expr
    span: Span


@dataclass(frozen=True)
class FusionDecl:
    name: Name
    params: tuple[Param, ...]
    sections: tuple[Uses | Weights | Goal, ...]
    span: Span


@dataclass(frozen=True)
class NodeDecl:
    label: Name
    use: Use
    span: Span


@dataclass(frozen=True)
class LinkToken:
    arrow: str  # "->", "=>" or "==>"
    span: Span


@dataclass(frozen=True)
class Chain:
    """`a -> b => c`: len(links) == len(steps) - 1."""

    steps: tuple[Use, ...]
    links: tuple[LinkToken, ...]
    span: Span


@dataclass(frozen=True)
class PriorityItem:
    level: Name
    span: Span


@dataclass(frozen=True)
class IdleItem:
    span: Span


NetworkItem = NodeDecl | Chain | Goal


@dataclass(frozen=True)
class NetworkDecl:
    name: Name
    params: tuple[Param, ...]
    items: tuple[NetworkItem, ...]
    span: Span


@dataclass(frozen=True)
class TaskDecl:
    name: Name
    title: String | None
    items: tuple[NetworkItem | PriorityItem | IdleItem, ...]
    span: Span


@dataclass(frozen=True)
class ClothingItem:
    props: Props
    span: Span


@dataclass(frozen=True)
class Binding:
    posture: Name
    arrow: LinkToken
    task: Name
    span: Span


@dataclass(frozen=True)
class UserDecl:
    name: Name
    title: String | None
    items: tuple[ClothingItem | Binding, ...]
    span: Span


@dataclass(frozen=True)
class InteractionDecl:
    props: Props
    span: Span


@dataclass(frozen=True)
class QueueDecl:
    keys: tuple[Name, ...]
    span: Span


@dataclass(frozen=True)
class WorldElement:
    kind: Name
    name: Name | None
    at: Point
    to: Point | None
    props: Props | None
    span: Span


@dataclass(frozen=True)
class WorldDecl:
    name: Name
    elements: tuple[WorldElement, ...]
    span: Span


# ---------------------------------------------------------------------------- scenarios


@dataclass(frozen=True)
class AtTime:
    time: Expr
    span: Span


@dataclass(frozen=True)
class OnEvent:
    """`on T3 step 2 + 5 s`: task, event word, optional step number, optional delay."""

    task: Name
    event: Name
    step: Number | None
    delay: Expr | None
    span: Span


@dataclass(frozen=True)
class ActionArg:
    preposition: Name
    value: Expr | Point
    span: Span


@dataclass(frozen=True)
class Action:
    verb: Name
    object: Point | Ref | Quantity | None
    args: tuple[ActionArg, ...]
    span: Span


@dataclass(frozen=True)
class Cue:
    trigger: AtTime | OnEvent
    person: Name
    actions: tuple[Action, ...]
    span: Span


@dataclass(frozen=True)
class ExpectRow:
    """`user1 kneeling requests T1: switch -> T1 [T0]` or `finish T1 -> T0 []`."""

    words: tuple[Name, ...]  # ("start",), ("finish", T1), or (user, posture)
    request: Name | None
    action: Name | None
    arrow: LinkToken
    current: Name
    queue: tuple[Name, ...]
    span: Span


@dataclass(frozen=True)
class ScenarioWorld:
    world: Name
    span: Span


@dataclass(frozen=True)
class ScenarioQueue:
    keys: tuple[Name, ...]
    span: Span


@dataclass(frozen=True)
class ScenarioDuration:
    duration: Expr
    span: Span


@dataclass(frozen=True)
class Expect:
    rows: tuple[ExpectRow, ...]
    span: Span


@dataclass(frozen=True)
class ScenarioDecl:
    name: Name
    title: String | None
    items: tuple[ScenarioWorld | ScenarioQueue | ScenarioDuration | Cue | Expect, ...]
    span: Span


Declaration = (
    SchemaDecl | SensorDecl | PredicateDecl | PostureDecl | TargetDecl | BehaviorDecl
    | FusionDecl | NetworkDecl | TaskDecl | UserDecl | InteractionDecl | QueueDecl
    | WorldDecl | ScenarioDecl
)  # fmt: skip
Item = ImportModule | ImportNames | Declaration


@dataclass(frozen=True)
class Module:
    path: str
    source: str
    items: tuple[Item, ...] = field(default=())

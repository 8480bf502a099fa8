"""Text to syntax tree: bnet's LALR driver, lark's tables, and friendly parse errors.

`parse(text, path)` returns a `syntax.Module` or raises `ParseError`, which carries every
syntax error of the file (see `parse`) and whose messages say what was expected in a user's
words, never in token names.

Well-formed text is parsed by the driver in `lalr.py` over tables lark computed from
`bnet.lark`, with no lark import at all; text the driver rejects is parsed again by lark
itself (`lark_frontend.py`), whose errors become the diagnostics.  Both build the tree with
the callbacks below.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from contextvars import ContextVar
from dataclasses import dataclass, field, replace
from functools import cache
from typing import TYPE_CHECKING, Any

from bnet.dsl import syntax as s
from bnet.dsl.lalr import Parser, Rejected, Token, stored_tables
from bnet.dsl.lines import with_newlines_only

if TYPE_CHECKING:
    from lark import Lark


@dataclass
class ParseError(Exception):
    """A syntax error: where, what went wrong, and what would have been understood there."""

    message: str
    span: s.Span
    hint: str | None = None
    # The errors after this one, found by resuming the parse at later declarations.
    following: tuple[ParseError, ...] = field(default=(), repr=False)

    @property
    def all_errors(self) -> tuple[ParseError, ...]:
        """This error and every one after it, in the order of their positions."""
        return (self, *self.following)

    def __str__(self) -> str:
        return f"{self.span.line}:{self.span.column}: {self.message}"


# ---------------------------------------------------------------------------- tree building

# A named tuple's own constructor is a Python function; building through tuple.__new__ is
# the same tuple without that call, for the nodes made once per token or reduction.
_tuple_new = tuple.__new__

MAX_EXPRESSION_DEPTH = 100


class NestingTooDeep(ParseError):
    """An expression nests operators and calls deeper than every later pass can recurse."""


def _nested(span: s.Span, *operands: object) -> int:
    """The depth of a new operator or call node over `operands`, refused past the limit."""
    depth = 1 + max((getattr(operand, "depth", 0) for operand in operands), default=0)
    if depth > MAX_EXPRESSION_DEPTH:
        raise NestingTooDeep(
            f"this expression nests operators and calls more than {MAX_EXPRESSION_DEPTH} "
            "levels deep",
            span,
            "name parts of it with `predicate`s",
        )
    return depth


def _span_of_children(children: list[Any] | tuple[Any, ...]) -> s.Span | None:
    """From the first to the last child that has a position: tokens and syntax nodes have a
    span, tuples (name lists, parameter lists, expect-row parts) those of their items, and
    placeholders for what was left out none.  Called for every reduction, hence inlined."""
    for child in children:
        first = _span_of_children(child) if type(child) is tuple else getattr(child, "span", None)
        if first is not None:
            break
    else:
        return None
    for child in reversed(children):
        last = _span_of_children(child) if type(child) is tuple else getattr(child, "span", None)
        if last is not None:
            return _tuple_new(s.Span, (first.line, first.column, last.end_line, last.end_column))
    return first


def _name(token: Token) -> s.Name:
    return _tuple_new(s.Name, (token.text, token.span))  # what Name() does, without its frame


def _string_value(token: Token) -> str:
    body = token.text[1:-1]
    return re.sub(r"\\(.)", lambda match: {"n": "\n", "t": "\t"}.get(match[1], match[1]), body)


_NOT_RULES = ("callbacks", "terminals")
# What a rule's callback gets (named, since `_Builder.list` hides the builtin in its body).
_Children = list[Any]
# An expect row's words, request and action: see `expect_row`.
_ExpectWords = tuple[tuple[s.Name, ...], s.Name | None, s.Name | None]
_QUANTITY = re.compile(r"((?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)[ \t]*(.+)")
UNITS = frozenset(("m", "cm", "mm", "s", "ms", "min", "deg", "rad", "m/s"))
UNIT_LIST = "m, cm, mm, s, ms, min, deg, rad and m/s"

# The unknown units of the parse under way: the grammar takes any name after a number for a
# unit, and the parse reports those it does not know once it is done (see `parse`).
_unknown_units: ContextVar[list[ParseError] | None] = ContextVar("_unknown_units", default=None)


def _unknown_unit(unit: str, span: s.Span) -> ParseError:
    """The unit ends its token, which never spans lines."""
    return ParseError(
        f"unknown unit '{unit}'",
        s.Span(span.line, span.end_column - len(unit), span.line, span.end_column),
        f"units are {UNIT_LIST}; write the unit after the number, like 0.8 m",
    )


class _Builder:
    """One method per grammar rule, called with the rule's span and its built children.

    The parser calls these as it reduces, so no parse tree is built and walked again; spans
    come from the children, not from lark's position tracking, which together cost more
    than all of the compiler's checks.
    """

    _TERMINALS = ("QUANTITY", "NUMBER", "SIGNED_NUMBER", "STRING", "TRUE", "FALSE")

    def callbacks(self) -> dict[str, Callable[[_Children], Any]]:
        """One callback per rule name: its shaped children in, syntax node out."""

        def wrap(method: Callable[[s.Span, _Children], Any]) -> Callable[[_Children], Any]:
            def callback(children: _Children) -> Any:
                return method(_span_of_children(children) or s.NO_SPAN, children)

            return callback

        return {
            name: wrap(getattr(self, name))
            for name in dir(self)
            if name.islower() and not name.startswith("_") and name not in _NOT_RULES
        }

    def terminals(self) -> dict[str, Callable[[Token], Any]]:
        """The tokens that become syntax nodes as soon as they are read: literals."""
        return {name: getattr(self, name) for name in self._TERMINALS}

    # ---- expressions
    def qualified(self, span: s.Span, names: _Children) -> s.Ref:
        return s.Ref(tuple(_name(name) for name in names), span)

    def call(self, span: s.Span, children: _Children) -> s.Call:
        callee, *written = children
        args = tuple(arg for arg in written if arg is not None)
        return s.Call(callee, args, span, _nested(span, *(arg.value for arg in args)))

    def arg(self, span: s.Span, children: _Children) -> s.Arg:
        name, value = children
        return s.Arg(None if name is None else _name(name), value, span)

    def negate(self, span: s.Span, children: _Children) -> s.Unary:
        _, operand = children
        return s.Unary("-", operand, span, _nested(span, operand))

    def not_op(self, span: s.Span, children: _Children) -> s.Unary:
        operand = children[-1]  # the span starts at the NOT keyword
        return s.Unary("not", operand, span, _nested(span, operand))

    def _binary_chain(self, span: s.Span, children: _Children) -> s.Expr:
        left = children[0]
        for op, right in zip(children[1::2], children[2::2], strict=True):
            left = s.Binary(op.text, left, right, span, _nested(span, left, right))
        return left

    sum = _binary_chain
    product = _binary_chain
    comparison = _binary_chain

    def and_expr(self, span: s.Span, children: _Children) -> s.Expr:
        return self._logic("and", span, children)

    def or_expr(self, span: s.Span, children: _Children) -> s.Expr:
        return self._logic("or", span, children)

    def _logic(self, op: str, span: s.Span, children: _Children) -> s.Expr:
        left = children[0]
        for right in children[1:]:
            left = s.Binary(op, left, right, span, _nested(span, left, right))
        return left

    def point(self, span: s.Span, children: _Children) -> s.Point:
        return s.Point(children[0], children[1], span)

    def props(self, span: s.Span, children: _Children) -> s.Props:
        return s.Props(tuple(child for child in children if isinstance(child, s.Prop)), span)

    def prop(self, span: s.Span, children: _Children) -> s.Prop:
        return s.Prop(_name(children[0]), children[1], span)

    def list(self, span: s.Span, children: _Children) -> s.ListValue:
        items = children[1:-1]  # between the brackets
        return s.ListValue(tuple(child for child in items if child is not None), span)

    # ---- atoms arrive as tokens; they become nodes here
    def QUANTITY(self, token: Token) -> s.Quantity:
        match = _QUANTITY.match(token.text)
        assert match is not None  # the terminal's own pattern guarantees it
        unit = match[2]
        if unit not in UNITS:
            found = _unknown_units.get()
            if found is not None:
                found.append(_unknown_unit(unit, token.span))
        return s.Quantity(float(match[1]), unit, token.span)

    def NUMBER(self, token: Token) -> s.Number:
        return s.Number(float(token.text), token.span)

    SIGNED_NUMBER = NUMBER

    def STRING(self, token: Token) -> s.String:
        return s.String(_string_value(token), token.span)

    def TRUE(self, token: Token) -> s.Bool:
        return s.Bool(True, token.span)

    def FALSE(self, token: Token) -> s.Bool:
        return s.Bool(False, token.span)

    # ---- modules and std declarations
    def start(self, span: s.Span, items: _Children) -> tuple[s.Item, ...]:
        return tuple(items)

    def module_name(self, span: s.Span, children: _Children) -> s.String | s.Name:
        (module,) = children
        return module if isinstance(module, s.String) else _name(module)

    def name_list(self, span: s.Span, names: _Children) -> tuple[s.Name, ...]:
        return tuple(_name(name) for name in names)

    def import_module(self, span: s.Span, children: _Children) -> s.ImportModule:
        module, alias = children
        return s.ImportModule(module, None if alias is None else _name(alias), span)

    def import_names(self, span: s.Span, children: _Children) -> s.ImportNames:
        _, module, names = children
        return s.ImportNames(module, names, span)

    def params(self, span: s.Span, children: _Children) -> tuple[s.Param, ...]:
        return tuple(child for child in children if child is not None)

    def param(self, span: s.Span, children: _Children) -> s.Param:
        name, type_name, default = children
        return s.Param(_name(name), _name(type_name), default, span)

    def schema_decl(self, span: s.Span, children: _Children) -> s.SchemaDecl:
        name, params = children
        return s.SchemaDecl(_name(name), params or (), span)

    def sensor_decl(self, span: s.Span, children: _Children) -> s.SensorDecl:
        name, params, result = children
        return s.SensorDecl(_name(name), params or (), _name(result), span)

    def predicate_decl(self, span: s.Span, children: _Children) -> s.PredicateDecl:
        name, params, body = children
        return s.PredicateDecl(_name(name), params or (), body, span)

    def posture_decl(self, span: s.Span, children: _Children) -> s.PostureDecl:
        return s.PostureDecl(children[0], span)

    def target_decl(self, span: s.Span, children: _Children) -> s.TargetDecl:
        return s.TargetDecl(children[0], span)

    # ---- behaviors and fusion
    def behavior_decl(self, span: s.Span, children: _Children) -> s.BehaviorDecl:
        name, params, call, when = children
        return s.BehaviorDecl(_name(name), params or (), call, when, span)

    def fusion_decl(self, span: s.Span, children: _Children) -> s.FusionDecl:
        name, params, *sections = children
        return s.FusionDecl(_name(name), params or (), tuple(sections), span)

    def uses(self, span: s.Span, items: _Children) -> s.Uses:
        return s.Uses(tuple(items), span)

    def weights(self, span: s.Span, children: _Children) -> s.Weights:
        return s.Weights(tuple(children[1:]), span)

    def weight_row(self, span: s.Span, children: _Children) -> s.WeightRow:
        pattern, *weights = children
        is_default = pattern.type == "DEFAULT"
        return s.WeightRow(None if is_default else pattern.text, pattern.span, tuple(weights), span)

    def goal(self, span: s.Span, children: _Children) -> s.Goal:
        return s.Goal(children[0], span)

    # ---- networks and tasks
    def network_decl(self, span: s.Span, children: _Children) -> s.NetworkDecl:
        name, params, *items = children
        return s.NetworkDecl(_name(name), params or (), tuple(items), span)

    def node_decl(self, span: s.Span, children: _Children) -> s.NodeDecl:
        label, use = children
        return s.NodeDecl(_name(label), use, span)

    def chain(self, span: s.Span, children: _Children) -> s.Chain:
        steps = tuple(children[0::2])
        links = tuple(s.LinkToken(link.text, link.span) for link in children[1::2])
        return s.Chain(steps, links, span)

    def task_decl(self, span: s.Span, children: _Children) -> s.TaskDecl:
        name, title, *items = children
        return s.TaskDecl(_name(name), title, tuple(items), span)

    def priority(self, span: s.Span, children: _Children) -> s.PriorityItem:
        return s.PriorityItem(_name(children[0]), span)

    def idle(self, span: s.Span, children: _Children) -> s.IdleItem:
        return s.IdleItem(span)

    # ---- users and rules
    def user_decl(self, span: s.Span, children: _Children) -> s.UserDecl:
        name, title, *items = children
        return s.UserDecl(_name(name), title, tuple(items), span)

    def clothing(self, span: s.Span, children: _Children) -> s.ClothingItem:
        return s.ClothingItem(children[0], span)

    def binding(self, span: s.Span, children: _Children) -> s.Binding:
        posture, arrow, task = children
        link = s.LinkToken(arrow.text, arrow.span)
        return s.Binding(_name(posture), link, _name(task), span)

    def interaction_decl(self, span: s.Span, children: _Children) -> s.InteractionDecl:
        return s.InteractionDecl(children[0], span)

    def queue_decl(self, span: s.Span, keys: _Children) -> s.QueueDecl:
        return s.QueueDecl(tuple(_name(key) for key in keys), span)

    # ---- worlds
    def world_decl(self, span: s.Span, children: _Children) -> s.WorldDecl:
        name, *elements = children
        return s.WorldDecl(_name(name), tuple(elements), span)

    def world_element(self, span: s.Span, children: _Children) -> s.WorldElement:
        kind, name, at, _to_keyword, to, props = children
        return s.WorldElement(
            _name(kind), None if name is None else _name(name), at, to, props, span
        )

    # ---- scenarios
    def scenario_decl(self, span: s.Span, children: _Children) -> s.ScenarioDecl:
        name, title, *items = children
        return s.ScenarioDecl(_name(name), title, tuple(items), span)

    def scenario_world(self, span: s.Span, children: _Children) -> s.ScenarioWorld:
        return s.ScenarioWorld(_name(children[0]), span)

    def scenario_queue(self, span: s.Span, keys: _Children) -> s.ScenarioQueue:
        return s.ScenarioQueue(tuple(_name(key) for key in keys), span)

    def scenario_duration(self, span: s.Span, children: _Children) -> s.ScenarioDuration:
        return s.ScenarioDuration(children[0], span)

    def cue(self, span: s.Span, children: _Children) -> s.Cue:
        trigger, person, *actions = children
        return s.Cue(trigger, _name(person), tuple(actions), span)

    def at_time(self, span: s.Span, children: _Children) -> s.AtTime:
        return s.AtTime(children[0], span)

    def on_event(self, span: s.Span, children: _Children) -> s.OnEvent:
        *events, _plus, delay = children
        return s.OnEvent(tuple(events), delay, span)

    def cue_event(self, span: s.Span, children: _Children) -> s.CueEvent:
        subject, verb, for_word, obj, number = children
        return s.CueEvent(
            _name(subject),
            _name(verb),
            for_word is not None,
            None if obj is None else _name(obj),
            None if number is None else s.Number(float(number.text), number.span),
            span,
        )

    def action(self, span: s.Span, children: _Children) -> s.Action:
        verb, obj, *args = children
        return s.Action(_name(verb), obj, tuple(args), span)

    def action_arg(self, span: s.Span, children: _Children) -> s.ActionArg:
        preposition, value = children
        return s.ActionArg(_name(preposition), value, span)

    def expect(self, span: s.Span, children: _Children) -> s.Expect:
        return s.Expect(tuple(children[1:]), span)

    def population(self, span: s.Span, children: _Children) -> s.Population:
        return s.Population(tuple(children[1:]), span)

    def habit(self, span: s.Span, children: _Children) -> s.Habit:
        person, verb, _every, every, *args = children
        return s.Habit(_name(person), _name(verb), every, tuple(args), span)

    def expect_request(self, span: s.Span, children: _Children) -> _ExpectWords:
        user, posture, task, action = children
        return (_name(user), _name(posture)), _name(task), _name(action)

    def expect_plain(self, span: s.Span, children: _Children) -> _ExpectWords:
        words = tuple(_name(word) for word in children if word is not None)
        return words, None, None

    def expect_row(self, span: s.Span, children: _Children) -> s.ExpectRow:
        (words, request, action), arrow, current, *queue = children
        return s.ExpectRow(
            words,
            request,
            action,
            s.LinkToken(arrow.text, arrow.span),
            _name(current),
            tuple(_name(task) for task in queue if task is not None),
            span,
        )


# ---------------------------------------------------------------------------- parsing


@cache
def _driver() -> Parser:
    builder = _Builder()
    return Parser(stored_tables(), builder.callbacks(), builder.terminals())


def builder_callbacks() -> tuple[
    dict[str, Callable[[list[Any]], Any]], dict[str, Callable[[Token], Any]]
]:
    """The tree-building callbacks for rules and for terminals, for lark's own parse."""
    builder = _Builder()
    return builder.callbacks(), builder.terminals()


def parse(text: str, path: str = "<input>") -> s.Module:
    """Parse .bnet source text.

    Raises ParseError at the first syntax error, carrying the ones after it in `following`:
    past an error the parse resumes at the next line that starts with a declaration keyword
    (see `lark_frontend.parse_recovering`).  A number followed by a name the language has
    no unit for parses, and is one of these errors too.
    """
    lexed = with_newlines_only(text)
    unknown_units: list[ParseError] = []
    context = _unknown_units.set(unknown_units)
    try:
        try:
            items = _driver().parse(lexed)
            errors: list[ParseError] = []
        except (Rejected, ParseError):
            # Lark finds the same first error and knows what it expected there; loaded only
            # now, since a file with a syntax error is the rare case.
            from bnet.dsl.lark_frontend import parse_recovering

            unknown_units.clear()  # lark reads them again
            items, errors = parse_recovering(lexed)
    finally:
        _unknown_units.reset(context)
    if errors or unknown_units:
        first, *rest = sorted([*errors, *unknown_units], key=lambda error: error.span[:2])
        raise replace(first, following=tuple(rest))
    return s.Module(path=path, source=text, items=items)


def bare_parser() -> Lark:
    """The grammar alone in lark, for benchmarks that compare against lark's own parse."""
    from bnet.dsl.lark_frontend import bare_parser

    return bare_parser()

"""Text to syntax tree: the lark LALR parser, its keyword handling, and friendly parse errors.

`parse(text, path)` returns a `syntax.Module` or raises `ParseError`, whose message says
what was expected in a user's words, never in token names.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from types import SimpleNamespace

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.lexer import PatternStr
from lark.parsers.lalr_analysis import Shift

from bnet.dsl import syntax as s

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass
class ParseError(Exception):
    """A syntax error: where, what went wrong, and what would have been understood there."""

    message: str
    span: s.Span
    hint: str | None = None

    def __str__(self) -> str:
        return f"{self.span.line}:{self.span.column}: {self.message}"


# ---------------------------------------------------------------------------- keywords


class _ContextualKeywords:
    """Lets a keyword be used as a name wherever the grammar cannot take the keyword.

    LALR merges the lookahead sets of states with the same core, so after, say, a property
    value the lexer may accept both `target` the keyword (a top-level declaration could
    follow some other use of that state) and a NAME.  Lark then always picks the keyword,
    and `target t1 (5 m, 2 m)` inside a world fails.  Simulating the parser's reductions on
    the state stack alone tells whether the keyword can really be shifted; if not and a NAME
    can, the token is a name.
    """

    def __init__(self, inner, keyword_types: frozenset[str]) -> None:
        self._inner = inner
        self._keyword_types = keyword_types

    def lex(self, lexer_state, parser_state) -> Iterator[Token]:
        for token in self._inner.lex(lexer_state, parser_state):
            if (
                token.type in self._keyword_types
                and not _can_shift(parser_state, token.type)
                and _can_shift(parser_state, "NAME")
            ):
                token = Token.new_borrow_pos("NAME", str(token), token)
            yield token


def _can_shift(parser_state, token_type: str) -> bool:
    states = parser_state.parse_conf.parse_table.states
    stack = list(parser_state.state_stack)
    while True:
        action = states[stack[-1]].get(token_type)
        if action is None:
            return False
        kind, target = action
        if kind is Shift:
            return True
        rule = target
        if rule.expansion:
            del stack[-len(rule.expansion) :]
        stack.append(states[stack[-1]][rule.origin.name][1])


@cache
def _lark() -> Lark:
    parser = Lark.open(
        "bnet.lark",
        rel_to=__file__,
        parser="lalr",
        maybe_placeholders=True,
        transformer=_Builder().callbacks(),
        # Building the LALR tables costs more than a whole lint of a small file; lark keeps
        # them in the temp folder, keyed by the grammar's hash.
        cache=True,
    )
    keyword_types = frozenset(
        terminal.name
        for terminal in parser.terminals
        if isinstance(terminal.pattern, PatternStr) and _IDENTIFIER.match(terminal.pattern.value)
    )
    frontend = parser.parser
    frontend.lexer = _ContextualKeywords(frontend.lexer, keyword_types)
    return parser


def bare_parser() -> Lark:
    """The grammar alone, for benchmarks that compare against lark's own parse."""
    return Lark.open("bnet.lark", rel_to=__file__, parser="lalr", maybe_placeholders=True)


# ---------------------------------------------------------------------------- tree building


MAX_EXPRESSION_DEPTH = 100


class NestingTooDeep(ParseError):
    """An expression nests operators and calls deeper than every later pass can recurse."""


def _nested(span: s.Span, *operands) -> int:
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


def _span_of_children(children: list | tuple) -> s.Span | None:
    """From the first to the last child that has a position (tokens and syntax nodes)."""
    for child in children:
        first = _position(child)
        if first is not None:
            break
    else:
        return None
    for child in reversed(children):
        last = _position(child)
        if last is not None:
            return s.Span(first.line, first.column, last.end_line, last.end_column)
    return first


def _position(child) -> s.Span | None:
    if type(child) is Token:
        return s.Span(child.line, child.column, child.end_line, child.end_column)
    if type(child) is tuple:  # name lists, parameter lists, expect-row parts
        return _span_of_children(child)
    return getattr(child, "span", None)


def _tspan(token: Token) -> s.Span:
    return s.Span(token.line, token.column, token.end_line, token.end_column)


def _name(token: Token) -> s.Name:
    return s.Name(str(token), _tspan(token))


def _string_value(token: Token) -> str:
    body = str(token)[1:-1]
    return re.sub(r"\\(.)", lambda match: {"n": "\n", "t": "\t"}.get(match[1], match[1]), body)


_QUANTITY = re.compile(r"([0-9.eE+-]+)[ \t]*(.+)")


class _Builder:
    """One method per grammar rule, called with the rule's span and its built children.

    Lark calls these while it parses (its tree-less LALR mode), so no parse tree is built
    and walked again; spans come from the children, not from lark's position tracking,
    which together cost more than all of the compiler's checks.
    """

    _TERMINALS = ("QUANTITY", "NUMBER", "SIGNED_NUMBER", "STRING", "TRUE", "FALSE")

    def callbacks(self) -> object:
        """An object lark reads one callback per rule from: children in, syntax node out."""
        terminals = {name: getattr(self, name) for name in self._TERMINALS}

        def wrap(method):
            def callback(children):
                children = [
                    terminals[child.type](child)
                    if isinstance(child, Token) and child.type in terminals
                    else child
                    for child in children
                ]
                return method(_span_of_children(children) or s.NO_SPAN, children)

            return callback

        rules = {
            name: wrap(getattr(self, name))
            for name in dir(self)
            if name.islower() and not name.startswith("_") and name != "callbacks"
        }
        return SimpleNamespace(**rules)

    # ---- expressions
    def qualified(self, span, names):
        return s.Ref(tuple(_name(name) for name in names), span)

    def call(self, span, children):
        callee, *args = children
        args = tuple(arg for arg in args if arg is not None)
        return s.Call(callee, args, span, _nested(span, *(arg.value for arg in args)))

    def arg(self, span, children):
        name, value = children
        return s.Arg(None if name is None else _name(name), value, span)

    def negate(self, span, children):
        _, operand = children
        return s.Unary("-", operand, span, _nested(span, operand))

    def not_op(self, span, children):
        operand = children[-1]  # the span starts at the NOT keyword
        return s.Unary("not", operand, span, _nested(span, operand))

    def _binary_chain(self, span, children) -> s.Binary:
        left = children[0]
        for op, right in zip(children[1::2], children[2::2], strict=True):
            left = s.Binary(str(op), left, right, span, _nested(span, left, right))
        return left

    sum = _binary_chain
    product = _binary_chain
    comparison = _binary_chain

    def and_expr(self, span, children):
        return self._logic("and", span, children)

    def or_expr(self, span, children):
        return self._logic("or", span, children)

    def _logic(self, op, span, children):
        left = children[0]
        for right in children[1:]:
            left = s.Binary(op, left, right, span, _nested(span, left, right))
        return left

    def point(self, span, children):
        return s.Point(children[0], children[1], span)

    def props(self, span, children):
        return s.Props(tuple(child for child in children if isinstance(child, s.Prop)), span)

    def prop(self, span, children):
        return s.Prop(_name(children[0]), children[1], span)

    def list(self, span, children):
        items = children[1:-1]  # between the brackets
        return s.ListValue(tuple(child for child in items if child is not None), span)

    # ---- atoms arrive as tokens; they become nodes here
    def QUANTITY(self, token: Token) -> s.Quantity:
        match = _QUANTITY.match(str(token))
        assert match is not None  # the terminal's own pattern guarantees it
        return s.Quantity(float(match[1]), match[2], _tspan(token))

    def NUMBER(self, token: Token) -> s.Number:
        return s.Number(float(token), _tspan(token))

    SIGNED_NUMBER = NUMBER

    def STRING(self, token: Token) -> s.String:
        return s.String(_string_value(token), _tspan(token))

    def TRUE(self, token: Token) -> s.Bool:
        return s.Bool(True, _tspan(token))

    def FALSE(self, token: Token) -> s.Bool:
        return s.Bool(False, _tspan(token))

    # ---- modules and std declarations
    def start(self, span, items):
        return tuple(items)

    def module_name(self, span, children):
        (module,) = children
        return module if isinstance(module, s.String) else _name(module)

    def name_list(self, span, names):
        return tuple(_name(name) for name in names)

    def import_module(self, span, children):
        module, alias = children
        return s.ImportModule(module, None if alias is None else _name(alias), span)

    def import_names(self, span, children):
        _, module, names = children
        return s.ImportNames(module, names, span)

    def params(self, span, children):
        return tuple(child for child in children if child is not None)

    def param(self, span, children):
        name, type_name, default = children
        return s.Param(_name(name), _name(type_name), default, span)

    def schema_decl(self, span, children):
        name, params = children
        return s.SchemaDecl(_name(name), params or (), span)

    def sensor_decl(self, span, children):
        name, params, result = children
        return s.SensorDecl(_name(name), params or (), _name(result), span)

    def predicate_decl(self, span, children):
        name, params, body = children
        return s.PredicateDecl(_name(name), params or (), body, span)

    def posture_decl(self, span, children):
        return s.PostureDecl(children[0], span)

    def target_decl(self, span, children):
        return s.TargetDecl(children[0], span)

    # ---- behaviors and fusion
    def behavior_decl(self, span, children):
        name, params, call, when = children
        return s.BehaviorDecl(_name(name), params or (), call, when, span)

    def fusion_decl(self, span, children):
        name, params, *sections = children
        return s.FusionDecl(_name(name), params or (), tuple(sections), span)

    def uses(self, span, items):
        return s.Uses(tuple(items), span)

    def weights(self, span, children):
        return s.Weights(tuple(children[1:]), span)

    def weight_row(self, span, children):
        pattern, *weights = children
        is_default = pattern.type == "DEFAULT"
        return s.WeightRow(
            None if is_default else str(pattern), _tspan(pattern), tuple(weights), span
        )

    def goal(self, span, children):
        return s.Goal(children[0], span)

    # ---- networks and tasks
    def network_decl(self, span, children):
        name, params, *items = children
        return s.NetworkDecl(_name(name), params or (), tuple(items), span)

    def node_decl(self, span, children):
        label, use = children
        return s.NodeDecl(_name(label), use, span)

    def chain(self, span, children):
        steps = tuple(children[0::2])
        links = tuple(s.LinkToken(str(link), _tspan(link)) for link in children[1::2])
        return s.Chain(steps, links, span)

    def task_decl(self, span, children):
        name, title, *items = children
        return s.TaskDecl(_name(name), title, tuple(items), span)

    def priority(self, span, children):
        return s.PriorityItem(_name(children[0]), span)

    def idle(self, span, children):
        return s.IdleItem(span)

    # ---- users and rules
    def user_decl(self, span, children):
        name, title, *items = children
        return s.UserDecl(_name(name), title, tuple(items), span)

    def clothing(self, span, children):
        return s.ClothingItem(children[0], span)

    def binding(self, span, children):
        posture, arrow, task = children
        link = s.LinkToken(str(arrow), _tspan(arrow))
        return s.Binding(_name(posture), link, _name(task), span)

    def interaction_decl(self, span, children):
        return s.InteractionDecl(children[0], span)

    def queue_decl(self, span, keys):
        return s.QueueDecl(tuple(_name(key) for key in keys), span)

    # ---- worlds
    def world_decl(self, span, children):
        name, *elements = children
        return s.WorldDecl(_name(name), tuple(elements), span)

    def world_element(self, span, children):
        kind, name, at, _to_keyword, to, props = children
        return s.WorldElement(
            _name(kind), None if name is None else _name(name), at, to, props, span
        )

    # ---- scenarios
    def scenario_decl(self, span, children):
        name, title, *items = children
        return s.ScenarioDecl(_name(name), title, tuple(items), span)

    def scenario_world(self, span, children):
        return s.ScenarioWorld(_name(children[0]), span)

    def scenario_queue(self, span, keys):
        return s.ScenarioQueue(tuple(_name(key) for key in keys), span)

    def scenario_duration(self, span, children):
        return s.ScenarioDuration(children[0], span)

    def cue(self, span, children):
        trigger, person, *actions = children
        return s.Cue(trigger, _name(person), tuple(actions), span)

    def at_time(self, span, children):
        return s.AtTime(children[0], span)

    def on_event(self, span, children):
        task, event, step, _plus, delay = children
        step_number = None if step is None else s.Number(float(step), _tspan(step))
        return s.OnEvent(_name(task), _name(event), step_number, delay, span)

    def action(self, span, children):
        verb, obj, *args = children
        return s.Action(_name(verb), obj, tuple(args), span)

    def action_arg(self, span, children):
        preposition, value = children
        return s.ActionArg(_name(preposition), value, span)

    def expect(self, span, children):
        return s.Expect(tuple(children[1:]), span)

    def expect_request(self, span, children):
        user, posture, task, action = children
        return (_name(user), _name(posture)), _name(task), _name(action)

    def expect_plain(self, span, children):
        words = tuple(_name(word) for word in children if word is not None)
        return words, None, None

    def expect_row(self, span, children):
        (words, request, action), arrow, current, *queue = children
        return s.ExpectRow(
            words,
            request,
            action,
            s.LinkToken(str(arrow), _tspan(arrow)),
            _name(current),
            tuple(_name(task) for task in queue if task is not None),
            span,
        )


# ---------------------------------------------------------------------------- errors

_TOKEN_WORDS = {
    "NAME": "a name",
    "QUANTITY": "a number with a unit (like 0.8 m)",
    "NUMBER": "a number",
    "SIGNED_NUMBER": "a number",
    "INT": "a whole number",
    "STRING": 'a quoted string ("...")',
    "BAC_PATTERN": "an applicability pattern of 0, 1 and x (like 1x0)",
    "LINK": "a link arrow (->, => or ==>)",
    "COMPARE": "a comparison (<, <=, >, >=, ==, !=)",
    "PLUS": "'+'",
    "MINUS": "'-'",
    "MUL_OP": "'*' or '/'",
    "$END": "the end of the file",
}

_UNITS = "m, cm, mm, s, ms, min, deg, rad and m/s"


def _describe(token_type: str, parser: Lark) -> str:
    if token_type in _TOKEN_WORDS:
        return _TOKEN_WORDS[token_type]
    for terminal in parser.terminals:
        if terminal.name == token_type and isinstance(terminal.pattern, PatternStr):
            return f"'{terminal.pattern.value}'"
    return token_type.lower()


def _expected_words(expected: set[str], parser: Lark) -> str:
    words = sorted({_describe(token_type, parser) for token_type in expected})
    # Punctuation first: a missing '}' or ')' is the likeliest mistake, never cut off.
    literals = [word for word in words if word.startswith("'")]
    keywords = [word for word in literals if not word[1].isalpha()]
    keywords += [word for word in literals if word[1].isalpha()]
    others = [word for word in words if not word.startswith("'")]
    if len(keywords) > 6:
        keywords = [*keywords[:6], "another keyword"]
    choices = others + keywords
    if len(choices) == 1:
        return choices[0]
    return ", ".join(choices[:-1]) + " or " + choices[-1]


def _found(token: Token) -> str:
    if token.type == "$END":
        return "the end of the file"
    return f"'{token}'"


def _token_span(token: Token, text: str) -> s.Span:
    if token.type == "$END" or token.line is None:
        lines = text.split("\n")
        return s.Span(len(lines), len(lines[-1]) + 1, len(lines), len(lines[-1]) + 1)
    return _tspan(token)


def _to_parse_error(error: UnexpectedInput, text: str, parser: Lark) -> ParseError:
    if isinstance(error, UnexpectedCharacters):
        character = text[error.pos_in_stream] if error.pos_in_stream < len(text) else ""
        span = s.Span(error.line, error.column, error.line, error.column + 1)
        hint = None
        if character == "'":
            hint = 'strings use double quotes: "like this"'
        elif character == ";":
            hint = "statements need no separator; start each on its own line"
        return ParseError(f"unexpected character {character!r}", span, hint)
    if isinstance(error, UnexpectedEOF):
        span = _token_span(Token("$END", ""), text)
        expected = _expected_words(set(error.expected), parser)
        return ParseError(f"the file ends here, but {expected} was expected", span)
    assert isinstance(error, UnexpectedToken)
    token = error.token
    span = _token_span(token, text)
    expected = set(error.expected) - {"COMMENT"}
    if error.state is not None:
        # LALR merges states, so lark's set names tokens this parse could never take.
        expected = {kind for kind in expected if _can_shift(error.state, kind)} or expected
    previous = error.state.value_stack[-1] if error.state and error.state.value_stack else None
    previous_type = getattr(previous, "type", None)

    if token.type == "NAME" and previous_type in ("NUMBER", "SIGNED_NUMBER"):
        return ParseError(
            f"unknown unit '{token}'",
            span,
            f"units are {_UNITS}; write the unit after the number, like 0.8 m",
        )
    if previous_type == "SIGNED_NUMBER" and token.type == "SIGNED_NUMBER":
        return ParseError(
            f"expected ',' between weights, found {_found(token)}",
            span,
            "write a row's weights separated by commas, like 1x0: 0.5, 0.5, 0",
        )
    opened = _unclosed_brace(error.state.value_stack if error.state else [])
    starts_declaration = token.type == "$END" or str(token) in _DECLARATION_WORDS
    if "RBRACE" in expected and opened is not None and starts_declaration:
        return ParseError(
            f"expected '}}' to close the block opened at line {opened.line}, column "
            f"{opened.column}, found {_found(token)}",
            span,
            "every { needs a matching }",
        )
    message = f"expected {_expected_words(expected, parser)}, found {_found(token)}"
    hint = None
    before = text[: token.start_pos] if token.start_pos is not None else ""
    if token.type in ("NUMBER", "QUANTITY", "SIGNED_NUMBER") and re.search(r"\d,[ \t]*$", before):
        hint = "write decimals with a dot: 1.5 m, not 1,5 m"
    if token.type == "NAME" and "LINK" in expected:
        hint = "steps of a network are joined by ->, => or ==>"
    return ParseError(message, span, hint)


# The words that begin a top-level declaration: finding one inside a block means the block
# was not closed.
_DECLARATION_WORDS = frozenset(
    ("import", "from", "schema", "sensor", "predicate", "posture", "target", "behavior",
     "fusion", "network", "task", "user", "interaction", "queue", "world", "scenario")
)  # fmt: skip


def _unclosed_brace(value_stack) -> Token | None:
    """The innermost '{' still open: blocks that were closed are reduced to nodes."""
    for value in reversed(value_stack):
        if isinstance(value, Token) and value.type == "LBRACE":
            return value
    return None


def parse(text: str, path: str = "<input>") -> s.Module:
    """Parse .bnet source text.  Raises ParseError at the first syntax error."""
    parser = _lark()
    try:
        items = parser.parse(text)
    except UnexpectedInput as error:
        raise _to_parse_error(error, text, parser) from None
    return s.Module(path=path, source=text, items=items)

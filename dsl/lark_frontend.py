"""The parse through lark itself: for text the LALR driver rejects, where lark's errors become
friendly diagnostics, and as the reference that the driver is tested against.

Imported only when needed: lark's import and its parser's construction cost more than a
whole `bnet lint` of a small, correct file.
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Callable, Iterator
from contextvars import ContextVar
from functools import cache
from types import SimpleNamespace
from typing import Any

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.lexer import PatternStr
from lark.parsers.lalr_analysis import Shift

from bnet.dsl import lalr, lines
from bnet.dsl import syntax as s
from bnet.dsl.parser import UNIT_LIST, ParseError, builder_callbacks

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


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

    def __init__(self, inner: Any, keyword_types: frozenset[str]) -> None:
        self._inner = inner
        self._keyword_types = keyword_types

    def lex(self, lexer_state: Any, parser_state: Any) -> Iterator[Token]:
        for token in self._inner.lex(lexer_state, parser_state):
            if (
                token.type in self._keyword_types
                and not _can_shift(parser_state, token.type)
                and _can_shift(parser_state, "NAME")
            ):
                token = Token.new_borrow_pos("NAME", str(token), token)
            if token.type == "NAME" and token.column == 1 and str(token) in _DECLARATION_WORDS:
                demoted = _demoted_at_line_start.get()
                if demoted is not None:
                    demoted.append(token)
            yield token


def _can_shift(parser_state: Any, token_type: str) -> bool:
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
        transformer=_with_lark_tokens(builder_callbacks()),
        # Building lark's tables costs as much as a whole lint of a small file, and a file
        # with a syntax error is what an editor saves most; lark checks the grammar's hash
        # in the file and rebuilds (and ignores any failure to read or write) on its own.
        cache=_cache_file() or False,
    )
    return with_contextual_keywords(parser)


def _cache_file() -> str | None:
    """Where lark keeps its tables for us: the user's own cache folder, never the shared
    temp folder, where another user could leave a pickle for lark to load."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(base, "bnet")
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
    except OSError:
        return None
    return os.path.join(folder, f"lark-tables-py{sys.version_info[0]}{sys.version_info[1]}")


def bare_parser() -> Lark:
    """The grammar alone, for benchmarks that compare against lark's own parse."""
    return Lark.open("bnet.lark", rel_to=__file__, parser="lalr", maybe_placeholders=True)


def _with_lark_tokens(
    callbacks: tuple[dict[str, Callable[[list[Any]], Any]], dict[str, Callable[[lalr.Token], Any]]],
) -> SimpleNamespace:
    """The builder's callbacks, for lark: its tokens become the driver's, and literals
    become nodes, as the driver pushes them."""
    rules, terminals = callbacks

    def token(child: Token) -> Any:
        token = lalr.Token(child.type, str(child), _tspan(child))
        convert = terminals.get(child.type)
        return token if convert is None else convert(token)

    def adapt(callback: Callable[[list[Any]], Any]) -> Callable[[list[Any]], Any]:
        def adapted(children: list[Any]) -> Any:
            return callback(
                [token(child) if isinstance(child, Token) else child for child in children]
            )

        return adapted

    return SimpleNamespace(**{name: adapt(callback) for name, callback in rules.items()})


def _tspan(token: Token) -> s.Span:
    # Lark leaves positions unset only on tokens it makes up (the end), never on one read.
    assert token.line is not None and token.column is not None
    assert token.end_line is not None and token.end_column is not None
    return s.Span(token.line, token.column, token.end_line, token.end_column)


# Declaration keywords at the start of a line that the parse under way read as names (the
# lexer of a state that cannot take the keyword, or _ContextualKeywords): one read as part
# of the declaration before it means that one was left unfinished.
_demoted_at_line_start: ContextVar[list[Token] | None] = ContextVar(
    "_demoted_at_line_start", default=None
)


def parse_with_lark(text: str) -> tuple:
    """The module's items as lark parses them; raises ParseError at a syntax error."""
    parser = _lark()
    demoted: list[Token] = []
    context = _demoted_at_line_start.set(demoted)
    try:
        items: Any = parser.parse(text)  # the `start` callback's tuple, not a tree
        return tuple(items)
    except UnexpectedInput as error:
        raise _to_parse_error(error, text, parser, demoted) from None
    finally:
        _demoted_at_line_start.reset(context)


MAX_SYNTAX_ERRORS = 20

# The words that begin a top-level declaration: finding one inside a block means the block
# was not closed, and a line that starts with one is where the parse resumes after an error.
# Strings and comments end with their line, so such a line never lies inside one.
_DECLARATION_WORDS = frozenset(
    ("import", "from", "schema", "sensor", "predicate", "posture", "target", "behavior",
     "fusion", "network", "task", "user", "interaction", "queue", "world", "scenario")
)  # fmt: skip
_DECLARATION_LINE = re.compile(
    rf"^(?:{'|'.join(sorted(_DECLARATION_WORDS))})(?![A-Za-z0-9_])", re.MULTILINE
)


def parse_recovering(text: str) -> tuple[tuple, list[ParseError]]:
    """The module's items and no errors, or every syntax error, up to MAX_SYNTAX_ERRORS.

    After an error the parse starts afresh at the next line that begins with a declaration
    keyword (see `_resumption`), with everything before that line blanked so that
    positions stay.  The declaration the
    error is in is skipped whole, so nothing it leaves half-read is reported again.  `text`
    has only "\n" line ends (see `lines.with_newlines_only`).
    """
    errors: list[ParseError] = []
    starts = lines.line_starts(text)
    resume = 0
    while len(errors) < MAX_SYNTAX_ERRORS:
        try:
            items = parse_with_lark(_blanked_before(text, resume))
        except ParseError as error:
            errors.append(error)
        else:
            return (items if not errors else ()), errors
        resume_at = _resumption(text, starts, errors[-1].span, resume)
        if resume_at is None:
            break
        resume = resume_at
    return (), errors


def _resumption(text: str, starts: list[int], span: s.Span, resumed: int) -> int | None:
    """Where to parse again after an error at `span`, the last parse having started at
    `resumed`: the next line that a declaration starts, or the error's own line if the
    error is that declaration's keyword (the block before it was left open).  Never the
    line of an error further into it: what the error swallowed would be read again, and
    give errors of its own."""
    offset = lines.offset_of(starts, span.line, span.column)
    following = _DECLARATION_LINE.search(text, max(offset, resumed + 1))
    return None if following is None else following.start()


def _blanked_before(text: str, offset: int) -> str:
    """`text` with each character before `offset` but its line ends made a space."""
    if offset == 0:
        return text
    return re.sub(r"[^\n]", " ", text[:offset]) + text[offset:]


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
        last = lines.line_count(text)
        column = len(text) - lines.line_starts(text)[-1] + 1
        return s.Span(last, column, last, column)
    return _tspan(token)


def _unexpected_character(error: UnexpectedCharacters, text: str) -> ParseError:
    position = error.pos_in_stream or 0
    character = text[position] if position < len(text) else ""
    span = s.Span(error.line, error.column, error.line, error.column + 1)
    hint = None
    if character == "'":
        hint = 'strings use double quotes: "like this"'
    elif character == ";":
        hint = "statements need no separator; start each on its own line"
    elif character and character in lines.NOT_LINE_BREAKS:
        hint = "bnet ends lines only at \\n, \\r\\n or \\r; delete this character"
    return ParseError(f"unexpected character {character!r}", span, hint)


def _to_parse_error(
    error: UnexpectedInput, text: str, parser: Lark, demoted: list[Token]
) -> ParseError:
    if isinstance(error, UnexpectedCharacters):
        return _unexpected_character(error, text)
    if isinstance(error, UnexpectedEOF):
        span = _token_span(Token("$END", ""), text)
        expected_words = _expected_words(set(error.expected), parser)
        return ParseError(f"the file ends here, but {expected_words} was expected", span)
    assert isinstance(error, UnexpectedToken)
    token = error.token
    span = _token_span(token, text)
    expected: set[str] = set(error.expected) - {"COMMENT"}
    if error.state is not None:
        # LALR merges states, so lark's set names tokens this parse could never take.
        expected = {kind for kind in expected if _can_shift(error.state, kind)} or expected
    previous = error.state.value_stack[-1] if error.state and error.state.value_stack else None
    previous_type = getattr(previous, "type", None)

    if token.type == "NAME" and previous_type in ("NUMBER", "SIGNED_NUMBER"):
        return ParseError(
            f"unknown unit '{token}'",
            span,
            f"units are {UNIT_LIST}; write the unit after the number, like 0.8 m",
        )
    if previous_type == "SIGNED_NUMBER" and token.type == "SIGNED_NUMBER":
        return ParseError(
            f"expected ',' between weights, found {_found(token)}",
            span,
            "write a row's weights separated by commas, like 1x0: 0.5, 0.5, 0",
        )
    stack = error.state.value_stack if error.state else []
    unclosed = _unfinished(stack, token, span, expected, demoted)
    if unclosed is not None:
        return unclosed
    message = f"expected {_expected_words(expected, parser)}, found {_found(token)}"
    hint = None
    before = text[: token.start_pos] if token.start_pos is not None else ""
    if token.type in ("NUMBER", "QUANTITY", "SIGNED_NUMBER") and re.search(r"\d,[ \t]*$", before):
        hint = "write decimals with a dot: 1.5 m, not 1,5 m"
    if token.type == "NAME" and "LINK" in expected:
        hint = "steps of a network are joined by ->, => or ==>"
    return ParseError(message, span, hint)


_CLOSERS = {"LBRACE": "}", "LPAR": ")", "LSQB": "]"}


def with_contextual_keywords(parser: Lark) -> Lark:
    """`parser` (a `Lark(parser="lalr")` of bnet.lark) taking keywords as names where only a
    name fits, as the compiler's own parse does; for tools that need lark's tree or tokens."""
    keyword_types = frozenset(
        terminal.name
        for terminal in parser.terminals
        if isinstance(terminal.pattern, PatternStr) and _IDENTIFIER.match(terminal.pattern.value)
    )
    frontend = parser.parser
    frontend.lexer = _ContextualKeywords(frontend.lexer, keyword_types)
    return parser


_CLOSER_TYPES = {"LBRACE": "RBRACE", "LPAR": "RPAR", "LSQB": "RSQB"}


def _unfinished(
    value_stack: list[Any], token: Token, span: s.Span, expected: set[str], demoted: list[Token]
) -> ParseError | None:
    """A declaration left unfinished before a new one: the error is at the new one's keyword
    (or the end of the file) where a closing bracket would do, or just after a keyword at
    the start of a line that the parser took for a name in the unfinished one.  Says which
    bracket to close, if one is open."""
    keyword: Token | None = None
    if token.type == "$END" or str(token) in _DECLARATION_WORDS:
        keyword = token
    elif demoted and demoted[-1].line == token.line:
        keyword = demoted[-1]
    opened = next(
        (
            value
            for value in reversed(value_stack)
            if isinstance(value, Token) and value.type in _CLOSERS and value is not keyword
        ),
        None,
    )
    if keyword is None:
        return None
    if opened is None or (keyword is token and _CLOSER_TYPES[opened.type] not in expected):
        if keyword is token:
            return None  # "expected ..., found 'task'" says it best
        return ParseError(
            f"'{keyword}' begins a new declaration, but the one before it is unfinished",
            _tspan(keyword),
            "finish the declaration above: a value, a condition or a step may be missing",
        )
    closer, what = _CLOSERS[opened.type], "block" if opened.type == "LBRACE" else f"'{opened}'"
    return ParseError(
        f"expected '{closer}' to close the {what} opened at line {opened.line}, column "
        f"{opened.column}, found {_found(keyword)}",
        span if keyword is token else _tspan(keyword),
        f"every {opened} needs a matching {closer}",
    )

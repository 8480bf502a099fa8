"""The token stream a formatter needs: every token and comment of a .bnet file, in order,
each with what the syntax tree says about it (which statement it starts, whether a `(` opens
a call, whether a `-` is unary), so that the layout never has to guess from the text.

Lark's own LALR parse, with the contextual lexer the compiler uses, gives the tokens; the
grammar ignores comments, so they are read from the gaps between tokens, where nothing but
whitespace and comments can be.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from dataclasses import dataclass, field
from functools import cache
from typing import TYPE_CHECKING

from bnet.dsl.syntax import NO_SPAN

if TYPE_CHECKING:
    from lark import Lark, Tree
    from lark.lexer import Token as LarkToken

COMMENT = "COMMENT"

# What a line can begin with at the level of a block: declarations at the top of a file,
# and the items of every block, property list and scenario.
TOP_LEVEL = frozenset(
    ("import_module", "import_names", "schema_decl", "sensor_decl", "predicate_decl",
     "posture_decl", "target_decl", "behavior_decl", "fusion_decl", "network_decl",
     "task_decl", "user_decl", "interaction_decl", "queue_decl", "world_decl", "scenario_decl")
)  # fmt: skip
STATEMENTS = TOP_LEVEL | frozenset(
    ("uses", "weights", "weight_row", "goal", "node_decl", "chain", "priority", "idle",
     "clothing", "binding", "prop", "world_element", "scenario_world", "scenario_queue",
     "scenario_duration", "cue", "expect", "expect_row", "population", "habit")
)  # fmt: skip

_COMMENT = re.compile(r"#[^\n]*")
_QUANTITY_GAP = re.compile(r"[ \t]+")


@dataclass
class Lexeme:
    """One token or comment, with its canonical text and its role in the syntax tree."""

    type: str
    text: str
    line: int
    start: int
    end: int
    # Set from the tree: a call's or parameter list's `(` sits right after its name, and a
    # unary minus right before its operand.
    call_paren: bool = False
    unary: bool = False
    # The statement this lexeme begins, if any (one of STATEMENTS).
    starts: str | None = None
    # For a statement's first lexeme: where its last lexeme ends, and the offsets of the
    # lexemes that begin its alignable columns.
    statement_end: int = -1
    columns: tuple[int, ...] = ()
    # Inside a `from M import ...` list: the column its continuation lines align to.
    import_column: int | None = None
    top_level_item: int = -1
    comparable: tuple[str, str] = field(init=False)

    def __post_init__(self) -> None:
        # What must survive formatting: the token's type and its text up to whitespace that
        # the layout owns (inside a quantity, after a comment).
        text = self.text.rstrip() if self.type == COMMENT else _QUANTITY_GAP.sub("", self.text)
        self.comparable = (self.type, text)


@dataclass(frozen=True)
class TopLevelItem:
    kind: str
    start: int
    end: int


@dataclass
class TokenStream:
    lexemes: list[Lexeme]
    items: list[TopLevelItem]


@cache
def _parser() -> Lark:
    from lark import Lark

    from bnet.dsl.lark_frontend import with_contextual_keywords

    parser = Lark.open(
        "bnet.lark",
        rel_to=__file__,
        parser="lalr",
        propagate_positions=True,
        keep_all_tokens=True,
        maybe_placeholders=False,
    )
    return with_contextual_keywords(parser)


def canonical_text(token_type: str, text: str) -> str:
    """A quantity's number and unit one space apart; a comment without trailing blanks."""
    if token_type == "QUANTITY":
        match = re.match(r"([0-9.eE+-]+)[ \t]*(.*)\Z", text)
        assert match is not None
        return f"{match[1]} {match[2]}"
    if token_type == COMMENT:
        return text.rstrip()
    return text


def lex(text: str) -> TokenStream:
    """Every token and comment of `text`; raises ParseError at a syntax error."""
    from lark import Token
    from lark.exceptions import UnexpectedInput

    try:
        tree = _parser().parse(text)
    except UnexpectedInput:
        from bnet.dsl.parser import ParseError, parse

        parse(text)  # raises the diagnostic the compiler would give
        raise ParseError("the formatter cannot parse this text", NO_SPAN) from None
    tokens: list[LarkToken] = sorted(
        tree.scan_values(lambda value: isinstance(value, Token)), key=_start_of
    )
    line_starts = [0] + [match.end() for match in re.finditer("\n", text)]
    lexemes: list[Lexeme] = []
    previous_end = 0
    for token in [*tokens, None]:
        gap_end = len(text) if token is None else _start_of(token)
        for match in _COMMENT.finditer(text, previous_end, gap_end):
            line = bisect_right(line_starts, match.start())
            lexemes.append(
                Lexeme(COMMENT, canonical_text(COMMENT, match[0]), line, match.start(), match.end())
            )
        if token is None:
            break
        lexemes.append(
            Lexeme(
                token.type,
                canonical_text(token.type, str(token)),
                _known(token.line),
                _start_of(token),
                _known(token.end_pos),
            )
        )
        previous_end = _known(token.end_pos)
    stream = TokenStream(lexemes, [])
    _annotate(tree, stream)
    return stream


def _annotate(tree: Tree, stream: TokenStream) -> None:
    from lark import Tree

    by_start = {lexeme.start: lexeme for lexeme in stream.lexemes if lexeme.type != COMMENT}
    for index, item in enumerate(tree.children):
        assert isinstance(item, Tree)
        stream.items.append(TopLevelItem(str(item.data), item.meta.start_pos, item.meta.end_pos))
        for lexeme in stream.lexemes:
            if item.meta.start_pos <= lexeme.start < item.meta.end_pos:
                lexeme.top_level_item = index
    for subtree in tree.iter_subtrees():
        kind = str(subtree.data)
        children = subtree.children
        if kind in ("call", "params"):
            _token_child(children, "(", by_start).call_paren = True
        elif kind == "negate":
            _token_child(children, "-", by_start).unary = True
        if kind in STATEMENTS:
            first = by_start[subtree.meta.start_pos]
            first.starts = kind
            first.statement_end = subtree.meta.end_pos
            first.columns = _columns(kind, children)
        if kind == "import_names":
            _mark_import(subtree, stream.lexemes)


def _token_child(children: list, text: str, by_start: dict[int, Lexeme]) -> Lexeme:
    from lark import Token

    for child in children:
        if isinstance(child, Token) and str(child) == text:
            return by_start[_start_of(child)]
    raise AssertionError(f"no {text!r} among {children}")


def _known(position: int | None) -> int:
    assert position is not None, "lark gives every token of a parse its position"
    return position


def _start_of(child: Tree | LarkToken) -> int:
    from lark import Token

    return _known(child.start_pos) if isinstance(child, Token) else child.meta.start_pos


def _columns(kind: str, children: list) -> tuple[int, ...]:
    """Where the columns begin that consecutive statements of one kind line up on."""
    from lark import Token, Tree

    if kind in ("behavior_decl", "node_decl"):
        return tuple(_start_of(c) for c in children if isinstance(c, Token) and c == "=")
    if kind == "expect_row":
        return tuple(_start_of(c) for c in children if isinstance(c, Token) and c.type == "LINK")
    if kind == "habit":  # `user1 asks every 6 min`: the verbs line up, and the `every`s
        return (_start_of(children[1]), _start_of(children[2]))
    if kind == "weight_row":
        return tuple(_start_of(c) for c in children[2:] if not (isinstance(c, Token) and c == ","))
    if kind == "world_element":
        places = [c for c in children if isinstance(c, Tree) and c.data in ("point", "props")]
        first_point = [c for c in places if c.data == "point"][:1]
        props = [c for c in places if c.data == "props"]
        return tuple(_start_of(c) for c in first_point + props)
    return ()


def _mark_import(subtree: Tree, lexemes: list[Lexeme]) -> None:
    inside = [
        lexeme
        for lexeme in lexemes
        if subtree.meta.start_pos <= lexeme.start < subtree.meta.end_pos
    ]
    keyword = next(index for index, lexeme in enumerate(inside) if lexeme.text == "import")
    head = " ".join(lexeme.text for lexeme in inside[: keyword + 1])
    for lexeme in inside:
        lexeme.import_column = len(head) + 1

"""bnet's own LALR driver over tables that lark computed from the grammar, without lark.

Lark analyses `bnet.lark` once, when the tables are generated (`python -m bnet.dsl.lalr`
writes `lalr_tables.json`); parsing then needs neither lark's import (longer than the
checks of a whole `bnet lint` of tasks/office.bnet) nor its per-token machinery.  The
driver does what lark's contextual lexer, its LALR loop and its tree-shaping wrappers do
(`maybe_placeholders`, `_inlined` rules, `?expand` rules), fused into one loop; the parse
table, the per-state token patterns and the shaping of each rule's children are lark's
own, read from its objects.

Only well-formed text goes this way: at the first token the tables cannot take, `parse`
raises `Rejected` and the caller parses again with lark itself, whose error is the
diagnostic.  A test checks that the stored tables are what lark makes of the grammar now
and that both ways build the same syntax tree.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Callable
from operator import itemgetter
from pathlib import Path
from typing import Any, NamedTuple

from bnet.dsl.syntax import Span

GRAMMAR = Path(__file__).with_name("bnet.lark")
TABLES_FILE = Path(__file__).with_name("lalr_tables.json")

_tuple_new = tuple.__new__


class Token(NamedTuple):
    """A token as the syntax-tree builder sees it: terminal name, text and span."""

    type: str
    text: str
    span: Span


class Rejected(Exception):
    """The text is not in the language (or needs lark's error handling to say why)."""


def grammar_digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ---------------------------------------------------------------------------- generating


def build_tables(lark_parser: Any, grammar_sha256: str) -> dict:
    """Everything the driver needs, as plain data, from a `Lark(parser="lalr",
    maybe_placeholders=True)` instance built without a transformer or a cache."""
    from lark.lexer import PatternStr

    frontend = lark_parser.parser
    table = frontend.parser.parser.parse_table
    contextual = frontend.lexer
    assert lark_parser.options.maybe_placeholders and not lark_parser.options.transformer
    assert lark_parser.lexer_conf.g_regex_flags == 0 and not lark_parser.lexer_conf.use_bytes

    order, actions = _numbered_actions(table, lark_parser.rules)
    regexps, lexers, lexer_of_state = _lexer_tables(contextual, order)
    keyword_types = sorted(
        str(terminal.name)
        for terminal in lark_parser.terminals
        if isinstance(terminal.pattern, PatternStr)
        and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", terminal.pattern.value)
    )
    root = contextual.root_lexer
    return {
        "grammar_sha256": grammar_sha256,
        "start": 0,
        "end": order.index(table.end_states["start"]),
        "rules": _rule_shapes(lark_parser),
        "actions": actions,
        "regexps": dict(sorted(regexps.items())),
        "lexers": lexers,
        "lexer_of_state": lexer_of_state,
        "newline_types": sorted(map(str, root.newline_types)),
        "ignore_types": sorted(map(str, root.ignore_types)),
        "keyword_types": keyword_types,
    }


def _rule_shapes(lark_parser: Any) -> list[tuple]:
    """Per rule, in lark's order: its origin, length, callback name and how lark's wrappers
    shape its children (`expand1`, the children kept, the placeholders appended)."""
    from functools import partial

    from lark.parse_tree_builder import (
        ChildFilterLALR,
        ChildFilterLALR_NoPlaceholders,
        ExpandSingleChild,
    )

    rules = []
    for rule, chain in lark_parser._parse_tree_builder.rule_builders:
        include, append_none, expand1 = None, 0, False
        for wrapper in chain:
            if wrapper is ExpandSingleChild:
                expand1 = True
            elif isinstance(wrapper, partial) and wrapper.func is ChildFilterLALR:
                include = [tuple(item) for item in wrapper.args[0]]
                append_none = wrapper.args[1]
            elif isinstance(wrapper, partial) and wrapper.func is ChildFilterLALR_NoPlaceholders:
                include = [(index, expand, 0) for index, expand in wrapper.args[0]]
            else:
                raise AssertionError(f"a tree-shaping step the driver does not do: {wrapper}")
        name = str(rule.alias or rule.options.template_source or rule.origin.name)
        origin = str(rule.origin.name)
        rules.append((origin, len(rule.expansion), name, expand1, include, append_none))
    assert [rule for rule, _ in lark_parser._parse_tree_builder.rule_builders] == lark_parser.rules
    return rules


def _numbered_actions(table: Any, lark_rules: list) -> tuple[list, list[dict[str, int]]]:
    """Lark's states in the order a walk from the start state meets them, and each one's
    actions: a state number to shift to, or ~rule to reduce by.  Lark numbers its states
    differently in every process; numbered so, the stored tables compare equal to fresh
    ones."""
    from lark.parsers.lalr_analysis import Shift

    rule_index = {rule: index for index, rule in enumerate(lark_rules)}
    start = table.start_states["start"]
    order, number = [start], {start: 0}
    for state in order:
        for symbol in sorted(table.states[state]):
            action, argument = table.states[state][symbol]
            if action is Shift and argument not in number:
                number[argument] = len(order)
                order.append(argument)
    assert len(order) == len(table.states)
    actions = []
    for state in order:
        row = {}
        for symbol, (action, argument) in sorted(table.states[state].items()):
            row[str(symbol)] = number[argument] if action is Shift else ~rule_index[argument]
        actions.append(row)
    return order, actions


def _lexer_tables(contextual: Any, order: list) -> tuple[dict[str, str], list, list[int]]:
    """The contextual lexer's tables: every terminal's regexp, each distinct per-state lexer
    as its groups of terminals and keyword maps, and which lexer each state uses."""
    regexps: dict[str, str] = {}
    lexers: list = []
    lexer_ids: dict[int, int] = {}
    lexer_of_state = []
    for state in order:
        basic = contextual.lexers[state]
        if id(basic) not in lexer_ids:
            scanner = basic.scanner  # builds the alternation and the keyword callbacks
            groups, first = [], 0
            # Python's `re` limits the groups in one pattern, so lark may split a long one.
            for compiled in scanner._mres:
                terminals = scanner.terminals[first : first + len(compiled.groupindex)]
                first += len(terminals)
                for terminal in terminals:
                    regexps[str(terminal.name)] = terminal.pattern.to_regexp()
                names = [str(terminal.name) for terminal in terminals]
                assert _alternation(names, regexps) == compiled.pattern
                groups.append(names)
            assert first == len(scanner.terminals)
            lexer_ids[id(basic)] = len(lexers)
            lexers.append((groups, _keywords(basic)))
        lexer_of_state.append(lexer_ids[id(basic)])
    return regexps, lexers, lexer_of_state


def _keywords(basic: Any) -> dict[str, dict[str, str]]:
    """Per terminal (NAME), the keywords lark's lexer turns its matches into."""
    from lark.lexer import PatternStr, UnlessCallback

    keywords = {}
    for terminal_name, callback in sorted(basic.callback.items()):
        assert isinstance(callback, UnlessCallback), callback
        words = {}
        for terminal in callback.scanner.terminals:
            assert isinstance(terminal.pattern, PatternStr) and not terminal.pattern.flags
            words[str(terminal.pattern.value)] = str(terminal.name)
        keywords[str(terminal_name)] = dict(sorted(words.items()))
    return keywords


def _alternation(names: list[str], regexps: dict[str, str]) -> str:
    """One pattern for several terminals, built as lark builds it."""
    return "|".join(f"(?P<{name}>{regexps[name]})" for name in names)


def tables_from_grammar() -> dict:
    """The tables, computed now with lark from the grammar file."""
    from lark import Lark

    text = GRAMMAR.read_text(encoding="utf-8")
    parser = Lark(text, parser="lalr", maybe_placeholders=True)
    return build_tables(parser, grammar_digest(text))


def tables_json(tables: dict) -> str:
    """The tables as stored: JSON, one state or rule a line, so that a diff is readable."""
    import json

    def lines(key: str) -> str:
        return ",\n".join(json.dumps(item) for item in tables[key])

    head = {key: value for key, value in tables.items() if not isinstance(value, list)}
    lists = [key for key, value in tables.items() if isinstance(value, list)]
    body = ",\n".join(
        [json.dumps(head, indent=1)[1:-2]] + [f'"{key}": [\n{lines(key)}\n]' for key in lists]
    )
    return "{" + body + "\n}\n"


def stored_tables() -> dict:
    """The generated tables if they were made from the grammar as it is now, else fresh ones
    (a grammar edited without regenerating still parses, only slower to start)."""
    import json

    try:
        tables = json.loads(TABLES_FILE.read_text(encoding="utf-8"))
    except OSError:
        return tables_from_grammar()
    if tables.get("grammar_sha256") != grammar_digest(GRAMMAR.read_text(encoding="utf-8")):
        return tables_from_grammar()
    return tables


# ---------------------------------------------------------------------------- parsing


class _Lexer:
    """One parser state's tokens, tried in lark's order.

    Lark matches a state's terminals with one alternation of them all; alternatives are
    tried in order and the first that matches wins, so trying each terminal's own pattern in
    that order finds the same token.  Each terminal is compiled once, on first use, and
    shared by every state whose tokens include it: compiling one alternation per state
    reached cost a `bnet lint` of tasks/office.bnet 30-50 ms, more than its parse."""

    __slots__ = ("_names", "_patterns", "keywords", "match")

    def __init__(
        self, groups: list[list[str]], keywords: dict[str, dict[str, str]], patterns: _Patterns
    ) -> None:
        self._names = [name for names in groups for name in names]
        self._patterns = patterns
        self.keywords = keywords or None
        self.match: Callable[[str, int], re.Match | None] = self._compile_and_match

    def _compile_and_match(self, text: str, pos: int) -> re.Match | None:
        matchers = [self._patterns.matcher(name) for name in self._names]
        if len(matchers) == 1:
            self.match = matchers[0]
        else:

            def match(text: str, pos: int) -> re.Match | None:
                for matcher in matchers:
                    found = matcher(text, pos)
                    if found is not None:
                        return found
                return None

            self.match = match
        return self.match(text, pos)


class _Patterns:
    """Each terminal's pattern as a named group (so that `lastgroup` is its name), compiled
    when a state first needs it."""

    __slots__ = ("_matchers", "_regexps")

    def __init__(self, regexps: dict[str, str]) -> None:
        self._regexps = regexps
        self._matchers: dict[str, Callable[[str, int], re.Match | None]] = {}

    def matcher(self, name: str) -> Callable[[str, int], re.Match | None]:
        found = self._matchers.get(name)
        if found is None:
            found = self._matchers[name] = re.compile(_alternation([name], self._regexps)).match
        return found


class Parser:
    """The driver for one set of tables and one set of rule callbacks.

    `callbacks` maps a rule's name to a function of its shaped children (a list), as lark's
    transformer callbacks would be called; a rule without one is either inlined into its
    parent (names starting with `_`) or always has a single child to pass on.  `terminals`
    maps a terminal's name to a function that makes the value pushed for its tokens (lark's
    terminal callbacks); other tokens are pushed as `Token`s."""

    def __init__(
        self,
        tables: dict,
        callbacks: dict[str, Callable[[list], Any]],
        terminals: dict[str, Callable[[Token], Any]] | None = None,
    ) -> None:
        self.start: int = tables["start"]
        self.end: int = tables["end"]
        self.actions: list[dict[str, int]] = tables["actions"]
        patterns = _Patterns(tables["regexps"])
        lexers = [_Lexer(groups, keywords, patterns) for groups, keywords in tables["lexers"]]
        self.lexers: list[_Lexer] = [lexers[index] for index in tables["lexer_of_state"]]
        self.newline_types = frozenset(tables["newline_types"])
        self.ignore_types = frozenset(tables["ignore_types"])
        self.keyword_types = frozenset(tables["keyword_types"])
        self.terminals = dict(terminals or {})
        # Per rule: (origin, size, reduce), reduce None where the rule passes its one child on.
        self.rules: list[tuple[str, int, Callable[[list], Any] | None]] = [
            (origin, size, _reducer(name, expand1, include, append_none, callbacks, size))
            for origin, size, name, expand1, include, append_none in tables["rules"]
        ]

    # Over C901's 15 on purpose: one loop lexes, shifts and reduces, as it runs once per
    # token and per reduction; split into functions, it would pay a call for each.
    def parse(self, text: str) -> Any:  # noqa: C901
        """The start rule's value for `text`; raises Rejected where lark would raise."""
        actions = self.actions
        lexers = self.lexers
        rules = self.rules
        newline_types = self.newline_types
        ignore_types = self.ignore_types
        keyword_types = self.keyword_types
        terminals = self.terminals
        can_shift = self._can_shift
        state_stack = [self.start]
        value_stack: list = []
        pos, line, line_start, end = 0, 1, 0, len(text)
        at_end = False
        token: Token | None = None
        while True:
            if pos < end:
                lexer = lexers[state_stack[-1]]
                match = lexer.match(text, pos)
                if match is None:
                    raise Rejected
                token_type = match.lastgroup or ""  # every alternative is a named group
                start, pos = pos, match.end()
                start_line, start_column = line, start - line_start + 1
                if token_type in newline_types:
                    newlines = text.count("\n", start, pos)
                    if newlines:
                        line += newlines
                        line_start = text.rindex("\n", start, pos) + 1
                if token_type in ignore_types:
                    continue  # whitespace and comments, two in five matches: no string made
                value = match.group()
                if lexer.keywords is not None:
                    words = lexer.keywords.get(token_type)
                    if words is not None:
                        token_type = words.get(value, token_type)
                if (
                    token_type in keyword_types
                    and not can_shift(state_stack, token_type)
                    and can_shift(state_stack, "NAME")
                ):
                    # A keyword where only a name fits: see lark_frontend._ContextualKeywords.
                    token_type = "NAME"
                token = _tuple_new(
                    Token,
                    (
                        token_type,
                        value,
                        _tuple_new(Span, (start_line, start_column, line, pos - line_start + 1)),
                    ),
                )
            else:
                token_type, token, at_end = "$END", None, True
            while True:
                action = actions[state_stack[-1]].get(token_type)
                if action is None:
                    raise Rejected
                if action >= 0:
                    if at_end:  # lark asserts that the end is never shifted
                        raise Rejected
                    state_stack.append(action)
                    convert = terminals.get(token_type)
                    value_stack.append(
                        token if convert is None or token is None else convert(token)
                    )
                    break
                origin, size, reduce = rules[~action]
                if reduce is None:
                    # The rule passes its one child on: only the state changes.
                    state_stack[-1] = actions[state_stack[-2]][origin]
                else:
                    if size:
                        children = value_stack[-size:]
                        del state_stack[-size:]
                        del value_stack[-size:]
                    else:
                        children = []
                    state_stack.append(actions[state_stack[-1]][origin])
                    value_stack.append(reduce(children))
                if at_end and state_stack[-1] == self.end:
                    return value_stack[-1]

    def _can_shift(self, state_stack: list[int], token_type: str) -> bool:
        """Whether the parser, after the reductions `token_type` calls for, would shift it."""
        actions = self.actions
        action = actions[state_stack[-1]].get(token_type)
        if action is None or action >= 0:  # the usual case, decided without a copy
            return action is not None
        stack = list(state_stack)
        while True:
            action = actions[stack[-1]].get(token_type)
            if action is None:
                return False
            if action >= 0:
                return True
            origin, size, _ = self.rules[~action]
            if size:
                del stack[-size:]
            stack.append(actions[stack[-1]][origin])


def _reducer(
    name: str,
    expand1: bool,
    include: list[tuple[int, bool, int]] | None,
    append_none: int,
    callbacks: dict[str, Callable[[list], Any]],
    size: int,
) -> Callable[[list], Any] | None:
    """A rule's children in, its value out, shaped as lark's wrappers shape them."""
    callback = callbacks.get(name)
    if callback is None and not name.startswith("_") and not expand1:
        raise ValueError(f"no callback for rule {name!r}")
    if include is None:
        return _unfiltered(expand1, size, callback)
    if not append_none and not any(expand or nones for _, expand, nones in include):
        return _picking(name, expand1, [index for index, _, _ in include], callback)
    return _shaping(name, expand1, include, append_none, callback)


def _unfiltered(
    expand1: bool, size: int, callback: Callable[[list], Any] | None
) -> Callable[[list], Any] | None:
    """A rule whose children all stay: None where it passes its one child on."""
    if expand1 and size == 1:
        return None
    if callback is None:
        return _identity  # an inlined rule's children, for its parent to take in
    if not expand1:
        return callback
    return lambda children: children[0] if len(children) == 1 else callback(children)


def _shaping(
    name: str,
    expand1: bool,
    include: list[tuple[int, bool, int]],
    append_none: int,
    callback: Callable[[list], Any] | None,
) -> Callable[[list], Any]:
    """The general shape: children kept, inlined rules' children spliced in, and
    placeholders for what was left out."""

    def reduce(children: list) -> Any:
        shaped: list = []
        for index, expand, nones in include:
            if nones:
                shaped += [None] * nones
            if expand:
                if shaped:
                    shaped += children[index]
                else:  # a left-recursive list grows in place, as in lark
                    shaped = children[index]
            else:
                shaped.append(children[index])
        if append_none:
            shaped += [None] * append_none
        if expand1 and len(shaped) == 1:
            return shaped[0]
        if callback is None:
            if not name.startswith("_"):
                raise ValueError(f"rule {name!r} has {len(shaped)} children and no callback")
            return shaped
        return callback(shaped)

    return reduce


def _picking(
    name: str, expand1: bool, indices: list[int], callback: Callable[[list], Any] | None
) -> Callable[[list], Any]:
    """The common shape, some children dropped (punctuation) and nothing spliced in, with the
    index arithmetic done once here rather than for every reduction."""
    if len(indices) == 1:
        (index,) = indices
        if expand1:
            return lambda children: children[index]
        if callback is None:
            return lambda children: [children[index]]
        return lambda children: callback([children[index]])
    pick = itemgetter(*indices)
    if callback is None:
        if not name.startswith("_"):
            raise ValueError(f"rule {name!r} has {len(indices)} children and no callback")
        return lambda children: list(pick(children))
    return lambda children: callback(list(pick(children)))


def _identity(children: list) -> list:
    return children


def main() -> None:
    TABLES_FILE.write_text(tables_json(tables_from_grammar()), encoding="utf-8")
    print(f"wrote {TABLES_FILE}")


if __name__ == "__main__":
    main()

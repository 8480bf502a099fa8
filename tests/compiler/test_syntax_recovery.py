"""The language front end's promises about broken files: one notion of a line, several
syntax errors per file without cascades, one message for an unknown unit wherever it is
written, and no unused-declaration warning that an error explains."""

from __future__ import annotations

from pathlib import Path

import pytest

from bnet.cli import main
from bnet.compiler import compile_source
from bnet.compiler.diagnostics import Diagnostic, Location
from bnet.compiler.render import render_text
from bnet.dsl.lark_frontend import MAX_SYNTAX_ERRORS
from bnet.dsl.lines import split_lines
from bnet.dsl.parser import UNITS, ParseError, parse
from bnet.dsl.syntax import Span

WANDER = """\
from std import space_attraction

behavior explore = space_attraction()

fusion wander {
    uses explore
    weights { default: 1.0 }
    goal false
}

task T0 "Wander" { priority low idle wander }
"""


def _diagnostics(text: str, *, lint: bool = True) -> list[Diagnostic]:
    return compile_source(text, "case.bnet", lint=lint, lower=False).diagnostics


def _lint(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str) -> tuple[int, str]:
    path = tmp_path / "case.bnet"
    path.write_text(text, encoding="utf-8", newline="")
    code = main(["lint", str(path)])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


# ---------------------------------------------------------------------------- lines

OTHER_LINE_BREAKS = ["\f", "\v", "\x1c", "\x1d", "\x1e", "\x85", "\u2028", "\u2029"]


@pytest.mark.parametrize("character", OTHER_LINE_BREAKS, ids=repr)
def test_characters_that_other_tools_break_lines_at_do_not_move_the_excerpt(
    character: str,
) -> None:
    text = f"# a comment {character} with it\n{WANDER}behavior b = nowhere()\n"
    (diagnostic,) = [item for item in _diagnostics(text) if item.severity.value == "error"]
    assert diagnostic.location.span.line == 13
    rendered = render_text([diagnostic], lambda _: text)
    assert "13 | behavior b = nowhere()" in rendered
    assert character not in rendered


@pytest.mark.parametrize("character", [c for c in OTHER_LINE_BREAKS if c != "\f"], ids=repr)
def test_such_a_character_in_code_is_an_error_at_its_position(character: str) -> None:
    text = f"target a\ntarget b{character} c\n"
    (diagnostic,) = _diagnostics(text)
    assert diagnostic.code.code == "E001"
    assert diagnostic.message == f"unexpected character {character!r}"
    assert tuple(diagnostic.location.span)[:2] == (2, 9)
    assert diagnostic.hint is not None and "\\r\\n" in diagnostic.hint
    rendered = render_text([diagnostic], lambda _: text)
    assert "2 | target b  c" in rendered
    assert "  |         ^" in rendered


def test_form_feed_is_whitespace() -> None:
    assert _diagnostics(WANDER.replace("\n\nfusion", "\n\f\nfusion")) == []


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"], ids=repr)
def test_every_line_end_counts_alike(newline: str) -> None:
    text = (WANDER + "behavior b = nowhere()\n").replace("\n", newline)
    (diagnostic,) = [item for item in _diagnostics(text) if item.severity.value == "error"]
    assert tuple(diagnostic.location.span)[:2] == (12, 14)
    assert "12 | behavior b = nowhere()" in render_text([diagnostic], lambda _: text)


@pytest.mark.parametrize("character", OTHER_LINE_BREAKS, ids=repr)
def test_allow_comments_count_lines_as_the_parser_does(character: str) -> None:
    text = f"# {character}\n{WANDER}target spare  # bnet: allow W101\n"
    assert _diagnostics(text) == []
    unsilenced = text.replace("# bnet: allow W101", "")
    (warning,) = _diagnostics(unsilenced)
    assert warning.code.code == "W101"
    assert warning.location.span.line == 13


def test_split_lines_is_the_parsers_notion_of_a_line() -> None:
    assert split_lines("a\nb\r\nc\rd\x85e\u2028f\n") == ["a", "b", "c", "d\x85e\u2028f"]


# ---------------------------------------------------------------------------- syntax errors

BROKEN = """\
from std import space_attraction, laser_avoid

behavior explore = space_attraction(
behavior avoid = laser_avoid() when
target a b

fusion wander {
    uses explore
    weights { default: 1.0 }
    goal false
}

task T0 "Wander" { priority low idle wander ; }
"""


def test_each_broken_declaration_gets_its_own_syntax_error() -> None:
    diagnostics = _diagnostics(BROKEN)
    assert [item.code.code for item in diagnostics] == ["E001"] * 4
    assert [(tuple(item.location.span)[:2], item.message) for item in diagnostics] == [
        ((4, 1), "expected ')' to close the '(' opened at line 3, column 36, found 'behavior'"),
        ((5, 1), "'target' begins a new declaration, but the one before it is unfinished"),
        ((5, 10), "expected ',', 'behavior', 'from', 'fusion', 'import', 'interaction' or "
         "another keyword, found 'b'"),
        ((13, 45), "unexpected character ';'"),
    ]  # fmt: skip


def test_an_open_block_is_one_error_not_a_cascade() -> None:
    text = WANDER.replace("    goal false\n}\n", "    goal false\n") + "target a\n"
    (diagnostic,) = _diagnostics(text)
    assert diagnostic.message.startswith("expected '}' to close the block opened at line 5")


def test_syntax_errors_stop_at_the_cap() -> None:
    text = "".join(f"target t{index} ;\n" for index in range(MAX_SYNTAX_ERRORS + 10))
    diagnostics = _diagnostics(text)
    assert len(diagnostics) == MAX_SYNTAX_ERRORS
    assert [item.location.span.line for item in diagnostics] == list(
        range(1, MAX_SYNTAX_ERRORS + 1)
    )


def test_a_file_with_syntax_errors_gets_only_its_syntax_pass() -> None:
    """What an error swallowed is not reported missing: `wander` is declared in the broken
    part, and no E201 says it is not."""
    text = WANDER.replace("fusion wander {", "fusion wander { ;")
    assert [item.code.code for item in _diagnostics(text)] == ["E001"]


def test_parse_error_carries_the_errors_after_the_first() -> None:
    with pytest.raises(ParseError) as caught:
        parse(BROKEN)
    assert [error.span.line for error in caught.value.all_errors] == [4, 5, 5, 13]


def test_lint_reports_several_syntax_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = _lint(tmp_path, capsys, BROKEN)
    assert code == 1
    assert err.count("error[E001]") == 4
    assert "case.bnet:13:45: error[E001]: unexpected character ';'" in err
    assert err.endswith("1 file(s) checked: 4 errors\n")


# ---------------------------------------------------------------------------- units

UNIT_HELP = "units are m, cm, mm, s, ms, min, deg, rad and m/s"


@pytest.mark.parametrize(
    ("line", "column"),
    [
        ("behavior avoid = laser_avoid() when nearest_obstacle < 0.9 km", 60),
        ("behavior avoid = laser_avoid(safe_distance: 0.8 km)", 49),
        ("predicate far = nearest_obstacle > 2km", 37),
        ("interaction { approach_distance: 1 km }", 36),
        ("scenario s { at 5 sec: p show kneeling }", 19),
    ],
)
def test_an_unknown_unit_gets_the_one_unit_message_wherever_it_is(line: str, column: int) -> None:
    text = f"from std import laser_avoid, nearest_obstacle\n\n{line}\n"
    units = [item for item in _diagnostics(text) if "unit" in item.message]
    assert len(units) == 1, units
    (diagnostic,) = units
    assert diagnostic.code.code == "E001"
    assert diagnostic.message.startswith("unknown unit '")
    assert tuple(diagnostic.location.span)[:2] == (3, column)
    assert diagnostic.hint is not None and diagnostic.hint.startswith(UNIT_HELP)


def test_every_unknown_unit_is_reported() -> None:
    text = WANDER + "behavior a = laser_avoid(safe_distance: 1 km) when open_space > 2 ft\n"
    messages = [item.message for item in _diagnostics(text)]
    assert messages == ["unknown unit 'km'", "unknown unit 'ft'"]


@pytest.mark.parametrize(
    "text",
    [
        "predicate p = nearest_obstacle < 2 and holding",
        "predicate p = 1 < 2 or 3 > 1e3",
        "interaction { request_after: 2 s approach_distance: 1 m }",
        "interaction { request_after: 2 approach_distance: 1 }",
        "world w { bounds (0 m, 0 m) to (5 m, 5 m) robot (1 m, 1 m) box b (2 m, 2 m) { h: 1 } }",
    ],
)
def test_what_follows_a_number_is_a_unit_only_where_it_could_be(text: str) -> None:
    parse("from std import nearest_obstacle, holding\n" + text + "\n")


def test_the_parsers_units_are_the_checkers() -> None:
    from bnet.compiler.types import UNITS as CHECKED

    assert set(CHECKED) == UNITS


# ---------------------------------------------------------------------------- knock-on

SEEEK = """\
from std import goal_attraction, space_attraction, visible, near

target a

behavior seek(t: target) = goal_attraction(goal: t) when visible(t)
behavior explore = space_attraction()
behavior spare = space_attraction()

fusion visit(t: target) {
    uses seeek(t), explore
    weights {
        1x: 0.9, 0.1
        default: 0.0, 1.0
    }
    goal near(t, 1 m)
}

fusion wander {
    uses explore
    weights { default: 1.0 }
    goal false
}

task T0 "Wander" { priority low idle wander }
task T1 "Visit" { priority high visit(a) }
"""


def test_a_name_an_error_suggests_is_not_called_unused() -> None:
    diagnostics = _diagnostics(SEEEK)
    errors = [item for item in diagnostics if item.severity.value == "error"]
    assert [(item.code.code, item.hint) for item in errors] == [("E201", "did you mean 'seek'?")]
    unused = [item.message for item in diagnostics if item.code.code == "W101"]
    # The one declaration nothing mentions is still reported.
    assert unused == ["behavior 'spare' is declared but never used"]


def test_a_name_used_where_an_error_stopped_the_checks_is_not_called_unused() -> None:
    text = SEEEK.replace("seeek(t)", "seek(t)").replace("goal near(t, 1 m)", "goal near(t)")
    diagnostics = _diagnostics(text)
    assert {item.code.code for item in diagnostics if item.severity.value == "error"}
    unused = [item.message for item in diagnostics if item.code.code == "W101"]
    assert unused == ["behavior 'spare' is declared but never used"]


def test_no_keyword_is_taken_for_a_unit() -> None:
    """The unit pattern lists the keywords it must not take for units: all of them."""
    import re

    from lark import Lark
    from lark.lexer import PatternStr

    from bnet.dsl import lalr

    grammar = Lark.open(str(lalr.GRAMMAR), parser="lalr", maybe_placeholders=True)
    keywords = {
        terminal.pattern.value
        for terminal in grammar.terminals
        if isinstance(terminal.pattern, PatternStr) and terminal.pattern.value.isidentifier()
    }
    pattern = lalr.stored_tables()["regexps"]["QUANTITY"]
    excluded = re.search(r"\(\?!\(([a-z|]+)\)", pattern)
    assert excluded is not None
    assert set(excluded[1].split("|")) == keywords


@pytest.mark.parametrize("column", [5, 400, 2990])
def test_a_long_line_is_shown_around_the_place(column: int) -> None:
    from bnet.compiler.render import EXCERPT_WIDTH

    line = "".join(f"w{index:05d} " for index in range(430))[:3000]
    start = line.index(" ", column) + 1  # the word after `column`
    if start >= len(line) - 6:
        start = line.rindex(" ", 0, column) + 1
    word = line[start : start + 6]
    text = f"target a\n{line}\n"
    diagnostic = Diagnostic(
        _diagnostics("target a\nbehavior b = nowhere()\n")[0].code,
        "a message",
        Location("case.bnet", Span(2, start + 1, 2, start + 7)),
    )
    _, _, shown, underline, *_ = render_text([diagnostic], lambda _: text).splitlines()
    shown, underline = shown.split(" | ", 1)[1], underline.split(" | ", 1)[1]
    assert len(shown) <= EXCERPT_WIDTH + 6
    caret = underline.index("^")
    assert underline.count("^") == 6
    assert shown[caret : caret + 6] == word

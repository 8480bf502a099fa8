"""The formatter: meaning and comments kept, one layout whatever the spacing, idempotent.

Programs: every valid golden program (with the modules they import), the tasks, and, as
property tests, those programs re-spaced at random and mutated line-wise.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bnet import ir
from bnet.compiler import compile_source
from bnet.dsl.format import LayoutChangedTokens, check_same_tokens, format_source
from bnet.dsl.format_tokens import COMMENT, lex
from bnet.dsl.parser import ParseError, parse

REPO = Path(__file__).resolve().parents[2]
VALID = sorted((REPO / "tests" / "golden" / "valid").rglob("*.bnet"))
TASKS = sorted((REPO / "tasks").glob("*.bnet"))
PROGRAMS = VALID + TASKS
TEXTS = {path: path.read_text(encoding="utf-8") for path in PROGRAMS}
# A comment is a `#` outside a string, to the end of its line.
_COMMENT_OR_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"|(#[^\n]*)')


def _name(path: Path) -> str:
    return str(path.relative_to(REPO))


@pytest.fixture(autouse=True)
def _from_the_repository(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)


def _meaning(text: str, path: Path) -> dict:
    result = compile_source(text, _name(path))
    assert result.program is not None, result.diagnostics
    document = json.loads(ir.dump_json(result.program))
    assert document.pop("source_sha256")
    return document


def _comments(text: str) -> list[str]:
    return [match[1].rstrip() for match in _COMMENT_OR_STRING.finditer(text) if match[1]]


@pytest.mark.parametrize("path", [p for p in PROGRAMS if "modules" not in p.parts], ids=_name)
def test_formatting_keeps_the_compiled_program(path: Path) -> None:
    text = TEXTS[path]
    assert _meaning(format_source(text), path) == _meaning(text, path)


@pytest.mark.parametrize("path", PROGRAMS, ids=_name)
def test_formatting_twice_changes_nothing(path: Path) -> None:
    once = format_source(TEXTS[path])
    assert format_source(once) == once


@pytest.mark.parametrize("path", PROGRAMS, ids=_name)
def test_every_comment_survives_in_order(path: Path) -> None:
    text = TEXTS[path]
    assert _comments(format_source(text)) == _comments(text)


@pytest.mark.parametrize("path", PROGRAMS, ids=_name)
def test_the_programs_are_formatted(path: Path) -> None:
    assert format_source(TEXTS[path]) == TEXTS[path], f"run: bnet fmt {_name(path)}"


def test_layout_of_a_messy_program() -> None:
    messy = (
        "from std import space_attraction ,visible,near\n"
        "target   t\n"
        "behavior explore=space_attraction( )\n"
        "behavior seek = space_attraction()   when visible( t )and near(t,2m)\n"
        "fusion f{\n"
        "uses explore,seek\n"
        "  weights {\n"
        "    # explore seek\n"
        "  1x:1.0,0.0 # first\n"
        "   default :  0.5 , 0.25   # second\n"
        "  }\n"
        "\n\n\n"
        "  goal not(- 1 m < -2m)\n"
        "}\n"
    )
    assert format_source(messy) == (
        "from std import space_attraction, visible, near\n"
        "\n"
        "target t\n"
        "\n"
        "behavior explore = space_attraction()\n"
        "behavior seek    = space_attraction() when visible(t) and near(t, 2 m)\n"
        "\n"
        "fusion f {\n"
        "    uses explore, seek\n"
        "    weights {\n"
        "        # explore seek\n"
        "        1x:      1.0, 0.0   # first\n"
        "        default: 0.5, 0.25  # second\n"
        "    }\n"
        "\n"
        "    goal not (-1 m < -2 m)\n"
        "}\n"
    )


def test_long_import_lists_are_refilled_under_the_first_name() -> None:
    names = ", ".join(f"name_{index:02}" for index in range(14))
    text = format_source(f"from std import {names}\n")
    lines = text.splitlines()
    assert len(lines) == 2 and all(len(line) <= 100 for line in lines)
    assert lines[1].startswith(" " * len("from std import ") + "name_")
    assert format_source(text.replace("\n ", " ")) == text


def test_continuation_lines_hang_and_blocks_indent() -> None:
    text = (
        "scenario s {\non T1 started: ann approach within 1 m,\nshow kneeling for 3 s, leave\n}\n"
    )
    assert format_source(text).splitlines()[2] == "            show kneeling for 3 s, leave"


def test_a_changed_token_is_caught() -> None:
    with pytest.raises(LayoutChangedTokens):
        check_same_tokens("target a, b\n", "target a, c\n")
    with pytest.raises(LayoutChangedTokens):
        check_same_tokens("target a  # x\n", "target a\n")
    check_same_tokens("behavior e = f(x: 2m)  # y   \n", "behavior e = f(x: 2 m) # y\n")


# ---------------------------------------------------------------------------- properties

PROPERTY = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
_QUANTITY = re.compile(r"([0-9.eE+-]+?)[ \t]*(m/s|min|mm|cm|ms|deg|rad|m|s)")
_BLANKS = st.sampled_from([" ", "  ", "\t", "   ", " \t "])


def _respaced(text: str, data: st.DataObject) -> str:
    """The same tokens and the same line breaks, with random spacing, indentation and
    numbers of blank lines (where there was at least one)."""
    lexemes = lex(text).lexemes
    parts: list[str] = []
    previous_end = 0
    for lexeme in lexemes:
        gap = text[previous_end : lexeme.start]
        newlines = gap.count("\n")
        if newlines:
            count = 1 if newlines == 1 else data.draw(st.integers(2, 4))
            parts.append("\n" * count + data.draw(st.sampled_from(["", " ", "\t", "      "])))
        elif gap or previous_end == 0:
            parts.append(data.draw(_BLANKS) if previous_end else "")
        elif data.draw(st.booleans()) and lexeme.type != "COMMENT":
            parts.append(data.draw(_BLANKS))  # room where the writer left none
        word = text[lexeme.start : lexeme.end]
        if lexeme.type == "QUANTITY":
            quantity = _QUANTITY.fullmatch(word)
            assert quantity is not None, word
            number, unit = quantity.groups()
            word = number + data.draw(st.sampled_from(["", " ", "  ", "\t"])) + unit
        parts.append(word + (data.draw(_BLANKS) if lexeme.type == COMMENT else ""))
        previous_end = lexeme.end
    return "".join(parts) + "\n"


@PROPERTY
@given(data=st.data(), path=st.sampled_from(PROGRAMS))
def test_respaced_programs_format_alike(data: st.DataObject, path: Path) -> None:
    text = TEXTS[path]
    respaced = _respaced(text, data)
    check_same_tokens(text, respaced)
    assert format_source(respaced) == format_source(text)


def _mutated(text: str, data: st.DataObject) -> str:
    lines = text.split("\n")
    for _ in range(data.draw(st.integers(1, 4))):
        index = data.draw(st.integers(0, len(lines) - 1))
        kind = data.draw(st.sampled_from(["join", "split", "duplicate", "delete", "indent"]))
        if kind == "join" and index + 1 < len(lines):
            lines[index : index + 2] = [lines[index] + " " + lines[index + 1]]
        elif kind == "split" and " " in lines[index].strip():
            spaces = [i for i, char in enumerate(lines[index]) if char == " "]
            cut = data.draw(st.sampled_from(spaces))
            lines[index : index + 1] = [lines[index][:cut], lines[index][cut + 1 :]]
        elif kind == "duplicate":
            lines.insert(index, lines[index])
        elif kind == "delete":
            del lines[index]
        else:
            lines[index] = " " * data.draw(st.integers(0, 9)) + lines[index]
    return "\n".join(lines)


@PROPERTY
@given(data=st.data(), path=st.sampled_from(PROGRAMS))
def test_any_parsable_layout_keeps_its_tokens_and_settles_at_once(
    data: st.DataObject, path: Path
) -> None:
    text = _mutated(TEXTS[path], data)
    try:
        parse(text)
    except ParseError:
        return
    formatted = format_source(text)
    check_same_tokens(text, formatted)
    assert _comments(formatted) == _comments(text)
    assert format_source(formatted) == formatted


DOC_EXAMPLES = [
    (str(path.relative_to(REPO)), example)
    for path in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
    for example in re.findall(r"```bnet\n(.*?)```", path.read_text(encoding="utf-8"), re.S)
]


@pytest.mark.parametrize(
    ("document", "example"), DOC_EXAMPLES, ids=[doc for doc, _ in DOC_EXAMPLES]
)
def test_the_documentation_examples_are_formatted(document: str, example: str) -> None:
    assert format_source(example) == example, f"an example in {document} is not formatted"


def test_an_import_list_with_a_comment_keeps_its_lines() -> None:
    text = (
        "from std import space_attraction, visible,  # bnet: allow W101\n"
        "                near\n"
        "\n"
        "# bnet: allow W101\n"
        "from std import kneeling,\n"
        "                standing\n"
    )
    assert format_source(text) == text


def test_a_line_opening_two_brackets_indents_the_next_by_one_level() -> None:
    text = (
        "world w {\n"
        "room r (0 m, 0 m) to (1 m, 1 m) { doors: [\n"
        "(1 m, 1 m),\n"
        "] }\n"
        "}\n"
        "behavior b = f(\n"
        "a: 1,\n"
        ") when x\n"
    )
    assert format_source(text).splitlines()[2:4] == ["        (1 m, 1 m),", "    ] }"]
    assert format_source(text).splitlines()[-3:] == ["behavior b = f(", "    a: 1,", ") when x"]


def test_the_statement_kinds_the_layout_knows_are_rules_of_the_grammar() -> None:
    from bnet.dsl.format_tokens import STATEMENTS, _parser

    rules = {str(rule.alias or rule.origin.name) for rule in _parser().rules}
    assert STATEMENTS - rules == set()

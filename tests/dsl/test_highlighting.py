"""The TextMate grammar (dsl/bnet.tmLanguage.json), run by a TextMate engine with Oniguruma, the
regular expressions VS Code uses: every character of every golden program gets a scope, the
VS Code extension ships the same grammar, and the main constructs get the scopes themes color.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
GRAMMAR = REPO / "dsl" / "bnet.tmLanguage.json"
PROGRAMS = sorted((REPO / "tests" / "golden").rglob("*.bnet")) + sorted(
    (REPO / "tasks").glob("*.bnet")
)
# Characters outside the language, which a grammar rightly leaves without a scope.
NOT_IN_THE_LANGUAGE = {
    "E001_semicolon.bnet": [(1, ";")],
    "E001_single_quotes.bnet": [(1, "'"), (1, "'")],
    "E001_several_syntax_errors.bnet": [(16, "'"), (16, "'")],
    "E001_stray_character.bnet": [(3, "@")],
}

Scopes = list[tuple[int, int, str, list[str]]]  # line (1-based), column (0-based), text, scopes


@pytest.fixture(scope="module")
def tokenize(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Callable[[str], Scopes]]:
    # The engine makes a cache folder in the working folder when imported: not in the tree.
    here = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("textmate"))
    try:
        from textmate_grammar.parsers.base import LanguageParser
    finally:
        os.chdir(here)
    logging.getLogger("textmate_grammar").setLevel(logging.ERROR)
    parser = LanguageParser(json.loads(GRAMMAR.read_text(encoding="utf-8")))

    def run(text: str) -> Scopes:
        element = parser.parse_string(text)
        assert element is not None
        return [
            (line + 1, column, part, scopes) for (line, column), part, scopes in element.flatten()
        ]

    yield run


def _unscoped(text: str, tokens: Scopes) -> list[tuple[int, str]]:
    lines = text.split("\n")
    covered: list[set[int]] = [set() for _ in lines]
    for line, column, part, scopes in tokens:
        if len(scopes) > 1:  # more than the file's own source.bnet
            covered[line - 1].update(range(column, column + len(part)))
    return [
        (number, char)
        for number, line in enumerate(lines, start=1)
        for column, char in enumerate(line)
        if not char.isspace() and column not in covered[number - 1]
    ]


@pytest.mark.parametrize("path", PROGRAMS, ids=lambda path: str(path.relative_to(REPO)))
def test_every_character_of_a_program_is_scoped(
    path: Path, tokenize: Callable[[str], Scopes]
) -> None:
    text = path.read_text(encoding="utf-8")
    assert _unscoped(text, tokenize(text)) == NOT_IN_THE_LANGUAGE.get(path.name, [])


def _scopes_of(tokens: Scopes, text: str) -> list[str]:
    for _, _, part, scopes in tokens:
        if part == text:
            return scopes
    raise AssertionError(f"no token {text!r} in {[part for _, _, part, _ in tokens]}")


def test_the_constructs_get_the_scopes_themes_color(tokenize: Callable[[str], Scopes]) -> None:
    text = (
        'task T1 "Fetch, then dock" { priority high fetch -> dock }  # bnet: allow W106\n'
        "behavior avoid = laser_avoid(safe_distance: 0.45 m) when nearest_obstacle < 0.9 m\n"
        "fusion f {\n"
        "    weights {\n"
        "        1x0:     0.5, 0.25, -1e3\n"
        "        default: 1, 0, 0  # last\n"
        "    }\n"
        "}\n"
    )
    tokens = tokenize(text)
    expected = {
        "task": "storage.type.bnet",
        "T1": "entity.name.function.bnet",
        '"': "string.quoted.double.bnet",
        "high": "support.constant.bnet",
        "->": "keyword.operator.link.bnet",
        "bnet: allow": "keyword.other.directive.allow.bnet",
        "W106": "constant.other.diagnostic-code.bnet",
        "laser_avoid": "entity.name.function.call.bnet",
        "0.45": "constant.numeric.bnet",
        "m": "keyword.other.unit.bnet",
        "when": "keyword.other.bnet",
        "<": "keyword.operator.comparison.bnet",
        "weights": "keyword.other.weights.bnet",
        "1x0": "constant.other.applicability-pattern.bnet",
        "default": "constant.other.applicability-pattern.bnet",
        "-1e3": "constant.numeric.bnet",
        "#": "punctuation.definition.comment.bnet",
    }
    assert {
        part: scope for part, scope in expected.items() if scope in _scopes_of(tokens, part)
    } == (expected)
    assert "meta.weights.bnet" in _scopes_of(tokens, "0.25")


def test_a_population_block_is_highlighted(tokenize: Callable[[str], Scopes]) -> None:
    tokens = tokenize("scenario s {\n    population {\n        ann asks every 6 min\n    }\n}\n")
    assert "keyword.other.bnet" in _scopes_of(tokens, "population")
    assert "keyword.other.bnet" in _scopes_of(tokens, "every")


def test_the_vscode_extension_ships_the_same_grammar() -> None:
    copy = REPO / "editors" / "vscode" / "syntaxes" / "bnet.tmLanguage.json"
    assert copy.read_text(encoding="utf-8") == GRAMMAR.read_text(encoding="utf-8"), (
        f"copy {GRAMMAR.relative_to(REPO)} to {copy.relative_to(REPO)}"
    )


def test_the_grammar_is_shipped_in_the_package() -> None:
    from importlib.resources import files

    assert (files("bnet.dsl") / "bnet.tmLanguage.json").is_file()
    assert json.loads((files("bnet.dsl") / "bnet.tmLanguage.json").read_text())["scopeName"] == (
        "source.bnet"
    )

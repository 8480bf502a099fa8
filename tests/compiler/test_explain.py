"""`bnet explain`: every code explained, every example doing what it says, the docs agreeing."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from bnet.cli import main
from bnet.compiler import codes, compile_source
from bnet.compiler.explanations import all_explanations
from bnet.dsl.format import format_source

REPO = Path(__file__).resolve().parents[2]
EXPLAINED = all_explanations()
# E002 is about a file that cannot be read: no source text can show it.
WITHOUT_EXAMPLES = {"E002"}
EXAMPLES = [
    (code, kind, text)
    for code, item in EXPLAINED.items()
    for kind, text in (("wrong", item.wrong), ("right", item.right))
    if text is not None
]


def test_every_code_is_explained_under_its_own_title() -> None:
    assert {code: item.title for code, item in EXPLAINED.items()} == {
        code: value.title for code, value in codes.ALL_CODES.items()
    }
    for code, item in EXPLAINED.items():
        assert item.text.strip(), code
        if code not in WITHOUT_EXAMPLES:
            assert item.wrong and item.right, f"{code} needs a wrong and a right example"


@pytest.mark.parametrize(
    ("code", "kind", "text"), EXAMPLES, ids=[f"{code}-{kind}" for code, kind, _ in EXAMPLES]
)
def test_each_example_reports_what_it_claims(
    code: str, kind: str, text: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # an example that imports a file finds none here
    reported = [
        item.code.code for item in compile_source(text, "example.bnet", lint=True).diagnostics
    ]
    if kind == "wrong":
        assert code in reported
    else:
        assert [found for found in reported if found.startswith("E")] == []
        assert code not in reported


PARSABLE = [example for example in EXAMPLES if example[:2] != ("E001", "wrong")]


@pytest.mark.parametrize(
    ("code", "kind", "text"), PARSABLE, ids=[f"{code}-{kind}" for code, kind, _ in PARSABLE]
)
def test_each_example_is_formatted(code: str, kind: str, text: str) -> None:
    assert format_source(text) == text, f"{code}'s {kind} example"


def test_the_reference_lists_the_codes_explained() -> None:
    doc = (REPO / "docs" / "language.md").read_text(encoding="utf-8")
    rows = dict(re.findall(r"^\| ([EW]\d{3}) \| ([^|]+?) \|", doc, re.M))
    assert rows == {code: item.title for code, item in EXPLAINED.items()}


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return code, captured.out, captured.err


def test_explain_prints_the_explanation_and_both_examples(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, _ = _run(capsys, "explain", "e302")
    assert code == 0
    assert out.startswith("E302: number without a unit (error)\n\n")
    assert "Wrong:\n\n    from std import" in out
    assert "    behavior avoid = laser_avoid() when nearest_obstacle < 0.9 m\n" in out


def test_an_unknown_code_is_a_usage_error_with_a_suggestion(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, err = _run(capsys, "explain", "E21")
    assert (code, out) == (2, "")
    assert err == "error: there is no diagnostic code 'E21'\n  hint: did you mean 'E201'?\n"


def test_explain_without_a_code_lists_them_all(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, "explain")
    assert code == 0
    assert [line.split()[0] for line in out.splitlines()] == list(codes.ALL_CODES)

"""`bnet lint --format sarif|github`: code-scanning logs and CI annotations, at the same places
as the JSON records."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from bnet.cli import main
from bnet.compiler import codes

GOLDEN = Path(__file__).resolve().parents[2] / "tests" / "golden"
# Several diagnostics, with related locations, notes and hints.
CASES = ["invalid/E202_duplicate_name.bnet", "invalid/E201_undefined_name.bnet"]
LEVELS = {"error", "warning", "note", "none"}
_GITHUB = re.compile(
    r"::(error|warning) file=([^,]+),line=(\d+),col=(\d+),endLine=(\d+),endColumn=(\d+),"
    r"title=([EW]\d{3})::(.+)"
)


@pytest.fixture(autouse=True)
def _in_golden(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(GOLDEN)


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return code, captured.out, captured.err


def _records(capsys: pytest.CaptureFixture[str], path: str) -> list[dict]:
    return json.loads(_run(capsys, "lint", "--format", "json", path)[1])


def _check_region(region: dict) -> None:
    assert region["startLine"] >= 1 and region["startColumn"] >= 1
    assert (region["endLine"], region["endColumn"]) > (region["startLine"], region["startColumn"])


@pytest.mark.parametrize("path", CASES)
def test_sarif_is_a_sarif_2_1_0_log_with_a_rule_per_code(
    path: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, _ = _run(capsys, "lint", "--format", "sarif", path)
    assert code == 1
    log = json.loads(out)
    assert log["version"] == "2.1.0"
    assert log["$schema"].endswith("sarif-2.1.0.json")
    (run,) = log["runs"]
    driver = run["tool"]["driver"]
    assert driver["name"] == "bnet" and driver["version"]
    rules = driver["rules"]
    assert [rule["id"] for rule in rules] == list(codes.ALL_CODES)
    for rule in rules:
        assert rule["shortDescription"]["text"] == codes.ALL_CODES[rule["id"]].title
        assert rule["fullDescription"]["text"] and rule["help"]["text"]
        assert rule["defaultConfiguration"]["level"] in LEVELS
    records = _records(capsys, path)
    assert len(run["results"]) == len(records) > 1
    for result, record in zip(run["results"], records, strict=True):
        assert rules[result["ruleIndex"]]["id"] == result["ruleId"] == record["code"]
        assert result["level"] == record["severity"]
        assert result["message"]["text"].startswith(record["message"])
        (location,) = result["locations"]
        physical = location["physicalLocation"]
        assert physical["artifactLocation"]["uri"] == path
        region = physical["region"]
        _check_region(region)
        assert (region["startLine"], region["startColumn"]) == (record["line"], record["column"])
        assert (region["endLine"], region["endColumn"]) == (
            record["end_line"],
            record["end_column"],
        )
        for number, related in enumerate(result.get("relatedLocations", [])):
            assert related["id"] == number and related["message"]["text"]
            _check_region(related["physicalLocation"]["region"])
    if "E202" in path:  # a duplicate points back at the first declaration
        assert any("relatedLocations" in result for result in run["results"])


def test_sarif_of_a_clean_file_has_no_results(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(capsys, "lint", "--format", "sarif", "valid/minimal.bnet")
    assert code == 0
    assert json.loads(out)["runs"][0]["results"] == []


def test_github_annotations_name_file_line_column_and_code(
    capsys: pytest.CaptureFixture[str],
) -> None:
    path = "invalid/E201_undefined_name.bnet"
    code, out, _ = _run(capsys, "lint", "--format", "github", path)
    assert code == 1
    records = _records(capsys, path)
    lines = out.splitlines()
    assert len(lines) == len(records) > 1
    for line, record in zip(lines, records, strict=True):
        match = _GITHUB.fullmatch(line)
        assert match, line
        level, file, *numbers, title, message = match.groups()
        assert (level, file, title) == (record["severity"], path, record["code"])
        where = ("line", "column", "end_line", "end_column")
        assert [int(number) for number in numbers] == [record[key] for key in where]
        assert "\n" not in message and message.startswith(record["message"].replace("%", "%25"))
    assert "%0Ahelp: did you mean 'dock'?" in out


def test_github_escapes_what_would_end_a_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    odd = tmp_path / "a,b: 100%.bnet"
    odd.write_text("target t\n", encoding="utf-8")
    code, out, _ = _run(capsys, "lint", "--format", "github", str(odd))
    assert code == 0
    (line,) = out.splitlines()
    assert line.startswith("::warning file=")
    assert "a%2Cb%3A 100%25.bnet,line=1,col=8,endLine=1,endColumn=9,title=W101::" in line


def test_compile_keeps_its_own_formats(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run(capsys, "compile", "--format", "sarif", "valid/minimal.bnet")
    assert code == 2 and "invalid choice: 'sarif'" in err

"""Golden tests: every program under tests/golden/ against the output pinned beside it.

- valid/NAME.bnet      -> valid/NAME.ir.json: exactly what `bnet compile valid/NAME.bnet`
  writes, run from tests/golden so that the paths in it are relative.
- invalid/NAME.bnet    -> invalid/NAME.diagnostics.txt: exactly what `bnet lint
  invalid/NAME.bnet` prints (errors and warnings, then the summary), run from tests/golden.
- tasks/office.bnet    -> office.ir.json: the paper's experiment, compiled from the repository
  root as `bnet compile tasks/office.bnet`.

Subfolders (valid/modules/, invalid/modules/) hold files that the cases import; they are not
cases themselves.  `pytest --update-golden` rewrites the expected files; a failing test prints
the command that would rewrite its file and a unified diff.
"""

from __future__ import annotations

import difflib
import re
from pathlib import Path

import pytest

from bnet import ir
from bnet.cli import main
from bnet.compiler import codes

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "golden"
VALID = sorted((GOLDEN / "valid").glob("*.bnet"))
INVALID = sorted((GOLDEN / "invalid").glob("*.bnet"))


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _check(expected_path: Path, actual: str, update: bool, request: pytest.FixtureRequest) -> None:
    if update:
        expected_path.write_text(actual, encoding="utf-8")
        return
    if not expected_path.exists():
        pytest.fail(
            f"{expected_path.relative_to(REPO)} does not exist; create it with\n"
            f"  pytest '{request.node.nodeid}' --update-golden\n"
            f"and read it before committing.  The output was:\n{actual}",
            pytrace=False,
        )
    expected = expected_path.read_text(encoding="utf-8")
    if actual != expected:
        name = str(expected_path.relative_to(REPO))
        diff = "".join(
            difflib.unified_diff(
                expected.splitlines(keepends=True),
                actual.splitlines(keepends=True),
                fromfile=f"{name} (expected)",
                tofile=f"{name} (actual)",
            )
        )
        pytest.fail(
            f"output differs from {name}.  If the new output is right, update it with\n"
            f"  pytest '{request.node.nodeid}' --update-golden\n\n{diff}",
            pytrace=False,
        )


@pytest.mark.parametrize("source", VALID, ids=lambda path: path.stem)
def test_valid_program_compiles_to_its_pinned_ir(
    source: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    update_golden: bool,
    request: pytest.FixtureRequest,
) -> None:
    monkeypatch.chdir(GOLDEN)
    code, out, err = _run(capsys, "compile", f"valid/{source.name}")
    assert code == 0, err
    assert err == ""
    ir.parse_json(out)  # what the runtime reads back
    _check(source.with_suffix(".ir.json"), out, update_golden, request)


@pytest.mark.parametrize("source", VALID, ids=lambda path: path.stem)
def test_valid_program_lints_clean(
    source: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(GOLDEN)
    code, _, err = _run(capsys, "lint", "--strict", f"valid/{source.name}")
    assert code == 0, err
    assert err == "1 file(s) checked: no problems\n"


@pytest.mark.parametrize("source", INVALID, ids=lambda path: path.stem)
def test_invalid_program_reports_its_pinned_diagnostics(
    source: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    update_golden: bool,
    request: pytest.FixtureRequest,
) -> None:
    monkeypatch.chdir(GOLDEN)
    relative = f"invalid/{source.name}"
    code, out, err = _run(capsys, "lint", relative)
    assert out == ""
    assert "Traceback" not in err
    # The case is named after the code it is about, and that code must be reported.
    named = source.stem.split("_")[0]
    if named in codes.ALL_CODES:
        assert f"[{named}]" in err
        assert code == (1 if named.startswith("E") else 0)
    _check(source.with_suffix(".diagnostics.txt"), err, update_golden, request)


def test_office_experiment_compiles_to_its_pinned_ir(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    update_golden: bool,
    request: pytest.FixtureRequest,
) -> None:
    monkeypatch.chdir(REPO)
    code, out, err = _run(capsys, "compile", "tasks/office.bnet")
    assert code == 0, err
    _check(GOLDEN / "office.ir.json", out, update_golden, request)


def test_every_diagnostic_code_has_a_golden_case() -> None:
    covered = {path.stem.split("_")[0] for path in INVALID}
    # E002 (unreadable file) has no source to pin; tests/compiler/test_cli.py covers it.
    missing = sorted(set(codes.ALL_CODES) - covered - {"E002"})
    assert missing == []


def test_every_expected_file_has_its_program() -> None:
    expected = [*GOLDEN.glob("valid/*.ir.json"), *GOLDEN.glob("invalid/*.diagnostics.txt")]
    programs = [
        path.with_name(re.sub(r"\.(ir\.json|diagnostics\.txt)$", ".bnet", path.name))
        for path in expected
    ]
    assert [path.name for path in programs if not path.exists()] == []
    assert len(expected) == len(VALID) + len(INVALID)

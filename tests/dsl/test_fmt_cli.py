"""`bnet fmt`: what it writes, what --check and --diff report, and what it refuses to touch."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from bnet.cli import main

MESSY = "target  a,b\nbehavior  e=space_attraction( )\n"
TIDY = "target a, b\n\nbehavior e = space_attraction()\n"


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return code, captured.out, captured.err


def test_fmt_rewrites_a_file_and_then_has_nothing_to_do(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "a.bnet"
    path.write_text(MESSY, encoding="utf-8")
    path.chmod(0o640)
    code, _, err = _run(capsys, "fmt", str(path))
    assert code == 0
    assert path.read_text(encoding="utf-8") == TIDY
    assert path.stat().st_mode & 0o777 == 0o640
    assert f"reformatted {path}" in err
    assert [p.name for p in tmp_path.iterdir()] == ["a.bnet"]  # no temporary file left
    assert _run(capsys, "fmt", "--check", str(path))[0] == 0


def test_check_lists_the_files_that_would_change_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "messy.bnet").write_text(MESSY, encoding="utf-8")
    (tmp_path / "tidy.bnet").write_text(TIDY, encoding="utf-8")
    (tmp_path / ".hidden").mkdir()
    (tmp_path / ".hidden" / "skipped.bnet").write_text(MESSY, encoding="utf-8")
    code, out, err = _run(capsys, "fmt", "--check", str(tmp_path))
    assert code == 1
    assert out == f"would reformat {tmp_path / 'sub' / 'messy.bnet'}\n"
    assert "1 file(s) would be reformatted, 1 unchanged" in err
    assert (tmp_path / "sub" / "messy.bnet").read_text(encoding="utf-8") == MESSY


def test_diff_shows_the_change(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "a.bnet"
    path.write_text(MESSY, encoding="utf-8")
    code, out, _ = _run(capsys, "fmt", "--diff", str(path))
    assert code == 1
    assert "-target  a,b\n-behavior  e=space_attraction( )\n+target a, b\n+\n" in out
    assert out.startswith(f"--- {path} (original)\n+++ {path} (formatted)\n")
    assert path.read_text(encoding="utf-8") == MESSY


def test_a_syntax_error_is_reported_with_its_position_and_the_file_untouched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.bnet"
    bad.write_text("target  a\nbehavior e = f(;)\n", encoding="utf-8")
    good = tmp_path / "good.bnet"
    good.write_text(MESSY, encoding="utf-8")
    code, _, err = _run(capsys, "fmt", str(bad), str(good))
    assert code == 1
    assert f"{bad}:2:16: error[E001]" in err
    assert bad.read_text(encoding="utf-8") == "target  a\nbehavior e = f(;)\n"
    assert good.read_text(encoding="utf-8") == TIDY  # the other files are still formatted
    assert "1 file(s) reformatted, 0 unchanged, 1 not formatted" in err


def test_a_layout_that_would_change_the_program_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import bnet.dsl.format as formatter

    path = tmp_path / "a.bnet"
    text = "target a\n\nqueue priority fifo\n"
    path.write_text(text, encoding="utf-8")
    monkeypatch.setattr(formatter, "format_source", lambda source: source.replace("fifo", "lifo"))
    code, _, err = _run(capsys, "fmt", str(path))
    assert code == 1
    assert f"{path}: not formatted: token 5 would change" in err
    assert path.read_text(encoding="utf-8") == text


def test_a_missing_file_is_an_input_error(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = _run(capsys, "fmt", "no/such.bnet")
    assert code == 1
    assert err == "no/such.bnet: no such file or folder\n"


def test_standard_input_is_formatted_to_standard_output(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr("sys.stdin", io.StringIO(MESSY))
    code, out, _ = _run(capsys, "fmt", "-")
    assert (code, out) == (0, TIDY)
    monkeypatch.setattr("sys.stdin", io.StringIO(MESSY))
    assert _run(capsys, "fmt", "--check", "-")[0] == 1


def test_check_and_diff_together_are_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(capsys, "fmt", "--check", "--diff", "x.bnet")[0] == 2


def test_a_link_stays_a_link(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    real = tmp_path / "real.bnet"
    real.write_text(MESSY, encoding="utf-8")
    link = tmp_path / "link.bnet"
    link.symlink_to(real)
    assert _run(capsys, "fmt", str(link))[0] == 0
    assert link.is_symlink()
    assert real.read_text(encoding="utf-8") == TIDY


def test_a_program_with_errors_other_than_syntax_is_still_formatted(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "a.bnet"
    path.write_text("behavior  e=undefined_schema( )\n", encoding="utf-8")
    assert _run(capsys, "fmt", str(path))[0] == 0
    assert path.read_text(encoding="utf-8") == "behavior e = undefined_schema()\n"

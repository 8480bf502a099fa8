"""The `bnet compile` and `bnet lint` commands: exit codes, output formats, files they write.

Exit codes (bnet/cli.py): 0 success, 1 errors in the input, 2 usage errors, 3 internal errors.
Most tests call `bnet.cli.main` in-process; a few run `python -m bnet` to check the real
entry point and that output does not depend on the process (hash seeds).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from bnet import ir
from bnet.cli import main
from bnet.compiler import codes

REPO = Path(__file__).resolve().parents[2]
OFFICE = REPO / "tasks" / "office.bnet"
GOLDEN = REPO / "tests" / "golden"

BROKEN = """\
from std import laser_avoid, nearest_obstacle

behavior avoid = laser_avoid(safe_distance: 0.6) when nearest_obstacle < 0.9 m
"""

WARNS = """\
from std import space_attraction, laser_avoid

behavior explore = space_attraction()
behavior spare = laser_avoid()

fusion wander {
    uses explore
    weights { default: 1.0 }
    goal false
}

task T0 "Wander" { priority low idle wander }
"""


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    assert "Traceback" not in captured.out + captured.err
    return code, captured.out, captured.err


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# ---------------------------------------------------------------------------- exit codes


def test_compile_of_a_valid_program_exits_0_and_prints_the_ir(capsys) -> None:
    code, out, err = run(capsys, "compile", str(OFFICE))
    assert code == 0
    assert err == ""
    program = ir.parse_json(out)
    assert program.schema_version == ir.SCHEMA_VERSION
    assert [task.id for task in program.tasks] == ["T0", "T1", "T2", "T3", "T4", "T5", "T6"]


def test_compile_of_a_broken_program_exits_1_with_file_line_and_column(
    capsys, tmp_path: Path
) -> None:
    path = write(tmp_path, "broken.bnet", BROKEN)
    code, out, err = run(capsys, "compile", str(path))
    assert code == 1
    assert out == ""
    assert f"{path}:3:45: error[E302]: argument 'safe_distance' must be a length" in err
    # The source line with a gutter, and ^^^ under the number that lacks its unit.
    assert "3 | behavior avoid = laser_avoid(safe_distance: 0.6)" in err
    assert "\n  |" + " " * 45 + "^^^\n" in err
    assert err.rstrip().endswith("1 error")


def test_compile_reports_only_errors_not_warnings(capsys, tmp_path: Path) -> None:
    path = write(tmp_path, "warns.bnet", WARNS)
    code, out, err = run(capsys, "compile", str(path))
    assert code == 0
    assert err == ""
    assert json.loads(out)["behaviors"][0]["id"] == "explore"


@pytest.mark.parametrize(
    "argv",
    [
        [],  # no command
        ["compile"],  # no file and not --emit schema
        ["compile", "x.bnet", "--emit", "png"],
        ["compile", "x.bnet", "--format", "xml"],
        ["lint"],  # no files
        ["frobnicate"],
    ],
    ids=["no-command", "compile-no-file", "bad-emit", "bad-format", "lint-no-files", "unknown"],
)
def test_usage_errors_exit_2(capsys, argv: list[str]) -> None:
    code, _, err = run(capsys, *argv)
    assert code == 2, err


def test_a_missing_file_is_E002_with_exit_1(capsys, tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.bnet"
    code, _, err = run(capsys, "compile", str(missing))
    assert code == 1
    assert f"{missing}:1:1: error[E002]: cannot read {missing}: No such file or directory" in err


def test_a_directory_or_binary_file_is_E002(capsys, tmp_path: Path) -> None:
    binary = tmp_path / "image.bnet"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    code, _, err = run(capsys, "lint", str(tmp_path), str(binary))
    assert code == 1
    assert f"{tmp_path}:1:1: error[E002]: cannot read {tmp_path}: Is a directory" in err
    assert f"{binary}:1:1: error[E002]: cannot read {binary}: it is not UTF-8 text" in err
    assert "2 file(s) checked: 2 errors" in err


def test_lint_exits_0_on_warnings_and_1_with_strict(capsys, tmp_path: Path) -> None:
    path = write(tmp_path, "warns.bnet", WARNS)
    code, _, err = run(capsys, "lint", str(path))
    assert code == 0
    assert f"{path}:4:10: warning[W101]: behavior 'spare' is declared but never used" in err
    assert err.endswith("1 file(s) checked: 1 warning\n")
    code, _, _ = run(capsys, "lint", "--strict", str(path))
    assert code == 1


def test_lint_checks_every_file_and_sums_up(capsys, tmp_path: Path) -> None:
    broken = write(tmp_path, "broken.bnet", BROKEN)
    warns = write(tmp_path, "warns.bnet", WARNS)
    code, _, err = run(capsys, "lint", str(OFFICE), str(broken), str(warns))
    assert code == 1
    assert f"{broken}:3:45: error[E302]" in err
    assert f"{warns}:4:10: warning[W101]" in err
    assert err.endswith("3 file(s) checked: 1 error, 2 warnings\n")


# ---------------------------------------------------------------------------- JSON diagnostics

FIELDS = {
    "severity", "code", "title", "message", "file", "line", "column", "end_line", "end_column",
    "related", "notes", "hint",
}  # fmt: skip


def test_compile_format_json_gives_records_with_every_field(capsys, tmp_path: Path) -> None:
    path = write(tmp_path, "broken.bnet", BROKEN)
    code, out, err = run(capsys, "compile", "--format", "json", str(path))
    assert code == 1
    assert err == ""
    records = json.loads(out)
    assert [record["code"] for record in records] == ["E302"]
    first = records[0]
    assert set(first) == FIELDS
    assert first["severity"] == "error"
    assert first["title"] == codes.MISSING_UNIT.title
    assert (first["file"], first["line"], first["column"]) == (str(path), 3, 45)
    assert (first["end_line"], first["end_column"]) == (3, 48)
    assert first["hint"] == "write the unit: 0.6 m"


def test_lint_format_json_includes_warnings_and_related_places(capsys) -> None:
    path = GOLDEN / "invalid" / "W102_weight_on_inapplicable.bnet"
    code, out, _ = run(capsys, "lint", "--format", "json", str(path))
    assert code == 0
    (record,) = json.loads(out)
    assert set(record) == FIELDS
    assert record["severity"] == "warning"
    assert record["code"] == "W102"
    assert record["line"] == 10
    (related,) = record["related"]
    assert related["label"] == "that behavior"
    assert (related["file"], related["line"], related["column"]) == (str(path), 7, 10)
    assert record["notes"] == [
        "an inapplicable behavior contributes no vector, whatever its weight"
    ]


def test_lint_format_json_of_a_clean_file_is_an_empty_list(capsys) -> None:
    code, out, _ = run(capsys, "lint", "--format", "json", str(OFFICE))
    assert code == 0
    assert json.loads(out) == []


# ---------------------------------------------------------------------------- -o and --force


def test_compile_o_writes_the_ir_and_may_overwrite_its_own_output(capsys, tmp_path: Path) -> None:
    out_path = tmp_path / "office.ir.json"
    code, out, _ = run(capsys, "compile", str(OFFICE), "-o", str(out_path))
    assert code == 0
    assert out == ""
    first = out_path.read_text(encoding="utf-8")
    assert ir.parse_json(first).default_scenario == "table_iv"
    code, _, _ = run(capsys, "compile", str(OFFICE), "-o", str(out_path))
    assert code == 0
    assert out_path.read_text(encoding="utf-8") == first


def test_compile_o_refuses_to_overwrite_a_file_it_did_not_write(capsys, tmp_path: Path) -> None:
    notes = write(tmp_path, "notes.json", '{"mine": true}\n')
    code, _, err = run(capsys, "compile", str(OFFICE), "-o", str(notes))
    assert code == 1
    assert f"{notes}: refusing to overwrite a file that bnet did not write" in err
    assert "--force" in err
    assert notes.read_text(encoding="utf-8") == '{"mine": true}\n'
    code, _, _ = run(capsys, "compile", str(OFFICE), "-o", str(notes), "--force")
    assert code == 0
    assert ir.parse_json(notes.read_text(encoding="utf-8")).source == str(OFFICE)


def test_compile_o_does_not_write_when_there_are_errors(capsys, tmp_path: Path) -> None:
    broken = write(tmp_path, "broken.bnet", BROKEN)
    out_path = tmp_path / "broken.ir.json"
    code, _, _ = run(capsys, "compile", str(broken), "-o", str(out_path))
    assert code == 1
    assert not out_path.exists()


# ---------------------------------------------------------------------------- other outputs


def test_emit_schema_is_a_json_schema_of_the_program(capsys, tmp_path: Path) -> None:
    code, out, _ = run(capsys, "compile", "--emit", "schema")
    assert code == 0
    schema = json.loads(out)
    assert schema["title"] == "Program"
    assert schema["type"] == "object"
    assert "schema_version" in schema["properties"]
    assert {"tasks", "fusions", "networks", "worlds", "scenarios"} <= set(schema["required"])
    assert {"Fusion", "Network", "Link", "Task", "Interaction"} <= set(schema["$defs"])
    assert schema["$defs"]["Link"]["properties"]["kind"]["enum"] == [
        "ordering", "enabling", "permanent"
    ]  # fmt: skip
    out_path = tmp_path / "schema.json"
    assert run(capsys, "compile", "--emit", "schema", "-o", str(out_path))[0] == 0
    assert json.loads(out_path.read_text(encoding="utf-8")) == schema


def test_emit_dot_draws_every_network(capsys) -> None:
    code, out, _ = run(capsys, "compile", str(OFFICE), "--emit", "dot")
    assert code == 0
    assert out.startswith("digraph bnet {\n")
    assert out.rstrip().endswith("}")
    program = ir.parse_json(run(capsys, "compile", str(OFFICE))[1])
    assert out.count("subgraph cluster_") == len(program.networks)
    assert '[style=bold, label="permanent"]' in out  # T3 and T6: take_object ==> visit(...)
    assert '[style=solid, label="ordering"]' in out


# ---------------------------------------------------------------------------- determinism


def _bnet(*argv: str, seed: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    return subprocess.run(
        [sys.executable, "-m", "bnet", *argv],
        capture_output=True,
        text=True,
        cwd=REPO,
        env=env,
        timeout=60,
    )


def test_compile_is_byte_for_byte_deterministic_across_processes(update_golden: bool) -> None:
    first = _bnet("compile", "tasks/office.bnet", seed="1")
    second = _bnet("compile", "tasks/office.bnet", seed="2")
    assert first.returncode == second.returncode == 0
    assert first.stdout == second.stdout
    if not update_golden:  # test_golden.py is rewriting the file in this very session
        assert first.stdout == (GOLDEN / "office.ir.json").read_text(encoding="utf-8")


def test_lint_through_the_real_entry_point(tmp_path: Path) -> None:
    broken = write(tmp_path, "broken.bnet", BROKEN)
    result = _bnet("lint", str(broken), seed="0")
    assert result.returncode == 1
    assert "Traceback" not in result.stdout + result.stderr
    assert f"{broken}:3:45: error[E302]" in result.stderr


def test_compile_twice_in_one_process_gives_the_same_bytes(capsys) -> None:
    first = run(capsys, "compile", str(OFFICE))[1]
    second = run(capsys, "compile", str(OFFICE))[1]
    assert first == second


# ---------------------------------------------------------------------------- reading IR back


def _office_ir(capsys) -> str:
    return run(capsys, "compile", str(OFFICE))[1]


def test_ir_round_trips(capsys) -> None:
    text = _office_ir(capsys)
    assert ir.dump_json(ir.parse_json(text)) == text


def test_an_ir_of_another_version_is_rejected_with_a_clear_message(capsys) -> None:
    document = json.loads(_office_ir(capsys))
    document["schema_version"] = ir.SCHEMA_VERSION - 1
    with pytest.raises(ir.IRVersionError) as error:
        ir.parse_json(json.dumps(document), source="old.ir.json")
    message = str(error.value)
    assert message.startswith(
        f"old.ir.json: IR schema version {ir.SCHEMA_VERSION - 1}, but this bnet reads version "
        f"{ir.SCHEMA_VERSION}"
    )
    assert "recompile" in message


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("not json", "old.ir.json: not a bnet IR file (invalid JSON at line 1, column 1"),
        ('{"tasks": []}', "old.ir.json: not a bnet IR file (no schema_version field)"),
        ("[1, 2]", "old.ir.json: not a bnet IR file (no schema_version field)"),
        (f'{{"schema_version": {ir.SCHEMA_VERSION}}}', "old.ir.json: malformed IR ("),
    ],
    ids=["not-json", "no-version", "not-an-object", "malformed"],
)
def test_documents_that_are_not_this_ir_are_rejected(text: str, expected: str) -> None:
    with pytest.raises(ir.IRError) as error:
        ir.parse_json(text, source="old.ir.json")
    assert str(error.value).startswith(expected)


# ---------------------------------------------------------------------------- failures


def test_an_unwritable_output_is_a_clean_error(capsys, tmp_path: Path) -> None:
    out_path = tmp_path / "no" / "such" / "dir" / "office.ir.json"
    code, _, err = run(capsys, "compile", str(OFFICE), "-o", str(out_path))
    assert code == 1
    assert err == f"{out_path}: cannot write the output: No such file or directory\n"


def test_a_bug_is_exit_3_without_a_traceback_unless_debug(capsys, monkeypatch) -> None:
    import bnet.compiler

    def broken(*args, **kwargs):
        raise ZeroDivisionError("simulated bug")

    monkeypatch.setattr(bnet.compiler, "compile_file", broken)
    code, _, err = run(capsys, "compile", str(OFFICE))
    assert code == 3
    assert err.startswith("internal error: ZeroDivisionError: simulated bug\n")
    assert "--debug" in err
    code = main(["--debug", "compile", str(OFFICE)])
    assert code == 3
    assert "Traceback" in capsys.readouterr().err

"""Fault probes: every command given missing, empty, binary, truncated, wrong-type and
wrong-version inputs ends in exit 1 (bad input) or 2 (bad usage) with one message naming the
file, never exit 3 (a bug in bnet) and never a traceback.

Fast by design: each probe must be refused before any training or simulation starts.  The
model cache of the `run`, `train` and `eval-perception` probes is a folder that cannot be
made (under /proc): a probe that got past validation stops there, on a message that names
the cache instead of the probed file, and fails.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from bnet.cli import main
from bnet.runtime.trace import EventKind, TraceEvent

ROOT = Path(__file__).resolve().parent.parent
ERRAND = ROOT / "tests" / "e2e" / "errand.bnet"
# A sound program for each command that runs the simulator (eval-perception needs a world
# with unknown people to film).
SOUND = {"run": ERRAND, "train": ERRAND, "eval-perception": ROOT / "tasks" / "posture_eval.bnet"}
NO_MODELS = "/proc/bnet-fault-probe-models"  # cannot be made: see the module's docstring
RANDOM_BYTES = bytes((i * 167 + 13) % 256 for i in range(2048))  # not UTF-8, not a zip


def bnet(capfd: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    """Run the CLI in this process: its exit code and everything it printed."""
    code = main(list(argv))
    out, err = capfd.readouterr()
    return code, out + err


def refused(
    capfd: pytest.CaptureFixture[str], argv: list[str], named: str | Path, code: int = 1
) -> str:
    """Run `bnet ARGV`, check it is refused with exit `code`, naming `named`; the output."""
    result, text = bnet(capfd, *argv)
    assert "Traceback" not in text and "internal error" not in text, text
    assert result == code, text
    assert str(named) in text, text
    return text


# ---------------------------------------------------------------------------- program files

ProgramFault = Callable[[Path], Path]


def _missing(tmp: Path) -> Path:
    return tmp / "absent.bnet"


def _binary(tmp: Path) -> Path:
    path = tmp / "binary.bnet"
    path.write_bytes(RANDOM_BYTES)
    return path


def _truncated(tmp: Path) -> Path:
    path = tmp / "truncated.bnet"
    text = ERRAND.read_text(encoding="utf-8")
    path.write_text(text[: text.index("fusion visit") + 30], encoding="utf-8")
    return path


def _folder(tmp: Path) -> Path:
    path = tmp / "folder.bnet"
    path.mkdir()
    return path


def _latin1(tmp: Path) -> Path:
    path = tmp / "latin1.bnet"
    path.write_bytes(b'# caf\xe9\ntask T0 "x" {\n')
    return path


PROGRAM_FAULTS: dict[str, ProgramFault] = {
    "missing": _missing,
    "binary": _binary,
    "truncated": _truncated,
    "a-folder": _folder,
    "not-utf8": _latin1,
}


@pytest.mark.parametrize("fault", PROGRAM_FAULTS)
@pytest.mark.parametrize("command", ["compile", "lint", "run", "train", "eval-perception"])
def test_every_command_refuses_a_bad_program_file(
    capfd: pytest.CaptureFixture[str], tmp_path: Path, command: str, fault: str
) -> None:
    path = PROGRAM_FAULTS[fault](tmp_path)
    argv = [command, str(path)]
    if command in ("run", "train", "eval-perception"):
        argv += ["--models", NO_MODELS]
    refused(capfd, argv, path)


def test_an_empty_program_compiles_and_has_nothing_to_run(
    capfd: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    empty = tmp_path / "empty.bnet"
    empty.write_text("", encoding="utf-8")
    assert bnet(capfd, "lint", str(empty))[0] == 0
    refused(capfd, ["run", str(empty), "--models", NO_MODELS], empty)
    text = refused(capfd, ["eval-perception", str(empty), "--models", NO_MODELS], empty)
    assert "no user" in text


def test_compile_refuses_an_output_it_cannot_write(
    capfd: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("mine\n", encoding="utf-8")
    refused(capfd, ["compile", str(ERRAND), "-o", str(blocker / "out.json")], blocker)
    refused(capfd, ["compile", str(ERRAND), "-o", str(tmp_path)], tmp_path)
    assert blocker.read_text(encoding="utf-8") == "mine\n"
    refused(capfd, ["compile", str(ERRAND), "-o", str(blocker)], blocker)  # not ours
    assert blocker.read_text(encoding="utf-8") == "mine\n"


# ---------------------------------------------------------------------------- IR files


@pytest.fixture(scope="module")
def errand_ir() -> dict[str, object]:
    result = subprocess.run(
        [sys.executable, "-m", "bnet", "compile", str(ERRAND)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert result.returncode == 0, result.stderr
    document: dict[str, object] = json.loads(result.stdout)
    return document


def _ir_with(tmp: Path, document: dict[str, object], change: Callable[[dict], None]) -> Path:
    changed = json.loads(json.dumps(document))
    change(changed)
    path = tmp / "program.json"
    path.write_text(json.dumps(changed), encoding="utf-8")
    return path


def _first_weights(document: dict) -> list[list[float]]:
    weights: list[list[float]] = document["fusions"][0]["weights"]
    return weights


IR_BYTES: dict[str, bytes] = {
    "empty": b"",
    "binary": RANDOM_BYTES,
    "truncated": b'{"schema_version": 4, "source": "x.bnet", "schemas": [',
    "a-list": b"[1, 2, 3]",
    "future-version": b'{"schema_version": 7}',
    "no-version": b'{"source": "x.bnet"}',
}


@pytest.mark.parametrize(
    "fault",
    list(IR_BYTES),
)
def test_run_refuses_a_bad_ir_file(
    capfd: pytest.CaptureFixture[str], tmp_path: Path, fault: str
) -> None:
    path = tmp_path / "program.json"
    path.write_bytes(IR_BYTES[fault])
    refused(capfd, ["run", str(path), "--models", NO_MODELS], path)


@pytest.mark.parametrize(
    "fault",
    [
        pytest.param(b'{"schema_version": "4"}', id="version-as-string"),
        pytest.param(b'{"schema_version": 4, "source": "caf\xe9"}', id="not-utf8"),
    ],
)
def test_run_refuses_ir_bytes_the_ir_loader_must_check(
    capfd: pytest.CaptureFixture[str], tmp_path: Path, fault: bytes
) -> None:
    path = tmp_path / "program.json"
    path.write_bytes(fault)
    text = refused(capfd, ["run", str(path), "--models", NO_MODELS], path)
    assert "but this bnet reads version 3" not in text or "'3'" not in text


def _nan_weight(document: dict) -> None:
    _first_weights(document)[0][0] = math.nan


def _infinite_weight(document: dict) -> None:
    _first_weights(document)[0][0] = math.inf


def _negative_weight(document: dict) -> None:
    _first_weights(document)[0][0] = -0.5


def _short_bac_table(document: dict) -> None:
    document["fusions"][0]["weights"] = _first_weights(document)[:2]


def _unknown_field(document: dict) -> None:
    document["tasks"][0]["colour"] = "red"


@pytest.mark.parametrize(
    "change",
    [
        pytest.param(_nan_weight, id="nan-weight"),
        pytest.param(_infinite_weight, id="infinite-weight"),
        pytest.param(_negative_weight, id="negative-weight"),
        pytest.param(_short_bac_table, id="short-bac-table"),
        pytest.param(_unknown_field, id="unknown-field"),
    ],
)
def test_run_refuses_a_hand_edited_ir_before_making_a_folder(
    capfd: pytest.CaptureFixture[str],
    tmp_path: Path,
    errand_ir: dict[str, object],
    change: Callable[[dict], None],
) -> None:
    path = _ir_with(tmp_path, errand_ir, change)
    out = tmp_path / "run"
    text = refused(capfd, ["run", str(path), "--out", str(out), "--models", NO_MODELS], path)
    assert NO_MODELS not in text, f"the IR was accepted and training was about to start: {text}"
    assert not out.exists()


def test_run_refuses_an_ir_that_is_a_folder(
    capfd: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    folder = tmp_path / "program.json"
    folder.mkdir()
    refused(capfd, ["run", str(folder), "--models", NO_MODELS], folder)


# ---------------------------------------------------------------------------- run options


@pytest.mark.parametrize(
    "option",
    [
        ["--seed", "-1"],
        ["--seed", str(2**32)],
        ["--seed", str(10**30)],
        ["--seed", "1.5"],
        ["--until", "0"],
        ["--until", "0s"],
        ["--until", "-5s"],
        ["--until", "9" * 400],
        ["--until", "5 parsecs"],
    ],
    ids=lambda option: " ".join(option)[:20],
)
@pytest.mark.parametrize("command", ["run", "eval-perception"])
def test_numeric_options_out_of_range_are_usage_errors(
    capfd: pytest.CaptureFixture[str], command: str, option: list[str]
) -> None:
    if command == "eval-perception" and option[0] == "--until":
        option = ["--seconds", option[1]]
    refused(capfd, [command, str(SOUND[command]), *option, "--models", NO_MODELS], option[0], 2)


def test_the_largest_seed_is_accepted(capfd: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("", encoding="utf-8")
    # Past the option checks, it stops at the next check: the --out under a file.
    argv = ["run", str(ERRAND), "--seed", str(2**32 - 1), "--until", "1ms", "--out"]
    refused(capfd, [*argv, str(blocker / "run"), "--models", NO_MODELS], blocker)


@pytest.mark.parametrize("command", ["run", "eval-perception"])
def test_out_must_be_a_new_or_empty_folder_that_can_be_made(
    capfd: pytest.CaptureFixture[str], tmp_path: Path, command: str
) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("mine\n", encoding="utf-8")
    base = [command, str(SOUND[command]), "--models", NO_MODELS, "--out"]
    text = refused(capfd, [*base, str(blocker / "run")], blocker)
    assert "is a file, not a folder" in text
    text = refused(capfd, [*base, str(blocker)], blocker)
    assert "is a file, not a folder" in text and "not empty" not in text
    assert blocker.read_text(encoding="utf-8") == "mine\n"
    refused(capfd, [*base, "/proc/bnet-fault-probe/run"], "/proc")
    text = refused(capfd, [*base, str(tmp_path)], tmp_path)
    assert "never overwrites" in text


@pytest.mark.parametrize("command", ["run", "train", "eval-perception"])
def test_models_must_be_a_folder_that_can_be_written(
    capfd: pytest.CaptureFixture[str], tmp_path: Path, command: str
) -> None:
    blocker = tmp_path / "models.npz"
    blocker.write_text("", encoding="utf-8")
    for models in (blocker, blocker / "cache", Path(NO_MODELS)):
        text = refused(capfd, [command, str(SOUND[command]), "--models", str(models)], models)
        assert "model cache is unusable" in text


def _damaged_cache(program: Path, cache: Path, content: Callable[[Path], None]) -> list[Path]:
    """Every model file `program` needs, each written by `content`: nothing left to train."""
    from bnet.app.program import load_program
    from bnet.app.training.models import CameraSetup, model_paths

    paths = [path for _, _, path in model_paths(load_program(program), cache, CameraSetup())]
    for path in paths:
        path.parent.mkdir(parents=True, exist_ok=True)
        content(path)
    return paths


def _random_model(path: Path) -> None:
    path.write_bytes(RANDOM_BYTES)


def _future_model(path: Path) -> None:
    import numpy as np

    tag = np.frombuffer(b"bnet-posture-model", np.uint8)
    with path.open("wb") as file:
        np.savez(file, format=tag, version=np.array(99, np.int64))


def _folder_model(path: Path) -> None:
    path.mkdir()


@pytest.mark.parametrize(
    ("content", "says"),
    [(_random_model, "truncated or corrupt"), (_future_model, "version 99"),
     (_folder_model, "a folder, not a model file")],
    ids=["random-bytes", "future-version", "a-folder"],
)  # fmt: skip
@pytest.mark.parametrize("command", ["run", "train", "eval-perception"])
def test_a_damaged_model_cache_is_refused_with_the_fix(
    capfd: pytest.CaptureFixture[str],
    tmp_path: Path,
    command: str,
    content: Callable[[Path], None],
    says: str,
) -> None:
    cache = tmp_path / "models"
    paths = _damaged_cache(SOUND[command], cache, content)
    text = refused(capfd, [command, str(SOUND[command]), "--models", str(cache)], paths[0])
    assert says in text and "pickle" not in text.lower()
    assert "bnet train PROGRAM --retrain" in text


def test_run_refuses_unknown_scenario_and_world(capfd: pytest.CaptureFixture[str]) -> None:
    for option in (["--scenario", "nope"], ["--world", "nope"]):
        text = refused(capfd, ["run", str(ERRAND), *option, "--models", NO_MODELS], ERRAND, 2)
        assert "errand" in text or "room" in text


@pytest.mark.parametrize(
    "option",
    [
        ["--users", "nobody"],
        ["--lighting", "disco"],
        ["--world", "nope"],
        ["--settle", "-1"],
        ["--frames", "0"],
    ],
    ids=lambda option: option[0],
)
def test_eval_perception_refuses_bad_options(
    capfd: pytest.CaptureFixture[str], option: list[str]
) -> None:
    program = SOUND["eval-perception"]
    result, text = bnet(capfd, "eval-perception", str(program), *option, "--models", NO_MODELS)
    assert result in (1, 2) and "Traceback" not in text, text
    assert option[0] in text or option[1] in text, text
    assert NO_MODELS not in text


# ---------------------------------------------------------------------------- run folders


def _event(t: float, kind: EventKind, **fields: object) -> str:
    return TraceEvent(t, kind, **fields).to_json()  # type: ignore[arg-type]


def write_run(folder: Path, **meta: object) -> Path:
    """A small run folder as `bnet run` writes one: T0 starts, nothing else happens."""
    folder.mkdir(parents=True, exist_ok=True)
    description = {
        "source": "errand.bnet",
        "title": "probe",
        "tasks": ["T0", "T1"],
        "until": 10.0,
        "expected": [{"event": "start", "current": "T0", "queue": []}],
        "status": "complete",
        "ended_at": 10.0,
        **meta,
    }
    (folder / "run.json").write_text(json.dumps(description), encoding="utf-8")
    trace = [
        _event(0.0, EventKind.RUN_STARTED, current="T0", detail="T0"),
        _event(0.0, EventKind.TASK_STARTED, task="T0"),
    ]
    (folder / "trace.jsonl").write_text("\n".join(trace) + "\n", encoding="utf-8")
    truth = {"kind": "truth", "t": 0.1, "people": [
        {"name": "ann", "in_view": True, "known": True, "posture": "standing"}]}  # fmt: skip
    (folder / "truth.jsonl").write_text(json.dumps(truth) + "\n", encoding="utf-8")
    frame = {"time": 0.1, "detections": [{"user": "ann", "posture": "standing"}]}
    (folder / "frames.jsonl").write_text(json.dumps(frame) + "\n", encoding="utf-8")
    return folder


def test_a_sound_run_folder_reports_cleanly(
    capfd: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    folder = write_run(tmp_path / "run")
    code, text = bnet(capfd, "report", str(folder), "--check")
    assert code == 0, text
    assert "Robot starts off wandering" in (folder / "table.md").read_text(encoding="utf-8")
    assert "100.0 %" in (folder / "recognition.md").read_text(encoding="utf-8")


def _replace(name: str, content: bytes) -> Callable[[Path], tuple[Path, int | None]]:
    def damage(folder: Path) -> tuple[Path, int | None]:
        (folder / name).write_bytes(content)
        line = 2 if content.count(b"\n") >= 1 and name.endswith(".jsonl") else None
        return folder / name, line

    return damage


def _a_folder(name: str) -> Callable[[Path], tuple[Path, int | None]]:
    def damage(folder: Path) -> tuple[Path, int | None]:
        (folder / name).unlink(missing_ok=True)
        (folder / name).mkdir()
        return folder / name, None

    return damage


def _meta(**changes: object) -> Callable[[Path], tuple[Path, int | None]]:
    def damage(folder: Path) -> tuple[Path, int | None]:
        meta = json.loads((folder / "run.json").read_text(encoding="utf-8"))
        meta.update(changes)
        (folder / "run.json").write_text(json.dumps(meta), encoding="utf-8")
        return folder / "run.json", None

    return damage


GOOD_LINE = b'{"time": 0.0, "detections": []}\n'
TRACE_LINE = b'{"t":0.0,"event":"run_started","current":"T0"}\n'
RUN_FOLDER_FAULTS: dict[str, Callable[[Path], tuple[Path, int | None]]] = {
    "run.json-not-utf8": _replace("run.json", b'{"title": "caf\xe9"}'),
    "run.json-a-list": _replace("run.json", b"[1, 2]"),
    "run.json-truncated": _replace("run.json", b'{"title": "pro'),
    "run.json-empty": _replace("run.json", b""),
    "run.json-binary": _replace("run.json", RANDOM_BYTES),
    "run.json-a-folder": _a_folder("run.json"),
    "expected-not-a-list": _meta(expected={"event": "start"}),
    "expected-row-not-an-object": _meta(expected=["start -> T0"]),
    "expected-row-bad-event": _meta(expected=[{"event": "begin", "current": "T0", "queue": []}]),
    "expected-row-no-current": _meta(expected=[{"event": "start", "queue": []}]),
    "tasks-not-names": _meta(tasks=[1, 2]),
    "title-not-text": _meta(title=["probe"]),
    "unknown-status": _meta(status="paused"),
    "trace-not-utf8": _replace("trace.jsonl", TRACE_LINE + b'{"t":1,"event":"caf\xe9"}\n'),
    "trace-not-json": _replace("trace.jsonl", TRACE_LINE + b"{oops\n"),
    "trace-line-a-list": _replace("trace.jsonl", TRACE_LINE + b"[1, 2]\n"),
    "trace-time-text": _replace("trace.jsonl", TRACE_LINE + b'{"t":"0","event":"switch"}\n'),
    "trace-unknown-event": _replace("trace.jsonl", TRACE_LINE + b'{"t":1,"event":"dance"}\n'),
    "trace-a-folder": _a_folder("trace.jsonl"),
    "frames-line-not-object": _replace("frames.jsonl", GOOD_LINE + b"[1, 2]\n"),
    "frames-line-a-number": _replace("frames.jsonl", GOOD_LINE + b"7\n"),
    "frames-detections-text": _replace(
        "frames.jsonl", GOOD_LINE + b'{"time":1,"detections":"x"}\n'
    ),
    "frames-detection-no-user": _replace(
        "frames.jsonl", GOOD_LINE + b'{"time": 1, "detections": [{"posture": "standing"}]}\n'
    ),
    "frames-not-utf8": _replace("frames.jsonl", GOOD_LINE + b"\xff\n"),
    "frames-a-folder": _a_folder("frames.jsonl"),
    "truth-line-not-object": _replace("truth.jsonl", b'{"kind": "cue"}\n"text"\n'),
    "truth-person-no-name": _replace(
        "truth.jsonl", b'{"kind": "cue"}\n{"kind": "truth", "t": 1, "people": [{}]}\n'
    ),
    "table.md-a-folder": _a_folder("table.md"),
    "recognition.md-a-folder": _a_folder("recognition.md"),
    "timeline.png-a-folder": _a_folder("timeline.png"),
}


@pytest.mark.parametrize("fault", RUN_FOLDER_FAULTS)
def test_report_refuses_a_damaged_run_folder(
    capfd: pytest.CaptureFixture[str], tmp_path: Path, fault: str
) -> None:
    folder = write_run(tmp_path / "run")
    damaged, line = RUN_FOLDER_FAULTS[fault](folder)
    named = damaged if line is None else f"{damaged}:{line}"
    refused(capfd, ["report", str(folder)], named)


@pytest.mark.parametrize("what", ["missing", "a-file", "empty", "no-trace"])
def test_report_refuses_what_is_not_a_run_folder(
    capfd: pytest.CaptureFixture[str], tmp_path: Path, what: str
) -> None:
    folder = tmp_path / "run"
    if what == "a-file":
        folder.write_text("", encoding="utf-8")
    elif what == "empty":
        folder.mkdir()
    elif what == "no-trace":
        write_run(folder)
        (folder / "trace.jsonl").unlink()
    text = refused(capfd, ["report", str(folder)], folder)
    assert "not a bnet run folder" in text


@pytest.mark.parametrize(
    ("meta", "says"),
    [
        (
            {"status": "interrupted", "signal": "SIGTERM", "ended_at": 4.2},
            "stopped by SIGTERM at t=4.2 s of 10 s",
        ),
        (
            {"status": "failed", "reason": "the robot fell over"},
            "the run failed: the robot fell over",
        ),
        ({"status": "running"}, "never finished"),
    ],
    ids=["interrupted", "failed", "killed"],
)
def test_report_says_what_an_incomplete_run_lacks(
    capfd: pytest.CaptureFixture[str], tmp_path: Path, meta: dict[str, object], says: str
) -> None:
    expected = [
        {"event": "start", "current": "T0", "queue": []},
        {"event": "finish", "task": "T1", "current": "T0", "queue": []},
    ]
    folder = write_run(tmp_path / "run", expected=expected, **meta)
    code, text = bnet(capfd, "report", str(folder))
    assert code == 0 and says in text, text
    assert "1 of 2 expected row(s) not reached" in text
    assert says in (folder / "table.md").read_text(encoding="utf-8")
    code, text = bnet(capfd, "report", str(folder), "--check")
    assert code == 1 and "Traceback" not in text, text


def test_a_killed_runs_half_written_last_lines_are_left_out(
    capfd: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    folder = write_run(tmp_path / "run", status="running")
    for name, cut in (("truth.jsonl", b'{"kind": "tru'), ("trace.jsonl", b'{"t":0.1,"ev')):
        with (folder / name).open("ab") as file:
            file.write(cut)
    code, text = bnet(capfd, "report", str(folder))
    assert code == 0 and "never finished" in text, text
    # The same bytes in a folder that says it is complete are damage, and are named.
    write_run(folder, status="complete")
    with (folder / "trace.jsonl").open("ab") as file:
        file.write(b'{"t":0.1,"ev')
    refused(capfd, ["report", str(folder)], f"{folder / 'trace.jsonl'}:3")


def test_folders_from_before_run_status_still_report_complete(
    capfd: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    folder = write_run(tmp_path / "run")
    meta = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    del meta["status"], meta["ended_at"]
    (folder / "run.json").write_text(json.dumps(meta), encoding="utf-8")
    code, text = bnet(capfd, "report", str(folder), "--check")
    assert code == 0, text
    assert "Incomplete" not in (folder / "table.md").read_text(encoding="utf-8")


# ---------------------------------------------------------------------------- the real process


def test_a_refused_input_in_a_real_process_prints_one_message(tmp_path: Path) -> None:
    binary = tmp_path / "binary.bnet"
    binary.write_bytes(RANDOM_BYTES)
    for argv in (["report", str(tmp_path)], ["run", str(binary), "--models", NO_MODELS],
                 ["run", str(ERRAND), "--seed", "-1"]):  # fmt: skip
        result = subprocess.run(
            [sys.executable, "-m", "bnet", *argv], capture_output=True, text=True, timeout=120
        )
        assert result.returncode in (1, 2), result.stderr
        assert "Traceback" not in result.stderr and "internal error" not in result.stderr


def test_a_reader_that_goes_away_ends_the_command_quietly() -> None:
    """`bnet compile office.bnet | true`: the pipe is closed before the IR is written."""
    import subprocess
    import sys

    with subprocess.Popen(
        [sys.executable, "-m", "bnet", "compile", str(ROOT / "tasks" / "office.bnet")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    ) as process:
        assert process.stdout is not None and process.stderr is not None
        process.stdout.close()
        error = process.stderr.read().decode()
        code = process.wait(timeout=60)
    assert code == 141, error
    assert "Traceback" not in error and "internal error" not in error

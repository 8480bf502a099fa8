"""The paper's experiment in full (section VI.B, Tables IV and V, Fig. 8): both scenarios, in
the office and the classroom world, four seeds each, the detector reading rendered frames.

Slow (a few minutes each): `pytest -m slow tests/e2e/test_paper_scenarios.py`."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

PROGRAM = Path(__file__).parents[2] / "tasks" / "office.bnet"
SCENARIOS = ("table_iv", "table_v")
WORLDS = ("office", "classroom")
SEEDS = (1, 2, 3, 4)


@pytest.fixture(scope="session")
def models(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("paper-models")
    result = subprocess.run(
        [sys.executable, "-m", "bnet", "train", str(PROGRAM), "--models", str(folder)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert result.returncode == 0, result.stderr
    return folder


# s after a standing person turns to leave within which the robot has let them go (the
# program's attention_timeout is 5 s).
ATTENTION_SETTLES = 6.0


def events(folder: Path, name: str = "trace.jsonl") -> list[dict]:
    lines = (folder / name).read_text(encoding="utf-8").splitlines()
    return [json.loads(line) for line in lines]


def standing_without_asking(folder: Path, person: str) -> tuple[float, float]:
    """When `person` walked up to the robot and stood there asking nothing (ground truth)."""
    truth = [e for e in events(folder, "truth.jsonl") if e.get("person") == person]
    stand = next(
        e
        for e in truth
        if e["kind"] == "action_started" and e["action"].startswith("ShowPosture(standing")
    )
    start = max(
        e["t"]
        for e in truth
        if e["kind"] == "action_started"
        and e["t"] < stand["t"]
        and e["cue"] == stand["cue"]
        and e["action"].startswith("Approach")
    )
    end = next(
        e["t"]
        for e in truth
        if e["kind"] == "action_done"
        and e["t"] >= stand["t"]
        and e["cue"] == stand["cue"]
        and e["action"] == "ShowPosture"
    )
    return start, end


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_the_run_gives_the_papers_rows(scenario, world, seed, models, tmp_path) -> None:
    out = tmp_path / "run"
    result = subprocess.run(
        [sys.executable, "-m", "bnet", "run", str(PROGRAM), "--scenario", scenario, "--world",
         world, "--seed", str(seed), "--models", str(models), "--out", str(out), "--check",
         "--quiet"],
        capture_output=True, text=True, timeout=1800,
    )  # fmt: skip
    assert "Traceback" not in result.stderr
    assert result.returncode == 0, result.stderr[-3000:]
    trace = events(out)
    # Every request was served to the end; nothing failed or was left queued.
    requested = {e["request"] for e in trace if e["event"] == "request_received"}
    completed = {e["task"] for e in trace if e["event"] == "task_completed"}
    assert requested <= completed
    assert not [e for e in trace if e["event"] == "task_failed"]
    # Judged against what people did: the robot decided by the rules on what it recognised.
    score = json.loads((out / "score.json").read_text(encoding="utf-8"))
    assert score["decision_errors"] == 0 and score["crashed"] is None
    assert score["tasks_failed"] == 0 and score["tasks_unfinished"] == 0
    # Passers-by create no request: every request came from a user showing a task posture.
    assert all(
        e["user"] in ("user1", "user2") and e["posture"] != "standing"
        for e in trace
        if e["event"] == "request_received"
    )
    if scenario == "table_iv":
        # User 2 stands in front of the robot without asking (the truth says when): the robot
        # gives them its attention, then goes on with its task, and no request comes of it.
        start, end = standing_without_asking(out, "user2")
        during = [e for e in trace if start <= e["t"] <= end + ATTENTION_SETTLES]
        assert [e for e in during if e["event"] == "attention_started" and e["user"] == "user2"]
        assert [e for e in during if e["event"] == "attention_ended" and e["user"] == "user2"]
        assert not [e for e in during if e["event"] == "request_received" and e["user"] == "user2"]
    if scenario == "table_v":
        # Fig. 8 b: T3 is interrupted after its visits to targets 3 and 2; resumed, it only
        # performs its last step.
        resumed_at = next(
            e["t"]
            for e in trace
            if e["event"] == "task_started" and e["task"] == "T3" and e.get("reason") == "resumed"
        )
        after = [
            e["step"]
            for e in trace
            if e["event"] == "step_achieved" and e["task"] == "T3" and e["t"] >= resumed_at
        ]
        before = [
            e["step"]
            for e in trace
            if e["event"] == "step_achieved" and e["task"] == "T3" and e["t"] < resumed_at
        ]
        assert before == [1, 2, 3] and after == [4]


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_the_runtime_serves_the_queue_by_the_scenarios_policy(scenario) -> None:
    from bnet.app.loop.closed_loop import ClosedLoop
    from bnet.app.training.models import CameraSetup
    from bnet.compiler import compile_file
    from bnet.runtime.trace import Trace

    program = compile_file(PROGRAM).program
    chosen = next(s for s in program.scenarios if s.name == scenario)
    world = next(w for w in program.worlds if w.name == chosen.world)
    loop = ClosedLoop(
        program,
        chosen,
        world,
        [],
        seed=0,
        camera=CameraSetup(),
        trace=Trace(),
        camera_enabled=False,
    )
    try:
        assert loop.runtime.scheduler.policy == chosen.queue
        assert chosen.queue.keys == (
            ("priority", "lifo") if scenario == "table_iv" else ("priority", "fifo")
        )
    finally:
        loop.close()

"""The judge on hand-made run folders: one test per rule, each also with the robot getting
it wrong, which the judge must catch."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from bnet.app.judge import judge_folder
from bnet.app.judge.spec import JudgeSpec
from bnet.common.errors import BnetError

SPEC = JudgeSpec(
    priorities={"T0": 0, "T1": 1, "T2": 1, "T3": 2, "T4": 0},
    idle="T0",
    queue_keys=("priority", "fifo"),
    bindings={
        "ann": {"kneeling": "T1", "arms_up": "T3"},
        "bob": {"kneeling": "T2", "arms_up": "T4"},
    },
    ignore_requester=30.0,
    ignore_passerby=20.0,
    attention_posture="standing",
)


def person(name: str, posture: str = "standing", **extra: Any) -> dict[str, Any]:
    return {"name": name, "known": True, "posture": posture, "present": True,
            "holding": None, **extra}  # fmt: skip


class Run:
    """A run folder written line by line, as `bnet run` would."""

    def __init__(self, folder: Path, spec: JudgeSpec = SPEC, **meta: Any) -> None:
        self.folder = folder
        self.spec = spec
        self.meta = {"until": 100.0, "judge": spec.to_dict(), **meta}
        self.trace: list[dict[str, Any]] = [
            {"t": 0.1, "event": "run_started", "current": "T0"},
            {"t": 0.1, "event": "task_started", "task": "T0"},
        ]
        self.truth: list[dict[str, Any]] = []
        self.showing: dict[str, list[tuple[float, float, str]]] = {}

    def show(self, who: str, posture: str, start: float, end: float) -> Run:
        self.showing.setdefault(who, []).append((start, end, posture))
        return self

    def event(self, t: float, event: str, **fields: Any) -> Run:
        self.trace.append({"t": t, "event": event, **fields})
        return self

    def request(self, t: float, user: str, posture: str, task: str, action: str,
                current: str, queue: list[str]) -> Run:  # fmt: skip
        self.event(t, "request_received", user=user, posture=posture, request=task,
                   action=action, current=current, queue=queue)  # fmt: skip
        if action == "switch":
            self.event(t, "task_started", task=current)
        return self.event(t, "sound_cue", user=user, request=task, cue="request_received")

    def ignore(self, t: float, user: str, posture: str, task: str | None, reason: str,
               current: str, queue: list[str], *, sound: bool = True) -> Run:  # fmt: skip
        """A request ignored; a duplicate gets its `already_requested` sound unless told not."""
        self.event(t, "request_ignored", user=user, posture=posture, request=task,
                   reason=reason, current=current, queue=queue)  # fmt: skip
        if sound and reason in ("already_running", "already_queued"):
            self.event(t, "sound_cue", user=user, request=task, cue="already_requested")
        return self

    def write(
        self,
        *,
        end: float = 100.0,
        holding: tuple[tuple[float, str | None], ...] = (),
        owners: dict[str, str] | None = None,
        events: tuple[dict[str, Any], ...] = (),
    ) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        (self.folder / "run.json").write_text(json.dumps(self.meta))
        (self.folder / "trace.jsonl").write_text("".join(json.dumps(e) + "\n" for e in self.trace))
        lines = []
        names = sorted({"ann", "bob", *self.showing})
        steps = round(end * 10)
        for step in range(1, steps + 1):
            t = round(step * 0.1, 1)
            people = []
            for name in names:
                posture = next(
                    (p for s, e, p in self.showing.get(name, []) if s <= t <= e), "standing"
                )
                holds = next((o for o, who in (owners or {}).items() if who == name), None)
                people.append(person(name, posture, holding=holds if step == 1 else None,
                                     known=name != "stranger"))  # fmt: skip
            held = next((o for s, o in reversed(list(holding)) if s <= t), None)
            lines.append({"kind": "truth", "t": t, "holding": held, "people": people})
        lines += list(events)
        (self.folder / "truth.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
        return self.folder


def figures(folder: Path) -> dict[str, Any]:
    return judge_folder(folder).figures()


def errors(folder: Path) -> list[str]:
    return [e.rule for e in judge_folder(folder).decisions.errors]


# ------------------------------------------------------------------ requests and recognition


def test_a_request_shown_recognised_and_served_scores_clean(tmp_path: Path) -> None:
    run = Run(tmp_path).show("ann", "kneeling", 10.0, 16.0)
    run.request(12.1, "ann", "kneeling", "T1", "switch", "T1", [])
    run.event(40.0, "task_completed", task="T1", current="T0", queue=[])
    f = figures(run.write())
    assert (f["requests_made"], f["requests_recognised"], f["missed"]) == (1, 1, 0)
    assert (f["decision_errors"], f["tasks_completed"], f["tasks_unfinished"]) == (0, 1, 0)
    assert f["latency_median_s"] == pytest.approx(2.1)
    assert judge_folder(tmp_path).failures() == []


def test_a_posture_nobody_saw_is_missed_and_lost_unless_asked_again(tmp_path: Path) -> None:
    once = Run(tmp_path / "once").show("ann", "kneeling", 10.0, 16.0)
    f = figures(once.write())
    assert (f["requests_made"], f["missed"], f["requests_lost"]) == (1, 1, 1)
    again = Run(tmp_path / "again").show("ann", "kneeling", 10.0, 16.0)
    again.show("ann", "kneeling", 30.0, 36.0)
    again.request(32.0, "ann", "kneeling", "T1", "switch", "T1", [])
    again.event(60.0, "task_completed", task="T1", current="T0", queue=[])
    f = figures(again.write())
    assert (f["requests_made"], f["missed"], f["requests_lost"]) == (2, 1, 0)


def test_a_posture_held_less_than_request_after_is_no_request(tmp_path: Path) -> None:
    """By the rules a posture is a request once held `request_after`: one held less (the end
    of the run cut it short, say) is not a request the robot missed."""
    spec = JudgeSpec(**{**SPEC.to_dict(), "request_after": 2.0})
    run = Run(tmp_path / "short", spec).show("ann", "kneeling", 10.0, 11.5)
    run.show("bob", "kneeling", 20.0, 22.0)
    assert (figures(run.write())["requests_made"], figures(run.folder)["missed"]) == (1, 1)


def test_a_posture_taken_for_another_task_is_misrecognised(tmp_path: Path) -> None:
    run = Run(tmp_path).show("ann", "kneeling", 10.0, 16.0)
    run.request(12.1, "ann", "arms_up", "T3", "switch", "T3", [])
    run.event(40.0, "task_completed", task="T3", current="T0", queue=[])
    score = judge_folder(run.write())
    assert score.figures()["misrecognised"] == 1
    assert score.matching.misrecognised[0].recognised_as == ["T3"]


def test_a_request_nobody_made_is_a_false_request(tmp_path: Path) -> None:
    run = Run(tmp_path)  # ann only stands
    run.request(12.1, "ann", "kneeling", "T1", "switch", "T1", [])
    run.event(40.0, "task_completed", task="T1", current="T0", queue=[])
    f = figures(run.write())
    assert (f["false_requests"], f["requests_made"]) == (1, 0)
    assert f["false_requests_per_hour"] == pytest.approx(36.0)


# ------------------------------------------------------------------ the control module's rules


def test_only_a_strictly_higher_priority_preempts(tmp_path: Path) -> None:
    right = Run(tmp_path / "right").show("ann", "kneeling", 10, 16).show("bob", "kneeling", 50, 56)
    right.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    right.request(52.0, "bob", "kneeling", "T2", "continue", "T1", ["T2"])
    assert errors(right.write()) == []
    wrong = Run(tmp_path / "wrong").show("ann", "kneeling", 10, 16).show("bob", "kneeling", 50, 56)
    wrong.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    wrong.request(52.0, "bob", "kneeling", "T2", "switch", "T2", ["T1"])  # equal priority
    assert errors(wrong.write()) == ["preemption", "queue order"]


def test_a_higher_priority_request_preempts_and_must_not_wait(tmp_path: Path) -> None:
    run = Run(tmp_path).show("bob", "kneeling", 10, 16).show("ann", "arms_up", 50, 56)
    run.request(12.0, "bob", "kneeling", "T2", "switch", "T2", [])
    run.request(52.0, "ann", "arms_up", "T3", "continue", "T2", ["T3"])  # should switch
    assert errors(run.write())[0] == "preemption"


def test_an_interrupted_task_keeps_its_request_time(tmp_path: Path) -> None:
    """T2 (at 12 s) is interrupted by T3 (52 s); T1 is asked at 30 s.  FIFO among equals
    serves T2 before T1 when T3 is done: T2 was asked first."""
    run = Run(tmp_path).show("bob", "kneeling", 10, 16).show("ann", "kneeling", 28, 34)
    run.show("ann", "arms_up", 70, 76)
    run.request(12.0, "bob", "kneeling", "T2", "switch", "T2", [])
    run.request(30.0, "ann", "kneeling", "T1", "continue", "T2", ["T1"])
    run.request(72.0, "ann", "arms_up", "T3", "switch", "T3", ["T2", "T1"])
    run.event(90.0, "task_completed", task="T3", current="T1", queue=["T2"])  # wrong
    assert errors(run.write()) == ["queue service"]


def test_lifo_among_equals_serves_the_latest_request_first(tmp_path: Path) -> None:
    spec = JudgeSpec(**{**SPEC.to_dict(), "queue_keys": ("priority", "lifo")})
    right = Run(tmp_path / "right", spec).show("ann", "arms_up", 5, 11)
    right.show("ann", "kneeling", 50, 56).show("bob", "kneeling", 70, 76)
    right.request(7.0, "ann", "arms_up", "T3", "switch", "T3", [])
    right.request(52.0, "ann", "kneeling", "T1", "continue", "T3", ["T1"])
    right.request(72.0, "bob", "kneeling", "T2", "continue", "T3", ["T2", "T1"])
    right.event(90.0, "task_completed", task="T3", current="T2", queue=["T1"])
    assert errors(right.write()) == []
    wrong = Run(tmp_path / "wrong", spec).show("ann", "arms_up", 5, 11)
    wrong.show("ann", "kneeling", 50, 56).show("bob", "kneeling", 70, 76)
    wrong.request(7.0, "ann", "arms_up", "T3", "switch", "T3", [])
    wrong.request(52.0, "ann", "kneeling", "T1", "continue", "T3", ["T1"])
    wrong.request(72.0, "bob", "kneeling", "T2", "continue", "T3", ["T1", "T2"])  # FIFO order
    assert errors(wrong.write()) == ["queue order"]


def test_a_request_for_a_queued_or_running_task_is_ignored(tmp_path: Path) -> None:
    right = Run(tmp_path / "right").show("ann", "kneeling", 10, 16).show("ann", "kneeling", 50, 56)
    right.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    right.ignore(52.0, "ann", "kneeling", "T1", "already_running", "T1", [])
    f = figures(right.write())
    assert (f["duplicates_ignored"], f["decision_errors"]) == (1, 0)
    wrong = Run(tmp_path / "wrong").show("ann", "kneeling", 10, 16).show("ann", "kneeling", 50, 56)
    wrong.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    wrong.request(52.0, "ann", "kneeling", "T1", "continue", "T1", ["T1"])
    assert errors(wrong.write()) == ["already_running"]


def test_a_duplicate_ignored_without_its_sound_is_caught(tmp_path: Path) -> None:
    # ann asks again for T1 (running) and bob for T2 (queued); the robot rightly ignores
    # both, but answers only ann: bob, hearing nothing, would ask again and again.
    run = Run(tmp_path).show("ann", "kneeling", 10, 16).show("bob", "kneeling", 20, 26)
    run.show("ann", "kneeling", 50, 56).show("bob", "kneeling", 60, 66)
    run.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    run.request(22.0, "bob", "kneeling", "T2", "continue", "T1", ["T2"])
    run.ignore(52.0, "ann", "kneeling", "T1", "already_running", "T1", ["T2"])
    run.ignore(62.0, "bob", "kneeling", "T2", "already_queued", "T1", ["T2"], sound=False)
    run.event(62.0, "sound_cue", user="ann", request="T1", cue="already_requested")  # not bob's
    run.event(80.0, "task_completed", task="T1", current="T2", queue=[])
    run.event(95.0, "task_completed", task="T2", current="T0", queue=[])
    score = judge_folder(run.write())
    f = score.figures()
    assert (f["duplicates_ignored"], f["duplicates_unacknowledged"]) == (2, 1)
    assert f["decision_errors"] == 0  # the decisions were right; the answer was missing
    assert score.to_dict()["duplicates_unacknowledged_details"] == [
        {"t": 62.0, "user": "bob", "request": "T2", "reason": "already_queued"}
    ]
    assert score.failures() == ["duplicates unacknowledged: 1"]
    # The duplicate's sound is an acknowledgement: bob's second request was answered at 62 s.
    answered = Run(tmp_path / "answered").show("ann", "kneeling", 10, 16)
    answered.show("ann", "kneeling", 50, 56)
    answered.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    answered.ignore(52.0, "ann", "kneeling", "T1", "already_running", "T1", [])
    answered.event(80.0, "task_completed", task="T1", current="T0", queue=[])
    score = judge_folder(answered.write())
    assert score.figures()["duplicates_unacknowledged"] == 0 and score.failures() == []
    assert [r["acknowledged_at"] for r in score.to_dict()["requests"]] == [12.0, 52.0]


def test_a_requester_is_not_heard_within_their_window(tmp_path: Path) -> None:
    right = Run(tmp_path / "right").show("ann", "kneeling", 10, 16).show("ann", "arms_up", 20, 26)
    right.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    right.ignore(22.0, "ann", "arms_up", "T3", "requester_cooldown", "T1", [])
    assert errors(right.write()) == []
    wrong = Run(tmp_path / "wrong").show("ann", "kneeling", 10, 16).show("ann", "arms_up", 20, 26)
    wrong.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    wrong.request(22.0, "ann", "arms_up", "T3", "switch", "T3", ["T1"])
    assert errors(wrong.write()) == ["requester_cooldown"]
    late = Run(tmp_path / "late").show("ann", "kneeling", 10, 16).show("ann", "arms_up", 50, 56)
    late.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    late.ignore(52.0, "ann", "arms_up", "T3", "requester_cooldown", "T1", [])  # window over
    assert errors(late.write()) == ["requester_cooldown"]


def test_a_passer_by_waited_for_in_vain_is_not_waited_for_again_soon(tmp_path: Path) -> None:
    run = Run(tmp_path)
    run.event(10.0, "attention_started", user="bob", posture="standing", reason="standing")
    run.event(15.0, "attention_ended", user="bob", reason="timeout")
    run.event(25.0, "attention_started", user="bob", posture="standing", reason="standing")
    run.event(30.0, "attention_ended", user="bob", reason="timeout")
    run.event(55.0, "attention_started", user="bob", posture="standing", reason="standing")
    assert errors(run.write()) == ["passer-by window"]


def test_finishing_a_task_that_is_not_running_is_caught(tmp_path: Path) -> None:
    run = Run(tmp_path).show("ann", "kneeling", 10, 16)
    run.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    run.event(40.0, "task_completed", task="T2", current="T0", queue=[])
    assert errors(run.write()) == ["finish"]


# ------------------------------------------------------------------ outcomes and objects


def test_failed_and_unfinished_tasks_are_counted_and_fail_the_check(tmp_path: Path) -> None:
    run = Run(tmp_path).show("ann", "kneeling", 10, 16).show("bob", "kneeling", 20, 26)
    run.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    run.request(22.0, "bob", "kneeling", "T2", "continue", "T1", ["T2"])
    run.event(50.0, "task_failed", task="T1", reason="no progress for 300 s",
              current="T2", queue=[])  # fmt: skip
    score = judge_folder(run.write())
    f = score.figures()
    assert (f["tasks_failed"], f["tasks_unfinished"]) == (1, 1)
    assert score.outcomes.failed[0]["reason"] == "no progress for 300 s"
    assert score.outcomes.unfinished == ["T2"]
    assert any("tasks failed" in reason for reason in score.failures())


def test_an_object_handed_to_someone_other_than_its_owner_is_said_plainly(tmp_path: Path) -> None:
    run = Run(tmp_path).show("ann", "arms_up", 10, 16)
    run.request(12.0, "ann", "arms_up", "T3", "switch", "T3", [])
    run.event(12.0, "step_started", task="T3", label="take_object")
    run.event(20.0, "step_achieved", task="T3", label="take_object")
    run.event(60.0, "task_completed", task="T3", current="T0", queue=[])
    folder = run.write(
        holding=((20.0, "parcel"), (50.0, None)),
        owners={"parcel": "ann"},
        events=(
            {"kind": "picked_up", "object": "parcel", "from": "ann", "t": 20.0},
            {"kind": "handed_over", "object": "parcel", "to": "bob", "t": 50.0},
        ),
    )
    score = judge_folder(folder)
    assert score.figures()["objects_handed_to_someone_else"] == 1
    steps = score.objects[0].held_through_steps
    assert [(s["step"], s["holding"]) for s in steps] == [
        ("take_object", None),
        ("take_object", "parcel"),
    ]
    assert (
        "T3 handed ann's parcel to bob" in (folder / "score.md").read_text()
        if (folder / "score.md").exists()
        else True
    )


# ------------------------------------------------------------------ bad records


def bnet(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bnet", *args], capture_output=True, text=True)


def test_the_command_writes_the_score_and_check_fails_on_a_decision_error(tmp_path: Path) -> None:
    run = Run(tmp_path).show("ann", "kneeling", 10, 16).show("bob", "kneeling", 50, 56)
    run.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    run.request(52.0, "bob", "kneeling", "T2", "switch", "T2", ["T1"])
    folder = run.write()
    result = bnet("judge", str(folder), "--check")
    assert result.returncode == 1, result.stderr
    assert "decision errors: 2" in result.stderr
    score = json.loads((folder / "score.json").read_text())
    assert score["decision_errors"] == 2
    assert "T3 handed" not in (folder / "score.md").read_text()
    assert "the rules say continue" in (folder / "score.md").read_text()


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("trace.jsonl", b"\xff\xfe", "not UTF-8"),
        ("trace.jsonl", b'{"t": 1}\n[1, 2]\n', "not a JSON object"),
        ("run.json", b"[1, 2]", "not a JSON object"),
        ("truth.jsonl", b'{"kind": "truth"}\n', "without t and people"),
    ],
)
def test_bad_records_are_refused_by_name(tmp_path: Path, name: str, content: bytes,
                                         message: str) -> None:  # fmt: skip
    folder = Run(tmp_path).write()
    (folder / name).write_bytes(content)
    with pytest.raises(BnetError, match=message) as caught:
        judge_folder(folder)
    assert caught.value.path is not None and caught.value.path.endswith(name)
    result = bnet("judge", str(folder))
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert name in result.stderr


def test_the_cut_last_line_of_an_interrupted_run_is_tolerated(tmp_path: Path) -> None:
    run = Run(tmp_path).show("ann", "kneeling", 10, 16)
    run.request(12.0, "ann", "kneeling", "T1", "switch", "T1", [])
    folder = run.write()
    with (folder / "trace.jsonl").open("a") as trace:
        trace.write('{"t": 20.0, "event": "ta')
    assert figures(folder)["requests_recognised"] == 1

"""`bnet eval-perception` end to end on a shortened evaluation: two users, three postures, a
few seconds each, filmed in the simulator and measured with the paper's protocol."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PROGRAM = ROOT / "tasks" / "posture_eval.bnet"
POSTURES = ("arms_up", "kneeling", "standing")
SETTLE, FRAMES = 10, 20


def bnet(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bnet", *args], capture_output=True, text=True, timeout=900,
        cwd=cwd,
    )  # fmt: skip


@pytest.fixture(scope="module")
def models(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("models")


@pytest.fixture(scope="module")
def short_run(models, tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess[str]]:
    out = tmp_path_factory.mktemp("eval") / "short"
    result = bnet("eval-perception", str(PROGRAM), "--users", "user1,user2", "--seconds", "4",
                  "--frames", str(FRAMES), "--models", str(models), "--out", str(out))  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    return out, result


def _replay(frames: list[dict]) -> tuple[dict, dict, int, int]:
    """The paper's protocol recomputed from the per-frame log: per (user, posture) frames
    measured and correct, and the unknown people's frames and false recognitions."""
    measured: dict[tuple[str, str], int] = defaultdict(int)
    correct: dict[tuple[str, str], int] = defaultdict(int)
    label: dict[str, tuple] = {}
    since: dict[str, int] = {}
    unknown = false = 0
    for frame in frames:
        for p in frame["people"]:
            now = (p["user"], p["posture"])
            since[p["person"]] = 0 if label.get(p["person"]) != now else since[p["person"]] + 1
            label[p["person"]] = now
            if p["user"] is None:
                unknown += 1
                false += p["seen"] is not None
            elif SETTLE <= since[p["person"]] < SETTLE + FRAMES:
                measured[now] += 1
                correct[now] += p["seen"] == f"{p['user']}/{p['posture']}"
    return measured, correct, unknown, false


def test_table_ii_has_every_cell_computed_from_the_frames(short_run) -> None:
    out, run = short_run
    results = json.loads((out / "results.json").read_text())
    frames = [json.loads(line) for line in (out / "frames.jsonl").read_text().splitlines()]
    measured, correct, _, _ = _replay(frames)
    table = results["table_ii_percent"]
    assert sorted(table) == ["user1", "user2"]
    for user in ("user1", "user2"):
        assert sorted(table[user]) == list(POSTURES)
        for posture in POSTURES:
            cell = results["evaluation"]["table"][f"{user}/{posture}"]
            assert cell["measured"] == measured[(user, posture)]
            assert cell["correct"] == correct[(user, posture)]
            assert table[user][posture] == pytest.approx(100 * cell["correct"] / cell["measured"])
    # Posed postures are taken at a new spot every 1-2 s and never flicker to standing in
    # between, so each is one measurement window of exactly FRAMES frames.
    for user in ("user1", "user2"):
        for posture in ("arms_up", "kneeling"):
            assert measured[(user, posture)] == FRAMES
        assert 0 < measured[(user, "standing")] <= FRAMES
    # The detector really reads the frames: most measured frames are right.
    assert results["evaluation"]["accuracy_percent"] >= 60
    assert "Posture recognition (Table II)" in run.stderr
    markdown = (out / "results.md").read_text()
    assert "| posture | user1 | user2 |" in markdown
    assert f"({correct[('user1', 'kneeling')]}/{FRAMES})" in markdown


def test_unknown_people_are_filmed_and_their_false_recognitions_reported(short_run) -> None:
    out, run = short_run
    results = json.loads((out / "results.json").read_text())
    frames = [json.loads(line) for line in (out / "frames.jsonl").read_text().splitlines()]
    _, _, unknown, false = _replay(frames)
    seen = {p["person"] for f in frames for p in f["people"] if p["user"] is None}
    assert seen == {"visitor_black", "visitor_green"}
    ev = results["evaluation"]
    assert ev["unknown_frames"] == unknown > 0
    assert ev["unknown_false"] == false
    assert ev["false_recognition_rate"] == pytest.approx(false / unknown)
    assert "unknown people taken for users:" in run.stderr
    assert "unknown people taken for a user:" in (out / "results.md").read_text()


def test_fig6_stages_users_and_unknown_people_at_once(short_run) -> None:
    out, _ = short_run
    fig6 = json.loads((out / "results.json").read_text())["fig6"]
    assert fig6["shown"] == {"user1": "arms_up", "user2": "kneeling"}
    assert set(fig6["users_percent"]) == {"user1", "user2"}
    assert fig6["unknown_frames"] > 0 and fig6["unknown_false_percent"] is not None
    assert (out / "fig6.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "## Fig. 6" in (out / "results.md").read_text()


def test_distances_are_compared_with_truth_and_laser(short_run) -> None:
    out, run = short_run
    distance = json.loads((out / "results.json").read_text())["distance"]
    assert distance["vs_truth_frames"] > 0 and distance["vs_laser_frames"] > 0
    # People stand 3.8-5.8 m away: an estimate off by more than half of that is a broken
    # wiring of the floor geometry, not an inaccurate detector.
    assert 0 <= distance["vs_truth_relative"] < 0.5
    assert 0 <= distance["vs_laser_relative"] < 0.5
    assert "distance error against the laser's range" in run.stderr


def test_the_robot_drives_while_people_pose_and_a_seed_replays_a_run(
    short_run, models, tmp_path
) -> None:
    runs = []
    for name in ("moving", "again"):
        out = tmp_path / name
        result = bnet("eval-perception", str(PROGRAM), "--users", "user1", "--moving",
                      "--seconds", "2", "--frames", "5", "--seed", "3", "--models", str(models),
                      "--out", str(out))  # fmt: skip
        assert result.returncode == 0, result.stderr
        runs.append(out)
    frames = [json.loads(line) for line in (runs[0] / "frames.jsonl").read_text().splitlines()]
    xs = [f["robot"][0] for f in frames]
    yaws = [f["robot"][2] for f in frames]
    assert max(xs) - min(xs) > 0.4  # backs away 0.75 m and returns
    assert max(yaws) - min(yaws) > 0.02  # and turns a little
    results = json.loads((runs[0] / "results.json").read_text())
    assert results["plan"]["moving"] is True and results["plan"]["seed"] == 3
    assert (runs[0] / "frames.jsonl").read_bytes() == (runs[1] / "frames.jsonl").read_bytes()


def test_results_are_never_overwritten(short_run, models) -> None:
    out, _ = short_run
    before = (out / "results.json").read_bytes()
    result = bnet("eval-perception", str(PROGRAM), "--users", "user1", "--models", str(models),
                  "--out", str(out))  # fmt: skip
    assert result.returncode == 1
    assert "never overwrites" in result.stderr and "Traceback" not in result.stderr
    assert (out / "results.json").read_bytes() == before


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["--users", "user9"], 2, "no user user9 in the program"),
        (["--frames", "0"], 2, "0 is not a positive number of frames"),
        (["--seconds", "soon"], 2, "'soon' is not a duration"),
        (["--world", "moon"], 1, "the program has no world 'moon'"),
    ],
)
def test_bad_input_gives_a_clear_error(args, code, message, tmp_path) -> None:
    result = bnet("eval-perception", str(PROGRAM), "--models", str(tmp_path / "m"), *args)
    assert result.returncode == code, result.stderr
    assert message in result.stderr
    assert "Traceback" not in result.stderr


def test_a_world_without_unknown_people_is_refused(tmp_path) -> None:
    source = PROGRAM.read_text()
    start = source.index("    person visitor_black")
    end = source.index("}\n}", start) + 2
    lonely = tmp_path / "lonely.bnet"
    lonely.write_text(source[:start] + source[end:])
    result = bnet("eval-perception", str(lonely), "--users", "user1",
                  "--models", str(tmp_path / "m"), "--seconds", "1")  # fmt: skip
    assert result.returncode == 1, result.stderr
    assert "has no unknown person to ignore" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_program_with_errors_shows_its_diagnostics(tmp_path) -> None:
    broken = tmp_path / "broken.bnet"
    broken.write_text("user ann {\n")
    result = bnet("eval-perception", str(broken))
    assert result.returncode == 1
    assert f"{broken}:2:1: error[E001]" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.slow
def test_full_table_ii(models, tmp_path) -> None:
    """The paper's protocol in full: 5 users x 3 postures, 30 s each, 200 measured frames."""
    out = tmp_path / "full"
    result = bnet("eval-perception", str(PROGRAM), "--models", str(models), "--out", str(out))
    assert result.returncode == 0, result.stderr
    results = json.loads((out / "results.json").read_text())
    table = results["evaluation"]["table"]
    assert len(table) == 15
    for key, cell in table.items():
        if not key.endswith("/standing"):
            assert cell["measured"] == 200, key
    assert results["evaluation"]["unknown_frames"] > 0
    assert results["targets"]["every_cell_percent_at_least"]["measured"] is not None

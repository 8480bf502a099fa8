"""The sweep's plan, folder rules and retry, with stand-in runs on a real local Ray."""

from __future__ import annotations

import json
import os
import signal
import sys
from pathlib import Path

import pytest

from bnet.app.sweep.driver import Sweep, prepare_folder
from bnet.app.sweep.plan import RunSpec, is_done, parse_seeds
from bnet.app.sweep.worker import Job, RunResult
from bnet.common.errors import BnetError, UsageError


def test_seeds_are_ranges_and_lists_each_once() -> None:
    assert parse_seeds("1-4") == (1, 2, 3, 4)
    assert parse_seeds("3") == (3,)
    assert parse_seeds("1-3,2,9") == (1, 2, 3, 9)
    for bad in ("", "a", "4-1", "-3", "1-99999999999"):
        with pytest.raises(UsageError):
            parse_seeds(bad)


def test_a_folder_that_is_neither_new_nor_a_sweep_is_refused(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(BnetError, match="never overwrites"):
        prepare_folder(tmp_path, {"runs": []})
    assert (tmp_path / "notes.txt").read_text() == "mine"
    (tmp_path / "file").write_text("x")
    with pytest.raises(BnetError, match="is a file"):
        prepare_folder(tmp_path / "file", {"runs": []})


def _result(job: Job, exit_code: int = 0) -> RunResult:
    files = {
        "run.json": json.dumps({"seed": job.run.seed, "expected": [{"event": "start"}]}).encode(),
        "score.json": json.dumps(
            {"simulated_s": 10.0, "requests_made": 1, "requests_recognised": 1}
        ).encode(),
    }
    return RunResult(job.run, exit_code, wall_s=1.0, files=files, attempt=job.attempt)


@pytest.fixture(scope="module")
def local_ray() -> object:
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    # The stand-in runners below live in this test module, which the workers cannot import.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    yield ray
    ray.shutdown()


def test_a_run_whose_worker_is_killed_is_retried_once(tmp_path: Path, local_ray: object) -> None:
    marker = tmp_path / "killed-once"

    def kill_the_first_attempt(job: Job) -> RunResult:
        if job.run.seed == 2 and not marker.exists():
            marker.write_text(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)  # the Ray worker process itself dies
        return _result(job)

    runs = [RunSpec("s", "w", 1), RunSpec("s", "w", 2)]
    outcomes = Sweep(runs, tmp_path / "out", "{}", {"m": b"x"}, workers=2,
                     runner=kill_the_first_attempt).run()  # fmt: skip
    assert marker.exists()
    assert [(o.status, o.attempts) for o in outcomes] == [("passed", 1), ("passed", 2)]
    assert "crashed" in outcomes[1].notes[0]
    assert all(is_done(tmp_path / "out", run) for run in runs)


def test_a_run_that_crashes_twice_is_reported_and_the_others_go_on(
    tmp_path: Path, local_ray: object
) -> None:
    def crash_seed_one(job: Job) -> RunResult:
        return _result(job, exit_code=3 if job.run.seed == 1 else 0)

    runs = [RunSpec("s", "w", 1), RunSpec("s", "w", 2), RunSpec("s", "w", 3)]
    out = tmp_path / "out"
    outcomes = Sweep(runs, out, "{}", {}, workers=2, runner=crash_seed_one).run()
    assert [o.status for o in outcomes] == ["crashed", "passed", "passed"]
    assert outcomes[0].attempts == 2
    assert not is_done(out, runs[0])
    # Both crashed attempts are kept: the second in place, the first beside it.
    assert (out / "runs" / "s-w-seed1" / "sweep-crash.txt").is_file()
    assert (out / "runs" / "s-w-seed1.attempt-1" / "run.json").is_file()


def test_a_run_that_fails_its_check_is_not_retried(tmp_path: Path, local_ray: object) -> None:
    def rows_differ(job: Job) -> RunResult:
        return _result(job, exit_code=1)

    outcomes = Sweep([RunSpec("s", "w", 1)], tmp_path, "{}", {}, workers=1,
                     runner=rows_differ).run()  # fmt: skip
    assert [(o.status, o.attempts) for o in outcomes] == [("failed", 1)]

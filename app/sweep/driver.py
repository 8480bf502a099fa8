"""The sweep's driver: Ray started in-process (or an existing cluster joined), models shared
through the object store, runs dispatched a few at a time, results written as they come."""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from bnet.app.judge.score import JUDGE_FAILURES
from bnet.app.sweep.plan import DONE, RunSpec, is_done, run_folder
from bnet.app.sweep.worker import Job, RunResult, run_bnet
from bnet.common.errors import BnetError

Runner = Callable[[Job], RunResult]

SWEEP = "sweep.json"
CRASH = "sweep-crash.txt"


@dataclass(slots=True)
class Outcome:
    run: RunSpec
    status: str
    """"passed", "failed" (its check), "crashed" (twice), or "skipped" (done before)."""
    attempts: int = 0
    wall_s: float | None = None
    notes: list[str] = field(default_factory=list)


def _execute(runner: Runner, job: Job, models: dict[str, bytes]) -> RunResult:
    """The Ray task. `models` travels as its own argument, an object reference the worker
    resolves from the object store: put there once, not copied into every job."""
    return runner(replace(job, models=models))


def _status(result: RunResult) -> str:
    if result.crashed:
        return "crashed"
    if result.exit_code != 0:
        return "failed"
    meta = json.loads(result.files.get("run.json", b"{}") or b"{}")
    score = json.loads(result.files.get("score.json", b"{}") or b"{}")
    if not meta.get("expected") and any(score.get(key) for key in JUDGE_FAILURES):
        return "failed"  # judged runs (no expected rows) fail on the judge's check
    return "passed"


def _aside(folder: Path) -> Path:
    for index in range(1, 10_000):
        candidate = folder.with_name(f"{folder.name}.attempt-{index}")
        if not candidate.exists():
            return candidate
    raise BnetError("too many earlier attempts kept", path=folder)


def store(out: Path, result: RunResult, status: str, attempts: int) -> None:
    """The run's files into out/runs/NAME, whole or not at all (staged, then renamed); an
    earlier incomplete attempt there is kept beside it as NAME.attempt-K."""
    folder = run_folder(out, result.run)
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = folder.with_name(f".{folder.name}.incoming")
    if staging.exists():
        shutil.rmtree(staging)  # the sweep's own scratch from an interrupted write
    staging.mkdir()
    for name, data in result.files.items():
        (staging / name).write_bytes(data)
    record = {
        "run": result.run.to_dict(),
        "status": status,
        "exit_code": result.exit_code,
        "wall_s": round(result.wall_s, 3),
        "attempts": attempts,
    }
    if status == "crashed":
        (staging / CRASH).write_text(result.stderr_tail, encoding="utf-8")
    else:
        (staging / DONE).write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    if folder.exists():
        folder.rename(_aside(folder))
    staging.rename(folder)


def prepare_folder(out: Path, plan: dict[str, Any]) -> None:
    """out is new, empty, or an earlier sweep's (resumed); anything else is refused."""
    record = out / SWEEP
    if out.exists() and not out.is_dir():
        raise BnetError("exists and is a file, not a folder", path=out)
    if out.is_dir() and any(out.iterdir()) and not record.is_file():
        raise BnetError(
            "the folder exists, is not empty and holds no sweep; bnet never overwrites results",
            path=out,
            hint="name a new folder, or the folder of the sweep to resume",
        )
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise BnetError(f"cannot create the folder ({error.strerror})", path=out) from None
    if not record.is_file():
        record.write_text(json.dumps(plan, indent=2) + "\n", encoding="utf-8")


class _Ray:
    """Ray, imported and started only for a sweep."""

    def __init__(self, address: str | None, workers: int) -> None:
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # nothing leaves the machine
        try:
            import ray
        except ImportError:
            raise BnetError(
                "bnet sweep runs on Ray, which is not installed",
                hint="pip install 'bnet[sweep]'",
            ) from None

        self.ray = ray
        self.started = not ray.is_initialized()
        if self.started:
            options: dict[str, Any] = {"log_to_driver": False, "logging_level": "ERROR"}
            if address in (None, "local"):
                options.update(num_cpus=workers, include_dashboard=False)
            else:
                options["address"] = address
            ray.init(**options)
        self.task = ray.remote(num_cpus=1, max_retries=0)(_execute)

    def close(self) -> None:
        if self.started:
            self.ray.shutdown()


class Sweep:
    def __init__(
        self,
        runs: Sequence[RunSpec],
        out: Path,
        program_json: str,
        models: dict[str, bytes],
        *,
        workers: int,
        address: str | None = None,
        console: Console | None = None,
        runner: Runner = run_bnet,
    ) -> None:
        self.runs = list(runs)
        self.out = out
        self.program_json = program_json
        self.models = models
        self.workers = max(1, workers)
        self.address = address
        self.console = console or Console(stderr=True)
        self.runner = runner

    def run(self) -> list[Outcome]:
        outcomes = {run: Outcome(run, "skipped") for run in self.runs if is_done(self.out, run)}
        todo = [run for run in self.runs if run not in outcomes]
        if todo:
            ray = _Ray(self.address, self.workers)
            try:
                outcomes.update(self._dispatch(ray, todo, skipped=len(outcomes)))
            finally:
                ray.close()
        return [outcomes[run] for run in self.runs]

    def _dispatch(self, ray: _Ray, todo: list[RunSpec], *, skipped: int) -> dict[RunSpec, Outcome]:
        models = ray.ray.put(self.models)
        queue = [Job(run, self.program_json, {}, 1) for run in todo]
        running: dict[Any, Job] = {}
        done: dict[RunSpec, Outcome] = {}
        columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                   TimeElapsedColumn())  # fmt: skip
        with Progress(*columns, console=self.console, transient=False) as progress:
            bar = progress.add_task("sweep", total=len(self.runs), completed=skipped)
            while queue or running:
                while queue and len(running) < self.workers:
                    job = queue.pop(0)
                    running[ray.task.remote(self.runner, job, models)] = job
                ready, _ = ray.ray.wait(list(running), num_returns=1)
                job = running.pop(ready[0])
                retry = self._collect(ray, ready[0], job, done)
                if retry is not None:
                    queue.append(retry)
                else:
                    progress.advance(bar)
                failed = sum(1 for o in done.values() if o.status in ("failed", "crashed"))
                progress.update(bar, description=f"sweep: {len(running)} running, {failed} failed")
        return done

    def _collect(self, ray: _Ray, ref: Any, job: Job, done: dict[RunSpec, Outcome]) -> Job | None:
        """Store a finished run; a crashed one (or a lost worker) is retried once."""
        try:
            result: RunResult = ray.ray.get(ref)
        except ray.ray.exceptions.RayError as error:
            lost = f"the worker was lost: {type(error).__name__}: {str(error)[-300:]}"
            result = RunResult(job.run, -1, 0.0, attempt=job.attempt, stderr_tail=lost)
        status = _status(result)
        note = f"attempt {job.attempt}: {status} (exit {result.exit_code})"
        if status == "crashed" and job.attempt == 1:
            why = result.stderr_tail.strip()[-200:]
            self.console.print(f"[yellow]{job.run.name} crashed ({why}); retrying once")
            if result.files:
                store(self.out, result, status, job.attempt)
            done[job.run] = Outcome(job.run, "crashed", job.attempt, notes=[note])
            return Job(job.run, job.program_json, job.models, 2)
        store(self.out, result, status, job.attempt)
        notes = (done[job.run].notes if job.run in done else []) + [note]
        done[job.run] = Outcome(job.run, status, job.attempt, result.wall_s, notes)
        if status != "passed":
            self.console.print(f"[red]{job.run.name}: {status}")
        return None

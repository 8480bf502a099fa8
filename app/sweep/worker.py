"""One run of a sweep, inside a Ray worker.

The worker may be on another machine, so it gets everything by value (the compiled program,
the posture models' bytes) and gives everything back by value (the run folder's files): no
path of the driver's is assumed to exist where the run happens.  The run itself is `bnet run`
in a child process, so a run that crashes or is killed takes only itself down.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from bnet import ir
from bnet.app.sweep.plan import RunSpec
from bnet.app.training.models import CameraSetup, held_object, model_key, trained_postures

STDERR_TAIL = 4000
"""How much of a run's standard error comes back: enough for the traceback of a crash."""


@dataclass(frozen=True, slots=True)
class Job:
    run: RunSpec
    program_json: str
    models: dict[str, bytes]
    """Model cache files by their path inside the cache."""
    attempt: int = 1


@dataclass(slots=True)
class RunResult:
    run: RunSpec
    exit_code: int
    wall_s: float
    files: dict[str, bytes] = field(default_factory=dict)
    stderr_tail: str = ""
    attempt: int = 1

    @property
    def crashed(self) -> bool:
        """Neither done (0) nor a clean failure (1: rows differ, or bad input): a bug in
        bnet (3), a signal, or a lost worker."""
        return self.exit_code not in (0, 1)


def materialise_models(models: dict[str, bytes]) -> Path:
    """The models as a cache folder on this machine, written once per set of models (the
    folder is named by their digest and appears whole, by a rename)."""
    digest = hashlib.sha256()
    for name in sorted(models):
        digest.update(name.encode() + b"\0" + hashlib.sha256(models[name]).digest())
    root = Path(tempfile.gettempdir()) / "bnet-sweep-models"
    folder = root / digest.hexdigest()[:16]
    if folder.is_dir():
        return folder
    root.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix="incoming-", dir=root))
    for name, data in models.items():
        path = staging / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    # Another worker on this machine may have been first: its copy is the same.
    with contextlib.suppress(OSError):
        os.rename(staging, folder)
    if staging.exists():
        shutil.rmtree(staging)
    return folder


def run_bnet(job: Job) -> RunResult:
    """`bnet run` of one (scenario, world, seed), its folder's files returned."""
    run = job.run
    with tempfile.TemporaryDirectory(prefix="bnet-sweep-") as scratch:
        work = Path(scratch)
        program = work / "program.ir.json"
        program.write_text(job.program_json, encoding="utf-8")
        out = work / "run"
        command = bnet_command(run, program, materialise_models(job.models), out)
        started = time.perf_counter()
        finished = subprocess.run(command, capture_output=True, text=True, cwd=work)
        wall = time.perf_counter() - started
        files = {}
        if out.is_dir():
            files = {path.name: path.read_bytes() for path in out.iterdir() if path.is_file()}
        return RunResult(
            run=run,
            exit_code=finished.returncode,
            wall_s=wall,
            files=files,
            stderr_tail=finished.stderr[-STDERR_TAIL:],
            attempt=job.attempt,
        )


def bnet_command(run: RunSpec, program: Path, models: Path, out: Path) -> list[str]:
    """The command line of one run: `bnet run` of its (scenario, world, seed), or `bnet soak`
    of its world for its hours."""
    common = ["--seed", str(run.seed), "--models", str(models), "--out", str(out), "--quiet"]
    if run.soak_hours is not None:
        return [sys.executable, "-m", "bnet", "soak", str(program), "--world", run.world,
                "--hours", f"{run.soak_hours:g}", *common]  # fmt: skip
    command = [sys.executable, "-m", "bnet", "run", str(program), "--scenario", run.scenario,
               "--world", run.world, *common, "--check"]  # fmt: skip
    if run.until is not None:
        command += ["--until", f"{run.until}s"]
    return command


def model_files(program: ir.Program, cache: Path, camera: CameraSetup) -> dict[str, bytes]:
    """The cache files of the models `program` needs, by their path inside the cache (as
    `ensure_models` lays them out), to be sent to the workers."""
    files = {}
    for user in program.users:
        held = held_object(program, user)
        for posture in trained_postures(program):
            name = f"{model_key(user, posture, camera, held)}/{user.name}-{posture}.npz"
            files[name] = (cache / name).read_bytes()
    return files

"""What the commands that run the simulator share: fresh result folders, and posture models
trained (once) with a progress bar."""

from __future__ import annotations

from pathlib import Path

from bnet.common.errors import BnetError


def new_run_folder(base: Path, label: str) -> Path:
    """A folder no earlier run wrote: BASE/LABEL, BASE/LABEL-2, ..."""
    for index in range(1, 10_000):
        folder = base / (label if index == 1 else f"{label}-{index}")
        try:
            folder.mkdir(parents=True, exist_ok=False)
            return folder
        except FileExistsError:
            continue
    raise BnetError(f"too many runs named {label} in {base}")


def results_folder(out: Path | None, label: str) -> Path:
    """`out` if it is new or empty, else a new folder under runs/; never an earlier run's."""
    if out is None:
        return new_run_folder(Path("runs"), label)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise BnetError(
            "the output folder exists and is not empty; bnet never overwrites results",
            path=out,
            hint="name a new folder, or leave out --out to get one under runs/",
        )
    out.mkdir(parents=True, exist_ok=True)
    return out


def models_for(console, program, cache: Path, camera):
    """The program's posture models from the cache, training the missing ones first."""
    from rich.progress import Progress

    from bnet.app.training.models import ensure_models, missing_models

    missing = missing_models(program, cache, camera)
    if not missing:
        return ensure_models(program, cache, camera)
    console.print(
        f"training {len(missing)} posture model(s) in the simulator (once; cached in {cache})"
    )
    with Progress(console=console, transient=True) as progress:
        bar = progress.add_task("training", total=len(missing))
        finished: set[str] = set()

        def advance(name: str, fraction: float) -> None:
            progress.update(bar, description=f"training {name}")
            if fraction >= 1.0 and name not in finished:
                finished.add(name)
                progress.update(bar, completed=len(finished))

        models = ensure_models(program, cache, camera, progress=advance)
        progress.update(bar, completed=len(missing))
    return models

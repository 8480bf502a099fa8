"""What the commands that run the simulator share: their numeric options, fresh result
folders checked before any work starts, and posture models trained (once) with a progress
bar."""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from bnet.common.errors import BnetError

if TYPE_CHECKING:
    from rich.console import Console

    from bnet import ir
    from bnet.app.training.models import CameraSetup
    from bnet.perception.model import PostureModel

# Seeds are what numpy's and pybullet's generators take without folding: 32 bits, unsigned.
MAX_SEED = 2**32 - 1


def seed(text: str) -> int:
    """An argparse type: a whole number in 0..2**32-1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"{text} is not a seed; seeds run from 0 to {MAX_SEED}")
    return value


def _existing_ancestor(path: Path) -> Path:
    """The nearest of `path` and its parents that exists (the current folder at worst)."""
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path(".")


def _folder_problem(path: Path) -> str | None:
    """Why a folder cannot be made or written at `path` (a file in the way, a parent that
    takes no new entries), or None.  Writing is tried with a scratch folder, removed at
    once: permissions alone do not tell (root, read-only mounts, /proc)."""
    ancestor = _existing_ancestor(path)
    where = "it" if ancestor == path else str(ancestor)
    if not ancestor.is_dir():
        return f"{where} is a file, not a folder"
    try:
        with tempfile.TemporaryDirectory(dir=ancestor, prefix=".bnet-probe-"):
            pass
    except OSError as error:
        return f"nothing can be written in {ancestor} ({error.strerror or error})"
    return None


def check_results_folder(out: Path | None) -> None:
    """Refuse an `--out` that `results_folder` could not create, before minutes of work."""
    if out is None:
        return
    problem = _folder_problem(out)
    if problem is not None:
        raise BnetError(
            f"cannot make the output folder: {problem}",
            path=out,
            hint="name a new folder, or leave out --out to get one under runs/",
        )
    if out.is_dir() and any(out.iterdir()):
        raise BnetError(
            "the output folder exists and is not empty; bnet never overwrites results",
            path=out,
            hint="name a new folder, or leave out --out to get one under runs/",
        )


def _make_folder(folder: Path, *, exist_ok: bool) -> None:
    """`mkdir -p`, its failures (a file in the way, no permission) as one clear message."""
    try:
        folder.mkdir(parents=True, exist_ok=exist_ok)
    except FileExistsError:
        raise
    except OSError as error:
        problem = _folder_problem(folder) or error.strerror or str(error)
        raise BnetError(f"cannot make the output folder: {problem}", path=folder) from None


def new_run_folder(base: Path, label: str) -> Path:
    """A folder no earlier run wrote: BASE/LABEL, BASE/LABEL-2, ..."""
    for index in range(1, 10_000):
        folder = base / (label if index == 1 else f"{label}-{index}")
        try:
            _make_folder(folder, exist_ok=False)
            return folder
        except FileExistsError:
            continue
    raise BnetError(f"too many runs named {label} in {base}")


def results_folder(out: Path | None, label: str) -> Path:
    """`out` if it is new or empty, else a new folder under runs/; never an earlier run's."""
    if out is None:
        return new_run_folder(Path("runs"), label)
    check_results_folder(out)
    _make_folder(out, exist_ok=True)
    return out


def check_models_folder(cache: Path) -> None:
    """Refuse a model cache that trained models could not be saved in (a file where the
    folder should be, a folder that cannot be made or written) before training starts."""
    problem = _folder_problem(cache)
    if problem is not None:
        raise BnetError(
            f"the posture model cache is unusable: {problem}",
            path=cache,
            hint="name a writable folder with --models",
        )


def models_for(
    console: Console, program: ir.Program, cache: Path, camera: CameraSetup
) -> list[PostureModel]:
    """The program's posture models from the cache, training the missing ones first."""
    from rich.progress import Progress

    from bnet.app.training.models import ensure_models, missing_models

    missing = missing_models(program, cache, camera)
    if not missing:
        return ensure_models(program, cache, camera)
    check_models_folder(cache)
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


RENDERERS = ("tiny", "raster")


def add_renderer_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--renderer",
        choices=RENDERERS,
        default="raster",
        help="who draws the camera's frames: raster (the world's own primitives, the "
        "default) or tiny (pybullet's TinyRenderer, its reference, about 5x slower); posture "
        "models are trained and cached per renderer (docs/robots.md, Two renderers)",
    )

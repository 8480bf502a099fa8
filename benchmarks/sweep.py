"""How much faster a sweep goes with more Ray workers, and what Ray adds per run.

    python benchmarks/sweep.py [--runs 8] [--program tests/e2e/errand.bnet] [--until 20s] [--json]

Runs the same N short runs (seeds 1..N of the program's first scenario) three ways in one
process: one after another as plain `bnet run` child processes with no Ray (the baseline),
then as a sweep on a local Ray with 1 worker, then with 2.  Prints the wall time of each, the
speed-up of 2 workers over 1 (target on this 2-core machine: at least 1.7 x) and Ray's
overhead per run (1-worker sweep minus the baseline, over N).  `--json` prints the figures as
one JSON object as the last line.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from bnet import ir
from bnet.app.program import load_program
from bnet.app.sweep.driver import Sweep
from bnet.app.sweep.plan import RunSpec
from bnet.app.sweep.worker import Job, model_files, run_bnet
from bnet.app.training.models import CameraSetup, default_cache_dir, ensure_models
from bnet.commands.run import parse_duration
from bnet.common.quiet import native_stdout_silenced


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--program", default="tests/e2e/errand.bnet")
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--until", type=parse_duration, default=20.0)
    parser.add_argument("--models", type=Path)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    program = load_program(args.program)
    scenario = program.scenarios[0]
    camera = CameraSetup()
    cache = args.models or default_cache_dir()
    with native_stdout_silenced():
        ensure_models(program, cache, camera)
    models = model_files(program, cache, camera)
    program_json = ir.dump_json(program)
    runs = [
        RunSpec(scenario.name, scenario.world, seed, args.until) for seed in range(1, args.runs + 1)
    ]
    figures: dict[str, dict[str, float]] = {}

    started = time.perf_counter()
    for run in runs:
        run_bnet(Job(run, program_json, models))
    figures["plain, one after another"] = {"wall_s": time.perf_counter() - started}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as out:
            started = time.perf_counter()
            Sweep(runs, Path(out), program_json, models, workers=workers).run()
            figures[f"ray, {workers} worker(s)"] = {"wall_s": time.perf_counter() - started}

    plain = figures["plain, one after another"]["wall_s"]
    one, two = figures["ray, 1 worker(s)"]["wall_s"], figures["ray, 2 worker(s)"]["wall_s"]
    figures["ray, 2 worker(s)"]["speed_up_over_1"] = one / two
    figures["ray, 1 worker(s)"]["overhead_per_run_s"] = (one - plain) / len(runs)
    for name, values in figures.items():
        extra = "  ".join(f"{key} {value:.2f}" for key, value in values.items() if key != "wall_s")
        print(f"{name:<28} {values['wall_s']:8.1f} s  {extra}")
    print(f"speed-up, 2 workers over 1: {one / two:.2f} x (target 1.7 x)")
    if args.json:
        print(json.dumps({k: {n: round(v, 3) for n, v in d.items()} for k, d in figures.items()}))


if __name__ == "__main__":
    main()

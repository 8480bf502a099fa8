"""The cost of recording run.mcap: the same closed loop with no recorder (the baseline, in
the same process), with `--record light` and with `--record full`.

    python benchmarks/record.py [--program tests/e2e/errand.bnet] [--until 20] [--json]

Prints wall seconds, the ratio to the baseline and the recording's bytes per simulated second
for each level; `--json` adds one JSON object as the last line.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from bnet.app.loop.closed_loop import ClosedLoop
from bnet.app.record.channels import RecordLevel
from bnet.app.record.recorder import RunRecorder
from bnet.app.training.models import CameraSetup, default_cache_dir, ensure_models
from bnet.common.quiet import native_stdout_silenced
from bnet.compiler import compile_file
from bnet.runtime.trace import Trace


def run_once(program, models, until: float, level: RecordLevel, folder: Path) -> tuple[float, int]:
    scenario = program.scenarios[0]
    world = next(w for w in program.worlds if w.name == scenario.world)
    loop = ClosedLoop(program, scenario, world, models, seed=0, camera=CameraSetup(),
                      trace=Trace())  # fmt: skip
    path = folder / f"{level.value}.mcap"
    recorder = None
    if level is not RecordLevel.NONE:
        recorder = RunRecorder(path, level, loop, {"benchmark": True})
        loop.observers.append(recorder)
    started = time.perf_counter()
    try:
        loop.run(until)
    finally:
        if recorder is not None:
            recorder.finish()
        loop.close()
    wall = time.perf_counter() - started
    return wall, path.stat().st_size if path.exists() else 0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--program", default="tests/e2e/errand.bnet")
    parser.add_argument("--until", type=float, default=20.0, help="sim seconds per run")
    parser.add_argument("--models", type=Path, default=None)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    result = compile_file(args.program)
    if not result.ok or result.program is None:
        raise SystemExit(f"{args.program} does not compile")
    program = result.program
    results = {}
    with native_stdout_silenced(), tempfile.TemporaryDirectory() as folder:
        models = ensure_models(program, args.models or default_cache_dir(), CameraSetup())
        for level in (RecordLevel.NONE, RecordLevel.LIGHT, RecordLevel.FULL):
            results[level.value] = run_once(program, models, args.until, level, Path(folder))
    baseline = results["none"][0]
    print(f"{'record':<8} {'wall s':>8} {'ratio':>7} {'bytes/sim s':>12}")
    summary = {}
    for name, (wall, size) in results.items():
        ratio = wall / baseline
        print(f"{name:<8} {wall:8.2f} {ratio:7.2f} {size / args.until:12.0f}")
        summary[name] = {"wall": round(wall, 3), "ratio": round(ratio, 3),
                         "bytes_per_sim_second": round(size / args.until)}  # fmt: skip
    if args.json:
        print(json.dumps({"benchmark": "record", "until": args.until, "levels": summary}))


if __name__ == "__main__":
    main()

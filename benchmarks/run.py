"""Wall time and real-time factor of the paper's full scenarios, the detector in the loop.

    python benchmarks/run.py [--program tasks/office.bnet] [--world office] [--seed 0]
                             [--renderers raster,tiny] [--json]

Runs every scripted scenario of the program (Table IV and Table V for tasks/office.bnet; its
population scenarios are benchmarks/soak.py's) in one process, as `bnet run` would, once per
renderer (the raster renderer, bnet's default, and TinyRenderer beside it, each with models
trained on its own frames), and prints for each: simulated time, wall time, the real-time
factor, and whether the table rows matched the expected ones.  The baseline in the same run
is the same loop with the camera and the detector switched off (sim, runtime and sensors
only), so the cost of seeing is visible.  Target: a full scenario in under 2 minutes of wall
time on this 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from bnet.app.loop.closed_loop import ClosedLoop
from bnet.app.training.models import CameraSetup, default_cache_dir, ensure_models
from bnet.common.quiet import native_stdout_silenced
from bnet.compiler import compile_file
from bnet.robots.specs import RENDERERS
from bnet.runtime.trace import Trace, table_mismatches


def run_once(program, scenario, world, models, seed: int, camera: CameraSetup, *, camera_on: bool):
    loop = ClosedLoop(
        program, scenario, world, models if camera_on else [], seed=seed, camera=camera,
        trace=Trace(), camera_enabled=camera_on,
    )  # fmt: skip
    started = time.perf_counter()
    try:
        loop.run(scenario.duration or 1800.0)
    finally:
        loop.close()
    wall = time.perf_counter() - started
    mismatches = table_mismatches(loop.runtime.trace.events, scenario.expected)
    return loop.sim.time, wall, mismatches


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--program", default="tasks/office.bnet")
    parser.add_argument("--world", help="run every scenario in this world")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--models", type=Path, default=None)
    parser.add_argument(
        "--renderers",
        default="raster,tiny",
        help="who draws the frames, comma-separated, each its own run (default raster,tiny)",
    )
    parser.add_argument(
        "--json", action="store_true", help="also print the figures as one JSON object, last"
    )
    args = parser.parse_args()
    figures: dict[str, dict[str, object]] = {}
    result = compile_file(args.program)
    if not result.ok:
        raise SystemExit(f"{args.program} does not compile: {result.diagnostics[0].message}")
    program = result.program
    renderers = [name.strip() for name in args.renderers.split(",") if name.strip()]
    unknown = sorted(set(renderers) - set(RENDERERS))
    if unknown or not renderers:
        parser.error(f"--renderers: raster and/or tiny, got {args.renderers!r}")
    cameras = {name: CameraSetup(renderer=name) for name in renderers}  # type: ignore[arg-type]
    models = {}
    with native_stdout_silenced():
        for name, camera in cameras.items():
            models[name] = ensure_models(program, args.models or default_cache_dir(), camera)
    worlds = {world.name: world for world in program.worlds}
    header = ("scenario", "world", "mode", "sim s", "wall s", "x real")
    print(f"{header[0]:<12} {header[1]:<10} {header[2]:<21} {header[3]:>8} {header[4]:>8} "
          f"{header[5]:>7}  rows")  # fmt: skip
    for scenario in program.scenarios:
        if scenario.population is not None:
            continue  # people on their own timing, for hours: benchmarks/soak.py
        world = worlds[args.world or scenario.world]
        modes = [("blind baseline", renderers[0], False)]
        modes += [(f"camera+detect {name}", name, True) for name in renderers]
        for mode, renderer, camera_on in modes:
            with native_stdout_silenced():
                sim_s, wall, mismatches = run_once(
                    program, scenario, world, models[renderer], args.seed, cameras[renderer],
                    camera_on=camera_on,
                )  # fmt: skip
            rows = "match" if not mismatches else f"{len(mismatches)} differ"
            print(
                f"{scenario.name:<12} {world.name:<10} {mode:<21} {sim_s:>8.0f} {wall:>8.1f} "
                f"{sim_s / wall:>7.1f}  {rows}"
            )
            figures[f"{scenario.name} {world.name} {mode}"] = {
                "sim_s": round(sim_s, 1),
                "wall_s": round(wall, 2),
                "real_time_factor": round(sim_s / wall, 2),
                "rows_differ": len(mismatches),
            }
    if args.json:
        print(json.dumps(figures))


if __name__ == "__main__":
    main()

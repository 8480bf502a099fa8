"""Simulated hours per wall hour of a soak, beside `bnet run`'s real-time factor.

    python benchmarks/soak.py [--program tasks/office.bnet] [--world office] [--minutes 5]
                              [--seed 0] [--models DIR] [--json]

Runs, in one process and one after the other, the closed loop `bnet soak` runs (the file's
population scenario for the world, or the default one, to the end of `--minutes` of simulated
time, its resident memory sampled) and the loop `bnet run` runs on the file's default
scenario for the same simulated time, and prints each one's simulated hours per wall hour
(its real-time factor) and the soak's resident memory growth.  Target (issue 15): a soak no
slower than `bnet run`.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from bnet.app.judge.memory import RssSampler
from bnet.app.loop.closed_loop import ClosedLoop
from bnet.app.program import soak_scenario
from bnet.app.training.models import CameraSetup, default_cache_dir, ensure_models
from bnet.common.quiet import native_stdout_silenced
from bnet.compiler import compile_file
from bnet.runtime.trace import Trace


def run_loop(program, scenario, world, models, seed, camera, until, *, soak, folder):
    loop = ClosedLoop(program, scenario, world, models, seed=seed, camera=camera, trace=Trace())
    sampler = RssSampler(folder) if soak else None
    if sampler is not None:
        loop.observers.append(sampler)
    started = time.perf_counter()
    try:
        loop.run(until, to_the_end=soak)
    finally:
        loop.close()
    wall = time.perf_counter() - started
    return loop.sim.time, wall, sampler.figures() if sampler else {}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--program", default="tasks/office.bnet")
    parser.add_argument("--world", default="office")
    parser.add_argument("--minutes", type=float, default=5.0, help="simulated minutes of each")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--models", type=Path, default=None)
    parser.add_argument(
        "--json", action="store_true", help="also print the figures as one JSON object, last"
    )
    args = parser.parse_args()
    result = compile_file(args.program)
    if not result.ok or result.program is None:
        raise SystemExit(f"{args.program} does not compile: {result.diagnostics[0].message}")
    program = result.program
    worlds = {world.name: world for world in program.worlds}
    if args.world not in worlds:
        raise SystemExit(f"no world {args.world!r} in {args.program}")
    world = worlds[args.world]
    camera = CameraSetup()
    until = args.minutes * 60.0
    with native_stdout_silenced():
        models = ensure_models(program, args.models or default_cache_dir(), camera)
    default = next(s for s in program.scenarios if s.name == program.default_scenario)
    soaked = soak_scenario(program, world, until / 3600.0)
    cases = (
        ("bnet run", replace(default, world=world.name), False),
        ("bnet soak", soaked, True),
    )
    figures: dict[str, dict[str, object]] = {}
    print(
        f"{'loop':<10} {'scenario':<14} {'sim s':>7} {'wall s':>7} {'sim h / wall h':>15}  memory"
    )
    with tempfile.TemporaryDirectory() as scratch:
        for label, scenario, soak in cases:
            with native_stdout_silenced():
                sim_s, wall, memory = run_loop(
                    program, scenario, world, models, args.seed, camera, until,
                    soak=soak, folder=Path(scratch),
                )  # fmt: skip
            grown = f"{memory['rss_growth_mb']:+.1f} MiB" if memory else "-"
            print(f"{label:<10} {scenario.name:<14} {sim_s:>7.0f} {wall:>7.1f} "
                  f"{sim_s / wall:>15.2f}  {grown}")  # fmt: skip
            figures[label] = {
                "scenario": scenario.name,
                "sim_s": round(sim_s, 1),
                "wall_s": round(wall, 2),
                "sim_hours_per_wall_hour": round(sim_s / wall, 2),
                **memory,
            }
    if args.json:
        print(json.dumps(figures))


if __name__ == "__main__":
    main()

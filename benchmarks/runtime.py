"""Control-tick cost of the bnet runtime, beside py_trees ticking trees of the same size.

    python benchmarks/runtime.py [--quick]

1. The office program (tasks/office.bnet, compiled; the hand-built IR of the runtime tests
   if it does not compile): the whole `Runtime.tick` — posture filter, scheduler, network
   monitoring, fusion, drive — replayed over snapshots recorded from a closed-loop run of
   Table V in the tests' kinematic world.
2. Generated networks of 100, 1,000 and 10,000 metabehaviors, every one monitored every
   tick: a top network of parallel branches, each a sequence of leaf fusions with its own
   goal.  The sensor values change every tick so that the condition bits flip and the
   incremental skip never applies (the worst case); the steady case, where nothing the
   network reads changed, is shown too.
3. py_trees (if installed) ticking a tree of the same shape and node count, with every node
   visited each tick, in the same process; and the ratio.

Generated-network timings are the best of several batches (as timeit does); the office
tick is the median and p99 over the recorded run.  On a shared machine read the order of
magnitude.  Nothing here is asserted.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "runtime"))  # the kinematic world and IR builders

from kinematic_world import Scenario, World  # noqa: E402
from runtime_builders import office_program  # noqa: E402

from bnet import ir  # noqa: E402
from bnet.runtime import (  # noqa: E402
    DriveConfig,
    Pose,
    Runtime,
    RuntimeConfig,
    SensorSnapshot,
    TargetObservation,
)


def best_time(function, repeats: int, inner: int) -> float:
    """Seconds per call of `function()`: the best of `repeats` batches of `inner` calls.
    As with timeit, the minimum is the estimate least disturbed by other processes."""
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            function()
        samples.append((time.perf_counter() - start) / inner)
    return min(samples)


# ---------------------------------------------------------------------------- office


def office_ir() -> tuple[ir.Program, str]:
    try:
        from bnet.compiler import compile_file

        result = compile_file(ROOT / "tasks" / "office.bnet")
        if result.program is not None:
            return result.program, "compiled tasks/office.bnet"
    except Exception as error:  # the compiler is another room's work in progress
        print(f"(compiler unavailable: {error})")
    return office_program(), "hand-built office IR"


def bench_office(quick: bool) -> dict[str, float]:
    from test_closed_loop import table_v_cues

    program, origin = office_ir()
    config = RuntimeConfig(drive=DriveConfig(max_forward=0.8))
    recorder = Runtime(program, config=config)
    scenario = Scenario(World(), table_v_cues())
    recorder.trace.subscribe(scenario.listen)
    recorded = []
    for k in range(3000):  # 300 s of Table V: requests, switches, four tasks
        now = round(k * 0.1, 9)
        scenario.advance(now)
        snapshot, postures = scenario.world.snapshot(), scenario.world.postures(now)
        recorded.append((now, snapshot, postures))
        scenario.world.apply(recorder.tick(now, snapshot, postures), 0.1)

    def replay() -> list[float]:
        runtime = Runtime(program, config=config)
        costs = []
        for now, snapshot, postures in recorded:
            start = time.perf_counter()
            runtime.tick(now, snapshot, postures)
            costs.append(time.perf_counter() - start)
        return costs

    runs = [replay() for _ in range(1 if quick else 3)]
    per_tick = [statistics.median(costs) for costs in runs]
    means = [statistics.fmean(costs) for costs in runs]
    p99 = [float(np.percentile(costs, 99)) for costs in runs]
    print(f"office program ({origin}), {len(recorded)} recorded ticks of Table V:")
    print(f"  whole tick: median {min(per_tick) * 1e6:7.1f} us   mean {min(means) * 1e6:7.1f} us"
          f"   p99 {min(p99) * 1e6:7.1f} us   (target < 100 us)")  # fmt: skip
    return {
        "median_tick_us": round(min(per_tick) * 1e6, 2),
        "mean_tick_us": round(min(means) * 1e6, 2),
        "p99_tick_us": round(min(p99) * 1e6, 2),
    }


# ---------------------------------------------------------------------------- generated


FLIP_TARGETS = [f"t{k}" for k in range(8)]


def generated_program(metabehaviors: int, branch_length: int = 9) -> ir.Program:
    """A top network of parallel branches; each branch a subnetwork that is a sequence of
    `branch_length` leaf fusions.  Counting branch nodes and leaves, `metabehaviors` in all."""
    from runtime_builders import behavior, chain, near, program, task, visible

    branches = max(1, metabehaviors // (branch_length + 1))
    targets = ["hold", *FLIP_TARGETS]
    behaviors = [behavior(f"seek({t})", "goal_attraction", visible(t), goal=t) for t in targets]
    fusions, networks = [], []
    for b in range(branches):
        steps = []
        for k in range(branch_length):
            # The first step of each branch is active and never done; the others wait on
            # it, reading targets whose distances flip every tick around their thresholds.
            target = "hold" if k == 0 else FLIP_TARGETS[(b + k) % len(FLIP_TARGETS)]
            within = 0.25 if k == 0 else 1.0 + 0.001 * ((b * branch_length + k) % 500)
            fusion_id = f"f{b}_{k}"
            fusions.append(
                ir.Fusion(id=fusion_id, behaviors=(f"seek({target})",),
                          weights=((0.0,), (1.0,)), goal=near(target, within))
            )  # fmt: skip
            steps.append(fusion_id)
        networks.append(chain(f"branch{b}", steps))
    top = ir.Network(
        id="top",
        nodes=tuple(ir.Node(index=b, label=f"branch{b}",
                            metabehavior=ir.MetabehaviorRef(kind="network", id=f"branch{b}"))
                    for b in range(branches)),
        links=(),
    )  # fmt: skip
    networks.append(top)
    idle = task("T", "medium", "top", idle=True)  # idle: it never ends, so it can be timed
    return program(behaviors=behaviors, fusions=fusions, networks=networks, tasks=[idle],
                   targets=tuple(targets))  # fmt: skip


def generated_snapshots(count: int) -> list[SensorSnapshot]:
    angles = np.linspace(-math.pi / 2, math.pi / 2, 181)
    sonar = np.linspace(math.pi - 0.8, math.pi + 0.8, 8)
    rng = np.random.default_rng(7)
    snapshots = []
    for _ in range(count):
        targets = {"hold": TargetObservation(True, 5.0, 0.1)}
        for name in FLIP_TARGETS:
            targets[name] = TargetObservation(False, float(rng.uniform(0.9, 1.6)), 0.0)
        snapshots.append(SensorSnapshot(np.full(181, 6.0), angles, np.full(8, 4.0), sonar,
                                        False, False, Pose(0.0, 0.0, 0.0), targets))  # fmt: skip
    return snapshots


def py_trees_tick_cost(branches: int, branch_length: int, repeats: int) -> float | None:
    try:
        import py_trees
    except ImportError:
        return None

    class Check(py_trees.behaviour.Behaviour):
        def __init__(self, name: str, result) -> None:
            super().__init__(name)
            self.result = result

        def update(self):
            return self.result

    status = py_trees.common.Status
    root = py_trees.composites.Parallel(
        "top", policy=py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=False)
    )
    for b in range(branches):
        sequence = py_trees.composites.Sequence(f"branch{b}", memory=False)
        for k in range(branch_length):
            # All succeed but the last, which runs: every node is visited every tick.
            last = k == branch_length - 1
            sequence.add_child(Check(f"f{b}_{k}", status.RUNNING if last else status.SUCCESS))
        root.add_child(sequence)
    tree = py_trees.trees.BehaviourTree(root)
    tree.setup()
    return best_time(tree.tick, repeats, 2)


def measure(size: int, branch_length: int, quick: bool) -> tuple[str, dict[str, float]]:
    """One row of the generated-network table, and its figures."""
    program = generated_program(size, branch_length)
    runtime = Runtime(program, config=RuntimeConfig(load_plugins=False))
    progress = runtime.progress["T"]
    nodes = runtime.graphs["T"].size - 1  # the metabehaviors, not the task itself
    snapshots = generated_snapshots(64)
    vectors = [runtime.columns.fill(runtime.columns.view(s, dict(s.targets))) for s in snapshots]
    clock = {"k": 0, "t": 0.0}

    def changing() -> None:
        clock["k"] += 1
        clock["t"] += 0.1
        runtime.tick(clock["t"], snapshots[clock["k"] % len(snapshots)])

    def steady() -> None:
        clock["t"] += 0.1
        runtime.tick(clock["t"], snapshots[0])

    def monitor() -> None:  # the monitoring alone: conditions as arrays, network fixpoint
        clock["k"] += 1
        progress.evaluate(runtime.conditions.evaluate(vectors[clock["k"] % len(vectors)]))

    for _ in range(300):  # warm caches and the allocator before measuring
        changing()
    inner = max(2, 20_000 // size)
    repeats = 3 if quick else 7
    cost = best_time(changing, repeats, inner)
    branches = nodes // (branch_length + 1)
    assert int(progress.active.sum()) >= branches, "not every branch is being monitored"
    network_cost = best_time(monitor, repeats, inner)
    steady_cost = best_time(steady, repeats, inner)
    baseline = py_trees_tick_cost(branches, branch_length, 3 if size >= 10_000 or quick else 5)
    if baseline is None:
        tail = f"{'(py_trees not installed)':>33}"
    else:
        tail = (f"{baseline * 1e6:12.0f} us {baseline / nodes * 1e6:7.2f} us "
                f"{baseline / cost:6.0f}x")  # fmt: skip
    figures = {
        "metabehaviors": nodes,
        "changing_tick_us": round(cost * 1e6, 2),
        "network_only_us": round(network_cost * 1e6, 2),
        "steady_tick_us": round(steady_cost * 1e6, 2),
    }
    if baseline is not None:
        figures["py_trees_tick_us"] = round(baseline * 1e6, 2)
        figures["py_trees_ratio"] = round(baseline / cost, 2)
    return (f"  {nodes:>13,} {cost * 1e6:11.0f} us {cost / nodes * 1e6:7.3f} us "
            f"{network_cost * 1e6:10.0f} us {network_cost / nodes * 1e6:7.3f} us "
            f"{steady_cost * 1e6:9.0f} us {tail}"), figures  # fmt: skip


def bench_generated(quick: bool) -> dict[str, dict[str, float]]:
    print("generated networks, every metabehavior monitored every tick:")
    print(f"  {'metabehaviors':>13} {'changing tick':>14} {'per node':>10} "
          f"{'network only':>13} {'per node':>10} {'steady tick':>12} "
          f"{'py_trees tick':>14} {'per node':>10} {'ratio':>7}")  # fmt: skip
    figures = {}
    for size in (100, 1_000, 10_000):
        row, figures[f"generated {size}"] = measure(size, 9, quick)
        print(row)
    print("  changing: condition bits flip every tick (full evaluation); steady: nothing the")
    print("  network reads changed (incremental skip).  Ratio: py_trees tick / changing tick.")
    print("  (target: 0.3 us per node per tick or less; py_trees measured 10-15 us per node)")
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument(
        "--json", action="store_true", help="also print the figures as one JSON object, last"
    )
    args = parser.parse_args()
    figures: dict[str, object] = {"office": bench_office(args.quick)}
    figures.update(bench_generated(args.quick))
    if args.json:
        print(json.dumps(figures))


if __name__ == "__main__":
    main()

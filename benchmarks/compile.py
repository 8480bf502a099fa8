"""Compile throughput against lark's bare LALR parse of the same text, in one process.

    python benchmarks/compile.py [--sizes 1000 10000 100000] [--repeat 3]

Generates programs of about N lines (behaviors, fusion primitives with BAC tables, nested
networks, tasks, users), then times (a) lark parsing the text with the bnet grammar in its
standard LALR configuration (building lark's own tree), and (b) the whole compile: parse
(bnet's LALR driver over the tables lark makes of the same grammar, dsl/lalr.py), syntax
tree, every check, lowering to IR and the JSON dump.  Prints lines per second and the
ratio (b)/(a) speed: of the best times, and the median of each round's ratio (the two run
in turns, so a burst of load on this shared machine hits both alike).  The target is a
ratio of at least 0.7 and a 10k-line program in under a second.  Also times
`bnet lint tasks/office.bnet` as a whole process, as an editor's on-save hook runs it.

Then the corners that once grew faster than their input (`--corners` sizes them): many
targets, BAC tables of many rows with and without overlaps, a chain of thousands of steps,
networks nested thousands deep.  Each large case is timed against a small one of the same
shape in this process and printed as its size ratio next to its time ratio: a linear compile
keeps the two about equal.  `--json` ends the output with one JSON object of every figure.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import statistics
import time
from pathlib import Path

from bnet import ir
from bnet.compiler import compile_source
from bnet.dsl.parser import bare_parser

HEADER = """\
from std import laser_avoid, goal_attraction, space_attraction, nearest_obstacle, visible,
                near, standing, kneeling, arms_up, kneeling_with_object
"""

BLOCK = """\
# ---- block {i}
target place_{i}_a, place_{i}_b
behavior avoid_{i} = laser_avoid(safe_distance: 0.6 m, gain: 1.5)  when nearest_obstacle < 0.9 m
behavior seek_{i}(t: target) = goal_attraction(goal: t)  when visible(t)
behavior roam_{i} = space_attraction()
fusion visit_{i}(t: target) {{
    uses avoid_{i}, seek_{i}(t), roam_{i}
    weights {{
        11x: 0.6, 0.4, 0.0
        10x: 0.7, 0.0, 0.3
        01x: 0.0, 1.0, 0.0
        default: 0.0, 0.0, 1.0
    }}
    goal near(t, 1.0 m)
}}
network tour_{i}(first: target, second: target) {{
    visit_{i}(first) -> visit_{i}(second) => visit_{i}(first)
}}
task T{i} "Tour block {i}" {{
    priority medium
    tour_{i}(place_{i}_a, place_{i}_b) ==> visit_{i}(place_{i}_b)
}}
user u{i} {{
    clothing {{ hair: black, skin: tan, shirt: red, trousers: navy, shoes: black }}
    kneeling -> T{i}
}}
"""

FOOTER = """\
fusion wander {
    uses avoid_0, roam_0
    weights { default: 0.5, 0.5 }
    goal false
}
task idle "Wander" {
    priority low
    idle
    wander
}
"""


def generate(lines: int) -> str:
    block_lines = BLOCK.count("\n")
    blocks = max(1, (lines - HEADER.count("\n") - FOOTER.count("\n")) // block_lines)
    return HEADER + "".join(BLOCK.format(i=i) for i in range(blocks)) + FOOTER


def interleaved(repeat: int, *works) -> list[list[float]]:
    """Each round's time of each piece of work, run in turns so that a burst of load from
    another process on this shared machine hits them alike."""
    times: list[list[float]] = [[] for _ in works]
    for _ in range(repeat):
        for index, work in enumerate(works):
            start = time.perf_counter()
            work()
            times[index].append(time.perf_counter() - start)
    return times


def full_compile(text: str) -> None:
    result = compile_source(text, "generated.bnet")
    if not result.ok:
        raise SystemExit(f"generated program does not compile: {result.diagnostics[0].message}")
    ir.dump_json(result.program)


def lint_process_seconds(repeat: int) -> float:
    """Median wall seconds of `bnet lint tasks/office.bnet` as a process, timed as
    benchmarks/lint.py times it (from bytecode, as an installed bnet runs)."""
    from lint import LINT, timed  # the sibling script, on the path as this one's folder

    timed(LINT)  # warm the file system cache and write bytecode
    return statistics.median(timed(LINT)[0] for _ in range(repeat))


def _stress_prelude() -> str:
    """The head of the generated programs, shared with the tests that check what they give."""
    path = Path(__file__).resolve().parents[1] / "tests" / "compiler" / "stress_programs.py"
    spec = importlib.util.spec_from_file_location("stress_programs", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return str(module.PRELUDE)


CORNER_PRELUDE = _stress_prelude()
TABLE_WIDTH = 16


def many_targets(count: int) -> str:
    names = ", ".join(f"t{index}" for index in range(count))
    return CORNER_PRELUDE + f"target {names}\ntask T1 {{ priority high visit(t0) }}\n"


def big_table(rows: int, *, overlapping: bool) -> str:
    """A fusion of 16 behaviors with `rows` rows; overlapping: each row's last bit is x,
    so that it overlaps the row before."""
    behaviors = "".join(
        f"behavior b{index} = goal_attraction(goal: t0) when visible(t0)\n"
        for index in range(TABLE_WIDTH)
    )
    weights = ", ".join(["0.1"] * TABLE_WIDTH)
    lines = []
    for index in range(rows):
        bits = format(index, f"0{TABLE_WIDTH - 5}b")
        pattern = "xxxxx" + (bits[:-1] + "x" if overlapping else bits)
        lines.append(f"        {pattern}: {weights}\n")
    uses = ", ".join(f"b{index}" for index in range(TABLE_WIDTH))
    return (
        CORNER_PRELUDE
        + "target t0\n"
        + behaviors
        + f"fusion f {{\n    uses {uses}\n    weights {{\n{''.join(lines)}"
        + f"        default: {weights}\n    }}\n    goal near(t0, 1 m)\n}}\n"
        + "task T1 { priority high f }\n"
    )


def long_chain(steps: int) -> str:
    chain = " -> ".join(f"visit(t{index % 3})" for index in range(steps))
    return (
        CORNER_PRELUDE
        + "target t0, t1, t2\n"
        + f"network tour {{\n    {chain}\n}}\n"
        + f"task T1 {{\n    priority high\n    tour -> {chain}\n}}\n"
    )


def deep_networks(depth: int) -> str:
    nested = ["network n0 { visit(t0) }"]
    nested += [f"network n{index} {{ n{index - 1} }}" for index in range(1, depth)]
    return (
        CORNER_PRELUDE
        + "target t0\n"
        + "\n".join(nested)
        + f"\ntask T1 {{ priority high n{depth - 1} }}\n"
    )


CORNERS = {  # name: (program of a size, whether it lowers, whether it has errors)
    "targets": (many_targets, True, False),
    "table rows": (lambda rows: big_table(rows, overlapping=False), True, False),
    "overlapping rows": (lambda rows: big_table(rows, overlapping=True), False, True),
    "chained steps": (long_chain, True, False),
    "nested networks": (deep_networks, True, False),
}


def corner_seconds(text: str, *, lower: bool, errors: bool, repeat: int) -> float:
    def work() -> None:
        result = compile_source(text, "corner.bnet", lint=not lower, lower=lower)
        if result.ok == errors:
            raise SystemExit(f"corner program compiled unexpectedly: {result.diagnostics[:1]}")

    return min(interleaved(repeat, work)[0])


def corners(scale: float, repeat: int) -> dict[str, dict[str, float]]:
    base = {"targets": 1_000, "table rows": 125, "overlapping rows": 125}
    base |= {"chained steps": 300, "nested networks": 300}
    large = {"targets": 61_000, "table rows": 2_000, "overlapping rows": 2_000}
    large |= {"chained steps": 5_000, "nested networks": 5_000}
    print(f"{'corner':>18} {'small':>7} {'large':>7} {'size x':>7} {'time x':>7} {'large s':>8}")
    figures = {}
    for name, (make, lower, errors) in CORNERS.items():
        small_size, large_size = base[name], max(base[name], round(large[name] * scale))
        small = corner_seconds(make(small_size), lower=lower, errors=errors, repeat=repeat)
        big = corner_seconds(make(large_size), lower=lower, errors=errors, repeat=repeat)
        size_ratio, time_ratio = large_size / small_size, big / small
        print(
            f"{name:>18} {small_size:>7} {large_size:>7} {size_ratio:>7.1f} "
            f"{time_ratio:>7.1f} {big:>8.3f}"
        )
        figures[name] = {
            "small": small_size,
            "large": large_size,
            "size_ratio": size_ratio,
            "time_ratio": time_ratio,
            "large_seconds": big,
        }
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument(
        "--corners",
        type=float,
        default=1.0,
        metavar="SCALE",
        help="size of the large corner cases, as a fraction of the full ones (0 skips them)",
    )
    parser.add_argument("--json", action="store_true", help="end with one JSON object")
    args = parser.parse_args()
    figures: dict[str, object] = {"sizes": {}}
    lark = bare_parser()
    full_compile(generate(200))  # warm caches and lazy model builds
    print(
        f"{'lines':>8} {'bare lark':>14} {'bnet compile':>14} {'ratio':>6} {'median':>7} "
        f"{'compile s':>10}"
    )
    for size in args.sizes:
        text = generate(size)
        count = text.count("\n")
        bares, wholes = interleaved(
            args.repeat, lambda text=text: lark.parse(text), lambda text=text: full_compile(text)
        )
        bare, whole = min(bares), min(wholes)
        median = statistics.median(b / w for b, w in zip(bares, wholes, strict=True))
        print(
            f"{count:>8} {count / bare:>10.0f} l/s {count / whole:>10.0f} l/s "
            f"{bare / whole:>6.2f} {median:>7.2f} {whole:>10.3f}"
        )
        figures["sizes"][str(size)] = {  # type: ignore[index]
            "lines": count,
            "ratio": bare / whole,
            "median_ratio": median,
            "compile_seconds": whole,
        }
    lint = lint_process_seconds(5)
    figures["lint_process_seconds"] = lint
    print(f"bnet lint tasks/office.bnet as a process: {lint:.3f} s (median of 5)")
    if args.corners > 0:
        figures["corners"] = corners(args.corners, max(1, min(args.repeat, 3)))
    if args.json:
        print(json.dumps(figures, sort_keys=True))


if __name__ == "__main__":
    main()

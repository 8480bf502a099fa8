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
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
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
    office = Path(__file__).resolve().parent.parent / "tasks" / "office.bnet"
    command = [sys.executable, "-m", "bnet", "lint", str(office)]
    subprocess.run(command, check=True, capture_output=True)  # warm the file system cache
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument(
        "--json", action="store_true", help="also print the figures as one JSON object, last"
    )
    args = parser.parse_args()
    figures: dict[str, dict[str, float]] = {}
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
        figures[f"{count} lines"] = {
            "bare_lark_lines_per_s": round(count / bare),
            "compile_lines_per_s": round(count / whole),
            "ratio": round(bare / whole, 3),
            "median_ratio": round(median, 3),
            "compile_s": round(whole, 4),
        }
    lint_s = lint_process_seconds(5)
    print(f"bnet lint tasks/office.bnet as a process: {lint_s:.3f} s (median of 5)")
    figures["lint process"] = {"seconds": round(lint_s, 4)}
    if args.json:
        print(json.dumps(figures))


if __name__ == "__main__":
    main()

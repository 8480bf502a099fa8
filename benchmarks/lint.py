"""`bnet lint tasks/office.bnet` as a whole process, against `python -c pass`.

    python benchmarks/lint.py [--repeat 21] [--json]

An editor runs lint on every save, so its cost is the process's: interpreter start, imports
(the parser and the checks, never pydantic, lark or the simulator) and the checks.  The two
commands run in turns, so a burst of load on a shared machine hits both alike, and each
round's ratio is lint's time over the bare interpreter's.  CPU time (user + system, from the
operating system's accounting of the finished child) is steadier than wall time when other
processes compete for the cores; both are printed.  The last line with --json is one JSON
object with the medians.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

OFFICE = Path(__file__).resolve().parent.parent / "tasks" / "office.bnet"
LINT = [sys.executable, "-m", "bnet", "lint", str(OFFICE)]
BASELINE = [sys.executable, "-c", "pass"]
# As an installed bnet runs: from bytecode.  Where PYTHONDONTWRITEBYTECODE is set, every
# start would compile bnet's sources again, about 60 ms, and time Python's compiler instead.
CHILD_ENV = {key: value for key, value in os.environ.items() if key != "PYTHONDONTWRITEBYTECODE"}


def timed(command: Sequence[str]) -> tuple[float, float]:
    """Wall and CPU seconds of one run of `command`."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, env=CHILD_ENV)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=21, help="rounds of both commands")
    parser.add_argument("--json", action="store_true", help="end with one JSON line")
    args = parser.parse_args()
    timed(LINT)  # warm the file system cache and write bytecode
    timed(BASELINE)
    lint: list[tuple[float, float]] = []
    bare: list[tuple[float, float]] = []
    for _ in range(args.repeat):
        lint.append(timed(LINT))
        bare.append(timed(BASELINE))
    result = {
        "lint_wall_s": statistics.median(wall for wall, _ in lint),
        "lint_cpu_s": statistics.median(cpu for _, cpu in lint),
        "python_wall_s": statistics.median(wall for wall, _ in bare),
        "python_cpu_s": statistics.median(cpu for _, cpu in bare),
        "ratio_wall": statistics.median(a[0] / b[0] for a, b in zip(lint, bare, strict=True)),
        "ratio_cpu": statistics.median(
            a[1] / max(b[1], 1e-6) for a, b in zip(lint, bare, strict=True)
        ),
    }
    rows = [
        ("bnet lint tasks/office.bnet", result["lint_wall_s"], result["lint_cpu_s"], ".3f"),
        ("python -c pass", result["python_wall_s"], result["python_cpu_s"], ".3f"),
        ("ratio (median of rounds)", result["ratio_wall"], result["ratio_cpu"], ".2f"),
    ]
    print(f"{'':28} {'wall s':>8} {'cpu s':>8}")
    for label, wall, cpu, style in rows:
        print(f"{label:28} {wall:>8{style}} {cpu:>8{style}}")
    if args.json:
        print(json.dumps({"benchmark": "lint", "repeat": args.repeat, **result}))


if __name__ == "__main__":
    main()

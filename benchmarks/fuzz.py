"""Fuzz the compiler in-process: N inputs, and how many of them broke the property.

    python benchmarks/fuzz.py [--n 100000] [--seed 0] [--crashes FOLDER] [--json]

Inputs come from tests/compiler/fuzz_inputs.py, in turn: programs derived from the
grammar's rules, token-level mutants and byte-level mutants of every valid golden program
(and tasks/office.bnet).  Each is compiled as `bnet lint` and `bnet compile` would, with
its diagnostics rendered and the IR read back.  Prints the counts of internal errors (any
exception that is not a diagnostic) and of diagnostics without a position inside their
source, and the five slowest inputs with their times, also as multiples of the time
tasks/office.bnet takes in the same process.  Every failing input is saved to
FOLDER (default fuzz-crashes/) as `<kind>-<index>.bnet` with its traceback beside it; the
same `--seed` and `--n` give the same inputs.  The target is no internal error in 100,000.
The exit status is 1 if any input failed.
"""

from __future__ import annotations

import argparse
import heapq
import json
import sys
import time
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "compiler"))

import fuzz_inputs  # noqa: E402  (a test helper, found through the path above)


def _save(folder: Path, name: str, text: str, report: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.bnet").write_bytes(text.encode("utf-8", errors="surrogateescape"))
    (folder / f"{name}.txt").write_text(report, encoding="utf-8")


def _timed(text: str, path: str) -> float:
    begin = time.perf_counter()
    fuzz_inputs.check(text, path)
    return time.perf_counter() - begin


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100_000, help="inputs to run")
    parser.add_argument("--seed", type=int, default=0, help="the same seed, the same inputs")
    parser.add_argument(
        "--crashes", type=Path, default=Path("fuzz-crashes"), help="where failing inputs go"
    )
    parser.add_argument("--json", action="store_true", help="end with one JSON object")
    args = parser.parse_args(argv)

    # The yardstick for "slow": the paper's program through the same check, in this process.
    office = REPO / "tasks" / "office.bnet"
    baseline = min(_timed(office.read_text(encoding="utf-8"), str(office)) for _ in range(5))

    internal: Counter[str] = Counter()
    unplaced: Counter[str] = Counter()
    slowest: list[tuple[float, str]] = []
    started = time.perf_counter()
    for index, (kind, path, text) in enumerate(fuzz_inputs.inputs(args.n, args.seed)):
        begin = time.perf_counter()
        outcome = fuzz_inputs.check(text, path)
        elapsed = time.perf_counter() - begin
        name = f"{kind}-{index}"
        heapq.heappush(slowest, (elapsed, name))
        if len(slowest) > 5:
            heapq.heappop(slowest)
        if outcome.internal_error is not None:
            internal[kind] += 1
            _save(args.crashes, name, text, f"{path}\n{outcome.internal_error}")
        elif outcome.unplaced:
            unplaced[kind] += 1
            _save(args.crashes, name, text, f"{path}\n" + "\n".join(outcome.unplaced))
        if (index + 1) % 5000 == 0:
            print(f"  {index + 1} inputs, {sum(internal.values())} internal errors", flush=True)
    total = time.perf_counter() - started

    top = sorted(slowest, reverse=True)
    print(f"inputs: {args.n} (seed {args.seed}) in {total:.1f} s")
    print(f"internal errors: {sum(internal.values())} {dict(internal) or ''}".rstrip())
    print(
        f"diagnostics without a position: {sum(unplaced.values())} {dict(unplaced) or ''}".rstrip()
    )
    times = ", ".join(
        f"{name} {seconds * 1000:.0f} ms ({seconds / baseline:.1f}x)" for seconds, name in top
    )
    print(f"slowest inputs: {times}; tasks/office.bnet takes {baseline * 1000:.0f} ms (1x)")
    if internal or unplaced:
        print(f"failing inputs saved to {args.crashes}/")
    if args.json:
        record = {
            "inputs": args.n,
            "seed": args.seed,
            "seconds": round(total, 3),
            "internal_errors": sum(internal.values()),
            "internal_errors_by_kind": dict(internal),
            "unplaced_diagnostics": sum(unplaced.values()),
            "baseline_seconds": round(baseline, 4),
            "slowest": [
                {"input": name, "seconds": round(seconds, 4), "ratio": round(seconds / baseline, 2)}
                for seconds, name in top
            ],
        }
        print(json.dumps(record))
    return 1 if internal or unplaced else 0


if __name__ == "__main__":
    sys.exit(main())

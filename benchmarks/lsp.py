"""How fast `bnet lsp` answers an edit, against a whole `bnet lint` process.

    python benchmarks/lsp.py [--edits 40] [--lint-runs 5] [--json]

Starts the real server (`python -m bnet lsp`) on a pipe, opens tasks/office.bnet, then
makes `--edits` small incremental edits (one number changed back and forth), each timed
from sending `textDocument/didChange` to receiving the `publishDiagnostics` of that version:
the debounce, the compile with every check and lint, the symbol index and the protocol's
round trip.  The baseline is `bnet lint tasks/office.bnet` run as a process, what an
editor's on-save hook costs without a server, timed in the same run.  The target is a
median under 50 ms.  Also prints, in this process, what the symbol index adds to a compile.
With --json the last line is one JSON object of the numbers.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from bnet.compiler.pipeline import compile_source
from bnet.lsp.pipe import PipeClient
from bnet.lsp.server import DEFAULT_DEBOUNCE_S

OFFICE = Path(__file__).resolve().parent.parent / "tasks" / "office.bnet"
TARGET_MS = 50.0
EDITED = "safe_distance: 0.45 m"


def edit_round_trips(edits: int) -> list[float]:
    text = OFFICE.read_text(encoding="utf-8")
    uri = OFFICE.as_uri()
    client = PipeClient([sys.executable, "-m", "bnet", "lsp"])
    try:
        client.call("initialize", {"processId": None, "rootUri": None, "capabilities": {}})
        client.notify("initialized", {})
        client.notify(
            "textDocument/didOpen",
            {"textDocument": {"uri": uri, "languageId": "bnet", "version": 1, "text": text}},
        )
        client.wait_notification("textDocument/publishDiagnostics")
        offset = text.index(EDITED) + len(EDITED) - len("5 m")
        line = text.count("\n", 0, offset)
        character = offset - (text.rfind("\n", 0, offset) + 1)
        where = {
            "start": {"line": line, "character": character},
            "end": {"line": line, "character": character + 1},
        }
        times = []
        for version in range(2, edits + 2):
            digit = "6" if version % 2 == 0 else "5"
            change = {"range": where, "text": digit}
            start = time.perf_counter()
            client.notify(
                "textDocument/didChange",
                {"textDocument": {"uri": uri, "version": version}, "contentChanges": [change]},
            )
            published = client.wait_notification(
                "textDocument/publishDiagnostics",
                lambda params, version=version: params.get("version") == version,
            )
            times.append(time.perf_counter() - start)
            if published["diagnostics"]:
                raise SystemExit(f"the edit broke the program: {published['diagnostics'][0]}")
    finally:
        client.close()
    return times


def lint_process_times(runs: int) -> list[float]:
    command = [sys.executable, "-m", "bnet", "lint", str(OFFICE)]
    subprocess.run(command, check=True, capture_output=True)  # warm the file system cache
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return times


def index_overhead(repeat: int = 15) -> tuple[float, float]:
    """Median in-process compile time without and with the symbol index, in seconds."""
    text = OFFICE.read_text(encoding="utf-8")
    plain, indexed = [], []
    for _ in range(repeat):
        for symbols, times in ((False, plain), (True, indexed)):
            start = time.perf_counter()
            compile_source(text, str(OFFICE), lint=True, lower=False, symbols=symbols)
            times.append(time.perf_counter() - start)
    return statistics.median(plain), statistics.median(indexed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--edits", type=int, default=40)
    parser.add_argument("--lint-runs", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="end with one JSON line")
    args = parser.parse_args()
    trips = edit_round_trips(args.edits)
    lints = lint_process_times(args.lint_runs)
    plain, indexed = index_overhead()
    median, lint = statistics.median(trips), statistics.median(lints)
    p90 = statistics.quantiles(trips, n=10)[-1] if len(trips) >= 2 else trips[0]
    print(f"didChange -> publishDiagnostics, tasks/office.bnet, {len(trips)} edits:")
    print(
        f"  median {median * 1000:7.1f} ms   p90 {p90 * 1000:7.1f} ms   target < {TARGET_MS:.0f} ms"
    )
    print(f"  (debounce {DEFAULT_DEBOUNCE_S * 1000:.0f} ms included)")
    print(f"bnet lint as a process: median {lint * 1000:7.1f} ms over {len(lints)} runs")
    print(f"ratio lint process / server edit: {lint / median:6.1f}x")
    print(
        f"in process: compile {plain * 1000:.1f} ms, with the symbol index "
        f"{indexed * 1000:.1f} ms ({indexed / plain:.2f}x)"
    )
    if args.json:
        record: dict[str, Any] = {
            "benchmark": "lsp",
            "edits": len(trips),
            "edit_median_ms": round(median * 1000, 2),
            "edit_p90_ms": round(p90 * 1000, 2),
            "target_ms": TARGET_MS,
            "debounce_ms": DEFAULT_DEBOUNCE_S * 1000,
            "lint_process_median_ms": round(lint * 1000, 2),
            "ratio_lint_over_edit": round(lint / median, 2),
            "compile_ms": round(plain * 1000, 2),
            "compile_with_index_ms": round(indexed * 1000, 2),
        }
        print(json.dumps(record))


if __name__ == "__main__":
    main()

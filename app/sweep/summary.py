"""A sweep's summary over its finished runs: summary.json, summary.md and summary.png."""

from __future__ import annotations

import json
import statistics
from collections import defaultdict
from pathlib import Path
from typing import Any

from bnet.app.judge.requests import percentile
from bnet.app.report.tables import compare_rows
from bnet.app.sweep.driver import Outcome
from bnet.app.sweep.plan import DONE, run_folder
from bnet.runtime.trace import read_jsonl, table_rows

SUMMARY_JSON = "summary.json"
SUMMARY_MD = "summary.md"
SUMMARY_PNG = "summary.png"


def _json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _run_row(out: Path, outcome: Outcome) -> dict[str, Any]:
    folder = run_folder(out, outcome.run)
    done, meta, score = (
        _json(folder / DONE),
        _json(folder / "run.json"),
        _json(folder / "score.json"),
    )
    row: dict[str, Any] = {
        "run": outcome.run.name,
        "scenario": outcome.run.scenario,
        "world": outcome.run.world,
        "seed": outcome.run.seed,
        "status": done.get("status", outcome.status),
        "attempts": done.get("attempts", outcome.attempts),
        "wall_s": done.get("wall_s", outcome.wall_s),
    }
    simulated = score.get("simulated_s")
    wall = row["wall_s"]
    row["simulated_s"] = simulated
    row["real_time_factor"] = round(simulated / wall, 2) if simulated and wall else None
    if meta.get("expected") and (folder / "trace.jsonl").is_file():
        rows = table_rows(read_jsonl(folder / "trace.jsonl"))
        row["rows_differing"] = len(compare_rows(meta["expected"], rows))
    for key in ("requests_made", "requests_recognised", "misrecognised", "missed",
                "false_requests", "decision_errors", "tasks_completed", "tasks_failed",
                "tasks_unfinished", "latency_median_s", "latency_p95_s"):  # fmt: skip
        row[key] = score.get(key)
    row["latencies"] = [
        round(r["acknowledged_at"] - r["shown_from"], 3)
        for r in score.get("requests", [])
        if r.get("acknowledged_at") is not None and r["task"] in r.get("recognised_as", [])
    ]
    return row


def _group(rows: list[dict[str, Any]]) -> dict[str, Any]:
    made = sum(r["requests_made"] or 0 for r in rows)
    recognised = sum(r["requests_recognised"] or 0 for r in rows)
    latencies = [value for r in rows for value in r["latencies"]]
    passed = sum(1 for r in rows if r["status"] in ("passed", "skipped"))
    return {
        "runs": len(rows),
        "passed": passed,
        "pass_rate": round(passed / len(rows), 3) if rows else None,
        "requests_made": made,
        "requests_recognised": recognised,
        "recognition_rate": round(recognised / made, 4) if made else None,
        "false_requests": sum(r["false_requests"] or 0 for r in rows),
        "decision_errors": sum(r["decision_errors"] or 0 for r in rows),
        "latency_median_s": round(statistics.median(latencies), 2) if latencies else None,
        "latency_p95_s": _round(percentile(latencies, 0.95)),
        "real_time_factor_median": _median([r["real_time_factor"] for r in rows]),
    }


def _round(value: float | None) -> float | None:
    return None if value is None else round(value, 2)


def _median(values: list[float | None]) -> float | None:
    present = [v for v in values if v is not None]
    return round(statistics.median(present), 2) if present else None


def _group_name(row: dict[str, Any]) -> str:
    return f"{row['scenario']} / {row['world']}"


def summarise(out: Path, outcomes: list[Outcome]) -> dict[str, Any]:
    rows = [_run_row(out, outcome) for outcome in outcomes]
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        groups[_group_name(row)].append(row)
    return {
        "runs": rows,
        "groups": {name: _group(members) for name, members in groups.items()},
        "failed": [r["run"] for r in rows if r["status"] not in ("passed", "skipped")],
    }


def _markdown(summary: dict[str, Any]) -> str:
    lines = [
        "# Sweep summary",
        "",
        "| group | runs | passed | recognised | false | decision errors "
        "| latency median / p95 s | × real time |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, g in summary["groups"].items():
        rate = "-" if g["recognition_rate"] is None else f"{100 * g['recognition_rate']:.1f} %"
        lines.append(
            f"| {name} | {g['runs']} | {g['passed']} | {rate} ({g['requests_recognised']}/"
            f"{g['requests_made']}) | {g['false_requests']} | {g['decision_errors']} | "
            f"{g['latency_median_s']} / {g['latency_p95_s']} | {g['real_time_factor_median']} |"
        )
    lines += [
        "",
        "| run | status | attempts | rows differing | recognised | wall s | × real time |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in summary["runs"]:
        lines.append(
            f"| {r['run']} | {r['status']} | {r['attempts']} | {r.get('rows_differing', '-')} | "
            f"{r['requests_recognised']}/{r['requests_made']} | {r['wall_s']} | "
            f"{r['real_time_factor']} |"
        )
    if summary["failed"]:
        lines += ["", f"**Failed or crashed: {', '.join(summary['failed'])}.**"]
    return "\n".join(lines) + "\n"


def _plot(summary: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = summary["runs"]
    figure, (speed, latency) = plt.subplots(1, 2, figsize=(11, 4))
    colors = ["tab:green" if r["status"] in ("passed", "skipped") else "tab:red" for r in runs]
    speed.bar(range(len(runs)), [r["real_time_factor"] or 0 for r in runs], color=colors)
    speed.set_xticks(
        range(len(runs)), [r["run"] for r in runs], rotation=60, ha="right", fontsize=7
    )
    speed.set_ylabel("× real time")
    speed.set_title("Speed per run (red: failed)")
    groups = summary["groups"]
    data = [
        [value for r in runs if _group_name(r) == name for value in r["latencies"]]
        for name in groups
    ]
    latency.boxplot([d or [float("nan")] for d in data], tick_labels=list(groups))
    latency.set_ylabel("posture shown → acknowledged (s)")
    latency.set_title("Request latency per group")
    latency.tick_params(axis="x", labelsize=7, rotation=20)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def write_summary(out: Path, outcomes: list[Outcome]) -> dict[str, Any]:
    summary = summarise(out, outcomes)
    (out / SUMMARY_JSON).write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    (out / SUMMARY_MD).write_text(_markdown(summary), encoding="utf-8")
    _plot(summary, out / SUMMARY_PNG)
    return summary

"""Table II in the simulator, the results: what was filmed, what was measured, how it is
written.  See `bnet.app.evaluation.runner` for how the footage is made and measured."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bnet.perception.evaluation import Evaluation

# The targets of the issue (per cell of Table II, and over all frames).
TARGETS = {
    "cell_percent_stationary": 97.0,
    "cell_percent_moving": 93.0,
    "false_recognition_percent": 1.0,
    "distance_error_percent": 5.0,
}


@dataclass(frozen=True)
class Plan:
    """What to film.

    Attributes:
        users: the users, in the order they are filmed.
        postures: the postures each shows, in order (standing is walked, others posed).
        seconds: sim time per posture.
        moving: the robot drives slowly back and forth while people pose.
        lighting: the light the users are filmed in (a preset of `bnet.robots.lighting`);
            the models are trained in the default light.
        seed: fixes the spots, headings, timings and every noise source.
        settle_frames, measure_frames: the paper's protocol (10 and 200).
    """

    users: tuple[str, ...]
    postures: tuple[str, ...]
    seconds: float = 30.0
    moving: bool = False
    lighting: str = "default"
    seed: int = 0
    settle_frames: int = 10
    measure_frames: int = 200


@dataclass
class DistanceStats:
    """Errors of the distance estimates of correctly recognised users, over all such frames.

    Attributes:
        truth: |d - d_true| / d_true, d_true the floor distance from the camera to the
            person's centre.
        laser: |d - r| / r, r the nearest laser return within the person's width at the
            detection's bearing (frames where the laser saw something there).
        truth_m, laser_m: the signed errors d - d_true and d - r in metres.
    """

    truth: list[float] = field(default_factory=list)
    laser: list[float] = field(default_factory=list)
    truth_m: list[float] = field(default_factory=list)
    laser_m: list[float] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        def mean(values: list[float]) -> float | None:
            return float(np.mean(values)) if values else None

        def mean_abs(values: list[float]) -> float | None:
            return float(np.mean(np.abs(values))) if values else None

        return {
            "vs_truth_relative": mean(self.truth),
            "vs_truth_m": mean_abs(self.truth_m),
            "vs_truth_bias_m": mean(self.truth_m),
            "vs_truth_frames": len(self.truth),
            "vs_laser_relative": mean(self.laser),
            "vs_laser_m": mean_abs(self.laser_m),
            "vs_laser_bias_m": mean(self.laser_m),
            "vs_laser_frames": len(self.laser),
        }


@dataclass
class Footage:
    """Bookkeeping of the filmed stream besides what `evaluate` measures."""

    frames: int = 0
    users_cut_by_border: int = 0  # user-frames left out: the figure touched the image border
    frames_with_two_users: int = 0
    # Detections matched to nobody in frames where no user was left out for touching the
    # border (there, the detector finding the cut figure is no false alarm).
    unmatched_without_cut: int = 0
    log: list[dict[str, Any]] = field(default_factory=list)


FACING_LIMIT_DEG = 30.0


def by_view(log: Sequence[dict[str, Any]]) -> dict[str, dict[str, dict[str, Any]]]:
    """A diagnostic beside Table II, over every frame a user is in view (not only the
    measured windows): per user and posture, the frames and % correct when the person faces
    the camera (within FACING_LIMIT_DEG) and when turned further away (walking across)."""
    counts: dict[tuple[str, str, str], list[int]] = {}
    for entry in log:
        for p in entry["people"]:
            if p["user"] is None:
                continue
            view = "facing" if p["facing_away_deg"] <= FACING_LIMIT_DEG else "turned"
            cell = counts.setdefault((p["user"], p["posture"], view), [0, 0])
            cell[0] += 1
            cell[1] += p["seen"] == f"{p['user']}/{p['posture']}"
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for (user, posture, view), (n, ok) in sorted(counts.items()):
        out.setdefault(user, {}).setdefault(posture, {})[view] = {
            "frames": n,
            "percent": 100.0 * ok / n,
        }
    return out


@dataclass
class GroupScene:
    """Fig. 6: up to three users, each in a posture, and the unknown people, all at once.

    Attributes:
        evaluation: the scene measured from GROUP_SETTLE_FRAMES frames on.
        shown: {user: posture} as staged.
        image: the last frame, annotated, (2H, 2W, 3) uint8 BGR for PNG writing.
    """

    evaluation: Evaluation
    shown: dict[str, str]
    image: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        ev = self.evaluation
        fr = ev.false_recognition_rate
        return {
            "shown": self.shown,
            "users_percent": {u: ev.percent(u, p) for u, p in self.shown.items()},
            "unknown_frames": ev.unknown_frames,
            "unknown_false_percent": None if fr is None else 100.0 * fr,
            "frames": ev.frames,
        }


@dataclass
class Result:
    plan: Plan
    evaluation: Evaluation
    distances: DistanceStats
    footage: Footage
    world: str
    group: GroupScene | None = None

    def targets(self) -> dict[str, dict[str, Any]]:
        """Each target of the issue with the measured value and whether it is met."""
        ev = self.evaluation
        cell_target = TARGETS["cell_percent_moving" if self.plan.moving else
                              "cell_percent_stationary"]  # fmt: skip
        cells = [ev.percent(u, p) for u in ev.users for p in ev.postures]
        worst = min((c for c in cells if c is not None), default=None)
        fr = ev.false_recognition_rate
        de = self.distances.summary()["vs_laser_relative"]
        out: dict[str, dict[str, Any]] = {
            "every_cell_percent_at_least": {"target": cell_target, "measured": worst},
            "false_recognition_percent_below": {
                "target": TARGETS["false_recognition_percent"],
                "measured": None if fr is None else 100.0 * fr,
            },
            "distance_error_vs_laser_percent_below": {
                "target": TARGETS["distance_error_percent"],
                "measured": None if de is None else 100.0 * de,
            },
        }
        for name, item in out.items():
            measured = item["measured"]
            if measured is None:
                item["met"] = False
            elif name.startswith("every_cell"):
                item["met"] = measured >= item["target"]
            else:
                item["met"] = measured < item["target"]
        return out

    def to_dict(self) -> dict[str, Any]:
        ev = self.evaluation
        table = {u: {p: ev.percent(u, p) for p in ev.postures} for u in ev.users}
        return {
            "plan": dataclasses.asdict(self.plan),
            "world": self.world,
            "table_ii_percent": table,
            "evaluation": ev.to_dict(),
            "distance": self.distances.summary(),
            "frames": self.footage.frames,
            "user_frames_cut_by_border": self.footage.users_cut_by_border,
            "frames_with_two_users": self.footage.frames_with_two_users,
            "unmatched_detections_without_cut_users": self.footage.unmatched_without_cut,
            "targets": self.targets(),
            "all_frames_by_view": by_view(self.footage.log),
            "fig6": None if self.group is None else self.group.to_dict(),
        }


# ---------------------------------------------------------------------------- writing


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f} %"


def markdown(result: Result) -> str:
    """The results as a markdown page: Table II, confusions, rates, distance errors."""
    ev = result.evaluation
    plan = result.plan
    lines = [
        "# Posture recognition in the simulator (Table II)",
        "",
        f"World `{result.world}`, seed {plan.seed}, robot "
        f"{'moving back and forth' if plan.moving else 'stationary'}"
        + ("" if plan.lighting == "default" else f", `{plan.lighting}` lighting")
        + "; each user shows each "
        f"posture for {plan.seconds:g} s; measured from {plan.settle_frames} frames after "
        f"each change of posture for {plan.measure_frames} frames; {result.footage.frames} "
        "frames at 10 frames/s.",
        "",
        "| posture | " + " | ".join(ev.users) + " |",
        "|---|" + "---:|" * len(ev.users),
    ]
    for p in ev.postures:
        cells = []
        for u in ev.users:
            n = ev.measured.get((u, p), 0)
            cells.append(f"{_pct(ev.percent(u, p))} ({ev.correct[(u, p)]}/{n})")
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    lines += ["", f"Overall: {_pct(ev.accuracy)} of measured frames correct.", ""]
    wrong = sorted(((n, t, p) for (t, p), n in ev.confusion.items() if t != p), reverse=True)
    lines.append("## Confusions (measured frames)")
    lines.append("")
    if wrong:
        lines += ["| true | recognised as | frames |", "|---|---|---:|"]
        lines += [f"| {t} | {p} | {n} |" for n, t, p in wrong]
    else:
        lines.append("None: every measured frame was recognised correctly.")
    views = by_view(result.footage.log)
    lines += [
        "",
        "## By view (diagnostic, every frame in view)",
        "",
        f"% correct over all frames of each posture, facing the camera (within "
        f"{FACING_LIMIT_DEG:g} deg) or turned further away, e.g. walking across the view; "
        "frames in brackets.",
        "",
        "| user | posture | facing | turned |",
        "|---|---|---:|---:|",
    ]
    for user, postures in views.items():
        for posture, by_facing in postures.items():
            shown = [
                f"{by_facing[v]['percent']:.1f} % ({by_facing[v]['frames']})"
                if v in by_facing
                else "-"
                for v in ("facing", "turned")
            ]
            lines.append(f"| {user} | {posture} | {shown[0]} | {shown[1]} |")
    fr = ev.false_recognition_rate
    dist = result.distances.summary()

    def rel(key: str) -> str:
        v = dist[f"{key}_relative"]
        return (
            "-"
            if v is None
            else (
                f"{100 * v:.1f} % of range (mean {dist[key + '_m']:.2f} m, "
                f"bias {dist[key + '_bias_m']:+.2f} m)"
            )
        )

    lines += [
        "",
        "## Rates",
        "",
        f"- unknown people taken for a user: {_pct(None if fr is None else 100 * fr)} of "
        f"{ev.unknown_frames} frames in which one was in view ({ev.unknown_false} frames)",
        f"- detections matched to nobody: {ev.spurious} ({result.footage.unmatched_without_cut} "
        "in frames where no user was left out for touching the border)",
        f"- user frames left out because the figure touched the image border: "
        f"{result.footage.users_cut_by_border}",
        f"- distance error vs the true distance: {rel('vs_truth')}, "
        f"{dist['vs_truth_frames']} frames",
        f"- distance error vs the laser at the detection's bearing: {rel('vs_laser')}, "
        f"{dist['vs_laser_frames']} frames",
        "",
        "## Targets",
        "",
        "| target | wanted | measured | met |",
        "|---|---:|---:|---|",
    ]
    for name, item in result.targets().items():
        wanted = (">= " if name.startswith("every_cell") else "< ") + f"{item['target']:g} %"
        lines.append(
            f"| {name.replace('_', ' ')} | {wanted} | {_pct(item['measured'])} | "
            f"{'yes' if item['met'] else 'no'} |"
        )
    if result.group is not None:
        group = result.group.to_dict()
        lines += [
            "",
            "## Fig. 6: users and unknown people at once",
            "",
            "| person | shown | recognised correctly |",
            "|---|---|---:|",
        ]
        for user, posture in group["shown"].items():
            lines.append(f"| {user} | {posture} | {_pct(group['users_percent'][user])} |")
        lines += [
            "",
            f"Unknown people taken for a user: {_pct(group['unknown_false_percent'])} "
            f"of {group['unknown_frames']} frames (`fig6.png`: the last frame).",
        ]
    return "\n".join(lines) + "\n"


def source_version() -> dict[str, Any]:
    """The git commit the evaluated code came from, and whether its tree had local changes
    (None outside a git checkout): the detector, renderer and models change often."""
    import subprocess

    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                                text=True, timeout=10, check=True).stdout.strip()  # fmt: skip
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, capture_output=True, text=True, timeout=10,
                               check=True).stdout  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "local_changes": None}
    # Porcelain lines are two status letters, a space and the path.
    return {
        "commit": commit,
        "local_changes": sorted(line[3:] for line in dirty.splitlines() if line.strip()),
    }


def write_results(result: Result, folder: Path) -> None:
    """results.json, results.md and frames.jsonl (per frame: truth and what was seen)."""
    document = {**result.to_dict(), "source": source_version()}
    (folder / "results.json").write_text(
        json.dumps(document, indent=2, sort_keys=True) + "\n", encoding="utf-8"
    )
    (folder / "results.md").write_text(markdown(result), encoding="utf-8")
    if result.group is not None:
        import cv2

        cv2.imwrite(str(folder / "fig6.png"), result.group.image)
    with (folder / "frames.jsonl").open("w", encoding="utf-8") as out:
        for entry in result.footage.log:
            out.write(json.dumps(entry, sort_keys=True) + "\n")

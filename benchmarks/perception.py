"""Frames per second of whole posture detection at 320x240 with 1, 5 and 15 models.

Beside it, in the same run and on the same frames, OpenCV's `cv2.calcBackProject` with 15
32x32x32 histograms (the models' own p_color tables), which is only the first step of
detection.  Single-threaded (OpenCV set to one thread).  Models are trained here on synthetic
footage (5 users x 3 postures); nothing is downloaded.

    /work/venv/bin/python benchmarks/perception.py [--frames 300] [--repeat 5] [--profile]
        [--table]

`--table` also runs the Table II protocol on scripted synthetic footage (each user shows
each posture for 10 + 200 frames while walking, with unknown people in view).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Callable

import cv2
import numpy as np
from rich.console import Console
from rich.table import Table

from bnet.perception.detector import PostureDetector
from bnet.perception.evaluation import TruthPerson, evaluate, match, render_evaluation
from bnet.perception.geometry import GroundCamera
from bnet.perception.images import color_index
from bnet.perception.recognizer import PostureRecognizer
from bnet.perception.synthetic import (
    UNKNOWN,
    USERS,
    Actor,
    ScenePerson,
    make_background,
    render,
    scripted_stream,
    training_stream,
)
from bnet.perception.training import train_posture

POSTURES = ("standing", "kneeling", "arms_up")
FPS = 10.0


def train_models(console: Console):
    t0 = time.perf_counter()
    models = []
    for i, user in enumerate(USERS):
        for j, posture in enumerate(POSTURES):
            frames = training_stream(
                USERS[user],
                posture,
                n_frames=int(30 * FPS),
                fps=FPS,
                empty_frames=5,
                seed=10 * i + j,
            )
            models.append(train_posture(frames, user=user, posture=posture, fps=FPS))
    console.print(f"trained {len(models)} models in {time.perf_counter() - t0:.1f} s")
    return models


def make_frames(n: int, seed: int):
    rng = np.random.default_rng(seed)
    styles = {**USERS, **UNKNOWN}
    frames, truths = [], []
    for i in range(n):
        bg = make_background(320, 240, seed=i % 7)
        k = int(rng.integers(2, 5))
        names = rng.choice(list(styles), size=k, replace=False)
        xs = np.linspace(40, 280, k) + rng.uniform(-8, 8, k)
        people = [
            ScenePerson(
                styles[u],
                str(rng.choice(POSTURES)),
                float(x),
                float(rng.uniform(205, 232)),
                float(rng.uniform(80, 125)),
                phase=float(rng.uniform(0, 6)),
                label=u if u in USERS else None,
            )
            for u, x in zip(names, xs, strict=True)
        ]
        frame, boxes = render(bg, people, rng=rng)
        frames.append(frame)
        truths.append(
            [
                TruthPerson(str(i), p.label, p.posture, b)
                for i, (p, b) in enumerate(zip(people, boxes, strict=True))
            ]
        )
    return frames, truths


def per_frame(fn: Callable[[np.ndarray], object], frames, repeat: int) -> float:
    """Best-of-`repeat` seconds per frame."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for f in frames:
            fn(f)
        best = min(best, (time.perf_counter() - t0) / len(frames))
    return best


def accuracy(det: PostureDetector, frames, truths) -> tuple[float, int]:
    right = total = false = 0
    for f, truth in zip(frames, truths, strict=True):
        found = det.detect(f)
        pairs = match(found, truth)
        for pi, p in enumerate(truth):
            d = found[pairs[pi]] if pi in pairs else None
            if p.user is None:
                false += d is not None
            elif (p.user, p.posture) in {(m.user, m.posture) for m in det.models}:
                total += 1
                right += d is not None and (d.user, d.posture) == (p.user, p.posture)
    return 100.0 * right / max(1, total), false


def stages(det: PostureDetector, frames, repeat: int) -> dict[str, float]:
    """Seconds per frame of each detection step (15 models)."""
    idx = [color_index(f) for f in frames]
    prof = [det.column_profiles(i) for i in idx]
    cand = [det.candidate_columns(p) for p in prof]
    runs = [
        det.figure_runs(det.figure_profiles(i, m, c)) if len(m) else None
        for i, (m, c) in zip(idx, cand, strict=True)
    ]
    # Each run's candidate: a candidate may be scored with a second, joined run.
    found = cand
    cand = [
        (m[r[1]], c[r[1]]) if r is not None else (m, c)
        for (m, c), r in zip(found, runs, strict=True)
    ]
    runs = [r[0] if r is not None else None for r in runs]
    scored = [
        det.score(i, m, c, r) if r is not None else None
        for i, (m, c), r in zip(idx, cand, runs, strict=True)
    ]
    items = list(range(len(frames)))

    def each(fn):
        return per_frame(fn, items, repeat)

    return {
        "15-bit color index": each(lambda k: color_index(frames[k])),
        "lookup + column sums": each(lambda k: det.column_profiles(idx[k])),
        "column candidates": each(lambda k: det.candidate_columns(prof[k])),
        "region rows in 16-px columns": each(
            lambda k: (
                runs[k] is not None and det.figure_runs(det.figure_profiles(idx[k], *found[k]))
            )
        ),
        "shape-weighted scoring": each(
            lambda k: runs[k] is not None and det.score(idx[k], *cand[k], runs[k])
        ),
        "selection + region extents": each(
            lambda k: scored[k] is not None and det.select(scored[k], idx[k])
        ),
        "candidates per frame": float(np.mean([len(m) for m, _ in cand])),
    }


def table_ii(models, console: Console, seed: int) -> None:
    """The paper's protocol on synthetic footage, users in two groups with a stranger each."""
    # Tilted 5 degrees down from 1 m, everyone from 3.2 m away is fully in view (raised hands
    # included) and the floor is visible from 1.9 m.
    cam = GroundCamera.from_fov(
        width=320, height_px=240, hfov=math.radians(60), height=1.0, tilt=math.radians(5)
    )
    hold = 210  # 10 frames to settle + 200 measured, per posture
    groups = [
        [
            ("user1", 3.4, 0.9),
            ("user2", 4.4, -0.1),
            ("user3", 3.8, -1.0),
            ("stranger_black", 5.4, 0.4),
        ],
        [("user4", 3.5, 0.6), ("user5", 4.2, -0.8), ("stranger_green", 5.0, 1.2)],
    ]
    rec = PostureRecognizer.from_models(models, camera=cam)
    total = None
    for g, group in enumerate(groups):
        actors = [
            Actor(
                name,
                {**USERS, **UNKNOWN}[name],
                name if name in USERS else None,
                POSTURES[k % 3 :] + POSTURES[: k % 3],
                hold=hold,
                forward=fwd,
                left=left,
                sway=0.25,
                period=150 + 20 * k,
            )
            for k, (name, fwd, left) in enumerate(group)
        ]
        rec.reset()
        ev = evaluate(scripted_stream(cam, actors, frames=3 * hold, seed=seed + g), rec.process)
        if total is None:
            total = ev
        else:
            total.correct.update(ev.correct)
            total.measured.update(ev.measured)
            total.confusion.update(ev.confusion)
            total.unknown_frames += ev.unknown_frames
            total.unknown_false += ev.unknown_false
            total.spurious += ev.spurious
            total.frames += ev.frames
            total.distance_errors += ev.distance_errors
            total.absolute_errors += ev.absolute_errors
    render_evaluation(total, console)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--profile", action="store_true", help="time each detection step")
    ap.add_argument("--table", action="store_true", help="also run the Table II protocol")
    ap.add_argument(
        "--json", action="store_true", help="also print the figures as one JSON object, last"
    )
    args = ap.parse_args()
    cv2.setNumThreads(1)
    console = Console(width=110)
    models = train_models(console)
    frames, truths = make_frames(args.frames, args.seed)
    hists = [
        lut.color.astype(np.float32).reshape(32, 32, 32) for lut in PostureDetector(models).luts
    ]

    def backproject(frame: np.ndarray) -> None:
        for h in hists:
            cv2.calcBackProject([frame], [0, 1, 2], h, [0, 256, 0, 256, 0, 256], 1.0)

    detectors = {m: PostureDetector(models[:m]) for m in (1, 5, 15)}
    pipelines: dict[str, Callable[[np.ndarray], object]] = {
        **{f"detect{m}": det.detect for m, det in detectors.items()},
        "backproject15": backproject,
    }
    # Interleaved rounds, best of each: the machine is shared and its speed drifts.
    best = dict.fromkeys(pipelines, float("inf"))
    for _ in range(args.repeat):
        for name, fn in pipelines.items():
            best[name] = min(best[name], per_frame(fn, frames, 1))
    table = Table(title=f"Posture detection, 320x240, {len(frames)} frames, 1 thread")
    for col in (
        "pipeline",
        "models",
        "ms/frame",
        "frames/s",
        "LUT memory",
        "correct",
        "strangers taken",
    ):
        table.add_column(col, justify="right")
    figures: dict[str, dict[str, float]] = {}
    for m, det in detectors.items():
        sec = best[f"detect{m}"]
        acc, false = accuracy(det, frames, truths)
        figures[f"detect {m} models"] = {
            "ms_per_frame": round(1e3 * sec, 3),
            "correct_pct": round(acc, 2),
            "strangers_taken": false,
        }
        table.add_row(
            "bnet detect (whole)",
            str(m),
            f"{1e3 * sec:.2f}",
            f"{1 / sec:.0f}",
            f"{det.nbytes / 1024:.0f} KiB",
            f"{acc:.1f}%",
            str(false),
        )
    bp = best["backproject15"]
    figures["backproject 15"] = {"ms_per_frame": round(1e3 * bp, 3)}
    table.add_row("cv2.calcBackProject x15", "15", f"{1e3 * bp:.2f}", f"{1 / bp:.0f}", "", "", "")
    console.print(table)
    d15 = best["detect15"]
    console.print(
        f"whole detection with 15 models vs 15 back-projections alone: "
        f"{bp / d15:.2f}x as fast ({1 / d15:.0f} vs {1 / bp:.0f} frames/s)"
    )
    if args.profile:
        prof = Table(title="Detection steps, 15 models")
        prof.add_column("step")
        prof.add_column("ms/frame", justify="right")
        for name, v in stages(PostureDetector(models), frames, args.repeat).items():
            prof.add_row(name, f"{v:.1f}" if name.startswith("candidates") else f"{1e3 * v:.3f}")
        console.print(prof)

    if args.table:
        table_ii(models, console, args.seed)
    if args.json:
        print(json.dumps(figures))


if __name__ == "__main__":
    main()

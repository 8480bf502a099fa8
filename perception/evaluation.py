"""Measuring recognition as in the paper's Table II, from a labelled stream of frames.

For every person in the ground truth (identified by a stable `person` key), the label is the
pair (user, posture).  Measurement starts `settle_frames` (10) frames after each change of a
person's label (or their first appearance) and lasts `measure_frames` (200) frames; a measured
frame is correct when a detection matched to that person has the right user and posture.

A detection is matched to a ground-truth person whose box contains its column, largest box
overlap (intersection over union, at least 0.25) first; each detection and each person is
matched at most once per frame.  Also reported: the confusion matrix over measured frames (predicted
`user/posture` or `none`), the false-recognition rate of unknown people (frames in which an
unknown person was matched to any detection, over the frames they were visible), detections
matched to nobody, and the distance error (mean absolute error relative to the true range) of
correctly recognised people.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from rich import box
from rich.console import Console
from rich.table import Table

from .detector import Detection

NONE = "none"


@dataclass(frozen=True)
class TruthPerson:
    """Ground truth of one person in one frame.

    Attributes:
        person: stable key of the person across the stream.
        user: the trained user they are, or None for an unknown person.
        posture: their posture (None allowed for unknown people).
        box: (x0, y0, x1, y1) image box, x1 and y1 exclusive.
        distance: true floor distance in metres, if known.
    """

    person: str
    user: str | None
    posture: str | None
    box: tuple[int, int, int, int]
    distance: float | None = None


@dataclass(frozen=True)
class LabelledFrame:
    """A frame and its ground truth.

    Attributes:
        frame: (H, W, 3) uint8 RGB.
        people: everyone visible.
    """

    frame: np.ndarray
    people: tuple[TruthPerson, ...]


def iou(a: Sequence[float], b: Sequence[float]) -> float:
    """Intersection over union of two (x0, y0, x1, y1) boxes."""
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return float(inter / union) if union > 0 else 0.0


def match(
    detections: Sequence[Detection], people: Sequence[TruthPerson], *, min_iou: float = 0.25
) -> dict[int, int]:
    """Pair detections with ground-truth people, largest box overlap first.

    A pair needs the detection's column inside the person's box and an intersection over union
    of at least `min_iou`; each detection and each person is used at most once.

    Returns:
        {index of person: index of detection}.
    """
    pairs = []
    for pi, p in enumerate(people):
        for di, d in enumerate(detections):
            if not p.box[0] <= d.column < p.box[2]:
                continue
            overlap = iou(d.box, p.box)
            if overlap >= min_iou:
                pairs.append((-overlap, pi, di))
    pairs.sort()
    out: dict[int, int] = {}
    used: set[int] = set()
    for _, pi, di in pairs:
        if pi in out or di in used:
            continue
        out[pi] = di
        used.add(di)
    return out


@dataclass
class Evaluation:
    """The measured results; see the module docstring.

    Attributes:
        correct: {(user, posture): frames correctly recognised}.
        measured: {(user, posture): frames measured}.
        confusion: {(true "user/posture", predicted "user/posture" or "none"): frames}.
        unknown_frames: frames in which unknown people were visible (per person).
        unknown_false: of those, frames in which they were recognised as someone.
        spurious: detections matched to nobody.
        frames: frames processed.
        distance_errors: relative errors |d - d_true| / d_true of correct recognitions.
        absolute_errors: absolute errors in metres of the same.
    """

    correct: Counter = field(default_factory=Counter)
    measured: Counter = field(default_factory=Counter)
    confusion: Counter = field(default_factory=Counter)
    unknown_frames: int = 0
    unknown_false: int = 0
    spurious: int = 0
    frames: int = 0
    distance_errors: list[float] = field(default_factory=list)
    absolute_errors: list[float] = field(default_factory=list)

    @property
    def users(self) -> list[str]:
        """Users measured, sorted."""
        return sorted({u for u, _ in self.measured})

    @property
    def postures(self) -> list[str]:
        """Postures measured, sorted."""
        return sorted({p for _, p in self.measured})

    def percent(self, user: str, posture: str) -> float | None:
        """% correct for one cell of Table II (None if never measured)."""
        n = self.measured.get((user, posture), 0)
        return None if n == 0 else 100.0 * self.correct[(user, posture)] / n

    @property
    def accuracy(self) -> float | None:
        """% correct over all measured frames."""
        n = sum(self.measured.values())
        return None if n == 0 else 100.0 * sum(self.correct.values()) / n

    @property
    def false_recognition_rate(self) -> float | None:
        """Fraction of unknown-person frames in which they were taken for a user."""
        return None if self.unknown_frames == 0 else self.unknown_false / self.unknown_frames

    @property
    def distance_error(self) -> float | None:
        """Mean absolute error of distance relative to the true range."""
        return float(np.mean(self.distance_errors)) if self.distance_errors else None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-compatible summary."""
        return {
            "table": {
                f"{u}/{p}": {"correct": self.correct[(u, p)], "measured": self.measured[(u, p)]}
                for u, p in sorted(self.measured)
            },
            "accuracy_percent": self.accuracy,
            "confusion": {f"{t} -> {p}": n for (t, p), n in sorted(self.confusion.items())},
            "unknown_frames": self.unknown_frames,
            "unknown_false": self.unknown_false,
            "false_recognition_rate": self.false_recognition_rate,
            "spurious_detections": self.spurious,
            "distance_error_relative": self.distance_error,
            "distance_error_m": (
                float(np.mean(self.absolute_errors)) if self.absolute_errors else None
            ),
            "frames": self.frames,
        }


def evaluate(
    stream: Iterable[LabelledFrame],
    recognize: Callable[[np.ndarray], Sequence[Detection]],
    *,
    settle_frames: int = 10,
    measure_frames: int = 200,
) -> Evaluation:
    """Run `recognize` over a labelled stream and measure it.

    Args:
        stream: labelled frames in time order.
        recognize: frame -> detections, e.g. `PostureRecognizer(...).process`.
        settle_frames: frames skipped after each posture change (10 in the paper).
        measure_frames: frames measured after that (200 in the paper).
    """
    ev = Evaluation()
    label: dict[str, tuple[str | None, str | None]] = {}
    since: dict[str, int] = defaultdict(int)
    for item in stream:
        ev.frames += 1
        found = list(recognize(item.frame))
        pairs = match(found, item.people)
        ev.spurious += len(found) - len(pairs)
        for pi, p in enumerate(item.people):
            now = (p.user, p.posture)
            if label.get(p.person) != now:
                label[p.person] = now
                since[p.person] = 0
            else:
                since[p.person] += 1
            d = found[pairs[pi]] if pi in pairs else None
            if p.user is None:
                ev.unknown_frames += 1
                ev.unknown_false += d is not None
                continue
            if not settle_frames <= since[p.person] < settle_frames + measure_frames:
                continue
            key = (p.user, p.posture or "")
            ev.measured[key] += 1
            ok = d is not None and d.user == p.user and d.posture == p.posture
            ev.correct[key] += ok
            ev.confusion[(f"{p.user}/{p.posture}", f"{d.user}/{d.posture}" if d else NONE)] += 1
            if ok and d is not None and d.distance is not None and p.distance:
                ev.absolute_errors.append(abs(d.distance - p.distance))
                ev.distance_errors.append(abs(d.distance - p.distance) / p.distance)
    return ev


def table_ii(ev: Evaluation, *, title: str = "Posture recognition (Table II)") -> Table:
    """Table II: postures as rows, users as columns, % of measured frames correct."""
    table = Table(title=title)
    table.add_column("posture")
    for u in ev.users:
        table.add_column(u, justify="right")
    for p in ev.postures:
        cells = []
        for u in ev.users:
            v = ev.percent(u, p)
            cells.append("-" if v is None else f"{v:.1f}%")
        table.add_row(p, *cells)
    return table


def confusion_table(ev: Evaluation) -> Table:
    """The confusion matrix: true labels as rows, predicted labels as numbered columns."""
    truths = sorted({t for t, _ in ev.confusion})
    labels = sorted(set(truths) | ({p for _, p in ev.confusion} - {NONE}))
    number = {label: i + 1 for i, label in enumerate(labels)}
    preds = [*labels, NONE]
    table = Table(
        title="Confusion (frames; columns numbered as the rows)",
        box=box.SIMPLE,
        padding=(0, 1, 0, 0),
    )
    table.add_column("true \\ predicted", no_wrap=True)
    for p in preds:
        table.add_column(NONE if p == NONE else str(number[p]), justify="right")
    for t in labels:  # predicted-only labels get a row too, so every number is explained
        cells = (str(ev.confusion.get((t, p), 0) or ".") for p in preds)
        table.add_row(f"{number[t]} {t}", *cells)
    return table


def render_evaluation(ev: Evaluation, console: Console | None = None) -> None:
    """Print Table II, the confusion matrix and the summary rates."""
    console = console or Console()
    console.print(table_ii(ev))
    console.print(confusion_table(ev))
    acc = ev.accuracy
    fr = ev.false_recognition_rate
    de = ev.distance_error
    console.print(f"overall correct: {'-' if acc is None else f'{acc:.1f}%'}")
    console.print(
        "unknown people taken for users: "
        + ("-" if fr is None else f"{100 * fr:.1f}% of {ev.unknown_frames} frames")
    )
    console.print(f"detections matched to nobody: {ev.spurious}")
    console.print(
        "distance error: "
        + (
            "-"
            if de is None
            else f"{100 * de:.1f}% of range (mean {np.mean(ev.absolute_errors):.2f} m)"
        )
    )

"""Keeping identities of detected people across frames.

Each track holds the person's image position (body-axis column, feet row), height and a
constant-velocity estimate in pixels per frame, so that identities survive smooth motion of
the person or the camera.  Every frame, the detections are assigned to the tracks' predicted
positions by greedy nearest-neighbour matching in order of increasing cost, where

    cost = distance(predicted, detected) / height  (+ `identity_penalty` if the user differs)

and pairs with a distance above `gate` heights are never matched.  Unmatched detections start
new tracks; tracks unmatched for more than `max_missed` frames are dropped.  Greedy matching
equals the optimal assignment whenever people are farther apart than the gate.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from .detector import Detection


@dataclass
class Track:
    """One person followed across frames.

    Attributes:
        track_id: identity, unique for the tracker's lifetime.
        x: body-axis column.
        y: feet row.
        height: figure height in pixels.
        vx: column velocity, pixels per frame.
        vy: row velocity, pixels per frame.
        user: user of the last matched detection.
        posture: posture of the last matched detection.
        age: frames since the track started.
        hits: frames in which it was matched.
        missed: consecutive frames without a match.
    """

    track_id: int
    x: float
    y: float
    height: float
    vx: float = 0.0
    vy: float = 0.0
    user: str = ""
    posture: str = ""
    age: int = 0
    hits: int = 1
    missed: int = 0

    def predicted(self) -> tuple[float, float]:
        """Where the person is expected in the next frame."""
        return self.x + self.vx * (self.missed + 1), self.y + self.vy * (self.missed + 1)


def _height(d: Detection) -> float:
    return float(max(1, d.box[3] - d.box[1]))


@dataclass
class Tracker:
    """Nearest-neighbour tracker with gating, velocity prediction and track ages.

    Attributes:
        gate: largest matching distance, in figure heights.
        max_missed: frames a track survives without a detection.
        identity_penalty: cost added when a detection's user differs from the track's.
        smoothing: weight of the new measurement in the position and velocity updates.
        tracks: the live tracks.
    """

    gate: float = 0.5
    max_missed: int = 10
    identity_penalty: float = 0.25
    smoothing: float = 0.6
    tracks: list[Track] = field(default_factory=list, init=False)
    _next_id: int = field(default=1, init=False, repr=False)

    def update(self, detections: Sequence[Detection]) -> list[Detection]:
        """Assign the frame's detections to tracks.

        Args:
            detections: this frame's detections.
        Returns:
            The same detections, in the same order, with `track_id` set.
        """
        pairs: list[tuple[float, int, int]] = []
        for ti, tr in enumerate(self.tracks):
            px, py = tr.predicted()
            for di, d in enumerate(detections):
                h = max(tr.height, _height(d))
                dist = ((d.column - px) ** 2 + (d.feet_row - py) ** 2) ** 0.5 / h
                if dist > self.gate:
                    continue
                pen = self.identity_penalty if d.user != tr.user else 0.0
                pairs.append((dist + pen, ti, di))
        pairs.sort()
        track_of: dict[int, int] = {}
        used: set[int] = set()
        for _, ti, di in pairs:
            if ti in used or di in track_of:
                continue
            used.add(ti)
            track_of[di] = ti
        out: list[Detection] = []
        for di, d in enumerate(detections):
            if di in track_of:
                tr = self.tracks[track_of[di]]
                self._correct(tr, d)
            else:
                tr = Track(
                    self._next_id, d.column, d.feet_row, _height(d), user=d.user, posture=d.posture
                )
                self._next_id += 1
                self.tracks.append(tr)
                used.add(len(self.tracks) - 1)
            out.append(d.with_(track_id=tr.track_id))
        for ti, tr in enumerate(self.tracks):
            tr.age += 1
            if ti not in used:
                tr.missed += 1
        self.tracks = [t for t in self.tracks if t.missed <= self.max_missed]
        return out

    def _correct(self, tr: Track, d: Detection) -> None:
        a = self.smoothing
        steps = tr.missed + 1
        px, py = tr.predicted()
        vx = (d.column - tr.x) / steps
        vy = (d.feet_row - tr.y) / steps
        tr.vx = a * vx + (1 - a) * tr.vx
        tr.vy = a * vy + (1 - a) * tr.vy
        tr.x = a * d.column + (1 - a) * px
        tr.y = a * d.feet_row + (1 - a) * py
        tr.height = a * _height(d) + (1 - a) * tr.height
        tr.user, tr.posture = d.user, d.posture
        tr.hits += 1
        tr.missed = 0

    def reset(self) -> None:
        """Forget every track (identities restart from 1)."""
        self.tracks = []
        self._next_id = 1

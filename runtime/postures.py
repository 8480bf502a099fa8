"""The posture persistence filter: from noisy detector frames to stable postures and requests.

The detector reports each recognised person every frame it sees them, and sometimes misses
a frame or reports a wrong posture.  Per user, the filter keeps a *candidate* posture with
the time it was first seen (its onset).  A frame of another posture counts against the
candidate; only more than `wrong_frames` such frames in a row replace it (dating the new
candidate from the first of them).  Missing frames are tolerated up to `max_gap` seconds;
after that the person is considered gone and the next frame starts afresh.  A candidate
held for `request_after` seconds is a request, once per onset.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .snapshot import PostureEvent


@dataclass(frozen=True, slots=True)
class FilterConfig:
    request_after: float = 2.0
    """Seconds a non-attention posture must persist to count as a request."""
    max_gap: float = 0.8
    """Longest run of missed frames (s) before the person counts as gone."""
    wrong_frames: int = 2
    """Consecutive contradicting frames tolerated before the candidate changes."""


@dataclass(slots=True)
class PostureTrack:
    """What the filter believes about one user."""

    user: str
    posture: str
    onset: float
    last_seen: float  # last frame agreeing with the candidate
    last_frame: float  # last frame of this user at all
    bearing: float
    distance: float
    contrary_posture: str | None = None
    contrary_onset: float = 0.0
    contrary_count: int = 0
    fired: bool = False  # this onset has already been turned into a request (or refused)

    def held(self) -> float:
        return self.last_seen - self.onset


@dataclass(slots=True)
class FilterState:
    tracks: dict[str, PostureTrack] = field(default_factory=dict)
    """Per user seen lately: what the filter believes."""


class PostureFilter:
    def __init__(self, config: FilterConfig) -> None:
        self.config = config
        self.state = FilterState()

    @property
    def tracks(self) -> dict[str, PostureTrack]:
        return self.state.tracks

    def observe(self, event: PostureEvent) -> PostureTrack:
        """Take one frame of a known user showing a posture (`user`, `posture` not None)."""
        user, posture = event.user, event.posture
        assert user is not None and posture is not None, "only known users' postures"
        track = self.tracks.get(user)
        if track is None or event.time - track.last_frame > self.config.max_gap:
            track = PostureTrack(
                user, posture, event.time, event.time, event.time, event.bearing,
                event.distance,
            )  # fmt: skip
            self.tracks[user] = track
            return track
        track.last_frame = event.time
        track.bearing = event.bearing
        track.distance = event.distance
        if posture == track.posture:
            track.last_seen = event.time
            track.contrary_posture = None
            track.contrary_count = 0
            return track
        if posture != track.contrary_posture:
            track.contrary_posture = posture
            track.contrary_onset = event.time
            track.contrary_count = 0
        track.contrary_count += 1
        if track.contrary_count > self.config.wrong_frames:
            track.posture = posture
            track.onset = track.contrary_onset
            track.last_seen = event.time
            track.fired = False
            track.contrary_posture = None
            track.contrary_count = 0
        return track

    def expire(self, now: float) -> list[PostureTrack]:
        """Forget users not seen for longer than the gap tolerance; returns who was dropped."""
        gone = [t for t in self.tracks.values() if now - t.last_frame > self.config.max_gap]
        for track in gone:
            del self.tracks[track.user]
        return gone

    def due_requests(self, attention_posture: str) -> list[PostureTrack]:
        """Tracks whose non-attention posture has just persisted long enough, by user name."""
        due = [
            t
            for t in self.tracks.values()
            if not t.fired
            and t.posture != attention_posture
            and t.held() >= self.config.request_after - 1e-9
        ]
        return sorted(due, key=lambda t: t.user)

"""Attention to people (section VI.B): passers-by, approaching users, ignore timers.

- A standing user in view (not ignored) makes the robot slow down and wait for them to
  come within `approach_distance` ("slows down until the user approaches it at a given
  distance"); there it stops and faces them.  If no request follows within
  `attention_timeout` — counted from the user's arrival, or from first sight for one who
  never comes near — the robot resumes its task and ignores that passer-by for
  `ignore_passerby` seconds, unless they later show a non-standing posture.
- A non-standing posture makes the robot turn to the person and approach while it persists.
- A user who just made a request is not attended to (nor heard) for `ignore_requester`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from bnet import ir

from .postures import PostureTrack
from .status import AttentionMode
from .trace import EventKind, Trace, TraceEvent


@dataclass(slots=True)
class AttentionState:
    mode: AttentionMode = AttentionMode.NONE
    user: str | None = None
    since: float = 0.0  # when the current waiting period started
    arrived: bool = False  # the waited-for user has come within approach_distance
    passerby_until: dict[str, float] = field(default_factory=dict)
    requester_until: dict[str, float] = field(default_factory=dict)


class Attention:
    def __init__(self, interaction: ir.Interaction, trace: Trace) -> None:
        self.rules = interaction
        self.trace = trace
        self.state = AttentionState()

    def is_requester_ignored(self, user: str, now: float) -> bool:
        return self.state.requester_until.get(user, -1.0) > now

    def _is_passerby_ignored(self, user: str, now: float) -> bool:
        return self.state.passerby_until.get(user, -1.0) > now

    def _expire(self, now: float) -> None:
        for timers in (self.state.passerby_until, self.state.requester_until):
            for user in [u for u, until in timers.items() if until <= now]:
                del timers[user]

    def requested(self, user: str, now: float) -> None:
        """`user` just made a request: stop attending to them and ignore them for a while."""
        self.state.requester_until[user] = now + self.rules.ignore_requester
        if self.state.user == user:
            self._end(now, "request")

    def _start(self, now: float, track: PostureTrack, mode: AttentionMode) -> None:
        state = self.state
        if mode is AttentionMode.WAITING or state.mode is AttentionMode.NONE:
            state.since = now
            state.arrived = False
        state.mode = mode
        state.user = track.user
        self.trace.emit(
            TraceEvent(
                now, EventKind.ATTENTION_STARTED, user=track.user, posture=track.posture,
                reason="standing" if mode is AttentionMode.WAITING else "posture",
                detail=mode.value,
            )
        )  # fmt: skip

    def _end(self, now: float, reason: str) -> None:
        state = self.state
        self.trace.emit(TraceEvent(now, EventKind.ATTENTION_ENDED, user=state.user, reason=reason))
        state.mode = AttentionMode.NONE
        state.user = None
        state.arrived = False

    def update(self, now: float, tracks: dict[str, PostureTrack]) -> PostureTrack | None:
        """Advance the attention state; returns the track of the person attended to."""
        self._expire(now)
        state = self.state
        standing = self.rules.attention_posture
        if state.user is not None:
            track = tracks.get(state.user)
            if track is None:
                self._end(now, "lost")
            elif track.posture != standing:
                if state.mode is not AttentionMode.APPROACHING:
                    self._start(now, track, AttentionMode.APPROACHING)
                return track
            elif state.mode is AttentionMode.APPROACHING:
                self._start(now, track, AttentionMode.WAITING)  # back to standing: wait anew
                return track
            elif not state.arrived and track.distance <= self.rules.approach_distance:
                # The user took the time to walk up: the "several seconds" start now.
                state.arrived, state.since = True, now
                return track
            elif now - state.since >= self.rules.attention_timeout:
                state.passerby_until[track.user] = now + self.rules.ignore_passerby
                self._end(now, "timeout")
            else:
                return track
        candidates = [
            t for t in tracks.values() if not self.is_requester_ignored(t.user, now)
            and (t.posture != standing or not self._is_passerby_ignored(t.user, now))
        ]  # fmt: skip
        if not candidates:
            return None
        # Someone asking (non-standing) before someone standing; then the nearest; then name.
        chosen = min(candidates, key=lambda t: (t.posture == standing, t.distance, t.user))
        mode = AttentionMode.WAITING if chosen.posture == standing else AttentionMode.APPROACHING
        self._start(now, chosen, mode)
        return chosen

"""Requests people made (the truth) matched to the requests the robot recognised (its trace).

A request made is an episode in which a known user showed a posture bound to one of their
tasks for at least the program's `request_after` (a posture held less is no request by the
rules, as one the end of the run cuts short).  A recognition (a `request_received` or
`request_ignored` line) belongs to the episode
of the same person that was showing a posture at that time, or up to `LAG` seconds after it
ended (the camera and the posture filter lag the person).  Then:

- an episode is *recognised* when one of its recognitions names its task, *misrecognised*
  when its recognitions name only other tasks, *missed* when it has none;
- a recognition that belongs to no episode is a *false request*: nobody asked;
- a request is *lost* when it was not recognised and the same user's same request was not
  recognised later either: nothing the person did got it through.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from typing import Any

from bnet.app.judge.records import Episode
from bnet.app.judge.spec import JudgeSpec

LAG = 1.0
RECOGNITIONS = ("request_received", "request_ignored")
# The robot's sounds that answer a request (its calls and "done" answer none).
ACKNOWLEDGEMENTS = ("request_received", "already_requested")


@dataclass(slots=True)
class Request:
    episode: Episode
    task: str
    recognised_as: list[str] = field(default_factory=list)
    acknowledged_at: float | None = None

    @property
    def recognised(self) -> bool:
        return self.task in self.recognised_as

    def to_dict(self) -> dict[str, Any]:
        return {
            "user": self.episode.person,
            "posture": self.episode.posture,
            "task": self.task,
            "shown_from": self.episode.start,
            "shown_until": self.episode.end,
            "recognised_as": self.recognised_as,
            "acknowledged_at": self.acknowledged_at,
        }


@dataclass(slots=True)
class Matching:
    requests: list[Request]
    false_requests: list[dict[str, Any]]

    @property
    def recognised(self) -> list[Request]:
        return [r for r in self.requests if r.recognised]

    @property
    def misrecognised(self) -> list[Request]:
        return [r for r in self.requests if r.recognised_as and not r.recognised]

    @property
    def missed(self) -> list[Request]:
        return [r for r in self.requests if not r.recognised_as]

    def lost(self) -> list[Request]:
        lost = []
        for index, request in enumerate(self.requests):
            if request.recognised:
                continue
            later = self.requests[index + 1 :]
            if not any(
                r.recognised
                and r.task == request.task
                and r.episode.person == request.episode.person
                for r in later
            ):
                lost.append(request)
        return lost

    def latencies(self) -> list[float]:
        return [
            r.acknowledged_at - r.episode.start
            for r in self.recognised
            if r.acknowledged_at is not None
        ]


def requests_made(spec: JudgeSpec, episodes: list[Episode]) -> list[Request]:
    made = []
    for episode in episodes:
        task = spec.bindings.get(episode.person, {}).get(episode.posture)
        held = episode.end - episode.start
        if episode.known and task is not None and task != spec.idle and held >= spec.request_after:
            made.append(Request(episode, task))
    return made


def _owner(requests: list[Request], user: str, time: float) -> Request | None:
    for request in requests:
        episode = request.episode
        if episode.person == user and episode.start <= time <= episode.end + LAG:
            return request
    return None


def match(spec: JudgeSpec, episodes: list[Episode], trace: list[dict[str, Any]]) -> Matching:
    requests = requests_made(spec, episodes)
    false_requests: list[dict[str, Any]] = []
    for event in trace:
        kind, user, time = event.get("event"), str(event.get("user")), float(event["t"])
        if kind in RECOGNITIONS:
            owner = _owner(requests, user, time)
            if owner is None:
                false_requests.append(
                    {"t": time, "user": user, "posture": event.get("posture"),
                     "request": event.get("request"), "event": kind}
                )  # fmt: skip
            else:
                owner.recognised_as.append(str(event.get("request")))
        elif kind == "sound_cue" and event.get("cue") in ACKNOWLEDGEMENTS:
            owner = _owner(requests, user, time)
            if owner is not None and owner.acknowledged_at is None:
                owner.acknowledged_at = time
    return Matching(requests, false_requests)


def percentile(values: list[float], fraction: float) -> float | None:
    """The `fraction` quantile by linear interpolation, None for no values."""
    if not values:
        return None
    if len(values) == 1:
        return values[0]
    return statistics.quantiles(values, n=100, method="inclusive")[round(fraction * 100) - 1]

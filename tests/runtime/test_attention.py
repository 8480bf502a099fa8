"""Section VI.B interaction rules: persistence, passers-by, approach, ignoring requesters."""

from __future__ import annotations

import math

import pytest
from runtime_builders import office_program, snapshot

from bnet.runtime import AttentionMode, EventKind, PostureEvent, Runtime

DT = 0.1


def script(*shows, missing=(), wrong=()):
    """{tick index: [events]} for shows (user, posture, from, to, distance, bearing), one
    detector frame per tick; frames listed in `missing` are dropped, those in `wrong` are
    reported as arms_up."""
    frames: dict[int, list[PostureEvent]] = {}
    for user, posture, start, stop, distance, bearing in shows:
        for k in range(round(start / DT), round(stop / DT)):
            if k in missing:
                continue
            shown = "arms_up" if k in wrong else posture
            frames.setdefault(k, []).append(
                PostureEvent(user, shown, round(k * DT, 9), bearing, distance)
            )
    return frames


def run(frames, until: float, runtime: Runtime | None = None):
    rt = runtime or Runtime(office_program())
    commands = []
    for k in range(round(until / DT)):
        commands.append(rt.tick(round(k * DT, 9), snapshot(), frames.get(k, [])))
    return rt, commands


def of(rt: Runtime, kind: EventKind):
    return [e for e in rt.trace if e.event is kind]


def test_a_brief_glimpse_is_not_a_request() -> None:
    rt, _ = run(script(("user1", "kneeling", 1.0, 2.5, 2.0, 0.0)), until=6.0)
    assert of(rt, EventKind.REQUEST_RECEIVED) == []
    assert rt.current_task == "T0"


def test_a_persistent_posture_is_a_request_despite_missed_and_wrong_frames() -> None:
    noisy = script(("user1", "kneeling", 1.0, 4.0, 2.0, 0.0),
                   missing={13, 17, 18, 24}, wrong={15, 21, 22})  # fmt: skip
    rt, _ = run(noisy, until=5.0)
    received = of(rt, EventKind.REQUEST_RECEIVED)
    assert [(e.user, e.posture, e.request, e.action) for e in received] == [
        ("user1", "kneeling", "T1", "switch")
    ]
    assert received[0].t == 3.0  # request_after (2 s) after the first frame
    assert [e.cue for e in of(rt, EventKind.SOUND_CUE)] == ["request_received"]


def test_a_long_run_of_another_posture_replaces_the_candidate() -> None:
    # 1.5 s of kneeling, then three arms-up frames in a row: the kneeling onset is forgotten.
    frames = script(("user1", "kneeling", 1.0, 2.5, 2.0, 0.0),
                    ("user1", "arms_up", 2.5, 2.8, 2.0, 0.0),
                    ("user1", "kneeling", 2.8, 4.0, 2.0, 0.0))  # fmt: skip
    rt, _ = run(frames, until=5.0)
    assert of(rt, EventKind.REQUEST_RECEIVED) == []


def test_a_standing_passer_by_slows_the_robot_then_is_ignored() -> None:
    frames = script(("user2", "standing", 1.0, 30.0, 4.0, 0.5))
    rt, commands = run(frames, until=30.0)
    # ignored from 6 s (timeout) for ignore_passerby = 20 s: attended again at 26 s
    assert [e.t for e in of(rt, EventKind.ATTENTION_STARTED)] == [1.0, 26.0]
    rt, commands = run(frames, until=25.0)
    started = of(rt, EventKind.ATTENTION_STARTED)
    ended = of(rt, EventKind.ATTENTION_ENDED)
    assert [(e.user, e.detail, e.t) for e in started] == [("user2", "waiting", 1.0)]
    assert [(e.user, e.reason, e.t) for e in ended] == [("user2", "timeout", 6.0)]
    cruising = commands[5].forward
    assert 0 < commands[30].forward < cruising  # attending: slowed down
    assert commands[30].attention is AttentionMode.WAITING
    assert commands[70].forward == cruising  # ignored for ignore_passerby (20 s)
    assert len(started) == 1


def test_a_standing_user_who_comes_close_makes_the_robot_wait() -> None:
    _, commands = run(script(("user2", "standing", 1.0, 4.0, 1.0, 0.0)), until=4.0)
    assert commands[20].forward == 0.0 and commands[20].attention is AttentionMode.WAITING


def test_the_wait_for_a_user_who_walks_up_counts_from_their_arrival() -> None:
    # Seen 3 m away at 1 s, within approach_distance (1.2 m here) from 3 s: the robot stops,
    # faces them and waits attention_timeout (5 s) from then, not from first sight.
    frames = script(("user2", "standing", 1.0, 3.0, 3.0, 0.5),
                    ("user2", "standing", 3.0, 20.0, 1.0, 0.5))  # fmt: skip
    rt, commands = run(frames, until=12.0)
    ended = of(rt, EventKind.ATTENTION_ENDED)
    assert [(e.user, e.reason, e.t) for e in ended] == [("user2", "timeout", 8.0)]
    slowed, waiting = commands[round(2.0 / DT)], commands[round(4.0 / DT)]
    assert slowed.forward > 0 and slowed.attention is AttentionMode.WAITING
    assert waiting.forward == 0.0 and waiting.attention is AttentionMode.WAITING
    assert math.atan2(waiting.heading[1], waiting.heading[0]) == pytest.approx(0.5)
    assert waiting.turn > 0  # toward them, on the left


def test_an_ignored_passer_by_is_attended_again_when_they_ask() -> None:
    frames = script(("user2", "standing", 1.0, 10.0, 4.0, 0.5),
                    ("user2", "arms_up", 10.0, 13.0, 4.0, -0.8))  # fmt: skip
    rt, commands = run(frames, until=13.0)
    approach = [e for e in of(rt, EventKind.ATTENTION_STARTED) if e.detail == "approaching"]
    assert [(e.user, e.posture) for e in approach] == [("user2", "arms_up")]
    turning = commands[round(10.5 / DT)]
    assert turning.attention is AttentionMode.APPROACHING
    assert math.atan2(turning.heading[1], turning.heading[0]) == -0.8  # turns to the person
    assert turning.turn < 0
    assert [e.request for e in of(rt, EventKind.REQUEST_RECEIVED)] == ["T5"]


def test_a_user_who_just_asked_is_ignored_for_ignore_requester() -> None:
    # office.bnet: ignore_requester is 15 s.
    frames = script(("user1", "kneeling", 1.0, 4.0, 2.0, 0.0),
                    ("user1", "arms_up", 6.0, 9.0, 2.0, 0.0),
                    ("user1", "arms_up", 19.0, 22.0, 2.0, 0.0))  # fmt: skip
    rt, _ = run(frames, until=23.0)
    ignored = of(rt, EventKind.REQUEST_IGNORED)
    assert [(e.request, e.reason, e.t) for e in ignored] == [("T2", "requester_cooldown", 8.0)]
    assert [(e.request, e.t) for e in of(rt, EventKind.REQUEST_RECEIVED)] == [
        ("T1", 3.0), ("T2", 21.0),
    ]  # fmt: skip
    # and they get no attention meanwhile
    assert all(not (3.0 < e.t < 18.0) for e in of(rt, EventKind.ATTENTION_STARTED))


def test_the_requester_is_placed_from_the_posture_events() -> None:
    frames = script(("user1", "kneeling", 1.0, 4.0, 2.0, math.pi / 2))
    rt, _ = run(frames, until=3.5)
    assert rt.requester == "user1"
    observation = rt.requester_observation(3.4, snapshot().pose)
    assert observation.visible and observation.distance == 2.0
    later = rt.requester_observation(10.0, snapshot().pose)  # not seen now: remembered
    assert later.distance == 2.0 and abs(later.bearing - math.pi / 2) < 1e-9


def test_an_event_without_a_posture_places_the_person_and_asks_nothing() -> None:
    # Too near for the camera to see the whole figure, the requester is only placed: as
    # the robot closes in, "near the requester" follows where they are, not where they were.
    frames = script(("user1", "kneeling", 1.0, 4.0, 3.0, 0.0))
    for k in range(round(5.0 / DT), round(8.0 / DT)):
        frames[k] = [PostureEvent("user1", None, round(k * DT, 9), 0.3, 1.2)]
    rt, _ = run(frames, until=8.0)
    assert rt.requester == "user1"
    assert [e.request for e in of(rt, EventKind.REQUEST_RECEIVED)] == ["T1"]
    assert of(rt, EventKind.REQUEST_IGNORED) == []
    assert "user1" not in rt.postures.tracks  # no posture seen since 4 s: the track expired
    seen = rt.requester_observation(7.9, snapshot().pose)
    assert seen.visible and seen.distance == 1.2 and seen.bearing == 0.3
    later = rt.requester_observation(20.0, snapshot().pose)  # remembered where last placed
    assert later.distance == pytest.approx(1.2)


def test_a_sighting_far_from_where_the_person_just_was_places_nobody() -> None:
    # Ranged by the laser along the bearing, the beam met a desk 1.5 m before the person
    # last placed 3 m away a tenth of a second ago: not them.  Later, farther off, it may be.
    frames = script(("user1", "kneeling", 1.0, 4.0, 3.0, 0.0))
    frames[round(4.0 / DT)] = [PostureEvent("user1", None, 4.0, 0.0, 1.5)]
    frames[round(4.1 / DT)] = [PostureEvent("user1", None, 4.1, 0.0, 2.8)]
    rt, _ = run(frames, until=4.05)
    assert rt.requester_observation(4.0, snapshot().pose).distance == pytest.approx(3.0)
    rt, _ = run(frames, until=4.15)
    assert rt.requester_observation(4.1, snapshot().pose).distance == pytest.approx(2.8)


def test_a_requester_out_of_sight_is_sought_along_the_navigators_way() -> None:
    asked = []

    def navigator(pose, goal):
        asked.append(goal)
        return (pose.x + 1.0, pose.y)  # "the door is straight ahead"

    frames = script(("user1", "kneeling", 1.0, 4.0, 2.0, math.pi / 2))
    rt, _ = run(frames, until=3.5, runtime=Runtime(office_program(), navigator=navigator))
    assert rt.requester == "user1"
    seen = rt.requester_observation(3.4, snapshot().pose)
    assert abs(seen.bearing - math.pi / 2) < 1e-9 and not asked  # in view: straight at them
    later = rt.requester_observation(10.0, snapshot().pose)
    pose = snapshot().pose
    assert asked and asked[-1] == (
        pytest.approx(pose.x + 2.0 * math.cos(pose.yaw + math.pi / 2)),
        pytest.approx(pose.y + 2.0 * math.sin(pose.yaw + math.pi / 2)),
    )
    assert later.distance == 2.0  # still the straight distance, for near(requester, d)
    assert abs(later.bearing - (-pose.yaw)) < 1e-9  # the way's bearing, not the person's

"""Tracking keeps identities across frames as people and the camera move."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bnet.perception.detector import Detection
from bnet.perception.geometry import GroundCamera
from bnet.perception.recognizer import FOOT_OFFSET, PostureRecognizer, locate
from bnet.perception.synthetic import USERS, ScenePerson, make_background, place_on_floor, render
from bnet.perception.tracking import Tracker


def det(user: str, x: float, feet: float = 220.0, h: float = 100.0) -> Detection:
    return Detection(
        user, "standing", 0.8, (round(x - 15), round(feet - h), round(x + 15), round(feet)), x, feet
    )


def test_identities_follow_people_and_a_panning_camera():
    tracker = Tracker()
    ids = None
    for t in range(30):
        pan = 6.0 * t  # the camera turns: everyone slides left
        xs = [60 + 2.0 * t - pan + 200, 160 - 1.0 * t - pan + 200]
        out = tracker.update([det("user1", xs[0]), det("user2", xs[1])])
        now = {d.user: d.track_id for d in out}
        if ids is None:
            ids = now
        assert now == ids
    assert len(set(ids.values())) == 2


def test_crossing_people_keep_identities_by_motion():
    tracker = Tracker(identity_penalty=0.0)
    first = None
    for t in range(20):
        a, b = 100 + 6 * t, 220 - 6 * t  # they cross at t = 10
        if abs(a - b) < 30:
            out = tracker.update([])  # occluded while they overlap
            continue
        out = tracker.update([det("x", a), det("x", b)])
        by_pos = {round(d.column): d.track_id for d in out}
        if first is None:
            first = (by_pos[a], by_pos[b])
        assert (by_pos[a], by_pos[b]) == first


def test_missed_frames_and_expiry():
    tracker = Tracker(max_missed=3)
    (d,) = tracker.update([det("u", 100)])
    for _ in range(3):
        tracker.update([])
    (again,) = tracker.update([det("u", 102)])
    assert again.track_id == d.track_id
    for _ in range(4):
        tracker.update([])
    assert tracker.tracks == []
    (new,) = tracker.update([det("u", 102)])
    assert new.track_id != d.track_id


def test_recognizer_tracks_and_ranges_rendered_people(models):
    cam = GroundCamera.from_fov(
        width=320, height_px=240, hfov=math.radians(60), height=1.0, tilt=math.radians(12)
    )
    rec = PostureRecognizer.from_models(models, camera=cam)
    bg = make_background(seed=7)
    rng = np.random.default_rng(3)
    ids: dict[str, int] = {}
    errors = []
    for t in range(12):
        walkers = [("user1", 3.0 + 0.05 * t, 0.6 - 0.04 * t), ("user3", 4.0 - 0.06 * t, -0.7)]
        people = []
        for user, fwd, left in walkers:
            u, v, h = place_on_floor(cam, forward=fwd, left=left, stature=1.75)
            people.append(ScenePerson(USERS[user], "standing", u, v, h, phase=t, label=user))
        frame, _ = render(bg, people, rng=rng)
        found = rec.process(frame)
        assert sorted(d.user for d in found) == ["user1", "user3"]
        for d in found:
            ids.setdefault(d.user, d.track_id)
            assert d.track_id == ids[d.user]
            fwd, left = next((f, lt) for u, f, lt in walkers if u == d.user)
            errors.append(abs(d.distance - math.hypot(fwd, left)) / math.hypot(fwd, left))
            assert abs(d.bearing - math.atan2(left, fwd)) < math.radians(3)
    assert ids["user1"] != ids["user3"]
    assert max(errors) < 0.08


def test_recognizer_without_camera_gives_no_range(models):
    rec = PostureRecognizer.from_models(models[:1])
    frame, _ = render(
        make_background(seed=1),
        [ScenePerson(USERS["user1"], "standing", 160, 225, 110)],
        rng=np.random.default_rng(0),
    )
    (d,) = rec(frame)
    assert d.user == "user1" and d.distance is None and d.bearing is None
    assert d.track_id == 1
    rec.reset()
    assert rec.tracker.tracks == []


def test_locate_puts_the_person_half_a_foot_behind_the_toes():
    cam = GroundCamera.from_fov(
        width=320, height_px=240, hfov=math.radians(60), height=1.0, tilt=math.radians(12)
    )
    u, v = cam.project(4.0, 0.5)
    d = Detection("u", "standing", 1.0, (0, 0, 1, 1), column=u, feet_row=v)
    (toes,) = locate([d], cam, foot_offset=0.0)
    (person,) = locate([d], cam)
    assert toes.distance == pytest.approx(math.hypot(4.0, 0.5))
    assert person.distance == pytest.approx(toes.distance + FOOT_OFFSET)
    assert FOOT_OFFSET > 0 and person.bearing == toes.bearing

"""Table II evaluation: counting against a controlled detector, then end to end."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
from rich.console import Console

from bnet.perception.detector import Detection
from bnet.perception.evaluation import (
    LabelledFrame,
    TruthPerson,
    evaluate,
    match,
    render_evaluation,
)
from bnet.perception.geometry import GroundCamera
from bnet.perception.recognizer import PostureRecognizer
from bnet.perception.synthetic import UNKNOWN, USERS, Actor, scripted_stream

BLANK = np.zeros((4, 4, 3), np.uint8)


def det(user, posture, x, distance=None):
    return Detection(user, posture, 0.9, (x - 10, 100, x + 10, 200), x, 200.0, distance=distance)


def test_match_pairs_by_box_overlap():
    people = [
        TruthPerson("a", "u1", "standing", (0, 90, 40, 210)),
        TruthPerson("b", "u2", "standing", (35, 90, 80, 210)),
        TruthPerson("c", None, None, (36, 20, 70, 120)),
    ]  # far behind b
    found = [det("u2", "standing", 60), det("u1", "standing", 22), det("u1", "standing", 300)]
    assert match(found, people) == {1: 0, 0: 1}


def test_counts_follow_the_settle_and_measure_windows():
    # one person: standing for frames 0-29, kneeling for 30-59; settle 5, measure 10
    truth = ["standing"] * 30 + ["kneeling"] * 30
    # the detector says standing for the first 40 frames, then kneeling; nobody at frame 8
    said = ["standing"] * 40 + ["kneeling"] * 20

    def stream():
        for posture in truth:
            box = (0, 90, 40, 210)
            yield LabelledFrame(
                BLANK,
                (
                    TruthPerson("p", "u1", posture, box, 4.0),
                    TruthPerson("x", None, None, (100, 90, 140, 210)),
                ),
            )

    calls = iter(range(60))

    def recognise(frame):
        i = next(calls)
        out = [] if i == 8 else [det("u1", said[i], 20, distance=4.2)]
        if i in (3, 50):
            out.append(det("u9", "standing", 120))  # the stranger taken for someone
        return out

    ev = evaluate(stream(), recognise, settle_frames=5, measure_frames=10)
    # standing measured on frames 5-14: all right but frame 8
    assert ev.measured[("u1", "standing")] == 10 and ev.correct[("u1", "standing")] == 9
    # kneeling measured on frames 35-44: wrong on 35-39, right on 40-44
    assert ev.measured[("u1", "kneeling")] == 10 and ev.correct[("u1", "kneeling")] == 5
    assert ev.percent("u1", "kneeling") == pytest.approx(50.0)
    assert ev.accuracy == pytest.approx(70.0)
    assert ev.confusion[("u1/kneeling", "u1/standing")] == 5
    assert ev.confusion[("u1/standing", "none")] == 1
    assert ev.unknown_frames == 60 and ev.unknown_false == 2
    assert ev.false_recognition_rate == pytest.approx(2 / 60)
    assert ev.distance_error == pytest.approx(0.05)
    out = io.StringIO()
    render_evaluation(ev, Console(file=out, width=120))
    text = out.getvalue()
    assert "90.0%" in text and "50.0%" in text and "3.3% of 60 frames" in text


def test_end_to_end_on_a_scripted_stream(models):
    cam = GroundCamera.from_fov(
        width=320, height_px=240, hfov=math.radians(60), height=1.0, tilt=math.radians(12)
    )
    actors = [
        Actor(
            "a",
            USERS["user1"],
            "user1",
            ("standing", "arms_up", "kneeling"),
            hold=25,
            forward=3.2,
            left=0.7,
            sway=0.3,
            period=80,
        ),
        Actor(
            "b",
            USERS["user3"],
            "user3",
            ("kneeling_with_object", "standing"),
            hold=30,
            forward=4.0,
            left=-0.6,
            sway=0.25,
            period=60,
        ),
        Actor(
            "c",
            UNKNOWN["stranger_black"],
            None,
            ("standing",),
            forward=5.0,
            left=0.0,
            sway=0.4,
            period=100,
        ),
    ]
    stream = scripted_stream(cam, actors, frames=75, seed=2)
    rec = PostureRecognizer.from_models(models, camera=cam)
    ev = evaluate(stream, rec.process, settle_frames=3, measure_frames=200)
    assert set(ev.users) == {"user1", "user3"}
    assert ev.accuracy >= 90.0
    assert ev.false_recognition_rate <= 0.05
    assert ev.distance_error < 0.08
    assert ev.to_dict()["frames"] == 75

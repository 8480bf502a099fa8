"""Training from a stream of a person moving freely in one posture."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from bnet.perception.errors import PerceptionError
from bnet.perception.geometry import GroundCamera
from bnet.perception.synthetic import (
    USERS,
    ScenePerson,
    add_noise,
    make_background,
    place_on_floor,
    render,
    training_stream,
)
from bnet.perception.training import PostureTrainer, train_posture

FPS = 10.0


def test_trained_model_has_shape_and_color_regions(model):
    assert model.user == "user1" and model.posture == "standing"
    assert model.shape_map.shape[0] == 32
    assert 6 <= model.shape_map.shape[1] <= 20
    # torso and legs are foreground in nearly every frame, the corners almost never
    mid = model.shape_map.shape[1] // 2
    assert model.shape_map[6:15, mid - 2 : mid + 2].min() > 0.9
    assert model.shape_map[18:30, mid - 3 : mid - 1].min() > 0.8  # one leg
    assert model.shape_map[18:30, mid + 1 : mid + 3].min() > 0.8  # the other
    assert model.shape_map[:, 0].max() < 0.1
    # hair, face, shirt, trousers, shoes at least
    assert 5 <= model.n_regions <= 6
    top_color = model.band_means[0, 0]
    assert np.abs(top_color - USERS["user1"].hair).max() < 15
    shirt = model.band_means[12, 0]
    assert np.abs(shirt - USERS["user1"].shirt).max() < 15
    assert model.metadata["converged"] is True
    assert model.metadata["seconds_used"] >= 5.0


def test_not_converged_before_five_seconds_of_footage():
    trainer = PostureTrainer("u", "standing", fps=FPS, warmup_frames=5)
    for frame in training_stream(
        USERS["user2"], "standing", n_frames=5 + 45, fps=FPS, empty_frames=5
    ):
        trainer.feed(frame)
        assert not trainer.converged
    assert trainer.frames_used > 0


def test_too_short_a_stream_is_a_clear_error():
    frames = training_stream(USERS["user2"], "standing", n_frames=30, fps=FPS, empty_frames=5)
    with pytest.raises(PerceptionError, match="did not converge"):
        train_posture(frames, user="u", posture="standing", fps=FPS)


def test_an_empty_scene_finds_nobody():
    frames = training_stream(USERS["user2"], "standing", n_frames=20, fps=FPS, empty_frames=20)
    trainer = PostureTrainer("u", "p", fps=FPS)
    for frame in frames:
        assert trainer.feed(frame) is None
    with pytest.raises(PerceptionError, match="no person found"):
        trainer.finish()


def test_frames_of_another_size_are_rejected():
    trainer = PostureTrainer("u", "p", fps=FPS)
    trainer.feed(np.zeros((240, 320, 3), np.uint8))
    with pytest.raises(PerceptionError, match="320x240"):
        trainer.feed(np.zeros((120, 160, 3), np.uint8))


@pytest.mark.parametrize("fps", [0, -1])
def test_bad_frame_rate(fps):
    with pytest.raises(PerceptionError, match="fps"):
        PostureTrainer("u", "p", fps=fps)


def test_an_opencv_background_subtractor_can_be_swapped_in():
    mog = cv2.createBackgroundSubtractorMOG2(history=200, detectShadows=False)
    frames = training_stream(USERS["user1"], "standing", n_frames=150, fps=FPS, empty_frames=5)
    model = train_posture(
        frames,
        user="u",
        posture="standing",
        fps=FPS,
        background=mog,
        warmup_frames=5,
        require_convergence=False,
    )
    assert model.metadata["frames_used"] > 50
    assert model.n_regions >= 4


def test_a_person_who_lingers_is_not_absorbed_into_the_background():
    rng = np.random.default_rng(5)
    room = make_background(320, 240, seed=4)
    style = USERS["user2"]
    trainer = PostureTrainer("user2", "standing", fps=FPS, warmup_frames=5)
    heights = []
    for i in range(160):
        if i < 5:
            frame = add_noise(room, sigma=4.0, rng=rng)
        else:
            t = max(0, i - 65) / FPS  # stands still for 6 s, then walks
            x = 160 + 80 * np.sin(0.6 * t)
            frame, _ = render(room, [ScenePerson(style, "standing", x, 225, 110, phase=i)], rng=rng)
        blob = trainer.feed(frame)
        if blob is not None:
            heights.append(blob.height)
    assert min(heights) >= 100  # the whole figure, every frame, even after 6 s standing still
    model = trainer.finish()
    assert np.abs(model.band_means[12, 0] - style.shirt).max() < 15


def test_with_the_camera_the_figure_is_measured_in_metres():
    """A 1.6 m person walking across the view 4-5 m away: the model is as tall as the figure
    (the drawn head's top is at 98 % of the stature)."""
    camera = GroundCamera.from_fov(
        width=320, height_px=240, hfov=np.radians(60), height=1.0, tilt=np.radians(5)
    )
    background = make_background(320, 240, seed=3)
    rng = np.random.default_rng(3)
    measured = PostureTrainer("user1", "standing", fps=10.0, warmup_frames=5)
    blind = PostureTrainer("user1", "standing", fps=10.0, warmup_frames=5)
    for i in range(120):
        people = []
        if i >= 5:
            forward, left = 4.5 + 0.5 * np.sin(0.05 * i), 1.2 * np.sin(0.07 * i)
            u, feet, h = place_on_floor(camera, forward=forward, left=left, stature=1.6)
            people = [ScenePerson(USERS["user1"], "standing", u, feet, h, phase=0.4 * i)]
        frame, _ = render(background, people, rng=rng)
        measured.feed(frame, camera)
        blind.feed(frame)
    assert measured.finish().figure_height == pytest.approx(0.98 * 1.6, rel=0.03)
    assert blind.finish().figure_height is None

"""The background model against eqs. 2-4 computed by hand, and segmentation of a figure."""

from __future__ import annotations

import numpy as np
import pytest

from bnet.perception.background import GaussianBackground, largest_blob
from bnet.perception.errors import PerceptionError
from bnet.perception.synthetic import USERS, ScenePerson, add_noise, draw_person, make_background


def px(*values: int) -> np.ndarray:
    """A 1 x n RGB frame with the given gray values."""
    return np.array([[[v, v, v] for v in values]], np.uint8)


def test_first_frame_initialises_and_reports_nothing():
    bg = GaussianBackground(alpha=0.1, sigma_min=2.0, sigma_init=10.0)
    mask = bg.apply(px(100, 200))
    assert mask.shape == (1, 2) and not mask.any()
    assert np.allclose(bg.mean, [[[100] * 3, [200] * 3]])
    assert np.allclose(bg.var, 100.0)


def test_update_matches_equations_2_and_3_by_hand():
    a = 0.1
    bg = GaussianBackground(alpha=a, sigma_min=2.0, sigma_init=10.0)
    bg.apply(px(100))
    bg.apply(px(110))
    # eq. 2: mu = 0.1 * 110 + 0.9 * 100 = 101
    assert bg.mean[0, 0, 0] == pytest.approx(101.0)
    # eq. 3 with the updated mean: 0.1 * (110 - 101)^2 + 0.9 * 100 = 8.1 + 90 = 98.1
    assert bg.var[0, 0, 0] == pytest.approx(98.1, rel=1e-6)
    bg.apply(px(101))
    # mu = 0.1 * 101 + 0.9 * 101 = 101; var = 0.1 * 0 + 0.9 * 98.1 = 88.29
    assert bg.mean[0, 0, 0] == pytest.approx(101.0)
    assert bg.var[0, 0, 0] == pytest.approx(88.29, rel=1e-6)


def test_variance_floor_sigma_min():
    bg = GaussianBackground(alpha=0.5, sigma_min=3.0, sigma_init=10.0)
    for _ in range(60):
        bg.apply(px(50))
    assert np.allclose(bg.var, 9.0)


def test_foreground_outside_two_sigma_in_any_channel():
    bg = GaussianBackground(alpha=0.01, sigma_min=1.0, sigma_init=5.0)  # sigma 5: 2 sigma = 10
    bg.apply(np.full((1, 3, 3), 100, np.uint8))
    frame = np.full((1, 3, 3), 100, np.uint8)
    frame[0, 0] = (110, 100, 100)  # (x - mu)^2 = 100, not > 100: background
    frame[0, 1] = (100, 100, 111)  # 121 > 100 in blue only: foreground
    frame[0, 2] = (95, 105, 92)  # all within: background
    mask = bg.apply(frame, learning_rate=0)
    assert mask.tolist() == [[0, 255, 0]]


def test_learning_rate_zero_freezes_and_selective_skips_foreground():
    bg = GaussianBackground(alpha=0.5, sigma_min=1.0, sigma_init=2.0)
    bg.apply(px(10, 10))
    bg.apply(px(200, 11), learning_rate=0)
    assert np.allclose(bg.mean[0, :, 0], [10, 10])
    sel = GaussianBackground(alpha=0.5, sigma_min=1.0, sigma_init=2.0, selective=True)
    sel.apply(px(10, 10))
    sel.apply(px(200, 11))  # pixel 0 is foreground and is not learned; pixel 1 is
    assert sel.mean[0, 0, 0] == pytest.approx(10.0)
    assert sel.mean[0, 1, 0] == pytest.approx(10.5)


@pytest.mark.parametrize(
    "bad",
    [
        np.zeros((4, 4), np.uint8),
        np.zeros((4, 4, 4), np.uint8),
        np.zeros((4, 4, 3), np.float32),
        [[1, 2, 3]],
    ],
)
def test_bad_frames_are_rejected_clearly(bad):
    with pytest.raises(PerceptionError, match="frame"):
        GaussianBackground().apply(bad)


def test_segments_a_drawn_figure_on_a_noisy_background():
    rng = np.random.default_rng(4)
    room = make_background(320, 240, seed=2)
    bg = GaussianBackground(alpha=0.02, sigma_min=4.0)
    for t in range(1, 11):
        bg.apply(add_noise(room, sigma=4.0, rng=rng), learning_rate=1.0 / t)
    canvas = room.copy()
    x0, y0, x1, y1 = draw_person(canvas, ScenePerson(USERS["user1"], "standing", 150, 220, 120))
    truth = np.any(canvas != room, axis=2)
    blob = largest_blob(bg.apply(add_noise(canvas, sigma=4.0, rng=rng)))
    assert blob is not None
    assert abs(blob.x - x0) <= 2 and abs(blob.y - y0) <= 2
    assert abs(blob.x + blob.width - x1) <= 2 and abs(blob.y + blob.height - y1) <= 2
    found = np.zeros_like(truth)
    found[blob.y : blob.y + blob.height, blob.x : blob.x + blob.width] = blob.mask
    iou = (found & truth).sum() / (found | truth).sum()
    assert iou > 0.9


def test_no_blob_in_an_empty_mask():
    assert largest_blob(np.zeros((20, 20), np.uint8)) is None

"""Detection of drawn people: right columns, right postures, strangers and empty rooms ignored."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest

from bnet.perception.detector import PostureDetector
from bnet.perception.errors import PerceptionError
from bnet.perception.geometry import GroundCamera
from bnet.perception.images import color_index
from bnet.perception.lut import COLOR_MAX
from bnet.perception.synthetic import (
    POSTURES,
    UNKNOWN,
    USERS,
    ScenePerson,
    make_background,
    place_on_floor,
    render,
    training_stream,
)
from bnet.perception.training import train_posture


@pytest.fixture(scope="module")
def detector(models):
    return PostureDetector(models)


def person(
    user: str,
    posture: str,
    x: float,
    *,
    height: float = 110.0,
    feet: float = 225.0,
    phase: float = 0.0,
) -> ScenePerson:
    style = USERS.get(user) or UNKNOWN[user]
    return ScenePerson(
        style, posture, x, feet, height, phase=phase, label=user if user in USERS else None
    )


def scene(people: list[ScenePerson], seed: int = 0):
    return render(
        make_background(320, 240, seed=seed + 10), people, rng=np.random.default_rng(seed)
    )


def test_memory_is_reported(detector, models):
    assert detector.nbytes == len(models) * 262_144


@pytest.mark.parametrize("user", ["user1", "user3"])
@pytest.mark.parametrize("posture", POSTURES)
def test_finds_each_trained_posture_beside_a_stranger(detector, user, posture):
    target = person(user, posture, 110, phase=1.0)
    stranger = person("stranger_green", "standing", 245)
    frame, boxes = scene([target, stranger], seed=POSTURES.index(posture))
    found = detector.detect(frame)
    assert [(d.user, d.posture) for d in found] == [(user, posture)]
    d = found[0]
    assert abs(d.column - 110) <= 5
    _, y0, _, y1 = boxes[0]
    assert abs(d.feet_row - y1) <= 6
    assert abs(d.box[1] - y0) <= 0.1 * (y1 - y0)
    assert d.box[0] < 110 < d.box[2]
    assert d.score >= detector.threshold
    assert all(r is None or r[0] < r[1] for r in d.regions)


def test_several_people_in_one_frame(detector):
    people = [
        person("user3", "kneeling", 50, height=100),
        person("user1", "arms_up", 150, height=120, feet=230),
        person("stranger_black", "standing", 215, height=105),
        person("user3", "standing", 280, height=95, feet=215),
    ]
    frame, _ = scene(people, seed=5)
    found = detector.detect(frame)
    got = [(d.user, d.posture, round(d.column / 10)) for d in found]
    assert [(u, p) for u, p, _ in got] == [
        ("user3", "kneeling"),
        ("user1", "arms_up"),
        ("user3", "standing"),
    ]
    for d, x in zip(found, (50, 150, 280), strict=True):
        assert abs(d.column - x) <= 6


@pytest.mark.parametrize("stranger", sorted(UNKNOWN))
@pytest.mark.parametrize("posture", ["standing", "kneeling"])
def test_an_unknown_color_scheme_is_not_recognised(detector, stranger, posture):
    frame, _ = scene([person(stranger, posture, 160)], seed=3)
    assert detector.detect(frame) == []


def test_an_empty_room_has_nobody(detector):
    frame, _ = scene([], seed=1)
    assert detector.detect(frame) == []


def test_shirt_swapped_user_is_not_the_user(detector):
    """user1's hair, skin, trousers and shoes with a shirt nobody trained is not user1."""
    s = USERS["user1"]
    odd = ScenePerson(
        type(s)(s.hair, s.skin, (240, 240, 60), s.trousers, s.shoes), "standing", 160, 225, 110
    )
    frame, _ = scene([odd], seed=2)
    assert detector.detect(frame) == []


def test_bad_input(detector):
    with pytest.raises(PerceptionError, match="shape"):
        detector.detect(np.zeros((240, 320, 4), np.uint8))
    with pytest.raises(PerceptionError, match="at least one"):
        PostureDetector([])
    with pytest.raises(PerceptionError, match="column_px"):
        PostureDetector(detector.models, column_px=17)


@pytest.mark.parametrize("posture", ["standing", "arms_up"])
def test_a_shirt_in_the_users_hair_color_is_not_the_user(models, posture):
    """user1's hair, skin, trousers and shoes with a shirt of the hair's color (eval's black-
    shirted stranger): most of the shape map is covered, but not the shirt's region."""
    s = USERS["user1"]
    odd = ScenePerson(type(s)(s.hair, s.skin, s.hair, s.trousers, s.shoes), posture, 160, 225, 110)
    frame, _ = scene([odd], seed=4)
    assert PostureDetector(models).detect(frame) == []
    # At any threshold: without the per-region floor it passes for user1 at threshold 0.
    assert PostureDetector(models, threshold=0.0).detect(frame) == []
    loose = PostureDetector(models, region_floor=0.0, threshold=0.0).detect(frame)
    assert [d.user for d in loose] == ["user1"]


@pytest.fixture(scope="module")
def parcel_models():
    """user1 kneeling, and kneeling with a parcel narrower than the torso held in front of
    it (the drawn arms differ too: forward to hold it, down without it)."""
    style = dataclasses.replace(USERS["user1"], carried=(30, 150, 160), carried_half_width=0.09)
    frames = {
        posture: training_stream(style, posture, n_frames=300, fps=10.0, empty_frames=5, seed=seed)
        for seed, posture in enumerate(("kneeling", "kneeling_with_object"))
    }
    models = [train_posture(f, user="user1", posture=p, fps=10.0) for p, f in frames.items()]
    return style, models


@pytest.mark.parametrize("x", [90, 160, 230])
def test_kneeling_with_and_without_a_parcel_narrower_than_the_torso(parcel_models, x):
    style, models = parcel_models
    detector = PostureDetector(models)
    for posture in ("kneeling", "kneeling_with_object"):
        figure = ScenePerson(style, posture, x, 225, 110, phase=0.5, label="user1")
        frame, _ = scene([figure], seed=x)
        assert [d.posture for d in detector.detect(frame)] == [posture]


def test_color_proportions_are_scored_against_the_mixture_weights(parcel_models):
    style, models = parcel_models
    detector = PostureDetector(models, threshold=0.0)
    frame, _ = scene([ScenePerson(style, "kneeling", 160, 225, 110, label="user1")], seed=3)
    cands, idx = detector.candidates(frame)
    best = {}
    for i in np.argsort(cands.score).tolist():
        best[models[int(cands.model[i])].posture] = detector.composition(idx, cands, i)
    # The shirt alone is all of the kneeling model's torso colors and only part of the
    # parcel model's. (Where the silhouettes are one, in the simulator, coverage alone did
    # not tell them apart: tests/e2e/test_held_object.py.)
    assert best["kneeling"] > 0.95
    assert best["kneeling_with_object"] < 0.9


def test_a_figure_not_as_tall_as_its_model_is_rejected(models):
    """Scoring is blind to scale; with the camera's floor geometry the figure's height in
    metres must agree with the model's."""
    camera = GroundCamera.from_fov(
        width=320, height_px=240, hfov=np.radians(60), height=1.0, tilt=np.radians(5)
    )
    u, feet, h = place_on_floor(camera, forward=4.0, left=0.0, stature=1.75)
    frame, _ = scene([ScenePerson(USERS["user1"], "standing", u, feet, h, label="user1")], seed=2)
    standing = next(m for m in models if (m.user, m.posture) == ("user1", "standing"))
    as_tall = dataclasses.replace(standing, figure_height=1.72)
    shorter = dataclasses.replace(standing, figure_height=1.3)
    assert [d.posture for d in PostureDetector([as_tall]).detect(frame, camera)] == ["standing"]
    assert PostureDetector([shorter]).detect(frame, camera) == []
    assert len(PostureDetector([shorter]).detect(frame)) == 1  # no camera, no check
    assert len(PostureDetector([shorter], height_tolerance=None).detect(frame, camera)) == 1


def test_a_wall_above_the_head_in_a_lower_color_is_not_the_figure(models):
    """A light wall in the color of the shoes, right above the head, continues the figure's
    run up the column (the simulator's user2 before the office wall); the figure starts
    where the colors of its upper half do."""
    target = person("user1", "standing", 160)
    frame, boxes = scene([target], seed=6)
    _, y0, _, y1 = boxes[0]
    trousers = USERS["user1"].trousers
    frame[max(0, y0 - 25) : y0, 140:181] = trousers  # touching the top of the head
    standing = [m for m in models if (m.user, m.posture) == ("user1", "standing")]
    found = PostureDetector(standing).detect(frame)
    assert [d.posture for d in found] == ["standing"]
    assert abs(found[0].box[1] - y0) <= 0.1 * (y1 - y0)
    assert abs(found[0].feet_row - y1) <= 6


def test_a_face_in_no_trained_color_does_not_cut_the_figure_in_two(models):
    """A face whose skin the model does not know leaves the column empty between hair and
    shirt; the run below alone is too short for the figure.  Joined to the hair above, the
    figure is whole again."""
    pale = dataclasses.replace(USERS["user1"], skin=(90, 160, 90))
    frame, boxes = scene([ScenePerson(pale, "arms_up", 160, 225, 110, label="user1")], seed=7)
    arms_up = [m for m in models if (m.user, m.posture) == ("user1", "arms_up")]
    _, y0, _, y1 = boxes[0]
    found = PostureDetector(arms_up).detect(frame)
    assert [d.posture for d in found] == ["arms_up"]
    assert abs(found[0].box[1] - y0) <= 0.1 * (y1 - y0)
    assert abs(found[0].feet_row - y1) <= 6
    assert PostureDetector(arms_up, gap_share=0.0).detect(frame) == []


def test_figure_runs_close_short_gaps_and_keep_their_ends(detector):
    """Rows 5-9 and 13-19 in the figure's colors: a 3-row gap is closed (max_gap), and the
    run ends where the figure does, not a row lower."""
    presence = np.zeros((40, 2, 3), np.float32)
    presence[5:10, 0] = 1.0
    presence[13:20, 0] = 1.0
    presence[5:10, 1] = 1.0
    presence[14:20, 1] = 1.0  # a 4-row gap stays open: the longer run is kept
    runs, owner = detector.figure_runs(presence)
    assert runs[:2].tolist() == [[5, 20], [14, 20]]
    assert owner[:2].tolist() == [0, 1]


@pytest.mark.parametrize("shade", [0.92, 1.08])
@pytest.mark.parametrize("posture", POSTURES)
def test_a_figure_a_little_darker_or_lighter_than_trained_is_recognised(models, shade, posture):
    """The same user turned a little from or toward the light: every color of the figure
    scaled by 8 %, several trained sigmas away.  The tables' shading spread keeps it; without
    it the figure is not seen."""
    style = USERS["user1"]
    lit = {
        part: tuple(round(v * shade) for v in getattr(style, part))
        for part in ("hair", "skin", "shirt", "trousers", "shoes")
    }
    figure = ScenePerson(dataclasses.replace(style, **lit), posture, 160, 225, 110, label="user1")
    frame, _ = scene([figure], seed=11)
    found = PostureDetector(models).detect(frame)
    assert [(d.user, d.posture) for d in found] == [("user1", posture)]
    assert abs(found[0].column - 160) <= 5
    assert PostureDetector(models, shading=0.0).detect(frame) == []


@pytest.mark.parametrize("repeat", [1, 3])  # 240 rows: float32 sums; 720: integer sums
def test_column_sums_are_the_exact_sums_of_the_tables(models, repeat):
    frame, _ = scene([person("user1", "standing", 120), person("user3", "arms_up", 220)])
    frame = np.concatenate([frame] * repeat)
    detector = PostureDetector(models[:3], smooth=1)
    idx = color_index(frame)
    want = np.stack([lut.color[idx].sum(axis=0, dtype=np.uint64) for lut in detector.luts], 1)
    got = detector.column_profiles(idx)
    assert got.shape == (frame.shape[1], 3)
    assert np.array_equal(got, (want.astype(np.float32) * np.float32(1 / COLOR_MAX)))


def test_region_extents_in_an_image_narrower_than_the_column(models):
    """A frame 12 pixels wide: the column is the whole width, and each region's rows are
    still found."""
    frame, boxes = scene([person("user1", "standing", 160)])
    strip = np.ascontiguousarray(frame[:, 154:166])
    found = PostureDetector(models).detect(strip)
    assert [(d.user, d.posture) for d in found] == [("user1", "standing")]
    _, y0, _, y1 = boxes[0]
    extents = [r for r in found[0].regions if r is not None]
    assert extents and all(y0 - 3 <= a < b <= y1 + 3 for a, b in extents)


def _closed_runs_by_opencv(column: np.ndarray, gap: int) -> list[tuple[int, int]]:
    """The runs of one column after a closing done with OpenCV, anchors mirrored and the
    outside 0 (the detector's former implementation)."""
    img = column.astype(np.uint8)[:, None]
    if gap:
        kernel = np.ones((gap + 1, 1), np.uint8)
        a = (gap + 1) // 2
        img = cv2.dilate(img, kernel, anchor=(0, a), borderType=cv2.BORDER_CONSTANT, borderValue=0)
        img = cv2.erode(img, kernel, anchor=(0, gap - a), borderType=cv2.BORDER_CONSTANT,
                        borderValue=0)  # fmt: skip
    padded = np.concatenate([[0], img[:, 0].astype(int), [0]])
    d = np.diff(padded)
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist(), strict=True))


@pytest.mark.parametrize("gap", [0, 1, 3, 4])
def test_figure_runs_are_the_longest_run_of_the_closed_column(models, gap):
    """On random columns, each candidate's run is the longest (lowest of equal ones) run of
    the column closed by a (gap + 1)-row kernel, borders included, trimmed to its rows in
    the figure's colors (here every color is of both halves)."""
    detector = PostureDetector(models[:1], max_gap=gap, gap_share=0.0)
    rng = np.random.default_rng(gap)
    for _ in range(200):
        h, n = int(rng.integers(1, 40)), int(rng.integers(1, 6))
        presence = np.repeat(rng.random((h, n, 1)) < rng.random(), 3, axis=2)
        presence = presence.astype(np.float32)
        runs, owner = detector.figure_runs(presence)
        assert owner.tolist() == list(range(n))
        for c in range(n):
            closed = _closed_runs_by_opencv(presence[:, c, 0] > 0, gap)
            want = max(closed, key=lambda r: (r[1] - r[0], r[0]), default=(0, 0))
            rows = np.flatnonzero(presence[want[0] : want[1], c, 0] > 0) + want[0]
            if rows.size:
                want = (int(rows[0]), int(rows[-1]) + 1)
            assert tuple(runs[c]) == want


@pytest.mark.parametrize(
    ("shape", "axis", "dtype"),
    [
        ((240, 7, 16), -1, None),  # the run step's 16-pixel rows
        ((5, 3, 16, 8), 2, np.uint16),  # the region extents' column samples, widened
        ((4, 2, 1, 3), 2, np.uint16),  # nothing to add
        ((3, 11), -1, None),  # an odd length: the leftover is added in
    ],
)
def test_the_halving_sum_is_numpys_sum(shape, axis, dtype):
    from bnet.perception.detector import _sum_by_halving

    kind = np.uint8 if dtype else np.uint32
    a = np.random.default_rng(7).integers(0, 200, size=shape, dtype=kind)
    got = _sum_by_halving(a, axis=axis, dtype=dtype)
    want = a.sum(axis=axis, dtype=dtype or a.dtype)
    assert got.dtype == want.dtype and np.array_equal(got, want)

"""A small renderer of synthetic people for tests and benchmarks (not used by detection).

A figure is a stack of flat-colored shapes in the paper's vertical order (hair, skin, shirt,
trousers, shoes) drawn with OpenCV in one of four postures.  Geometry is given in units of the
person's standing height `h` in pixels; `feet_y` is the image row of the floor contact and `x`
the column of the body's axis.  Frames get per-pixel Gaussian noise so that color models have
real spread.  Ground truth (box, posture, user) is returned beside every frame.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import cv2
import numpy as np

from .geometry import GroundCamera

if TYPE_CHECKING:
    from .evaluation import LabelledFrame

RGB = tuple[int, int, int]

POSTURES = ("standing", "arms_up", "kneeling", "kneeling_with_object")


@dataclass(frozen=True)
class PersonStyle:
    """Colors of one synthetic person (RGB)."""

    hair: RGB
    skin: RGB
    shirt: RGB
    trousers: RGB
    shoes: RGB
    carried: RGB = (230, 200, 40)
    # Half the width of the carried object, in units of the person's height: wider than the
    # torso (0.13) by default; narrower, the object changes the figure's colors only.
    carried_half_width: float = 0.17


#: Five users with distinct shirts (as in Table II) and two unknown people.
USERS: dict[str, PersonStyle] = {
    # hair, skin, shirt, trousers, shoes
    "user1": PersonStyle((40, 25, 15), (224, 172, 140), (200, 30, 30), (40, 50, 110), (30, 30, 30)),
    "user2": PersonStyle((90, 60, 30), (200, 150, 120), (240, 140, 20), (70, 70, 70), (90, 50, 20)),
    "user3": PersonStyle((20, 20, 20), (160, 110, 80), (30, 70, 200), (150, 130, 90), (20, 20, 20)),
    "user4": PersonStyle(
        (200, 170, 90), (230, 190, 160), (120, 40, 150), (20, 20, 30), (120, 80, 40)
    ),
    "user5": PersonStyle(
        (60, 40, 20), (110, 75, 50), (240, 240, 240), (30, 90, 60), (200, 200, 200)
    ),
}
UNKNOWN: dict[str, PersonStyle] = {
    "stranger_black": PersonStyle(
        (30, 30, 30), (220, 180, 150), (25, 25, 28), (120, 120, 125), (60, 40, 30)
    ),
    "stranger_green": PersonStyle(
        (120, 80, 40), (180, 130, 100), (40, 160, 60), (190, 180, 150), (50, 50, 50)
    ),
}


@dataclass(frozen=True)
class ScenePerson:
    """One person to draw.

    Attributes:
        style: colors.
        posture: one of `POSTURES`.
        x: column of the body axis.
        feet_y: row of the floor contact.
        height: standing height in pixels.
        phase: animation phase in radians (arm swing, sway).
        label: ground-truth user name (None for an unknown person).
    """

    style: PersonStyle
    posture: str
    x: float
    feet_y: float
    height: float
    phase: float = 0.0
    label: str | None = None


def _pt(x: float, feet: float, h: float, dx: float, up: float) -> tuple[int, int]:
    return round(x + dx * h), round(feet - up * h)


def _rect(
    img: np.ndarray,
    x: float,
    feet: float,
    h: float,
    x0: float,
    x1: float,
    u0: float,
    u1: float,
    color: tuple[int, int, int],
) -> None:
    cv2.rectangle(img, _pt(x, feet, h, x0, u1), _pt(x, feet, h, x1, u0), color, thickness=-1)


def draw_person(img: np.ndarray, p: ScenePerson) -> tuple[int, int, int, int]:
    """Draw `p` into `img` in place.

    Args:
        img: (H, W, 3) uint8 RGB canvas.
        p: the person.
    Returns:
        Bounding box (x0, y0, x1, y1), pixels, x1/y1 exclusive, clipped to the image.
    """
    if p.posture not in POSTURES:
        raise ValueError(f"unknown synthetic posture {p.posture!r}; use one of {POSTURES}")
    s, x, f, h = p.style, p.x, p.feet_y, p.height
    sway = 0.015 * np.sin(p.phase)
    kneel = p.posture.startswith("kneeling")
    hip = 0.27 if kneel else 0.52  # height of the hips above the floor, fraction of h
    lift = hip - 0.52  # everything above the hips moves down when kneeling
    sh = 0.82 + lift  # shoulder height
    x_t = x + sway * h  # the torso sways a little
    # legs
    if kneel:
        _rect(img, x, f, h, -0.11, -0.01, 0.0, hip, s.trousers)
        _rect(img, x, f, h, 0.01, 0.11, 0.0, hip, s.trousers)
        _rect(img, x, f, h, 0.08, 0.24, 0.0, 0.07, s.trousers)  # shin folded back
        _rect(img, x, f, h, 0.24, 0.31, 0.0, 0.06, s.shoes)
    else:
        stride = 0.02 * np.sin(p.phase)
        _rect(img, x, f, h, -0.11 + stride, -0.01 + stride, 0.05, hip, s.trousers)
        _rect(img, x, f, h, 0.01 - stride, 0.11 - stride, 0.05, hip, s.trousers)
        _rect(img, x, f, h, -0.13 + stride, -0.01 + stride, 0.0, 0.05, s.shoes)
        _rect(img, x, f, h, 0.01 - stride, 0.13 - stride, 0.0, 0.05, s.shoes)
    # torso and neck
    _rect(img, x_t, f, h, -0.13, 0.13, hip - 0.02, sh, s.shirt)
    _rect(img, x_t, f, h, -0.03, 0.03, sh, sh + 0.03, s.skin)
    # arms
    swing = 0.01 * np.sin(p.phase + 1.0)
    if p.posture == "arms_up":
        for side in (-1, 1):
            a0, a1 = sorted((side * 0.13, side * 0.2))
            _rect(img, x_t, f, h, a0 + side * swing, a1 + side * swing, sh - 0.06, 1.05, s.shirt)
            _rect(img, x_t, f, h, a0 + side * swing, a1 + side * swing, 1.05, 1.12, s.skin)
    elif p.posture == "kneeling_with_object":
        for side in (-1, 1):
            a0, a1 = sorted((side * 0.13, side * 0.2))
            _rect(img, x_t, f, h, a0, a1, sh - 0.2, sh, s.shirt)
        half = s.carried_half_width
        _rect(img, x_t, f, h, -half, half, sh - 0.42, sh - 0.2, s.carried)
    else:
        for side in (-1, 1):
            a0, a1 = sorted((side * 0.13, side * 0.19))
            _rect(img, x_t, f, h, a0 + swing, a1 + swing, sh - 0.32, sh, s.shirt)
            _rect(img, x_t, f, h, a0 + swing, a1 + swing, sh - 0.38, sh - 0.32, s.skin)
    # head: skin face, hair on the upper half
    cy = sh + 0.03 + 0.065
    centre = _pt(x_t, f, h, 0.0, cy)
    axes = (max(1, round(0.055 * h)), max(1, round(0.065 * h)))
    cv2.ellipse(img, centre, axes, 0, 0, 360, s.skin, thickness=-1)
    cv2.ellipse(img, centre, axes, 0, 180, 360, s.hair, thickness=-1)
    cv2.rectangle(
        img,
        _pt(x_t, f, h, -0.055, cy + 0.065),
        _pt(x_t, f, h, 0.055, cy + 0.02),
        s.hair,
        thickness=-1,
    )
    top = 1.12 if p.posture == "arms_up" else cy + 0.065
    x0, x1 = (-0.2, 0.2) if not kneel else (-0.2, 0.31)
    H, W = img.shape[:2]
    bx0, by0 = _pt(x, f, h, x0, top)
    bx1, by1 = _pt(x, f, h, x1, 0.0)
    return max(0, bx0), max(0, by0), min(W, bx1 + 1), min(H, by1 + 1)


def make_background(width: int = 320, height: int = 240, *, seed: int = 0) -> np.ndarray:
    """A muted office-like background: wall, floor and a few dull rectangles.

    Returns:
        (height, width, 3) uint8 RGB.
    """
    rng = np.random.default_rng(seed)
    img = np.empty((height, width, 3), np.uint8)
    horizon = height // 2
    img[:horizon] = (185, 180, 165)
    img[horizon:] = (125, 115, 100)
    for _ in range(5):
        w, h = (
            int(rng.integers(width // 10, width // 4)),
            int(rng.integers(height // 10, height // 4)),
        )
        x0, y0 = rng.integers(0, width - w), rng.integers(0, max(1, horizon - h))
        grey = int(rng.integers(120, 210))
        tint = rng.integers(-15, 16, size=3)
        color = tuple(int(np.clip(grey + t, 0, 255)) for t in tint)
        cv2.rectangle(img, (int(x0), int(y0)), (int(x0 + w), int(y0 + h)), color, -1)
    return cv2.GaussianBlur(img, (5, 5), 0)


def add_noise(img: np.ndarray, *, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """`img` plus per-pixel Gaussian noise of `sigma` levels, as uint8."""
    if sigma <= 0:
        return img.copy()
    noisy = img.astype(np.int16) + rng.normal(0.0, sigma, img.shape).astype(np.int16)
    return np.clip(noisy, 0, 255).astype(np.uint8)


def render(
    background: np.ndarray,
    people: list[ScenePerson],
    *,
    noise: float = 4.0,
    rng: np.random.Generator | None = None,
) -> tuple[np.ndarray, list[tuple[int, int, int, int]]]:
    """Draw people (farthest first) over a copy of the background and add noise.

    Returns:
        ((H, W, 3) uint8 RGB frame, box of every person in the order given).
    """
    rng = np.random.default_rng(0) if rng is None else rng
    img = background.copy()
    boxes: list[tuple[int, int, int, int]] = [(0, 0, 0, 0)] * len(people)
    for i in sorted(range(len(people)), key=lambda k: people[k].feet_y):
        boxes[i] = draw_person(img, people[i])
    return add_noise(img, sigma=noise, rng=rng), boxes


def training_stream(
    style: PersonStyle,
    posture: str,
    *,
    n_frames: int,
    width: int = 320,
    height: int = 240,
    person_height: float = 110.0,
    empty_frames: int = 15,
    seed: int = 0,
    noise: float = 4.0,
    fps: float = 30.0,
) -> Iterator[np.ndarray]:
    """Frames from a stationary camera: an empty room, then one person walking to and fro.

    The person moves freely: the axis sweeps across the middle of the image, the distance
    (height in pixels) breathes by +-8% and the limbs swing.

    Yields:
        (height, width, 3) uint8 RGB frames, `empty_frames` of them without the person.
    """
    rng = np.random.default_rng(seed)
    bg = make_background(width, height, seed=seed)
    for i in range(n_frames):
        if i < empty_frames:
            yield add_noise(bg, sigma=noise, rng=rng)
            continue
        t = (i - empty_frames) / fps
        x = width / 2 + 0.3 * width * np.sin(0.6 * t)
        h = person_height * (1 + 0.08 * np.sin(0.37 * t))
        feet = height - 12 - 6 * np.sin(0.37 * t)
        person = ScenePerson(style, posture, x, feet, h, phase=4 * t)
        frame, _ = render(bg, [person], noise=noise, rng=rng)
        yield frame


def place_on_floor(
    camera: GroundCamera, *, forward: float, left: float, stature: float = 1.75
) -> tuple[float, float, float]:
    """Image column of the axis, row of the feet and standing height in pixels of a person
    of `stature` metres standing on the floor at (forward, left) metres from the camera."""
    u, v = camera.project(forward, left, 0.0)
    _, v_top = camera.project(forward, left, stature)
    return u, v, v - v_top


@dataclass(frozen=True)
class Actor:
    """A person in a scripted evaluation stream.

    Attributes:
        person: stable key.
        style: colors.
        user: trained user name, or None for an unknown person.
        postures: postures shown in turn, each for `hold` frames, cycling.
        hold: frames per posture.
        forward: mean distance ahead of the camera in metres.
        left: mean lateral offset in metres (positive left).
        sway: amplitude in metres of the lateral walk.
        period: frames per walk cycle.
        stature: standing height in metres.
    """

    person: str
    style: PersonStyle
    user: str | None
    postures: tuple[str, ...]
    hold: int = 60
    forward: float = 3.5
    left: float = 0.0
    sway: float = 0.6
    period: float = 120.0
    stature: float = 1.75


def scripted_stream(
    camera: GroundCamera,
    actors: list[Actor],
    *,
    frames: int,
    seed: int = 0,
    noise: float = 4.0,
) -> Iterator[LabelledFrame]:
    """Labelled frames of actors walking on the floor in front of `camera`.

    Yields:
        `evaluation.LabelledFrame`s with the true user, posture, box and floor distance.
    """
    from .evaluation import LabelledFrame, TruthPerson

    rng = np.random.default_rng(seed)
    bg = make_background(camera.width, camera.height_px, seed=seed)
    for i in range(frames):
        people, keys = [], []
        for a in actors:
            posture = a.postures[(i // a.hold) % len(a.postures)]
            left = a.left + a.sway * np.sin(2 * np.pi * i / a.period)
            u, v, h = place_on_floor(camera, forward=a.forward, left=left, stature=a.stature)
            people.append(ScenePerson(a.style, posture, u, v, h, phase=0.3 * i, label=a.user))
            keys.append((a, float(np.hypot(a.forward, left))))
        frame, boxes = render(bg, people, noise=noise, rng=rng)
        truth = tuple(
            TruthPerson(a.person, a.user, p.posture, box, dist)
            for (a, dist), p, box in zip(keys, people, boxes, strict=True)
        )
        yield LabelledFrame(frame, truth)

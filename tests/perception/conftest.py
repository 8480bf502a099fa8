"""Shared fixtures: posture models trained once per session on synthetic footage."""

from __future__ import annotations

import pytest

from bnet.perception.synthetic import POSTURES, USERS, training_stream
from bnet.perception.training import train_posture

FPS = 10.0


def train(user: str, posture: str, *, seed: int = 0):
    """Train one model from a synthetic stream of `user` walking in `posture`."""
    frames = training_stream(
        USERS[user], posture, n_frames=int(30 * FPS), fps=FPS, empty_frames=5, seed=seed
    )
    return train_posture(frames, user=user, posture=posture, fps=FPS)


@pytest.fixture(scope="session")
def models():
    """Models of user1 and user3 in all four synthetic postures."""
    return [
        train(u, p, seed=i)
        for i, (u, p) in enumerate((u, p) for u in ("user1", "user3") for p in POSTURES)
    ]


@pytest.fixture(scope="session")
def model(models):
    """One model: user1 standing."""
    return models[0]

"""Color model: Gaussian mixtures per band and merging of adjacent bands into 1-6 regions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bnet.perception.color import (
    N_BANDS,
    bhattacharyya_distance,
    fit_mixture,
    merge_bands,
    mixture_density,
)
from bnet.perception.images import N_COLORS, color_index


def histogram(points: np.ndarray) -> np.ndarray:
    """Counts of quantised colors of (N, 3) uint8 points."""
    return np.bincount(color_index(points[None]).ravel(), minlength=N_COLORS)


def sample(rng, mean, sigma, n):
    return np.clip(rng.normal(mean, sigma, (n, 3)), 0, 255).astype(np.uint8)


def test_mixture_recovers_two_colors():
    rng = np.random.default_rng(0)
    pts = np.vstack([sample(rng, (200, 40, 40), 6, 3000), sample(rng, (30, 60, 160), 6, 1000)])
    mix = fit_mixture(histogram(pts), max_components=3)
    truth = np.array([(200, 40, 40), (30, 60, 160)], float)
    used = mix.weights > 0
    nearest = np.argmin(((mix.means[used, None] - truth[None]) ** 2).sum(axis=2), axis=1)
    for k, share in ((0, 0.75), (1, 0.25)):
        w = mix.weights[used][nearest == k]
        assert w.sum() == pytest.approx(share, abs=0.03)
        mean = (w[:, None] * mix.means[used][nearest == k]).sum(axis=0) / w.sum()
        assert np.abs(mean - truth[k]).max() < 4
    dens = mixture_density(np.array([[200.0, 40, 40], [100.0, 200, 100]]), mix)
    assert dens[0] > 1e3 * dens[1]


def test_empty_histogram_gives_an_empty_mixture():
    mix = fit_mixture(np.zeros(N_COLORS))
    assert not mix.weights.any()


def test_bhattacharyya_distance_extremes():
    a = np.zeros(10)
    a[:3] = 1
    b = np.zeros(10)
    b[5:] = 1
    assert bhattacharyya_distance(a, 2 * a) == pytest.approx(0.0, abs=1e-7)
    assert bhattacharyya_distance(a, b) == pytest.approx(1.0)


def striped(colors: list[tuple[int, int, int]], seed: int = 0) -> np.ndarray:
    """Band histograms of a figure made of equal stripes of the given colors."""
    rng = np.random.default_rng(seed)
    hists = np.zeros((N_BANDS, N_COLORS), np.int64)
    for b in range(N_BANDS):
        color = colors[b * len(colors) // N_BANDS]
        hists[b] = histogram(sample(rng, color, 4, 300))
    return hists


PALETTE = [
    (230, 30, 30),
    (30, 230, 30),
    (30, 30, 230),
    (230, 230, 30),
    (30, 230, 230),
    (230, 30, 230),
    (120, 120, 120),
    (250, 250, 250),
]


@pytest.mark.parametrize("n", [1, 2, 4, 5, 6])
def test_distinct_stripes_become_one_region_each(n):
    region = merge_bands(striped(PALETTE[:n]))
    assert region.max() + 1 == n
    assert np.all(np.diff(region) >= 0)


def test_more_than_six_colors_are_forced_down_to_six():
    region = merge_bands(striped(PALETTE))
    assert region.max() + 1 == 6


@settings(max_examples=25, deadline=None)
@given(st.lists(st.integers(0, len(PALETTE) - 1), min_size=1, max_size=32), st.integers(0, 99))
def test_merging_always_ends_with_one_to_six_contiguous_regions(choice, seed):
    hists = striped([PALETTE[i] for i in choice], seed=seed)
    hists[np.random.default_rng(seed).integers(0, N_BANDS)] = 0  # an empty band
    region = merge_bands(hists)
    assert region[0] == 0
    assert 1 <= region.max() + 1 <= 6
    assert set(np.diff(region).tolist()) <= {0, 1}

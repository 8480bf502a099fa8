"""The compiled lookup table agrees with eq. 6 evaluated directly."""

from __future__ import annotations

import numpy as np
import pytest

from bnet.perception.color import centres, gaussian_density
from bnet.perception.images import N_COLORS, color_index
from bnet.perception.lut import COLOR_MAX, REGION_MAX, compile_lut


def expected(p: np.ndarray, reference: float, *, saturation=0.5, floor=0.01) -> np.ndarray:
    rel = np.minimum(1.0, p / (saturation * reference))
    return np.where(rel < floor, 0.0, rel)


def test_table_size_is_the_papers_262_kilobytes(model):
    lut = compile_lut(model)
    assert lut.color.shape == (N_COLORS,) and lut.color.dtype == np.uint16
    assert lut.regions.shape == (N_COLORS, 6) and lut.regions.dtype == np.uint8
    assert lut.nbytes == 32768 * 8 == 262_144


def test_color_and_region_entries_match_eq6(model):
    lut = compile_lut(model)
    rng = np.random.default_rng(0)
    # random cells plus the cells of every Gaussian mean, where the values are large
    means = model.band_means[model.band_weights > 0].astype(np.uint8)
    cells = np.concatenate([rng.integers(0, N_COLORS, 3000), color_index(means[None])[0]])
    rgb = centres()[cells]
    p = model.color_probability(rgb)
    want = expected(p, model.color_reference)
    assert np.abs(lut.color[cells] / COLOR_MAX - want).max() <= 0.5 / COLOR_MAX + 1e-9
    assert (lut.color[cells] == COLOR_MAX).any()  # the model's own colors saturate
    pr = model.region_probabilities(rgb)
    for r in range(model.n_regions):
        want_r = expected(pr[:, r], model.region_reference[r])
        assert np.abs(lut.regions[cells, r] / REGION_MAX - want_r).max() <= 0.5 / REGION_MAX + 1e-9
    assert not lut.regions[:, model.n_regions :].any()


def test_eq6_direct_is_the_band_average(model):
    rgb = np.array([[200.0, 30.0, 30.0], [10.0, 250.0, 10.0]])
    dens = np.zeros((2, 32))
    for b in range(32):
        w, mu, sd = model.band_weights[b], model.band_means[b], model.band_sigmas[b]
        for k in np.flatnonzero(w):
            z = ((rgb - mu[k]) / sd[k]) ** 2
            dens[:, b] += w[k] * np.exp(-0.5 * z.sum(axis=1)) / np.prod(np.sqrt(2 * np.pi) * sd[k])
    assert model.color_probability(rgb) == pytest.approx(dens.mean(axis=1), rel=1e-9)
    assert dens[0].mean() > 0 and model.color_probability(rgb)[1] < 1e-3 * dens[0].mean()


def test_one_lookup_per_pixel(model):
    lut = compile_lut(model)
    rng = np.random.default_rng(1)
    frame = rng.integers(0, 256, (12, 9, 3), dtype=np.uint8)
    frame[3:6] = (200, 30, 30)  # the shirt of user1
    got = lut.color[color_index(frame)]
    cells = ((frame >> 3).astype(int) * [1024, 32, 1]).sum(axis=2)
    p = model.color_probability(centres()[cells.ravel()]).reshape(cells.shape)
    want = np.rint(expected(p, model.color_reference) * COLOR_MAX)
    assert np.array_equal(got, want.astype(np.uint16))
    assert (got[3:6] > 0).all()


def test_shading_spreads_each_color_along_its_own_brightness():
    """A surface 7 % darker or lighter than trained (turned a little from the light) keeps
    most of its probability with shading; a color of another hue as far away gains nothing;
    the trained color itself keeps its peak."""
    mean = np.array([[170.0, 130.0, 94.0]])  # the simulator's lit skin
    sigma = np.full((1, 3), 5.5)
    darker, lighter = 0.93 * mean, 1.07 * mean
    step = np.linalg.norm(darker - mean)
    across = np.cross(mean[0], [0.0, 0.0, 1.0])  # perpendicular to the mean: another hue
    other_hue = mean + step * across / np.linalg.norm(across)
    points = np.concatenate([mean, darker, lighter, other_hue])
    plain = gaussian_density(points, mean, sigma)[:, 0]
    shaded = gaussian_density(points, mean, sigma, shading=0.05)[:, 0]
    assert shaded[0] == pytest.approx(plain[0], rel=1e-12)
    assert (plain[1:3] < 0.02 * plain[0]).all()
    assert (shaded[1:3] > 0.3 * shaded[0]).all()
    assert shaded[3] == pytest.approx(plain[3], rel=1e-9)
    assert np.array_equal(gaussian_density(points, mean, sigma, shading=0.0), plain[:, None])


def test_shaded_table_matches_shaded_eq6(model):
    lut = compile_lut(model, shading=0.05)
    rng = np.random.default_rng(2)
    means = model.band_means[model.band_weights > 0]
    cells = np.concatenate(
        [rng.integers(0, N_COLORS, 3000), color_index((0.93 * means).astype(np.uint8)[None])[0]]
    )
    rgb = centres()[cells]
    want = expected(model.color_probability(rgb, shading=0.05), model.color_reference)
    assert np.abs(lut.color[cells] / COLOR_MAX - want).max() <= 0.5 / COLOR_MAX + 1e-9
    pr = model.region_probabilities(rgb, shading=0.05)
    for r in range(model.n_regions):
        want_r = expected(pr[:, r], model.region_reference[r])
        assert np.abs(lut.regions[cells, r] / REGION_MAX - want_r).max() <= 0.5 / REGION_MAX + 1e-9
    # Darker shades of the model's colors are in the shaded table, not in the plain one.
    darker = cells[3000:]
    assert lut.color[darker].mean() > 2 * compile_lut(model).color[darker].mean()

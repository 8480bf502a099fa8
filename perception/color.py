"""Color model (paper section V.C.2): 32 horizontal bands, a Gaussian mixture per band, and
adjacent bands merged into 1 to 6 color regions.

Training accumulates, for every band, a histogram of the band's pixels over the 32 x 32 x 32
quantised RGB cells.  At the end each band histogram is fitted with a mixture of up to
`max_components` diagonal Gaussians by weighted EM over the cell centres, and adjacent bands
are merged greedily, most similar pair first, using the Bhattacharyya distance between their
(merged) histograms:

    BC(p, q) = sum_c sqrt(p_c q_c),   D(p, q) = sqrt(1 - BC(p, q))   (0: identical, 1: disjoint)

Merging continues while more than `max_regions` (6) regions remain, and after that while the
closest adjacent pair is nearer than `merge_distance`; it never goes below one region.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .images import N_COLORS, cell_centres

#: Number of horizontal bands.
N_BANDS = 32
#: Most color regions a model may have.
MAX_REGIONS = 6
#: Variance added to every Gaussian for the 8-level quantisation of the histogram cells.
_QUANT_VAR = 8.0**2 / 12.0

_CENTRES: np.ndarray | None = None


def centres() -> np.ndarray:
    """(32768, 3) float64 RGB cell centres, computed once."""
    global _CENTRES
    if _CENTRES is None:
        _CENTRES = cell_centres()
    return _CENTRES


@dataclass(frozen=True)
class Mixture:
    """A mixture of diagonal Gaussians in RGB.

    Attributes:
        weights: (K,) float64, summing to 1 (all zero for an empty band).
        means: (K, 3) float64 RGB means.
        sigmas: (K, 3) float64 standard deviations.
    """

    weights: np.ndarray
    means: np.ndarray
    sigmas: np.ndarray


def gaussian_density(
    x: np.ndarray, means: np.ndarray, sigmas: np.ndarray, *, shading: float = 0.0
) -> np.ndarray:
    """The diagonal Gaussian densities of eq. 6 for every point and component.

    With `shading` > 0 each Gaussian is also spread along its own mean's direction in RGB,
    by a standard deviation of `shading` times the mean (covariance diag(sigma^2) +
    shading^2 mean mean^T), and keeps its peak value: the same surface a little more or less
    lit (shading scales a surface's RGB) stays as likely as at the trained shade, while a
    color of another hue does not gain.  The squared distance comes from the
    Sherman-Morrison inverse, d^2 = |z|^2 - (z . v)^2 / (1 + |v|^2) with z = (x - mean) / sigma
    and v = shading * mean / sigma.  `shading` = 0 is eq. 6 as written.

    Args:
        x: (N, 3) RGB points.
        means: (K, 3).
        sigmas: (K, 3).
        shading: relative standard deviation of the brightness (0: none).
    Returns:
        (N, K) float64 densities.
    """
    z = (x[:, None, :] - means[None]) / sigmas[None]
    norm = np.prod(np.sqrt(2.0 * np.pi) * sigmas, axis=1)
    d2 = np.sum(z * z, axis=2)
    if shading > 0:
        v = shading * means / sigmas  # (K, 3)
        d2 -= np.einsum("nkc,kc->nk", z, v) ** 2 / (1.0 + np.sum(v * v, axis=1))[None]
    return np.exp(-0.5 * d2) / norm[None]


def mixture_density(x: np.ndarray, mix: Mixture) -> np.ndarray:
    """Density of a mixture at (N, 3) RGB points; returns (N,) float64."""
    if not np.any(mix.weights > 0):
        return np.zeros(len(x))
    used = mix.weights > 0
    return gaussian_density(x, mix.means[used], mix.sigmas[used]) @ mix.weights[used]


def fit_mixture(
    hist: np.ndarray,
    *,
    max_components: int = 3,
    min_weight: float = 0.05,
    min_sigma: float = 5.0,
    iterations: int = 40,
) -> Mixture:
    """Fit a mixture of diagonal Gaussians to a color histogram by weighted EM.

    Initial means are chosen deterministically: the fullest cell, then repeatedly the cell
    with the largest count x squared distance to the chosen means.  Components lighter than
    `min_weight` are dropped and EM is rerun.

    Args:
        hist: (32768,) counts per quantised color.
        max_components: K, the most Gaussians kept.
        min_weight: lightest component kept.
        min_sigma: floor on each standard deviation, in intensity levels.
        iterations: EM iterations.
    Returns:
        A Mixture with arrays padded to `max_components` rows (unused rows have weight 0).
    """
    k_max = max_components
    weights = np.zeros(k_max)
    means = np.zeros((k_max, 3))
    sigmas = np.full((k_max, 3), min_sigma)
    nz = np.flatnonzero(hist)
    if nz.size == 0:
        return Mixture(weights, means, sigmas)
    x = centres()[nz]
    w = hist[nz].astype(np.float64)
    w /= w.sum()
    k = min(k_max, nz.size)
    chosen = [int(np.argmax(w))]
    d2 = np.sum((x - x[chosen[0]]) ** 2, axis=1)
    while len(chosen) < k:
        score = w * d2
        nxt = int(np.argmax(score))
        if score[nxt] <= 0:
            break
        chosen.append(nxt)
        d2 = np.minimum(d2, np.sum((x - x[nxt]) ** 2, axis=1))
    mu = x[chosen].copy()
    var = np.full_like(mu, 16.0**2)
    pi = np.full(len(chosen), 1.0 / len(chosen))
    for _ in range(2):
        for _ in range(iterations):
            dens = gaussian_density(x, mu, np.sqrt(var)) * pi[None]
            total = dens.sum(axis=1, keepdims=True)
            resp = dens / np.where(total > 0, total, 1.0)
            rw = resp * w[:, None]
            nk = rw.sum(axis=0)
            keep = nk > 1e-12
            rw, nk, mu = rw[:, keep], nk[keep], mu[keep]
            mu = (rw.T @ x) / nk[:, None]
            var = (rw.T @ (x * x)) / nk[:, None] - mu * mu
            var = np.maximum(var + _QUANT_VAR, min_sigma**2)
            pi = nk / nk.sum()
        keep = pi >= min_weight
        if keep.all():
            break
        mu, var, pi = mu[keep], var[keep], pi[keep] / pi[keep].sum()
    order = np.argsort(-pi)
    n = len(order)
    weights[:n] = pi[order]
    means[:n] = mu[order]
    sigmas[:n] = np.sqrt(var[order])
    return Mixture(weights, means, sigmas)


def bhattacharyya_distance(p: np.ndarray, q: np.ndarray) -> float:
    """D = sqrt(1 - sum sqrt(p q)) between two histograms (normalised here); 1 if one is empty."""
    sp, sq = float(p.sum()), float(q.sum())
    if sp <= 0 or sq <= 0:
        return 1.0
    bc = float(np.sum(np.sqrt(p * q))) / np.sqrt(sp * sq)
    return float(np.sqrt(max(0.0, 1.0 - min(1.0, bc))))


def merge_bands(
    hists: np.ndarray, *, max_regions: int = MAX_REGIONS, merge_distance: float = 0.35
) -> np.ndarray:
    """Group adjacent bands into 1 to `max_regions` color regions, most similar first.

    Empty bands (no training pixels) join their neighbour before anything else.

    Args:
        hists: (32, 32768) per-band color counts.
        max_regions: the most regions allowed (6 in the paper).
        merge_distance: after the count is at most `max_regions`, keep merging while the
            closest adjacent pair has a Bhattacharyya distance below this.
    Returns:
        (32,) int8, the region of every band, numbered 0.. from the top, non-decreasing.
    """
    n_bands = hists.shape[0]
    segments: list[list[int]] = [[b] for b in range(n_bands)]
    seg_hist = [hists[b].astype(np.float64) for b in range(n_bands)]

    def distance(i: int) -> float:
        a, b = seg_hist[i], seg_hist[i + 1]
        if a.sum() <= 0 or b.sum() <= 0:
            return -1.0  # an empty band merges first
        return bhattacharyya_distance(a, b)

    dists = [distance(i) for i in range(len(segments) - 1)]
    while len(segments) > 1:
        i = int(np.argmin(dists))
        if len(segments) <= max_regions and dists[i] >= merge_distance:
            break
        segments[i] = segments[i] + segments.pop(i + 1)
        seg_hist[i] = seg_hist[i] + seg_hist.pop(i + 1)
        dists.pop(i)
        if i < len(dists):
            dists[i] = distance(i)
        if i > 0:
            dists[i - 1] = distance(i - 1)
    region = np.zeros(n_bands, np.int8)
    for r, seg in enumerate(segments):
        region[seg] = r
    return region


@dataclass
class BandHistograms:
    """Per-band color histograms accumulated over training frames.

    Attributes:
        counts: (32, 32768) int64 counts of quantised colors per band.
    """

    counts: np.ndarray

    @classmethod
    def empty(cls) -> BandHistograms:
        """Histograms with no pixels."""
        return cls(np.zeros((N_BANDS, N_COLORS), np.int64))

    def add(self, bands: np.ndarray, colors: np.ndarray) -> None:
        """Add pixels.

        Args:
            bands: (N,) int band of each pixel, in [0, 32).
            colors: (N,) int 15-bit color index of each pixel.
        """
        flat = bands.astype(np.int64) * N_COLORS + colors.astype(np.int64)
        self.counts += np.bincount(flat, minlength=N_BANDS * N_COLORS).reshape(self.counts.shape)

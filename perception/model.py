"""A trained posture model: one user in one posture (shape map + color regions)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .color import MAX_REGIONS, N_BANDS, Mixture, gaussian_density


@dataclass(eq=False)
class PostureModel:
    """Shape and color model of one user in one posture (paper section V.C).

    Attributes:
        user: the user's name.
        posture: the posture's name.
        shape_map: (32, w) float32, p_shape per block (eq. 5); row j is band j.
        column_extent: (top, bottom) of the figure inside the detector's 16-pixel column, as
            fractions of the figure's full height (e.g. (0.2, 1.0) when the arms are up).
        band_weights: (32, K) float64 mixture weights per band (a row of zeros: empty band).
        band_means: (32, K, 3) float64 RGB means.
        band_sigmas: (32, K, 3) float64 RGB standard deviations.
        band_region: (32,) int8 color region of every band, 0 at the top, non-decreasing.
        color_reference: median p_color (eq. 6) over the training pixels; the compiled lookup
            table saturates there.
        region_reference: (6,) float64 median p_region over each region's own training pixels
            (0 for regions that do not exist).
        metadata: JSON-compatible facts about training (frames, fps, image size, ...).
        figure_height: the figure's height above the floor in metres (median over training
            frames, from the camera's floor geometry), or None when trained without one.
    """

    user: str
    posture: str
    shape_map: np.ndarray
    column_extent: tuple[float, float]
    band_weights: np.ndarray
    band_means: np.ndarray
    band_sigmas: np.ndarray
    band_region: np.ndarray
    color_reference: float
    region_reference: np.ndarray
    metadata: dict[str, Any] = field(default_factory=dict)
    figure_height: float | None = None

    @property
    def name(self) -> str:
        """`user/posture`."""
        return f"{self.user}/{self.posture}"

    @property
    def n_regions(self) -> int:
        """Number of color regions (1 to 6)."""
        return int(self.band_region.max()) + 1

    def region_bands(self, region: int) -> np.ndarray:
        """(n,) indices of the bands forming `region`."""
        return np.flatnonzero(self.band_region == region)

    def mixture(self, band: int) -> Mixture:
        """The Gaussian mixture of one band."""
        return Mixture(self.band_weights[band], self.band_means[band], self.band_sigmas[band])

    def band_densities(self, rgb: np.ndarray, *, shading: float = 0.0) -> np.ndarray:
        """Mixture density of every band at every point.

        Args:
            rgb: (N, 3) RGB values (any real dtype).
            shading: relative brightness spread of every component (see
                `color.gaussian_density`; 0: eq. 6 as written).
        Returns:
            (N, 32) float64.
        """
        x = np.asarray(rgb, np.float64)
        k = self.band_weights.shape[1]
        means = self.band_means.reshape(N_BANDS * k, 3)
        sigmas = self.band_sigmas.reshape(N_BANDS * k, 3)
        weights = self.band_weights.reshape(N_BANDS * k)
        used = np.flatnonzero(weights > 0)
        out = np.zeros((len(x), N_BANDS * k))
        out[:, used] = (
            gaussian_density(x, means[used], sigmas[used], shading=shading) * weights[used]
        )
        return out.reshape(len(x), N_BANDS, k).sum(axis=2)

    def color_probability(self, rgb: np.ndarray, *, shading: float = 0.0) -> np.ndarray:
        """p_color of eq. 6: the mean over all 32 bands of the band densities; (N,) float64."""
        return self.band_densities(rgb, shading=shading).mean(axis=1)

    def region_probabilities(self, rgb: np.ndarray, *, shading: float = 0.0) -> np.ndarray:
        """Eq. 6 restricted to each region's bands; (N, 6) float64, zero past `n_regions`."""
        dens = self.band_densities(rgb, shading=shading)
        out = np.zeros((len(dens), MAX_REGIONS))
        for r in range(self.n_regions):
            out[:, r] = dens[:, self.region_bands(r)].mean(axis=1)
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PostureModel):
            return NotImplemented
        arrays = (
            "shape_map",
            "band_weights",
            "band_means",
            "band_sigmas",
            "band_region",
            "region_reference",
        )
        return (
            self.user == other.user
            and self.posture == other.posture
            and tuple(self.column_extent) == tuple(other.column_extent)
            and self.color_reference == other.color_reference
            and self.metadata == other.metadata
            and self.figure_height == other.figure_height
            and all(
                getattr(self, a).dtype == getattr(other, a).dtype
                and np.array_equal(getattr(self, a), getattr(other, a))
                for a in arrays
            )
        )

    __hash__ = None  # type: ignore[assignment]

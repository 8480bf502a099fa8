"""Training one posture of one user from a stream of frames (paper section V.C).

`PostureTrainer` is fed frames one by one from a stationary camera.  The first
`warmup_frames` frames only teach the background model, with learning rate 1/t so that they
give the plain mean and variance of those frames (the scene should be empty or the person
moving); afterwards the largest foreground blob of every frame, if it looks like a
whole person (big enough, not cut by the image border), adds to the shape map and the band
histograms.

Convergence criterion: every `window` used frames (1 s of footage by default) the trainer
compares the shape map and band histograms with their state one window earlier.  The model
has converged when at least `min_seconds` (5 s) of person frames have been used and, over the
last window, no shape-map block changed by more than `shape_epsilon` and no band histogram
moved by more than `color_epsilon` in Bhattacharyya distance.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import cv2
import numpy as np

from .background import BackgroundSubtractor, Blob, GaussianBackground, largest_blob, learn
from .color import (
    MAX_REGIONS,
    N_BANDS,
    BandHistograms,
    bhattacharyya_distance,
    centres,
    fit_mixture,
    merge_bands,
)
from .errors import PerceptionError
from .geometry import GroundCamera
from .images import check_frame, color_index
from .model import PostureModel
from .shape import ShapeAccumulator


def weighted_median(values: np.ndarray, weights: np.ndarray) -> float:
    """Median of `values` (N,) where each value counts `weights` (N,) times."""
    order = np.argsort(values)
    cum = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cum, 0.5 * cum[-1])])


@dataclass
class PostureTrainer:
    """Builds a `PostureModel` from frames of one person in one posture.

    Attributes:
        user: the user's name.
        posture: the posture's name.
        fps: frame rate of the stream (frames per second), used for the time criteria.
        min_seconds: least footage of the person before convergence may be declared.
        window_seconds: footage between two convergence checks.
        warmup_frames: frames that only train the background; default 0.5 s worth.
        shape_epsilon: largest change of a shape-map block over a window at convergence.
        color_epsilon: largest Bhattacharyya change of a band histogram over a window.
        min_height: least blob height in pixels (the figure is cut into 32 bands).
        border: blobs touching this many pixels from the image edge are not used.
        max_components: Gaussians per band.
        min_sigma: floor on each Gaussian's standard deviation, in intensity levels.
        merge_distance: see `color.merge_bands`.
        background: the background model; by default a `GaussianBackground` that learns only
            pixels classified as background, so that a person who lingers in one place is not
            absorbed into the background (the paper's eqs. 2-3 update every pixel; pass
            `GaussianBackground()` for exactly that).  Any OpenCV background subtractor may be
            passed instead (its mask is taken as foreground where non-zero).
        frames_seen: frames fed so far (state, not an option).
        frames_used: frames whose blob was learned.
        shape_change: largest shape-map change over the last window (inf before two windows).
        color_change: largest band-histogram change over the last window.
    """

    user: str
    posture: str
    fps: float
    min_seconds: float = 5.0
    window_seconds: float = 1.0
    warmup_frames: int | None = None
    shape_epsilon: float = 0.05
    color_epsilon: float = 0.05
    min_height: int = 32
    border: int = 1
    max_components: int = 3
    min_sigma: float = 5.0
    merge_distance: float = 0.35
    background: BackgroundSubtractor = field(
        default_factory=lambda: GaussianBackground(selective=True)
    )
    frames_seen: int = field(default=0, init=False)
    frames_used: int = field(default=0, init=False)
    shape_change: float = field(default=float("inf"), init=False)
    color_change: float = field(default=float("inf"), init=False)
    _shape: ShapeAccumulator = field(default_factory=ShapeAccumulator, init=False, repr=False)
    _hists: BandHistograms = field(default_factory=BandHistograms.empty, init=False, repr=False)
    _snapshot: tuple[np.ndarray, np.ndarray] | None = field(default=None, init=False, repr=False)
    _image_size: tuple[int, int] | None = field(default=None, init=False, repr=False)
    _heights: list[int] = field(default_factory=list, init=False, repr=False)
    _metres: list[float] = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.user or not self.posture:
            raise PerceptionError("a posture model needs a user name and a posture name")
        if not self.fps > 0:
            raise PerceptionError(f"frame rate fps={self.fps} must be positive")
        if self.warmup_frames is None:
            self.warmup_frames = max(1, round(0.5 * self.fps))

    @property
    def window(self) -> int:
        """Frames per convergence window."""
        return max(2, round(self.window_seconds * self.fps))

    @property
    def seconds_used(self) -> float:
        """Footage of the person used so far, in seconds."""
        return self.frames_used / self.fps

    @property
    def converged(self) -> bool:
        """True once the model is stable by the criterion in the module docstring."""
        return (
            self.seconds_used >= self.min_seconds
            and self.shape_change <= self.shape_epsilon
            and self.color_change <= self.color_epsilon
        )

    def feed(self, frame: np.ndarray, camera: GroundCamera | None = None) -> Blob | None:
        """Learn from one frame.

        Args:
            frame: (H, W, 3) uint8 RGB, from the same stationary camera as the others.
            camera: the camera's floor geometry; with it, the figure's height in metres is
                measured too (the model's `figure_height`).
        Returns:
            The person blob used from this frame, or None if the frame was not used.
        """
        check_frame(frame, name=f"training frame {self.frames_seen}")
        size = (frame.shape[1], frame.shape[0])
        if self._image_size is None:
            self._image_size = size
        elif size != self._image_size:
            raise PerceptionError(
                f"training frame {self.frames_seen} is {size[0]}x{size[1]}; earlier frames "
                f"were {self._image_size[0]}x{self._image_size[1]}"
            )
        self.frames_seen += 1
        if self.frames_seen <= (self.warmup_frames or 0):
            # Running mean and variance over the warm-up frames: alpha_t = 1/t.
            learn(self.background, frame, 1.0 / self.frames_seen)
            return None
        mask = self.background.apply(frame)
        h, w = frame.shape[:2]
        blob = largest_blob(mask, min_area=max(50, (h * w) // 500))
        if blob is None or not self._whole(blob, w, h):
            return None
        self._add(blob, frame)
        if camera is not None:
            self._measure_height(blob, camera)
        return blob

    def _measure_height(self, blob: Blob, camera: GroundCamera) -> None:
        column = blob.x + blob.width / 2.0
        feet = camera.range_bearing(column, blob.y + blob.height)
        if feet is None:
            return
        top = camera.height_at(column, blob.y, feet[0])
        if top is not None and top > 0:
            self._metres.append(top)

    def _whole(self, blob: Blob, width: int, height: int) -> bool:
        b = self.border
        return (
            blob.height >= self.min_height
            and blob.x >= b
            and blob.y >= b
            and blob.x + blob.width <= width - b
            and blob.y + blob.height <= height - b
        )

    def _add(self, blob: Blob, frame: np.ndarray) -> None:
        self._shape.add(blob)
        self._heights.append(blob.height)
        inner = cv2.erode(blob.mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
        if inner.sum() < 0.3 * blob.area:
            inner = blob.mask
        rows, cols = np.nonzero(inner)
        crop = frame[blob.y : blob.y + blob.height, blob.x : blob.x + blob.width]
        colors = color_index(crop)[rows, cols]
        bands = np.minimum(N_BANDS - 1, (rows * N_BANDS) // blob.height)
        self._hists.add(bands, colors)
        self.frames_used += 1
        if self.frames_used % self.window == 0:
            self._check()

    def _check(self) -> None:
        shape = self._shape.full_map()
        hists = self._hists.counts.astype(np.float64)
        if self._snapshot is not None:
            old_shape, old_hists = self._snapshot
            self.shape_change = float(np.abs(shape - old_shape).max())
            self.color_change = max(
                bhattacharyya_distance(old_hists[b], hists[b]) if old_hists[b].sum() else 0.0
                for b in range(N_BANDS)
            )
        self._snapshot = (shape, hists)

    def finish(self) -> PostureModel:
        """Fit the Gaussians, merge the bands and return the model.

        Raises:
            PerceptionError: no usable person frames were seen.
        """
        if self.frames_used == 0:
            raise PerceptionError(
                f"no person found in {self.frames_seen} training frames for "
                f"{self.user}/{self.posture}",
                hint="the person must be fully in view of a stationary camera",
            )
        shape_map, extent = self._shape.result()
        counts = self._hists.counts
        k = self.max_components
        weights = np.zeros((N_BANDS, k))
        means = np.zeros((N_BANDS, k, 3))
        sigmas = np.full((N_BANDS, k, 3), 5.0)
        for b in range(N_BANDS):
            mix = fit_mixture(counts[b], max_components=k, min_sigma=self.min_sigma)
            weights[b], means[b], sigmas[b] = mix.weights, mix.means, mix.sigmas
        region = merge_bands(counts, max_regions=MAX_REGIONS, merge_distance=self.merge_distance)
        model = PostureModel(
            user=self.user,
            posture=self.posture,
            shape_map=shape_map,
            column_extent=extent,
            band_weights=weights,
            band_means=means,
            band_sigmas=sigmas,
            band_region=region,
            color_reference=0.0,
            region_reference=np.zeros(MAX_REGIONS),
            figure_height=float(np.median(self._metres)) if self._metres else None,
        )
        total = counts.sum(axis=0)
        nz = np.flatnonzero(total)
        model.color_reference = weighted_median(
            model.color_probability(centres()[nz]), total[nz].astype(np.float64)
        )
        for r in range(model.n_regions):
            hist = counts[model.region_bands(r)].sum(axis=0)
            nzr = np.flatnonzero(hist)
            if nzr.size:
                probs = model.region_probabilities(centres()[nzr])[:, r]
                model.region_reference[r] = weighted_median(probs, hist[nzr].astype(np.float64))
        model.metadata = {
            "frames_seen": self.frames_seen,
            "frames_used": self.frames_used,
            "fps": float(self.fps),
            "seconds_used": round(self.seconds_used, 3),
            "image_size": list(self._image_size or (0, 0)),
            "median_height_px": float(np.median(self._heights)),
            "converged": bool(self.converged),
            "shape_change": _finite(self.shape_change),
            "color_change": _finite(self.color_change),
            "regions": model.n_regions,
        }
        return model


def _finite(x: float) -> float | None:
    return round(float(x), 6) if np.isfinite(x) else None


def train_posture(
    frames: Iterable[np.ndarray],
    *,
    user: str,
    posture: str,
    fps: float,
    require_convergence: bool = True,
    **options: object,
) -> PostureModel:
    """Feed frames to a `PostureTrainer` until it converges and return the model.

    Args:
        frames: (H, W, 3) uint8 RGB frames of one person in one posture.
        user, posture: names stored in the model.
        fps: frame rate of the stream.
        require_convergence: if True, running out of frames before convergence is an error;
            otherwise the model is built from what was seen.
        **options: further `PostureTrainer` fields.
    Raises:
        PerceptionError: too little usable footage.
    """
    trainer = PostureTrainer(user, posture, fps=fps, **options)  # type: ignore[arg-type]
    for frame in frames:
        trainer.feed(frame)
        if trainer.converged:
            break
    if require_convergence and not trainer.converged:
        raise PerceptionError(
            f"training {user}/{posture} did not converge: {trainer.seconds_used:.1f} s of "
            f"person footage used out of {trainer.frames_seen} frames (need at least "
            f"{trainer.min_seconds:g} s and a stable model)",
            hint="give a longer stream with the whole person in view",
        )
    return trainer.finish()

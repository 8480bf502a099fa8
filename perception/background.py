"""Adaptive per-pixel Gaussian background model in RGB (paper section V.C, eqs. 2-4).

Every pixel of the background is one Gaussian per channel with mean mu and variance sigma^2.
For each new frame x, in this order:

1. classify (eq. 4): the pixel is foreground when, for any channel, (x - mu)^2 > (2 sigma)^2,
   using the model as it was before this frame;
2. update the mean (eq. 2): mu <- alpha x + (1 - alpha) mu;
3. update the variance (eq. 3): sigma^2 <- max(sigma_min^2, alpha (x - mu)^2 + (1 - alpha)
   sigma^2), where mu is the mean just updated in step 2, as the equations are written.

The interface copies OpenCV's background subtractors (`apply(frame) -> mask`, masks 0/255) so
that `cv2.createBackgroundSubtractorMOG2()` can be swapped in for comparison.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import cv2
import numpy as np

from .errors import PerceptionError
from .images import check_frame


class BackgroundSubtractor(Protocol):
    """Anything with OpenCV's `apply(frame) -> mask` (e.g. `cv2.createBackgroundSubtractorMOG2`)."""

    def apply(self, image: np.ndarray, *args: Any, **kwargs: Any) -> np.ndarray: ...


def learn(model: BackgroundSubtractor, frame: np.ndarray, rate: float) -> np.ndarray:
    """`model.apply` with an explicit learning rate, for ours or an OpenCV subtractor."""
    if isinstance(model, GaussianBackground):
        return model.apply(frame, learning_rate=rate)
    return model.apply(frame, learningRate=rate)


@dataclass
class GaussianBackground:
    """Per-pixel RGB Gaussian background model.

    Attributes:
        alpha: learning rate of eqs. 2-3, in (0, 1].
        sigma_min: floor on the standard deviation (sigma_min^2 is the floor of eq. 3), in
            intensity levels.
        sigma_init: standard deviation given to every pixel by the first frame.
        selective: if True, foreground pixels are not learned (a common variant; the paper
            updates every pixel, which is the default).
        mean: (H, W, 3) float32 per-pixel means, None before the first frame.
        var: (H, W, 3) float32 per-pixel variances, None before the first frame.
    """

    alpha: float = 0.01
    sigma_min: float = 4.0
    sigma_init: float = 15.0
    selective: bool = False
    mean: np.ndarray | None = field(default=None, repr=False)
    var: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if not 0.0 < self.alpha <= 1.0:
            raise PerceptionError(f"background learning rate alpha={self.alpha} not in (0, 1]")
        if self.sigma_min <= 0 or self.sigma_init <= 0:
            raise PerceptionError("background sigma_min and sigma_init must be positive")

    def apply(self, frame: np.ndarray, learning_rate: float = -1.0) -> np.ndarray:
        """Classify `frame` against the model, then learn it.

        Args:
            frame: (H, W, 3) uint8 RGB.
            learning_rate: alpha for this frame; negative means `self.alpha`, 0 means do not
                learn (OpenCV's convention).
        Returns:
            (H, W) uint8 mask, 255 for foreground, 0 for background.  The first frame only
            initialises the model and returns an empty mask.
        """
        check_frame(frame)
        x = frame.astype(np.float32)
        if self.mean is None or self.var is None or self.mean.shape != x.shape:
            self.mean = x.copy()
            self.var = np.full_like(x, self.sigma_init**2)
            return np.zeros(frame.shape[:2], np.uint8)
        d2 = (x - self.mean) ** 2
        fg = np.any(d2 > 4.0 * self.var, axis=2)
        a = self.alpha if learning_rate < 0 else float(learning_rate)
        if a > 0:
            new_mean = a * x + (1.0 - a) * self.mean
            new_var = np.maximum(
                self.sigma_min**2, a * (x - new_mean) ** 2 + (1.0 - a) * self.var
            ).astype(np.float32)
            if self.selective:
                keep = fg[..., None]
                new_mean = np.where(keep, self.mean, new_mean)
                new_var = np.where(keep, self.var, new_var)
            self.mean = new_mean.astype(np.float32)
            self.var = new_var
        return fg.astype(np.uint8) * 255

    def getBackgroundImage(self) -> np.ndarray:
        """The current background means as an (H, W, 3) uint8 image."""
        if self.mean is None:
            raise PerceptionError("the background model has not seen a frame yet")
        return np.clip(np.rint(self.mean), 0, 255).astype(np.uint8)


@dataclass(frozen=True)
class Blob:
    """One connected foreground component.

    Attributes:
        mask: (h, w) bool, the component inside its bounding box.
        x: left column of the bounding box in the frame.
        y: top row of the bounding box in the frame.
        area: number of foreground pixels.
    """

    mask: np.ndarray
    x: int
    y: int
    area: int

    @property
    def height(self) -> int:
        """Bounding-box height in pixels."""
        return int(self.mask.shape[0])

    @property
    def width(self) -> int:
        """Bounding-box width in pixels."""
        return int(self.mask.shape[1])


def largest_blob(
    mask: np.ndarray, *, min_area: int = 50, open_radius: int = 1, close_radius: int = 2
) -> Blob | None:
    """The largest 8-connected foreground component of a mask: the person during training.

    Args:
        mask: (H, W) uint8 or bool foreground mask.
        min_area: components smaller than this many pixels are ignored.
        open_radius: radius of a morphological opening that removes speckle first (0: none).
        close_radius: radius of a closing, after the opening, that rejoins a figure split by a
            thin band of background-like color (0: none).
    Returns:
        The largest component, or None if there is none of at least `min_area` pixels.
    """
    raw: np.ndarray = (np.asarray(mask) > 0).astype(np.uint8)
    if raw.ndim != 2:
        raise PerceptionError(f"foreground mask has shape {raw.shape}; expected (height, width)")
    if open_radius > 0:
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * open_radius + 1,) * 2)
        raw = cv2.morphologyEx(raw, cv2.MORPH_OPEN, k)
    m = raw
    if close_radius > 0:
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * close_radius + 1,) * 2)
        m = cv2.morphologyEx(raw, cv2.MORPH_CLOSE, k)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(m, connectivity=8)
    if n <= 1:
        return None
    areas = stats[1:, cv2.CC_STAT_AREA]
    best = int(np.argmax(areas)) + 1
    if stats[best, cv2.CC_STAT_AREA] < min_area:
        return None
    x, y, w, h = (int(stats[best, k]) for k in (0, 1, 2, 3))
    # The closing only decides what belongs together; the blob keeps the pixels that really
    # are foreground, so that background seen between the legs is not learned as a color.
    sub = (labels[y : y + h, x : x + w] == best) & (raw[y : y + h, x : x + w] > 0)
    return Blob(mask=sub, x=x, y=y, area=int(sub.sum()))

"""The whole per-frame pipeline: detect, locate on the floor, track.

`PostureRecognizer.process(frame)` is what a robot's camera loop calls: it returns, per frame,
a list of detections with user, posture, score, image box, bearing, distance and track id.
The temporal rules (how long a posture must persist, passers-by) belong to the runtime.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .detector import Detection, PostureDetector
from .geometry import GroundCamera
from .model import PostureModel
from .tracking import Tracker

FOOT_OFFSET = 0.1


def locate(
    detections: Sequence[Detection], camera: GroundCamera, *, foot_offset: float = FOOT_OFFSET
) -> list[Detection]:
    """Add bearing and floor distance to detections from the feet row and body-axis column.

    The feet row is the lowest pixel of the figure: the floor under the toes nearest the
    camera.  The person stands `foot_offset` metres (about half a foot) further along the
    ray, where their shins and centre are (where a laser at shin height sees them).
    """
    out = []
    for d in detections:
        rb = camera.range_bearing(d.column, d.feet_row)
        if rb is None:
            out.append(d.with_(bearing=camera.bearing(d.column), distance=None))
        else:
            out.append(d.with_(bearing=rb[1], distance=rb[0] + foot_offset))
    return out


@dataclass
class PostureRecognizer:
    """Detector + ground-plane geometry + tracker.

    Attributes:
        detector: the compiled detector of all users' posture models.
        camera: intrinsics and pose over the floor; without it, bearing and distance are None.
        tracker: identity keeping across frames.
        foot_offset: metres from the toes' floor point to the person (see `locate`).
    """

    detector: PostureDetector
    camera: GroundCamera | None = None
    tracker: Tracker = field(default_factory=Tracker)
    foot_offset: float = FOOT_OFFSET

    @classmethod
    def from_models(
        cls,
        models: Sequence[PostureModel],
        *,
        camera: GroundCamera | None = None,
        tracker: Tracker | None = None,
        **detector_options: object,
    ) -> PostureRecognizer:
        """Compile `models` into a detector (options as `PostureDetector`) and wrap it."""
        det = PostureDetector(models, **detector_options)  # type: ignore[arg-type]
        return cls(det, camera, tracker or Tracker())

    def process(self, frame: np.ndarray) -> list[Detection]:
        """Detections of one (H, W, 3) uint8 RGB frame, with bearing, distance and track id."""
        found = self.detector.detect(frame, self.camera)
        if self.camera is not None:
            found = locate(found, self.camera, foot_offset=self.foot_offset)
        return self.tracker.update(found)

    __call__ = process

    def reset(self) -> None:
        """Forget the tracks (e.g. between evaluation runs)."""
        self.tracker.reset()

"""What run.mcap holds: its channels (topic and schema name) at each recording level, and the
names of its metadata records.  Light to import: `bnet view` reads these without the robot."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

RECORDING = "run.mcap"
# Small chunks: an interrupted run loses at most this much (compressed) of its end.
CHUNK_SIZE = 256 * 1024
WORLD_METADATA = "bnet.world"
RUN_METADATA = "bnet.run"
CAMERA_METADATA = "bnet.camera"


class RecordLevel(StrEnum):
    """How much `bnet run` records in run.mcap."""

    NONE = "none"
    """No run.mcap."""
    LIGHT = "light"
    """Everything but the camera's frames (their detections are kept)."""
    FULL = "full"
    """Everything, the camera's frames as JPEG at the camera's rate."""


@dataclass(frozen=True)
class Channel:
    topic: str
    schema: str
    """What it carries (docs/watching.md lists the channels)."""
    levels: frozenset[RecordLevel]


_BOTH = frozenset({RecordLevel.LIGHT, RecordLevel.FULL})
CHANNELS: tuple[Channel, ...] = (
    Channel("/world", "foxglove.SceneUpdate", _BOTH),
    Channel("/camera/image", "foxglove.CompressedImage", frozenset({RecordLevel.FULL})),
    Channel("/camera/detections", "foxglove.ImageAnnotations", _BOTH),
    Channel("/scan", "foxglove.LaserScan", _BOTH),
    Channel("/sonar", "bnet.Sonar", _BOTH),
    Channel("/robot/pose", "foxglove.PoseInFrame", _BOTH),
    Channel("/tf", "foxglove.FrameTransforms", _BOTH),
    Channel("/people", "foxglove.SceneUpdate", _BOTH),
    Channel("/robot/heading", "foxglove.PoseInFrame", _BOTH),
    Channel("/runtime/bac", "bnet.BacRow", _BOTH),
    Channel("/runtime/state", "bnet.RuntimeState", _BOTH),
    Channel("/runtime/events", "foxglove.Log", _BOTH),
)


def channels_for(level: RecordLevel) -> list[Channel]:
    return [channel for channel in CHANNELS if level in channel.levels]

"""Reading run.mcap back for the browser view: what each channel says, keyed by sim time."""

from __future__ import annotations

import json
import struct
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.exceptions import McapError
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from bnet.app.record.channels import CAMERA_METADATA, WORLD_METADATA
from bnet.common.errors import BnetError

Timed = tuple[float, dict[str, Any]]


@dataclass
class Recording:
    """The messages of a run.mcap by topic, each as (sim time in s, decoded JSON), in time
    order, and its metadata records by name."""

    topics: dict[str, list[Timed]] = field(default_factory=lambda: defaultdict(list))
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    schemas: dict[str, str] = field(default_factory=dict)
    """topic -> schema name"""

    def world(self) -> dict[str, Any]:
        geometry = self.metadata.get(WORLD_METADATA, {}).get("geometry")
        if geometry is None:
            raise BnetError("run.mcap has no world geometry (it was not written by bnet run)")
        world: dict[str, Any] = json.loads(geometry)
        return world

    def camera_size(self) -> tuple[int, int]:
        camera = self.metadata.get(CAMERA_METADATA, {})
        return int(camera.get("width", 320)), int(camera.get("height", 240))

    def end(self) -> float:
        return max((messages[-1][0] for messages in self.topics.values() if messages), default=0)


def read_recording(path: Path) -> Recording:
    """Every message of `path`, in time order per topic.  One pass over the records, so that
    a file cut short (a run that was killed: no summary, a last chunk half written) is read
    up to its last whole chunk."""
    recording = Recording()
    schemas: dict[int, str] = {}
    channels: dict[int, str] = {}
    try:
        with path.open("rb") as stream:
            for record in StreamReader(stream).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    channels[record.id] = record.topic
                    recording.schemas[record.topic] = schemas.get(record.schema_id, "")
                elif isinstance(record, Message) and record.channel_id in channels:
                    recording.topics[channels[record.channel_id]].append(
                        (record.log_time / 1e9, json.loads(record.data))
                    )
                elif isinstance(record, Metadata):
                    recording.metadata[record.name] = dict(record.metadata)
    except (McapError, ValueError, EOFError, struct.error) as error:
        if not recording.topics:
            raise BnetError(f"not a readable MCAP recording: {error}", path=path) from None
    except OSError as error:
        raise BnetError(f"cannot read the recording: {error.strerror}", path=path) from None
    for messages in recording.topics.values():
        messages.sort(key=lambda timed: timed[0])
    return recording

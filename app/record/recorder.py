"""`run.mcap`: a run recorded as it happens, for Foxglove, Lichtblick and `bnet view`.

Every message is JSON (message encoding "json", schema encoding "jsonschema"); the schema
names are Foxglove's well-known ones where one fits (see `schemas.py`).  The writer streams:
each chunk is written out as soon as it fills (`CHUNK_SIZE`), so a run that is killed keeps
what it recorded up to its last chunk, and `finish` (on a normal end and on interruption)
writes the rest and the summary.  Nothing here reads the wall clock: the same run gives the
same bytes.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from mcap.writer import CompressionType, Writer

from bnet import __version__, ir
from bnet.app.live.facts import driving_fusion, table_queue
from bnet.runtime.trace import TraceEvent

from . import messages
from .channels import (
    CAMERA_METADATA,
    CHUNK_SIZE,
    RUN_METADATA,
    WORLD_METADATA,
    RecordLevel,
    channels_for,
)
from .schemas import schema_bytes

if TYPE_CHECKING:
    from bnet.app.loop.closed_loop import ClosedLoop
    from bnet.perception.detector import Detection
    from bnet.robots.readings import CameraFrame


class RunRecorder:
    """Records one closed loop into `path`: attach it with `ClosedLoop.observers.append`."""

    def __init__(
        self, path: Path, level: RecordLevel, loop: ClosedLoop, run: dict[str, Any]
    ) -> None:
        if level is RecordLevel.NONE:
            raise ValueError("RecordLevel.NONE records nothing: make no recorder")
        self.path = path
        self.level = level
        self._file: IO[bytes] = path.open("xb")
        self._writer = Writer(self._file, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library=f"bnet {__version__}")
        self._ids: dict[str, int] = {}
        schema_ids: dict[str, int] = {}
        for channel in channels_for(level):
            if channel.schema not in schema_ids:
                schema_ids[channel.schema] = self._writer.register_schema(
                    channel.schema, "jsonschema", schema_bytes(channel.schema)
                )
            self._ids[channel.topic] = self._writer.register_channel(
                channel.topic, "json", schema_ids[channel.schema]
            )
        self._fusions = {fusion.id: fusion for fusion in loop.program.fusions}
        self._last_state: dict[str, Any] | None = None
        self._last_bac: tuple[str | None, int | None] | None = None
        self._last_scan = self._last_sonar = -1.0
        self._finished = False
        world = loop.world
        self._writer.add_metadata(
            WORLD_METADATA, {"geometry": json.dumps(messages.world_geometry(world))}
        )
        self._writer.add_metadata(RUN_METADATA, {key: json.dumps(v) for key, v in run.items()})
        camera = loop.camera_setup
        self._writer.add_metadata(
            CAMERA_METADATA, {"width": str(camera.width), "height": str(camera.height)}
        )
        self._write("/world", 0.0, messages.world_update(world))
        for event in loop.runtime.trace.events:  # those emitted before the recorder came
            self.event(event)
        loop.runtime.trace.subscribe(self.event)

    # ------------------------------------------------------------------ writing

    def _write(self, topic: str, time: float, message: dict[str, Any]) -> None:
        if self._finished:
            return
        stamp = messages.nanos(time)
        data = json.dumps(message, separators=(",", ":"), allow_nan=False).encode()
        self._writer.add_message(self._ids[topic], log_time=stamp, data=data, publish_time=stamp)

    def finish(self) -> None:
        """Write what is buffered and the summary; safe to call more than once."""
        if self._finished:
            return
        self._finished = True
        try:
            self._writer.finish()
        finally:
            self._file.close()

    # ------------------------------------------------------------------ observing

    def event(self, event: TraceEvent) -> None:
        level = 3 if event.event.value in ("task_failed", "request_ignored") else 2
        self._write(
            "/runtime/events",
            event.t,
            {
                "timestamp": messages.stamp(event.t),
                "level": level,
                "message": event.to_json(),
                "name": event.event.value,
                "file": "",
                "line": 0,
            },
        )

    def frame(self, loop: ClosedLoop, frame: CameraFrame, detections: Sequence[Detection]) -> None:
        """One camera frame the detector read, and what it found in it."""
        if "/camera/image" in self._ids:
            self._write("/camera/image", frame.stamp, messages.compressed_image(frame))
        self._write(
            "/camera/detections", frame.stamp, messages.image_annotations(frame, detections)
        )

    def tick(self, loop: ClosedLoop) -> None:
        """After a control tick: the sensors (when they have a new reading), the poses, the
        people, the fused heading, and the runtime's BAC row and state when they changed."""
        now = loop.sim.time
        robot = loop.sim.robot
        scan = robot.laser()
        if scan is not None and scan.stamp != self._last_scan:
            self._last_scan = scan.stamp
            self._write("/scan", scan.stamp, messages.laser_scan(scan))
        rings = robot.sonar()
        if rings is not None and rings.stamp != self._last_sonar:
            self._last_sonar = rings.stamp
            self._write("/sonar", rings.stamp, messages.sonar(rings))
        estimate = robot.pose_estimate()
        if estimate is not None:
            self._write(
                "/robot/pose",
                now,
                messages.pose_in_frame(
                    now, messages.WORLD_FRAME, estimate.x, estimate.y, estimate.yaw
                ),
            )
        truth = loop.sim.truth
        pose = truth.robot_pose()
        self._write("/tf", now, messages.body_transform(now, pose.x, pose.y, pose.yaw))
        self._write("/people", now, messages.people_update(now, truth.people()))
        self._record_runtime(loop, now)

    def _record_runtime(self, loop: ClosedLoop, now: float) -> None:
        runtime = loop.runtime
        fusion = runtime.last_fusion
        if fusion is not None:
            x, y = fusion.heading
            if x or y:
                yaw = math.atan2(y, x)
                self._write(
                    "/robot/heading",
                    now,
                    messages.pose_in_frame(now, messages.BODY_FRAME, 0.0, 0.0, yaw),
                )
        task = runtime.current_task
        fusion_id = driving_fusion(loop)
        bac = None if fusion is None else fusion.bac
        if (fusion_id, bac) != self._last_bac:
            self._last_bac = (fusion_id, bac)
            self._write("/runtime/bac", now, self._bac_message(now, task, fusion_id, bac))
        status = loop.status()
        attention = runtime.attention.state
        state = {
            "current": status.current,
            "step": status.step,
            "queue": list(table_queue(status.current, status.queue, runtime.idle_task)),
            "attention": {"mode": attention.mode.value, "user": attention.user},
        }
        if state != self._last_state:
            self._last_state = state
            self._write("/runtime/state", now, {"timestamp": messages.stamp(now), **state})

    def _bac_message(
        self, now: float, task: str | None, fusion_id: str | None, bac: int | None
    ) -> dict[str, Any]:
        fusion: ir.Fusion | None = self._fusions.get(fusion_id) if fusion_id else None
        behaviors = list(fusion.behaviors) if fusion else []
        weights = list(fusion.weights[bac]) if fusion and bac is not None else []
        bits = format(bac, f"0{len(behaviors)}b") if fusion and bac is not None else None
        return {
            "timestamp": messages.stamp(now),
            "task": task,
            "fusion": fusion_id,
            "behaviors": behaviors,
            "bac": bac,
            "bits": bits,
            "weights": weights,
        }

"""What the browser view shows, gathered from a run folder: the run's description, its trace
(the Fig. 8 timeline) and its recording (map, poses, people, camera, runtime state).

Camera frames are subsampled so that the page stays small: at most one every
`FRAME_INTERVAL` seconds and `MAX_FRAMES` in all (a 320 x 240 JPEG is 10-20 kB as a data
URI, so at most about 6 MB of frames).  People are kept at `PEOPLE_HZ`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bnet.app.record.channels import RECORDING
from bnet.app.report.run_folder import RUN, TRACE
from bnet.common.errors import BnetError
from bnet.runtime.trace import EventKind, TraceEvent, read_jsonl

from .recording import Recording, Timed, read_recording

FRAME_INTERVAL = 1.0
MAX_FRAMES = 300
PEOPLE_HZ = 2.0


def _yaw(quaternion: dict[str, float]) -> float:
    import math

    return 2.0 * math.atan2(quaternion["z"], quaternion["w"])


def _poses(recording: Recording) -> list[list[float]]:
    poses = []
    for time, message in recording.topics.get("/tf", []):
        transform = message["transforms"][0]
        translation = transform["translation"]
        poses.append(
            [
                round(time, 3),
                translation["x"],
                translation["y"],
                round(_yaw(transform["rotation"]), 4),
            ]
        )
    return poses


def _people(recording: Recording) -> list[list[Any]]:
    kept: list[list[Any]] = []
    for time, message in recording.topics.get("/people", []):
        if kept and time < kept[-1][0] + 1.0 / PEOPLE_HZ - 1e-6:
            continue
        people = []
        for entity in message["entities"]:
            position = entity["cylinders"][0]["pose"]["position"]
            facts = {pair["key"]: pair["value"] for pair in entity["metadata"]}
            people.append(
                {
                    "name": entity["id"].removeprefix("person/"),
                    "x": position["x"],
                    "y": position["y"],
                    "posture": facts.get("posture", ""),
                }
            )
        kept.append([round(time, 3), people])
    return kept


def _boxes(annotations: dict[str, Any]) -> list[dict[str, Any]]:
    boxes = []
    for polygon, label in zip(annotations["points"], annotations["labels"], strict=True):
        xs = [point["x"] for point in polygon["points"]]
        ys = [point["y"] for point in polygon["points"]]
        boxes.append({"box": [min(xs), min(ys), max(xs), max(ys)], "label": label["text"]})
    return boxes


def _frames(recording: Recording) -> tuple[list[dict[str, Any]], list[list[Any]]]:
    """The subsampled frames (with their boxes), and every frame's boxes by time."""
    detections = recording.topics.get("/camera/detections", [])
    boxes_at = {round(t, 6): _boxes(message) for t, message in detections}
    images: Sequence[Timed] = recording.topics.get("/camera/image", [])
    end = recording.end()
    interval = max(FRAME_INTERVAL, end / MAX_FRAMES)
    frames: list[dict[str, Any]] = []
    for time, message in images:
        if frames and time < frames[-1]["t"] + interval - 1e-6:
            continue
        frames.append(
            {
                "t": round(time, 3),
                "src": f"data:image/{message['format']};base64,{message['data']}",
                "boxes": boxes_at.get(round(time, 6), []),
            }
        )
    every = [[round(t, 3), boxes] for t, boxes in sorted(boxes_at.items())]
    return frames, every


def _states(recording: Recording) -> list[dict[str, Any]]:
    return [
        {"t": round(time, 3), **{k: v for k, v in message.items() if k != "timestamp"}}
        for time, message in recording.topics.get("/runtime/state", [])
    ]


def _bac(recording: Recording) -> list[dict[str, Any]]:
    return [
        {"t": round(time, 3), **{k: v for k, v in message.items() if k != "timestamp"}}
        for time, message in recording.topics.get("/runtime/bac", [])
    ]


def timeline(events: Sequence[TraceEvent], tasks: Sequence[str]) -> dict[str, Any]:
    """Fig. 8's marks: when each task ran, requests, completions, failures and the top-level
    steps achieved (numbered), as plain lists for the page to draw."""
    runs: list[list[Any]] = []
    marks: list[dict[str, Any]] = []
    running: tuple[str, float] | None = None
    end = events[-1].t if events else 0.0
    for event in events:
        kind = event.event
        if kind is EventKind.TASK_STARTED and event.task:
            if running is not None:
                runs.append([running[0], running[1], event.t])
            running = (event.task, event.t)
        elif kind in (EventKind.TASK_SUSPENDED, EventKind.TASK_COMPLETED, EventKind.TASK_FAILED):
            if running is not None:
                runs.append([running[0], running[1], event.t])
            running = None
            mark = {EventKind.TASK_COMPLETED: "finish", EventKind.TASK_FAILED: "fail"}.get(kind)
            if mark and event.task:
                marks.append({"kind": mark, "task": event.task, "t": event.t})
        elif kind is EventKind.REQUEST_RECEIVED and event.request:
            marks.append({"kind": "request", "task": event.request, "t": event.t})
        elif kind is EventKind.STEP_ACHIEVED and event.task and len(event.path or ()) == 1:
            marks.append({"kind": "step", "task": event.task, "t": event.t, "step": event.step})
    if running is not None:
        runs.append([running[0], running[1], end])
    return {"tasks": list(tasks), "runs": runs, "marks": marks}


def view_data(folder: Path) -> dict[str, Any]:
    """Everything the page draws, as one JSON-ready dict."""
    for name in (RUN, TRACE):
        if not (folder / name).is_file():
            raise BnetError(f"not a bnet run folder: it has no {name}", path=folder)
    if not (folder / RECORDING).is_file():
        raise BnetError(
            f"this run has no recording ({RECORDING}): the view is drawn from it",
            path=folder,
            hint="run again with --record light or --record full (the default)",
        )
    try:
        meta = json.loads((folder / RUN).read_text(encoding="utf-8"))
    except json.JSONDecodeError as error:
        raise BnetError(f"corrupt run description: {error.msg}", path=folder / RUN) from None
    events = read_jsonl(folder / TRACE)
    recording = read_recording(folder / RECORDING)
    tasks = meta.get("tasks") or sorted({e.task for e in events if e.task})
    frames, detections = _frames(recording)
    return {
        "title": meta.get("title", folder.name),
        "end": round(max(recording.end(), events[-1].t if events else 0.0), 3),
        "world": recording.world(),
        "poses": _poses(recording),
        "people": _people(recording),
        "frames": frames,
        "detections": detections,
        "camera": {
            "width": recording.camera_size()[0],
            "height": recording.camera_size()[1],
            "recorded": "/camera/image" in recording.topics,
        },
        "states": _states(recording),
        "bac": _bac(recording),
        "timeline": timeline(events, tasks),
    }

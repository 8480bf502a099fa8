"""run.mcap read back with mcap's own reader: every channel, its schema and encoding, and
message counts against the run's trace and frames."""

from __future__ import annotations

import itertools
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader

from bnet.app.record.channels import CHANNELS, RecordLevel, channels_for

MB = 1_000_000
TWENTY_MINUTES = 1200.0


def _messages(path: Path) -> dict[str, list[tuple[float, dict]]]:
    topics: dict[str, list[tuple[float, dict]]] = {}
    with path.open("rb") as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None, "run.mcap has no summary: the writer was not finished"
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            expected = next(c for c in CHANNELS if c.topic == channel.topic)
            assert channel.message_encoding == "json"
            assert schema is not None
            assert (schema.name, schema.encoding) == (expected.schema, "jsonschema")
            json.loads(schema.data)  # the schema itself is JSON
            topics.setdefault(channel.topic, []).append(
                (message.log_time / 1e9, json.loads(message.data))
            )
    return topics


def _lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def test_every_channel_is_recorded_with_its_schema(full_run: Path) -> None:
    topics = _messages(full_run / "run.mcap")
    assert sorted(topics) == sorted(c.topic for c in channels_for(RecordLevel.FULL))


def test_counts_agree_with_the_trace_and_the_frames(full_run: Path) -> None:
    topics = _messages(full_run / "run.mcap")
    frames = _lines(full_run / "frames.jsonl")
    trace = _lines(full_run / "trace.jsonl")
    assert frames, "the errand's camera saw frames"
    # One image and one set of boxes per frame the detector read, at the same instants.
    assert [t for t, _ in topics["/camera/image"]] == pytest.approx([f["time"] for f in frames])
    assert len(topics["/camera/detections"]) == len(frames)
    for (_, boxes), frame in zip(topics["/camera/detections"], frames, strict=True):
        labels = [label["text"].rsplit(" ", 1)[0] for label in boxes["labels"]]
        assert labels == [f"{d['user']} {d['posture']}" for d in frame["detections"]]
        assert len(boxes["points"]) == len(frame["detections"])
    # One log line per trace event, carrying it.
    assert [json.loads(m["message"]) for _, m in topics["/runtime/events"]] == trace
    # One pose, transform and people update per control tick (10 Hz).
    ticks = len(topics["/tf"])
    end = trace[-1]["t"]
    assert ticks == round(end * 10)
    assert len(topics["/robot/pose"]) == len(topics["/people"]) == ticks
    assert abs(len(topics["/scan"]) - ticks) <= 1 and abs(len(topics["/sonar"]) - ticks) <= 1
    image = topics["/camera/image"][0][1]
    assert image["format"] == "jpeg" and image["data"].startswith("/9j/")  # JPEG's FF D8 FF


def test_runtime_state_is_one_message_per_change(full_run: Path) -> None:
    topics = _messages(full_run / "run.mcap")
    states = [m for _, m in topics["/runtime/state"]]
    keys = [json.dumps({k: v for k, v in s.items() if k != "timestamp"}) for s in states]
    assert all(a != b for a, b in itertools.pairwise(keys)), "a state repeated"
    # The current task follows the trace's switches, and the queue is the table's (T0 shown
    # while another task runs).
    trace = _lines(full_run / "trace.jsonl")
    started = [e["task"] for e in trace if e["event"] == "task_started"]
    currents = [s["current"] for s in states]
    assert [c for c, _ in itertools.groupby(currents)] == started
    assert {tuple(s["queue"]) for s in states if s["current"] == "T1"} == {("T0",)}
    bac = [m for _, m in topics["/runtime/bac"]]
    assert {row["fusion"] for row in bac} == {"wander", "visit(desk)"}
    for row in bac:
        assert len(row["weights"]) == len(row["behaviors"]) == len(row["bits"])
        assert int(row["bits"], 2) == row["bac"]


def _mismatches(value: object, schema: dict, where: str) -> list[str]:
    """Where a message strays from its schema: an object's fields must be exactly the
    schema's properties (Foxglove's panels expect every list to be there)."""
    if schema.get("type") == "object" and isinstance(value, dict):
        fields, declared = set(value), set(schema["properties"])
        if fields != declared:
            return [
                f"{where}: missing {sorted(declared - fields)}, extra {sorted(fields - declared)}"
            ]
        return [p for k, v in value.items() for p in _mismatches(v, schema["properties"][k],
                                                                 f"{where}.{k}")]  # fmt: skip
    if schema.get("type") == "array" and isinstance(value, list):
        return [
            p for i, v in enumerate(value) for p in _mismatches(v, schema["items"], f"{where}[{i}]")
        ]
    return []


def test_every_message_has_exactly_its_schemas_fields(full_run: Path) -> None:
    from bnet.app.record.schemas import SCHEMAS

    schema_of = {channel.topic: SCHEMAS[channel.schema] for channel in CHANNELS}
    for topic, messages in _messages(full_run / "run.mcap").items():
        for index in sorted({0, len(messages) // 2, len(messages) - 1}):
            assert _mismatches(messages[index][1], schema_of[topic], topic) == []


def test_people_are_marked_as_ground_truth(full_run: Path) -> None:
    update = _messages(full_run / "run.mcap")["/people"][0][1]
    (ann,) = update["entities"]
    assert ann["id"] == "person/ann"
    assert {"key": "ground_truth", "value": "true"} in ann["metadata"]


def test_light_keeps_no_frames_and_both_levels_fit_twenty_minutes(
    full_run: Path, light_run: Path
) -> None:
    light = _messages(light_run / "run.mcap")
    assert "/camera/image" not in light and light["/camera/detections"]
    # Bytes per simulated second, projected to a 20-minute run (the sim time, not the wall's).
    for folder, limit in ((light_run, 50 * MB), (full_run, 500 * MB)):
        seconds = _lines(folder / "trace.jsonl")[-1]["t"]
        seconds = max(seconds, max(t for t, _ in _messages(folder / "run.mcap")["/tf"]))
        projected = (folder / "run.mcap").stat().st_size / seconds * TWENTY_MINUTES
        assert projected < limit, f"{folder.name}: {projected / MB:.0f} MB in 20 minutes"


def test_record_none_writes_no_recording(
    run_bnet, errand: Path, posture_models: Path, tmp_path: Path
) -> None:
    out = tmp_path / "none"
    result = run_bnet("run", str(errand), "--models", str(posture_models), "--out", str(out),
                  "--quiet", "--record", "none", "--until", "1s")  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert (out / "trace.jsonl").is_file() and not (out / "run.mcap").exists()


def test_an_interrupted_run_keeps_a_whole_recording(
    errand: Path, posture_models: Path, tmp_path: Path
) -> None:
    out = tmp_path / "interrupted"
    # fmt: off
    process = subprocess.Popen(
        [sys.executable, "-m", "bnet", "run", str(errand), "--out", str(out), "--quiet",
         "--models", str(posture_models)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    # fmt: on
    deadline = time.monotonic() + 300
    while not (out / "trace.jsonl").is_file() or len(_lines(out / "trace.jsonl")) < 3:
        assert process.poll() is None, process.communicate()[1]
        assert time.monotonic() < deadline, "the run never got going"
        time.sleep(0.2)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode != 0 and "Traceback" not in stderr
    topics = _messages(out / "run.mcap")  # finished: it has its summary
    assert topics["/tf"] and topics["/runtime/events"]


def test_the_same_run_gives_the_same_recording(
    run_bnet, errand: Path, posture_models: Path, light_run: Path, tmp_path: Path
) -> None:
    again = tmp_path / "again"
    result = run_bnet("run", str(errand), "--models", str(posture_models), "--out", str(again),
                      "--quiet", "--record", "light", "--until", "8s")  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert (again / "run.mcap").read_bytes() == (light_run / "run.mcap").read_bytes()

"""A run folder's records, read for judging: run.json, trace.jsonl and truth.jsonl.

The truth is read in one pass and kept only as what the judge uses (posture episodes, the
gripper's changes, the object events), so an hours-long soak's truth never sits in memory.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bnet.app.judge.spec import JudgeSpec
from bnet.common.errors import BnetError

RUN = "run.json"
TRACE = "trace.jsonl"
TRUTH = "truth.jsonl"


@dataclass(slots=True)
class Episode:
    """One stretch of time in which a person showed one posture (truth, 0.1 s ticks)."""

    person: str
    known: bool
    posture: str
    start: float
    end: float


@dataclass(slots=True)
class Truth:
    episodes: list[Episode] = field(default_factory=list)
    """Every non-attention posture any person showed, in order of start."""
    held: list[tuple[float, str | None]] = field(default_factory=list)
    """(time, object in the robot's gripper) at every change."""
    owners: dict[str, str] = field(default_factory=dict)
    """Object -> the person holding it when the run started."""
    events: list[dict[str, Any]] = field(default_factory=list)
    """picked_up, dropped and handed_over, as the simulator recorded them."""
    end: float = 0.0


@dataclass(slots=True)
class RunRecords:
    folder: Path
    spec: JudgeSpec
    until: float
    trace: list[dict[str, Any]]
    truth: Truth
    status: str | None
    """How run.json says the run ended ("complete", "interrupted", ...; None if it does not)."""


def _lines(path: Path) -> Iterator[tuple[int, dict[str, Any]]]:
    try:
        with path.open(encoding="utf-8") as stream:
            for number, line in enumerate(stream, 1):
                if not line.strip():
                    continue
                try:
                    item = json.loads(line)
                except json.JSONDecodeError as error:
                    if not line.endswith("\n"):
                        return  # the last line of an interrupted run, cut mid-write
                    raise BnetError(f"not JSON ({error.msg})", path=path, line=number) from None
                if not isinstance(item, dict):
                    raise BnetError("a line that is not a JSON object", path=path, line=number)
                yield number, item
    except FileNotFoundError:
        raise BnetError("missing: a run folder holds it", path=path) from None
    except UnicodeDecodeError:
        raise BnetError("not UTF-8 text", path=path) from None
    except IsADirectoryError:
        raise BnetError("a folder where a file should be", path=path) from None


def _run_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise BnetError("missing: is this a bnet run folder?", path=path) from None
    except (UnicodeDecodeError, IsADirectoryError):
        raise BnetError("not a readable JSON file", path=path) from None
    except json.JSONDecodeError as error:
        raise BnetError(f"not JSON ({error.msg})", path=path, line=error.lineno) from None
    if not isinstance(data, dict):
        raise BnetError("not a JSON object", path=path)
    return data


def _spec(run: dict[str, Any], path: Path) -> JudgeSpec:
    if "judge" in run:
        return JudgeSpec.from_dict(run["judge"], source=str(path))
    return _spec_from_source(run, path)


def _spec_from_source(run: dict[str, Any], path: Path) -> JudgeSpec:
    """For run folders written before run.json kept the judge's spec: the program the run
    names, if it is still there unchanged (run.json keeps its sources' SHA-256)."""
    from bnet.app.program import load_program

    source = Path(str(run.get("source", "")))
    program = load_program(str(source)) if source.is_file() else None
    if program is None or program.source_sha256 != run.get("source_sha256"):
        raise BnetError(
            "run.json has no 'judge' entry and the program it names is gone or changed",
            path=path,
            hint="run the scenario again with this bnet",
        )
    scenario = next((s for s in program.scenarios if s.name == run.get("scenario")), None)
    if scenario is None:
        raise BnetError(f"{source} has no scenario {run.get('scenario')!r}", path=path)
    return JudgeSpec.from_program(program, scenario)


class _TruthReader:
    """Folds truth ticks into episodes as they stream past."""

    def __init__(self, attention_posture: str) -> None:
        self.attention_posture = attention_posture
        self.truth = Truth()
        self.open: dict[str, Episode] = {}
        self.holding: str | None = None
        self.first = True

    def tick(self, number: int, item: dict[str, Any], path: Path) -> None:
        try:
            time = float(item["t"])
            people = item["people"]
            held = item.get("holding")
        except (KeyError, TypeError, ValueError):
            raise BnetError("a truth line without t and people", path=path, line=number) from None
        self.truth.end = time
        if self.first or held != self.holding:
            self.truth.held.append((time, held))
            self.holding = held
        seen: set[str] = set()
        for person in people:
            name, posture = str(person["name"]), str(person["posture"])
            if self.first and person.get("holding"):
                self.truth.owners[str(person["holding"])] = name
            if not person.get("present", True) or posture == self.attention_posture:
                continue
            seen.add(name)
            episode = self.open.get(name)
            if episode is not None and episode.posture == posture:
                episode.end = time
                continue
            episode = Episode(name, bool(person.get("known")), posture, time, time)
            self.open[name] = episode
            self.truth.episodes.append(episode)
        for name in [name for name in self.open if name not in seen]:
            del self.open[name]
        self.first = False


def read_truth(path: Path, attention_posture: str) -> Truth:
    reader = _TruthReader(attention_posture)
    for number, item in _lines(path):
        kind = item.get("kind")
        if kind == "truth":
            reader.tick(number, item, path)
        elif kind in ("picked_up", "dropped", "handed_over"):
            reader.truth.events.append(item)
    return reader.truth


def read_run(folder: Path) -> RunRecords:
    """The records of the run in `folder`; BnetError naming the file for anything unreadable."""
    if not folder.is_dir():
        raise BnetError("not a folder", path=folder)
    run = _run_json(folder / RUN)
    spec = _spec(run, folder / RUN)
    trace = [item for _, item in _lines(folder / TRACE)]
    truth = read_truth(folder / TRUTH, spec.attention_posture)
    until = truth.end or float(run.get("until") or 0.0)
    status = run.get("status")
    return RunRecords(folder, spec, until, trace, truth, None if status is None else str(status))

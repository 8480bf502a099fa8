"""A run's resident memory: sampled through the run (`RssSampler`, a loop observer that
`bnet soak` attaches), kept in the run folder as memory.json, and reported by the judge.

Resident set size is read from /proc/self/status (`VmRSS`, the pages in memory now); where
there is no /proc, from `resource.getrusage` (the peak so far, which can only grow).
"""

from __future__ import annotations

import json
import resource
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Sequence

    from bnet.app.loop.closed_loop import ClosedLoop
    from bnet.perception.detector import Detection
    from bnet.robots.readings import CameraFrame

MEMORY_JSON = "memory.json"
SAMPLE_EVERY = 30.0  # s of simulated time between two samples
MB = 1024.0 * 1024.0


def resident_mb() -> float:
    """This process's resident set size now, in MiB."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024 / MB
    except OSError:
        pass
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux, bytes on macOS
    return peak / MB if sys.platform == "darwin" else peak * 1024 / MB


class RssSampler:
    """Samples resident memory once when made and every `every` s of simulated time as the
    loop ticks, and rewrites `folder`/memory.json at each sample, so that a run killed outright
    keeps what was measured until then."""

    def __init__(self, folder: Path, every: float = SAMPLE_EVERY) -> None:
        self.folder = folder
        self.every = every
        self.samples: list[dict[str, float]] = []
        self._wall_start = time.perf_counter()
        self._next = 0.0
        self._sample(0.0)

    def _sample(self, sim_time: float) -> None:
        self.samples.append(
            {
                "t": round(sim_time, 3),
                "wall_s": round(time.perf_counter() - self._wall_start, 3),
                "rss_mb": round(resident_mb(), 2),
            }
        )

    def frame(self, loop: ClosedLoop, frame: CameraFrame, detections: Sequence[Detection]) -> None:
        """Frames are not sampled: ticks are."""

    def tick(self, loop: ClosedLoop) -> None:
        now = loop.sim.time
        if now >= self._next:
            self._sample(now)
            self._next = now + self.every
            self.write()

    def figures(self) -> dict[str, float | int]:
        return memory_figures(self.samples)

    def write(self) -> None:
        document = {**self.figures(), "samples": self.samples}
        path = self.folder / MEMORY_JSON
        path.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")


def memory_figures(samples: list[dict[str, float]]) -> dict[str, float | int]:
    """Start, end, growth and peak of resident memory, in MiB.  "Start" is the first sample
    once the loop runs (the world, the models and the detector are built by then), so that
    growth is what the run itself added."""
    if not samples:
        return {}
    running = samples[1:] or samples
    rss = [sample["rss_mb"] for sample in running]
    return {
        "rss_start_mb": rss[0],
        "rss_end_mb": rss[-1],
        "rss_growth_mb": round(rss[-1] - rss[0], 2),
        "rss_peak_mb": max(rss),
        "memory_samples": len(samples),
    }


def read_memory(folder: Path) -> dict[str, Any] | None:
    """The memory figures of a run folder's memory.json, or None when it has none (a run
    `bnet run` made) or it is unreadable."""
    try:
        document = json.loads((folder / MEMORY_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(document, dict):
        return None
    keys = ("rss_start_mb", "rss_end_mb", "rss_growth_mb", "rss_peak_mb", "memory_samples")
    if not all(isinstance(document.get(key), int | float) for key in keys):
        return None
    return {key: document[key] for key in keys}


def memory_markdown(figures: dict[str, Any]) -> str:
    return (
        "\n## Resident memory\n\n"
        f"{figures['rss_start_mb']:.1f} MiB once the loop ran, {figures['rss_end_mb']:.1f} MiB "
        f"at the end: {figures['rss_growth_mb']:+.1f} MiB (peak {figures['rss_peak_mb']:.1f} "
        f"MiB; {figures['memory_samples']} samples, memory.json).\n"
    )

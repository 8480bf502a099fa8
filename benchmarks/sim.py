"""Real-time factor of the office world: physics as `bnet run`, laser and camera 10 Hz, 320x240.

    python benchmarks/sim.py [--seconds 20] [--latency 0.1] [--repeat 3] [--workers 2]
                             [--physics-hz 120] [--no-detector] [--json]

Runs the same drive through the office corridor, with User1 and User2 walking ahead of the
robot inside the camera's view, several ways in one process: camera off; camera rendered
in-process; camera rendered in `--workers` renderer processes; camera shared between this
process and one renderer process (the `async_render` default layout); and the last two again
with the posture detector run on every frame, as `bnet run` runs it; and camera and camera +
detector again with the raster renderer (`RobotConfig.renderer="raster"`, robots/raster.py).
Prints sim seconds per wall second and CPU milliseconds per sim second for each (the
detector's apart), how long a frame takes to render with either renderer and to detect, and
the raster renderer's speed-up over TinyRenderer measured in this process.  Timings on a
shared machine are noisy: use --repeat and read the best, and the CPU columns.  With --json
the figures are printed once more as one JSON object, the last line, keyed by configuration.

The detector's models are those `bnet run tasks/office.bnet` uses
(`bnet.app.training.models.ensure_models`, the same cache; trained once, a minute or so, if
missing), and User1 and User2 wear the clothes of that program's user1 and user2, so the
models are of the very people in view.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from bnet.app.loop.closed_loop import PHYSICS_HZ
from bnet.perception import GroundCamera, PostureModel, PostureRecognizer
from bnet.robots import (
    At,
    CameraFrame,
    Cue,
    RobotConfig,
    Scenario,
    Simulation,
    WalkTo,
    WorldSpec,
    office_world,
)
from bnet.robots.raster import RasterScene
from bnet.robots.render import RenderRequest, SceneMirror, snapshot
from bnet.robots.sensors import camera_matrices

PROGRAM = Path(__file__).resolve().parent.parent / "tasks" / "office.bnet"
TICK = 0.1  # s of sim time between looks at the camera, as bnet run's control loop

# The users walk east down the corridor a little faster than the robot drives, staying ahead.
SCENARIO = Scenario(
    (
        Cue("User1", At(0.0), (WalkTo(((17.0, 5.3),), speed=0.25),)),
        Cue("User2", At(0.0), (WalkTo(((17.0, 4.7),), speed=0.25),)),
    )
)


@dataclass
class Result:
    factor: float  # sim seconds per wall second
    main_cpu_ms: float  # this process's CPU per sim second (the detector's included)
    worker_cpu_ms: float  # renderer processes' CPU per sim second (0 when in-process)
    detector_cpu_ms: float  # the detector's share of main_cpu_ms (0 without it)
    in_view: dict[str, bool]
    frames: int = 0  # frames the detector was run on
    detected: dict[str, int] = dataclasses.field(default_factory=dict)  # frames per user found


class Detector:
    """The posture recognizer of `bnet run`, run on every new camera frame."""

    def __init__(self, models: list[PostureModel]) -> None:
        self.recognizer = PostureRecognizer.from_models(models)
        self.reset()

    def reset(self) -> None:
        self.recognizer.reset()
        self.cpu = 0.0
        self.frames = 0
        self.detected: dict[str, int] = {}
        self._stamp: float | None = None

    def look(self, frame: CameraFrame | None) -> None:
        if frame is None or frame.stamp == self._stamp:
            return
        self._stamp = frame.stamp
        k = frame.intrinsics
        # As bnet.app.loop.closed_loop does: the frame's own PTZ reading places the floor.
        self.recognizer.camera = GroundCamera(
            width=k.width,
            height_px=k.height,
            focal=k.fx,
            height=frame.height,
            tilt=-frame.tilt,
            cx=k.cx,
            cy=k.cy,
        )
        start = time.process_time()  # the detector's threads too (OpenCV)
        found = self.recognizer.process(frame.rgb)
        self.cpu += time.process_time() - start
        self.frames += 1
        for user in {detection.user for detection in found}:
            self.detected[user] = self.detected.get(user, 0) + 1


def renderer_cpu(sim: Simulation) -> float:
    """CPU seconds the simulation's renderer processes have used so far (0 in-process), read
    from /proc: counted from when they were spawned, interpreter start and imports included,
    so only the difference over a run means anything."""
    total = 0.0
    for pid in sim.renderer_pids():
        with open(f"/proc/{pid}/stat") as stat:
            # After the ")" closing the command name: fields 3.. of proc(5); utime, stime are
            # fields 14 and 15.
            fields = stat.read().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return total


def run(
    config: RobotConfig, seconds: float, world: WorldSpec, detector: Detector | None = None
) -> Result:
    with Simulation(world, config, scenario=SCENARIO, seed=1) as sim:
        sim.robot.set_velocity(0.2, 0.0)
        sim.advance(0.5)  # warm up (and let the renderer processes start)
        if detector is not None:
            detector.reset()
        before = os.times()
        workers_before = renderer_cpu(sim)
        start = time.perf_counter()
        for _ in range(round(seconds / TICK)):
            sim.advance(TICK)
            if detector is not None:
                detector.look(sim.robot.camera())
        wall = time.perf_counter() - start
        after = os.times()
        worker_cpu = renderer_cpu(sim) - workers_before
        in_view = {name: sim.truth.in_camera_view(name) for name in ("User1", "User2")}
    main_cpu = (after.user + after.system) - (before.user + before.system)
    per_sim_s = 1000.0 / seconds
    if detector is None:
        return Result(seconds / wall, main_cpu * per_sim_s, worker_cpu * per_sim_s, 0.0, in_view)
    return Result(
        seconds / wall,
        main_cpu * per_sim_s,
        worker_cpu * per_sim_s,
        detector.cpu * per_sim_s,
        in_view,
        detector.frames,
        dict(detector.detected),
    )


def program_users() -> tuple[list[PostureModel], WorldSpec]:
    """The models `bnet run tasks/office.bnet` uses, from its cache (trained if missing), and
    the office world with User1 and User2 dressed as that program's user1 and user2."""
    from bnet.app.program import load_program
    from bnet.app.training.models import (
        CameraSetup,
        default_cache_dir,
        ensure_models,
        missing_models,
    )
    from bnet.app.wiring.mapping import _clothing

    program = load_program(PROGRAM)
    cache, camera = default_cache_dir(), CameraSetup()
    missing = missing_models(program, cache, camera)
    if missing:
        print(f"training {len(missing)} posture model(s) once, cached in {cache} ...")
    models = ensure_models(program, cache, camera)
    users = {user.name.lower(): user for user in program.users}
    world = office_world()
    people = tuple(
        dataclasses.replace(person, clothing=_clothing(users[person.name.lower()].clothing))
        if person.name.lower() in users
        else person
        for person in world.people
    )
    return models, dataclasses.replace(world, people=people)


def frame_costs(
    world: WorldSpec, models: list[PostureModel] | None, frames: int = 50
) -> tuple[float, float, float]:
    """Milliseconds per frame of the office view with both users in it, rendered by
    TinyRenderer and by the raster renderer (best of `frames` interleaved rounds, so both
    see the same load), and per detector run on that frame (0 without models)."""
    config = RobotConfig(camera_enabled=False)
    with Simulation(world, config, scenario=SCENARIO, seed=1) as sim:
        sim.advance(2.0)
        eye, forward, up = sim.camera_pose()
        k = sim.robot.camera_intrinsics()
        view, projection = camera_matrices(sim.client, eye, forward, up, k, far=30.0)
        poses, wheels = snapshot(sim.client, sim.bodies)
        request = RenderRequest(k, eye, forward, up, view, projection, 30.0, poses, wheels)
        mirror = SceneMirror(world, config.drive)
        raster = RasterScene(world, config.drive)
        rgb = mirror.render(request)[0]
        tiny_best = raster_best = math.inf
        for _ in range(frames):
            start = time.perf_counter()
            mirror.render(request)
            middle = time.perf_counter()
            raster.render(request)
            tiny_best = min(tiny_best, middle - start)
            raster_best = min(raster_best, time.perf_counter() - middle)
        mirror.close()
    tiny_ms, raster_ms = tiny_best * 1000.0, raster_best * 1000.0
    if not models:
        return tiny_ms, raster_ms, 0.0
    detector = Detector(models)
    frame = CameraFrame(0.0, rgb, k, 0.0, 0.0, float(eye[2]))
    start = time.process_time()
    for index in range(frames):
        detector.look(dataclasses.replace(frame, stamp=float(index)))
    return tiny_ms, raster_ms, (time.process_time() - start) / frames * 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="sim seconds per run")
    parser.add_argument(
        "--latency",
        type=float,
        default=None,
        help="camera latency in seconds (default: RobotConfig's)",
    )
    parser.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="runs per layout; the best and the median are shown (the best "
        "is the least disturbed by other jobs)",
    )
    parser.add_argument(
        "--workers", type=int, default=2, help="renderer processes in the all-in-children run"
    )
    parser.add_argument(
        "--physics-hz",
        type=float,
        default=PHYSICS_HZ,
        help=f"physics steps per sim second (default {PHYSICS_HZ:g}, as bnet run steps it)",
    )
    parser.add_argument(
        "--no-detector",
        action="store_true",
        help="leave out the runs with the posture detector (no models needed)",
    )
    parser.add_argument(
        "--json",
        action="store_true",
        help="also print the figures as one JSON object, the last line of output",
    )
    args = parser.parse_args()
    base = RobotConfig(
        physics_hz=args.physics_hz,
        laser_hz=10.0,
        camera_hz=10.0,
        camera_width=320,
        camera_height=240,
    )
    if args.latency is not None:
        base = dataclasses.replace(base, camera_latency=args.latency)
    if args.no_detector:
        models, world = None, office_world()
    else:
        models, world = program_users()
    print(
        f"office world, physics {base.physics_hz:.0f} Hz, laser {base.laser_hz:.0f} Hz, "
        f"sonar {base.sonar_hz:.0f} Hz, camera {base.camera_hz:.0f} Hz "
        f"{base.camera_width}x{base.camera_height}, latency {base.camera_latency:.2f} s, "
        f"{args.seconds:.0f} sim s per run"
    )
    start_load = os.getloadavg()[0]
    tiny_ms, raster_ms, detect_ms = frame_costs(world, models)
    print(
        f"frame: TinyRenderer {tiny_ms:.1f} ms, raster {raster_ms:.1f} ms "
        f"({tiny_ms / raster_ms:.1f}x faster, best of interleaved rounds)"
        + ("" if models is None else f"; detector ({len(models)} models): {detect_ms:.1f} ms CPU")
    )
    figures: dict[str, dict[str, object]] = {
        "frame": {
            "tiny_ms": round(tiny_ms, 2),
            "raster_ms": round(raster_ms, 2),
            "raster_speedup": round(tiny_ms / raster_ms, 2),
            "detector_ms": round(detect_ms, 2),
        }
    }
    in_process = dataclasses.replace(base, async_render=False)
    raster = dataclasses.replace(in_process, renderer="raster")
    shared = dataclasses.replace(base, async_render=True, render_workers=1, render_in_main=True)
    runs: dict[str, tuple[RobotConfig, bool]] = {
        "camera off": (dataclasses.replace(base, camera_enabled=False), False),
        "camera tiny, in-process": (in_process, False),
        f"camera tiny, {args.workers} renderer processes": (
            dataclasses.replace(base, async_render=True, render_workers=args.workers),
            False,
        ),
        "camera tiny, 1 renderer process + main": (shared, False),
        "camera raster, in-process": (raster, False),
    }
    if models is not None:
        runs["camera+detector tiny, in-process"] = (in_process, True)
        runs["camera+detector tiny, 1 renderer process + main"] = (shared, True)
        # This process now also detects: the renderer process may take the whole frame.
        runs["camera+detector tiny, 1 renderer process"] = (
            dataclasses.replace(shared, render_in_main=False),
            True,
        )
        runs["camera+detector raster, in-process"] = (raster, True)
    detector = None if models is None else Detector(models)
    print(f"  {'':48s} {'real-time factor':>17s} {'CPU ms per sim s':>33s}")
    print(
        f"  {'':48s} {'best':>8s} {'median':>8s} {'main':>10s} {'detector':>10s} {'renderers':>11s}"
    )
    loads = []
    for label, (config, detecting) in runs.items():
        results = []
        for _ in range(max(1, args.repeat)):
            results.append(run(config, args.seconds, world, detector if detecting else None))
            loads.append(os.getloadavg()[0])
        results.sort(key=lambda r: r.factor)
        best, median = results[-1], results[len(results) // 2]
        seen = ", ".join(n for n, visible in best.in_view.items() if visible) or "nobody"
        found = "".join(
            f", {user} found in {count}/{best.frames}"
            for user, count in sorted(best.detected.items())
        )
        print(
            f"  {label:48s} {best.factor:7.1f}x {median.factor:7.1f}x "
            f"{best.main_cpu_ms:10.0f} {best.detector_cpu_ms:10.0f} "
            f"{best.worker_cpu_ms:11.0f}   (in view: {seen}{found})"
        )
        figures[label] = {
            "real_time_factor": round(best.factor, 2),
            "median_real_time_factor": round(median.factor, 2),
            "main_cpu_ms_per_sim_s": round(best.main_cpu_ms, 1),
            "detector_cpu_ms_per_sim_s": round(best.detector_cpu_ms, 1),
            "renderer_cpu_ms_per_sim_s": round(best.worker_cpu_ms, 1),
            "frames": best.frames,
            "detected": dict(sorted(best.detected.items())),
        }
    print(
        f"1-minute load average: {start_load:.2f} at the start, {min(loads):.2f}-"
        f"{max(loads):.2f} after each run, this benchmark's own processes included (this "
        f"machine has {os.cpu_count()} cores; other jobs slow the renderer processes most)"
    )
    if args.json:
        print(json.dumps(figures))


def python_output_only() -> None:
    """pybullet prints "argv[0]=" on descriptor 1 at every connect, between the table's
    rows: keep `print` on the real standard output and send descriptor 1 to /dev/null."""
    sys.stdout.flush()
    sys.stdout = os.fdopen(os.dup(1), "w", buffering=1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.close(devnull)


if __name__ == "__main__":
    python_output_only()
    main()

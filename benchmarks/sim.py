"""Real-time factor of the office world: physics 240 Hz, laser 10 Hz, camera 10 Hz 320x240.

    python benchmarks/sim.py [--seconds 20] [--latency 0.1] [--repeat 3] [--workers 2]

Runs the same drive through the office corridor, with User1 and User2 walking ahead of the
robot inside the camera's view, several ways in one process: camera off; camera rendered
in-process; camera rendered in `--workers` renderer processes; camera shared between this
process and one renderer process (the `async_render` default).  Prints sim seconds per wall
second and CPU milliseconds per sim second for each, and how long a frame takes to render.
Timings on a shared machine are noisy: use --repeat and read the best, and the CPU columns.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time
from dataclasses import dataclass

from bnet.robots import At, Cue, RobotConfig, Scenario, Simulation, WalkTo, office_world
from bnet.robots.render import RenderRequest, SceneMirror, snapshot
from bnet.robots.sensors import camera_matrices

# The users walk east down the corridor a little faster than the robot drives, staying ahead.
SCENARIO = Scenario((
    Cue("User1", At(0.0), (WalkTo(((17.0, 5.3),), speed=0.25),)),
    Cue("User2", At(0.0), (WalkTo(((17.0, 4.7),), speed=0.25),)),
))


@dataclass
class Result:
    factor: float  # sim seconds per wall second
    main_cpu_ms: float  # this process's CPU per sim second
    worker_cpu_ms: float  # renderer processes' CPU per sim second (0 when in-process)
    in_view: dict[str, bool]


def run(config: RobotConfig, seconds: float) -> Result:
    with Simulation(office_world(), config, scenario=SCENARIO, seed=1) as sim:
        sim.robot.set_velocity(0.2, 0.0)
        sim.advance(0.5)  # warm up (and let the renderer processes start)
        before = os.times()
        start = time.perf_counter()
        sim.advance(seconds)
        wall = time.perf_counter() - start
        after_main = os.times()
        in_view = {name: sim.truth.in_camera_view(name) for name in ("User1", "User2")}
        children_before = before.children_user + before.children_system
    # Closing joined the renderer processes, so their CPU time is now counted as children's;
    # their warm-up (world build) is included, a few tens of ms.
    after = os.times()
    main_cpu = (after_main.user + after_main.system) - (before.user + before.system)
    worker_cpu = after.children_user + after.children_system - children_before
    return Result(seconds / wall, main_cpu / seconds * 1000, worker_cpu / seconds * 1000,
                  in_view)


def render_cost(frames: int = 50) -> float:
    """Milliseconds per TinyRenderer frame of the office view at the start, in this process."""
    config = RobotConfig(camera_enabled=False)
    with Simulation(office_world(), config, seed=1) as sim:
        eye, forward, up = sim._camera_pose()
        k = sim._intrinsics()
        view, projection = camera_matrices(sim.client, eye, forward, up, k, far=30.0)
        poses, wheels = snapshot(sim.client, sim._bodies)
        request = RenderRequest(k, eye, forward, up, view, projection, 30.0, poses, wheels)
        mirror = SceneMirror(office_world(), config.drive)
        mirror.render(request)
        start = time.perf_counter()
        for _ in range(frames):
            mirror.render(request)
        elapsed = time.perf_counter() - start
        mirror.close()
        return elapsed / frames * 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="sim seconds per run")
    parser.add_argument("--latency", type=float, default=None,
                        help="camera latency in seconds (default: RobotConfig's)")
    parser.add_argument("--repeat", type=int, default=1,
                        help="runs per layout; the best and the median are shown (the best "
                             "is the least disturbed by other jobs)")
    parser.add_argument("--workers", type=int, default=2,
                        help="renderer processes in the all-in-children run")
    args = parser.parse_args()
    base = RobotConfig(physics_hz=240.0, laser_hz=10.0, camera_hz=10.0, camera_width=320,
                       camera_height=240)
    if args.latency is not None:
        base = dataclasses.replace(base, camera_latency=args.latency)
    print(f"office world, physics {base.physics_hz:.0f} Hz, laser {base.laser_hz:.0f} Hz, "
          f"sonar {base.sonar_hz:.0f} Hz, camera {base.camera_hz:.0f} Hz "
          f"{base.camera_width}x{base.camera_height}, latency {base.camera_latency:.2f} s, "
          f"{args.seconds:.0f} sim s per run")
    print(f"TinyRenderer frame: {render_cost():.1f} ms")
    runs = {
        "camera off": dataclasses.replace(base, camera_enabled=False),
        "camera, rendered in-process": dataclasses.replace(base, async_render=False),
        f"camera, {args.workers} renderer processes": dataclasses.replace(
            base, async_render=True, render_workers=args.workers),
        "camera, 1 renderer process + main": dataclasses.replace(
            base, async_render=True, render_workers=1, render_in_main=True),
    }
    print(f"  {'':34s} {'real-time factor':>17s} {'CPU ms per sim s':>22s}")
    print(f"  {'':34s} {'best':>8s} {'median':>8s} {'main':>10s} {'renderers':>11s}")
    for label, config in runs.items():
        results = sorted((run(config, args.seconds) for _ in range(max(1, args.repeat))),
                         key=lambda r: r.factor)
        best, median = results[-1], results[len(results) // 2]
        seen = ", ".join(n for n, visible in best.in_view.items() if visible) or "nobody"
        print(f"  {label:34s} {best.factor:7.1f}x {median.factor:7.1f}x "
              f"{best.main_cpu_ms:10.0f} {best.worker_cpu_ms:11.0f}   (in view: {seen})")
    load = os.getloadavg()
    print(f"load average before the last run's end: {load[0]:.2f} (this machine has "
          f"{os.cpu_count()} cores; other jobs slow the renderer processes most)")


if __name__ == "__main__":
    main()

"""Real-time factor of the office world: physics 240 Hz, laser 10 Hz, camera 10 Hz 320x240.

    python benchmarks/sim.py [--seconds 20] [--latency 0.1]

Runs the same drive through the office corridor, with User1 and User2 walking ahead of the
robot inside the camera's view, three ways in one process: camera off, camera rendered
in-process, camera rendered in a second process.  Prints sim seconds per wall second for each
and how long a frame takes to render.  Timings on a shared machine are noisy: run it twice.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from bnet.robots import At, Cue, RobotConfig, Scenario, Simulation, WalkTo, office_world
from bnet.robots.render import RenderRequest, painter_for, render_rgb, snapshot
from bnet.robots.sensors import camera_matrices

# The users walk east down the corridor a little faster than the robot drives, staying ahead.
SCENARIO = Scenario((
    Cue("User1", At(0.0), (WalkTo(((17.0, 5.3),), speed=0.25),)),
    Cue("User2", At(0.0), (WalkTo(((17.0, 4.7),), speed=0.25),)),
))


def run(config: RobotConfig, seconds: float) -> tuple[float, dict[str, bool]]:
    with Simulation(office_world(), config, scenario=SCENARIO, seed=1) as sim:
        sim.robot.set_velocity(0.2, 0.0)
        sim.advance(0.5)  # warm up (and let the renderer process start)
        start = time.perf_counter()
        sim.advance(seconds)
        wall = time.perf_counter() - start
        in_view = {name: sim.truth.in_camera_view(name) for name in ("User1", "User2")}
    return seconds / wall, in_view


def render_cost(frames: int = 50) -> float:
    """Milliseconds per TinyRenderer frame of the office view, in this process."""
    with Simulation(office_world(), RobotConfig(camera_enabled=False), seed=1) as sim:
        eye, forward, up = sim._camera_pose()
        k = sim._intrinsics()
        view, projection = camera_matrices(sim.client, eye, forward, up, k, far=30.0)
        poses, wheels = snapshot(sim.client, sim._bodies)
        request = RenderRequest(k, eye, forward, up, view, projection, 30.0, poses, wheels)
        floor = painter_for(sim._bodies.scene)
        render_rgb(sim.client, request, floor)
        start = time.perf_counter()
        for _ in range(frames):
            render_rgb(sim.client, request, floor)
        return (time.perf_counter() - start) / frames * 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="sim seconds per run")
    parser.add_argument("--latency", type=float, default=None,
                        help="camera latency in seconds (default: RobotConfig's)")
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
        "camera, renderer process": dataclasses.replace(base, async_render=True),
    }
    for label, config in runs.items():
        factor, in_view = run(config, args.seconds)
        seen = ", ".join(name for name, visible in in_view.items() if visible) or "nobody"
        print(f"  {label:30s} {factor:6.1f}x real time   (in view at the end: {seen})")
    _ = np  # numpy is imported for the renderer's arrays


if __name__ == "__main__":
    main()

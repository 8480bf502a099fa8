"""The simulated world: it owns the physics client's time step and every rate.

`Simulation` steps physics at `RobotConfig.physics_hz`, moves people and plays the scenario at
`people_hz`, and samples each sensor at its own rate.  The runtime gets `Simulation.robot`, a
`RobotHandle` offering commands and the latest sensor readings only; evaluation gets
`Simulation.truth`, and tests and evaluation the true camera pose (`camera_pose`) and the
physics bodies (`bodies`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from bnet.common.errors import BnetError

from .lighting import LIGHTING_PRESETS, Lighting, resolve_lighting
from .noise import generator
from .people import HIDDEN_AT, PUT_AWAY_AT, RECEIVE_REACH
from .pioneer import PoseEstimator, WheelOdometry
from .raster import RasterRenderer
from .readings import (
    CameraFrame,
    CameraIntrinsics,
    GripperState,
    LaserScan,
    Odometry,
    PoseEstimate,
    PtzState,
    SonarReadings,
)
from .render import (
    Bodies,
    InlineRenderer,
    ProcessRenderer,
    Renderer,
    RenderRequest,
    build_bodies,
    snapshot,
)
from .scenario import Event, Scenario, ScenarioRunner, validate_scenario
from .sensors import (
    Gripper,
    Laser,
    PtzHead,
    SonarRings,
    camera_matrices,
    camera_pose,
    intrinsics_for,
)
from .specs import RobotConfig, WorldSpec, validate_world
from .truth import GroundTruth
from .walkable import WalkableGrid

CAMERA_FAR = 30.0
# s after the gripper lets go during which a person waiting for the object takes it (it has
# fallen and settled by then; one not taken lies where it fell).
HANDOVER_WINDOW = 1.0


class _Rate:
    """Fires on the physics steps where floor(step * hz / physics_hz) increases."""

    def __init__(self, hz: float, physics_hz: float) -> None:
        self.ratio = hz / physics_hz

    def due(self, step: int) -> bool:
        return math.floor(step * self.ratio + 1e-9) > math.floor((step - 1) * self.ratio + 1e-9)


@dataclass
class _Exposure:
    deliver_at: int
    stamp: float
    pan: float
    tilt: float
    height: float
    intrinsics: CameraIntrinsics


class RobotHandle:
    """What the robot's controller may touch: commands and the latest readings.

    Readings are None until the sensor first fires.  Nothing here exposes ground truth.
    """

    def __init__(self, sim: Simulation) -> None:
        self._sim = sim

    @property
    def time(self) -> float:
        """Simulation time in seconds."""
        return self._sim.time

    def set_velocity(self, forward_m_s: float, turn_rad_s: float) -> None:
        """Forward speed (m/s) and turn rate (rad/s, positive = counter-clockwise)."""
        self._sim._bodies.robot.set_velocity(forward_m_s, turn_rad_s)

    def stop(self) -> None:
        self.set_velocity(0.0, 0.0)

    def point_camera(self, pan: float, tilt: float) -> None:
        """Move the PTZ head toward `pan`, `tilt` (rad) at its speed limits."""
        self._sim._ptz.point(pan, tilt)

    def set_camera_rate(self, hz: float) -> None:
        """Expose camera frames at `hz` from now on (at most the physics rate)."""
        self._sim._set_camera_rate(hz)

    def zoom_camera(self, hfov: float) -> None:
        """Change the horizontal field of view (rad) at the zoom speed limit."""
        self._sim._ptz.zoom(hfov)

    def ptz(self) -> PtzState:
        return self._sim._ptz.state()

    def pick_up(self) -> bool:
        """Close the gripper; an object within reach is held once it has closed."""
        return self._sim._gripper.request("pick_up", self._sim.time)

    def drop(self) -> bool:
        """Open the gripper, releasing what it holds."""
        return self._sim._gripper.request("drop", self._sim.time)

    def laser(self) -> LaserScan | None:
        return self._sim._laser.latest

    def sonar(self) -> SonarReadings | None:
        return self._sim._sonar.latest

    def camera(self) -> CameraFrame | None:
        return self._sim._frame

    def camera_intrinsics(self) -> CameraIntrinsics:
        """Intrinsics at the current zoom."""
        return self._sim._intrinsics()

    def odometry(self) -> Odometry:
        return self._sim._odometry.latest

    def pose_estimate(self) -> PoseEstimate | None:
        return self._sim._pose.latest

    def gripper(self) -> GripperState:
        return self._sim._gripper_state

    def notify(self, event: Event) -> None:
        """Report a robot event (forwarded to the scenario)."""
        self._sim.notify(event)


class Simulation:
    """A world built from a `WorldSpec`, a Pioneer 3DX, people and an optional scenario.

    `client` injects a physics client, which the simulation resets and then owns the contents
    of (a fresh DIRECT one by default, disconnected by `close`; `gui=True` opens the pybullet
    GUI instead).  `reset(seed=...)` rebuilds everything; one seed fixes every noise
    source.  With `config.async_render` the camera is rendered in a second process.

    `lighting` (a `Lighting`, or a preset's name from `LIGHTING_PRESETS`) lights the camera's
    scene from time 0; `set_lighting` changes it mid-run.  It is the world's, not the
    robot's: nothing on `RobotHandle` reveals it.
    """

    def __init__(
        self,
        world: WorldSpec,
        config: RobotConfig | None = None,
        *,
        scenario: Scenario | None = None,
        seed: int = 0,
        client: BulletClient | None = None,
        gui: bool = False,
        truth_path: str | Path | None = None,
        truth_hz: float = 10.0,
        lighting: Lighting | str = "default",
    ) -> None:
        self.world = world
        self._owns_client = False
        self.config = config or RobotConfig()
        validate_world(world)
        self.config.validate()
        # `reset` comes back to this, so that a reset run replays the same frames.
        self._initial_lighting = resolve_lighting(lighting)
        self._lighting = self._initial_lighting
        self.scenario = scenario or Scenario()
        validate_scenario(self.scenario, world)
        if client is None:
            if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
                # pybullet's GUI calls exit() when it cannot reach an X server.
                raise BnetError(
                    "cannot open the pybullet GUI: no display (DISPLAY is unset)",
                    hint="run headless (gui=False) or set DISPLAY",
                )
            mode = pybullet.GUI if gui else pybullet.DIRECT
            self._owns_client = True
            try:
                client = BulletClient(connection_mode=mode)
            except pybullet.error as error:
                raise BnetError(
                    f"cannot open a pybullet {'GUI' if gui else 'DIRECT'} client: {error}",
                    hint="use gui=False without a display",
                ) from None
        self.client = client
        self._gui = gui
        self._truth_path = truth_path
        self._truth_rate = _Rate(truth_hz, self.config.physics_hz)
        self._renderer: Renderer | None = None
        # Where people may walk (obstacles grown by their clearance) and see (not grown).
        self._walkable = WalkableGrid(world)
        self._sight = WalkableGrid(world, clearance=0.0)
        self.truth: GroundTruth
        self.robot = RobotHandle(self)
        self.reset(seed=seed)

    # ------------------------------------------------------------------ lifecycle

    def reset(self, seed: int | None = None) -> None:
        """Rebuild the world at time 0.  A new `seed` reseeds every noise source."""
        if seed is not None:
            self.seed = seed
        cfg = self.config
        c = self.client
        if hasattr(self, "truth"):
            self.truth.close()
        c.resetSimulation()
        c.setGravity(0, 0, -9.81)
        c.setTimeStep(1.0 / cfg.physics_hz)
        # 50 solver iterations: with the default 10 the wheel motors track their targets
        # poorly (0.5 deg/m of curve at 0.5 m/s, 13 % short at 1 m/s; see docs/robots.md).
        c.setPhysicsEngineParameter(numSolverIterations=50)
        self.dt = 1.0 / cfg.physics_hz
        self.steps = 0
        self._lighting = self._initial_lighting
        self._bodies: Bodies = build_bodies(c, self.world, cfg.drive, floor_visual=self._gui)
        # Bound once: BulletClient builds a new partial on every attribute access.
        self._step_physics = c.stepSimulation
        self._reset_pose = c.resetBasePositionAndOrientation
        robot = self._bodies.robot
        noise = cfg.noise
        self._laser = Laser(
            c, robot, cfg.laser_max_range, noise.laser_range, generator(self.seed, "laser")
        )
        self._sonar = SonarRings(
            c, robot, cfg.sonar_max_range, noise.sonar_range, generator(self.seed, "sonar")
        )
        self._odometry = WheelOdometry(robot, noise, generator(self.seed, "odometry"))
        self._pose = PoseEstimator(robot, noise, generator(self.seed, "pose"))
        self._camera_rng = generator(self.seed, "camera")
        self._ptz = PtzHead(math.radians(cfg.camera_hfov_deg))
        self._gripper = Gripper(c, robot, cfg.gripper_reach, cfg.gripper_time)
        self._holders: dict[str, str | None] = {}
        self._let_go: dict[str, float] = {}  # released by the robot: when, for a hand-over
        for obj in self.world.objects:
            self._holders[obj.name] = obj.held_by
            if obj.held_by is not None:
                self._bodies.people[obj.held_by].give(obj.name)
                self._set_held(obj.name, True)
        self._frame: CameraFrame | None = None
        self._exposures: list[_Exposure] = []
        self._rates = {
            name: _Rate(getattr(cfg, f"{name}_hz"), cfg.physics_hz)
            for name in ("laser", "sonar", "camera", "odometry", "pose", "people")
        }
        self._latency_steps = round(cfg.camera_latency * cfg.physics_hz)
        self.truth = GroundTruth(self, self._truth_path)
        self._runner = ScenarioRunner(
            self.scenario,
            self.world,
            self._bodies.people,
            self._robot_xy,
            self.truth.record,
            self._walkable,
            self._sight,
            robot_yaw=self._robot_yaw,
            in_view=self.truth.in_camera_view,
        )
        if cfg.camera_enabled:
            if self._renderer is None:
                self._renderer = self._new_renderer()
            else:
                self._renderer.rebuild(self.world, cfg.drive)
        self._place_held_objects()
        self._gripper_state = self._gripper.state(
            0.0, self._gripper.candidate(self._free_objects()) is not None
        )
        self._sample_sensors()

    def _new_renderer(self) -> Renderer:
        cfg = self.config
        if cfg.renderer == "raster":
            return RasterRenderer(self.world, cfg.drive)
        if cfg.async_render:
            return ProcessRenderer(
                self.world, cfg.drive, cfg.render_workers, share_main=cfg.render_in_main
            )
        return InlineRenderer(self.world, cfg.drive)

    @property
    def lighting(self) -> Lighting:
        """The lighting of the frames exposed from now on."""
        return self._lighting

    def set_lighting(self, lighting: Lighting | str) -> None:
        """Light the scene with `lighting` (or the preset of that name) from the next
        exposure on; frames already exposed keep the light they were taken in.  The change is
        written to the ground truth, so an evaluation can split its results by lighting."""
        self._lighting = resolve_lighting(lighting)
        name = next(
            (key for key, value in LIGHTING_PRESETS.items() if value == self._lighting), None
        )
        self.truth.record(
            {
                "t": self.time,
                "kind": "lighting",
                "preset": name,
                **dataclasses.asdict(self._lighting),
            }
        )

    def close(self) -> None:
        """Stop renderer processes, close the truth file, and disconnect the physics client
        if this simulation made it (an injected client is left connected)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.truth.close()
        if self._owns_client:
            self._owns_client = False
            with contextlib.suppress(pybullet.error):
                self.client.disconnect()

    def __enter__(self) -> Simulation:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ time

    @property
    def time(self) -> float:
        return self.steps * self.dt

    @property
    def bodies(self) -> Bodies:
        """The physics bodies (scene, robot, people), rebuilt by `reset`: ground truth and
        direct control for tests and evaluation, never the robot's decision path."""
        return self._bodies

    def renderer_pids(self) -> tuple[int, ...]:
        """The camera's renderer processes (none when it renders in this process or is
        off), for measuring what they cost."""
        return () if self._renderer is None else self._renderer.pids()

    def object_holder(self, name: str) -> str | None:
        """Who holds object `name`: "robot", a person's name, or None when it lies free."""
        return self._holders.get(name)

    @property
    def gripper_object(self) -> str | None:
        """The object between the robot's closed paddles (ground truth), or None."""
        return self._gripper.held

    @property
    def scenario_finished(self) -> bool:
        """Every cue of the scenario has fired and been played to its end."""
        return len(self._runner.finished_cues) == len(self.scenario.cues)

    def notify(self, event: Event) -> None:
        """People hear a sound the robot plays, ``("sound", cue, user)`` (see
        `robots.scenario.Event`)."""
        self._runner.notify(tuple(event), self.time)

    def advance(self, seconds: float) -> None:
        """Step physics for `seconds` of simulated time (rounded to whole steps)."""
        for _ in range(max(0, round(seconds * self.config.physics_hz))):
            self.step()

    def step(self) -> None:
        """One physics step, then whatever people, scenario and sensors are due."""
        robot = self._bodies.robot
        robot.apply_drive(self.dt)
        self._step_physics()
        self.steps += 1
        self._ptz.update(self.dt)
        rates = self._rates
        people_due = rates["people"].due(self.steps)
        if people_due:
            now = self.time
            self._runner.update(now)
            people_dt = 1.0 / self.config.people_hz
            for person in self._bodies.people.values():
                person.update(people_dt)
        self._place_held_objects(people_moved=people_due)
        self._update_gripper()
        if self._let_go:
            self._hand_to_receivers()
        self._sample_sensors()
        if self._truth_rate.due(self.steps):
            self.truth.snapshot(self.time)

    def _sample_sensors(self) -> None:
        step, now, rates = self.steps, self.time, self._rates
        if step == 0 or rates["odometry"].due(step):
            self._odometry.update(now)
        if step == 0 or rates["pose"].due(step):
            self._pose.update(now)
        if step == 0 or rates["laser"].due(step):
            self._laser.scan(now)
        if step == 0 or rates["sonar"].due(step):
            self._sonar.ping(now)
        if self._renderer is None:
            return
        if step == 0 or rates["camera"].due(step):
            self._expose(now)
        while self._exposures and self._exposures[0].deliver_at <= step:
            self._deliver(self._exposures.pop(0))

    # ------------------------------------------------------------------ camera

    def _set_camera_rate(self, hz: float) -> None:
        if not 0.0 < hz <= self.config.physics_hz:
            raise BnetError(
                f"the camera rate must lie in (0, {self.config.physics_hz:g}] Hz, got {hz}"
            )
        self._rates["camera"] = _Rate(hz, self.config.physics_hz)

    def _intrinsics(self) -> CameraIntrinsics:
        return intrinsics_for(self.config.camera_width, self.config.camera_height, self._ptz.hfov)

    def camera_pose(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The camera's true optical centre, viewing direction and up vector (world frame,
        (3,) each): ground truth, body pitch included, for evaluation and tests.  The robot's
        own belief is the frame's `pan`, `tilt` and `height` (`RobotHandle.camera`)."""
        return camera_pose(self.client, self._bodies.robot, self._ptz.pan, self._ptz.tilt)

    def _expose(self, now: float) -> None:
        assert self._renderer is not None
        eye, forward, up = self.camera_pose()
        intrinsics = self._intrinsics()
        view, projection = camera_matrices(
            self.client, eye, forward, up, intrinsics, far=CAMERA_FAR
        )
        poses, wheels = snapshot(self.client, self._bodies)
        self._renderer.submit(
            RenderRequest(
                intrinsics,
                eye,
                forward,
                up,
                view,
                projection,
                CAMERA_FAR,
                poses,
                wheels,
                self._lighting,
            )
        )
        # What the robot knows of its camera's pose: the PTZ head's readings (relative to the
        # body) and the calibrated mount height.  Not the body's pitch: the P3DX has no tilt
        # sensor, so the 0.1-0.3 deg it rocks nose-up is an error of the readings, as on the
        # real robot (docs/robots.md, "Camera pose").
        self._exposures.append(
            _Exposure(
                self.steps + self._latency_steps,
                now,
                self._ptz.pan,
                self._ptz.tilt,
                self._bodies.robot.camera_mount_height,
                intrinsics,
            )
        )

    def _deliver(self, exposure: _Exposure) -> None:
        assert self._renderer is not None
        rgb = self._renderer.collect()
        sigma = self.config.noise.camera_pixel
        if sigma > 0:
            noisy = rgb.astype(np.float32) + self._camera_rng.normal(0.0, sigma, rgb.shape)
            rgb = np.clip(noisy, 0, 255).astype(np.uint8)
        rgb.setflags(write=False)
        self._frame = CameraFrame(
            exposure.stamp, rgb, exposure.intrinsics, exposure.pan, exposure.tilt, exposure.height
        )

    # ------------------------------------------------------------------ gripper, objects

    def _robot_xy(self) -> tuple[float, float]:
        pose = self._bodies.robot.true_pose()
        return pose.x, pose.y

    def _robot_yaw(self) -> float:
        return self._bodies.robot.true_pose().yaw

    def _free_objects(self) -> dict[str, int]:
        return {
            name: body
            for name, body in self._bodies.scene.objects.items()
            if self._holders.get(name) != "robot"
        }

    def _update_gripper(self) -> None:
        """Finish a pending gripper action; refresh the gripper reading (its `in_reach`
        break-beam is sampled at the odometry rate, like the rest of the P3DX's SIP packet,
        and whenever the paddles finish moving)."""
        now = self.time
        action = self._gripper.due(now)
        if action == "pick_up" and self._gripper.held is None:
            name = self._gripper.candidate(self._free_objects())
            if name is None:
                self._gripper.closed = True
            else:
                holder = self._holders.get(name)
                if holder is not None:
                    self._bodies.people[holder].hand_over()
                self._set_held(name, True)
                spec = next(obj for obj in self.world.objects if obj.name == name)
                self._gripper.attach(name, spec.size)
                self._holders[name] = "robot"
                self.truth.record({"t": now, "kind": "picked_up", "object": name, "from": holder})
                self._runner.notify(("carries", name), now)  # people see what it holds
        elif action == "pick_up":
            self._gripper.closed = True
        elif action == "drop":
            name = self._gripper.release()
            if name is not None:
                self._holders[name] = None
                self._set_held(name, False)
                self._let_go[name] = now
                self.truth.record({"t": now, "kind": "dropped", "object": name})
        if action is not None or self.steps == 0 or self._rates["odometry"].due(self.steps):
            in_reach = (
                self._gripper.held is None
                and self._gripper.candidate(self._free_objects()) is not None
            )
            self._gripper_state = self._gripper.state(now, in_reach)
        elif self._gripper.moving != self._gripper_state.moving:
            self._gripper_state = self._gripper.state(now, self._gripper_state.in_reach)

    def _hand_to_receivers(self) -> None:
        """A person waiting to be handed something takes what the robot has just let go of
        within their reach (the nearest such person) and puts it away; what nobody takes
        within `HANDOVER_WINDOW` of its release stays where it fell."""
        now = self.time
        for name, released in list(self._let_go.items()):
            if now - released > HANDOVER_WINDOW:
                del self._let_go[name]
                continue
            body = self._bodies.scene.objects[name]
            (x, y, _), _ = self.client.getBasePositionAndOrientation(body)
            reached = [
                (gap, p.spec.name)
                for p in self._bodies.people.values()
                if p.receiving
                and p.present
                and (gap := math.hypot(x - p.x, y - p.y)) <= RECEIVE_REACH
            ]
            if not reached:
                continue
            person = self._bodies.people[min(reached)[1]]
            del self._let_go[name]
            self._holders[name] = person.spec.name
            person.received.append(name)
            self._set_held(name, True)
            self._reset_pose(body, PUT_AWAY_AT, (0, 0, 0, 1))
            self.truth.record(
                {"t": now, "kind": "handed_over", "object": name, "to": person.spec.name}
            )

    def _set_held(self, name: str, held: bool) -> None:
        """A held object is made static (mass 0) so it floats where it is put; released, it
        gets its mass back and falls."""
        body = self._bodies.scene.objects[name]
        mass = 0.0 if held else next(o.mass for o in self.world.objects if o.name == name)
        self.client.changeDynamics(body, -1, mass=mass)
        if not held:
            self.client.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0))

    def _place_held_objects(self, people_moved: bool = True) -> None:
        """Held objects follow the gripper (every step) or a person's hands (when people
        move), kinematically."""
        reset = self._reset_pose
        held = self._gripper.held
        if held is not None:
            reset(self._bodies.scene.objects[held], *self._gripper.held_pose())
        if not people_moved:
            return
        for person in self._bodies.people.values():
            for index, name in enumerate(person.carried):  # put away until it is offered
                hidden = (PUT_AWAY_AT[0] - index, PUT_AWAY_AT[1] + 3.0, PUT_AWAY_AT[2])
                reset(self._bodies.scene.objects[name], hidden, (0, 0, 0, 1))
            if person.holding is None:
                continue
            body = self._bodies.scene.objects[person.holding]
            if not person.present:
                reset(body, (HIDDEN_AT[0] - 5.0, HIDDEN_AT[1], HIDDEN_AT[2]), (0, 0, 0, 1))
                continue
            pose = person.held_object_pose()
            if person.holding_out:
                pose = self._gripper.offer_pose(pose[0], (person.x, person.y)) or pose
            reset(body, *pose)

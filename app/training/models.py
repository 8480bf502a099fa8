"""Posture models for a program's users, trained in the simulator and cached on disk.

Section V.C of the paper: each user shows each posture to a stationary robot, moving about in
front of it, and a model is trained from the segmented frames until it is stable.  Here the
user is a simulated figure in a plain studio world; a model file is kept per user and
posture under a folder named by a hash of everything the model depends on (the clothing,
the posture, the camera and this training procedure), so a second run starts at once.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Literal

from bnet import ir
from bnet.app.wiring.camera import ground_camera
from bnet.app.wiring.mapping import _clothing
from bnet.common.errors import BnetError
from bnet.perception.model import PostureModel
from bnet.perception.modelfile import load_model, save_model
from bnet.perception.training import PostureTrainer
from bnet.robots import scenario as sim_scenario
from bnet.robots import specs
from bnet.robots.people import Posture
from bnet.robots.simulation import Simulation

# Bump when the studio, the moves or the trainer's settings change: old models are retrained.
TRAINING_PROCEDURE = 9
CAMERA_FPS = 10.0
PTZ_SETTLE_SECONDS = 0.5
BACKGROUND_SECONDS = 1.0
MAX_TRAINING_SECONDS = 40.0

Progress = Callable[[str, float], None]


@dataclass(frozen=True)
class CameraSetup:
    width: int = 320
    height: int = 240
    hfov_deg: float = 48.0
    # The PTZ head looks a little up so that a standing person 4-6 m away fits the frame.
    tilt_deg: float = 10.0
    renderer: Literal["tiny", "raster"] = "raster"
    """Who draws the frames (`RobotConfig.renderer`): models are trained on frames drawn the
    way the runs they serve draw theirs.  The raster renderer draws TinyRenderer's colours
    about five times as fast (docs/robots.md, "Two renderers")."""


def default_cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "bnet" / "posture-models"


def trained_postures(program: ir.Program) -> list[str]:
    """The postures the detector must know: the attention posture and every bound one."""
    postures = {program.interaction.attention_posture}
    for user in program.users:
        postures.update(binding.posture for binding in user.requests)
    return sorted(postures)


def model_key(
    user: ir.User, posture: str, camera: CameraSetup, held: HeldObject | None = None
) -> str:
    document = {
        "procedure": TRAINING_PROCEDURE,
        "clothing": asdict(user.clothing),
        "posture": posture,
        "camera": [camera.width, camera.height, camera.hfov_deg, camera.tilt_deg],
    }
    if camera.renderer != "tiny":  # keys of TinyRenderer models stay what they were
        document["renderer"] = camera.renderer
    if posture == Posture.KNEELING_WITH_OBJECT.value:
        held = held or HeldObject()
        document["held"] = [asdict(held.color), held.size]
    return hashlib.sha256(json.dumps(document, sort_keys=True).encode()).hexdigest()[:16]


HELD_OBJECT_COLOR = ir.Color(r=240, g=220, b=30)
HELD_OBJECT_SIZE = 0.3


@dataclass(frozen=True)
class HeldObject:
    """What a user holds out when kneeling with an object: trained as it will be seen."""

    color: ir.Color = HELD_OBJECT_COLOR
    size: float = HELD_OBJECT_SIZE


def held_object(program: ir.Program, user: ir.User) -> HeldObject:
    """The object the program's worlds give `user` to hold (the first), else the default."""
    for world in program.worlds:
        for obj in world.objects:
            if obj.held_by == user.name:
                return HeldObject(obj.color, obj.size)
    return HeldObject()


def _studio(user: ir.User, posture: Posture, held_spec: HeldObject) -> specs.WorldSpec:
    """A plain room: the robot at one end looking along +x, the user out of view, holding
    an object if the posture is shown with one."""
    held: tuple[specs.CarryObject, ...] = ()
    if posture is Posture.KNEELING_WITH_OBJECT:
        color = held_spec.color
        held = (
            specs.CarryObject(
                "held",
                (5.0, 3.0),
                (color.r / 255, color.g / 255, color.b / 255),
                size=held_spec.size,
                held_by=user.name,
            ),
        )
    return specs.WorldSpec(
        name="training-studio",
        bounds=(0.0, 0.0, 9.0, 6.0),
        robot_start=specs.Pose2D(0.6, 3.0, 0.0),
        # A backdrop tall enough to fill the view: the background model must see a still
        # scene, not the renderer's empty sky.
        walls=(
            specs.Wall((8.8, 0.2), (8.8, 5.8), 0.1, 5.0),
            specs.Wall((0.2, 0.2), (8.8, 0.2), 0.1, 5.0),
            specs.Wall((0.2, 5.8), (8.8, 5.8), 0.1, 5.0),
        ),
        people=(
            specs.PersonSpec(
                name=user.name,
                clothing=_clothing(user.clothing),
                start=(4.0, 3.0),
                yaw=math.pi,
                present=False,
            ),
        ),
        objects=held,
    )


def _moves(posture: Posture) -> tuple[sim_scenario.Action, ...]:
    """The user steps into view, then shows the posture at several places and headings, 3.7
    to 5.0 m from the camera: where users present themselves (nearer, the feet leave the
    frame).

    Each posture is shown as it will be seen: kneeling and arms up are held toward the robot;
    standing, which users also do while walking about, is held for 1 s and then walked
    across the view (seen from the side, turned up to 90 degrees), as the paper trains while
    the person moves freely."""
    spots = [(4.9, 3.0), (5.4, 2.5), (4.4, 3.4), (5.6, 3.3), (5.1, 2.7), (4.6, 3.1)]
    actions: list[sim_scenario.Action] = []
    walking = posture is Posture.STANDING
    for index, (x, y) in enumerate(spots * (2 if walking else 3)):
        yaw = math.pi + (0.5 if index % 2 else -0.5) * (index % 3) / 2
        actions.append(sim_scenario.Appear(position=(x, y), yaw=yaw))
        actions.append(sim_scenario.ShowPosture(posture, 1.0 if walking else 2.0))
        if walking:
            across = (x + (0.4 if index % 2 else -0.4), 2.0 if y < 3.0 else 4.0)
            actions.append(sim_scenario.WalkTo(points=(across,)))
    return tuple(actions)


def train_model(
    user: ir.User,
    posture_name: str,
    camera: CameraSetup,
    *,
    progress: Progress | None = None,
    held: HeldObject | None = None,
) -> PostureModel:
    posture = {p.value: p for p in Posture}.get(posture_name)
    if posture is None:
        raise BnetError(f"the simulator cannot show posture '{posture_name}' to train on")
    scenario = sim_scenario.Scenario(
        cues=(
            sim_scenario.Cue(
                user.name, sim_scenario.At(PTZ_SETTLE_SECONDS + BACKGROUND_SECONDS), _moves(posture)
            ),
        ),
        name=f"train {user.name} {posture_name}",
    )
    config = specs.RobotConfig(
        camera_width=camera.width,
        camera_height=camera.height,
        camera_hfov_deg=camera.hfov_deg,
        camera_hz=CAMERA_FPS,
        renderer=camera.renderer,
    )
    trainer = PostureTrainer(
        user.name,
        posture_name,
        fps=CAMERA_FPS,
        warmup_frames=round(BACKGROUND_SECONDS * CAMERA_FPS),
    )
    studio = _studio(user, posture, held or HeldObject())
    with Simulation(studio, config, scenario=scenario, seed=7) as sim:
        sim.robot.point_camera(0.0, math.radians(camera.tilt_deg))
        # The background is learned from a still camera: let the head finish tilting first.
        sim.advance(PTZ_SETTLE_SECONDS)
        last_stamp = None
        while sim.time < MAX_TRAINING_SECONDS:
            sim.advance(1.0 / CAMERA_FPS)
            frame = sim.robot.camera()
            if frame is None or frame.stamp == last_stamp:
                continue
            last_stamp = frame.stamp
            trainer.feed(frame.rgb, ground_camera(frame))
            if progress is not None:
                progress(f"{user.name} {posture_name}", min(1.0, sim.time / MAX_TRAINING_SECONDS))
            if trainer.converged:
                break
    return trainer.finish()


def model_paths(
    program: ir.Program, cache_dir: Path, camera: CameraSetup
) -> list[tuple[ir.User, str, Path]]:
    """Each model the program needs, (user, posture, its file in the cache), in the order
    the detector is given them."""
    paths = []
    for user in program.users:
        held = held_object(program, user)
        for posture in trained_postures(program):
            folder = cache_dir / model_key(user, posture, camera, held)
            paths.append((user, posture, folder / f"{user.name}-{posture}.npz"))
    return paths


def ensure_models(
    program: ir.Program,
    cache_dir: Path,
    camera: CameraSetup,
    *,
    progress: Progress | None = None,
    retrain: bool = False,
) -> list[PostureModel]:
    """Load every model the program needs from the cache, training the missing ones."""
    wanted = model_paths(program, cache_dir, camera)
    # Every cached model is read before any is trained: a damaged one is refused at once,
    # not after minutes of training the others.
    cached = {path: load_model(path) for _, _, path in wanted if path.exists() and not retrain}
    models = []
    for user, posture, path in wanted:
        if path in cached:
            models.append(cached[path])
            continue
        held = held_object(program, user)
        model = train_model(user, posture, camera, progress=progress, held=held)
        if path.exists() and not retrain:
            # Another run trained the same key meanwhile: its model is this one's equal
            # (same inputs, same seed), and it may already be in use.
            models.append(load_model(path))
            continue
        save_model(model, path, overwrite=retrain)
        models.append(model)
    return models


def missing_models(program: ir.Program, cache_dir: Path, camera: CameraSetup) -> Sequence[str]:
    return [
        f"{user.name}/{posture}"
        for user, posture, path in model_paths(program, cache_dir, camera)
        if not path.exists()
    ]

"""The lighting hook: the default is the old light to the byte, presets change what the
camera sees, and every renderer layout agrees under any light."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from robots_helpers import person, quiet_config, room

from bnet.robots import (
    LIGHTING_PRESETS,
    At,
    Cue,
    Lighting,
    RobotConfig,
    Scenario,
    WalkTo,
    WorldError,
    lighting_named,
    office_world,
)

# sha256 of the 12 frames of `_office_frames`, recorded with the code before the lighting
# hook existed (commit 11e58e5).  Pixels of the pybullet build this project pins; a pybullet
# upgrade may legitimately change them: re-record then, with the hook's default.
BEFORE_THE_HOOK = "90bc886563dc32aacd378d57397fb745078839debec87e8640b94b31db4132ec"


def _office_frames(sim) -> list[np.ndarray]:
    sim.robot.set_velocity(0.2, 0.3)
    frames = []
    for _ in range(12):
        sim.advance(0.1)
        frames.append(sim.robot.camera().rgb)
    return frames


def test_default_lighting_gives_the_pixels_of_before_the_hook(make_sim):
    walk = Scenario((Cue("User1", At(0.0), (WalkTo(((17.0, 5.3),), speed=0.25),)),))
    sim = make_sim(office_world(), RobotConfig(), scenario=walk, seed=3)
    digest = hashlib.sha256()
    for frame in _office_frames(sim):
        digest.update(frame.tobytes())
    assert digest.hexdigest() == BEFORE_THE_HOOK


def _camera(**overrides: object) -> RobotConfig:
    return quiet_config(camera_enabled=True, **overrides)


def _frame_under(make_sim, lighting) -> np.ndarray:
    world = room(people=(person(shirt="red", at=(3.5, 2.0)),))
    sim = make_sim(world, _camera(), lighting=lighting)
    sim.advance(0.5)
    return sim.robot.camera().rgb.astype(float)


def test_dim_is_darker_and_warm_side_is_warmer(make_sim):
    default = _frame_under(make_sim, "default")
    dim = _frame_under(make_sim, "dim")
    warm = _frame_under(make_sim, LIGHTING_PRESETS["warm_side"])
    # Half the light: every lit pixel about halves (TinyRenderer truncates to integers).
    assert dim.mean() < 0.6 * default.mean()
    assert np.all(dim <= default)
    # A warm cast: red gains on blue.
    assert (warm[..., 0] - warm[..., 2]).mean() > (default[..., 0] - default[..., 2]).mean() + 10


def test_the_floor_is_painted_in_the_lights_shade(make_sim):
    """The painted floor must follow the light, or a dim room would have a bright floor."""
    default = _frame_under(make_sim, "default")
    dim = _frame_under(make_sim, "dim")
    bottom = (slice(-5, None), slice(150, 170))  # floor just ahead of the robot
    assert dim[bottom].mean() == pytest.approx(default[bottom].mean() / 2, abs=2.0)


@pytest.mark.parametrize("preset", ["dim", "warm_side"])
def test_in_process_and_async_agree_under_changed_light(make_sim, preset):
    world = room(people=(person(shirt="blue", at=(4.0, 2.4)),))
    inline = make_sim(world, _camera(), seed=5)
    other = make_sim(world, _camera(async_render=True), seed=5)
    for sim in (inline, other):
        sim.robot.set_velocity(0.4, 0.2)
        sim.advance(1.0)
    before = inline.robot.camera().rgb.copy()
    for sim in (inline, other):
        sim.set_lighting(preset)  # mid-run: must reach the renderer process too
        sim.advance(1.0)
    a, b = inline.robot.camera(), other.robot.camera()
    assert a.stamp == b.stamp
    assert np.array_equal(a.rgb, b.rgb)
    assert not np.array_equal(a.rgb, before)
    assert inline.lighting == other.lighting == LIGHTING_PRESETS[preset]


def test_a_lighting_change_applies_from_the_next_exposure(make_sim):
    sim = make_sim(room(), _camera(camera_hz=10.0, camera_latency=0.1))
    sim.advance(0.45)  # exposed at 0.4, delivered at 0.5
    sim.set_lighting("dim")
    sim.advance(0.1)
    assert sim.robot.camera().stamp == pytest.approx(0.4)
    lit = sim.robot.camera().rgb.astype(float).mean()
    sim.advance(0.1)  # the frame exposed at 0.5, after the change
    assert sim.robot.camera().rgb.astype(float).mean() < 0.6 * lit
    changes = [r for r in sim.truth.records if r["kind"] == "lighting"]
    assert [(r["t"], r["preset"]) for r in changes] == [(pytest.approx(0.45), "dim")]


def test_reset_replays_the_lighting_the_simulation_began_with(make_sim):
    world = room(people=(person(at=(3.5, 2.0)),))
    sim = make_sim(world, _camera(), lighting="warm_side")
    sim.advance(0.5)
    first = sim.robot.camera().rgb.copy()
    sim.set_lighting("dim")
    sim.reset()
    assert sim.lighting == LIGHTING_PRESETS["warm_side"]
    sim.advance(0.5)
    assert np.array_equal(sim.robot.camera().rgb, first)


def test_unknown_presets_and_bad_settings_are_reported(make_sim):
    with pytest.raises(WorldError, match="no lighting preset 'dimm'") as caught:
        lighting_named("dimm")
    assert caught.value.hint == "did you mean 'dim'?"
    with pytest.raises(WorldError, match="brightness"):
        make_sim(room(), _camera(), lighting=Lighting(brightness=-1.0))
    with pytest.raises(WorldError, match="zero vector"):
        make_sim(room(), _camera(), lighting=Lighting(direction=(0.0, 0.0, 0.0)))
    assert all(not preset.problems() for preset in LIGHTING_PRESETS.values())
    assert LIGHTING_PRESETS["default"] == Lighting()

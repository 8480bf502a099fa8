"""From a unit heading to a differential-drive command."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class DriveConfig:
    """Speed limits and gains of the heading-to-wheels mapping (Pioneer 3DX-like)."""

    max_forward: float = 0.4
    """m/s at zero heading error."""
    max_turn: float = 1.2
    """rad/s, either way."""
    turn_gain: float = 1.5
    """rad/s per radian of heading error."""
    stop_turn_error: float = math.pi / 2
    """Heading error (rad) at and beyond which the robot turns in place."""
    attention_speed: float = 0.3
    """Fraction of the forward speed kept while attending to a standing user."""
    behind_error: float = 3 * math.pi / 4
    """Heading error (rad) beyond which the robot comes about: it turns left on the spot
    until the error is below `about_done_error`."""
    about_done_error: float = math.pi / 2
    back_off_speed: float = 0.15
    """m/s the robot reverses at out of an object it let go, or out of a wedge."""
    wedged_after: float = 8.0
    """Seconds of driving forward without moving 0.15 m or turning 0.35 rad (a door jamb
    against the bumper, the fused field at a standstill) before the robot backs out."""
    back_out_seconds: float = 2.0
    """How long it backs out of a wedge, straight, before its behaviors drive again."""
    blocked_range: float = 0.35
    """m: a laser return this near within 30 degrees of ahead blocks a robot driving forward
    (a person standing against it, whom the fused field pushes into)."""
    blocked_after: float = 3.0
    """Seconds blocked without the front clearing, closing in or turning away before the
    robot asks to pass (the sound `excuse_me`)."""
    excuse_wait: float = 3.0
    """Seconds it stands still after asking, for the way to clear, before it goes around."""
    clear_range: float = 0.8
    """m: the front is clear again when nothing within 30 degrees of ahead is this near."""
    pass_speed: float = 0.2
    """m/s it drives straight ahead, once turned away, to get beside what blocked it ..."""
    pass_seconds: float = 2.5
    """... for this long, before its behaviors drive again."""


def coming_about(heading: tuple[float, float], config: DriveConfig, *, already: bool) -> bool:
    """Whether the robot turns about on the spot this tick.

    A heading behind the robot flips sides with the smallest change (the fused vector of a
    potential field near a wall does), and steering toward whichever side it is on leaves
    the robot rocking in place.  So once the heading is well behind, the robot commits to
    turning left until the heading is comfortably ahead again."""
    x, y = heading
    if x == 0.0 and y == 0.0:
        return False
    error = abs(math.atan2(y, x))
    return error > (config.about_done_error if already else config.behind_error)


def drive(
    heading: tuple[float, float],
    config: DriveConfig,
    *,
    speed_scale: float = 1.0,
    about: bool = False,
) -> tuple[float, float]:
    """(forward m/s, turn rad/s) for a unit heading in the robot frame.  The forward speed
    falls linearly with the heading error and is zero for no heading; `about` turns the
    robot left on the spot (see `coming_about`)."""
    x, y = heading
    if x == 0.0 and y == 0.0:
        return 0.0, 0.0
    if about:
        return 0.0, config.max_turn
    error = math.atan2(y, x)
    turn = max(-config.max_turn, min(config.max_turn, config.turn_gain * error))
    slowdown = max(0.0, 1.0 - abs(error) / config.stop_turn_error)
    return config.max_forward * slowdown * speed_scale, turn

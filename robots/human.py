"""The one model of a person that every scenario's people follow: what state they are in,
and the few parameters that shape how they act, the same in every world and seed.

A person's inputs are only what a person perceives: where the robot is, where it faces and
whether it comes toward them, its sounds (`robots.scenario.Event`), whether it holds an
object, whether it stands at a target.  Nothing of the runtime's internals, nothing of the
detector.

States, and what moves a person between them (`ScenarioRunner` records each change as a
`person_state` truth record; `tests/robots/test_robots_human.py` tests each transition):

    IDLE          standing about, or away (no cue playing, `wait`, `stand`, `face robot`)
    WALKING       on their way somewhere (`walk to`, `enter`)
    APPROACHING   presenting themselves in front of the robot (`approach`)
    ASKING        showing a task posture                      -> WAITING when it ends unheard
    WAITING       asked, listening for the robot's sound for them (`patience` s)
                  -> ASKING again, unheard (at most `repeats` times); -> the cue goes on once
                  heard (`request_received`, or `already_requested` for a repeat)
    HANDING_OVER  holding an object out to the robot (kneeling with it)
                  -> the cue goes on once the robot has taken it
    RECEIVING     waiting, facing the robot, to be handed something -> the cue goes on once
                  handed it
    LEAVING       walking out of the scene (`leave`)          -> IDLE, away
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum


class State(StrEnum):
    IDLE = "idle"
    WALKING = "walking"
    APPROACHING = "approaching"
    ASKING = "asking"
    WAITING = "waiting"
    HANDING_OVER = "handing_over"
    RECEIVING = "receiving"
    LEAVING = "leaving"


@dataclass(frozen=True)
class HumanParameters:
    """How people act; one set for every person, world and seed."""

    walking_speed: float = 1.0
    """m/s, an unhurried indoor walk."""
    hurrying_speed: float = 1.4
    """m/s, someone catching up with the robot to ask it something."""
    patience: float = 3.0
    """s a person who asked listens for the robot's sound before asking again."""
    repeats: int = 2
    """Times an unheard request is repeated before the person gives up."""
    passed_by: float = 6.0
    """s out of the robot's camera view, unheard, after which a person showing a task posture
    stops and asks again (the robot drove on past them)."""
    approach_distance: float = 1.2
    """m in front of the robot where a person presents themselves, unless the cue says."""
    handover_near: float = 2.0
    """m: a robot this near someone holding out an object it acknowledged ..."""
    handover_patience: float = 10.0
    """... for this long (s) without taking it: they step up to it ..."""
    handover_step: float = 1.0
    """... to this far from its centre (m) ..."""
    handover_speed: float = 0.5
    """... at this speed (m/s)."""
    yield_lookahead: float = 0.4
    """m ahead a walking person checks for the robot in their way."""
    yield_patience: float = 2.0
    """s a person waits for the robot to pass before going around it."""
    step_aside: float = 0.8
    """m a person standing in the robot's way steps aside when it says "excuse me"."""
    excuse_reach: float = 1.2
    """m in front of the robot within which someone takes its "excuse me" for themselves."""


HUMAN = HumanParameters()

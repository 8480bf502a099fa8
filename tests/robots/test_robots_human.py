"""The person model (robots/human.py): one test per transition between its states, each
driven only by what a person perceives (time, the robot's sounds, what it holds)."""

from __future__ import annotations

import math

from robots_helpers import person, room

from bnet.robots import (
    Approach,
    At,
    CarryObject,
    Cue,
    Leave,
    Pose2D,
    Posture,
    Receive,
    Scenario,
    ShowPosture,
    Wait,
    WalkTo,
)
from bnet.robots.human import HUMAN, State

HEARD = ("sound", "request_received", "Alice")


def states(sim) -> list[str]:
    """Alice's states, in the order she went through them."""
    return [
        r["state"]
        for r in sim.truth.records
        if r["kind"] == "person_state" and r["person"] == "Alice"
    ]


def alice_sim(make_sim, actions, *, listening=True, holding=False, at=(3.5, 2.0)):
    objects = (CarryObject("cup", at, "lime", size=0.08, held_by="Alice"),) if holding else ()
    world = room(people=(person(at=at, yaw=math.pi),), objects=objects)
    scenario = Scenario((Cue("Alice", At(0.0), tuple(actions)),), listening=listening)
    return make_sim(world, scenario=scenario)


def test_idle_to_walking_and_back(make_sim):
    sim = alice_sim(make_sim, [Wait(0.5), WalkTo(((4.5, 3.0),))])
    sim.advance(3.0)
    assert states(sim) == [State.WALKING, State.IDLE]


def test_idle_to_approaching_to_asking(make_sim):
    sim = alice_sim(make_sim, [Approach(1.2), ShowPosture(Posture.ARMS_UP, 2.0)])
    sim.advance(8.0)
    assert states(sim)[:2] == [State.APPROACHING, State.ASKING]


def test_asking_unheard_to_waiting_then_asking_again(make_sim):
    sim = alice_sim(make_sim, [ShowPosture(Posture.ARMS_UP, 1.0)])
    sim.advance(1.0 + HUMAN.patience + 0.5)
    seen = states(sim)
    assert seen[:2] == [State.ASKING, State.WAITING]
    assert State.ASKING in seen[2:]  # after turning to the robot again


def test_waiting_ends_once_the_robot_is_heard(make_sim):
    sim = alice_sim(make_sim, [ShowPosture(Posture.ARMS_UP, 1.0)])
    sim.advance(1.5)
    assert states(sim) == [State.ASKING, State.WAITING]
    sim.notify(HEARD)
    sim.advance(0.1)
    assert states(sim) == [State.ASKING, State.WAITING, State.IDLE]


def test_a_repeat_acknowledged_as_already_requested_stops_the_asking(make_sim):
    """The robot's "already have it" for a repeated request is an answer: no more asking."""
    sim = alice_sim(make_sim, [ShowPosture(Posture.ARMS_UP, 1.0)])
    sim.advance(1.0 + HUMAN.patience + 0.2)  # unheard once: asking again
    sim.notify(("sound", "already_requested", "Alice"))
    sim.advance(2 * (1.0 + HUMAN.patience))
    asked = [r for r in sim.truth.records if r["kind"] == "asking_again"]
    assert len(asked) == 1
    assert states(sim)[-1] == State.IDLE


def test_unheard_asking_is_given_up_after_the_repeats(make_sim):
    sim = alice_sim(make_sim, [ShowPosture(Posture.ARMS_UP, 1.0)])
    sim.advance((HUMAN.repeats + 2) * (1.0 + HUMAN.patience + 3.0))
    asked = [r for r in sim.truth.records if r["kind"] == "asking_again"]
    assert len(asked) == HUMAN.repeats
    assert states(sim)[-1] == State.IDLE


def test_handing_over_ends_once_the_robot_has_the_object(make_sim):
    world = room(
        start=Pose2D(1.0, 2.0, 0.0),
        people=(person(at=(1.95, 2.0), yaw=math.pi),),
        objects=(CarryObject("cup", (1.9, 2.0), "lime", size=0.08, held_by="Alice"),),
    )
    hold_out = ShowPosture(Posture.KNEELING_WITH_OBJECT, 30.0)
    sim = make_sim(world, scenario=Scenario((Cue("Alice", At(0.0), (hold_out,)),)))
    sim.advance(1.0)
    assert states(sim) == [State.HANDING_OVER]
    sim.robot.pick_up()
    sim.advance(1.0)
    assert states(sim) == [State.HANDING_OVER, State.IDLE]


def test_kneeling_without_an_object_is_asking_not_handing_over(make_sim):
    sim = alice_sim(make_sim, [ShowPosture(Posture.KNEELING_WITH_OBJECT, 1.0)], listening=False)
    sim.advance(0.5)
    assert states(sim) == [State.ASKING]


def test_receiving_ends_after_its_time_unhanded(make_sim):
    sim = alice_sim(make_sim, [Receive(1.0)], listening=False)
    sim.advance(1.5)
    assert states(sim) == [State.RECEIVING, State.IDLE]


def test_leaving_to_idle_away(make_sim):
    sim = alice_sim(make_sim, [Leave((5.5, 3.5))], listening=False)
    sim.advance(4.0)
    assert states(sim) == [State.LEAVING, State.IDLE]
    assert not sim.truth.person("Alice").present


def test_someone_standing_against_the_robot_makes_way_when_it_says_excuse_me(make_sim):
    """0.4 m in front of the robot, standing: asked to let it pass, they step aside."""
    sim = alice_sim(make_sim, [Wait(30.0)], listening=False, at=(1.65, 2.1))
    sim.advance(0.5)
    sim.notify(("sound", "excuse_me", None))
    sim.advance(2.0)
    alice = sim.truth.person("Alice")
    assert abs(alice.y - 2.0) >= HUMAN.step_aside - 0.05  # out of the robot's path (y = 2)
    assert [r["kind"] for r in sim.truth.records if r["kind"] == "making_way"] == ["making_way"]


def test_someone_asking_the_robot_does_not_make_way(make_sim):
    sim = alice_sim(make_sim, [ShowPosture(Posture.ARMS_UP, 30.0)], at=(1.65, 2.1))
    sim.advance(0.5)
    sim.notify(("sound", "excuse_me", None))
    sim.advance(2.0)
    assert [r for r in sim.truth.records if r["kind"] == "making_way"] == []

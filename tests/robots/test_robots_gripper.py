"""Picking up, carrying and dropping objects; taking one from a kneeling person, handing one
to a person waiting for it."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from robots_helpers import person, room

from bnet.robots import At, CarryObject, Cue, Leave, Pose2D, Posture, Receive, Scenario


def cup(at: tuple[float, float], **extra: object) -> CarryObject:
    return CarryObject("cup", at, "lime", size=0.08, **extra)  # type: ignore[arg-type]


def test_pick_up_carry_and_drop(make_sim):
    sim = make_sim(room(start=Pose2D(1.0, 2.0, 0.0), objects=(cup((1.55, 2.0)),)))
    sim.advance(0.3)
    assert not sim.robot.gripper().holding
    assert sim.robot.pick_up()
    assert not sim.robot.pick_up()  # already moving
    sim.advance(0.2)
    state = sim.robot.gripper()
    assert state.moving and not state.holding
    sim.advance(0.4)
    state = sim.robot.gripper()
    assert state.holding and state.closed and not state.moving
    assert sim.truth.object_holder("cup") == "robot"
    # Carried: it moves with the robot.
    sim.robot.set_velocity(0.4, 0.3)
    sim.advance(3.0)
    sim.robot.set_velocity(0.0, 0.0)
    sim.advance(1.0)
    pose = sim.truth.robot_pose()
    x, y, z = sim.truth.object_position("cup")
    ahead = math.cos(pose.yaw) * (x - pose.x) + math.sin(pose.yaw) * (y - pose.y)
    lateral = -math.sin(pose.yaw) * (x - pose.x) + math.cos(pose.yaw) * (y - pose.y)
    assert ahead == pytest.approx(0.34, abs=0.03) and abs(lateral) < 0.02
    assert z > 0.08  # held off the floor
    assert sim.robot.drop()
    sim.advance(1.5)
    assert not sim.robot.gripper().holding and not sim.robot.gripper().closed
    assert sim.truth.object_holder("cup") is None
    x2, y2, z2 = sim.truth.object_position("cup")
    assert z2 == pytest.approx(0.04, abs=0.01)  # fell to the floor in front
    assert math.hypot(x2 - x, y2 - y) < 0.1


def test_nothing_within_reach_closes_empty(make_sim):
    sim = make_sim(room(start=Pose2D(1.0, 2.0, 0.0), objects=(cup((2.5, 2.0)),)))
    sim.robot.pick_up()
    sim.advance(1.0)
    state = sim.robot.gripper()
    assert state.closed and not state.holding
    assert sim.truth.object_holder("cup") is None


def test_object_behind_the_robot_is_out_of_reach(make_sim):
    sim = make_sim(room(start=Pose2D(2.0, 2.0, 0.0), objects=(cup((1.5, 2.0)),)))
    sim.robot.pick_up()
    sim.advance(1.0)
    assert not sim.robot.gripper().holding


def holding_out_a_cup(make_sim, x: float):
    """Alice kneeling at (x, 2) with a cup held out toward the robot at (1, 2), 0.2 s on."""
    world = room(
        start=Pose2D(1.0, 2.0, 0.0),
        people=(person(at=(x, 2.0), yaw=math.pi),),
        objects=(cup((x, 2.0), held_by="Alice"),),
    )
    sim = make_sim(world)
    sim.bodies.people["Alice"].set_posture(Posture.KNEELING_WITH_OBJECT)
    sim.advance(0.2)
    return sim


def test_take_an_object_from_a_kneeling_person(make_sim):
    sim = holding_out_a_cup(make_sim, 1.95)
    # Held out at 0.79 m, 0.36 m before her: within HANDOVER_REACH of the open gripper, so
    # she puts it between the paddles.
    x, _, z = sim.truth.object_position("cup")
    assert z == pytest.approx(0.79, abs=0.05) and x < 1.59
    assert sim.robot.gripper().in_reach
    assert sim.truth.person("Alice").holding == "cup"
    sim.robot.pick_up()
    sim.advance(1.0)
    assert sim.robot.gripper().holding
    assert sim.truth.object_holder("cup") == "robot"
    assert sim.truth.person("Alice").holding is None
    picked = [r for r in sim.truth.records if r["kind"] == "picked_up"]
    assert picked == [
        {"t": pytest.approx(0.7), "kind": "picked_up", "object": "cup", "from": "Alice"}
    ]


def test_in_reach_break_beam(make_sim):
    sim = make_sim(room(start=Pose2D(1.0, 2.0, 0.0), objects=(cup((1.9, 2.0)),)))
    assert not sim.robot.gripper().in_reach  # 0.6 m ahead of the paddles: too far
    sim.robot.set_velocity(0.2, 0.0)
    sim.advance(2.0)
    sim.robot.set_velocity(0.0, 0.0)
    sim.advance(1.0)
    state = sim.robot.gripper()
    assert state.in_reach and not state.holding
    assert state.stamp == pytest.approx(3.0)
    sim.robot.pick_up()
    sim.advance(0.6)
    state = sim.robot.gripper()
    assert state.holding and not state.in_reach


def test_an_object_held_out_beyond_the_handover_reach_stays_in_the_hands(make_sim):
    sim = holding_out_a_cup(make_sim, 2.5)  # hands 0.36 m before her: 0.85 m from the paddles
    x, _, z = sim.truth.object_position("cup")
    assert x == pytest.approx(2.14, abs=0.02) and z == pytest.approx(0.79, abs=0.05)
    assert not sim.robot.gripper().in_reach


def test_a_robot_that_drove_up_under_the_parcel_is_handed_it(make_sim):
    # Her hands, 0.36 m before her, are over the robot's body behind its paddles (at 1.29).
    sim = holding_out_a_cup(make_sim, 1.55)
    assert sim.robot.gripper().in_reach


def test_a_gripper_closed_on_nothing_is_still_handed_the_object(make_sim):
    # Her hands 0.55 m before the paddles: past their reach, within HANDOVER_REACH.
    world = room(
        start=Pose2D(1.0, 2.0, 0.0),
        people=(person(at=(2.2, 2.0), yaw=math.pi),),
        objects=(cup((2.2, 2.0), held_by="Alice"),),
    )
    sim = make_sim(world)
    sim.robot.pick_up()  # nothing between the paddles yet: they close on air
    sim.advance(1.0)
    assert sim.robot.gripper().closed and not sim.robot.gripper().holding
    sim.bodies.people["Alice"].set_posture(Posture.KNEELING_WITH_OBJECT)
    sim.advance(0.2)
    assert sim.robot.gripper().in_reach
    sim.robot.pick_up()
    sim.advance(1.0)
    assert sim.robot.gripper().holding


def handing_a_cup_to(make_sim, her_x: float):
    """The robot holds a cup, Alice waits for it `her_x` along its heading (she waits 20 s,
    then leaves), and the robot lets go of it."""
    world = room(
        start=Pose2D(1.0, 2.0, 0.0),
        people=(person(at=(her_x, 2.0), yaw=math.pi),),
        objects=(cup((1.55, 2.0)),),
    )
    scenario = Scenario((Cue("Alice", At(0.0), (Receive(20.0), Leave((5.5, 3.5)))),))
    sim = make_sim(world, scenario=scenario)
    sim.robot.pick_up()
    sim.advance(1.0)
    assert sim.truth.object_holder("cup") == "robot"
    sim.robot.drop()
    sim.advance(1.5)
    return sim


def test_a_person_waiting_to_be_handed_something_takes_what_is_let_go_near_them(make_sim):
    sim = handing_a_cup_to(make_sim, 2.1)  # the cup falls 0.75 m before her
    assert sim.truth.object_holder("cup") == "Alice"
    handed = [r for r in sim.truth.records if r["kind"] == "handed_over"]
    assert [(r["object"], r["to"]) for r in handed] == [("cup", "Alice")]
    alice = sim.truth.person("Alice")
    assert alice.activity == "Leave"  # handed it: done waiting
    assert alice.holding is None  # put away, not something she would hold out
    _, _, z = sim.truth.object_position("cup")
    assert z < -1.0  # out of every camera's sight


def test_an_object_let_go_out_of_reach_stays_on_the_floor(make_sim):
    sim = handing_a_cup_to(make_sim, 2.5)  # 1.15 m before her
    assert sim.truth.object_holder("cup") is None
    assert sim.truth.person("Alice").activity == "waiting to be handed something"
    sim.advance(18.0)
    assert sim.truth.person("Alice").activity == "Leave"  # gave up after 20 s
    assert sim.truth.object_holder("cup") is None


def test_a_person_hands_over_several_objects_one_per_kneel(make_sim):
    world = room(
        start=Pose2D(1.0, 2.0, 0.0),
        people=(person(at=(1.95, 2.0), yaw=math.pi),),
        objects=(cup((1.95, 2.0), held_by="Alice"), cup((1.95, 2.0), held_by="Alice")),
    )
    world = replace(
        world,
        objects=(world.objects[0], replace(world.objects[1], name="book", color="purple")),
    )
    sim = make_sim(world)
    alice = sim.bodies.people["Alice"]
    assert (alice.holding, alice.carried) == ("cup", ["book"])
    alice.set_posture(Posture.KNEELING_WITH_OBJECT)
    sim.advance(0.2)
    _, _, book_z = sim.truth.object_position("book")
    assert book_z < 0  # put away while the cup is held out
    sim.robot.pick_up()
    sim.advance(1.0)
    assert sim.truth.object_holder("cup") == "robot"
    # Her hands are empty and she stands up at once: kneeling on with nothing in her hands
    # would be a plain kneeling request.
    assert sim.truth.person("Alice").holding is None
    assert sim.truth.person("Alice").posture is Posture.STANDING
    sim.robot.drop()
    sim.advance(1.5)
    sim.robot.set_velocity(-0.3, 0.0)
    sim.advance(1.0)  # back off the dropped cup
    sim.robot.set_velocity(0.3, 0.0)
    sim.advance(1.0)
    sim.robot.set_velocity(0.0, 0.0)
    alice.set_posture(Posture.STANDING)
    alice.set_posture(Posture.KNEELING_WITH_OBJECT)  # kneels again: the book comes out
    sim.advance(0.2)
    assert sim.truth.person("Alice").holding == "book"
    assert sim.truth.person("Alice").posture is Posture.KNEELING_WITH_OBJECT
    _, _, book_z = sim.truth.object_position("book")
    assert book_z == pytest.approx(0.79, abs=0.05)


def test_kneeling_with_nothing_to_hand_over_renders_as_kneeling(make_sim):
    sim = make_sim(room(start=Pose2D(1.0, 2.0, 0.0), people=(person(at=(3.0, 2.0)),)))
    alice = sim.bodies.people["Alice"]
    alice.set_posture(Posture.KNEELING_WITH_OBJECT)
    sim.advance(0.1)
    bodies = alice.parts
    with_nothing = [
        v for n in bodies for v in sim.client.getBasePositionAndOrientation(bodies[n])[0]
    ]
    alice.set_posture(Posture.KNEELING)
    sim.advance(0.1)
    kneeling = [v for n in bodies for v in sim.client.getBasePositionAndOrientation(bodies[n])[0]]
    assert with_nothing == pytest.approx(kneeling)
    assert sim.truth.person("Alice").posture is Posture.KNEELING

"""The scenario timeline: cues fire at their times and on robot events, actions play in order."""

from __future__ import annotations

import json
import math

import pytest
from robots_helpers import person, quiet_config, room

from bnet.common.errors import BnetError
from bnet.robots import (
    Appear,
    Approach,
    At,
    CarryObject,
    Cue,
    FaceRobot,
    Leave,
    On,
    Pose2D,
    Posture,
    Scenario,
    ScenarioError,
    ShowPosture,
    Stand,
    Wait,
    WalkTo,
)
from bnet.robots.approach import PRESENTED_BAND
from bnet.robots.human import HUMAN


def records(sim, kind: str) -> list[dict]:
    return [r for r in sim.truth.records if r["kind"] == kind]


def test_timed_cue_plays_its_actions_in_order(make_sim):
    scenario = Scenario(
        (
            Cue(
                "Alice",
                At(1.0),
                (WalkTo(((4.0, 3.0),)), FaceRobot(), ShowPosture(Posture.ARMS_UP, 2.0), Wait(1.0)),
            ),
        )
    )
    sim = make_sim(room(people=(person(at=(4.0, 2.0), yaw=0.0),)), scenario=scenario)
    sim.advance(0.99)
    assert records(sim, "cue_fired") == []
    assert sim.truth.person("Alice").activity == "idle"
    sim.advance(0.02)
    fired = records(sim, "cue_fired")
    assert [(r["t"], r["person"], r["cue"]) for r in fired] == [(1.0, "Alice", 0)]
    sim.advance(0.5)
    alice = sim.truth.person("Alice")
    assert alice.activity == "WalkTo" and 2.3 < alice.y < 2.6  # 1 m/s, after turning
    sim.advance(1.5)
    alice = sim.truth.person("Alice")
    assert (alice.x, alice.y) == pytest.approx((4.0, 3.0))
    # Facing the robot at (1, 2): bearing atan2(-1, -3).
    started = {r["action"].split("(")[0]: r["t"] for r in records(sim, "action_started")}
    assert started["WalkTo"] == 1.0
    assert started["FaceRobot"] == pytest.approx(2.0, abs=0.02)  # turns while walking
    posture_at = started["ShowPosture"]
    sim.advance(posture_at + 1.0 - sim.time)
    alice = sim.truth.person("Alice")
    assert alice.posture is Posture.ARMS_UP
    robot = sim.truth.robot_pose()
    assert alice.yaw == pytest.approx(math.atan2(robot.y - 3.0, robot.x - 4.0), abs=0.02)
    sim.advance(1.1)
    assert sim.truth.person("Alice").posture is Posture.STANDING  # after 2 s it stands again
    sim.advance(1.0)
    done = records(sim, "cue_done")
    assert [r["cue"] for r in done] == [0]
    assert sim.scenario_finished
    assert done[0]["t"] == pytest.approx(posture_at + 3.0, abs=0.02)


BEEP_ALICE = ("sound", "request_received", "Alice")
BEEP_BOB = ("sound", "request_received", "Bob")


def test_event_cue_fires_after_its_delay_and_queues_behind_a_busy_person(make_sim):
    scenario = Scenario(
        (
            Cue("Alice", At(0.0), (Wait(2.0),)),
            Cue(
                "Alice", On((BEEP_ALICE,), delay=0.5), (ShowPosture(Posture.KNEELING, 1.0), Stand())
            ),
            Cue("Bob", On((BEEP_BOB,)), (ShowPosture(Posture.KNEELING_WITH_OBJECT),)),
        )
    )
    # Bob holds a cup: kneeling "with an object" with nothing to hold out is plain kneeling.
    cup = CarryObject("cup", (4.0, 3.0), "lime", size=0.08, held_by="Bob")
    world = room(
        people=(person(at=(4.0, 2.0)), person("Bob", "blue", at=(4.0, 3.0))), objects=(cup,)
    )
    sim = make_sim(world, scenario=scenario)
    sim.advance(0.5)
    sim.notify(BEEP_BOB)  # not what Alice's cue waits for, and before Bob's cue is watched
    sim.robot.notify(BEEP_ALICE)  # the runtime's handle passes sounds on too
    sim.advance(0.49)
    assert len(records(sim, "cue_fired")) == 1
    assert not sim.scenario_finished
    sim.advance(0.02)
    fired = records(sim, "cue_fired")
    assert [(r["person"], r["cue"]) for r in fired] == [("Alice", 0), ("Alice", 1)]
    assert fired[1]["t"] == pytest.approx(1.0, abs=1 / 60)
    # Alice is still waiting out cue 0 until t = 2.
    assert sim.truth.person("Alice").posture is Posture.STANDING
    sim.advance(1.1)
    assert sim.truth.person("Alice").posture is Posture.KNEELING
    sim.advance(1.0)
    assert sim.truth.person("Alice").posture is Posture.STANDING
    assert sim.truth.person("Bob").posture is Posture.STANDING  # the early beep did not count
    sim.notify(BEEP_BOB)
    sim.advance(0.1)
    assert sim.truth.person("Bob").posture is Posture.KNEELING_WITH_OBJECT
    events = records(sim, "perceived")
    assert [tuple(r["event"]) for r in events] == [BEEP_BOB, BEEP_ALICE, BEEP_BOB]


@pytest.mark.parametrize("order", [(0, 1), (1, 0)], ids=["in order", "reversed"])
def test_a_cue_on_two_events_fires_after_the_later_of_them(make_sim, order):
    both = (("carries", "box"), BEEP_ALICE)
    scenario = Scenario((Cue("Bob", On(both, delay=0.5), (ShowPosture(Posture.KNEELING),)),))
    world = room(people=(person("Bob", "blue", at=(4.0, 3.0)),))
    sim = make_sim(world, scenario=scenario)
    sim.notify(both[order[0]])
    sim.notify(("carries", "ball"))  # near misses
    sim.notify(BEEP_BOB)
    sim.advance(2.0)
    assert records(sim, "cue_fired") == []  # one of the two: not yet
    sim.notify(both[order[1]])
    sim.advance(0.49)
    assert records(sim, "cue_fired") == []
    sim.advance(0.02)
    fired = records(sim, "cue_fired")
    assert [r["cue"] for r in fired] == [0]
    assert fired[0]["t"] == pytest.approx(2.5, abs=1 / 60)


def test_a_cue_waits_for_the_next_event_once_the_cue_before_it_has_fired(make_sim):
    """The story is told in order: the second cue waits for the beep after the first cue,
    not for the one before it."""
    scenario = Scenario(
        (
            Cue("Alice", At(1.0), (Wait(0.1),)),
            Cue("Bob", On((BEEP_ALICE,)), (Wait(0.1),)),
        )
    )
    world = room(people=(person(at=(4.0, 2.0)), person("Bob", "blue", at=(4.0, 3.0))))
    sim = make_sim(world, scenario=scenario)
    sim.advance(0.5)
    sim.notify(BEEP_ALICE)
    sim.advance(1.0)
    assert [r["cue"] for r in records(sim, "cue_fired")] == [0]
    sim.notify(BEEP_ALICE)
    sim.advance(0.1)
    assert [r["cue"] for r in records(sim, "cue_fired")] == [0, 1]


def test_people_see_the_robot_at_a_target_each_time_it_comes_back(make_sim):
    from bnet.robots.scenario import REACH_DISTANCE
    from bnet.robots.specs import Target

    world = room(
        people=(person(at=(4.0, 3.0)),),
        targets=(Target("post", (1.0 + REACH_DISTANCE + 0.5, 2.0), color=(1.0, 0.0, 1.0)),),
    )
    scenario = Scenario((Cue("Alice", On((("at", "post"),)), (Wait(0.1),)),))
    sim = make_sim(world, scenario=scenario)
    sim.advance(0.2)
    assert records(sim, "perceived") == []  # 0.5 m too far
    for forward, seconds in ((0.5, 2.5), (0.0, 1.0), (-0.5, 3.0), (0.5, 3.0)):
        sim.robot.set_velocity(forward, 0.0)  # up to it, stay, back off, up to it again
        sim.advance(seconds)
    arrived = [r["t"] for r in records(sim, "perceived") if r["event"] == ["at", "post"]]
    assert len(arrived) == 2
    assert [r["cue"] for r in records(sim, "cue_fired")] == [0]


def test_a_cue_armed_while_the_robot_is_at_the_target_counts_it_there(make_sim):
    """`on robot at post` is a state: a robot already there when the cue is watched counts."""
    from bnet.robots.specs import Target

    world = room(
        people=(person(at=(4.0, 3.0)),),
        targets=(Target("post", (1.5, 2.0), color=(1.0, 0.0, 1.0)),),
    )
    scenario = Scenario(
        (
            Cue("Alice", At(1.0), (Wait(0.1),)),
            Cue("Alice", On((("at", "post"),), delay=0.5), (Wait(0.1),)),
        )
    )
    sim = make_sim(world, scenario=scenario)
    sim.advance(2.0)
    fired = records(sim, "cue_fired")
    assert [r["cue"] for r in fired] == [0, 1]
    assert fired[1]["t"] == pytest.approx(1.5, abs=0.15)
    assert len([r for r in records(sim, "perceived") if r["event"] == ["at", "post"]]) == 1


def test_approach_face_and_leave(make_sim):
    scenario = Scenario(
        (
            Cue(
                "Alice",
                At(0.0),
                (Approach(1.2), ShowPosture(Posture.KNEELING, 2.0), Leave((5.5, 3.5))),
            ),
        )
    )
    sim = make_sim(
        room(people=(person(at=(5.0, 2.5), yaw=0.0),)),
        quiet_config(camera_enabled=True),
        scenario=scenario,
    )
    assert sim.truth.in_camera_view("Alice")
    sim.advance(3.5)  # 2.83 m to walk at 1 m/s, then kneel for 2 s
    alice = sim.truth.person("Alice")
    assert alice.posture is Posture.KNEELING
    robot = sim.truth.robot_pose()
    assert math.hypot(alice.x - robot.x, alice.y - robot.y) == pytest.approx(1.2, abs=0.06)
    facing = math.atan2(robot.y - alice.y, robot.x - alice.x)
    assert abs(math.remainder(alice.yaw - facing, math.tau)) < 0.05
    sim.advance(6.0)
    alice = sim.truth.person("Alice")
    assert not alice.present and (alice.x, alice.y) == pytest.approx((5.5, 3.5))
    assert not sim.truth.in_camera_view("Alice")
    scan = sim.robot.laser()
    assert scan.ranges[90] > 4.0  # gone from the laser too


def test_appear_and_ground_truth_file(make_sim, tmp_path):
    path = tmp_path / "truth.jsonl"
    scenario = Scenario((Cue("Eve", At(0.5), (Appear((4.0, 2.0), math.pi),)),))
    world = room(people=(person("Eve", "green", at=(5.0, 3.0), present=False, known=False),))
    sim = make_sim(world, quiet_config(camera_enabled=True), scenario=scenario, truth_path=path)
    sim.advance(0.4)
    assert not sim.truth.person("Eve").present
    sim.advance(0.2)
    eve = sim.truth.person("Eve")
    assert eve.present and (eve.x, eve.y) == (4.0, 2.0) and not eve.known
    sim.advance(0.2)
    sim.close()
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    truths = [line for line in lines if line["kind"] == "truth"]
    assert len(truths) == 8  # 10 Hz for 0.8 s
    assert truths[-1]["people"][0]["in_view"] is True
    assert truths[0]["people"][0]["in_view"] is False
    assert any(line["kind"] == "cue_fired" for line in lines)
    assert sim.truth.records == []  # written out, not also kept: hours of it would grow memory


def test_truth_is_not_reachable_from_the_robot_handle(make_sim):
    sim = make_sim(room(people=(person(),)))
    public = [name for name in dir(sim.robot) if not name.startswith("_")]
    assert "truth" not in public and not any("true" in name for name in public)
    for name in ("laser", "sonar", "odometry", "pose_estimate", "gripper"):
        reading = getattr(sim.robot, name)()
        assert "GroundTruth" not in type(reading).__name__


def test_scenario_naming_an_unknown_person_is_an_error(make_sim):
    scenario = Scenario((Cue("Alcie", At(1.0), (Stand(),)),))
    with pytest.raises(ScenarioError) as error:
        make_sim(room(people=(person(),)), scenario=scenario)
    assert "unknown person 'Alcie'" in str(error.value)
    assert "did you mean 'Alice'" in str(error.value)


def test_scenario_with_bad_actions_lists_every_problem():
    from bnet.robots import validate_scenario

    scenario = Scenario(
        (
            Cue("Alice", At(-1.0), (Wait(-2.0),)),
            Cue("Alice", On((("x",),), delay=-1.0), (Approach(distance=0.0),)),
        )
    )
    with pytest.raises(ScenarioError) as error:
        validate_scenario(scenario, room(people=(person(),)))
    assert len(error.value.problems) == 4


def test_a_passer_by_walks_through_and_out(make_sim):
    from bnet.robots import walk_through

    scenario = Scenario((walk_through("Eve", At(0.2), (4.0, 0.5), ((4.0, 3.5),), (5.5, 3.5)),))
    world = room(people=(person("Eve", "green", at=(5.0, 3.0), present=False, known=False),))
    sim = make_sim(world, scenario=scenario)
    sim.advance(1.7)  # appeared at 0.2, 1.5 m walked
    eve = sim.truth.person("Eve")
    assert eve.present and eve.x == pytest.approx(4.0) and eve.y == pytest.approx(2.0, abs=0.05)
    # The laser sees her crossing in front of the robot.
    assert sim.robot.laser().ranges[85:96].min() < 3.2
    sim.advance(4.0)
    assert not sim.truth.person("Eve").present


def test_a_person_who_left_comes_back_for_a_later_cue(make_sim):
    scenario = Scenario(
        (
            Cue("Alice", At(0.0), (Leave((5.5, 3.5)),)),
            Cue(
                "Alice",
                On((("task_completed", "T1"),)),
                (Approach(1.5), ShowPosture(Posture.ARMS_UP, 2.0)),
            ),
        )
    )
    sim = make_sim(room(people=(person(at=(4.5, 3.0)),)), scenario=scenario)
    sim.advance(3.0)
    assert not sim.truth.person("Alice").present
    sim.notify(("task_completed", "T1"))
    sim.advance(0.1)
    alice = sim.truth.person("Alice")
    assert alice.present and math.hypot(alice.x - 5.5, alice.y - 3.5) < 0.2
    returned = records(sim, "person_returned")
    assert [(r["person"], r["x"], r["y"]) for r in returned] == [("Alice", 5.5, 3.5)]
    sim.advance(3.8)  # 3.3 m at a brisk 1.4 m/s, a turn, then arms up for 2 s
    alice = sim.truth.person("Alice")
    robot = sim.truth.robot_pose()
    assert math.hypot(alice.x - robot.x, alice.y - robot.y) <= 1.55
    assert alice.posture is Posture.ARMS_UP


def _bearing_from_robot(sim, name: str) -> tuple[float, float]:
    """(distance, bearing from the robot's heading) of a person, from the ground truth."""
    alice = sim.truth.person(name)
    robot = sim.truth.robot_pose()
    bearing = math.atan2(alice.y - robot.y, alice.x - robot.x) - robot.yaw
    return (math.hypot(alice.x - robot.x, alice.y - robot.y), math.remainder(bearing, math.tau))


def test_an_approaching_person_walks_around_the_robot_to_stand_in_front(make_sim):
    # Alice starts behind the robot; she must not walk through it, and ends in its view.
    scenario = Scenario((Cue("Alice", At(0.0), (Approach(2.5),)),))
    world = room(people=(person(at=(0.5, 2.0), yaw=0.0),), start=Pose2D(1.5, 2.0, 0.0))
    sim = make_sim(world, quiet_config(), scenario=scenario)
    closest = math.inf
    for _ in range(80):
        sim.advance(0.1)
        closest = min(closest, _bearing_from_robot(sim, "Alice")[0])
    assert closest > 0.7  # kept clear of the robot's body (0.45 m long, 0.38 m wide)
    assert [r["action"] for r in records(sim, "action_done")] == ["Approach"]
    distance, bearing = _bearing_from_robot(sim, "Alice")
    # Coming round into the view of the stopped robot, she stops once near enough.
    assert PRESENTED_BAND[0] * 2.5 - 0.05 <= distance <= PRESENTED_BAND[1] * 2.5 + 0.05
    assert abs(bearing) < math.radians(20)
    alice = sim.truth.person("Alice")
    robot = sim.truth.robot_pose()
    facing = math.atan2(robot.y - alice.y, robot.x - alice.x)
    assert abs(math.remainder(alice.yaw - facing, math.tau)) < 0.05


def test_the_spot_in_front_follows_a_turning_robot(make_sim):
    scenario = Scenario((Cue("Alice", At(0.0), (Approach(1.5),)),))
    world = room(people=(person(at=(5.5, 0.5)),), start=Pose2D(3.0, 1.0, 0.0))
    sim = make_sim(world, quiet_config(), scenario=scenario)
    sim.robot.set_velocity(0.0, 0.8)  # the robot turns to face +y while she walks
    sim.advance(1.96)
    sim.robot.set_velocity(0.0, 0.0)
    sim.advance(6.0)
    assert [r["action"] for r in records(sim, "action_done")] == ["Approach"]
    distance, bearing = _bearing_from_robot(sim, "Alice")
    assert abs(bearing) < math.radians(20) and distance == pytest.approx(1.5, abs=0.1)


def test_a_person_holding_an_object_out_stops_once_it_is_taken(make_sim):
    alice = person(at=(1.95, 2.0), yaw=math.pi)
    world = room(
        start=Pose2D(1.0, 2.0, 0.0),
        people=(alice,),
        objects=(CarryObject("cup", (1.9, 2.0), "lime", size=0.08, held_by="Alice"),),
    )
    scenario = Scenario(
        (
            Cue(
                "Alice",
                At(0.0),
                (ShowPosture(Posture.KNEELING_WITH_OBJECT, 30.0), Leave((5.5, 3.5))),
            ),
        )
    )
    sim = make_sim(world, scenario=scenario)
    sim.advance(2.0)
    assert sim.truth.person("Alice").posture is Posture.KNEELING_WITH_OBJECT
    sim.robot.pick_up()
    sim.advance(1.0)
    assert sim.truth.object_holder("cup") == "robot"
    alice = sim.truth.person("Alice")
    assert alice.posture is Posture.STANDING and alice.activity == "Leave"


def test_a_person_walking_into_the_robot_waits_then_goes_around_it(make_sim):
    # Alice walks straight through where the robot stands; she must never shove it.
    scenario = Scenario((Cue("Alice", At(0.0), (WalkTo(((5.5, 2.0),)),)),))
    world = room(people=(person(at=(0.4, 2.0), yaw=0.0),), start=Pose2D(2.5, 2.0, 0.0))
    sim = make_sim(world, quiet_config(), scenario=scenario)
    closest = math.inf
    for _ in range(100):
        sim.advance(0.1)
        closest = min(closest, _bearing_from_robot(sim, "Alice")[0])
    robot = sim.truth.robot_pose()
    assert (robot.x, robot.y) == pytest.approx((2.5, 2.0), abs=0.02)  # not pushed
    assert closest > 0.6
    alice = sim.truth.person("Alice")
    assert (alice.x, alice.y) == pytest.approx((5.5, 2.0), abs=0.05)


def test_a_person_the_robot_drives_toward_yields_and_goes_around(make_sim):
    # The robot drives into Alice's way after she has set off: she stops, then goes round.
    scenario = Scenario((Cue("Alice", At(0.0), (WalkTo(((1.0, 3.2),)),)),))
    world = room(people=(person(at=(5.0, 1.0), yaw=math.pi),), start=Pose2D(1.5, 1.2, 0.5))
    sim = make_sim(world, quiet_config(), scenario=scenario)
    sim.robot.set_velocity(0.4, 0.0)
    closest = math.inf
    for _ in range(120):
        sim.advance(0.1)
        if sim.time > 3.0:
            sim.robot.set_velocity(0.0, 0.0)
        closest = min(closest, _bearing_from_robot(sim, "Alice")[0])
    assert closest > 0.55
    alice = sim.truth.person("Alice")
    assert (alice.x, alice.y) == pytest.approx((1.0, 3.2), abs=0.05)


def test_the_camera_rate_can_be_lowered_and_raised(make_sim):
    sim = make_sim(room(), quiet_config(camera_enabled=True))
    stamps = []
    for rate in (10.0, 5.0):
        sim.robot.set_camera_rate(rate)
        start = sim.time
        while sim.time < start + 2.0 - 1e-9:
            sim.advance(0.05)
            frame = sim.robot.camera()
            if frame is not None and (not stamps or frame.stamp != stamps[-1]):
                stamps.append(frame.stamp)
        assert len([s for s in stamps if s >= start + 0.3]) == pytest.approx(rate * 1.7, abs=1)
    with pytest.raises(BnetError):
        sim.robot.set_camera_rate(0.0)


def test_someone_already_in_front_of_the_stopped_robot_only_turns_to_face_it(make_sim):
    # Within Approach(2.5)'s reach (0.85 to 1.15 times it) of a robot standing still: no walk
    # out to the noticing spot and back, just a turn to face it.
    scenario = Scenario((Cue("Alice", At(0.0), (Approach(2.5),)),))
    world = room(people=(person(at=(3.3, 2.0), yaw=0.0),))  # 2.3 m ahead, her back to it
    sim = make_sim(world, quiet_config(), scenario=scenario)
    sim.advance(1.5)
    assert [r["action"] for r in records(sim, "action_done")] == ["Approach"]
    alice = sim.truth.person("Alice")
    assert (alice.x, alice.y) == pytest.approx((3.3, 2.0), abs=0.01)
    assert abs(math.remainder(alice.yaw - math.pi, math.tau)) < 0.05


def test_someone_too_near_in_front_of_the_stopped_robot_steps_straight_back(make_sim):
    scenario = Scenario((Cue("Alice", At(0.0), (Approach(2.5),)),))
    world = room(people=(person(at=(2.5, 2.1), yaw=math.pi),))  # 1.5 m ahead, facing it
    sim = make_sim(world, quiet_config(), scenario=scenario)
    sim.advance(3.0)  # 1 m back at walking speed, and a turn
    assert [r["action"] for r in records(sim, "action_done")] == ["Approach"]
    distance, bearing = _bearing_from_robot(sim, "Alice")
    assert distance == pytest.approx(2.5, abs=0.06) and abs(bearing) < math.radians(8)


def test_two_people_presenting_themselves_keep_apart(make_sim):
    # Side by side they would be one figure to the camera: the second takes a spot beside.
    scenario = Scenario(
        (Cue("Alice", At(0.0), (Approach(3.0),)), Cue("Bob", At(0.0), (Approach(3.0),)))
    )
    world = room(
        people=(person(at=(5.5, 1.0)), person("Bob", "blue", at=(5.5, 3.0))),
        start=Pose2D(0.5, 2.0, 0.0),
    )
    sim = make_sim(world, quiet_config(), scenario=scenario)
    sim.advance(15.0)
    assert sorted(r["person"] for r in records(sim, "action_done")) == ["Alice", "Bob"]
    seen = [_bearing_from_robot(sim, name) for name in ("Alice", "Bob")]
    for distance, bearing in seen:
        assert distance <= PRESENTED_BAND[1] * 3.0 + 0.05 and abs(bearing) < math.radians(20)
    # Apart in the camera's view (a figure 3 m away is about 9 degrees wide).
    assert abs(seen[0][1] - seen[1][1]) >= math.radians(12)


def listening_cue(make_sim):
    """Alice faces the robot and raises her arms for 2 s, listening for its request sound."""
    scenario = Scenario(
        (Cue("Alice", At(0.0), (FaceRobot(), ShowPosture(Posture.ARMS_UP, 2.0))),), listening=True
    )
    return make_sim(room(people=(person(at=(4.0, 2.0), yaw=0.0),)), scenario=scenario)


def test_a_user_not_heard_asks_again_and_then_gives_up(make_sim):
    sim = listening_cue(make_sim)
    sim.advance(2.0)
    sim.notify(("sound", "request_received", "Bob"))  # not for her
    sim.advance(28.0)
    again = records(sim, "asking_again")
    assert len(again) == HUMAN.repeats
    shown = [
        r["t"] for r in records(sim, "action_started") if r["action"].startswith("ShowPosture")
    ]
    assert len(shown) == 1 + HUMAN.repeats
    # Each time: 2 s of the posture, then the wait for the sound, then the posture again.
    assert shown[1] - shown[0] == pytest.approx(2.0 + HUMAN.patience, abs=0.2)
    assert [r["cue"] for r in records(sim, "cue_done")] == [0]


def test_a_user_who_hears_the_robot_does_not_ask_again(make_sim):
    sim = listening_cue(make_sim)
    while not any(r["action"].startswith("ShowPosture") for r in records(sim, "action_started")):
        sim.advance(0.1)
    sim.advance(0.5)
    sim.notify(("sound", "request_received", "Bob"))  # someone else's
    sim.notify(("sound", "request_received", "Alice"))  # hers, while she shows the posture
    posed_at = sim.time
    sim.advance(10.0)
    assert records(sim, "asking_again") == []
    done = records(sim, "cue_done")
    assert [r["cue"] for r in done] == [0] and done[0]["t"] < posed_at + 2.0


def kneeling_before(make_sim, robot_yaw: float):
    """Alice, 3 m from the robot, kneels for 30 s listening for its sound; the robot faces
    `robot_yaw` (0: her)."""
    kneel = ShowPosture(Posture.KNEELING, 30.0)
    scenario = Scenario((Cue("Alice", At(0.0), (FaceRobot(), kneel)),), listening=True)
    world = room(people=(person(at=(4.0, 2.0), yaw=0.0),), start=Pose2D(1.0, 2.0, robot_yaw))
    return make_sim(world, scenario=scenario)


def test_a_user_the_robot_looks_at_keeps_showing_the_posture(make_sim):
    sim = kneeling_before(make_sim, robot_yaw=0.0)
    sim.advance(20.0)
    assert records(sim, "passed_by") == [] and records(sim, "asking_again") == []
    assert sim.truth.person("Alice").posture is Posture.KNEELING


def test_a_user_the_robot_has_passed_by_stops_and_asks_again(make_sim):
    sim = kneeling_before(make_sim, robot_yaw=math.pi)  # its camera turned away from her
    sim.advance(20.0)
    shown = [
        r["t"] for r in records(sim, "action_started") if r["action"].startswith("ShowPosture")
    ]
    passed = records(sim, "passed_by")
    assert passed and passed[0]["t"] == pytest.approx(shown[0] + HUMAN.passed_by, abs=0.2)
    again = records(sim, "asking_again")
    assert again and again[0]["t"] == pytest.approx(passed[0]["t"] + HUMAN.patience, abs=0.2)


def test_a_heard_user_does_not_give_up_on_a_robot_that_turned_away(make_sim):
    sim = kneeling_before(make_sim, robot_yaw=math.pi)
    while sim.truth.person("Alice").posture is not Posture.KNEELING:
        sim.advance(0.1)
    sim.notify(("sound", "request_received", "Alice"))
    sim.advance(19.0)
    assert records(sim, "passed_by") == [] and records(sim, "asking_again") == []
    assert sim.truth.person("Alice").posture is Posture.KNEELING


def holding_out_before(make_sim, at: tuple[float, float]):
    """Alice at `at`, before the robot at (1, 2), kneels holding a cup out for 30 s, and the
    robot acknowledges her at once; it stays where it is."""
    alice = person(at=at, yaw=math.pi)
    world = room(
        start=Pose2D(1.0, 2.0, 0.0),
        people=(alice,),
        objects=(CarryObject("cup", (at[0] - 0.4, at[1]), "lime", size=0.08, held_by="Alice"),),
    )
    hold_out = ShowPosture(Posture.KNEELING_WITH_OBJECT, 30.0)
    scenario = Scenario((Cue("Alice", At(0.0), (hold_out,)),), listening=True)
    sim = make_sim(world, scenario=scenario)
    sim.advance(0.1)
    sim.notify(("sound", "request_received", "Alice"))
    return sim


def test_a_user_the_robot_does_not_come_to_steps_up_with_the_object(make_sim):
    sim = holding_out_before(make_sim, at=(2.8, 2.0))
    sim.advance(HUMAN.handover_patience + 4.0)
    stepped = records(sim, "stepping_up")
    assert len(stepped) == 1 and stepped[0]["t"] == pytest.approx(HUMAN.handover_patience, abs=0.3)
    distance, bearing = _bearing_from_robot(sim, "Alice")
    assert distance == pytest.approx(HUMAN.handover_step, abs=0.05) and abs(bearing) < 0.05
    assert sim.truth.person("Alice").posture is Posture.KNEELING_WITH_OBJECT
    sim.robot.pick_up()
    sim.advance(1.0)
    assert sim.truth.object_holder("cup") == "robot"


def test_a_user_the_robot_is_not_near_does_not_step_up(make_sim):
    sim = holding_out_before(make_sim, at=(3.3, 2.0))  # 2.3 m off
    sim.advance(HUMAN.handover_patience + 4.0)
    assert records(sim, "stepping_up") == []

"""From the compiled program's worlds and scenarios to the simulator's specs.

The language and the simulator know nothing of each other; this is the one place where an IR
`World` becomes a `robots.specs.WorldSpec` and an IR `Scenario` a `robots.scenario.Scenario`.
"""

from __future__ import annotations

from bnet import ir
from bnet.common.errors import BnetError
from bnet.robots import scenario as sim_scenario
from bnet.robots import specs


def _rgb(color: ir.Color) -> tuple[float, float, float]:
    return (color.r / 255.0, color.g / 255.0, color.b / 255.0)


def _xy(point: ir.Point) -> tuple[float, float]:
    return (point.x, point.y)


def _clothing(clothing: ir.Clothing) -> specs.Clothing:
    return specs.Clothing(
        hair=_rgb(clothing.hair),
        skin=_rgb(clothing.skin),
        shirt=_rgb(clothing.shirt),
        trousers=_rgb(clothing.trousers),
        shoes=_rgb(clothing.shoes),
    )


def world_spec(world: ir.World) -> specs.WorldSpec:
    return specs.WorldSpec(
        name=world.name,
        bounds=(world.bounds.min.x, world.bounds.min.y, world.bounds.max.x, world.bounds.max.y),
        robot_start=specs.Pose2D(
            world.robot.position.x, world.robot.position.y, world.robot.heading
        ),
        walls=tuple(
            specs.Wall(_xy(wall.start), _xy(wall.end), wall.thickness, wall.height)
            for wall in world.walls
        ),
        boxes=tuple(
            specs.Box(
                _xy(box.center),
                (box.size.x, box.size.y, box.height),
                box.yaw,
                _rgb(box.color),
                box.name,
            )
            for box in world.boxes
        ),
        cylinders=tuple(
            specs.Cylinder(_xy(c.center), c.radius, c.height, _rgb(c.color), c.name)
            for c in world.cylinders
        ),
        targets=tuple(
            specs.Target(target.name, _xy(target.position), _rgb(target.color))
            for target in world.targets
        ),
        objects=tuple(
            specs.CarryObject(
                obj.name, _xy(obj.position), _rgb(obj.color), obj.size, held_by=obj.held_by
            )
            for obj in world.objects
        ),
        people=tuple(
            specs.PersonSpec(
                name=person.name,
                clothing=_clothing(person.clothing),
                start=_xy(person.position),
                yaw=person.heading,
                known=person.user is not None,
            )
            for person in world.people
        ),
        exits=tuple(_xy(point) for point in world.exits),
    )


def _action(action: ir.Action, scenario: ir.Scenario) -> sim_scenario.Action:
    """The simulator's action of the same kind, built from the IR record's fields (points as
    (x, y) pairs): adding an action needs no change here."""
    values = {name: getattr(action, name) for name in action.__dataclass_fields__}
    fields = {k: _xy(v) if isinstance(v, ir.Point) else v for k, v in values.items()}
    try:
        return sim_scenario.ACTIONS[action.kind].from_fields(fields)
    except sim_scenario.ScenarioError as error:
        raise BnetError(f"scenario '{scenario.name}': {error}") from None


def _trigger(trigger: ir.AtTime | ir.OnEvent) -> sim_scenario.Trigger:
    if isinstance(trigger, ir.AtTime):
        return sim_scenario.At(trigger.time)
    return sim_scenario.On(tuple(_event(event) for event in trigger.events), trigger.delay)


def _event(event: ir.Sound | ir.RobotAt | ir.Carries) -> sim_scenario.Event:
    if isinstance(event, ir.Sound):
        return ("sound", event.sound, event.user)
    if isinstance(event, ir.RobotAt):
        return ("at", event.target)
    return ("carries", event.object)


def scenario_spec(scenario: ir.Scenario) -> sim_scenario.Scenario:
    """The simulator's scenario; its users listen for the robot's request sound (the runtime
    makes it) and ask again when they do not hear it."""
    return sim_scenario.Scenario(
        cues=tuple(
            sim_scenario.Cue(
                person=cue.person,
                trigger=_trigger(cue.trigger),
                actions=tuple(_action(action, scenario) for action in cue.actions),
            )
            for cue in scenario.cues
        ),
        name=scenario.name,
        listening=True,
    )

"""From the compiled program's worlds and scenarios to the simulator's specs.

The language and the simulator know nothing of each other; this is the one place where an IR
`World` becomes a `robots.specs.WorldSpec` and an IR `Scenario` a `robots.scenario.Scenario`.
"""

from __future__ import annotations

from bnet import ir
from bnet.common.errors import BnetError
from bnet.robots import population as sim_population
from bnet.robots import scenario as sim_scenario
from bnet.robots import specs
from bnet.robots.people import Posture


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


def _posture(name: str, scenario: ir.Scenario) -> Posture:
    try:
        return sim_scenario.posture_named(name)
    except sim_scenario.ScenarioError as error:
        raise BnetError(f"scenario '{scenario.name}': {error}") from None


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


# How long a population scenario without a `duration` draws its people's actions for.
POPULATION_DURATION = 3600.0  # s


def scenario_spec(
    scenario: ir.Scenario,
    *,
    program: ir.Program | None = None,
    world: ir.World | None = None,
    seed: int = 0,
) -> sim_scenario.Scenario:
    """The simulator's scenario; its users listen for the robot's request sound (the runtime
    makes it) and ask again when they do not hear it.  A population's cues (drawn from `seed`
    for `world`, with the users' postures of `program`) follow the scripted ones."""
    cues = tuple(
        sim_scenario.Cue(
            person=cue.person,
            trigger=_trigger(cue.trigger),
            actions=tuple(_action(action, scenario) for action in cue.actions),
        )
        for cue in scenario.cues
    )
    if scenario.population is not None and program is not None and world is not None:
        duration = scenario.duration if scenario.duration else POPULATION_DURATION
        population = population_spec(scenario, program, world)
        cues += sim_population.expand(population, world_spec(world), duration, seed)
    return sim_scenario.Scenario(cues=cues, name=scenario.name, listening=True)


def population_spec(
    scenario: ir.Scenario, program: ir.Program, world: ir.World
) -> sim_population.Population:
    """The simulator's population: each habit with what the simulator must know of the
    program, i.e. which postures a user asks with, and which of them ask for a task that hands
    the user something (a task whose steps use the `drop` schema).  Habits of people `world`
    lacks are kept: the expansion makes no cue for them."""
    assert scenario.population is not None
    users = {person.name: person.user for person in world.people}
    bindings = {user.name: user.requests for user in program.users}
    habits: list[sim_population.Habit] = []
    for habit in scenario.population.habits:
        if isinstance(habit, ir.Passes):
            habits.append(sim_population.Passing(habit.person, habit.every))
        elif isinstance(habit, ir.Stands):
            habits.append(
                sim_population.Standing(habit.person, habit.every, habit.duration, habit.distance)
            )
        else:
            requests = bindings.get(users.get(habit.person) or "", ())
            postures = tuple(_posture(binding.posture, scenario) for binding in requests)
            receives = frozenset(
                _posture(binding.posture, scenario)
                for binding in requests
                if "drop" in _task_schemas(program, binding.task)
            )
            habits.append(
                sim_population.Asking(
                    habit.person,
                    habit.every,
                    postures,
                    hold=habit.hold,
                    distance=habit.distance,
                    receives=receives,
                )
            )
    places = tuple(_xy(place.position) for place in world.places)
    return sim_population.Population(tuple(habits), places)


def _task_schemas(program: ir.Program, task_id: str) -> set[str]:
    """The motor schemas a task's steps use, through nested networks."""
    networks = {network.id: network for network in program.networks}
    fusions = {fusion.id: fusion for fusion in program.fusions}
    behaviors = {behavior.id: behavior.schema for behavior in program.behaviors}
    task = next(task for task in program.tasks if task.id == task_id)
    schemas: set[str] = set()
    pending, seen = [task.network], set()
    while pending:
        network = networks.get(pending.pop())
        if network is None or network.id in seen:
            continue
        seen.add(network.id)
        for node in network.nodes:
            if node.metabehavior.kind == "network":
                pending.append(node.metabehavior.id)
            elif node.metabehavior.id in fusions:
                fusion = fusions[node.metabehavior.id]
                schemas.update(behaviors.get(b, "") for b in fusion.behaviors)
    return schemas

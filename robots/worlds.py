"""The two built-in worlds after Fig. 7 of the paper: an office building and a classroom.

`tasks/office.bnet` mirrors `office_world()`; docs/robots.md draws both.  Each has three visit
targets (Target1 yellow, Target2 magenta, Target3 cyan posts), the objects the two users hand
to the robot, the two users (User1 red shirt, User2 blue shirt, as Fig. 6's modelled users)
and an unknown passer-by in a green shirt.
"""

from __future__ import annotations

from .errors import WorldError
from .specs import (
    Box,
    CarryObject,
    Clothing,
    Cylinder,
    PersonSpec,
    Pose2D,
    Target,
    Wall,
    WorldSpec,
)

USER1_CLOTHES = Clothing(
    hair="hair_brown", skin="skin_light", shirt="red", trousers="denim", shoes="black"
)
USER2_CLOTHES = Clothing(
    hair="hair_black", skin="skin_medium", shirt="blue", trousers="khaki", shoes="brown"
)
STRANGER_CLOTHES = Clothing(
    hair="hair_blond", skin="skin_light", shirt="green", trousers="black", shoes="white"
)


def _wall_with_doors(
    start: tuple[float, float], end: tuple[float, float], doors: list[float], width: float = 1.0
) -> list[Wall]:
    """An axis-aligned wall split around door centres (measured along the wall)."""
    (x0, y0), (x1, y1) = start, end
    horizontal = y0 == y1
    a, b = (x0, x1) if horizontal else (y0, y1)
    cuts = [a]
    for door in sorted(doors):
        cuts += [door - width / 2, door + width / 2]
    cuts.append(b)
    walls = []
    for lo, hi in zip(cuts[::2], cuts[1::2], strict=True):
        if hi - lo > 1e-6:
            walls.append(Wall((lo, y0), (hi, y0)) if horizontal else Wall((x0, lo), (x0, hi)))
    return walls


def office_world() -> WorldSpec:
    """An 18 x 10 m office floor: a 2 m corridor along y = 4..6 with three rooms on each side,
    1 m doors at x = 3, 9, 15; the corridor's east end (x = 18) is open and is the exit."""
    walls = [
        Wall((0.0, 0.0), (18.0, 0.0)),
        Wall((0.0, 10.0), (18.0, 10.0)),
        Wall((0.0, 0.0), (0.0, 10.0)),
        Wall((18.0, 0.0), (18.0, 4.0)),
        Wall((18.0, 6.0), (18.0, 10.0)),
        *_wall_with_doors((0.0, 4.0), (18.0, 4.0), [3.0, 9.0, 15.0]),
        *_wall_with_doors((0.0, 6.0), (18.0, 6.0), [3.0, 9.0, 15.0]),
        Wall((6.0, 0.0), (6.0, 4.0)),
        Wall((12.0, 0.0), (12.0, 4.0)),
        Wall((6.0, 6.0), (6.0, 10.0)),
        Wall((12.0, 6.0), (12.0, 10.0)),
    ]
    boxes = (
        Box((1.2, 8.8), (0.8, 1.6, 0.75), name="desk_n1"),
        Box((9.0, 9.4), (1.6, 0.8, 0.75), name="desk_n2"),
        Box((3.0, 0.6), (1.6, 0.8, 0.75), name="desk_s1"),
        Box((9.0, 2.0), (1.2, 1.2, 0.72), name="table_s2"),
        Box((17.6, 8.0), (0.6, 1.2, 1.8), color="light_gray", name="cabinet_n3"),
        Box((12.6, 0.5), (1.0, 0.6, 1.2), color="light_gray", name="copier_s3"),
    )
    cylinders = (Cylinder((10.5, 9.4), 0.2, 0.6, color="dark_gray", name="bin_n2"),)
    targets = (
        Target("Target1", (3.0, 8.0), "yellow"),
        Target("Target2", (15.0, 1.5), "magenta"),
        Target("Target3", (15.0, 8.5), "cyan"),
    )
    objects = (
        CarryObject("cup", (6.5, 5.3), "lime", size=0.08, held_by="User1"),
        CarryObject("book", (8.0, 4.7), "purple", size=0.10, held_by="User2"),
        CarryObject("parcel", (8.0, 1.0), "pink", size=0.12),
    )
    people = (
        PersonSpec("User1", USER1_CLOTHES, (6.5, 5.3), yaw=3.1416),
        PersonSpec("User2", USER2_CLOTHES, (8.0, 4.7), yaw=3.1416, height=1.65),
        PersonSpec("Stranger", STRANGER_CLOTHES, (10.5, 8.0), yaw=-1.5708, known=False),
    )
    return WorldSpec(
        name="office",
        bounds=(0.0, 0.0, 18.0, 10.0),
        robot_start=Pose2D(1.5, 5.0, 0.0),
        walls=tuple(walls),
        boxes=boxes,
        cylinders=cylinders,
        targets=targets,
        objects=objects,
        people=people,
        exits=((17.7, 5.0),),
    )


def classroom_world() -> WorldSpec:
    """A 10 x 8 m classroom: two rows of three desks with chairs, a teacher's desk at the
    front (north) wall, a 1 m door in the south wall at x = 9 that is the exit."""
    walls = [
        *_wall_with_doors((0.0, 0.0), (10.0, 0.0), [9.0]),
        Wall((0.0, 8.0), (10.0, 8.0)),
        Wall((0.0, 0.0), (0.0, 8.0)),
        Wall((10.0, 0.0), (10.0, 8.0)),
    ]
    boxes = [Box((5.0, 7.1), (1.6, 0.8, 0.75), name="teacher_desk")]
    cylinders = []
    for row, y in enumerate((3.5, 5.5)):
        for col, x in enumerate((2.5, 5.0, 7.5)):
            boxes.append(Box((x, y), (1.2, 0.6, 0.75), name=f"desk_{row}{col}"))
            cylinders.append(
                Cylinder((x, y - 0.55), 0.22, 0.45, color="navy", name=f"chair_{row}{col}")
            )
    targets = (
        Target("Target1", (0.6, 7.4), "yellow"),
        Target("Target2", (9.4, 7.4), "magenta"),
        Target("Target3", (9.4, 2.0), "cyan"),
    )
    objects = (
        CarryObject("cup", (4.0, 1.5), "lime", size=0.08, held_by="User1"),
        CarryObject("book", (6.0, 1.3), "purple", size=0.10, held_by="User2"),
        CarryObject("parcel", (0.6, 4.5), "pink", size=0.12),
    )
    people = (
        PersonSpec("User1", USER1_CLOTHES, (4.0, 1.5), yaw=3.1416),
        PersonSpec("User2", USER2_CLOTHES, (6.0, 1.3), yaw=3.1416, height=1.65),
        PersonSpec(
            "Stranger", STRANGER_CLOTHES, (9.0, 0.5), yaw=1.5708, known=False, present=False
        ),
    )
    return WorldSpec(
        name="classroom",
        bounds=(0.0, 0.0, 10.0, 8.0),
        robot_start=Pose2D(1.2, 1.2, 0.0),
        walls=tuple(walls),
        boxes=tuple(boxes),
        cylinders=tuple(cylinders),
        targets=targets,
        objects=objects,
        people=people,
        exits=((9.0, 0.4),),
    )


BUILTIN_WORLDS = {"office": office_world, "classroom": classroom_world}


def builtin_world(name: str) -> WorldSpec:
    """The built-in world called `name` ("office" or "classroom")."""
    try:
        return BUILTIN_WORLDS[name]()
    except KeyError:
        raise WorldError(
            f"there is no built-in world named {name!r}",
            hint=f"choose one of: {', '.join(BUILTIN_WORLDS)}",
        ) from None

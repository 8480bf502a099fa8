"""The simulated Pioneer 3DX in pybullet: robot, sensors, worlds, people, scenarios.

This package knows nothing of the .bnet language, the runtime or perception.  It takes plain
dataclass specs (`WorldSpec`, `RobotConfig`, `Scenario`) and exposes sensors and actuators
through `Simulation.robot` (a `RobotHandle`); ground truth lives apart in `Simulation.truth`.
"""

from .errors import ScenarioError, WorldError
from .lighting import LIGHTING_PRESETS, Lighting, lighting_named
from .people import Posture
from .readings import (
    CameraFrame,
    CameraIntrinsics,
    GripperState,
    LaserScan,
    Odometry,
    PoseEstimate,
    PtzState,
    SonarReadings,
)
from .scenario import (
    Appear,
    Approach,
    At,
    Cue,
    FaceRobot,
    Leave,
    On,
    Receive,
    Scenario,
    ShowPosture,
    Stand,
    Wait,
    WalkTo,
    validate_scenario,
    walk_through,
)
from .simulation import RobotHandle, Simulation
from .specs import (
    Box,
    CarryObject,
    Clothing,
    Cylinder,
    DriveLimits,
    NoiseConfig,
    PersonSpec,
    Pose2D,
    RobotConfig,
    Target,
    Wall,
    WorldSpec,
    validate_world,
)
from .truth import GroundTruth
from .worlds import BUILTIN_WORLDS, builtin_world, classroom_world, office_world

__all__ = [
    "BUILTIN_WORLDS",
    "LIGHTING_PRESETS",
    "Appear",
    "Approach",
    "At",
    "Box",
    "CameraFrame",
    "CameraIntrinsics",
    "CarryObject",
    "Clothing",
    "Cue",
    "Cylinder",
    "DriveLimits",
    "FaceRobot",
    "GripperState",
    "GroundTruth",
    "LaserScan",
    "Leave",
    "Lighting",
    "NoiseConfig",
    "Odometry",
    "On",
    "PersonSpec",
    "Pose2D",
    "PoseEstimate",
    "Posture",
    "PtzState",
    "Receive",
    "RobotConfig",
    "RobotHandle",
    "Scenario",
    "ScenarioError",
    "ShowPosture",
    "Simulation",
    "SonarReadings",
    "Stand",
    "Target",
    "Wait",
    "WalkTo",
    "Wall",
    "WorldError",
    "WorldSpec",
    "builtin_world",
    "classroom_world",
    "lighting_named",
    "office_world",
    "validate_scenario",
    "validate_world",
    "walk_through",
]

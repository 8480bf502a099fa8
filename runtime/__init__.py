"""Executes compiled programs: behavior primitives, fusion, behavior networks, task scheduling.

The public surface, for the simulator and detector wiring:

    runtime = Runtime(program)                      # a bnet.ir.Program
    command = runtime.tick(time, snapshot, postures)  # SensorSnapshot, [PostureEvent]
    rows = table_rows(runtime.trace)                # Table IV/V rows from the trace
    text = dump_state(runtime); load_state(Runtime(program), text)   # survive a restart

See docs/runtime.md.
"""

from .drive import DriveConfig
from .errors import (
    PostureEventError,
    ProgramError,
    RuntimeInputError,
    SnapshotError,
    StateError,
    UnknownSchemaError,
)
from .registry import ENTRY_POINT_GROUP, SchemaRegistry
from .runtime import Runtime, RuntimeConfig
from .schemas import ActionSchema, MotorSchema
from .sensors import SensorView
from .snapshot import MotionCommand, Pose, PostureEvent, SensorSnapshot, TargetObservation
from .state import STATE_VERSION, dump_state, load_state
from .status import (
    AttentionMode,
    GripperCommand,
    IgnoreReason,
    RequestAction,
    StepStatus,
    TaskStatus,
)
from .trace import (
    EventKind,
    TableRow,
    Trace,
    TraceEvent,
    read_jsonl,
    table_mismatches,
    table_rows,
)

__all__ = [
    "ENTRY_POINT_GROUP",
    "STATE_VERSION",
    "ActionSchema",
    "AttentionMode",
    "DriveConfig",
    "EventKind",
    "GripperCommand",
    "IgnoreReason",
    "MotionCommand",
    "MotorSchema",
    "Pose",
    "PostureEvent",
    "PostureEventError",
    "ProgramError",
    "RequestAction",
    "Runtime",
    "RuntimeConfig",
    "RuntimeInputError",
    "SchemaRegistry",
    "SensorSnapshot",
    "SensorView",
    "SnapshotError",
    "StateError",
    "StepStatus",
    "TableRow",
    "TargetObservation",
    "TaskStatus",
    "Trace",
    "TraceEvent",
    "UnknownSchemaError",
    "dump_state",
    "load_state",
    "read_jsonl",
    "table_mismatches",
    "table_rows",
]

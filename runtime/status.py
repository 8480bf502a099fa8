"""The enums every part of the runtime speaks in.  Each member says what it means."""

from __future__ import annotations

from enum import StrEnum


class TaskStatus(StrEnum):
    """Where a task is in its lifecycle, as the scheduler sees it."""

    IDLE = "idle"
    """Not requested: nothing to do for it."""
    QUEUED = "queued"
    """Requested (or interrupted) and waiting for its turn in the queue."""
    RUNNING = "running"
    """The current task: its network is monitored and drives the robot."""
    COMPLETED = "completed"
    """Its top network's goal was achieved."""
    FAILED = "failed"
    """It could not progress for too long and was abandoned; the trace says why."""


class StepStatus(StrEnum):
    """The status of one metabehavior (a fusion use or a network use) inside a task."""

    DISABLED = "disabled"
    """Its parent is not active (or its task is not current): it is not relevant now."""
    WAITING = "waiting"
    """Its parent is active but a link precondition does not hold yet."""
    ACTIVE = "active"
    """Preconditions hold and its goal is not achieved: it is being executed."""
    ACHIEVED = "achieved"
    """Its goal was achieved in context; stays so (latched) unless undone by a link."""


class RequestAction(StrEnum):
    """What the control module did with a request (the "Robot action" column)."""

    SWITCH = "switch"
    """The requested task became the current task."""
    CONTINUE = "continue"
    """The request was queued; the current task goes on."""


class IgnoreReason(StrEnum):
    """Why a request was not acted on."""

    ALREADY_RUNNING = "already_running"
    """The requested task is the current task."""
    ALREADY_QUEUED = "already_queued"
    """The requested task is already waiting in the queue."""
    REQUESTER_COOLDOWN = "requester_cooldown"
    """The user made a request less than `interaction.ignore_requester` seconds ago."""
    IDLE_TASK = "idle_task"
    """The posture is bound to the idle task, which is never requested."""
    UNBOUND_POSTURE = "unbound_posture"
    """The user has no task bound to this posture."""


class AttentionMode(StrEnum):
    """What the robot is doing about people around it."""

    NONE = "none"
    """Nobody needs attention: the current task drives at full speed."""
    WAITING = "waiting"
    """A standing user is in view: slow down and wait for them to come close."""
    APPROACHING = "approaching"
    """A user shows a non-standing posture: turn to them and approach while it persists."""


class GripperCommand(StrEnum):
    """What the gripper should do this tick."""

    HOLD = "hold"
    """Keep the gripper as it is."""
    CLOSE = "close"
    """Close the paddles on the object between them (pick up)."""
    OPEN = "open"
    """Open the paddles (drop)."""

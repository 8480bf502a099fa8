"""What the judge must know of the program: no more than the rules it checks."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from bnet import ir
from bnet.common.errors import BnetError

RANK = {"low": 0, "medium": 1, "high": 2}


@dataclass(frozen=True, slots=True)
class JudgeSpec:
    """Priorities, queue policy, posture bindings and interaction windows of one program."""

    priorities: dict[str, int]
    """Task id -> rank (0 low, 1 medium, 2 high)."""
    idle: str | None
    queue_keys: tuple[str, ...]
    """Most significant first: "priority", "fifo" or "lifo"."""
    bindings: dict[str, dict[str, str]]
    """User -> posture -> task."""
    ignore_requester: float
    ignore_passerby: float
    attention_posture: str
    request_after: float = 0.0
    """A posture held this long is a request (shorter, it is none)."""

    @classmethod
    def from_program(cls, program: ir.Program, scenario: ir.Scenario) -> JudgeSpec:
        idle = next((task.id for task in program.tasks if task.idle), None)
        return cls(
            priorities={task.id: RANK[task.priority] for task in program.tasks},
            idle=idle,
            queue_keys=tuple(scenario.queue.keys),
            bindings={
                user.name: {binding.posture: binding.task for binding in user.requests}
                for user in program.users
            },
            ignore_requester=program.interaction.ignore_requester,
            ignore_passerby=program.interaction.ignore_passerby,
            attention_posture=program.interaction.attention_posture,
            request_after=program.interaction.request_after,
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "priorities": self.priorities,
            "idle": self.idle,
            "queue_keys": list(self.queue_keys),
            "bindings": self.bindings,
            "ignore_requester": self.ignore_requester,
            "ignore_passerby": self.ignore_passerby,
            "attention_posture": self.attention_posture,
            "request_after": self.request_after,
        }

    @classmethod
    def from_dict(cls, data: object, *, source: str) -> JudgeSpec:
        """Read the spec stored in run.json, refusing a malformed one by name."""
        try:
            if not isinstance(data, dict):
                raise TypeError("not an object")
            priorities = {str(k): int(v) for k, v in dict(data["priorities"]).items()}
            bindings = {
                str(user): {str(p): str(t) for p, t in dict(postures).items()}
                for user, postures in dict(data["bindings"]).items()
            }
            keys = tuple(str(key) for key in data["queue_keys"])
            if any(key not in ("priority", "fifo", "lifo") for key in keys):
                raise ValueError(f"unknown queue key in {keys}")
            idle = data["idle"]
            return cls(
                priorities=priorities,
                idle=None if idle is None else str(idle),
                queue_keys=keys,
                bindings=bindings,
                ignore_requester=float(data["ignore_requester"]),
                ignore_passerby=float(data["ignore_passerby"]),
                attention_posture=str(data["attention_posture"]),
                # Folders written before the judge knew it: every episode counts.
                request_after=float(data.get("request_after", 0.0)),
            )
        except (KeyError, TypeError, ValueError) as error:
            raise BnetError(f"malformed judge spec in run.json ({error})", path=source) from None

"""Errors the simulator raises for bad input: a broken world spec or scenario."""

from __future__ import annotations

from bnet.common.errors import BnetError


class WorldError(BnetError):
    """A world spec cannot be built: overlapping start pose, bad geometry, unknown color...

    `problems` lists every problem found, so a user fixes them all in one pass.
    """

    def __init__(self, problems: list[str] | str, *, hint: str | None = None) -> None:
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        if len(self.problems) == 1:
            message = self.problems[0]
        else:
            lines = "\n".join(f"  - {problem}" for problem in self.problems)
            message = f"the world has {len(self.problems)} problems:\n{lines}"
        super().__init__(message, hint=hint)


class ScenarioError(WorldError):
    """A scenario refers to something the world does not have, or has a bad action."""

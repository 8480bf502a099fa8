"""Errors that perception reports as the user's mistake rather than a bug."""

from __future__ import annotations

from bnet.common.errors import BnetError


class PerceptionError(BnetError):
    """Bad input to perception: a wrong image, a bad option, too little training footage."""


class ModelFileError(PerceptionError):
    """A posture-model file that is missing, corrupt, truncated, foreign or of another version."""

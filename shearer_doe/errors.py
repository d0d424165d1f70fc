"""The exception hierarchy of shearer-doe.

A :class:`ShearerDoeError` is a user's mistake or a bad input: the command-line interface turns it
into one line on stderr and exit code 2. Any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "DesignError",
    "InvalidParameterError",
    "RecordingFormatError",
    "ShearerDoeError",
    "SimulationError",
]


class ShearerDoeError(Exception):
    """Base class of every error that is the user's to fix."""


class InvalidParameterError(ShearerDoeError, ValueError, TypeError):
    """A function argument has the wrong type or value."""


class ConfigError(ShearerDoeError, ValueError):
    """A configuration file is missing, malformed, or has a wrong key or value.

    The message names the file and the dotted key.
    """


class DesignError(ShearerDoeError, ValueError):
    """The factors do not fit an array, or an array fails its orthogonality check."""


class RecordingFormatError(ShearerDoeError, ValueError):
    """A recording file cannot be read or holds data that cannot be used."""


class SimulationError(ShearerDoeError, RuntimeError):
    """The integrator failed; carries the solver's status and message."""

    def __init__(self, message: str, *, status: int = -1) -> None:
        super().__init__(message)
        self.status = status

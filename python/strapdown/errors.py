"""The exception hierarchy of strapdown.

Every error the package raises on purpose is a :class:`StrapdownError`. Bad input (a wrong shape,
a NaN, an impossible parameter, a bad scenario key) is an :class:`InvalidInputError`, which is
also a :class:`ValueError`. The compiled core raises these same classes.
"""

from __future__ import annotations

__all__ = [
    "InternalError",
    "InvalidInputError",
    "NumericalError",
    "OutputError",
    "PaperMisprintWarning",
    "RunStoppedError",
    "ScenarioError",
    "StrapdownError",
]


class StrapdownError(Exception):
    """Root of every exception that strapdown raises on purpose."""


class InvalidInputError(StrapdownError, ValueError):
    """An argument, array or scenario value is not allowed; the message names it."""


class ScenarioError(InvalidInputError):
    """A scenario file or name is not allowed: a TOML syntax error, an unknown key, a wrong type,
    a value out of range or a missing key. The message gives the key path, the bad value and what
    is allowed."""


class NumericalError(StrapdownError):
    """A computation cannot go on: a singular system, a solver that does not converge, a run that
    diverges. The message says where."""


class InternalError(StrapdownError):
    """A bug in strapdown (a caught panic of the compiled core)."""


class PaperMisprintWarning(UserWarning):
    """A computation reproduces one of the paper's misprints on request (spec section 10)."""


class RunStoppedError(NumericalError):
    """A navigation run that could not go on (it diverged below the radius limit, or a sample
    could not be compensated). ``partial`` holds what was computed before: an
    ``xarray.Dataset`` of the samples so far (a list of them for a batch)."""

    def __init__(self, message: str, partial: object) -> None:
        super().__init__(message)
        self.partial = partial


class OutputError(StrapdownError):
    """A result file or folder could not be written for a reason of the environment (a full
    disk, a file over the size limit, an I/O error), not of the input. The message names the path
    and the reason; the command exits with code 1."""

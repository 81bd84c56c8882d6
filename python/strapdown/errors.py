"""The exception hierarchy of strapdown.

Every error the package raises on purpose is a :class:`StrapdownError`. Bad input (a wrong shape,
a NaN, an impossible parameter, a bad scenario key) is an :class:`InvalidInputError`, which is
also a :class:`ValueError`. The compiled core raises these same classes.
"""

from __future__ import annotations

import math
from typing import Any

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


class PendulumStabilityWarning(UserWarning):
    """A truth motion brings an accelerometer's pendulum near or past its static stability
    limit: the specific force along its arm approaches k_Y/(m L) (spec section 3, "Static
    stability of a pendulum")."""


class RunStoppedError(NumericalError):
    """A navigation run that could not go on. ``kind`` says why (``"diverged"``: the position
    left [``min_radius_m``, 1.5e9 m] from the Earth's centre; ``"unrecoverable"``: a sample could
    not be compensated; ``"non-finite-output"``: an output overflowed, the message names it),
    ``sample`` is the index of the input sample where it stopped and ``time_s`` its time (s).
    ``partial`` holds what was computed before: an ``xarray.Dataset`` of the samples so far (a
    list of them for a batch). The compiled core raises it with ``partial`` still ``None``; the
    Python layer attaches the Dataset before it reaches the caller."""

    def __init__(
        self,
        message: str,
        partial: Any = None,
        kind: str = "",
        sample: int = -1,
        time_s: float = math.nan,
    ) -> None:
        super().__init__(message)
        self.partial: Any = partial
        self.kind = kind
        self.sample = sample
        self.time_s = time_s


class OutputError(StrapdownError):
    """A result file or folder could not be written for a reason of the environment (a full
    disk, a file over the size limit, an I/O error), not of the input. The message names the path
    and the reason; the command exits with code 1."""

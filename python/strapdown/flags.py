"""The per-sample flags (``docs/architecture.md``, "Per-sample flags"): one ``uint32`` bit set
carried from the sensors through compensation and navigation to the output files.

The bits are the compiled core's constants (``strapdown_core::flags``), exported by the binding,
so this module restates no value. Test a flag array with ``flags & Flag.SATURATED``.
"""

from __future__ import annotations

import enum

from strapdown import _core

__all__ = ["Flag"]

_BITS: dict[str, int] = dict(_core.FLAGS)


class Flag(enum.IntFlag):
    """The flag bits; each value is the core's constant of the same name (a test checks that the
    members are exactly the core's)."""

    SATURATED = _BITS["SATURATED"]
    """An angle was at an instrument's stop (forward model) or beyond it (inversion)."""
    SINGULAR = _BITS["SINGULAR"]
    """The gyro system's determinant or the accelerometers' Δ was too close to zero."""
    NOT_CONVERGED = _BITS["NOT_CONVERGED"]
    """The Newton solve of the gyro system did not converge."""
    INVALID_INPUT = _BITS["INVALID_INPUT"]
    """An input sample was NaN or infinite; the sample's outputs are not valid."""
    FRICTION_BAND = _BITS["FRICTION_BAND"]
    """A pendulum was stuck by dry friction (or one was within the stencils' reach)."""
    EDGE_WINDOW = _BITS["EDGE_WINDOW"]
    """The derivative estimate used a one-sided window (the first or last samples)."""
    UNSTABLE_PENDULUM = _BITS["UNSTABLE_PENDULUM"]
    """A pendulum had no restoring stiffness (the specific force along its arm beyond
    k_Y/(m L)); set by the forward sensor model on the samples where it happens."""
    GIMBAL_LOCK = _BITS["GIMBAL_LOCK"]
    """Pitch within 1e-6 rad of ±90°: yaw and roll are not separable there."""
    DIVERGED = _BITS["DIVERGED"]
    """The position went below the centre-distance limit or left the valid domain."""

"""The per-sample flags (``docs/architecture.md``, "Per-sample flags"): one ``uint32`` bit set
carried from the sensors through compensation and navigation to the output files.

The core's word has two halves: :class:`Flag`, what happened to the sample, and
:class:`InstrumentFlag`, to which instrument (saturated, per output angle; stuck by friction,
per pendulum). The arrays of the low-level calls (:func:`strapdown.compensation.recover`,
:func:`strapdown.sensors.deflection_angles`) hold the whole word; the result Datasets and files
hold the halves apart, as ``flags`` and ``instrument_flags`` (:func:`split`).

The bits are the compiled core's constants (``strapdown_core::flags``), exported by the binding,
so this module restates no value. Test a flag array with ``flags & Flag.SATURATED`` or
``instrument_flags & InstrumentFlag.GYRO_Z_SATURATED``.
"""

from __future__ import annotations

import enum

import numpy as np
import numpy.typing as npt

from strapdown import _core

__all__ = ["INSTRUMENT_BITS", "Flag", "InstrumentFlag", "instrument_name", "split"]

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


_INSTRUMENT: dict[str, int] = dict(_core.INSTRUMENT_FLAGS)

INSTRUMENT_BITS: int = _core.INSTRUMENT_BITS
"""The bits of the word that are :class:`InstrumentFlag` members (the core's
``INSTRUMENT_BITS``)."""


class InstrumentFlag(enum.IntFlag):
    """Which instrument a sample's ``SATURATED`` or ``FRICTION_BAND`` is about, by the body axis
    of its output angle (G1, G2, G3 read β_Z, β_X, β_Y; A1, A2, A3 read φ_Z, φ_X, φ_Y). Each bit
    is set by the same test as its :class:`Flag` (the forward model's stop or stuck state, the
    inversion's stop test), and a derivative carries the bits of the samples its stencil reaches,
    as it carries their ``SATURATED``; each value is the core's constant of the same name."""

    GYRO_X_SATURATED = _INSTRUMENT["GYRO_X_SATURATED"]
    """β_X (G2) was at its stop."""
    GYRO_Y_SATURATED = _INSTRUMENT["GYRO_Y_SATURATED"]
    """β_Y (G3) was at its stop."""
    GYRO_Z_SATURATED = _INSTRUMENT["GYRO_Z_SATURATED"]
    """β_Z (G1) was at its stop."""
    ACCEL_X_SATURATED = _INSTRUMENT["ACCEL_X_SATURATED"]
    """φ_X (A2) was at its stop."""
    ACCEL_Y_SATURATED = _INSTRUMENT["ACCEL_Y_SATURATED"]
    """φ_Y (A3) was at its stop."""
    ACCEL_Z_SATURATED = _INSTRUMENT["ACCEL_Z_SATURATED"]
    """φ_Z (A1) was at its stop."""
    ACCEL_X_STUCK = _INSTRUMENT["ACCEL_X_STUCK"]
    """The pendulum of φ_X (A2) was stuck by friction."""
    ACCEL_Y_STUCK = _INSTRUMENT["ACCEL_Y_STUCK"]
    """The pendulum of φ_Y (A3) was stuck by friction."""
    ACCEL_Z_STUCK = _INSTRUMENT["ACCEL_Z_STUCK"]
    """The pendulum of φ_Z (A1) was stuck by friction."""


def split(
    word: npt.NDArray[np.uint32],
) -> tuple[npt.NDArray[np.uint32], npt.NDArray[np.uint32]]:
    """The core's flag words (N,) as (``flags``, ``instrument_flags``): the :class:`Flag` bits
    and the :class:`InstrumentFlag` bits, each (N,) uint32."""
    bits = np.asarray(word, dtype=np.uint32)
    mask = np.uint32(INSTRUMENT_BITS)
    return bits & ~mask, bits & mask


def instrument_name(flag: InstrumentFlag) -> str:
    """The flag as the console spells it: ``"gyro z saturated"``, ``"accel x stuck"``."""
    return str(flag.name).lower().replace("_", " ")

"""The kinematic-algorithmic compensation (blocks 1 and 2 of the paper; spec section 4): the body
rate ω, its derivative ω̇ and the apparent acceleration W recovered from the deflection angles.

Levels (:data:`LEVELS`): ``naive`` (ω_i = C β/H, W_i = k_Y φ/(m L): what known schemes do),
``paper`` (the paper's steady-state eqs. 3 and 4 with B ω̇ and I ω̇) and ``full`` (every term of
spec section 3: damping, the elements' own angular accelerations, the accelerometers' centrifugal
D-term and dry friction). ω̇ comes from one pass of five-point derivatives of the ω recovered
without the B ω̇ term, corrected for that term to first order (its derivative by the product
rule), stable at every sampling rate; angle derivatives from the same stencils, whose nodes are
spread over several samples above 10 kHz. The first and last :func:`latency_samples` samples use
one-sided stencils and carry the ``EDGE_WINDOW`` flag.

:func:`level_table` with :func:`paper_table2_angles` gives the comparison of the levels on the
paper's Table 2 (printed by ``pytest -s tests/test_compensation.py -k table``).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from strapdown import _core
from strapdown._layout import AXES, component_column
from strapdown._validation import FloatArray, column, rows3_only
from strapdown.errors import InvalidInputError
from strapdown.flags import Flag
from strapdown.sensors import LEVELS, CompensationLevel, SensorBlock

__all__ = [
    "LEVELS",
    "CompensationLevel",
    "LevelRow",
    "LevelTable",
    "Recovered",
    "latency_samples",
    "level_table",
    "paper_table2_angles",
    "recover",
]


def latency_samples(level: CompensationLevel, rate_hz: float) -> int:
    """Latency of the core's streaming compensator (samples) at ``level`` and sampling rate
    ``rate_hz`` (Hz, > 0): 2·stride per differentiation stage (one stage at ``naive`` and
    ``paper``, two at ``full``), where the stride is the number of samples between stencil nodes,
    round(1e-4 s · rate_hz) within 1..16. Up to 10 kHz: 2 (naive), 2 (paper), 4 (full). The first
    and last that many samples of a batch carry ``EDGE_WINDOW``."""
    level = _level(level)
    is_number = isinstance(rate_hz, (int, float)) and not isinstance(rate_hz, bool)
    if not (is_number and math.isfinite(rate_hz) and rate_hz > 0):
        raise InvalidInputError(f"rate_hz must be a positive finite number, got {rate_hz!r}")
    return _core.latency_samples(level, 1.0 / rate_hz)


class Recovered(NamedTuple):
    """Output of :func:`recover`: ``omega_b_rad_s`` ω (rad/s), ``omega_dot_b_rad_s2`` ω̇
    (rad/s²) and ``w_b_m_s2`` W (m/s²), each (N, 3) in body axes, and ``flags`` (N,) uint32
    (:class:`strapdown.flags.Flag`). Samples flagged ``SINGULAR`` or ``INVALID_INPUT`` hold NaN."""

    omega_b_rad_s: FloatArray
    omega_dot_b_rad_s2: FloatArray
    w_b_m_s2: FloatArray
    flags: npt.NDArray[np.uint32]


def _level(level: Any) -> CompensationLevel:
    if level not in LEVELS:
        raise InvalidInputError(f"level must be one of {list(LEVELS)}, got {level!r}")
    return level  # type: ignore[no-any-return]


def recover(
    t_s: Any,
    beta_rad: Any,
    phi_rad: Any,
    block: SensorBlock,
    level: CompensationLevel = "paper",
) -> Recovered:
    """ω, ω̇ and W from the deflection angles.

    Parameters
    ----------
    t_s
        Sample times, shape (N,), s: finite, strictly increasing and evenly spaced (the core's
        relative tolerance ``INTERVAL_TOLERANCE``, 1e-6), else
        :class:`~strapdown.errors.InvalidInputError`.
    beta_rad, phi_rad
        Gyro angles (β_X, β_Y, β_Z) and accelerometer angles (φ_X, φ_Y, φ_Z), shape (N, 3), rad,
        by output (body) axis. A NaN sample is flagged ``INVALID_INPUT`` (with the samples whose
        derivative stencils reach it) instead of refused; :func:`strapdown.process_angles`,
        which must navigate through every sample, refuses it.
    block
        The instruments.
    level
        ``"naive"``, ``"paper"`` (default) or ``"full"``.

    Returns
    -------
    Recovered
        ``omega_b_rad_s``, ``omega_dot_b_rad_s2``, ``w_b_m_s2`` (N, 3), body axes, and ``flags``.
    """
    level = _level(level)
    if not isinstance(block, SensorBlock):
        raise InvalidInputError(f"block must be a SensorBlock, got {block!r}")
    times, _ = column(t_s, "t_s")
    omega, omega_dot, w, flags = _core.recover(
        times,
        rows3_only(beta_rad, "beta_rad"),
        rows3_only(phi_rad, "phi_rad"),
        block,
        level,
    )
    return Recovered(omega, omega_dot, w, flags)


def paper_table2_angles(t_s: Any) -> tuple[FloatArray, FloatArray]:
    """The sensor-angle laws of the paper's Table 2 at ``t_s`` (N,), s: ``(beta_rad, phi_rad)``,
    each (N, 3), rad, by body axis: β = (0.1 sin 0.8t, 0.07 sin t, 0.13 sin 0.2t),
    φ = (0.05 sin 2t, 0.1 sin 1.1t, sin 0.6t)."""
    t, _ = column(t_s, "t_s")
    if not np.all(np.isfinite(t)):
        raise InvalidInputError("t_s must be finite")
    beta = np.column_stack([0.1 * np.sin(0.8 * t), 0.07 * np.sin(t), 0.13 * np.sin(0.2 * t)])
    phi = np.column_stack([0.05 * np.sin(2.0 * t), 0.1 * np.sin(1.1 * t), np.sin(0.6 * t)])
    return beta, phi


class LevelRow(NamedTuple):
    """One component of :class:`LevelTable`: the largest absolute value of ``quantity``
    (``omega_b_x_rad_s`` … ``w_b_z_m_s2``, the CSV column names) at each level over the centred
    samples, and the largest absolute differences between the levels (same unit)."""

    quantity: str
    naive: float
    paper: float
    full: float
    paper_minus_naive: float
    full_minus_paper: float


class LevelTable(NamedTuple):
    """Amplitudes of ω and W at each level and of the differences between levels: the size of
    the methodological errors the paper's method (``paper − naive``) and the complete model
    (``full − paper``) remove."""

    rows: tuple[LevelRow, ...]

    def format(self) -> str:
        """The table as fixed-width text."""
        header = ("quantity", "naive", "paper", "full", "paper-naive", "full-paper")
        lines = [f"{header[0]:<15}" + "".join(f"{h:>13}" for h in header[1:])]
        for row in self.rows:
            values = row[1:]
            lines.append(f"{row.quantity:<15}" + "".join(f"{v:>13.4e}" for v in values))
        return "\n".join(lines)


def level_table(
    t_s: Any,
    beta_rad: Any,
    phi_rad: Any,
    block: SensorBlock,
) -> LevelTable:
    """Recover ω and W from the same angles at every level and tabulate the amplitudes (largest
    absolute values over the samples without ``EDGE_WINDOW``) and the level differences.

    ``t_s`` (N,), s; ``beta_rad``, ``phi_rad`` (N, 3), rad, by body axis (e.g. from
    :func:`paper_table2_angles`)."""
    results = {level: recover(t_s, beta_rad, phi_rad, block, level) for level in LEVELS}
    centred = np.ones(len(results["full"].flags), dtype=bool)
    for result in results.values():
        centred &= (result.flags & Flag.EDGE_WINDOW) == 0
    rows = []
    for field in ("omega_b_rad_s", "w_b_m_s2"):
        values = {level: getattr(result, field)[centred] for level, result in results.items()}
        for axis, name in enumerate(AXES):
            quantity = component_column(field, name)

            def amplitude(array: FloatArray, axis: int = axis) -> float:
                return float(np.max(np.abs(array[:, axis]))) if len(array) else float("nan")

            rows.append(
                LevelRow(
                    quantity,
                    amplitude(values["naive"]),
                    amplitude(values["paper"]),
                    amplitude(values["full"]),
                    amplitude(values["paper"] - values["naive"]),
                    amplitude(values["full"] - values["paper"]),
                )
            )
    return LevelTable(tuple(rows))

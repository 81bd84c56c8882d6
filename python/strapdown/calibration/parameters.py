"""What the calibration estimates, and how it maps to a sensor block (spec section 3).

Dividing the gyro equation by H and the accelerometer equation by m L leaves only ratios:

    (B/H)(β̈ + ω̇_k) + (b/H) β̇ + (C/H) β = ω_i cos β + ω_j sin β + (Q/H)[…]
    (I/mL)(φ̈ + ω̇_k) + (k_D/mL) φ̇ + (k_Y/mL) φ + (Q_co/mL) sgn φ̇ = W_i cos φ + W_j sin φ + (D/mL)[…]

so angles recorded under a known table motion determine C/H, B/H, b/H, Q/H and k_Y/(mL),
I/(mL), k_D/(mL), D/(mL), and nothing more: H, m and L themselves need an absolute torque or mass
reference. Those ratios are also all the compensation needs (it solves the same equations), so a
block with the nominal H, m, L and the estimated ratios compensates exactly as the true one.
Each reading also has a pick-off zero offset (bias, rad), each instrument a misalignment of its
axes (a rotation vector δ in body axes, rad: the instrument's axes are the body axes turned by δ,
as :func:`strapdown.instruments.misaligned_angles` applies it) and each accelerometer its dry
friction Q_co/(mL) (m/s²), estimated beside the ratios.

A parameter vector holds, per instrument G1, G2, G3, A1, A2, A3 (that order, the slices of
:data:`INSTRUMENT_SLICES`), its four ratios, its bias, its misalignment about body x, y, z and,
for an accelerometer, Q_co/(mL). The fit works in normalised units: value = nominal + scale · x,
with the scale the nominal ratio's magnitude (B/H's for a zero Q/H, I/mL's for a zero D/mL),
1e-3 rad for a bias (:data:`BIAS_SCALE_RAD`), 1 mrad for a misalignment
(:data:`MISALIGNMENT_SCALE_RAD`) and 1e-3 m/s² for Q_co/(mL) (:data:`FRICTION_SCALE_M_S2`).
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from strapdown._validation import FloatArray
from strapdown.instruments import ANGLE_COLUMN, INSTRUMENTS
from strapdown.sensors import Accelerometer, Gyro, SensorBlock

__all__ = [
    "ACCELEROMETER_RATIOS",
    "BIAS",
    "BIAS_SCALE_RAD",
    "FRICTION",
    "FRICTION_SCALE_M_S2",
    "GYRO_RATIOS",
    "INSTRUMENT_SLICES",
    "MISALIGNMENT",
    "MISALIGNMENT_SCALE_RAD",
    "ParameterInfo",
    "block_with",
    "channel_of",
    "misalignment_of",
    "nominal_vector",
    "parameter_table",
    "ratios_of",
]

GYRO_RATIOS: tuple[tuple[str, str, str], ...] = (
    ("spring_rate_over_h_1_s", "C/H", "1/s"),
    ("inertia_over_h_s", "B/H", "s"),
    ("damping_over_h", "b/H", "1"),
    ("q_over_h_s", "Q/H", "s"),
)
"""The gyro ratios: (key, symbol, unit)."""

ACCELEROMETER_RATIOS: tuple[tuple[str, str, str], ...] = (
    ("spring_rate_over_ml_m_s2", "k_Y/(mL)", "m/s2"),
    ("inertia_over_ml_m", "I/(mL)", "m"),
    ("damping_over_ml_m_s", "k_D/(mL)", "m/s"),
    ("d_over_ml_m", "D/(mL)", "m"),
)
"""The accelerometer ratios: (key, symbol, unit)."""

BIAS = 4
"""Index of the pick-off bias within an instrument's parameters (after the four ratios)."""

MISALIGNMENT = slice(5, 8)
"""Indices of the misalignment about body x, y, z within an instrument's parameters."""

FRICTION = 8
"""Index of Q_co/(mL) within an accelerometer's parameters (a gyro has none)."""

_COUNTS = (8, 8, 8, 9, 9, 9)
INSTRUMENT_SLICES: tuple[slice, ...] = tuple(
    slice(sum(_COUNTS[:n]), sum(_COUNTS[: n + 1])) for n in range(len(_COUNTS))
)
"""Each instrument's part of the parameter vector, G1 … A3."""

BIAS_SCALE_RAD = 1e-3
"""Scale of the normalised pick-off bias (rad)."""

MISALIGNMENT_SCALE_RAD = 1e-3
"""Scale of a misalignment component (rad): a mounting tolerance of 1 mrad."""

FRICTION_SCALE_M_S2 = 1e-3
"""Scale of Q_co/(mL) (m/s², about 100 µg of acceleration held by friction)."""


class ParameterInfo(NamedTuple):
    """One estimated parameter: ``instrument`` (G1 … A3), ``key``, ``symbol``, ``unit``, the
    ``nominal`` value and the ``scale`` of its normalised unit."""

    instrument: str
    key: str
    symbol: str
    unit: str
    nominal: float
    scale: float


def channel_of(instrument: str) -> tuple[str, int]:
    """("beta" or "phi", column) of the angle ``instrument`` reads."""
    return ("beta" if instrument.startswith("G") else "phi"), ANGLE_COLUMN[instrument]


def _gyro_ratios(gyro: Gyro) -> FloatArray:
    h = gyro.angular_momentum_kg_m2_s
    return (
        np.array(
            [gyro.spring_rate_n_m_rad, gyro.inertia_kg_m2, gyro.damping_n_m_s_rad, gyro.q_kg_m2]
        )
        / h
    )


def _accelerometer_ratios(accelerometer: Accelerometer) -> FloatArray:
    ml = accelerometer.mass_kg * accelerometer.arm_m
    return (
        np.array(
            [
                accelerometer.spring_rate_n_m_rad,
                accelerometer.inertia_kg_m2,
                accelerometer.damping_n_m_s_rad,
                accelerometer.d_kg_m2,
            ]
        )
        / ml
    )


def _instruments(block: SensorBlock) -> list[Gyro | Accelerometer]:
    return [*block.gyros, *block.accelerometers]


def ratios_of(block: SensorBlock) -> FloatArray:
    """The four ratios of each instrument, (6, 4), rows G1 … A3 (columns as
    :data:`GYRO_RATIOS` and :data:`ACCELEROMETER_RATIOS`)."""
    rows = [_gyro_ratios(g) for g in block.gyros]
    rows += [_accelerometer_ratios(a) for a in block.accelerometers]
    return np.array(rows)


def parameter_table(nominal: SensorBlock) -> list[ParameterInfo]:
    """Every estimated parameter, instrument by instrument, in the order of the vector."""
    ratios = ratios_of(nominal)
    table: list[ParameterInfo] = []
    for row, name in enumerate(INSTRUMENTS):
        names = GYRO_RATIOS if name.startswith("G") else ACCELEROMETER_RATIOS
        values = ratios[row]
        for column, (key, symbol, unit) in enumerate(names):
            fallback = abs(values[1])  # a zero Q/H or D/mL is scaled by B/H or I/mL
            scale = abs(values[column]) if values[column] != 0.0 else fallback
            table.append(ParameterInfo(name, key, symbol, unit, float(values[column]), scale))
        item = nominal.gyros[row] if row < 3 else nominal.accelerometers[row - 3]
        bias = item.pickoff_bias_rad
        table.append(ParameterInfo(name, "bias_rad", "bias", "rad", bias, BIAS_SCALE_RAD))
        for axis in "xyz":
            table.append(
                ParameterInfo(
                    name,
                    f"misalignment_{axis}_rad",
                    f"misalignment {axis}",
                    "rad",
                    0.0,
                    MISALIGNMENT_SCALE_RAD,
                )
            )
        if isinstance(item, Accelerometer):
            friction = item.friction_n_m / (item.mass_kg * item.arm_m)
            table.append(
                ParameterInfo(
                    name,
                    "friction_over_ml_m_s2",
                    "Q_co/(mL)",
                    "m/s2",
                    friction,
                    FRICTION_SCALE_M_S2,
                )
            )
    return table


def nominal_vector(table: list[ParameterInfo]) -> FloatArray:
    """The nominal values of ``table`` in physical units."""
    return np.array([p.nominal for p in table])


def block_with(nominal: SensorBlock, values: FloatArray) -> SensorBlock:
    """``nominal`` with the ratios, pick-off biases (``pickoff_bias_rad``) and dry friction of
    ``values`` (physical units, the order of :func:`parameter_table`) and its own H, m and L;
    the misalignments are not part of a block (:func:`misalignment_of`)."""
    parts = [values[part] for part in INSTRUMENT_SLICES]
    gyros = []
    for row, gyro in enumerate(nominal.gyros):
        h = gyro.angular_momentum_kg_m2_s
        c, b_inertia, damping, q = parts[row][:4] * h
        gyros.append(
            dataclasses.replace(
                gyro,
                spring_rate_n_m_rad=c,
                inertia_kg_m2=b_inertia,
                damping_n_m_s_rad=damping,
                q_kg_m2=q,
                pickoff_bias_rad=float(parts[row][BIAS]),
            )
        )
    accelerometers = []
    for offset, accelerometer in enumerate(nominal.accelerometers):
        ml = accelerometer.mass_kg * accelerometer.arm_m
        part = parts[3 + offset]
        k_y, inertia, k_d, d = part[:4] * ml
        accelerometers.append(
            dataclasses.replace(
                accelerometer,
                spring_rate_n_m_rad=k_y,
                inertia_kg_m2=inertia,
                damping_n_m_s_rad=k_d,
                d_kg_m2=d,
                friction_n_m=float(part[FRICTION]) * ml,
                pickoff_bias_rad=float(part[BIAS]),
            )
        )
    return dataclasses.replace(
        nominal,
        gyros=(gyros[0], gyros[1], gyros[2]),
        accelerometers=(accelerometers[0], accelerometers[1], accelerometers[2]),
        assumptions=(*nominal.assumptions, "ratios estimated by strapdown calibrate"),
    )


def misalignment_of(values: FloatArray) -> dict[str, FloatArray]:
    """The misalignment rotation vector (rad, body axes) of each instrument in ``values``
    (physical units, the order of :func:`parameter_table`), by name."""
    return {
        name: np.array(values[part][MISALIGNMENT])
        for name, part in zip(INSTRUMENTS, INSTRUMENT_SLICES, strict=True)
    }

"""The sensor block: three spring-restrained rate gyros and three pendulous accelerometers
(blocks 1 and 2 of the paper; spec sections 2, 3 and 9), and their forward physics.

Instruments are listed in the paper's order, G1, G2, G3 and A1, A2, A3, whose output (hinge) axes
are the body axes Z, X, Y (spec section 2): G1 senses ω_X, G2 ω_Y, G3 ω_Z, and likewise A1–A3
sense W_X, W_Y, W_Z. Angle arrays are ordered by body axis instead: ``beta_rad[:, 0]`` is β_X,
the output of G2. Units are SI; every field name carries its unit.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal, NamedTuple, get_args

import numpy as np
import numpy.typing as npt

from strapdown import _core
from strapdown._validation import FloatArray, column, finite_scalar, rows3_only
from strapdown.errors import InvalidInputError

__all__ = [
    "ACCELEROMETER_PARAMETERS",
    "DEFAULT_MAX_STEP_S",
    "GYRO_PARAMETERS",
    "LEVELS",
    "OUTPUT_AXIS",
    "Accelerometer",
    "CompensationLevel",
    "DeflectionAngles",
    "Gyro",
    "Parameter",
    "SensorBlock",
    "StartName",
    "deflection_angles",
]

OUTPUT_AXIS: tuple[int, int, int] = _core.OUTPUT_AXIS
"""Body axis (0 = X, 1 = Y, 2 = Z) of the output axis of G1, G2, G3 (and of A1, A2, A3): (2, 0,
1), the core's."""

DEFAULT_MAX_STEP_S: float = _core.DEFAULT_MAX_STEP_S
"""Largest integration sub-step of the ``full`` forward model (s), the core's default: one
Radau IIA step per 1 kHz sample (the method is L-stable; the step is bounded by how fast the
motion changes)."""

PAPER_DAMPING_RATIO: float = _core.PAPER_DAMPING_RATIO
"""Damping ratio ζ assumed for every instrument (spec section 9)."""
PAPER_GYRO_STOP_RAD: float = _core.PAPER_GYRO_STOP_RAD
"""Assumed gyro stop (rad): |ω| up to about C·0.5/H ≈ 5.9 rad/s; Table 2 reaches 0.13 rad."""
PAPER_ACCELEROMETER_STOP_RAD: float = _core.PAPER_ACCELEROMETER_STOP_RAD
"""Assumed accelerometer stop (rad): above the 1 rad φ_Z reaches in Table 2, below π/2."""

CompensationLevel = Literal["naive", "paper", "full"]
"""The instrument models of spec section 4, from the simplest: the compensation levels and the
forward-model physics share them (a test checks them against the core's ``Level``)."""
LEVELS: tuple[CompensationLevel, ...] = get_args(CompensationLevel)
"""The levels, from the simplest."""


class Parameter(NamedTuple):
    """One instrument parameter of the core's table (``strapdown_core::sensors``): the field
    name (with its unit), the unit as printed, the allowed values and the symbol and meaning."""

    name: str
    unit: str
    requirement: str
    description: str


GYRO_PARAMETERS: tuple[Parameter, ...] = tuple(Parameter(*p) for p in _core.GYRO_PARAMETERS)
"""The gyro's parameters in field order, from the core: the one definition of the field list."""
ACCELEROMETER_PARAMETERS: tuple[Parameter, ...] = tuple(
    Parameter(*p) for p in _core.ACCELEROMETER_PARAMETERS
)
"""The accelerometer's parameters in field order, from the core."""
StartName = Literal["steady-state", "rest"]
"""How the ``full`` forward model starts: on the slow manifold of the initial motion, or at rest."""


def _as_float(value: Any, name: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from None


@dataclass(frozen=True)
class Gyro:
    """One spring-restrained rate gyro (spec section 3):
    ``B (β̈ + ω̇_k) + b β̇ + C β = H (ω_i cos β + ω_j sin β) + Q [(ω_i² − ω_j²) sin β cos β −
    ω_i ω_j cos 2β]``.

    Attributes: ``inertia_kg_m2`` B (> 0), ``q_kg_m2`` Q = J_spin − J_in,
    ``angular_momentum_kg_m2_s`` H (> 0), ``spring_rate_n_m_rad`` C (> 0),
    ``damping_n_m_s_rad`` b (≥ 0), ``stop_rad`` the gimbal stops ±stop (0 < stop ≤ π/2),
    ``pickoff_bias_rad`` the pick-off's zero offset (issue 15): the forward model's reading is
    the angle plus it and the compensation subtracts it (default 0). The ranges are checked by
    :class:`SensorBlock`, whose message names the instrument.
    """

    inertia_kg_m2: float
    q_kg_m2: float
    angular_momentum_kg_m2_s: float
    spring_rate_n_m_rad: float
    damping_n_m_s_rad: float
    stop_rad: float = PAPER_GYRO_STOP_RAD
    pickoff_bias_rad: float = 0.0

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            object.__setattr__(self, field.name, _as_float(getattr(self, field.name), field.name))


@dataclass(frozen=True)
class Accelerometer:
    """One pendulous accelerometer (spec section 3):
    ``I (φ̈ + ω̇_k) + k_D φ̇ + k_Y φ + Q_co sgn φ̇ = m L (W_i cos φ + W_j sin φ) +
    D [(ω_j² − ω_i²) sin φ cos φ + ω_i ω_j cos 2φ]``.

    Attributes: ``inertia_kg_m2`` I (> 0), ``d_kg_m2`` D = I_⊥ − I_arm, ``damping_n_m_s_rad`` k_D
    (≥ 0), ``spring_rate_n_m_rad`` k_Y (> 0), ``mass_kg`` m (> 0), ``arm_m`` L (> 0),
    ``friction_n_m`` Q_co (≥ 0), ``stop_rad`` the pendulum stops ±stop (0 < stop ≤ π/2),
    ``pickoff_bias_rad`` the pick-off's zero offset, added to the reading by the forward model
    and subtracted by the compensation.
    """

    inertia_kg_m2: float
    d_kg_m2: float
    damping_n_m_s_rad: float
    spring_rate_n_m_rad: float
    mass_kg: float
    arm_m: float
    friction_n_m: float = 0.0
    stop_rad: float = PAPER_ACCELEROMETER_STOP_RAD
    pickoff_bias_rad: float = 0.0

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            object.__setattr__(self, field.name, _as_float(getattr(self, field.name), field.name))


@dataclass(frozen=True)
class SensorBlock:
    """Gyros ``(G1, G2, G3)`` and accelerometers ``(A1, A2, A3)`` in the paper's order, and the
    ``assumptions`` (strings) behind the values where they are not the paper's.

    Construction checks every parameter (B, H, C, I, k_Y, m, L > 0; b, k_D, Q_co ≥ 0; stops in
    (0, π/2]) and raises :class:`~strapdown.errors.InvalidInputError` naming the instrument and
    field, e.g. ``gyros[0] (G1).angular_momentum_kg_m2_s must be > 0, got -1 kg·m²/s``. Change a
    value with :func:`dataclasses.replace`.
    """

    gyros: tuple[Gyro, Gyro, Gyro]
    accelerometers: tuple[Accelerometer, Accelerometer, Accelerometer]
    assumptions: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name, items, kind in (
            ("gyros", self.gyros, Gyro),
            ("accelerometers", self.accelerometers, Accelerometer),
        ):
            if not isinstance(items, (tuple, list)) or len(items) != 3:
                raise InvalidInputError(
                    f"{name} must be a tuple of 3 {kind.__name__}s, got {items!r}"
                )
            for index, item in enumerate(items):
                if not isinstance(item, kind):
                    raise InvalidInputError(
                        f"{name}[{index}] must be a {kind.__name__}, got {item!r}"
                    )
        object.__setattr__(self, "gyros", tuple(self.gyros))
        object.__setattr__(self, "accelerometers", tuple(self.accelerometers))
        object.__setattr__(self, "assumptions", tuple(str(a) for a in self.assumptions))
        _core.check_sensor_block(self)

    @classmethod
    def paper(
        cls,
        damping_ratio: float = PAPER_DAMPING_RATIO,
        gyro_stop_rad: float = PAPER_GYRO_STOP_RAD,
        accelerometer_stop_rad: float = PAPER_ACCELEROMETER_STOP_RAD,
        friction_n_m: float = 0.0,
    ) -> SensorBlock:
        """Table 1 of the paper with the assumptions of spec section 9, each listed in
        ``assumptions``: B = Q, I = D = m L², damping ratio ``damping_ratio`` (b = 2ζ√(B C),
        k_D = 2ζ√(I k_Y)), Q_co = ``friction_n_m`` (N·m), stops ``gyro_stop_rad`` and
        ``accelerometer_stop_rad`` (rad)."""
        damping_ratio = finite_scalar(damping_ratio, "damping_ratio")
        gyro_stop_rad = finite_scalar(gyro_stop_rad, "gyro_stop_rad")
        accelerometer_stop_rad = finite_scalar(accelerometer_stop_rad, "accelerometer_stop_rad")
        friction_n_m = finite_scalar(friction_n_m, "friction_n_m")
        gyro_values, accelerometer_values = _core.paper_sensor_block(damping_ratio)
        g1, g2, g3 = (Gyro(**{**values, "stop_rad": gyro_stop_rad}) for values in gyro_values)
        a1, a2, a3 = (
            Accelerometer(
                **{**values, "friction_n_m": friction_n_m, "stop_rad": accelerometer_stop_rad}
            )
            for values in accelerometer_values
        )
        assumptions = (
            "gyro inertia B_i = Q_i (Table 1 gives only Q)",
            "pendulum inertias I_i = D_i = m L^2 (point mass)",
            f"damping ratio {damping_ratio:g} for b and k_D: b = 2*zeta*sqrt(B C), "
            "k_D = 2*zeta*sqrt(I k_Y)",
            f"dry friction Q_co = {friction_n_m:g} N*m",
            f"gyro stops +/-{gyro_stop_rad:g} rad, accelerometer stops "
            f"+/-{accelerometer_stop_rad:g} rad",
        )
        return cls((g1, g2, g3), (a1, a2, a3), assumptions)


class DeflectionAngles(NamedTuple):
    """Output of :func:`deflection_angles`.

    ``beta_rad`` (N, 3): gyro angles (β_X, β_Y, β_Z), rad, by output (body) axis.
    ``phi_rad`` (N, 3): accelerometer angles (φ_X, φ_Y, φ_Z), rad, by output axis.
    ``saturated`` (N, 6) bool: β_X, β_Y, β_Z, φ_X, φ_Y, φ_Z at a stop at the sample (or during the
    interval before it).
    ``flags`` (N,) uint32: :mod:`strapdown.flags` bits ``SATURATED`` and ``FRICTION_BAND`` (a
    pendulum stuck by dry friction).
    """

    beta_rad: FloatArray
    phi_rad: FloatArray
    saturated: npt.NDArray[np.bool_]
    flags: npt.NDArray[np.uint32]


def deflection_angles(
    t_s: Any,
    omega_b_rad_s: Any,
    omega_dot_b_rad_s2: Any,
    w_b_m_s2: Any,
    block: SensorBlock,
    physics: CompensationLevel = "full",
    max_step_s: float = DEFAULT_MAX_STEP_S,
    start: StartName = "steady-state",
    *,
    misalignment_rad: Mapping[str, Any] | None = None,
) -> DeflectionAngles:
    """The deflection angles of the six instruments of ``block`` at the times ``t_s``.

    Parameters
    ----------
    t_s
        Sample times, shape (N,), s, strictly increasing (need not be even).
    omega_b_rad_s, omega_dot_b_rad_s2, w_b_m_s2
        Body rate ω (rad/s), its derivative ω̇ (rad/s²) and apparent acceleration W (m/s²) at
        ``t_s``, shape (N, 3), body axes. Between samples ω is the cubic Hermite interpolant
        (with ω̇) and W the cubic through the four nearest samples.
    block
        The instruments.
    physics
        ``"full"`` (default): the equations of spec section 3 integrated with Runge–Kutta
        sub-steps of at most ``max_step_s`` (s), dry friction with a stuck phase and stops that
        clamp. ``"paper"``: the steady state of the paper's eqs. 3 and 4. ``"naive"``:
        β = H ω_i / C, φ = m L W_i / k_Y.
    start
        ``"steady-state"`` (default): start on the slow manifold of the initial motion, without
        a start-up transient. ``"rest"``: start at zero deflection and rate.
    misalignment_rad
        Rotation vector δ (3,), rad, body axes, by instrument name (``"G1"`` … ``"A3"``): that
        instrument's axes are the body axes turned by δ and it feels the motion's components
        in them (see :func:`strapdown.instruments.element_turns`); the others are aligned.

    Returns
    -------
    DeflectionAngles
        ``beta_rad``, ``phi_rad`` (N, 3) by body axis, ``saturated`` (N, 6), ``flags`` (N,).

    Raises
    ------
    InvalidInputError
        Bad shapes, non-finite or non-increasing inputs, a bad option, or a ``full`` run that
        would need more than 1e8 sub-steps.
    NumericalError
        The motion overflows the instrument equations (a non-finite angle).
    """
    if physics not in LEVELS:
        raise InvalidInputError(f"physics must be one of {list(LEVELS)}, got {physics!r}")
    if start not in get_args(StartName):
        raise InvalidInputError(f"start must be one of {list(get_args(StartName))}, got {start!r}")
    max_step_s = finite_scalar(max_step_s, "max_step_s")
    if not max_step_s > 0.0 or math.isinf(max_step_s):
        raise InvalidInputError(f"max_step_s must be > 0, got {max_step_s}")
    if not isinstance(block, SensorBlock):
        raise InvalidInputError(f"block must be a SensorBlock, got {block!r}")
    times, _ = column(t_s, "t_s")
    from strapdown.instruments import element_turns

    turns = element_turns(misalignment_rad or {})
    beta, phi, saturated, flags = _core.deflection_angles(
        times,
        rows3_only(omega_b_rad_s, "omega_b_rad_s"),
        rows3_only(omega_dot_b_rad_s2, "omega_dot_b_rad_s2"),
        rows3_only(w_b_m_s2, "w_b_m_s2"),
        block,
        physics,
        max_step_s,
        start == "rest",
        turns,
    )
    return DeflectionAngles(beta, phi, saturated, flags)

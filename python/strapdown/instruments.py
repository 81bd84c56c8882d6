"""Instrument errors on top of the physics (issue 6): what a real sensor block adds to the ideal
deflection angles, each error off by default.

The six instruments and the angle each one reads (spec section 2): G1 reads β_Z, G2 β_X, G3 β_Y;
A1 reads φ_Z, A2 φ_X, A3 φ_Y. Angle arrays are (N, 3) in axis order (x, y, z), so G1's reading is
column 2 of β.

- **Pick-off errors** (:class:`PickoffErrors`, applied by :func:`apply_pickoff_errors`): the
  reading is ``q · round(((1 + k) θ + b + σ n) / q)`` with scale-factor error k (dimensionless),
  bias b (rad), white noise of standard deviation σ per sample (rad, n ~ N(0, 1)) and
  quantization step q (rad; q = 0 means none). Each instrument draws from its own random
  stream, ``numpy.random.SeedSequence(seed).spawn(6)`` in the order G1, G2, G3, A1, A2, A3, so
  setting or changing one instrument's errors never changes another's draws.
- **Misalignment** (:func:`misaligned_angles`): an instrument whose axes are turned by the small
  rotation vector δ (rad, body axes) senses the body-frame inputs (ω_b, ω̇_b, W_b) in its own
  axes, C(δ) v with C(δ) = exp(−[δ×]). The forward model of the sensor block is run once per
  misaligned instrument on its rotated inputs and only that instrument's angle is kept.
- **Parameter errors** (:func:`with_parameter_errors`): the navigation computer's H, C, k_Y, m L
  differ from the instruments' true ones; a copy of the sensor-block description
  (``strapdown.sensors.SensorBlock`` or any frozen dataclass) with chosen parameters scaled by
  (1 + relative error).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from strapdown._validation import FloatArray, finite_scalar, rows3
from strapdown.errors import InvalidInputError

__all__ = [
    "ANGLE_COLUMN",
    "INSTRUMENTS",
    "PickoffErrors",
    "apply_pickoff_errors",
    "element_turns",
    "instrument_streams",
    "misaligned_angles",
    "with_parameter_errors",
]

INSTRUMENTS: tuple[str, ...] = ("G1", "G2", "G3", "A1", "A2", "A3")
"""The instruments, in the order of their random streams."""

ANGLE_COLUMN: dict[str, int] = {"G1": 2, "G2": 0, "G3": 1, "A1": 2, "A2": 0, "A3": 1}
"""The column of each instrument's angle in the (N, 3) β (gyros) or φ (accelerometers) array."""

Forward = Callable[[FloatArray, FloatArray, FloatArray], tuple[FloatArray, FloatArray]]
"""A sensor-block forward model: (ω_b (N, 3) rad/s, ω̇_b (N, 3) rad/s², W_b (N, 3) m/s²) →
(β (N, 3) rad, φ (N, 3) rad)."""

_Block = TypeVar("_Block")


@dataclass(frozen=True)
class PickoffErrors:
    """Errors of one instrument's angle reading; the defaults are all off.

    ``noise_std_rad`` σ ≥ 0 (rad, per sample), ``bias_rad`` b (rad), ``scale_factor_error`` k > −1
    (dimensionless, the reading is (1 + k) θ) and ``quantization_rad`` q ≥ 0 (rad, 0 = none).
    """

    noise_std_rad: float = 0.0
    bias_rad: float = 0.0
    scale_factor_error: float = 0.0
    quantization_rad: float = 0.0

    def __post_init__(self) -> None:
        for key in ("noise_std_rad", "bias_rad", "scale_factor_error", "quantization_rad"):
            object.__setattr__(self, key, finite_scalar(getattr(self, key), key))
        for key in ("noise_std_rad", "quantization_rad"):
            if getattr(self, key) < 0.0:
                raise InvalidInputError(f"{key} must be non-negative, got {getattr(self, key)}")
        if self.scale_factor_error <= -1.0:
            raise InvalidInputError(
                f"scale_factor_error must be greater than -1, got {self.scale_factor_error}"
            )


def _instrument(name: str, allowed: Sequence[str], what: str) -> str:
    if name not in allowed:
        raise InvalidInputError(f"{what} has unknown instrument {name!r}; allowed: {list(allowed)}")
    return name


def instrument_streams(seed: int) -> dict[str, np.random.Generator]:
    """One independent random generator per instrument, spawned from
    ``numpy.random.SeedSequence(seed)`` in the order of :data:`INSTRUMENTS`."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
    children = np.random.SeedSequence(int(seed)).spawn(len(INSTRUMENTS))
    return {
        name: np.random.default_rng(child)
        for name, child in zip(INSTRUMENTS, children, strict=True)
    }


def apply_pickoff_errors(
    beta_rad: Any,
    phi_rad: Any,
    errors: Mapping[str, PickoffErrors],
    seed: int = 0,
    *,
    streams: Mapping[str, np.random.Generator] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """The angle readings with pick-off errors.

    Parameters
    ----------
    beta_rad, phi_rad
        Ideal gyro and accelerometer angles, each (N, 3) in rad, columns x, y, z.
    errors
        :class:`PickoffErrors` by instrument name (``"G1"`` … ``"A3"``); instruments not named
        read their angle exactly.
    seed
        Seed of the per-instrument random streams (see :func:`instrument_streams`).
    streams
        The streams to draw from instead (those of :func:`instrument_streams`, kept by a caller
        that reads a run in chunks: the draws of consecutive chunks are those of one call).

    Returns
    -------
    tuple of numpy.ndarray
        (β, φ) readings, each (N, 3) in rad; the inputs are not modified.
    """
    beta, _ = rows3(beta_rad, "beta_rad")
    phi, _ = rows3(phi_rad, "phi_rad")
    if beta.shape != phi.shape:
        raise InvalidInputError(
            f"beta_rad and phi_rad must have the same shape, got {beta.shape} and {phi.shape}"
        )
    for name, value in (("beta_rad", beta), ("phi_rad", phi)):
        if not np.all(np.isfinite(value)):
            raise InvalidInputError(f"{name} holds NaN or infinite values")
    readings = {"G": beta.copy(), "A": phi.copy()}
    if streams is None:
        streams = instrument_streams(seed)
    for name, error in errors.items():
        _instrument(name, INSTRUMENTS, "errors")
        if not isinstance(error, PickoffErrors):
            raise InvalidInputError(f"errors[{name!r}] must be a PickoffErrors, got {error!r}")
        angles = readings[name[0]]
        column = ANGLE_COLUMN[name]
        reading = (1.0 + error.scale_factor_error) * angles[:, column] + error.bias_rad
        if error.noise_std_rad > 0.0:
            reading = reading + error.noise_std_rad * streams[name].standard_normal(len(reading))
        if error.quantization_rad > 0.0:
            reading = error.quantization_rad * np.round(reading / error.quantization_rad)
        angles[:, column] = reading
    return readings["G"], readings["A"]


def _misalignment(value: Any, name: str) -> FloatArray:
    rows, single = rows3(value, f"misalignment_rad[{name!r}]")
    if not single or not np.all(np.isfinite(rows)):
        raise InvalidInputError(
            f"misalignment_rad[{name!r}] must be one finite rotation vector (3,) in rad"
        )
    rotation_vector: FloatArray = rows[0]
    return rotation_vector


def element_turns(misalignment_rad: Mapping[str, Any]) -> list[list[list[float]] | None]:
    """The forward model's per-element turns of a block whose instruments are misaligned.

    ``misalignment_rad``: rotation vector δ (3,) in rad, body axes, by instrument name (the
    instrument's axes are the body axes turned by δ; instruments not named are aligned).
    Returns, per element of the forward model (gyros by the body axis of their output axis,
    then accelerometers), the matrix C = R(δ)ᵀ (rows) that turns body components into the
    instrument's, or None: what :func:`misaligned_angles` does with one forward run per
    misaligned instrument, in one run.
    """
    from scipy.spatial.transform import Rotation  # scipy.spatial: 0.15 s, for misalignments only

    turns: list[list[list[float]] | None] = [None] * 6
    for name, value in misalignment_rad.items():
        _instrument(name, INSTRUMENTS, "misalignment_rad")
        element = ANGLE_COLUMN[name] + (0 if name[0] == "G" else 3)
        matrix = Rotation.from_rotvec(_misalignment(value, name)).inv().as_matrix()
        turns[element] = matrix.tolist()
    return turns


def misaligned_angles(
    forward: Forward,
    omega_b_rad_s: Any,
    omega_dot_b_rad_s2: Any,
    w_b_m_s2: Any,
    misalignment_rad: Mapping[str, Any],
) -> tuple[FloatArray, FloatArray]:
    """The angles of a sensor block whose instruments are misaligned.

    Parameters
    ----------
    forward
        The forward model of the aligned block (see :data:`Forward`), e.g. a closure over
        ``strapdown.sensors`` with the block's true parameters.
    omega_b_rad_s, omega_dot_b_rad_s2, w_b_m_s2
        The truth inputs, each (N, 3), body axes (rad/s, rad/s², m/s²).
    misalignment_rad
        Rotation vector δ (3,) in rad, body axes, by instrument name; the instrument's axes are
        the body axes turned by δ. Instruments not named are aligned.

    Returns
    -------
    tuple of numpy.ndarray
        (β, φ), each (N, 3) in rad.
    """
    inputs = [
        rows3(value, name)[0]
        for value, name in (
            (omega_b_rad_s, "omega_b_rad_s"),
            (omega_dot_b_rad_s2, "omega_dot_b_rad_s2"),
            (w_b_m_s2, "w_b_m_s2"),
        )
    ]
    from scipy.spatial.transform import Rotation

    beta, phi = (np.array(a, dtype=np.float64) for a in forward(*inputs))
    angles = {"G": beta, "A": phi}
    for name, value in misalignment_rad.items():
        _instrument(name, INSTRUMENTS, "misalignment_rad")
        # The components in axes turned by δ are C(δ) v = R(δ)ᵀ v, R(δ) the active rotation.
        to_instrument = Rotation.from_rotvec(_misalignment(value, name)).inv()
        turned = forward(*(to_instrument.apply(v) for v in inputs))
        column = ANGLE_COLUMN[name]
        angles[name[0]][:, column] = np.asarray(turned[0 if name[0] == "G" else 1])[:, column]
    return angles["G"], angles["A"]


def _per_instrument(relative_error: Any, count: int, key: str) -> list[Any]:
    """One relative error per instrument: a sequence of ``count`` errors, or one for all."""
    if isinstance(relative_error, Sequence) and not isinstance(relative_error, str):
        errors = list(relative_error)
        if len(errors) != count:
            raise InvalidInputError(
                f"parameter error {key!r} has {len(errors)} values for {count} instruments"
            )
        return errors
    return [relative_error] * count


def _scaled(value: Any, relative_error: Any, key: str) -> Any:
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value) * (1.0 + _relative(relative_error, key))
    if isinstance(value, tuple) and all(isinstance(v, int | float) for v in value):
        errors = _per_instrument(relative_error, len(value), key)
        return tuple(
            float(v) * (1.0 + _relative(e, key)) for v, e in zip(value, errors, strict=True)
        )
    raise InvalidInputError(
        f"parameter {key!r} is {type(value).__name__}, not a number or a tuple of numbers"
    )


def _relative(value: Any, key: str) -> float:
    number = finite_scalar(value, f"relative error of {key!r}")
    if number <= -1.0:
        raise InvalidInputError(f"relative error of {key!r} must be greater than -1, got {number}")
    return number


def with_parameter_errors(block: _Block, relative_errors: Mapping[str, Any]) -> _Block:
    """A copy of the frozen dataclass ``block`` with each named parameter multiplied by
    (1 + relative error).

    Keys are field names or dotted paths into nested dataclasses. A number field takes one
    relative error; a tuple of numbers (one per instrument) takes one error for all or a sequence
    of one per instrument. A tuple of dataclasses (one per instrument, like the sensor block's
    gyros) is reached as ``"gyros.spring_rate_n_m_rad"`` (one error for all, or one per
    instrument) or ``"gyros.1.spring_rate_n_m_rad"`` (that instrument only). Unknown keys are
    refused by their full path.
    """
    return _with_errors(block, relative_errors, "")


def _with_errors(block: _Block, relative_errors: Mapping[str, Any], prefix: str) -> _Block:
    if not dataclasses.is_dataclass(block) or isinstance(block, type):
        raise InvalidInputError(f"block must be a dataclass instance, got {block!r}")
    changes: dict[str, Any] = {}
    nested: dict[str, dict[str, Any]] = {}
    names = [f.name for f in dataclasses.fields(block)]
    for key, error in relative_errors.items():
        head, _, rest = key.partition(".")
        if head not in names:
            raise InvalidInputError(
                f"unknown parameter {prefix + key!r} of {type(block).__name__}; fields: {names}"
            )
        if rest:
            nested.setdefault(head, {})[rest] = error
        else:
            changes[head] = _scaled(getattr(block, head), error, prefix + key)
    for head, inner in nested.items():
        changes[head] = _nested_with_errors(getattr(block, head), inner, f"{prefix}{head}.")
    return dataclasses.replace(block, **changes)


def _nested_with_errors(value: Any, relative_errors: dict[str, Any], prefix: str) -> Any:
    if not (isinstance(value, tuple) and value and all(dataclasses.is_dataclass(v) for v in value)):
        return _with_errors(value, relative_errors, prefix)
    per_instrument: list[dict[str, Any]] = [{} for _ in value]
    for path, error in relative_errors.items():
        index_text, _, rest = path.partition(".")
        if index_text.isdigit():
            index = int(index_text)
            if index >= len(value) or not rest:
                raise InvalidInputError(
                    f"parameter {prefix + path!r} needs an instrument index below {len(value)} "
                    "and a field"
                )
            per_instrument[index][rest] = error
        else:
            # Checked here, once, so that an unknown field is named as the user spelt it
            # (``gyros.foo``), not by the first instrument's path (``gyros.0.foo``).
            fields = [f.name for f in dataclasses.fields(value[0])]
            if index_text not in fields:
                raise InvalidInputError(
                    f"unknown parameter {prefix + path!r} of {type(value[0]).__name__}; "
                    f"fields: {fields}"
                )
            errors = _per_instrument(error, len(value), prefix + path)
            for instrument, instrument_error in zip(per_instrument, errors, strict=True):
                instrument[path] = instrument_error
    return tuple(
        _with_errors(element, errors, f"{prefix}{index}.")
        for index, (element, errors) in enumerate(zip(value, per_instrument, strict=True))
    )

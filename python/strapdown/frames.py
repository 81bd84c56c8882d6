"""Body-axis conventions of input data and the local-level (NED) frame: the one matrix that takes
each body-axis convention to the paper's body axes, and the aerospace heading, pitch and roll
(``docs/conventions.md``).

The paper's body axes are x longitudinal (forward), y normal (up when the vehicle is level) and
z transverse (to the right). IMU data usually comes in ``frd`` (forward, right, down: aerospace,
pyins) or ``flu`` (forward, left, up: ROS). :func:`body_axes_matrix` gives the proper rotation
``C_paper,named`` (entries 0 and ±1, so applying it is exact) that maps components in the named
axes to the paper's; :class:`strapdown.navigation.NavigationConfig` applies it once, at input,
when its ``body_axes`` is not ``"paper"``. The matrices are the core's
(``strapdown_core::attitude::BodyAxes``).
"""

from __future__ import annotations

from typing import Any, Literal, cast, get_args

import numpy as np

from strapdown import _core
from strapdown._validation import FloatArray, finite_scalar, rows3
from strapdown.errors import InvalidInputError

__all__ = [
    "BODY_AXES",
    "BodyAxesName",
    "body_axes_matrix",
    "c_ecef_ned",
    "c_frd_ned",
    "heading_pitch_roll",
    "to_paper_axes",
]

BodyAxesName = Literal["paper", "frd", "flu"]
"""The body-axis conventions by name."""

BODY_AXES: tuple[BodyAxesName, ...] = tuple(cast(list[BodyAxesName], _core.BODY_AXES))
"""The names :func:`body_axes_matrix` takes: ``("paper", "frd", "flu")``."""

if set(BODY_AXES) != set(get_args(BodyAxesName)):  # pragma: no cover - a build out of step
    raise ImportError(f"the core's body axes {BODY_AXES} differ from BodyAxesName")


def body_axes_matrix(name: BodyAxesName) -> FloatArray:
    """The 3×3 matrix that takes a vector's components in the body axes ``name`` (``"paper"``,
    ``"frd"``, ``"flu"``) to its components in the paper's body axes (x forward, y up, z right):
    ``v_paper = body_axes_matrix(name) @ v_named``.

    An unknown name raises :class:`~strapdown.errors.InvalidInputError` listing the allowed ones.
    """
    if not isinstance(name, str) or name not in BODY_AXES:
        raise InvalidInputError(f"body_axes must be one of {list(BODY_AXES)}, got {name!r}")
    matrix: FloatArray = np.array(_core.body_axes_matrix(name), dtype=np.float64)
    return matrix


def to_paper_axes(vectors: Any, body_axes: BodyAxesName, name: str = "vectors") -> FloatArray:
    """Vectors (N, 3) or (3,) given in the body axes ``body_axes``, in the paper's body axes
    (exact: the matrix only permutes components and flips signs). ``name`` names the argument
    in error messages."""
    rows, single = rows3(vectors, name)
    result: FloatArray = rows @ body_axes_matrix(body_axes).T
    return result[0] if single else result


def c_frd_ned(heading_rad: float, pitch_rad: float, roll_rad: float) -> FloatArray:
    """``C_FRD,NED`` (3, 3): maps NED components to those of the forward-right-down body axes of
    aerospace z-y-x angles (rad): heading about down, clockwise from north; pitch about the new
    right axis, nose up positive; roll about forward, right side down positive."""
    angles = [
        finite_scalar(v, n) for v, n in zip((heading_rad, pitch_rad, roll_rad), _HPR, strict=True)
    ]
    matrix: FloatArray = np.array(_core.c_frd_ned(*angles), dtype=np.float64)
    return matrix


def heading_pitch_roll(c_frd_ned_matrix: Any) -> tuple[float, float, float]:
    """Heading in [0, 2π), pitch in [−π/2, π/2] and roll in (−π, π] (rad) of an orthonormal
    ``C_FRD,NED`` (3, 3); inverse of :func:`c_frd_ned` away from pitch ±90°."""
    matrix = np.asarray(c_frd_ned_matrix, dtype=np.float64)
    if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
        raise InvalidInputError(f"c_frd_ned must be a finite 3x3 matrix, got {matrix!r}")
    return _core.heading_pitch_roll(matrix.tolist())


def c_ecef_ned(latitude_rad: float, longitude_rad: float) -> FloatArray:
    """The matrix (3, 3) that maps NED components to ECEF (P) components at geodetic
    ``latitude_rad`` and east ``longitude_rad``: its columns are north, east and down in P."""
    latitude = finite_scalar(latitude_rad, "latitude_rad")
    longitude = finite_scalar(longitude_rad, "longitude_rad")
    matrix: FloatArray = np.array(_core.c_ecef_ned(latitude, longitude), dtype=np.float64)
    return matrix


_HPR = ("heading_rad", "pitch_rad", "roll_rad")

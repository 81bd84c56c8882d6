"""Input checks shared by the public functions: shapes, dtypes and finiteness, with messages that
name the argument."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from strapdown.errors import InvalidInputError

FloatArray = npt.NDArray[np.float64]


def _as_float_array(value: Any, name: str) -> FloatArray:
    """``value`` as float64; complex input is refused rather than cast (numpy would drop the
    imaginary part with only a warning)."""
    try:
        raw = np.asarray(value)
        complex_input = np.iscomplexobj(raw)
        array = None if complex_input else np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InvalidInputError(f"{name} must be an array of numbers: {error}") from None
    if array is None:
        raise InvalidInputError(
            f"{name} must be real, got complex values (dtype {raw.dtype}); pass its .real "
            "part explicitly if the imaginary part is meant to be dropped"
        )
    return array


def rows3(value: Any, name: str) -> tuple[FloatArray, bool]:
    """``value`` as a C-contiguous float64 array of shape (N, 3).

    A single 3-vector is accepted too; the second item of the result tells whether it was one,
    so the caller can return a single row.
    """
    array = _as_float_array(value, name)
    single = array.ndim == 1
    if single:
        array = array[np.newaxis, :]
    if array.ndim != 2 or array.shape[1] != 3:
        raise InvalidInputError(f"{name} must have shape (N, 3) or (3,), got {array.shape}")
    return np.ascontiguousarray(array), single


def column(value: Any, name: str) -> tuple[FloatArray, bool]:
    """``value`` as a C-contiguous float64 array of shape (N,); a scalar is accepted too."""
    array = _as_float_array(value, name)
    single = array.ndim == 0
    if single:
        array = array[np.newaxis]
    if array.ndim != 1:
        raise InvalidInputError(f"{name} must be a scalar or have shape (N,), got {array.shape}")
    return np.ascontiguousarray(array), single


def finite_scalar(value: Any, name: str) -> float:
    """``value`` as a finite float."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise InvalidInputError(f"{name} must be finite, got {number}")
    return number


def rows3_only(value: Any, name: str) -> FloatArray:
    """``value`` as a C-contiguous float64 array of shape (N, 3); a single vector is refused."""
    array, single = rows3(value, name)
    if single:
        raise InvalidInputError(f"{name} must have shape (N, 3), got a single vector")
    return array

"""The navigation computer (blocks 3 to 7 of the paper; spec sections 1, 5, 6 and 8): attitude,
acceleration, velocity and position in the launch-centred inertial frame I, planetocentric
coordinates and height.

- :func:`navigate` takes the body rate ω (rad/s) and the specific force W (m/s²), body axes;
- :func:`process_angles` takes the deflection angles β and φ (rad) and recovers ω and W first
  (the kinematic-algorithmic compensation, blocks 1 and 2) at a chosen ``level``;
- :class:`Navigator` and :class:`AngleNavigator` take the same inputs in chunks, so that memory
  follows the decimated output rather than the input length;
- :func:`navigate_batch` runs many independent rates-in runs in parallel threads.

Every run releases the GIL. Results are ``xarray.Dataset`` objects with dims ``time``
(coordinate ``t_s``), ``axis`` (x, y, z) and ``quaternion`` (w, x, y, z); every variable has
``units`` and ``frame`` attributes (see ``docs/architecture.md``, "Results as xarray").

A run is configured by one :class:`NavigationConfig` (every field optional): ``launch_site`` (a
:class:`~strapdown.earth.LaunchSite`; default :data:`~strapdown.earth.KHARKIV`, 50.0° N 36.25° E),
``ellipsoid`` (an :class:`~strapdown.earth.Ellipsoid` or a preset name, default
``"krasovsky_triaxial"``), ``gravity_model`` (default ``"maccullagh"``; for
``"spherical-harmonics"`` also ``gravity_file``, an ICGEM ``.gfc`` file read once per run, and
``gravity_degree``, default the file's ``max_degree``), ``earth_rotation``
(default False, as in the paper), ``initial_euler_rad`` ((yaw, pitch, roll), default zeros),
``initial_position_l_m`` (default zeros), ``initial_velocity_i_m_s`` (default None: at rest on
the ground), ``decimation`` (every n-th sample is output, default 1), ``attitude_method``
(``"rotation-vector"``, default, or ``"poisson"``) and ``min_radius_m`` (a run whose position
comes closer than this to the Earth's centre stops; default 100 km below the polar semi-axis).
"""

from __future__ import annotations

import os
import sys
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, cast, get_args

import numpy as np
import numpy.typing as npt
import xarray as xr
from numpy.typing import ArrayLike

from strapdown import _core
from strapdown._validation import FloatArray, column, finite_scalar, rows3
from strapdown.earth import (
    KHARKIV,
    Ellipsoid,
    GravityModelName,
    LaunchSite,
    check_gravity_choice,
    ellipsoid_named,
    gravity_file_attributes,
)
from strapdown.errors import InvalidInputError, PaperMisprintWarning, RunStoppedError
from strapdown.sensors import LEVELS, CompensationLevel, SensorBlock

__all__ = [
    "AngleNavigator",
    "AttitudeMethod",
    "CompensationLevel",
    "NavigationConfig",
    "Navigator",
    "navigate",
    "navigate_batch",
    "process_angles",
]

AttitudeMethod = Literal["rotation-vector", "poisson"]
"""Integrators of Poisson's equation (spec section 5)."""

_FlagArray = npt.NDArray[np.uint32]

_GEODETIC = ("geodetic_latitude_rad", "geodetic_height_m")
_FIELDS: list[tuple[str, int, str, str, str]] = _core.output_fields()
"""The core's output columns: (name, width, units, frame, meaning), in row order."""
_WIDTH: int = _core.OUTPUT_WIDTH


_DEFAULT_GRAVITY_MODEL = cast(GravityModelName, _core.DEFAULT_GRAVITY_MODEL)
_DEFAULT_ATTITUDE_METHOD = cast(AttitudeMethod, _core.DEFAULT_ATTITUDE_METHOD)


@dataclass(frozen=True)
class NavigationConfig:
    """Everything a navigation run is configured by (see the module note for each key)."""

    launch_site: LaunchSite = KHARKIV
    ellipsoid: Ellipsoid | str = "krasovsky_triaxial"
    gravity_model: GravityModelName = _DEFAULT_GRAVITY_MODEL
    gravity_file: str | os.PathLike[str] | None = None
    gravity_degree: int | None = None
    earth_rotation: bool = False
    initial_euler_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    initial_position_l_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    initial_velocity_i_m_s: tuple[float, float, float] | None = None
    decimation: int = 1
    attitude_method: AttitudeMethod = _DEFAULT_ATTITUDE_METHOD
    min_radius_m: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if not isinstance(self.launch_site, LaunchSite):
            raise InvalidInputError(
                f"launch_site must be a strapdown.earth.LaunchSite, got {self.launch_site!r}"
            )
        if isinstance(self.ellipsoid, str):
            set_(self, "ellipsoid", ellipsoid_named(self.ellipsoid))
        elif not isinstance(self.ellipsoid, Ellipsoid):
            raise InvalidInputError(
                f"ellipsoid must be an Ellipsoid or a preset name, got {self.ellipsoid!r}"
            )
        gravity_file, gravity_degree = check_gravity_choice(
            self.gravity_model, self.gravity_file, self.gravity_degree
        )
        set_(self, "gravity_file", gravity_file)
        set_(self, "gravity_degree", gravity_degree)
        if not isinstance(self.earth_rotation, bool | np.bool_):
            raise InvalidInputError(
                f"earth_rotation must be True or False, got {self.earth_rotation!r}"
            )
        set_(self, "earth_rotation", bool(self.earth_rotation))
        set_(self, "initial_euler_rad", _vector3(self.initial_euler_rad, "initial_euler_rad"))
        set_(
            self,
            "initial_position_l_m",
            _vector3(self.initial_position_l_m, "initial_position_l_m"),
        )
        if self.initial_velocity_i_m_s is not None:
            set_(
                self,
                "initial_velocity_i_m_s",
                _vector3(self.initial_velocity_i_m_s, "initial_velocity_i_m_s"),
            )
        if (
            isinstance(self.decimation, bool)
            or not isinstance(self.decimation, int | np.integer)
            or not 1 <= self.decimation <= sys.maxsize
        ):
            # The upper bound is the core's sample count type (usize): beyond it the conversion
            # failed with an untyped OverflowError.
            raise InvalidInputError(
                f"decimation must be an integer from 1 to {sys.maxsize}, got {self.decimation!r}"
            )
        set_(self, "decimation", int(self.decimation))
        if self.attitude_method not in get_args(AttitudeMethod):
            raise InvalidInputError(
                f"attitude_method must be one of {list(get_args(AttitudeMethod))}, "
                f"got {self.attitude_method!r}"
            )
        if self.min_radius_m is not None:
            set_(self, "min_radius_m", finite_scalar(self.min_radius_m, "min_radius_m"))

    @property
    def shape(self) -> Ellipsoid:
        """The ellipsoid (a preset name resolved)."""
        assert isinstance(self.ellipsoid, Ellipsoid)
        return self.ellipsoid

    def attributes(self) -> dict[str, Any]:
        """The configuration as Dataset attributes (netCDF-compatible values)."""
        attrs: dict[str, Any] = {
            **self.launch_site.attributes(),
            "ellipsoid": self.shape.name,
            "gravity_model": self.gravity_model,
            "earth_rotation": int(self.earth_rotation),
            "initial_euler_rad": list(self.initial_euler_rad),
            "initial_position_l_m": list(self.initial_position_l_m),
            "decimation": self.decimation,
            "attitude_method": self.attitude_method,
        }
        if self.initial_velocity_i_m_s is not None:
            attrs["initial_velocity_i_m_s"] = list(self.initial_velocity_i_m_s)
        if self.min_radius_m is not None:
            attrs["min_radius_m"] = self.min_radius_m
        file = None if self.gravity_file is None else os.fspath(self.gravity_file)
        attrs.update(gravity_file_attributes(file, self.gravity_degree))
        return attrs


def _vector3(value: Any, name: str) -> tuple[float, float, float]:
    array = np.asarray(value, dtype=np.float64) if not isinstance(value, str) else None
    if array is None or array.shape != (3,):
        raise InvalidInputError(f"{name} must be a sequence of 3 numbers, got {value!r}")
    x, y, z = (finite_scalar(v, f"{name}[{i}]") for i, v in enumerate(array))
    return (x, y, z)


def _warn_if_misprint(config: NavigationConfig) -> None:
    if config.gravity_model == "paper-printed":
        warnings.warn(
            "gravity model 'paper-printed' reproduces the paper's eq. (19), whose coefficients "
            "swap the moments B and C; use 'maccullagh' for the correct field",
            PaperMisprintWarning,
            stacklevel=3,
        )


def _increasing_times(t_s: Any) -> FloatArray:
    times, _ = column(t_s, "t_s")
    steps = np.diff(times)
    bad = np.flatnonzero(~(steps > 0.0))
    if bad.size:
        i = int(bad[0]) + 1
        raise InvalidInputError(
            f"t_s must increase strictly: t_s[{i}] = {times[i]} s follows {times[i - 1]} s"
        )
    return times


def _finite_rows(value: Any, name: str) -> FloatArray:
    rows, _ = rows3(value, name)
    bad = np.argwhere(~np.isfinite(rows))
    if bad.size:
        i, j = (int(k) for k in bad[0])
        raise InvalidInputError(f"{name}[{i}, {j}] is {rows[i, j]}; every value must be finite")
    return rows


class Navigator:
    """A rates-in run fed in chunks: :meth:`feed` samples, then :meth:`result`.

    ``config`` is a :class:`NavigationConfig` (None for the defaults). Memory grows with the
    decimated output only; each chunk's input can be dropped once fed.
    """

    _first_name = "omega_b_rad_s"
    _second_name = "w_b_m_s2"

    def __init__(self, config: NavigationConfig | None = None) -> None:
        self.config = _config(config)
        _warn_if_misprint(self.config)
        self._core = self._make_core()
        self._rows: list[FloatArray] = []
        self._flags: list[_FlagArray] = []
        self._stopped: str | None = None

    def _make_core(self) -> _core.Navigator:
        return _core.Navigator(self.config, self.config.decimation)

    def _attributes(self) -> dict[str, Any]:
        return {"input": "rates", **self.config.attributes()}

    def feed(self, t_s: ArrayLike, omega_b_rad_s: ArrayLike, w_b_m_s2: ArrayLike) -> int:
        """Feeds the samples at times ``t_s`` (N,), s, strictly increasing (and after the
        previous chunk): body rate ``omega_b_rad_s`` (N, 3), rad/s, and specific force
        ``w_b_m_s2`` (N, 3), m/s², body axes. Returns the number of output rows added."""
        return self._feed(t_s, omega_b_rad_s, w_b_m_s2)

    def _feed(self, t_s: ArrayLike, first: ArrayLike, second: ArrayLike) -> int:
        if self._stopped is not None:
            raise InvalidInputError(f"this run has stopped ({self._stopped}); start a new one")
        times = _increasing_times(t_s)
        a = _finite_rows(first, self._first_name)
        b = _finite_rows(second, self._second_name)
        capacity = self._core.output_capacity(times.shape[0])
        return self._collect(
            *self._buffers(capacity), lambda r, f: self._core.feed(times, a, b, r, f)
        )

    @staticmethod
    def _buffers(capacity: int) -> tuple[FloatArray, _FlagArray]:
        return np.empty((capacity, _WIDTH)), np.zeros(capacity, dtype=np.uint32)

    def _collect(
        self,
        rows: FloatArray,
        flags: _FlagArray,
        run: Callable[[FloatArray, _FlagArray], tuple[int, BaseException | None]],
    ) -> int:
        written, error = run(rows, flags)
        if written < rows.shape[0]:
            rows, flags = rows[:written].copy(), flags[:written].copy()
        self._rows.append(rows)
        self._flags.append(flags)
        if error is not None:
            self._stopped = str(error)
            if isinstance(error, RunStoppedError):
                error.partial = self._dataset()
            raise error
        return int(written)

    def result(self) -> xr.Dataset:
        """The Dataset of every output row so far, ending with the last sample fed whatever the
        decimation (its flags include those of the samples left out before it)."""
        return self._dataset(with_final=True)

    def _dataset(self, *, with_final: bool = False) -> xr.Dataset:
        row_blocks, flag_blocks = list(self._rows), list(self._flags)
        if with_final and self._stopped is None:
            rows, flags = self._buffers(1)
            if self._core.final_row(rows, flags):
                row_blocks.append(rows)
                flag_blocks.append(flags)
        rows = np.concatenate(row_blocks) if row_blocks else np.empty((0, _WIDTH))
        flags = np.concatenate(flag_blocks) if flag_blocks else np.zeros(0, np.uint32)
        return _to_dataset(rows, flags, self.config.shape.is_biaxial, self._attributes())


class AngleNavigator(Navigator):
    """An angles-in run fed in chunks: the compensation of blocks 1–2 at ``level`` chained into
    the navigation computer. Samples must be ``sample_interval_s`` seconds apart. Outputs lag
    the input by the compensator's latency; :meth:`result` flushes the tail (once)."""

    _first_name = "beta_rad"
    _second_name = "phi_rad"

    def __init__(
        self,
        sample_interval_s: float,
        block: SensorBlock | str | None = None,
        *,
        level: CompensationLevel = "paper",
        config: NavigationConfig | None = None,
    ) -> None:
        if level not in LEVELS:
            raise InvalidInputError(f"level must be one of {list(LEVELS)}, got {level!r}")
        self.level = level
        self.sample_interval_s = finite_scalar(sample_interval_s, "sample_interval_s")
        self.block = _block(block)
        self._finished = False
        super().__init__(config)

    def _make_core(self) -> _core.Navigator:
        angles = (self.block, self.level, self.sample_interval_s)
        return _core.Navigator(self.config, self.config.decimation, angles)

    def _attributes(self) -> dict[str, Any]:
        return {"input": "angles", "level": self.level, **self.config.attributes()}

    def feed(self, t_s: ArrayLike, beta_rad: ArrayLike, phi_rad: ArrayLike) -> int:
        """Feeds angle samples at ``t_s`` (N,), s, ``sample_interval_s`` apart:
        ``beta_rad`` = (β_X, β_Y, β_Z) (N, 3) and ``phi_rad`` = (φ_X, φ_Y, φ_Z) (N, 3), rad.
        Returns the number of output rows added."""
        if self._finished:
            raise InvalidInputError("this run is finished; start a new one")
        return self._feed(t_s, beta_rad, phi_rad)

    def result(self) -> xr.Dataset:
        """Flushes the compensator (the first time) and returns the Dataset of every row."""
        if not self._finished and self._stopped is None:
            self._finished = True
            capacity = self._core.output_capacity(self._core.latency_samples)
            self._collect(*self._buffers(capacity), self._core.finish)
        return self._dataset(with_final=True)


def _config(config: NavigationConfig | None) -> NavigationConfig:
    if config is None:
        return NavigationConfig()
    if not isinstance(config, NavigationConfig):
        raise InvalidInputError(
            f"config must be a strapdown.navigation.NavigationConfig or None, got {config!r}"
        )
    return config


def _block(block: SensorBlock | str | None) -> SensorBlock | None:
    if block is None or block == "paper":
        return None
    if isinstance(block, SensorBlock):
        return block
    raise InvalidInputError(
        f"block must be a strapdown.sensors.SensorBlock, or None or 'paper' for the paper's "
        f"block, got {block!r}"
    )


def _to_dataset(
    rows: FloatArray, flags: _FlagArray, biaxial: bool, attrs: dict[str, Any]
) -> xr.Dataset:
    data: dict[str, Any] = {}
    offset = 0
    t_s = rows[:, 0]
    for name, width, units, frame, long_name in _FIELDS:
        block = rows[:, offset : offset + width]
        offset += width
        if name == "t_s" or (name in _GEODETIC and not biaxial):
            continue
        dims: tuple[str, ...]
        if width == 1:
            dims, values = ("time",), block[:, 0]
        else:
            dims, values = ("time", "quaternion" if width == 4 else "axis"), block
        data[name] = (dims, values, {"units": units, "frame": frame, "long_name": long_name})
    data["flags"] = (
        ("time",),
        flags,
        {"units": "1", "frame": "", "long_name": "per-sample flags (strapdown_core::flags)"},
    )
    return xr.Dataset(
        data,
        coords={
            "t_s": (("time",), t_s, {"units": "s", "long_name": "sample time"}),
            "axis": (("axis",), ["x", "y", "z"]),
            "quaternion": (("quaternion",), ["w", "x", "y", "z"]),
        },
        attrs=attrs,
    )


def navigate(
    t_s: ArrayLike,
    omega_b_rad_s: ArrayLike,
    w_b_m_s2: ArrayLike,
    config: NavigationConfig | None = None,
) -> xr.Dataset:
    """Navigates from body rate and specific force samples.

    Parameters
    ----------
    t_s
        Sample times (N,), s, strictly increasing. The launch-centred inertial frame I is the
        launch frame frozen at ``t_s[0]``.
    omega_b_rad_s
        Body rate ω (N, 3), rad/s, body axes.
    w_b_m_s2
        Specific force W (N, 3), m/s², body axes.
    config
        The run's :class:`NavigationConfig` (see the module note); None for the defaults.

    Returns
    -------
    xarray.Dataset
        One time step per ``decimation`` samples, starting with the first (the initial state),
        and the last sample whatever the decimation.

    Raises
    ------
    InvalidInputError
        Bad shapes, NaN, times that do not increase, bad configuration.
    RunStoppedError
        The run diverged (position below ``min_radius_m``); ``.partial`` holds the samples
        before.
    """
    navigator = Navigator(config)
    navigator.feed(t_s, omega_b_rad_s, w_b_m_s2)
    return navigator.result()


def process_angles(
    t_s: ArrayLike,
    beta_rad: ArrayLike,
    phi_rad: ArrayLike,
    block: SensorBlock | str | None = None,
    *,
    level: CompensationLevel = "paper",
    config: NavigationConfig | None = None,
) -> xr.Dataset:
    """Navigates from the sensor block's deflection angles: compensation at ``level``
    (``"naive"``, ``"paper"``, ``"full"``), then attitude, navigation and coordinates.

    ``t_s`` (N,), s, evenly spaced; ``beta_rad`` = (β_X, β_Y, β_Z) and ``phi_rad`` =
    (φ_X, φ_Y, φ_Z), each (N, 3), rad, ordered by body axis. ``block`` is a
    :class:`strapdown.sensors.SensorBlock`, or None (or ``"paper"``) for
    ``SensorBlock.paper()``. The Dataset also holds the
    recovered ``omega_b_rad_s`` and ``w_b_m_s2``; ``flags`` carries the compensation's flags.
    ``config`` as for :func:`navigate`.

    A NaN or infinite angle is refused (:class:`~strapdown.errors.InvalidInputError` naming
    ``beta_rad[i, j]`` or ``phi_rad[i, j]``): navigation cannot go on through a sample without
    ω and W. :func:`strapdown.compensation.recover`, which returns each sample on its own, flags
    such a sample ``INVALID_INPUT`` instead (with the samples its stencils reach).
    """
    times = _increasing_times(t_s)
    interval_s = _core.sample_interval(times)
    navigator = AngleNavigator(interval_s, block, level=level, config=config)
    navigator.feed(times, beta_rad, phi_rad)
    return navigator.result()


def navigate_batch(
    runs: Sequence[tuple[ArrayLike, ArrayLike, ArrayLike]],
    config: NavigationConfig | None = None,
) -> list[xr.Dataset]:
    """Independent rates-in runs with one configuration, in parallel threads.

    ``runs`` is a sequence of ``(t_s, omega_b_rad_s, w_b_m_s2)`` as for :func:`navigate`.
    Returns one Dataset per run. If a run stops, :class:`RunStoppedError` names it and its
    ``.partial`` is the list of every run's Dataset (the stopped ones cut at the failure).
    """
    settings = _config(config)
    _warn_if_misprint(settings)
    inputs = []
    outputs = []
    for index, run in enumerate(runs):
        if len(run) != 3:
            raise InvalidInputError(
                f"runs[{index}] must be (t_s, omega_b_rad_s, w_b_m_s2), got {len(run)} items"
            )
        t_s, omega, w = run
        times = _increasing_times(t_s)
        inputs.append(
            (
                times,
                _finite_rows(omega, f"runs[{index}].omega_b_rad_s"),
                _finite_rows(w, f"runs[{index}].w_b_m_s2"),
            )
        )
        capacity = -(-times.shape[0] // settings.decimation) + 1  # and the final state
        outputs.append(Navigator._buffers(capacity))
    outcomes = _core.navigate_batch(settings, settings.decimation, inputs, outputs)
    attrs = {"input": "rates", **settings.attributes()}
    datasets = []
    failures = []
    for index, ((rows, flags), (written, error)) in enumerate(zip(outputs, outcomes, strict=True)):
        datasets.append(
            _to_dataset(rows[:written], flags[:written], settings.shape.is_biaxial, attrs)
        )
        if error is not None:
            failures.append((index, error))
    if failures:
        index, error = failures[0]
        text = f"runs[{index}]: {error}"
        if isinstance(error, RunStoppedError):
            raise RunStoppedError(text, datasets, error.kind, error.sample, error.time_s)
        raise type(error)(text)
    return datasets

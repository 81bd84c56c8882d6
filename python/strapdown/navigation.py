"""The navigation computer (blocks 3 to 7 of the paper; spec sections 1, 5, 6 and 8): attitude,
acceleration, velocity and position in the launch-centred inertial frame I, planetocentric
coordinates and height.

- :func:`navigate` takes the body rate ω (rad/s) and the specific force W (m/s²), body axes;
- :func:`process_angles` takes the deflection angles β and φ (rad) and recovers ω and W first
  (the kinematic-algorithmic compensation, blocks 1 and 2) at a chosen ``level``;
- :func:`navigate_increments` takes angle increments Δθ (rad) and velocity increments Δv (m/s),
  body axes, each over the interval that ends at its time stamp (two-sample coning and sculling,
  ``docs/model.md``, "Increment input");
- :class:`Navigator`, :class:`AngleNavigator` and :class:`IncrementNavigator` take the same
  inputs in chunks, so that memory follows the decimated output rather than the input length;
- :func:`navigate_batch` runs many independent rates-in runs in parallel threads.

Every run releases the GIL. Results are ``xarray.Dataset`` objects with dims ``time``
(coordinate ``t_s``), ``axis`` (x, y, z) and ``quaternion`` (w, x, y, z); every variable has
``units`` and ``frame`` attributes (see ``docs/architecture.md``, "Results as xarray").

A run is configured by one :class:`NavigationConfig` (every field optional): ``launch_site`` (a
:class:`~strapdown.earth.LaunchSite`, planetocentric, default :data:`~strapdown.earth.KHARKIV`,
50.0° N 36.25° E; or a :class:`~strapdown.earth.GeodeticSite`), ``ellipsoid`` (an
:class:`~strapdown.earth.Ellipsoid` or a preset name; default the geodetic site's, else
``"krasovsky_triaxial"``), ``gravity_model`` (default ``"maccullagh"``; for
``"spherical-harmonics"`` also ``gravity_file``, an ICGEM ``.gfc`` file read once per run, and
``gravity_degree``, default the file's ``max_degree``), ``earth_rotation``
(default False, as in the paper), the initial attitude as ``initial_euler_rad`` ((yaw, pitch,
roll) of section 1 relative to the launch frame, yaw positive towards west; default zeros) or
``initial_attitude_local_rad`` ((heading, pitch, roll) of the forward-right-down axes relative to
local level NED, heading clockwise from north), ``initial_r_l_m`` (default zeros), the
initial velocity as at most one of ``initial_velocity_i_m_s`` (inertial, I axes),
``initial_velocity_ned_m_s``, ``initial_velocity_enu_m_s`` or ``initial_velocity_ecef_m_s``
(Earth-relative; default none of them: at rest on the ground), ``body_axes`` (``"paper"``,
default, ``"frd"`` or ``"flu"``: the axes of the rate and specific-force input, turned to the
paper's once at input; :mod:`strapdown.frames`), ``decimation`` (every n-th sample is output,
default 1), ``attitude_method`` (``"rotation-vector"``, default, or ``"poisson"``) and
``min_radius_m`` (a run whose position comes closer than this to the Earth's centre stops;
default 100 km below the polar semi-axis). The local-level forms (NED, ENU, heading) need a
biaxial ellipsoid. See ``docs/conventions.md`` for every frame and sign. ``vertical_aiding``
(a :class:`VerticalAiding`, default None: the vertical channel unaided, and unstable with the
time constant √(R/2g) ≈ 570 s).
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

from strapdown import _core, _duck_dask
from strapdown._validation import FloatArray, column, finite_scalar, rows3
from strapdown.earth import (
    KHARKIV,
    Ellipsoid,
    GeodeticSite,
    GravityModelName,
    LaunchSite,
    Site,
    check_gravity_choice,
    gravity_file_attributes,
    site_and_shape,
)
from strapdown.errors import InvalidInputError, PaperMisprintWarning, RunStoppedError
from strapdown.flags import split
from strapdown.frames import BODY_AXES, BodyAxesName, body_axes_matrix
from strapdown.sensors import LEVELS, CompensationLevel, SensorBlock

_duck_dask.register()  # before any result is built

__all__ = [
    "AngleNavigator",
    "AttitudeMethod",
    "CompensationLevel",
    "HeightSource",
    "IncrementNavigator",
    "NavigationConfig",
    "Navigator",
    "VerticalAiding",
    "navigate",
    "navigate_batch",
    "navigate_increments",
    "process_angles",
]

AttitudeMethod = Literal["rotation-vector", "poisson"]
"""Integrators of Poisson's equation (spec section 5)."""

_FlagArray = npt.NDArray[np.uint32]

_BIAXIAL_ONLY = frozenset(_core.BIAXIAL_ONLY_FIELDS)
"""Output columns defined only on a biaxial ellipsoid (left out of a triaxial run's Dataset)."""
_VELOCITY_FIELDS = (
    "initial_velocity_i_m_s",
    "initial_velocity_ned_m_s",
    "initial_velocity_enu_m_s",
    "initial_velocity_ecef_m_s",
)
_FIELDS: list[tuple[str, int, str, str, str]] = _core.output_fields()
"""The core's output columns: (name, width, units, frame, meaning), in row order."""
_WIDTH: int = _core.OUTPUT_WIDTH


_DEFAULT_GRAVITY_MODEL = cast(GravityModelName, _core.DEFAULT_GRAVITY_MODEL)
_DEFAULT_ATTITUDE_METHOD = cast(AttitudeMethod, _core.DEFAULT_ATTITUDE_METHOD)


HeightSource = Literal["known-height", "barometric"]
"""Where the vertical aiding's reference height comes from."""


@dataclass(frozen=True)
class VerticalAiding:
    """Vertical channel aiding (``docs/model.md``, "Vertical channel aiding"): a third-order
    loop, its three poles at −1/``time_constant_s``, that pulls the computed height (geodetic
    on a biaxial ellipsoid, planetocentric otherwise) towards a reference height.

    Parameters
    ----------
    source
        ``"known-height"``: hold ``height_m`` (None: the run's initial height);
        ``"barometric"``: a height per sample, given to ``feed(..., height_m=...)``.
    time_constant_s
        The loop's time constant τ (s), positive; gains k₁ = 3/τ, k₂ = 3/τ² + 2g/r, k₃ = 1/τ³.
    height_m
        The known height (m); only with ``source="known-height"``.
    """

    source: HeightSource = "known-height"
    time_constant_s: float = 100.0
    height_m: float | None = None

    def __post_init__(self) -> None:
        if self.source not in get_args(HeightSource):
            raise InvalidInputError(
                f"vertical_aiding.source must be one of {list(get_args(HeightSource))}, "
                f"got {self.source!r}"
            )
        tau = finite_scalar(self.time_constant_s, "vertical_aiding.time_constant_s")
        if not tau > 0.0:
            raise InvalidInputError(
                f"vertical_aiding.time_constant_s must be positive (s), got {tau}"
            )
        object.__setattr__(self, "time_constant_s", tau)
        if self.height_m is not None:
            if self.source != "known-height":
                raise InvalidInputError(
                    "vertical_aiding.height_m is the known height of source='known-height'; "
                    f"source={self.source!r} takes its heights per sample (feed(height_m=...))"
                )
            object.__setattr__(
                self, "height_m", finite_scalar(self.height_m, "vertical_aiding.height_m")
            )

    def attributes(self) -> dict[str, Any]:
        """The aiding as Dataset attributes (netCDF-compatible values)."""
        attrs: dict[str, Any] = {
            "vertical_aiding": self.source,
            "vertical_aiding_time_constant_s": self.time_constant_s,
        }
        if self.height_m is not None:
            attrs["vertical_aiding_height_m"] = self.height_m
        return attrs


@dataclass(frozen=True)
class NavigationConfig:
    """Everything a navigation run is configured by (see the module note for each key)."""

    launch_site: Site = KHARKIV
    ellipsoid: Ellipsoid | str | None = None
    gravity_model: GravityModelName = _DEFAULT_GRAVITY_MODEL
    gravity_file: str | os.PathLike[str] | None = None
    gravity_degree: int | None = None
    earth_rotation: bool = False
    initial_euler_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    initial_r_l_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    initial_velocity_i_m_s: tuple[float, float, float] | None = None
    decimation: int = 1
    attitude_method: AttitudeMethod = _DEFAULT_ATTITUDE_METHOD
    min_radius_m: float | None = None
    initial_attitude_local_rad: tuple[float, float, float] | None = None
    initial_velocity_ned_m_s: tuple[float, float, float] | None = None
    initial_velocity_enu_m_s: tuple[float, float, float] | None = None
    initial_velocity_ecef_m_s: tuple[float, float, float] | None = None
    body_axes: BodyAxesName = "paper"
    vertical_aiding: VerticalAiding | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if not isinstance(self.launch_site, LaunchSite | GeodeticSite):
            raise InvalidInputError(
                "launch_site must be a strapdown.earth.LaunchSite or GeodeticSite, got "
                f"{self.launch_site!r}"
            )
        if not isinstance(self.ellipsoid, Ellipsoid | str | None):
            raise InvalidInputError(
                f"ellipsoid must be an Ellipsoid or a preset name, got {self.ellipsoid!r}"
            )
        set_(self, "ellipsoid", site_and_shape(self.launch_site, self.ellipsoid)[1])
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
            "initial_r_l_m",
            _vector3(self.initial_r_l_m, "initial_r_l_m"),
        )
        given = [key for key in _VELOCITY_FIELDS if getattr(self, key) is not None]
        if len(given) > 1:
            raise InvalidInputError(
                f"give at most one initial velocity: {given[0]} and {given[1]} are both set"
            )
        for key in (*given, "initial_attitude_local_rad"):
            if getattr(self, key) is not None:
                set_(self, key, _vector3(getattr(self, key), key))
        if self.initial_attitude_local_rad is not None and any(self.initial_euler_rad):
            raise InvalidInputError(
                "give at most one initial attitude: initial_euler_rad (launch frame) and "
                "initial_attitude_local_rad (local level) are both set"
            )
        if self.body_axes not in BODY_AXES:
            raise InvalidInputError(
                f"body_axes must be one of {list(BODY_AXES)}, got {self.body_axes!r}"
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
        if self.vertical_aiding is not None and not isinstance(
            self.vertical_aiding, VerticalAiding
        ):
            raise InvalidInputError(
                "vertical_aiding must be a strapdown.navigation.VerticalAiding or None, "
                f"got {self.vertical_aiding!r}"
            )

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
            "initial_r_l_m": list(self.initial_r_l_m),
            "decimation": self.decimation,
            "attitude_method": self.attitude_method,
        }
        for key in (*_VELOCITY_FIELDS, "initial_attitude_local_rad"):
            value = getattr(self, key)
            if value is not None:
                attrs[key] = list(value)
        if self.body_axes != "paper":
            attrs["body_axes"] = self.body_axes
        if self.min_radius_m is not None:
            attrs["min_radius_m"] = self.min_radius_m
        if self.vertical_aiding is not None:
            attrs.update(self.vertical_aiding.attributes())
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


def _three_columns(value: Sequence[ArrayLike], name: str) -> list[FloatArray]:
    if len(value) != 3:
        raise InvalidInputError(f"{name} must be a sequence of three (N,) arrays")
    return [column(c, f"{name}[{i}]")[0] for i, c in enumerate(value)]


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

    def feed(
        self,
        t_s: ArrayLike,
        omega_b_rad_s: ArrayLike,
        w_b_m_s2: ArrayLike,
        *,
        height_m: ArrayLike | None = None,
    ) -> int:
        """Feeds the samples at times ``t_s`` (N,), s, strictly increasing (and after the
        previous chunk): body rate ``omega_b_rad_s`` (N, 3), rad/s, and specific force
        ``w_b_m_s2`` (N, 3), m/s², body axes. ``height_m`` (N,), m, is the reference height
        per sample of ``VerticalAiding(source="barometric")`` (required there, refused
        otherwise). Returns the number of output rows added."""
        return self._feed(t_s, omega_b_rad_s, w_b_m_s2, height_m)

    def _feed(
        self,
        t_s: ArrayLike,
        first: ArrayLike,
        second: ArrayLike,
        height_m: ArrayLike | None = None,
    ) -> int:
        self._check_running()
        times = _increasing_times(t_s)
        a = self._to_paper_axes(_finite_rows(first, self._first_name))
        b = self._to_paper_axes(_finite_rows(second, self._second_name))
        heights = self._heights(height_m, times.shape[0])
        capacity = self._core.output_capacity(times.shape[0])
        return self._collect(
            *self._buffers(capacity),
            lambda r, f: self._core.feed(times, a, b, r, f, heights),
        )

    def feed_columns(
        self,
        t_s: ArrayLike,
        first_columns: Sequence[ArrayLike],
        second_columns: Sequence[ArrayLike],
        factors: Sequence[tuple[float, float]] | None = None,
        *,
        height_m: ArrayLike | None = None,
    ) -> int:
        """Feeds samples given as columns, as a log holds them, without building (N, 3) arrays.

        Parameters
        ----------
        t_s
            (N,) times, s, strictly increasing (and after the previous chunk).
        first_columns, second_columns
            Three (N,) arrays each: the components along the paper's body axes x, y, z of the
            two inputs of :meth:`feed` (of this class's ``feed``: ω and W, Δθ and Δv, or β and
            φ), before ``factors``. The navigator's ``body_axes`` must be ``"paper"``.
        factors
            For each of the six columns, first then second, (scale, factor): the sample is
            (value × scale) × factor, exactly as NumPy computes it, so that a log's units and
            signs come in with no copy. None for (1, 1) each.
        height_m
            As for :meth:`feed`.

        Returns
        -------
        int
            The number of output rows added; the results equal bit for bit those of
            :meth:`feed` with the (N, 3) arrays of the same products.
        """
        self._check_running()
        if self.config.body_axes != "paper":
            raise InvalidInputError(
                f"feed_columns takes components along the paper's body axes; this run has "
                f"body_axes = {self.config.body_axes!r} (turn the columns, or use feed)"
            )
        times = _increasing_times(t_s)
        first = _three_columns(first_columns, "first_columns")
        second = _three_columns(second_columns, "second_columns")
        pairs = [(1.0, 1.0)] * 6 if factors is None else [tuple(pair) for pair in factors]
        if len(pairs) != 6 or any(len(pair) != 2 for pair in pairs):
            raise InvalidInputError(
                f"factors must be six (scale, factor) pairs, one per column; got {factors!r}"
            )
        scaled = [(finite_scalar(s, "scale"), finite_scalar(f, "factor")) for s, f in pairs]
        heights = self._heights(height_m, times.shape[0])
        capacity = self._core.output_capacity(times.shape[0])
        return self._collect(
            *self._buffers(capacity),
            lambda r, f: self._core.feed_columns(times, first, second, scaled, r, f, heights),
        )

    def _check_running(self) -> None:
        if self._stopped is not None:
            raise InvalidInputError(f"this run has stopped ({self._stopped}); start a new one")

    def _to_paper_axes(self, rows: FloatArray) -> FloatArray:
        return _to_paper_axes(rows, self.config.body_axes)

    def _heights(self, height_m: ArrayLike | None, samples: int) -> FloatArray | None:
        """The per-sample reference heights, checked against the aiding's source."""
        aiding = self.config.vertical_aiding
        barometric = aiding is not None and aiding.source == "barometric"
        if height_m is None:
            if barometric:
                raise InvalidInputError(
                    "height_m is required: vertical_aiding has source='barometric', which "
                    "takes a reference height per sample"
                )
            return None
        if not barometric:
            raise InvalidInputError(
                "height_m was given but the run takes no per-sample heights; set "
                "NavigationConfig(vertical_aiding=VerticalAiding(source='barometric'))"
            )
        heights, _ = column(height_m, "height_m")
        if heights.shape[0] != samples:
            raise InvalidInputError(
                f"height_m has {heights.shape[0]} samples but t_s has {samples}; "
                "they must have the same length"
            )
        bad = np.flatnonzero(~np.isfinite(heights))
        if bad.size:
            i = int(bad[0])
            raise InvalidInputError(f"height_m[{i}] is {heights[i]}; every value must be finite")
        return heights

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

    def _to_paper_axes(self, rows: FloatArray) -> FloatArray:
        return rows  # the instruments' angles are about the paper's axes by construction

    def _make_core(self) -> _core.Navigator:
        if self.config.body_axes != "paper":
            raise InvalidInputError(
                f"body_axes = {self.config.body_axes!r} applies to rates in only; the sensor "
                "block's angles are about the paper's body axes (body_axes = 'paper')"
            )
        angles = (self.block, self.level, self.sample_interval_s)
        return _core.Navigator(self.config, self.config.decimation, angles)

    def _attributes(self) -> dict[str, Any]:
        return {"input": "angles", "level": self.level, **self.config.attributes()}

    # Angles in take no reference heights (the vertical aiding is for rates and increments).
    def feed(self, t_s: ArrayLike, beta_rad: ArrayLike, phi_rad: ArrayLike) -> int:  # type: ignore[override]
        """Feeds angle samples at ``t_s`` (N,), s, ``sample_interval_s`` apart:
        ``beta_rad`` = (β_X, β_Y, β_Z) (N, 3) and ``phi_rad`` = (φ_X, φ_Y, φ_Z) (N, 3), rad.
        Returns the number of output rows added."""
        return self._feed(t_s, beta_rad, phi_rad)

    def _check_running(self) -> None:
        if self._finished:
            raise InvalidInputError("this run is finished; start a new one")
        super()._check_running()

    def result(self) -> xr.Dataset:
        """Flushes the compensator (the first time) and returns the Dataset of every row."""
        if not self._finished and self._stopped is None:
            self._finished = True
            capacity = self._core.output_capacity(self._core.latency_samples)
            self._collect(*self._buffers(capacity), self._core.finish)
        return self._dataset(with_final=True)


def _to_paper_axes(rows: FloatArray, body_axes: BodyAxesName) -> FloatArray:
    """Rows (N, 3) in ``body_axes`` turned to the paper's body axes, once at input (exact)."""
    if body_axes == "paper":
        return rows
    return np.ascontiguousarray(rows @ body_axes_matrix(body_axes).T)


class IncrementNavigator(Navigator):
    """An increments-in run fed in chunks: :meth:`feed` rows, then :meth:`result`.

    Each row (t_k, Δθ_k, Δv_k) holds the angle and velocity increments over the interval that
    ends at t_k. The first row covers the interval that ends at the first time stamp: it serves
    only as the "previous" sample of the first step's coning and sculling terms (taken as long
    as the first interval), and the initial state belongs to its time. Its output row is written
    when the second row arrives, so a run needs at least two rows.
    """

    _first_name = "dtheta_b_rad"
    _second_name = "dv_b_m_s"

    def _make_core(self) -> _core.Navigator:
        return _core.Navigator(self.config, self.config.decimation, None, True)

    def _attributes(self) -> dict[str, Any]:
        return {"input": "increments", **self.config.attributes()}

    def feed(
        self,
        t_s: ArrayLike,
        dtheta_b_rad: ArrayLike,
        dv_b_m_s: ArrayLike,
        *,
        height_m: ArrayLike | None = None,
    ) -> int:
        """Feeds the rows at times ``t_s`` (N,), s, strictly increasing (and after the previous
        chunk): angle increments ``dtheta_b_rad`` (N, 3), rad, and velocity increments
        ``dv_b_m_s`` (N, 3), m/s, body axes, each over the interval ending at its time stamp.
        ``height_m`` as for :meth:`Navigator.feed`. Returns the number of output rows added."""
        return self._feed(t_s, dtheta_b_rad, dv_b_m_s, height_m)

    def result(self) -> xr.Dataset:
        """The Dataset of every output row so far (see :meth:`Navigator.result`).

        Raises
        ------
        InvalidInputError
            Only one row was fed: the first row only serves as the previous sample, so the
            run has no interval yet.
        """
        if self._core.pending:
            raise InvalidInputError(
                "an increments run needs at least two rows: the first covers the interval "
                "ending at the first time stamp and only serves as the previous sample"
            )
        return super().result()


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
        if name == "t_s" or (name in _BIAXIAL_ONLY and not biaxial):
            continue
        dims: tuple[str, ...]
        if width == 1:
            dims, values = ("time",), block[:, 0]
        else:
            dims, values = ("time", "quaternion" if width == 4 else "axis"), block
        data[name] = (dims, values, {"units": units, "frame": frame, "long_name": long_name})
    sample_flags, instrument_flags = split(flags)
    data["flags"] = (
        ("time",),
        sample_flags,
        {"units": "1", "frame": "", "long_name": "per-sample flags (strapdown_core::flags)"},
    )
    data["instrument_flags"] = (
        ("time",),
        instrument_flags,
        {
            "units": "1",
            "frame": "",
            "long_name": "per-instrument flags (strapdown.flags.InstrumentFlag)",
        },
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
    *,
    height_m: ArrayLike | None = None,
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
    height_m
        Reference heights (N,), m, for ``VerticalAiding(source="barometric")``.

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
    navigator.feed(t_s, omega_b_rad_s, w_b_m_s2, height_m=height_m)
    return navigator.result()


def navigate_increments(
    t_s: ArrayLike,
    dtheta_b_rad: ArrayLike,
    dv_b_m_s: ArrayLike,
    config: NavigationConfig | None = None,
    *,
    height_m: ArrayLike | None = None,
) -> xr.Dataset:
    """Navigates from angle and velocity increments (``docs/model.md``, "Increment input").

    Parameters
    ----------
    t_s
        Time stamps (N,), s, strictly increasing, N ≥ 2. Row k holds the increments over the
        interval (t_{k−1}, t_k] that ends at its time stamp. The first row covers the interval
        ending at ``t_s[0]``: it only serves as the "previous" sample of the first step's
        coning and sculling terms (its interval taken as long as the first, ``t_s[1] −
        t_s[0]``); the initial state belongs to ``t_s[0]``.
    dtheta_b_rad
        Angle increments Δθ = ∫ω dt (N, 3), rad, body axes.
    dv_b_m_s
        Velocity increments Δv = ∫W dt (N, 3), m/s, body axes.
    config
        The run's :class:`NavigationConfig`; None for the defaults.
    height_m
        Reference heights (N,), m, for ``VerticalAiding(source="barometric")``.

    Returns
    -------
    xarray.Dataset
        As :func:`navigate`, one time step per row (the first the initial state);
        ``omega_b_rad_s`` and ``w_b_m_s2`` hold each interval's means Δθ/h and Δv/h.

    Raises
    ------
    InvalidInputError
        Bad shapes, NaN, times that do not increase, fewer than two rows, bad configuration.
    RunStoppedError
        The run diverged; ``.partial`` holds the rows before.
    """
    navigator = IncrementNavigator(config)
    navigator.feed(t_s, dtheta_b_rad, dv_b_m_s, height_m=height_m)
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
                _to_paper_axes(
                    _finite_rows(omega, f"runs[{index}].omega_b_rad_s"), settings.body_axes
                ),
                _to_paper_axes(_finite_rows(w, f"runs[{index}].w_b_m_s2"), settings.body_axes),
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

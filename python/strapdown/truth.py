"""Truth trajectories: exact reference motions to test the sensors, the compensation and the
navigation against (spec sections 1, 6 and 7).

Each kind is a smooth function of time in the launch-centred inertial frame I with analytic
derivatives (``strapdown_core::truth``): attitude C_IB (as ``q_ib`` and Euler angles), body rate
ω_b and its derivative ω̇_b, position r_I, velocity v_I, acceleration a_I = r̈_I, and the apparent
acceleration W_b = C_IB (r̈_I − g_I) with g_I the gravitation of the chosen field at the position.

Kinds (parameters as keyword arguments, units in their names; defaults in :data:`PARAMETERS`):

- ``static``: at rest on the Earth at launch-frame position (``r_l_x_m``, ``r_l_y_m``, ``r_l_z_m``)
  with attitude (``yaw_rad``, ``pitch_rad``, ``roll_rad``) relative to L; fixed in P.
- ``coning``: classical coning of x_B about x_I, ``half_angle_rad``, ``frequency_hz``, at the
  origin of I.
- ``launch``: vertical rise, pitch-over and gravity turn towards ``azimuth_rad`` (east of north),
  specific force from 1.4 g at lift-off to 5 g at burn-out; defined on [0, 120] s.
- ``manoeuvre``: aircraft-like flight (S-turns with coordinated bank, climbs, one aileron roll),
  600 s by default.
- :class:`Waypoints`: a user's knots of (time, position, Euler angles), splined C².
- :class:`Replay`: truth read from a ``trajectory.csv`` file (issue 5's column format).

Results are ``xarray.Dataset`` objects in the layout of ``docs/architecture.md`` ("Results as
xarray"), plus ``omega_dot_b_rad_s2``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import xarray as xr

from strapdown import _core, earth
from strapdown._layout import AXES, CSV_COLUMNS, component_column
from strapdown._validation import FloatArray, column, finite_scalar, rows3
from strapdown.errors import InvalidInputError

__all__ = [
    "CSV_COLUMNS",
    "DEFAULT_DURATION_S",
    "PARAMETERS",
    "RENAMED_PARAMETERS",
    "Replay",
    "TrajectoryKind",
    "Waypoints",
    "sample",
]

TrajectoryKind = Literal["static", "coning", "launch", "manoeuvre"]
"""The built-in analytic kinds."""

PARAMETERS: dict[str, dict[str, float]] = {
    "static": {
        "r_l_x_m": 0.0,
        "r_l_y_m": 0.0,
        "r_l_z_m": 0.0,
        "yaw_rad": 0.0,
        "pitch_rad": 0.0,
        "roll_rad": 0.0,
    },
    "coning": {"half_angle_rad": 0.01, "frequency_hz": 1.0},
    "launch": {"azimuth_rad": 0.0},
    "manoeuvre": {
        "speed_m_s": 200.0,
        "heading_rad": 0.0,
        "altitude_m": 1000.0,
        "turn_amplitude_m": 2000.0,
        "turn_period_s": 120.0,
        "climb_amplitude_m": 300.0,
        "climb_period_s": 200.0,
        "roll_start_s": 300.0,
        "roll_duration_s": 20.0,
    },
}
"""Each built-in kind's parameters and their defaults (units in the names)."""

RENAMED_PARAMETERS: dict[str, str] = {"x_l_m": "r_l_x_m", "y_l_m": "r_l_y_m", "z_l_m": "r_l_z_m"}
"""Parameters renamed when positions became ``r_<frame>_m`` (old → new): refused with a message
that names the new one."""

DEFAULT_DURATION_S: dict[str, float] = {
    "static": 60.0,
    "coning": 10.0,
    "launch": 120.0,
    "manoeuvre": 600.0,
}
"""The span each built-in kind is meant for (s); ``launch`` is defined only on [0, 120] s."""


_VARIABLES: dict[str, tuple[str, str]] = {
    **{name: (units, frame) for name, _, units, frame, _ in _core.output_fields()},
    "omega_dot_b_rad_s2": ("rad s-2", "B"),
    "flags": ("1", ""),
}
"""(units, frame) of each truth variable: the navigation output's, from the core's output fields
(one spelling of units for truth and navigation), and the truth's own ω̇ and flags."""


def _knot_rows(value: Any, name: str) -> FloatArray:
    rows, single = rows3(value, name)
    if single:
        raise InvalidInputError(f"{name} must have shape (K, 3), one row per knot")
    return rows


@dataclass(frozen=True, eq=False)
class Waypoints:
    """Knots of a C² spline: times ``t_s`` (K,) in s, strictly increasing, K ≥ 3; positions
    ``r_i_m`` (K, 3) in m, I axes; attitudes ``euler_rad`` (K, 3), yaw, pitch, roll in rad
    (unwrapped: no 2π jumps between knots). The spline passes through every knot and reproduces
    motion quadratic in time exactly; it is defined on [t_s[0], t_s[-1]]. Compared by identity
    (its fields are arrays)."""

    t_s: FloatArray
    r_i_m: FloatArray
    euler_rad: FloatArray

    def __post_init__(self) -> None:
        times, single = column(self.t_s, "t_s")
        if single:
            raise InvalidInputError("t_s must have shape (K,), one time per knot")
        object.__setattr__(self, "t_s", times)
        object.__setattr__(self, "r_i_m", _knot_rows(self.r_i_m, "r_i_m"))
        object.__setattr__(self, "euler_rad", _knot_rows(self.euler_rad, "euler_rad"))


@dataclass(frozen=True, eq=False)
class Replay:
    """Truth read from a file: ``dataset`` in the layout of :func:`sample`.

    ω̇_b is not in the file; it is the second-order finite difference of the file's ω_b
    (``numpy.gradient``, error O(h²) in the sample spacing h). Compared by identity.
    """

    dataset: xr.Dataset = field(repr=False)
    source: str = "replay"

    @classmethod
    def from_csv(cls, path: str | Path) -> Replay:
        """Reads a ``trajectory.csv``: a header line naming at least the columns of
        :data:`CSV_COLUMNS` (in any order; others are ignored), then at least 3 rows of numbers
        with ``t_s`` evenly spaced and strictly increasing. A UTF-8 byte-order mark is accepted.
        Bad content raises :class:`~strapdown.errors.InvalidInputError` naming the file, the row
        (counted from 1 at the header, as an editor shows it) and the column."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as error:
            reason = error.strerror if isinstance(error, OSError) else str(error)
            raise InvalidInputError(
                f"cannot read trajectory file {str(path)!r}: {reason}"
            ) from None
        columns = _csv_columns(text, str(path))
        return cls(_replay_dataset(columns, str(path)), str(path))

    @property
    def rate_hz(self) -> float:
        """The file's sampling rate (Hz): one over its mean time step."""
        t_s = self.dataset["t_s"].to_numpy()
        return float((t_s.size - 1) / (t_s[-1] - t_s[0]))

    @property
    def duration_s(self) -> float:
        """The time the file spans (s), from its first to its last row."""
        t_s = self.dataset["t_s"].to_numpy()
        return float(t_s[-1] - t_s[0])


def _first_true(mask: Any) -> int | None:
    hits = np.flatnonzero(mask)
    return int(hits[0]) if hits.size else None


def _csv_columns(text: str, source: str) -> dict[str, FloatArray]:
    """The columns of :data:`CSV_COLUMNS` from the CSV ``text``, found by header name."""
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise InvalidInputError(f"{source}: the file is empty; a header line is needed")
    header = [name.strip() for name in lines[0].split(",")]
    missing = [name for name in CSV_COLUMNS if name not in header]
    if missing:
        raise InvalidInputError(
            f"{source}, row 1 (the header): lacks the columns {missing}; a replay needs "
            f"{list(CSV_COLUMNS)}"
        )
    repeated = sorted({name for name in header if header.count(name) > 1})
    if repeated:
        raise InvalidInputError(f"{source}, row 1 (the header): repeats the columns {repeated}")
    rows = [(number, line) for number, line in enumerate(lines[1:], start=2) if line.strip()]
    table = np.empty((len(rows), len(CSV_COLUMNS)))
    wanted = [header.index(name) for name in CSV_COLUMNS]
    for index, (number, line) in enumerate(rows):
        fields = line.split(",")
        if len(fields) != len(header):
            raise InvalidInputError(
                f"{source}, row {number}: {len(fields)} fields, the header has {len(header)}"
            )
        for position, field_index in enumerate(wanted):
            try:
                table[index, position] = float(fields[field_index])
            except ValueError:
                raise InvalidInputError(
                    f"{source}, row {number}, column {CSV_COLUMNS[position]}: "
                    f"{fields[field_index].strip()!r} is not a number"
                ) from None
    bad = np.argwhere(~np.isfinite(table))
    if bad.size:
        row, column = (int(k) for k in bad[0])
        raise InvalidInputError(
            f"{source}, row {rows[row][0]}, column {CSV_COLUMNS[column]}: {table[row, column]} "
            "(every value must be finite)"
        )
    t_s = table[:, 0]
    if t_s.size < 3:
        raise InvalidInputError(f"{source}: {t_s.size} rows of samples; at least 3 are needed")
    steps = np.diff(t_s)
    k = _first_true(~(steps > 0.0))
    if k is not None:
        raise InvalidInputError(
            f"{source}, row {rows[k + 1][0]}: t_s = {t_s[k + 1]} s does not follow {t_s[k]} s "
            "(times must increase strictly)"
        )
    step_s = float(np.median(steps))
    k = _first_true(np.abs(steps - step_s) > 1e-6 * step_s)
    if k is not None:
        raise InvalidInputError(
            f"{source}, row {rows[k + 1][0]}: t_s = {t_s[k + 1]} s is {steps[k]:g} s after the "
            f"row before; the file's step is {step_s:g} s (a gap, or uneven sampling)"
        )
    return {name: table[:, position] for position, name in enumerate(CSV_COLUMNS)}


def _replay_dataset(columns: dict[str, FloatArray], source: str) -> xr.Dataset:
    t_s = columns["t_s"]
    if t_s.size < 3 or not np.all(np.diff(t_s) > 0.0):
        raise InvalidInputError(
            f"{source}: t_s needs at least 3 strictly increasing times, got {t_s.size} rows"
        )
    bad = [name for name, values in columns.items() if not np.all(np.isfinite(values))]
    if bad:
        raise InvalidInputError(f"{source}: columns {bad} hold NaN or infinite values")

    def vector(variable: str) -> FloatArray:
        return np.column_stack([columns[component_column(variable, axis)] for axis in AXES])

    euler = np.column_stack([columns[name] for name in ("yaw_rad", "pitch_rad", "roll_rad")])
    omega = vector("omega_b_rad_s")
    variables = {
        "q_ib": _core.quaternion_from_euler(np.ascontiguousarray(euler)),
        "euler": euler,
        "omega_b_rad_s": omega,
        "omega_dot_b_rad_s2": np.gradient(omega, t_s, axis=0, edge_order=2),
        "r_i_m": vector("r_i_m"),
        "v_i_m_s": vector("v_i_m_s"),
        "a_i_m_s2": vector("a_i_m_s2"),
        "w_b_m_s2": vector("w_b_m_s2"),
        "flags": columns["flags"].astype(np.uint32),
    }
    position = {name: columns[name] for name in ("latitude_rad", "longitude_rad", "height_m")}
    return _dataset(t_s, variables, position, {"trajectory": "replay", "source": source})


def _dataset(
    t_s: FloatArray,
    arrays: dict[str, Any],
    position: dict[str, FloatArray],
    attrs: dict[str, Any],
) -> xr.Dataset:
    vectors = ("a_i_m_s2", "v_i_m_s", "r_i_m", "omega_b_rad_s", "omega_dot_b_rad_s2", "w_b_m_s2")
    data: dict[str, Any] = {name: (("time", "axis"), arrays[name]) for name in vectors}
    data["q_ib"] = (("time", "quaternion"), arrays["q_ib"])
    for index, name in enumerate(("yaw_rad", "pitch_rad", "roll_rad")):
        data[name] = ("time", arrays["euler"][:, index])
    data["flags"] = ("time", arrays["flags"])
    data.update({name: ("time", values) for name, values in position.items()})
    dataset = xr.Dataset(
        data,
        coords={
            "t_s": ("time", t_s, {"units": "s"}),
            "axis": ["x", "y", "z"],
            "quaternion": ["w", "x", "y", "z"],
        },
        attrs=attrs,
    )
    for variable_name, variable in dataset.data_vars.items():
        units, frame = _VARIABLES[str(variable_name)]
        variable.attrs.update(units=units, frame=frame)
    dataset["q_ib"].attrs["convention"] = "scalar first; rotation matrix of q_ib is C_IB"
    return dataset


def _parameters(kind: str, given: dict[str, Any]) -> dict[str, float]:
    defaults = PARAMETERS[kind]
    unknown = sorted(set(given) - set(defaults))
    renamed = RENAMED_PARAMETERS.get(unknown[0]) if unknown else None
    if renamed in defaults:
        raise InvalidInputError(
            f"parameter {unknown[0]!r} of trajectory kind {kind!r} is renamed to {renamed!r} "
            "(positions are r_<frame>_m)"
        )
    if unknown:
        raise InvalidInputError(
            f"unknown parameter {unknown[0]!r} for trajectory kind {kind!r}; "
            f"allowed: {sorted(defaults)}"
        )
    return {key: finite_scalar(given.get(key, default), key) for key, default in defaults.items()}


def sample(
    kind_or_trajectory: TrajectoryKind | Waypoints | Replay,
    t_s: Any = None,
    *,
    launch_site: earth.Site = earth.KHARKIV,
    ellipsoid: earth.Ellipsoid | str = earth.KRASOVSKY_TRIAXIAL,
    gravity_model: earth.GravityModelName = "maccullagh",
    earth_rotation: bool = False,
    gravity_file: earth.GravityFilePath | None = None,
    gravity_degree: int | None = None,
    **parameters: Any,
) -> xr.Dataset:
    """Samples a truth trajectory at the times ``t_s``.

    Parameters
    ----------
    kind_or_trajectory
        A built-in kind (``"static"``, ``"coning"``, ``"launch"``, ``"manoeuvre"``), a
        :class:`Waypoints` or a :class:`Replay`.
    t_s
        Sample times, shape (N,), seconds. Required, except for a :class:`Replay`, where ``None``
        means the file's own times and explicit times must be among them.
    launch_site
        The launch point O (:class:`~strapdown.earth.LaunchSite`); default the paper's Kharkiv
        (spec section 9).
    ellipsoid
        The figure of the Earth (an :class:`~strapdown.earth.Ellipsoid` or a preset's name).
    gravity_model
        Gravitation of spec section 7 used for W = C_IB (r̈ − g).
    earth_rotation
        Whether P turns relative to I at ω_e (off by default, as in the paper).
    gravity_file, gravity_degree
        For ``gravity_model="spherical-harmonics"``: the ICGEM ``.gfc`` file and the degree and
        order read (default: the file's ``max_degree``).
    **parameters
        The kind's parameters, keys with units (see :data:`PARAMETERS`); an unknown key raises
        :class:`~strapdown.errors.InvalidInputError` naming it.

    Returns
    -------
    xarray.Dataset
        Dimensions ``time`` (coordinate ``t_s``), ``axis``, ``quaternion``; variables
        ``a_i_m_s2``, ``v_i_m_s``, ``r_i_m`` (I), ``q_ib``, ``yaw_rad``, ``pitch_rad``,
        ``roll_rad``, ``latitude_rad``, ``longitude_rad``, ``height_m`` (planetocentric;
        geodetic too on biaxial ellipsoids), ``omega_b_rad_s``, ``omega_dot_b_rad_s2``,
        ``w_b_m_s2`` (B) and ``flags``.
    """
    if isinstance(kind_or_trajectory, Replay):
        if parameters:
            raise InvalidInputError(
                f"a replay takes no trajectory parameters, got {sorted(parameters)}"
            )
        return _replay_at(kind_or_trajectory.dataset, t_s)
    if t_s is None:
        raise InvalidInputError("t_s is required: the sample times in seconds, shape (N,)")
    times, _ = column(t_s, "t_s")
    shape = earth._ellipsoid(ellipsoid)
    gravity_path, degree = earth.check_gravity_choice(gravity_model, gravity_file, gravity_degree)
    site = earth._launch_site(launch_site)
    earth_rate_rad_s = earth.EARTH_RATE_RAD_S if earth_rotation else 0.0
    knots: tuple[FloatArray | None, ...] = (None, None, None)
    if isinstance(kind_or_trajectory, Waypoints):
        kind, values = "waypoints", {}
        if parameters:
            raise InvalidInputError(
                f"waypoints take no trajectory parameters, got {sorted(parameters)}"
            )
        w = kind_or_trajectory
        knots = (w.t_s, w.r_i_m, w.euler_rad)
    elif isinstance(kind_or_trajectory, str) and kind_or_trajectory in PARAMETERS:
        kind = kind_or_trajectory
        values = _parameters(kind, parameters)
    else:
        raise InvalidInputError(
            f"kind_or_trajectory must be one of {sorted(PARAMETERS)}, a Waypoints or a Replay; "
            f"got {kind_or_trajectory!r}"
        )
    q_ib, euler, omega, omega_dot, r_i, v_i, a_i, w_b, flags = _core.truth_sample(
        kind,
        times,
        values,
        site,
        shape,
        gravity_model,
        earth_rate_rad_s,
        waypoint_t_s=knots[0],
        waypoint_r_i_m=knots[1],
        waypoint_euler_rad=knots[2],
        gravity_file=gravity_path,
        gravity_degree=degree,
    )
    r_p_m = earth.inertial_to_planetocentric(r_i, times, site, shape, earth_rate_rad_s)
    planetocentric = earth.planetocentric(r_p_m, shape)
    position = {
        "latitude_rad": planetocentric.latitude_rad,
        "longitude_rad": planetocentric.longitude_rad,
        "height_m": planetocentric.height_m,
    }
    if shape.is_biaxial:
        geodetic = earth.geodetic(r_p_m, shape)
        position["geodetic_latitude_rad"] = geodetic.latitude_rad
        position["geodetic_height_m"] = geodetic.height_m
    arrays = {
        "q_ib": q_ib,
        "euler": euler,
        "omega_b_rad_s": omega,
        "omega_dot_b_rad_s2": omega_dot,
        "r_i_m": r_i,
        "v_i_m_s": v_i,
        "a_i_m_s2": a_i,
        "w_b_m_s2": w_b,
        "flags": flags,
    }
    attrs = {
        "trajectory": kind,
        "parameters": json.dumps(values),
        **site.attributes(),
        "ellipsoid": shape.name,
        "gravity_model": gravity_model,
        "earth_rate_rad_s": earth_rate_rad_s,
        **earth.gravity_file_attributes(gravity_path, degree),
    }
    return _dataset(times, arrays, position, attrs)


def _replay_at(dataset: xr.Dataset, t_s: Any) -> xr.Dataset:
    if t_s is None:
        return dataset
    times, _ = column(t_s, "t_s")
    file_times = dataset["t_s"].to_numpy()
    index = np.clip(np.searchsorted(file_times, times), 0, file_times.size - 1)
    previous = np.clip(index - 1, 0, file_times.size - 1)
    nearest = np.where(
        np.abs(file_times[previous] - times) < np.abs(file_times[index] - times), previous, index
    )
    off = np.abs(file_times[nearest] - times) > 1e-9 * np.maximum(1.0, np.abs(times))
    if np.any(off):
        first = int(np.argmax(off))
        raise InvalidInputError(
            f"t_s[{first}] = {times[first]} s is not a time of the replayed file; a replay is "
            "sampled only at its own times (use Waypoints to interpolate)"
        )
    return dataset.isel(time=nearest)

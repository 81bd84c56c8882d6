"""Scenarios: what to simulate, read from TOML and validated by a typed schema (spec section 9).

A scenario names the instruments (G1–G3, A1–A3, each overriding the paper's defaults of
:meth:`strapdown.sensors.SensorBlock.paper`), the sensor-angle laws of the paper's Table 2
(β and φ per body axis, ``amplitude_rad · sin(frequency_rad_s · t + phase_rad)``), the initial
state, the launch site, the Earth model, the sampling, the compensation level and the outputs.
Every key carries its unit in its name. Unknown keys, wrong types, out-of-range values and missing
keys raise :class:`~strapdown.errors.ScenarioError` naming the key path, the bad value and what is
allowed.

A scenario drives the sensors either by the ``[angles]`` laws or by a ``[truth]`` reference motion
(issue 6): ``kind`` (``static``, ``coning``, ``launch``, ``manoeuvre``) and, in
``[truth.parameters]``, the kind's parameters with units in the keys
(:data:`strapdown.truth.PARAMETERS`). The truth flies through the instruments' forward physics; the
navigation starts from the truth's first state (``[initial]`` does not apply) and its errors
against the truth are measured (:mod:`strapdown.evaluation`). ``[instrument_errors]`` (truth
scenarios only, every part off by default) sets the ``seed``, per-instrument pick-off errors and
misalignment (``[instrument_errors.G1]`` … ``[instrument_errors.A3]``: ``noise_std_rad``,
``bias_rad``, ``scale_factor_error``, ``quantization_rad``, ``misalignment_rad``) and, in
``[instrument_errors.parameter_errors]``, relative errors of the navigation computer's sensor-block
parameters (quoted dotted keys such as ``"gyros.angular_momentum_kg_m2_s"``).

The built-in scenarios live in ``strapdown/scenarios/*.toml`` (package data): ``paper`` is the
paper's simulation with the defaults of spec section 9, its unstated assumptions listed in its
``assumptions`` key and marked in comments.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, cast, get_args

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    create_model,
    field_validator,
    model_validator,
)

from strapdown import _core, earth, truth
from strapdown.earth import Site
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.navigation import AttitudeMethod, VerticalAiding
from strapdown.sensors import CompensationLevel

__all__ = [
    "RENAMED_KEYS",
    "AccelerometerParameters",
    "AngleLaw",
    "AngleLaws",
    "Compensation",
    "EarthModel",
    "GeodeticInitial",
    "GyroParameters",
    "InitialState",
    "InstrumentErrorSettings",
    "InstrumentErrorsSection",
    "Instruments",
    "LaunchSection",
    "Level",
    "MonteCarloDraw",
    "MonteCarloSection",
    "Navigation",
    "Outputs",
    "Sampling",
    "Scenario",
    "TruthMotion",
    "builtin_scenarios",
    "builtin_text",
    "load_scenario",
    "parse_scenario",
]

Level = CompensationLevel
"""Compensation levels of spec section 4 (:data:`strapdown.sensors.CompensationLevel`)."""

_ANGLE_KEYS = ("beta_x", "beta_y", "beta_z", "phi_x", "phi_y", "phi_z")

PositiveFloat = Annotated[float, Field(gt=0.0)]
NonNegativeFloat = Annotated[float, Field(ge=0.0)]
Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]


class _Section(BaseModel):
    """Common configuration: no unknown keys, no coercion from strings, no NaN or infinity."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


# The range of a key, by the core's rule for the field (``strapdown_core::sensors::Rule``).
# (gt, ge, le); None where the rule sets no such bound.
_RANGES: dict[str, tuple[float | None, float | None, float | None]] = {
    "> 0": (0.0, None, None),
    ">= 0": (None, 0.0, None),
    "finite": (None, None, None),
    "in (0, pi/2]": (0.0, None, math.pi / 2),
}


def _overrides(name: str, parameters: list[tuple[str, str, str, str]], doc: str) -> type[_Section]:
    """A section of optional overrides with one key per parameter of the core's table, each
    limited to the core's range for it: the schema restates no field."""
    fields: dict[str, Any] = {}
    for key, unit, rule, description in parameters:
        gt, ge, le = _RANGES[rule]
        bounds = Field(description=f"{description} ({unit})", gt=gt, ge=ge, le=le)
        fields[key] = (Annotated[float, bounds] | None, None)
    model: type[_Section] = create_model(name, __base__=_Section, __doc__=doc, **fields)
    return model


if TYPE_CHECKING:
    # For the type checker only: every key is an optional float (the keys are the core's).

    class _Overrides(_Section):
        def __getattr__(self, name: str) -> float | None: ...

    GyroParameters = _Overrides
    AccelerometerParameters = _Overrides
else:
    GyroParameters = _overrides(
        "GyroParameters",
        _core.GYRO_PARAMETERS,
        "Overrides of one rate gyro's parameters (spec sections 2–3; the keys of "
        ":data:`strapdown.sensors.GYRO_PARAMETERS`); a key left out keeps the value of "
        ":meth:`SensorBlock.paper`.",
    )
    AccelerometerParameters = _overrides(
        "AccelerometerParameters",
        _core.ACCELEROMETER_PARAMETERS,
        "Overrides of one pendulous accelerometer's parameters (spec sections 2–3; the keys of "
        ":data:`strapdown.sensors.ACCELEROMETER_PARAMETERS`); a key left out keeps the value "
        "of :meth:`SensorBlock.paper`.",
    )


class Instruments(_Section):
    """The sensor block: the paper's instruments with a damping ratio for b and k_D, and
    per-instrument overrides keyed by the paper's names (G1 has output axis Z, G2 X, G3 Y; A1 Z,
    A2 X, A3 Y)."""

    model_config = ConfigDict(populate_by_name=True)

    damping_ratio: Annotated[float, Field(ge=0.0, le=10.0)] = _core.PAPER_DAMPING_RATIO
    g1: GyroParameters = Field(default_factory=GyroParameters, alias="G1")
    g2: GyroParameters = Field(default_factory=GyroParameters, alias="G2")
    g3: GyroParameters = Field(default_factory=GyroParameters, alias="G3")
    a1: AccelerometerParameters = Field(default_factory=AccelerometerParameters, alias="A1")
    a2: AccelerometerParameters = Field(default_factory=AccelerometerParameters, alias="A2")
    a3: AccelerometerParameters = Field(default_factory=AccelerometerParameters, alias="A3")

    @model_validator(mode="after")
    def _physically_meaningful(self) -> Instruments:
        low, high = INSTRUMENT_PARAMETER_RANGE
        for name in ("G1", "G2", "G3", "A1", "A2", "A3"):
            section: BaseModel = getattr(self, name.lower())
            for key, value in section.model_dump(exclude_none=True).items():
                if value != 0.0 and not low <= abs(value) <= high:
                    raise ValueError(
                        f"instruments.{name}.{key} = {value!r}: outside {low:g} to {high:g} in "
                        "magnitude (SI units), where the instrument model means nothing; the "
                        "paper's instruments are near 1e-6 to 10"
                    )
        return self


INSTRUMENT_PARAMETER_RANGE = (1e-12, 1e9)
"""Magnitudes (SI units) an instrument parameter other than zero may have: beyond them products in
the model under- or overflow and the run stops on NaN instead of saying why (issue 12)."""

MAX_INITIAL_SPEED_M_S = 1.0e5
"""Largest initial speed relative to the Earth (m/s): about 9 times the escape speed; beyond it the
vehicle leaves the Earth model's domain within seconds."""

MAX_INITIAL_DISTANCE_M = 1.0e8
"""Largest initial distance from the launch point (m), about 16 Earth radii."""


class AngleLaw(_Section):
    """One sensor angle as a function of time: ``amplitude_rad · sin(frequency_rad_s · t +
    phase_rad)`` (rad), the form of the paper's Table 2."""

    amplitude_rad: Annotated[float, Field(ge=0.0, le=math.pi / 2)]
    frequency_rad_s: NonNegativeFloat
    phase_rad: Annotated[float, Field(ge=-2 * math.pi, le=2 * math.pi)] = 0.0


class AngleLaws(_Section):
    """The gyro angles β and accelerometer angles φ about each body axis (Table 2)."""

    beta_x: AngleLaw
    beta_y: AngleLaw
    beta_z: AngleLaw
    phi_x: AngleLaw
    phi_y: AngleLaw
    phi_z: AngleLaw

    def laws(self) -> dict[str, AngleLaw]:
        """The six laws by key, β_X, β_Y, β_Z then φ_X, φ_Y, φ_Z."""
        return {key: getattr(self, key) for key in _ANGLE_KEYS}


class InitialState(_Section):
    """The state at t = 0: Euler angles (section 1 convention, degrees), position in the launch
    frame L (m) and velocity relative to the Earth in L axes (m/s)."""

    yaw_deg: Annotated[float, Field(ge=-180.0, le=360.0)] = 0.0
    pitch_deg: Annotated[float, Field(gt=-90.0, lt=90.0)] = 0.0
    roll_deg: Annotated[float, Field(ge=-180.0, le=360.0)] = 0.0
    r_l_m: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    velocity_l_m_s: Vector3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])

    @model_validator(mode="after")
    def _near_the_earth(self) -> InitialState:
        speed_m_s = math.hypot(*self.velocity_l_m_s)
        if speed_m_s > MAX_INITIAL_SPEED_M_S:
            raise ValueError(
                f"initial.velocity_l_m_s = {self.velocity_l_m_s}: speed {speed_m_s:g} m/s, at "
                f"most {MAX_INITIAL_SPEED_M_S:g} m/s is allowed (the model is of flight near the "
                "Earth)"
            )
        distance_m = math.hypot(*self.r_l_m)
        if distance_m > MAX_INITIAL_DISTANCE_M:
            raise ValueError(
                f"initial.r_l_m = {self.r_l_m}: {distance_m:g} m from the launch "
                f"point, at most {MAX_INITIAL_DISTANCE_M:g} m is allowed"
            )
        return self


class GeodeticInitial(_Section):
    """The ``[initial]`` table in the field's own terms (the form ``strapdown process`` and a
    scenario without ``[launch]`` use): the start at geodetic ``latitude_deg``, east
    ``longitude_deg`` (degrees) and ``height_m`` (m, along the normal) on the biaxial preset
    ``ellipsoid`` (default ``"wgs84"``), the Earth-relative ``velocity_ned_m_s`` (north, east,
    down; default at rest), and ``heading_deg`` (clockwise from north), ``pitch_deg`` and
    ``roll_deg`` of the vehicle's forward-right-down axes relative to local level (aerospace
    z-y-x angles). ``launch_azimuth_deg`` turns the launch frame's x axis from north (default 0:
    the launch frame is north-up-east, up along the ellipsoid normal).

    :meth:`site` gives the :class:`~strapdown.earth.GeodeticSite`, :meth:`navigation_fields`
    the :class:`~strapdown.navigation.NavigationConfig` fields it sets.
    """

    latitude_deg: Annotated[float, Field(ge=-90.0, le=90.0)]
    longitude_deg: Annotated[float, Field(ge=-180.0, le=360.0)]
    height_m: Annotated[float, Field(ge=-100_000.0, le=MAX_INITIAL_DISTANCE_M)] = 0.0
    ellipsoid: str = "wgs84"
    launch_azimuth_deg: Annotated[float, Field(ge=-360.0, le=360.0)] = 0.0
    velocity_ned_m_s: Vector3 | None = None
    heading_deg: Annotated[float, Field(ge=-360.0, le=360.0)] = 0.0
    pitch_deg: Annotated[float, Field(ge=-90.0, le=90.0)] = 0.0
    roll_deg: Annotated[float, Field(ge=-180.0, le=360.0)] = 0.0

    @field_validator("ellipsoid")
    @classmethod
    def _biaxial_preset(cls, value: str) -> str:
        biaxial = sorted(name for name, shape in earth.ELLIPSOIDS.items() if shape.is_biaxial)
        if value not in biaxial:
            raise ValueError(
                f"must be one of {biaxial} (biaxial: geodetic latitude and height need a = b)"
            )
        return value

    @model_validator(mode="after")
    def _slow_enough(self) -> GeodeticInitial:
        if self.velocity_ned_m_s is not None:
            speed_m_s = math.hypot(*self.velocity_ned_m_s)
            if speed_m_s > MAX_INITIAL_SPEED_M_S:
                raise ValueError(
                    f"initial.velocity_ned_m_s = {self.velocity_ned_m_s}: speed {speed_m_s:g} m/s, "
                    f"at most {MAX_INITIAL_SPEED_M_S:g} m/s is allowed (the model is of flight "
                    "near the Earth)"
                )
        return self

    def site(self) -> earth.GeodeticSite:
        """The launch site: the start point, its launch frame at ``launch_azimuth_deg``."""
        return earth.GeodeticSite.from_degrees(
            self.latitude_deg,
            self.longitude_deg,
            self.height_m,
            self.ellipsoid,
            self.launch_azimuth_deg,
        )

    def navigation_fields(self) -> dict[str, Any]:
        """The :class:`~strapdown.navigation.NavigationConfig` fields of this table:
        ``launch_site``, ``ellipsoid``, ``initial_attitude_local_rad`` and
        ``initial_velocity_ned_m_s`` (left out when at rest, the default)."""
        fields: dict[str, Any] = {
            "launch_site": self.site(),
            "ellipsoid": self.ellipsoid,
            "initial_attitude_local_rad": (
                math.radians(self.heading_deg),
                math.radians(self.pitch_deg),
                math.radians(self.roll_deg),
            ),
        }
        if self.velocity_ned_m_s is not None:
            fields["initial_velocity_ned_m_s"] = tuple(self.velocity_ned_m_s)
        return fields


_GEODETIC_ONLY_KEYS = frozenset(GeodeticInitial.model_fields) - frozenset(("pitch_deg", "roll_deg"))
"""Keys that make an ``[initial]`` table the geodetic form."""


def _initial_form(value: Any) -> str:
    """The tag of the ``[initial]`` form: geodetic when it has any key only that form has."""
    if isinstance(value, dict):
        geodetic = bool(_GEODETIC_ONLY_KEYS & set(value))
    else:
        geodetic = isinstance(value, GeodeticInitial)
    return "initial[geodetic]" if geodetic else "initial[launch-frame]"


class LaunchSection(_Section):
    """The ``[launch]`` table, the launch point O on the ellipsoid: planetocentric (geocentric)
    latitude and east longitude, degrees (:meth:`site` gives the
    :class:`~strapdown.earth.LaunchSite`)."""

    latitude_deg: Annotated[float, Field(ge=-90.0, le=90.0)]
    longitude_deg: Annotated[float, Field(ge=-180.0, le=360.0)]

    def site(self) -> earth.LaunchSite:
        """The launch site as the value object the computations take."""
        return earth.LaunchSite.from_degrees(self.latitude_deg, self.longitude_deg)


class EarthModel(_Section):
    """The figure of the Earth (a preset of :data:`strapdown.earth.ELLIPSOIDS`), the gravity
    model of spec section 7 and whether the Earth rotates. ``gravity_model =
    "spherical-harmonics"`` takes ``gravity_file``, an ICGEM ``.gfc`` file (a relative path is
    taken from the working directory), and optionally ``gravity_degree`` (default: the file's
    ``max_degree``); the file is read when the scenario is validated."""

    ellipsoid: str = "krasovsky_triaxial"
    gravity_model: earth.GravityModelName = "maccullagh"
    gravity_file: str | None = None
    gravity_degree: Annotated[int, Field(ge=0)] | None = None
    rotation: bool = False

    @model_validator(mode="after")
    def _gravity_file_readable(self) -> EarthModel:
        try:
            file, degree = earth.check_gravity_choice(
                self.gravity_model, self.gravity_file, self.gravity_degree
            )
            if file is not None:
                earth.read_gravity_file(file, degree)
        except InvalidInputError as error:
            raise ValueError(str(error)) from None
        return self

    @field_validator("ellipsoid")
    @classmethod
    def _known_ellipsoid(cls, value: str) -> str:
        if value not in earth.ELLIPSOIDS:
            raise ValueError(f"must be one of {sorted(earth.ELLIPSOIDS)}")
        return value


class Sampling(_Section):
    """Duration (s) and sensor sampling rate (Hz). The rate range is the one over which the
    compensation's ω̇ estimate is required to be stable (spec section 4)."""

    duration_s: PositiveFloat
    rate_hz: Annotated[float, Field(ge=100.0, le=100_000.0)]

    @model_validator(mode="after")
    def _enough_samples(self) -> Sampling:
        # No upper cap: a run streams in chunks, and what it keeps is checked against the free
        # memory and disk before it starts (strapdown.pipeline.check_resources).
        if self.sample_count < 3:
            raise ValueError(
                f"duration_s × rate_hz gives {self.sample_count} samples; at least 3 are needed"
            )
        return self

    @property
    def sample_count(self) -> int:
        """Number of sensor samples, t = 0, 1/rate_hz, …, duration_s (inclusive)."""
        return math.floor(self.duration_s * self.rate_hz + 1e-9) + 1


class Compensation(_Section):
    """The compensation level of spec section 4: ``naive``, ``paper`` or ``full``."""

    level: Level = "paper"


class Navigation(_Section):
    """The integrator of Poisson's equation (spec section 5)."""

    attitude_method: AttitudeMethod = "rotation-vector"


class AidingSection(_Section):
    """The ``[aiding]`` section of a scenario (``strapdown run``) or a log-processing config
    (``strapdown process``): vertical channel aiding (``docs/increments.md``). ``vertical`` is
    ``"off"`` (the default), ``"known-height"`` (hold ``height_m``, or the initial height when
    it is left out) or, for logs only, ``"barometric"`` (a height per sample from the log's
    column ``height_column``, m); ``time_constant_s`` is the loop's time constant."""

    vertical: Literal["off", "known-height", "barometric"] = "off"
    height_column: str | None = None
    height_m: float | None = None
    time_constant_s: Annotated[float, Field(gt=0.0)] = 100.0

    @model_validator(mode="after")
    def _source_keys(self) -> AidingSection:
        if self.vertical == "barometric" and self.height_column is None:
            raise ValueError("vertical = 'barometric' needs height_column, the log's height")
        if self.vertical != "barometric" and self.height_column is not None:
            raise ValueError("height_column is read only with vertical = 'barometric'")
        if self.vertical != "known-height" and self.height_m is not None:
            raise ValueError("height_m is the known height of vertical = 'known-height'")
        return self

    def vertical_aiding(self) -> VerticalAiding | None:
        """The :class:`~strapdown.navigation.VerticalAiding` of the section, None if off."""
        if self.vertical == "off":
            return None
        return VerticalAiding(
            source=self.vertical, time_constant_s=self.time_constant_s, height_m=self.height_m
        )


class Outputs(_Section):
    """What ``strapdown run`` writes: every ``decimation``-th sample, and which files."""

    decimation: Annotated[int, Field(ge=1, le=1_000_000)] = 1
    csv: bool = True
    mat: bool = True
    netcdf: bool = True
    figures: bool = True


class Waypoint(_Section):
    """One knot of a ``waypoints`` truth: time ``t_s`` (s), position ``r_i_m`` (m, I axes:
    north, up, east at launch) and attitude ``euler_deg`` (yaw, pitch, roll in degrees,
    unwrapped between knots)."""

    t_s: float
    r_i_m: Vector3
    euler_deg: Vector3


class TruthMotion(_Section):
    """A reference motion (:mod:`strapdown.truth`): ``kind`` and what that kind needs.

    - ``static``, ``coning``, ``launch``, ``manoeuvre``: ``parameters`` (units in the keys; a key
      left out keeps the default of :data:`strapdown.truth.PARAMETERS`);
    - ``waypoints``: ``[[truth.waypoints]]`` knots (at least 3, times strictly increasing),
      splined C² (:class:`strapdown.truth.Waypoints`);
    - ``replay``: ``csv_path``, a ``trajectory.csv`` of an earlier run (relative paths are taken
      from the working directory; :meth:`strapdown.truth.Replay.from_csv`).
    """

    kind: truth.TrajectoryKind | Literal["waypoints", "replay"]
    parameters: dict[str, float] = Field(default_factory=dict)
    waypoints: list[Waypoint] = Field(default_factory=list)
    csv_path: str | None = None

    @model_validator(mode="after")
    def _what_the_kind_needs(self) -> TruthMotion:
        analytic = self.kind in truth.PARAMETERS
        if not analytic and self.parameters:
            raise ValueError(
                f"truth.parameters: kind {self.kind!r} takes no parameters; "
                f"allowed only for {', '.join(sorted(truth.PARAMETERS))}"
            )
        if analytic:
            allowed = truth.PARAMETERS[self.kind]
            unknown = sorted(set(self.parameters) - set(allowed))
            renamed = truth.RENAMED_PARAMETERS.get(unknown[0]) if unknown else None
            if renamed in allowed:
                raise ValueError(
                    f"truth.parameters.{unknown[0]}: renamed to truth.parameters.{renamed} "
                    "(positions are r_<frame>_m)"
                )
            if unknown:
                raise ValueError(
                    f"truth.parameters.{unknown[0]}: not a parameter of kind {self.kind!r}; "
                    f"allowed: {', '.join(sorted(allowed))}"
                )
        if (self.kind == "waypoints") != bool(self.waypoints):
            raise ValueError(
                "truth.waypoints: required (at least 3 knots) for kind 'waypoints' and allowed "
                f"only there; kind is {self.kind!r} with {len(self.waypoints)} knots"
            )
        if self.kind == "waypoints" and len(self.waypoints) < 3:
            raise ValueError(f"truth.waypoints: at least 3 knots, got {len(self.waypoints)}")
        if (self.kind == "replay") != (self.csv_path is not None):
            raise ValueError(
                "truth.csv_path: required for kind 'replay' and allowed only there; "
                f"kind is {self.kind!r}"
            )
        return self

    def trajectory(self) -> truth.TrajectoryKind | truth.Waypoints | truth.Replay:
        """The motion to fly: the kind's name, or the spline or replay it describes."""
        if self.kind == "waypoints":
            return truth.Waypoints(
                t_s=np.array([knot.t_s for knot in self.waypoints]),
                r_i_m=np.array([knot.r_i_m for knot in self.waypoints]),
                euler_rad=np.radians([knot.euler_deg for knot in self.waypoints]),
            )
        if self.kind == "replay" and self.csv_path is not None:
            return truth.Replay.from_csv(self.csv_path)
        return cast(truth.TrajectoryKind, self.kind)


class InstrumentErrorSettings(_Section):
    """One instrument's errors (spec: issue 6), all off by default: pick-off white noise
    ``noise_std_rad`` (per sample), ``bias_rad``, ``scale_factor_error`` (dimensionless, > −1),
    ``quantization_rad`` (0 = none) and the rotation vector ``misalignment_rad`` of its axes (rad,
    body axes)."""

    noise_std_rad: NonNegativeFloat = 0.0
    bias_rad: float = 0.0
    scale_factor_error: Annotated[float, Field(gt=-1.0)] = 0.0
    quantization_rad: NonNegativeFloat = 0.0
    misalignment_rad: Vector3 | None = None


class MonteCarloDraw(_Section):
    """One drawn error of a Monte Carlo study (issue 14; see :mod:`strapdown.montecarlo`).

    ``target``: a relative error of an instrument parameter, as the keys of
    :func:`strapdown.instruments.with_parameter_errors` (``"gyros.angular_momentum_kg_m2_s"``
    draws one per gyro, ``"gyros.1.angular_momentum_kg_m2_s"`` G2's only), or a pick-off error
    ``"<who>.bias_rad"``, ``"<who>.scale_factor_error"``, ``"<who>.misalignment_rad"`` (three
    components) with ``<who>`` an instrument (``G1`` … ``A3``), ``gyros``, ``accelerometers`` or
    ``all``. ``distribution``: ``normal`` (``sigma`` the standard deviation) or ``uniform``
    (``sigma`` the half-width). ``source``: its name in the error budget (default the target's
    last part). Draws with the same ``correlated`` name share one standard draw with weight
    ``correlation``.
    """

    target: Annotated[str, Field(min_length=1)]
    distribution: Literal["normal", "uniform"] = "normal"
    sigma: NonNegativeFloat
    source: str | None = None
    correlated: str | None = None
    correlation: Annotated[float, Field(ge=-1.0, le=1.0)] = 1.0


class InstrumentErrorsSection(_Section):
    """The errors of the real sensor block (truth scenarios only): the ``seed`` of the noise,
    each instrument's errors by its paper name, and relative errors of the navigation computer's
    parameters against the instruments' true ones (keys of
    :func:`strapdown.instruments.with_parameter_errors`).

    ``draws`` (``[[instrument_errors.draws]]``): errors drawn per run by ``strapdown
    montecarlo``, σ (normal) or half-width (uniform) and correlated groups, in the schema of
    :class:`MonteCarloDraw` (the same as ``[[monte_carlo.draws]]``; both lists are drawn). A
    single run (``strapdown run``) uses the fixed values above, the draws' centre."""

    model_config = ConfigDict(populate_by_name=True)

    seed: Annotated[int, Field(ge=0)] = 0
    g1: InstrumentErrorSettings = Field(default_factory=InstrumentErrorSettings, alias="G1")
    g2: InstrumentErrorSettings = Field(default_factory=InstrumentErrorSettings, alias="G2")
    g3: InstrumentErrorSettings = Field(default_factory=InstrumentErrorSettings, alias="G3")
    a1: InstrumentErrorSettings = Field(default_factory=InstrumentErrorSettings, alias="A1")
    a2: InstrumentErrorSettings = Field(default_factory=InstrumentErrorSettings, alias="A2")
    a3: InstrumentErrorSettings = Field(default_factory=InstrumentErrorSettings, alias="A3")
    parameter_errors: dict[str, Annotated[float, Field(gt=-1.0)]] = Field(default_factory=dict)
    draws: list[MonteCarloDraw] = Field(default_factory=list)

    @field_validator("parameter_errors")
    @classmethod
    def _known_parameter_paths(cls, value: dict[str, float]) -> dict[str, float]:
        from strapdown.instruments import with_parameter_errors
        from strapdown.sensors import SensorBlock

        try:
            with_parameter_errors(SensorBlock.paper(), value)
        except InvalidInputError as error:
            raise ValueError(str(error)) from None
        return value

    def by_instrument(self) -> dict[str, InstrumentErrorSettings]:
        """Each instrument's settings by its paper name, G1 … A3."""
        return {name: getattr(self, name.lower()) for name in ("G1", "G2", "G3", "A1", "A2", "A3")}


class MonteCarloSection(_Section):
    """A Monte Carlo study of a ``[truth]`` scenario (issue 14): ``runs`` and ``seed`` (the
    command's defaults), the ``levels`` navigated on the same draws, every ``decimation``-th
    sample stored, the drawn errors ``draws``, white pick-off noise (rad per sample) and
    quantization (rad) of the gyros and accelerometers, and the navigation ``computer``'s block:
    ``nominal`` (the scenario's) or ``drawn`` (its own draw of the parameter errors)."""

    runs: Annotated[int, Field(ge=1, le=1_000_000)] = 100
    seed: Annotated[int, Field(ge=0)] = 0
    levels: list[Level] = Field(
        default_factory=lambda: cast(list[Level], ["naive", "paper", "full"]), min_length=1
    )
    decimation: Annotated[int, Field(ge=1, le=1_000_000)] = 100
    computer: Literal["nominal", "drawn"] = "nominal"
    gyro_noise_std_rad: NonNegativeFloat = 0.0
    accelerometer_noise_std_rad: NonNegativeFloat = 0.0
    gyro_quantization_rad: NonNegativeFloat = 0.0
    accelerometer_quantization_rad: NonNegativeFloat = 0.0
    draws: list[MonteCarloDraw] = Field(default_factory=list)


class Scenario(_Section):
    """A validated scenario. Build one with :func:`load_scenario` or :func:`parse_scenario`."""

    # Not starting with a dot: the name makes the default output folder, which must not be hidden.
    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}$")]
    description: str = ""
    assumptions: list[str] = Field(default_factory=list)
    sampling: Sampling
    compensation: Compensation = Field(default_factory=Compensation)
    launch: LaunchSection | None = None
    earth: EarthModel = Field(default_factory=EarthModel)
    initial: Annotated[
        Annotated[InitialState, Tag("initial[launch-frame]")]
        | Annotated[GeodeticInitial, Tag("initial[geodetic]")],
        Discriminator(_initial_form),
    ] = Field(default_factory=InitialState)
    instruments: Instruments = Field(default_factory=Instruments)
    angles: AngleLaws | None = None
    navigation: Navigation = Field(default_factory=Navigation)
    outputs: Outputs = Field(default_factory=Outputs)
    aiding: AidingSection = Field(default_factory=AidingSection)
    truth: TruthMotion | None = None
    instrument_errors: InstrumentErrorsSection | None = None
    monte_carlo: MonteCarloSection | None = None

    @model_validator(mode="after")
    def _one_launch_site(self) -> Scenario:
        if isinstance(self.initial, GeodeticInitial):
            if self.launch is not None:
                raise ValueError(
                    "[launch] and [initial] latitude_deg/longitude_deg both give the launch "
                    "site: give [launch] (planetocentric, launch-frame [initial] keys) or the "
                    "geodetic [initial] keys, not both"
                )
            if (
                "ellipsoid" in self.earth.model_fields_set
                and self.earth.ellipsoid != self.initial.ellipsoid
            ):
                raise ValueError(
                    f"earth.ellipsoid = {self.earth.ellipsoid!r} differs from initial.ellipsoid = "
                    f"{self.initial.ellipsoid!r}; give the ellipsoid once (initial.ellipsoid)"
                )
        elif self.launch is None:
            raise ValueError(
                "launch: required table is missing (or give the geodetic [initial] keys "
                "latitude_deg, longitude_deg, height_m, ellipsoid)"
            )
        return self

    @property
    def ellipsoid(self) -> str:
        """The preset ellipsoid in force: the geodetic ``[initial]``'s, else ``[earth]``'s."""
        if isinstance(self.initial, GeodeticInitial):
            return self.initial.ellipsoid
        return self.earth.ellipsoid

    def launch_site(self) -> Site:
        """The launch site: ``[launch]`` (planetocentric) or the geodetic ``[initial]``'s."""
        if isinstance(self.initial, GeodeticInitial):
            return self.initial.site()
        assert self.launch is not None  # checked by the validator
        return self.launch.site()

    @model_validator(mode="after")
    def _aiding_without_log(self) -> Scenario:
        if self.aiding.vertical == "barometric":
            raise ValueError(
                "aiding.vertical = 'barometric' reads a height column of a recorded log "
                "(strapdown process); a scenario has no log: give 'known-height' (height_m, "
                "default the initial height) or 'off'"
            )
        return self

    @model_validator(mode="after")
    def _one_source_of_motion(self) -> Scenario:
        if (self.angles is None) == (self.truth is None):
            raise ValueError(
                "give exactly one of [angles] (sensor-angle laws) and [truth] (a reference motion)"
            )
        if self.instrument_errors is not None and self.truth is None:
            raise ValueError(
                "[instrument_errors] applies to [truth] scenarios only (the [angles] laws are "
                "the angles read)"
            )
        if (
            self.truth is not None
            and self.truth.kind == "launch"
            and self.sampling.duration_s > truth.DEFAULT_DURATION_S["launch"]
        ):
            raise ValueError(
                f"sampling.duration_s = {self.sampling.duration_s}: the launch truth is defined "
                f"on [0, {truth.DEFAULT_DURATION_S['launch']:g}] s only"
            )
        return self

    @model_validator(mode="after")
    def _waypoints_span_the_run(self) -> Scenario:
        """A waypoints truth is defined from its first knot to its last: the run's samples,
        t = 0 … ``duration_s``, must lie inside (the core would refuse the first sample
        outside without naming a key)."""
        if self.truth is None or self.truth.kind != "waypoints" or not self.truth.waypoints:
            return self
        first_s, last_s = self.truth.waypoints[0].t_s, self.truth.waypoints[-1].t_s
        if first_s > 0.0:
            raise ValueError(
                f"truth.waypoints: the first knot is at t_s = {first_s:g} s; the run starts at "
                "t = 0 s, so the first knot must be at t_s <= 0"
            )
        if self.sampling.duration_s > last_s:
            raise ValueError(
                f"sampling.duration_s = {self.sampling.duration_s:g}: the waypoints "
                f"(truth.waypoints) end at t_s = {last_s:g} s; give a duration of at most that "
                "or add a knot after it"
            )
        return self

    @model_validator(mode="after")
    def _replay_matches_its_file(self) -> Scenario:
        """A replay is flown at the file's own samples, never resampled: ``rate_hz`` must be the
        file's rate and ``duration_s`` within its span (a shorter one cuts the file)."""
        if self.truth is None or self.truth.kind != "replay" or self.truth.csv_path is None:
            return self
        try:
            replay = truth.Replay.from_csv(self.truth.csv_path)
        except InvalidInputError as error:
            raise ValueError(f"truth.csv_path: {error}") from None
        sampling = self.sampling
        if abs(sampling.rate_hz - replay.rate_hz) > 1e-6 * replay.rate_hz:
            raise ValueError(
                f"sampling.rate_hz = {sampling.rate_hz:g}: the replayed file "
                f"{self.truth.csv_path!r} is sampled at {replay.rate_hz:.9g} Hz; a replay is "
                "flown at the file's samples, not resampled: set rate_hz to the file's rate"
            )
        if sampling.duration_s > replay.duration_s + 0.5 / replay.rate_hz:
            raise ValueError(
                f"sampling.duration_s = {sampling.duration_s:g}: the replayed file "
                f"{self.truth.csv_path!r} spans only {replay.duration_s:.9g} s; give at most that "
                "(a shorter duration replays the start of the file)"
            )
        return self

    @model_validator(mode="after")
    def _angles_below_nyquist(self) -> Scenario:
        if self.angles is None:
            return self
        nyquist_rad_s = math.pi * self.sampling.rate_hz
        for key, law in self.angles.laws().items():
            if law.frequency_rad_s >= nyquist_rad_s:
                raise ValueError(
                    f"angles.{key}.frequency_rad_s = {law.frequency_rad_s} is at or above the "
                    f"Nyquist rate π·rate_hz = {nyquist_rad_s:g} rad/s; lower it or raise "
                    "sampling.rate_hz"
                )
        return self

    @property
    def digest(self) -> str:
        """SHA-256 of the scenario's canonical JSON form: equal for equal scenarios, whatever
        the file's layout and comments."""
        canonical = json.dumps(self.model_dump(mode="json"), sort_keys=True)
        return hashlib.sha256(canonical.encode()).hexdigest()

    def with_overrides(
        self,
        *,
        level: Level | None = None,
        duration_s: float | None = None,
        rate_hz: float | None = None,
        decimation: int | None = None,
    ) -> Scenario:
        """A copy with the given values replaced and validated again (the command's options)."""
        data = self.model_dump(by_alias=True)
        if decimation is not None:
            data["outputs"]["decimation"] = decimation
        if level is not None:
            data["compensation"]["level"] = level
        if duration_s is not None:
            data["sampling"]["duration_s"] = duration_s
        if rate_hz is not None:
            data["sampling"]["rate_hz"] = rate_hz
        return _validated(data, f"scenario {self.name!r} with command-line overrides")


def _allowed_keys(location: tuple[int | str, ...], form: str | None = None) -> list[str]:
    """The keys the schema allows in the table that holds the key at ``location`` (``form``:
    the tag of the ``[initial]`` form pydantic chose, if the key is in that table)."""
    model: type[BaseModel] = Scenario
    for part in location[:-1]:
        field = model.model_fields.get(str(part))
        if field is None:
            field = next(
                (f for f in model.model_fields.values() if f.alias == part),
                None,
            )
        annotation = field.annotation if field is not None else None
        # An optional section (``X | None``) lists the keys of X; a union of two forms
        # (``[initial]``) the keys of the form the table's keys chose.
        candidates = [annotation, *get_args(annotation)]
        for candidate in list(candidates):
            candidates.extend(get_args(candidate))  # the members of Annotated[...] tags
        sections = [c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)]
        if not sections:
            return []
        model = sections[0]
        if part == "initial" and form is not None:
            model = GeodeticInitial if form == "initial[geodetic]" else InitialState
    return sorted(field.alias or name for name, field in model.model_fields.items())


RENAMED_KEYS: dict[tuple[str, ...], str] = {
    ("initial", "position_l_m"): "r_l_m",
    ("truth", "waypoints", "position_i_m"): "r_i_m",
}
"""Keys renamed when positions became ``r_<frame>_m`` (old key path without list indices → new
key): a file that still spells the old key is refused with a message that names the new one."""


def _key_location(error: Any) -> tuple[int | str, ...]:
    """The key path of a pydantic error without the validator tags pydantic adds inside it
    (``literal['static',…]``, ``function-after[…]``): the path the TOML file spells."""
    return tuple(part for part in error["loc"] if not (isinstance(part, str) and "[" in part))


def _describe(error: Any) -> str:
    location = _key_location(error)
    path = ".".join(str(part) for part in location)
    kind = error["type"]
    if kind == "extra_forbidden":
        renamed = RENAMED_KEYS.get(tuple(str(p) for p in location if not isinstance(p, int)))
        if renamed is not None:
            new_path = ".".join([*path.split(".")[:-1], renamed])
            return f"{path}: renamed to {new_path} (positions are r_<frame>_m)"
        form = next(
            (p for p in error["loc"] if isinstance(p, str) and p.startswith("initial[")), None
        )
        allowed = ", ".join(_allowed_keys(location, form)) or "none"
        return f"{path}: unknown key (value {error['input']!r}); allowed keys here: {allowed}"
    if kind == "missing":
        return f"{path}: required key is missing"
    message = str(error["msg"]).removeprefix("Value error, ")
    if not location:
        return message
    if message.startswith(f"{path}.") or message.startswith(f"{path} "):
        return message  # a table's check that names the key itself
    if isinstance(error["input"], dict) and error["input"]:
        return f"{path}: {message}"  # a whole table: its key path says which
    return f"{path} = {error['input']!r}: {message}"


def _problems(errors: list[Any]) -> str:
    """The errors as one line; the branches of one key's union (the kinds of ``truth.kind``)
    merged into one "should be A or B"."""
    lines: list[str] = []
    last_location: tuple[int | str, ...] | None = None
    for error in errors:
        line = _describe(error)
        location = _key_location(error)
        allowed = line.partition(": Input should be ")[2]
        if lines and location == last_location and allowed and ": Input should be " in lines[-1]:
            lines[-1] = f"{lines[-1]} or {allowed}"
        else:
            lines.append(line)
        last_location = location
    return "; ".join(lines)


def _validated(data: Any, source: str) -> Scenario:
    try:
        return Scenario.model_validate(data)
    except ValidationError as error:
        raise ScenarioError(
            f"{source} is not a valid scenario: {_problems(error.errors())}"
        ) from None


def parse_scenario(text: str, source: str = "scenario") -> Scenario:
    """The scenario in the TOML ``text``; ``source`` names it in error messages."""
    try:
        data = tomllib.loads(text.removeprefix("\ufeff"))  # a UTF-8 byte-order mark is allowed
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{source} is not valid TOML: {error}") from None
    return _validated(data, source)


def _builtin_directory() -> Any:
    return resources.files("strapdown").joinpath("scenarios")


def builtin_scenarios() -> list[str]:
    """Names of the scenarios shipped with the package."""
    return sorted(
        entry.name.removesuffix(".toml")
        for entry in _builtin_directory().iterdir()
        if entry.name.endswith(".toml")
    )


def builtin_text(name: str) -> str:
    """The TOML text of the built-in scenario ``name``, comments included."""
    names = builtin_scenarios()
    if name not in names:
        raise ScenarioError(f"no built-in scenario {name!r}; the built-in scenarios are {names}")
    text: str = _builtin_directory().joinpath(f"{name}.toml").read_text(encoding="utf-8")
    return text


def load_scenario(name_or_path: str | Path) -> Scenario:
    """The built-in scenario called ``name_or_path`` or the scenario in that TOML file.

    A name without a path separator or ``.toml`` suffix is looked up among
    :func:`builtin_scenarios`; anything else is read as a file.
    """
    text_name = str(name_or_path)
    is_path = isinstance(name_or_path, Path) or text_name.endswith(".toml") or "/" in text_name
    if not is_path:
        return parse_scenario(builtin_text(text_name), f"built-in scenario {text_name!r}")
    path = Path(name_or_path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        reason = error.strerror if isinstance(error, OSError) and error.strerror else error
        raise ScenarioError(f"cannot read scenario file {str(path)!r}: {reason}") from None
    return parse_scenario(text, f"scenario file {str(path)!r}")

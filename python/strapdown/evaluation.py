"""Evaluation: how well the navigation computer navigates a known motion at each compensation
level (issue 6; spec sections 3, 4, 5 and 8).

The chain: a truth trajectory (:func:`strapdown.truth.sample`) → the deflection angles the
instruments show at their true physics (:func:`strapdown.sensors.deflection_angles`, with optional
misalignment) → optional pick-off errors (:mod:`strapdown.instruments`, seeded) → the navigation
computer (:func:`strapdown.navigation.process_angles`) at a compensation level, with its own,
possibly erroneous, description of the sensor block → errors against the truth at the navigation
output's time stamps.

Errors (navigation minus truth):

- ``attitude_error_rad`` (time, axis): the rotation vector of C_true C_navᵀ, body axes, rad —
  the small turn that takes the computed body axes to the true ones;
- ``velocity_error_m_s`` (time, axis): v_nav − v_true, I axes, m/s;
- ``position_error_m`` (time, axis): r_nav − r_true, I axes, m;
- their Euclidean norms ``attitude_error_norm_rad``, ``velocity_error_norm_m_s``,
  ``position_error_norm_m`` (time).

The navigation starts from the truth's state at the first sample (Euler angles, position in I,
velocity in I), with the same launch site, Earth model and Earth-rotation setting as the truth, so
every error is the navigation's own.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple, TypedDict, Unpack

import numpy as np
import numpy.typing as npt
import xarray as xr

from strapdown import earth, instruments, sensors, truth
from strapdown._validation import FloatArray, finite_scalar
from strapdown.earth import GravityModelName
from strapdown.errors import InvalidInputError, PendulumStabilityWarning
from strapdown.flags import Flag, split
from strapdown.navigation import AttitudeMethod, NavigationConfig, VerticalAiding, process_angles
from strapdown.sensors import LEVELS, CompensationLevel, SensorBlock

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

__all__ = [
    "ERROR_VARIABLES",
    "LEVELS",
    "InstrumentErrors",
    "LevelComparison",
    "LevelErrors",
    "Readings",
    "RunKeywords",
    "compare_levels",
    "errors_against_truth",
    "evaluate",
    "navigate_readings",
    "sample_truth",
    "sensor_readings",
]


ERROR_VARIABLES: dict[str, tuple[str, str, str]] = {
    "attitude_error_rad": ("rad", "B", "rotation vector of C_true C_nav^T"),
    "velocity_error_m_s": ("m s-1", "I", "v_nav - v_true"),
    "position_error_m": ("m", "I", "r_nav - r_true"),
    "attitude_error_norm_rad": ("rad", "", "|attitude_error_rad|"),
    "velocity_error_norm_m_s": ("m s-1", "", "|velocity_error_m_s|"),
    "position_error_norm_m": ("m", "", "|position_error_m|"),
}
"""The error variables: name → (units, frame, long name)."""

_TIME_TOLERANCE_S = 1e-9


@dataclass(frozen=True)
class InstrumentErrors:
    """What makes the real sensor block differ from the ideal one; every part off by default.

    ``pickoff``: :class:`~strapdown.instruments.PickoffErrors` by instrument (``"G1"`` … ``"A3"``)
    — noise, bias, scale factor and quantization of the angle reading. ``misalignment_rad``: the
    rotation vector (3,), rad, body axes, of each misaligned instrument's axes.
    ``parameter_errors``: relative errors of the navigation computer's sensor-block parameters
    against the instruments' true ones, keys as :func:`strapdown.instruments.with_parameter_errors`
    (``"gyros.angular_momentum_kg_m2_s"``, ``"accelerometers.2.spring_rate_n_m_rad"``).
    ``seed``: seed of the pick-off noise streams.
    """

    pickoff: Mapping[str, instruments.PickoffErrors] = field(default_factory=dict)
    misalignment_rad: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    parameter_errors: Mapping[str, Any] = field(default_factory=dict)
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("pickoff", "misalignment_rad", "parameter_errors"):
            if not isinstance(getattr(self, name), Mapping):
                raise InvalidInputError(
                    f"{name} must be a mapping by instrument or parameter, got "
                    f"{getattr(self, name)!r}"
                )
        # Seeds are checked here, not at the first noisy run, so a bad one fails early.
        instruments.instrument_streams(self.seed)

    def description(self) -> str:
        """The errors as JSON (for Dataset attributes and file metadata)."""
        return json.dumps(
            {
                "pickoff": {name: asdict(error) for name, error in self.pickoff.items()},
                "misalignment_rad": {k: list(v) for k, v in self.misalignment_rad.items()},
                "parameter_errors": dict(self.parameter_errors),
                "seed": self.seed,
            },
            sort_keys=True,
        )


NO_ERRORS = InstrumentErrors()


class Readings(NamedTuple):
    """The sensor block's output: ``beta_rad``, ``phi_rad`` (N, 3), rad, by body axis, as read
    (with the instrument errors), and ``flags`` (N,) uint32 of the forward model (saturation,
    friction)."""

    beta_rad: FloatArray
    phi_rad: FloatArray
    flags: npt.NDArray[np.uint32]


def sample_truth(
    kind_or_trajectory: truth.TrajectoryKind | truth.Waypoints | truth.Replay,
    *,
    rate_hz: float,
    duration_s: float | None = None,
    launch_site: earth.Site = earth.KHARKIV,
    ellipsoid: str = "krasovsky_triaxial",  # a preset name: the navigation reads it back
    gravity_model: GravityModelName = "maccullagh",
    earth_rotation: bool = False,
    gravity_file: str | None = None,
    gravity_degree: int | None = None,
    parameters: Mapping[str, float] | None = None,
) -> xr.Dataset:
    """The truth at ``rate_hz`` samples per second from t = 0 to ``duration_s`` (s) inclusive.

    ``duration_s`` defaults to the kind's :data:`strapdown.truth.DEFAULT_DURATION_S` (for
    waypoints: their last knot). A replay is used at its own times (they must be evenly spaced,
    at ``rate_hz``), cut at ``duration_s``, as flown over the site and Earth given here.
    ``parameters`` are the kind's (units in the keys). Returns the Dataset of
    :func:`strapdown.truth.sample`, with attribute ``rate_hz``.
    """
    rate_hz = finite_scalar(rate_hz, "rate_hz")
    if not rate_hz > 0.0:
        raise InvalidInputError(f"rate_hz must be > 0 Hz, got {rate_hz} Hz")
    site: dict[str, Any] = {
        "launch_site": launch_site,
        "ellipsoid": ellipsoid,
        "gravity_model": gravity_model,
        "earth_rotation": earth_rotation,
        "gravity_file": gravity_file,
        "gravity_degree": gravity_degree,
    }
    if isinstance(kind_or_trajectory, truth.Replay):
        dataset = truth.sample(kind_or_trajectory)
        if duration_s is not None:
            limit_s = finite_scalar(duration_s, "duration_s") + _TIME_TOLERANCE_S
            dataset = dataset.isel(time=dataset["t_s"].to_numpy() <= limit_s)
        # The file holds the motion only; the site and Earth it was flown over are the caller's.
        return dataset.assign_attrs(
            rate_hz=rate_hz,
            **earth._launch_site(launch_site).attributes(),
            ellipsoid=ellipsoid,
            gravity_model=gravity_model,
            earth_rate_rad_s=earth.EARTH_RATE_RAD_S if earth_rotation else 0.0,
            **earth.gravity_file_attributes(
                *earth.check_gravity_choice(gravity_model, gravity_file, gravity_degree)
            ),
        )
    if duration_s is None:
        if isinstance(kind_or_trajectory, truth.Waypoints):
            duration_s = float(kind_or_trajectory.t_s[-1])
        elif isinstance(kind_or_trajectory, str) and kind_or_trajectory in truth.PARAMETERS:
            duration_s = truth.DEFAULT_DURATION_S[kind_or_trajectory]
    duration_s = finite_scalar(duration_s, "duration_s")
    count = math.floor(duration_s * rate_hz + 1e-9)
    if count < 2:
        raise InvalidInputError(
            f"duration_s = {duration_s} s at rate_hz = {rate_hz} Hz gives {count + 1} samples; "
            "at least 3 are needed"
        )
    t_s = np.arange(count + 1, dtype=np.float64) / rate_hz
    keywords: dict[str, Any] = {**site, **dict(parameters or {})}
    dataset = truth.sample(kind_or_trajectory, t_s, **keywords)
    return dataset.assign_attrs(rate_hz=rate_hz)


def _block(block: SensorBlock | None, name: str) -> SensorBlock:
    if block is None:
        return SensorBlock.paper()
    if not isinstance(block, SensorBlock):
        raise InvalidInputError(f"{name} must be a strapdown.sensors.SensorBlock, got {block!r}")
    return block


_INSTRUMENT_OF_HINGE = (1, 2, 0)
"""The accelerometer (index into ``SensorBlock.accelerometers``: A1, A2, A3) whose hinge is body
axis X, Y, Z (spec section 2: A1, A2, A3 have hinge axes Z, X, Y)."""

STABILITY_MARGIN = 0.1
"""A truth whose pendulum stiffness k_eff/k_Y (at φ = 0) drops below this warns."""


def pendulum_stiffness_ratio(
    omega_b_rad_s: FloatArray, w_b_m_s2: FloatArray, phi_rad: FloatArray, block: SensorBlock
) -> FloatArray:
    """Each pendulum's effective stiffness over its spring, k_eff/k_Y, shape (N, 3), columns by
    hinge axis X, Y, Z: ``k_eff = k_Y + m L (W_i sin φ − W_j cos φ) − D[(ω_j² − ω_i²) cos 2φ −
    2 ω_i ω_j sin 2φ]`` (spec section 3), i the input axis and j the third (arm) axis of hinge k,
    from body rates ω (N, 3) in rad/s, specific force W (N, 3) in m/s² and the angles φ (N, 3) in
    rad. A ratio ≤ 0 means the pendulum's equilibrium is unstable."""
    ratio = np.empty_like(phi_rad)
    for k in range(3):
        a = block.accelerometers[_INSTRUMENT_OF_HINGE[k]]
        i, j = (k + 1) % 3, (k + 2) % 3
        phi = phi_rad[:, k]
        w_i, w_j = w_b_m_s2[:, i], w_b_m_s2[:, j]
        o_i, o_j = omega_b_rad_s[:, i], omega_b_rad_s[:, j]
        k_eff = (
            a.spring_rate_n_m_rad
            + a.mass_kg * a.arm_m * (w_i * np.sin(phi) - w_j * np.cos(phi))
            - a.d_kg_m2 * ((o_j**2 - o_i**2) * np.cos(2 * phi) - 2 * o_i * o_j * np.sin(2 * phi))
        )
        ratio[:, k] = k_eff / a.spring_rate_n_m_rad
    return ratio


def unstable_pendulum_flags(
    omega_b_rad_s: FloatArray, w_b_m_s2: FloatArray, phi_rad: FloatArray, block: SensorBlock
) -> npt.NDArray[np.uint32]:
    """``Flag.UNSTABLE_PENDULUM`` on the samples where a pendulum's effective stiffness
    (:func:`pendulum_stiffness_ratio`, at its actual angle ``phi_rad``) is gone, else 0."""
    stiffness = pendulum_stiffness_ratio(omega_b_rad_s, w_b_m_s2, phi_rad, block)
    return np.where((stiffness <= 0.0).any(axis=1), Flag.UNSTABLE_PENDULUM, 0).astype(np.uint32)


class PendulumStabilityWatch:
    """Follows a truth, chunk by chunk (:meth:`update`), and warns (:meth:`warn`,
    :class:`~strapdown.errors.PendulumStabilityWarning`, one line per accelerometer) when it
    brings a pendulum within :data:`STABILITY_MARGIN` of its static stability limit, judged at
    φ = 0: k_eff/k_Y = 1 − (m L W_j + D(ω_j² − ω_i²))/k_Y."""

    def __init__(self, block: SensorBlock) -> None:
        self._block = block
        # Per hinge axis: (lowest ratio, its time, the arm-axis W there), and the first time low.
        self._worst: list[tuple[float, float, float] | None] = [None, None, None]
        self._first_low_t_s: list[float | None] = [None, None, None]

    def update(self, t_s: FloatArray, omega_b_rad_s: FloatArray, w_b_m_s2: FloatArray) -> None:
        """Takes the truth samples at ``t_s`` (s) with body rates (N, 3) and specific force
        (N, 3)."""
        if t_s.size == 0:
            return
        ratio = pendulum_stiffness_ratio(
            omega_b_rad_s, w_b_m_s2, np.zeros_like(w_b_m_s2), self._block
        )
        for k in range(3):
            low = ratio[:, k] < STABILITY_MARGIN
            if not low.any():
                continue
            if self._first_low_t_s[k] is None:
                self._first_low_t_s[k] = float(t_s[np.argmax(low)])
            worst = int(np.argmin(ratio[:, k]))
            known = self._worst[k]
            if known is None or ratio[worst, k] < known[0]:
                self._worst[k] = (
                    float(ratio[worst, k]),
                    float(t_s[worst]),
                    float(w_b_m_s2[worst, (k + 2) % 3]),
                )

    def warn(self, stacklevel: int = 2) -> None:
        """One warning per accelerometer that came near its limit."""
        for k in range(3):
            worst, first_low_t_s = self._worst[k], self._first_low_t_s[k]
            if worst is None or first_low_t_s is None:
                continue
            ratio, t_s, w_arm = worst
            a = self._block.accelerometers[_INSTRUMENT_OF_HINGE[k]]
            limit = a.spring_rate_n_m_rad / (a.mass_kg * a.arm_m)
            arm = "XYZ"[(k + 2) % 3]
            warnings.warn(
                f"accelerometer A{_INSTRUMENT_OF_HINGE[k] + 1} (hinge axis {'XYZ'[k]}): the "
                f"specific force along its arm axis {arm} reaches {w_arm:.4g} m/s² at "
                f"t = {t_s:.6g} s, against its static stability limit k_Y/(m L) = "
                f"{limit:.4g} m/s²; its stiffness is {100 * ratio:.3g}% of k_Y there, and "
                f"below {100 * STABILITY_MARGIN:.0f}% from t = {first_low_t_s:.6g} s "
                "(docs/model.md section 3, static stability)",
                PendulumStabilityWarning,
                stacklevel=stacklevel + 1,
            )


def warn_near_pendulum_instability(truth_dataset: xr.Dataset, block: SensorBlock) -> None:
    """Warns as :class:`PendulumStabilityWatch` does over the whole of ``truth_dataset``."""
    watch = PendulumStabilityWatch(block)
    watch.update(
        truth_dataset["t_s"].to_numpy(),
        truth_dataset["omega_b_rad_s"].to_numpy(),
        truth_dataset["w_b_m_s2"].to_numpy(),
    )
    watch.warn(stacklevel=3)


def sensor_readings(
    truth_dataset: xr.Dataset,
    *,
    true_block: SensorBlock | None = None,
    errors: InstrumentErrors = NO_ERRORS,
    physics: CompensationLevel = "full",
    max_step_s: float = sensors.DEFAULT_MAX_STEP_S,
) -> Readings:
    """The angles the instruments ``true_block`` (default: the paper's) read along the truth:
    the forward model ``physics`` (default ``"full"``) on the truth's ω_b, ω̇_b, W_b, each
    misaligned instrument on its own turned inputs, then the pick-off errors drawn from
    ``errors.seed``."""
    block = _block(true_block, "true_block")
    # One forward run, each misaligned instrument on its own turned inputs.
    angles = sensors.deflection_angles(
        truth_dataset["t_s"].to_numpy(),
        truth_dataset["omega_b_rad_s"].to_numpy(),
        truth_dataset["omega_dot_b_rad_s2"].to_numpy(),
        truth_dataset["w_b_m_s2"].to_numpy(),
        block,
        physics,
        max_step_s,
        misalignment_rad=errors.misalignment_rad,
    )
    flags = angles.flags | unstable_pendulum_flags(
        truth_dataset["omega_b_rad_s"].to_numpy(),
        truth_dataset["w_b_m_s2"].to_numpy(),
        angles.phi_rad,
        block,
    )
    beta_rad, phi_rad = instruments.apply_pickoff_errors(
        angles.beta_rad, angles.phi_rad, errors.pickoff, errors.seed
    )
    return Readings(beta_rad, phi_rad, flags)


def navigate_readings(
    truth_dataset: xr.Dataset,
    readings: Readings,
    *,
    level: CompensationLevel,
    block: SensorBlock,
    decimation: int = 1,
    attitude_method: AttitudeMethod = "rotation-vector",
    vertical_aiding: VerticalAiding | None = None,
) -> xr.Dataset:
    """The navigation computer on ``readings`` at ``level`` with its sensor-block description
    ``block``, started from the truth's first state and configured like the truth (launch site,
    ellipsoid, gravity model, Earth rotation, from ``truth_dataset``'s attributes), with
    ``vertical_aiding`` (None: the vertical channel unaided)."""
    return process_angles(
        truth_dataset["t_s"].to_numpy(),
        readings.beta_rad,
        readings.phi_rad,
        block,
        level=level,
        config=truth_navigation_config(truth_dataset, decimation, attitude_method, vertical_aiding),
    )


def truth_navigation_config(
    truth_dataset: xr.Dataset,
    decimation: int = 1,
    attitude_method: AttitudeMethod = "rotation-vector",
    vertical_aiding: VerticalAiding | None = None,
) -> NavigationConfig:
    """The navigation configuration of a run measured against ``truth_dataset``: started from
    the truth's first state (Euler angles, position, velocity in I) over the truth's launch
    site, ellipsoid, gravity model and Earth rotation (its attributes), with
    ``vertical_aiding`` (None: the vertical channel unaided)."""
    first = truth_dataset.isel(time=0)
    attrs = truth_dataset.attrs
    return NavigationConfig(
        launch_site=earth.site_from_attributes(attrs),
        ellipsoid=attrs["ellipsoid"],
        gravity_model=attrs["gravity_model"],
        gravity_file=attrs.get("gravity_file"),
        gravity_degree=attrs.get("gravity_degree"),
        earth_rotation=attrs["earth_rate_rad_s"] != 0.0,
        initial_euler_rad=(
            float(first["yaw_rad"]),
            float(first["pitch_rad"]),
            float(first["roll_rad"]),
        ),
        initial_r_l_m=tuple(first["r_i_m"].to_numpy().tolist()),
        initial_velocity_i_m_s=tuple(first["v_i_m_s"].to_numpy().tolist()),
        decimation=decimation,
        attitude_method=attitude_method,
        vertical_aiding=vertical_aiding,
    )


def _truth_at(truth_dataset: xr.Dataset, t_s: FloatArray) -> xr.Dataset:
    """The truth's samples at the times ``t_s``; each must be one of the truth's times (a time
    that is not means the navigation output is out of step: the replay refuses it by name)."""
    return truth.sample(truth.Replay(truth_dataset, "truth"), t_s)


def _scalar_first_to_rotation(q: FloatArray) -> Rotation:
    # Imported here: scipy.spatial costs every command its import, and only errors need it.
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(q[:, [1, 2, 3, 0]])


def errors_against_truth(navigation: xr.Dataset, truth_dataset: xr.Dataset) -> xr.Dataset:
    """The errors of ``navigation`` against ``truth_dataset`` at the navigation's time stamps
    (``t_s``; each must be a truth time): the variables of :data:`ERROR_VARIABLES`."""
    t_s = navigation["t_s"].to_numpy()
    matched = _truth_at(truth_dataset, t_s)
    turn = (
        _scalar_first_to_rotation(matched["q_ib"].to_numpy())
        * _scalar_first_to_rotation(navigation["q_ib"].to_numpy()).inv()
    )
    values = {
        "attitude_error_rad": turn.as_rotvec(),
        "velocity_error_m_s": navigation["v_i_m_s"].to_numpy() - matched["v_i_m_s"].to_numpy(),
        "position_error_m": navigation["r_i_m"].to_numpy() - matched["r_i_m"].to_numpy(),
    }
    for name in list(values):
        norm_name = name.replace("_error_", "_error_norm_")
        values[norm_name] = np.linalg.norm(values[name], axis=1)
    data = {
        name: (("time", "axis") if array.ndim == 2 else ("time",), array)
        for name, array in values.items()
    }
    dataset = xr.Dataset(
        data, coords={"t_s": ("time", t_s, {"units": "s"}), "axis": ["x", "y", "z"]}
    )
    for name, (units, frame, long_name) in ERROR_VARIABLES.items():
        dataset[name].attrs.update(units=units, frame=frame, long_name=long_name)
    return dataset


def _combined(
    navigation: xr.Dataset,
    truth_dataset: xr.Dataset,
    readings: Readings,
    errors: InstrumentErrors,
) -> xr.Dataset:
    t_s = navigation["t_s"].to_numpy()
    matched = _truth_at(truth_dataset, t_s)
    truth_variables = matched.drop_vars("t_s").rename(
        {str(name): f"true_{name}" for name in matched.data_vars}
    )
    sensor_index = np.searchsorted(truth_dataset["t_s"].to_numpy(), t_s - _TIME_TOLERANCE_S)
    combined = xr.merge(
        [navigation, truth_variables.assign_coords(t_s=navigation["t_s"])],
        compat="override",
        combine_attrs="override",
    )
    sensor_flags, sensor_instrument_flags = split(readings.flags[sensor_index])
    combined["sensor_flags"] = xr.DataArray(
        sensor_flags,
        dims="time",
        attrs={"units": "1", "frame": "", "long_name": "flags of the forward sensor model"},
    )
    combined["sensor_instrument_flags"] = xr.DataArray(
        sensor_instrument_flags,
        dims="time",
        attrs={
            "units": "1",
            "frame": "",
            "long_name": "per-instrument flags of the forward sensor model",
        },
    )
    for name, angles, what in (
        ("beta_rad", readings.beta_rad, "gyro deflection angles read"),
        ("phi_rad", readings.phi_rad, "accelerometer deflection angles read"),
    ):
        combined[name] = xr.DataArray(
            angles[sensor_index],
            dims=("time", "axis"),
            attrs={"units": "rad", "frame": "B", "long_name": what},
        )
    combined = combined.merge(errors_against_truth(navigation, truth_dataset))
    combined.attrs.update(
        trajectory=truth_dataset.attrs.get("trajectory", ""),
        trajectory_parameters=truth_dataset.attrs.get("parameters", "{}"),
        rate_hz=truth_dataset.attrs.get("rate_hz", float("nan")),
        instrument_errors=errors.description(),
    )
    return combined


class RunKeywords(TypedDict, total=False):
    """The optional keywords of :func:`compare_levels`, which :func:`evaluate` passes on
    unchanged (typed, so that mypy checks them at the call)."""

    duration_s: float | None
    block: SensorBlock | None
    true_block: SensorBlock | None
    errors: InstrumentErrors
    decimation: int
    attitude_method: AttitudeMethod
    max_step_s: float
    launch_site: earth.Site
    ellipsoid: str
    gravity_model: GravityModelName
    earth_rotation: bool
    gravity_file: str | None
    gravity_degree: int | None
    parameters: Mapping[str, float] | None


def evaluate(
    kind_or_trajectory: truth.TrajectoryKind | truth.Waypoints | truth.Replay,
    *,
    level: CompensationLevel,
    rate_hz: float,
    **keywords: Unpack[RunKeywords],
) -> xr.Dataset:
    """Flies a truth trajectory through the sensors and the navigation computer at ``level``
    (``"naive"``, ``"paper"`` or ``"full"``) sampled at ``rate_hz``; the other keywords
    (:class:`RunKeywords`) are those of :func:`compare_levels`.

    Returns
    -------
    xarray.Dataset
        On the navigation output's time grid: the navigation's variables, the truth's as
        ``true_<name>``, the readings ``beta_rad``, ``phi_rad`` (time, axis; rad, body axes),
        ``sensor_flags`` and ``sensor_instrument_flags`` (the forward model's, split as
        :func:`strapdown.flags.split`) and the errors of :data:`ERROR_VARIABLES`.
    """
    return compare_levels(kind_or_trajectory, rate_hz=rate_hz, levels=(level,), **keywords).runs[
        level
    ]


_SUMMARY_FIELDS = (
    ("attitude", "attitude_error_norm_rad", "rad"),
    ("velocity", "velocity_error_norm_m_s", "m_s"),
    ("position", "position_error_norm_m", "m"),
)


class LevelErrors(NamedTuple):
    """Final and largest error norms of one run: attitude (rad), velocity (m/s), position (m)."""

    level: str
    final_attitude_error_rad: float
    max_attitude_error_rad: float
    final_velocity_error_m_s: float
    max_velocity_error_m_s: float
    final_position_error_m: float
    max_position_error_m: float

    @classmethod
    def of(cls, level: str, run: xr.Dataset) -> LevelErrors:
        """The summary of the evaluated ``run``."""
        values: list[float] = []
        for _, name, _ in _SUMMARY_FIELDS:
            norms = run[name].to_numpy()
            values += [float(norms[-1]), float(np.max(norms))]
        return cls(level, *values)


def _ratio(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator > 0.0 else math.inf


@dataclass(frozen=True)
class LevelComparison:
    """The one shape of "the levels compared": the runs of one input at several compensation
    levels (``runs``: level → result Dataset, in the order run) and, when the runs were measured
    against a truth, their summaries (``levels``: one :class:`LevelErrors` per level; empty
    otherwise). :meth:`stacked` gives the runs as one Dataset along a dimension ``level``."""

    runs: dict[str, xr.Dataset]
    levels: tuple[LevelErrors, ...] = ()

    def stacked(self, shared: tuple[str, ...] = ("beta_rad", "phi_rad")) -> xr.Dataset:
        """The runs stacked along a new first dimension ``level`` (coordinate: the level
        names); the variables ``shared`` (equal for every level, e.g. the sensor angles every
        run was fed) appear once, from the first run."""
        names = list(self.runs)
        first = self.runs[names[0]]
        common = [name for name in shared if name in first]
        stacked = xr.concat(
            [run.drop_vars(common) for run in self.runs.values()],
            dim="level",
            data_vars="all",
            coords="minimal",
            compat="equals",
            combine_attrs="drop_conflicts",
        )
        return stacked.assign_coords(level=names).assign(first[common])

    @property
    def header(self) -> tuple[str, ...]:
        """The column names of :meth:`table`."""
        return LevelErrors._fields

    def ratio(self, numerator: str, denominator: str) -> LevelErrors:
        """Each error of level ``numerator`` divided by that of ``denominator`` (inf where the
        denominator is 0), labelled ``"numerator/denominator"``."""
        by_level = {row.level: row for row in self.levels}
        for name in (numerator, denominator):
            if name not in by_level:
                raise InvalidInputError(f"level {name!r} was not run; run: {sorted(by_level)}")
        top, bottom = by_level[numerator], by_level[denominator]
        return LevelErrors(
            f"{numerator}/{denominator}",
            *(_ratio(a, b) for a, b in zip(top[1:], bottom[1:], strict=True)),
        )

    def table(self) -> list[LevelErrors]:
        """One row per level, then the ratios naive/paper and naive/full (those whose levels
        were run)."""
        run = {row.level for row in self.levels}
        ratios = [
            self.ratio("naive", other)
            for other in ("paper", "full")
            if "naive" in run and other in run
        ]
        return [*self.levels, *ratios]


def compare_levels(
    kind_or_trajectory: truth.TrajectoryKind | truth.Waypoints | truth.Replay,
    *,
    rate_hz: float,
    levels: tuple[CompensationLevel, ...] = LEVELS,
    duration_s: float | None = None,
    block: SensorBlock | None = None,
    true_block: SensorBlock | None = None,
    errors: InstrumentErrors = NO_ERRORS,
    decimation: int = 1,
    attitude_method: AttitudeMethod = "rotation-vector",
    max_step_s: float = sensors.DEFAULT_MAX_STEP_S,
    launch_site: earth.Site = earth.KHARKIV,
    ellipsoid: str = "krasovsky_triaxial",
    gravity_model: GravityModelName = "maccullagh",
    earth_rotation: bool = False,
    gravity_file: str | None = None,
    gravity_degree: int | None = None,
    parameters: Mapping[str, float] | None = None,
) -> LevelComparison:
    """Evaluates one truth at each of ``levels`` (default all three) from the same sensor
    readings (one forward run, one noise draw).

    Parameters
    ----------
    kind_or_trajectory
        A built-in truth kind (``"static"``, ``"coning"``, ``"launch"``, ``"manoeuvre"``), a
        :class:`~strapdown.truth.Waypoints` or a :class:`~strapdown.truth.Replay`.
    rate_hz, duration_s
        Sampling rate (Hz) and span (s) of the sensor samples (see :func:`sample_truth`).
    levels
        The compensation levels to run, each on the same readings.
    block
        The navigation computer's description of the sensor block (default: ``true_block``),
        with ``errors.parameter_errors`` applied on top.
    true_block
        The instruments' true physics (default: :meth:`SensorBlock.paper`).
    errors
        Instrument errors (:class:`InstrumentErrors`; default none).
    decimation, attitude_method
        As for :func:`strapdown.navigation.process_angles`.
    max_step_s
        Largest sub-step of the forward model (s).
    launch_site, ellipsoid, gravity_model, earth_rotation, parameters
        The launch site, the ellipsoid (a preset name), the gravity model, whether the Earth
        rotates and the kind's parameters, as for :func:`sample_truth`.

    Returns
    -------
    LevelComparison
        ``runs`` (level → Dataset as :func:`evaluate` returns) and their summaries.
    """
    from strapdown.pipeline import RunPlan, run_plan

    plan = RunPlan.of_truth(
        kind_or_trajectory,
        rate_hz=rate_hz,
        duration_s=duration_s,
        levels=levels,
        block=block,
        true_block=true_block,
        errors=errors,
        decimation=decimation,
        attitude_method=attitude_method,
        max_step_s=max_step_s,
        launch_site=launch_site,
        ellipsoid=ellipsoid,
        gravity_model=gravity_model,
        earth_rotation=earth_rotation,
        gravity_file=gravity_file,
        gravity_degree=gravity_degree,
        parameters=parameters,
    )
    return run_plan(plan)

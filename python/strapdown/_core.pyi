"""Type stub of the compiled core, ``strapdown._core`` (crates/strapdown-py).

Parameter sets cross as objects read by attribute name (no positional tuples): the protocols
below say which attributes. The instruments' fields are not listed here: the binding reads them
through the core's tables ``GYRO_PARAMETERS`` and ``ACCELEROMETER_PARAMETERS``.
"""

import os
from collections.abc import Sequence
from typing import Any, Protocol, final

import numpy as np
import numpy.typing as npt

_F = npt.NDArray[np.float64]
_U32 = npt.NDArray[np.uint32]

class _Ellipsoid(Protocol):
    @property
    def a_m(self) -> float: ...
    @property
    def b_m(self) -> float: ...
    @property
    def c_m(self) -> float: ...
    @property
    def a_axis_longitude_rad(self) -> float: ...

class _LaunchSite(Protocol):
    @property
    def latitude_rad(self) -> float: ...
    @property
    def longitude_rad(self) -> float: ...
    @property
    def latitude_kind(self) -> str: ...

class _SensorBlock(Protocol):
    @property
    def gyros(self) -> Sequence[object]: ...
    @property
    def accelerometers(self) -> Sequence[object]: ...

class _NavigationConfig(Protocol):
    @property
    def launch_site(self) -> _LaunchSite: ...
    @property
    def ellipsoid(self) -> object: ...
    @property
    def gravity_model(self) -> str: ...
    @property
    def gravity_file(self) -> str | os.PathLike[str] | None: ...
    @property
    def gravity_degree(self) -> int | None: ...
    @property
    def earth_rotation(self) -> bool: ...
    @property
    def initial_euler_rad(self) -> tuple[float, float, float]: ...
    @property
    def initial_r_l_m(self) -> tuple[float, float, float]: ...
    @property
    def initial_velocity_i_m_s(self) -> tuple[float, float, float] | None: ...
    @property
    def attitude_method(self) -> str: ...
    @property
    def min_radius_m(self) -> float | None: ...

__version__: str

# Earth (crates/strapdown-py/src/earth.rs)
EARTH_RATE_RAD_S: float

def check_ellipsoid(ellipsoid: _Ellipsoid) -> None: ...
def gravity(
    r_p_m: _F,
    model: str,
    a_axis_longitude_rad: float,
    gravity_file: str | None = None,
    gravity_degree: int | None = None,
) -> _F: ...
def gravity_constants(
    model: str, gravity_file: str | None = None, gravity_degree: int | None = None
) -> tuple[float, float, float]: ...
def read_gravity_file(
    path: str, degree: int | None = None
) -> tuple[str, float, float, int, int, str]: ...
def planetocentric(r_p_m: _F, ellipsoid: _Ellipsoid) -> tuple[_F, _F, _F]: ...
def from_planetocentric(
    latitude_rad: _F, longitude_rad: _F, height_m: _F, ellipsoid: _Ellipsoid
) -> _F: ...
def geodetic(r_p_m: _F, ellipsoid: _Ellipsoid) -> tuple[_F, _F, _F]: ...
def from_geodetic(
    latitude_rad: _F, longitude_rad: _F, height_m: _F, ellipsoid: _Ellipsoid
) -> _F: ...
def surface_radius(latitude_rad: _F, longitude_rad: _F, ellipsoid: _Ellipsoid) -> _F: ...
def launch_site(site: _LaunchSite, ellipsoid: _Ellipsoid) -> tuple[_F, _F]: ...
def launch_to_planetocentric(r_l_m: _F, site: _LaunchSite, ellipsoid: _Ellipsoid) -> _F: ...
def planetocentric_to_launch(r_p_m: _F, site: _LaunchSite, ellipsoid: _Ellipsoid) -> _F: ...
def inertial_to_planetocentric(
    r_i_m: _F, t_s: _F, site: _LaunchSite, ellipsoid: _Ellipsoid, earth_rate_rad_s: float
) -> _F: ...
def planetocentric_to_inertial(
    r_p_m: _F, t_s: _F, site: _LaunchSite, ellipsoid: _Ellipsoid, earth_rate_rad_s: float
) -> _F: ...
def earth_relative_velocity(
    r_i_m: _F,
    v_i_m_s: _F,
    t_s: _F,
    site: _LaunchSite,
    ellipsoid: _Ellipsoid,
    earth_rate_rad_s: float,
) -> _F: ...
def ground_velocity(
    r_l_m: tuple[float, ...], site: _LaunchSite, ellipsoid: _Ellipsoid, earth_rate_rad_s: float
) -> _F: ...

# Sensors and compensation (crates/strapdown-py/src/sensors.rs)
GYRO_PARAMETERS: list[tuple[str, str, str, str]]
ACCELEROMETER_PARAMETERS: list[tuple[str, str, str, str]]
PAPER_DAMPING_RATIO: float
PAPER_GYRO_STOP_RAD: float
PAPER_ACCELEROMETER_STOP_RAD: float
DEFAULT_MAX_STEP_S: float
OUTPUT_AXIS: tuple[int, int, int]
INTERVAL_TOLERANCE: float
LEVELS: list[str]

def check_sensor_block(block: _SensorBlock) -> None: ...
def paper_sensor_block(
    damping_ratio: float,
) -> tuple[list[dict[str, float]], list[dict[str, float]]]: ...
def deflection_angles(
    t_s: _F,
    omega_b_rad_s: _F,
    omega_dot_b_rad_s2: _F,
    w_b_m_s2: _F,
    block: _SensorBlock,
    physics: str,
    max_step_s: float,
    start_at_rest: bool,
    turns: Sequence[Sequence[Sequence[float]] | None],
) -> tuple[_F, _F, npt.NDArray[np.bool_], _U32]: ...
def recover(
    t_s: _F, beta_rad: _F, phi_rad: _F, block: _SensorBlock, level: str
) -> tuple[_F, _F, _F, _U32]: ...
def latency_samples(level: str, sample_interval_s: float) -> int: ...
def sample_interval(t_s: _F) -> float: ...

# The forward model in chunks (crates/strapdown-py/src/forward_stream.rs)
@final
class ForwardModel:
    def __new__(
        cls,
        block: _SensorBlock,
        physics: str,
        max_step_s: float,
        start_at_rest: bool,
        turns: Sequence[Sequence[Sequence[float]] | None],
    ) -> ForwardModel: ...
    @property
    def next_sample(self) -> int: ...
    def feed(
        self, t_s: _F, omega_b_rad_s: _F, omega_dot_b_rad_s2: _F, w_b_m_s2: _F
    ) -> tuple[_F, _F, npt.NDArray[np.bool_], _U32]: ...
    def finish(self) -> tuple[_F, _F, npt.NDArray[np.bool_], _U32]: ...

# Navigation (crates/strapdown-py/src/navigation.rs)
_RunOutcome = tuple[int, BaseException | None]

OUTPUT_WIDTH: int
FLAGS: list[tuple[str, int]]
INSTRUMENT_FLAGS: list[tuple[str, int]]
INSTRUMENT_BITS: int
DEFAULT_LAUNCH_LATITUDE_RAD: float
DEFAULT_LAUNCH_LONGITUDE_RAD: float
DEFAULT_GRAVITY_MODEL: str
DEFAULT_ATTITUDE_METHOD: str

def output_fields() -> list[tuple[str, int, str, str, str]]: ...
def body_axes_matrix(name: str) -> list[list[float]]: ...
def c_frd_ned(heading_rad: float, pitch_rad: float, roll_rad: float) -> list[list[float]]: ...
def heading_pitch_roll(c_frd_ned: Any) -> tuple[float, float, float]: ...
def c_ecef_ned(latitude_rad: float, longitude_rad: float) -> list[list[float]]: ...

BODY_AXES: list[str]
BIAXIAL_ONLY_FIELDS: list[str]

@final
class Navigator:
    def __new__(
        cls,
        config: _NavigationConfig,
        decimation: int,
        angles: tuple[_SensorBlock | None, str, float] | None = None,
        increments: bool = False,
    ) -> Navigator: ...
    @property
    def latency_samples(self) -> int: ...
    @property
    def pending(self) -> bool: ...
    def output_capacity(self, samples: int) -> int: ...
    def feed(
        self,
        t_s: _F,
        first: _F,
        second: _F,
        rows: _F,
        flags: _U32,
        height_m: _F | None = None,
    ) -> _RunOutcome: ...
    def feed_columns(
        self,
        t_s: _F,
        first: list[_F],
        second: list[_F],
        factors: list[tuple[float, float]],
        rows: _F,
        flags: _U32,
        height_m: _F | None = None,
    ) -> _RunOutcome: ...
    def finish(self, rows: _F, flags: _U32) -> _RunOutcome: ...
    def final_row(self, rows: _F, flags: _U32) -> int: ...

def navigate_batch(
    config: _NavigationConfig,
    decimation: int,
    runs: list[tuple[_F, _F, _F]],
    outputs: list[tuple[_F, _U32]],
) -> list[_RunOutcome]: ...

# Monte Carlo (crates/strapdown-py/src/montecarlo.rs)
class _Pickoff(Protocol):
    @property
    def noise_std_rad(self) -> float: ...
    @property
    def bias_rad(self) -> float: ...
    @property
    def scale_factor_error(self) -> float: ...
    @property
    def quantization_rad(self) -> float: ...

class _BatchTruth(Protocol):
    @property
    def t_s(self) -> _F: ...
    @property
    def omega_b_rad_s(self) -> _F: ...
    @property
    def omega_dot_b_rad_s2(self) -> _F: ...
    @property
    def w_b_m_s2(self) -> _F: ...
    @property
    def ideal_beta_rad(self) -> _F: ...
    @property
    def ideal_phi_rad(self) -> _F: ...
    @property
    def output_t_s(self) -> _F: ...
    @property
    def q_ib(self) -> _F: ...
    @property
    def v_i_m_s(self) -> _F: ...
    @property
    def r_i_m(self) -> _F: ...
    @property
    def config(self) -> _NavigationConfig: ...
    @property
    def levels(self) -> Sequence[str]: ...
    @property
    def decimation(self) -> int: ...
    @property
    def max_step_s(self) -> float: ...

class _RunInputs(Protocol):
    @property
    def true_block(self) -> _SensorBlock | None: ...
    @property
    def turns(self) -> Sequence[Sequence[Sequence[float]] | None]: ...
    @property
    def pickoff(self) -> Sequence[_Pickoff]: ...
    @property
    def standard_normal(self) -> _F | None: ...
    @property
    def computer_block(self) -> _SensorBlock: ...

def evaluate_runs(
    truth: _BatchTruth, runs: Sequence[_RunInputs], threads: int
) -> list[dict[str, _F]]: ...

# Truth (crates/strapdown-py/src/truth.rs)
def truth_sample(
    kind: str,
    t_s: _F,
    parameters: dict[str, float],
    site: _LaunchSite,
    ellipsoid: _Ellipsoid,
    gravity_model: str,
    earth_rate_rad_s: float,
    waypoint_t_s: _F | None = None,
    waypoint_r_i_m: _F | None = None,
    waypoint_euler_rad: _F | None = None,
    gravity_file: str | None = None,
    gravity_degree: int | None = None,
) -> tuple[_F, _F, _F, _F, _F, _F, _F, _F, _U32]: ...
def quaternion_from_euler(euler_rad: _F) -> _F: ...
def csv_rows(numbers: _F, flags: _U32 | None = None) -> bytes: ...

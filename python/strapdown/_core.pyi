"""Type stub of the compiled core, ``strapdown._core`` (crates/strapdown-py)."""

from typing import final

import numpy as np
import numpy.typing as npt

_F = npt.NDArray[np.float64]
_Ellipsoid = tuple[float, float, float, float]

__version__: str

def check_ellipsoid(ellipsoid: _Ellipsoid) -> None: ...
def gravity(r_p_m: _F, model: str, a_axis_longitude_rad: float) -> _F: ...
def planetocentric(r_p_m: _F, ellipsoid: _Ellipsoid) -> tuple[_F, _F, _F]: ...
def from_planetocentric(
    latitude_rad: _F, longitude_rad: _F, height_m: _F, ellipsoid: _Ellipsoid
) -> _F: ...
def geodetic(r_p_m: _F, ellipsoid: _Ellipsoid) -> tuple[_F, _F, _F]: ...
def from_geodetic(
    latitude_rad: _F, longitude_rad: _F, height_m: _F, ellipsoid: _Ellipsoid
) -> _F: ...
def surface_radius(latitude_rad: _F, longitude_rad: _F, ellipsoid: _Ellipsoid) -> _F: ...
def launch_site(
    launch_latitude_rad: float, launch_longitude_rad: float, ellipsoid: _Ellipsoid
) -> tuple[_F, _F]: ...
def launch_to_planetocentric(
    x_l_m: _F, launch_latitude_rad: float, launch_longitude_rad: float, ellipsoid: _Ellipsoid
) -> _F: ...
def planetocentric_to_launch(
    r_p_m: _F, launch_latitude_rad: float, launch_longitude_rad: float, ellipsoid: _Ellipsoid
) -> _F: ...
def inertial_to_planetocentric(
    x_i_m: _F,
    t_s: _F,
    launch_latitude_rad: float,
    launch_longitude_rad: float,
    ellipsoid: _Ellipsoid,
    earth_rate_rad_s: float,
) -> _F: ...
def planetocentric_to_inertial(
    r_p_m: _F,
    t_s: _F,
    launch_latitude_rad: float,
    launch_longitude_rad: float,
    ellipsoid: _Ellipsoid,
    earth_rate_rad_s: float,
) -> _F: ...
def earth_relative_velocity(
    x_i_m: _F,
    v_i_m_s: _F,
    t_s: _F,
    launch_latitude_rad: float,
    launch_longitude_rad: float,
    ellipsoid: _Ellipsoid,
    earth_rate_rad_s: float,
) -> _F: ...
def ground_velocity(
    x_l_m: tuple[float, ...],
    launch_latitude_rad: float,
    launch_longitude_rad: float,
    ellipsoid: _Ellipsoid,
    earth_rate_rad_s: float,
) -> _F: ...

_GyroTuple = tuple[float, float, float, float, float, float]
_AccelerometerTuple = tuple[float, float, float, float, float, float, float, float]
_SensorBlock = tuple[
    tuple[_GyroTuple, _GyroTuple, _GyroTuple],
    tuple[_AccelerometerTuple, _AccelerometerTuple, _AccelerometerTuple],
]

def check_sensor_block(block: _SensorBlock) -> None: ...
def paper_sensor_block(damping_ratio: float) -> _SensorBlock: ...
def deflection_angles(
    t_s: _F,
    omega_b_rad_s: _F,
    omega_dot_b_rad_s2: _F,
    w_b_m_s2: _F,
    block: _SensorBlock,
    physics: str,
    max_step_s: float,
    start_at_rest: bool,
) -> tuple[_F, _F, npt.NDArray[np.bool_], npt.NDArray[np.uint32]]: ...
def recover(
    t_s: _F, beta_rad: _F, phi_rad: _F, block: _SensorBlock, level: str
) -> tuple[_F, _F, _F, npt.NDArray[np.uint32]]: ...
def latency_samples(level: str, sample_interval_s: float) -> int: ...

# Navigation (crates/strapdown-py/src/navigation.rs)
_U32 = npt.NDArray[np.uint32]
_RunOutcome = tuple[int, tuple[str, str] | None]

OUTPUT_WIDTH: int

def output_fields() -> list[tuple[str, int]]: ...

@final
class Navigator:
    def __new__(
        cls,
        config: tuple[object, ...],
        decimation: int,
        angles: tuple[object, str, float] | None = None,
    ) -> Navigator: ...
    @property
    def latency_samples(self) -> int: ...
    def output_capacity(self, samples: int) -> int: ...
    def feed(self, t_s: _F, first: _F, second: _F, rows: _F, flags: _U32) -> _RunOutcome: ...
    def finish(self, rows: _F, flags: _U32) -> _RunOutcome: ...
    def final_row(self, rows: _F, flags: _U32) -> int: ...

def navigate_batch(
    config: tuple[object, ...],
    decimation: int,
    runs: list[tuple[_F, _F, _F]],
    outputs: list[tuple[_F, _U32]],
) -> list[_RunOutcome]: ...
def truth_sample(
    kind: str,
    t_s: _F,
    parameters: dict[str, float],
    launch_latitude_rad: float,
    launch_longitude_rad: float,
    ellipsoid: _Ellipsoid,
    gravity_model: str,
    earth_rate_rad_s: float,
    waypoint_t_s: _F | None = None,
    waypoint_r_i_m: _F | None = None,
    waypoint_euler_rad: _F | None = None,
) -> tuple[_F, _F, _F, _F, _F, _F, _F, _F, npt.NDArray[np.uint32]]: ...
def quaternion_from_euler(euler_rad: _F) -> _F: ...

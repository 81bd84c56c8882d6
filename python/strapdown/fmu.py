"""FMI 2.0 co-simulation FMUs of the navigation computer and of the instruments (issue 16), and
the body of ``strapdown export-fmu``.

An FMU is a zip of ``modelDescription.xml``, ``binaries/<platform>/<model identifier>.<ext>`` and
``resources/parameters.txt``. The binary is the C library of ``crates/strapdown-ffi`` (installed
with the package under ``strapdown/_fmu``): it holds the FMI entry points and writes the
description and the parameter file itself from its one parameter table, so the description
cannot drift from the code. The parameters' start values are those of a scenario (by default
``paper``): its sensor block, launch site, Earth, compensation level and sampling interval; a
truth scenario's navigation starts from the truth's first state, as ``strapdown run`` does.

The navigation FMU's outputs are named like the columns of ``trajectory.csv`` (``state_time_s``
for ``t_s``: the time the other outputs refer to, the compensation's latency behind the
communication point), plus ``flags`` and ``state_valid``; its inputs are ``beta_x_rad`` …
``phi_z_rad`` (or ``imu_omega_b_x_rad_s`` … ``imu_w_b_z_m_s2`` with ``input = rates``, or the
increments ``imu_dtheta_b_x_rad`` … ``imu_dv_b_z_m_s`` with ``input = increments``). Spec
sections 1–8; the FMU's use in Simulink and OpenModelica is described in ``docs/embedding.md``.
"""

from __future__ import annotations

import ctypes
import hashlib
import platform
import sys
import zipfile
from pathlib import Path
from typing import Any, Final, get_args

from strapdown import __version__
from strapdown.earth import GravityModelName
from strapdown.errors import InternalError, InvalidInputError

MODELS: Final = {"navigation": 0, "instruments": 1}
"""The two FMUs and their codes in the C library (``STRAPDOWN_MODEL_*``)."""

_LIBRARY_NAMES: Final = {
    "linux": "libstrapdown.so",
    "darwin": "libstrapdown.dylib",
    "win32": "strapdown.dll",
}
_LEVELS: Final = ("naive", "paper", "full")
_ELLIPSOIDS: Final = ("krasovsky_triaxial", "krasovsky_1940", "wgs84")
_GRAVITY_MODELS: Final = tuple(
    name for name in get_args(GravityModelName) if name != "spherical-harmonics"
)
"""The gravity models of the C library, code = index (``GRAVITY_MODEL_NAMES`` of params.rs:
the core's order without the model read from a file)."""
_LATITUDE_KINDS: Final = ("planetocentric", "geodetic")
_ATTITUDE_METHODS: Final = ("rotation-vector", "poisson")


def library_path() -> Path:
    """The C library installed with the package (raises :class:`InternalError` if the package
    was built without it)."""
    path = Path(__file__).parent / "_fmu" / _LIBRARY_NAMES.get(sys.platform, "libstrapdown.so")
    if not path.is_file():
        raise InternalError(
            f"the C library {path} is missing: this installation was built without it; "
            "reinstall with `pip install .` (the build backend builds it)"
        )
    return path


def fmi_platform() -> str:
    """The FMI 2.0 binaries folder of this machine (``linux64``, ``darwin64``, ``win64``)."""
    bits = "64" if sys.maxsize > 2**32 else "32"
    system = {"linux": "linux", "darwin": "darwin", "win32": "win"}.get(sys.platform)
    if system is None:
        raise InvalidInputError(
            f"FMUs can be exported on Linux, macOS or Windows, not {sys.platform}"
        )
    return f"{system}{bits}"


class _Library:
    """The parameter and description functions of the C library, through ctypes."""

    def __init__(self) -> None:
        self.path = library_path()
        lib = ctypes.CDLL(str(self.path))
        lib.strapdown_params_size.restype = ctypes.c_size_t
        lib.strapdown_params_default.argtypes = [ctypes.c_void_p]
        lib.strapdown_params_set.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_double]
        lib.strapdown_last_error_message.restype = ctypes.c_char_p
        lib.strapdown_fmu_file.argtypes = [
            ctypes.c_uint32,
            ctypes.c_uint32,
            ctypes.c_void_p,
            ctypes.c_char_p,
            ctypes.c_char_p,
            ctypes.c_size_t,
            ctypes.POINTER(ctypes.c_size_t),
        ]
        self._lib = lib

    def _check(self, status: int, what: str) -> None:
        if status != 0:
            message = self._lib.strapdown_last_error_message().decode()
            error = InvalidInputError if status == 1 else InternalError
            raise error(f"{what}: {message}")

    def params(self, values: dict[str, float]) -> Any:
        """A ``StrapdownParams`` (opaque bytes): the paper's, with ``values`` set by name."""
        params = ctypes.create_string_buffer(self._lib.strapdown_params_size())
        self._check(self._lib.strapdown_params_default(params), "parameters")
        for name, value in values.items():
            self._check(
                self._lib.strapdown_params_set(params, name.encode(), float(value)),
                "parameters",
            )
        return params

    def fmu_file(self, model: int, what: int, params: Any, guid: str) -> str:
        """``modelDescription.xml`` (``what`` 0) or ``parameters.txt`` (1)."""
        needed = ctypes.c_size_t(0)
        self._check(
            self._lib.strapdown_fmu_file(model, what, params, guid.encode(), None, 0, needed),
            "FMU description",
        )
        buffer = ctypes.create_string_buffer(needed.value)
        self._check(
            self._lib.strapdown_fmu_file(
                model, what, params, guid.encode(), buffer, needed.value, needed
            ),
            "FMU description",
        )
        return buffer.value.decode()


def scenario_parameters(scenario: Any) -> dict[str, float]:
    """The FMU parameter values (names of the C library's table) of a
    :class:`strapdown.scenario.Scenario`: its launch site (planetocentric ``[launch]`` or the
    geodetic ``[initial]``'s), Earth, level, sampling and instruments, and the initial state as
    ``strapdown run`` starts it (a truth scenario's first truth state)."""
    from strapdown import sensors, simulation

    gravity_model = scenario.earth.gravity_model
    if gravity_model not in _GRAVITY_MODELS:
        raise InvalidInputError(
            f"earth.gravity_model {gravity_model!r} is not available in the FMU (its "
            f"coefficients come from a .gfc file, which the C library does not read); it offers "
            f"{list(_GRAVITY_MODELS)}"
        )
    site = scenario.launch_site()
    values: dict[str, float] = {
        "level": _LEVELS.index(scenario.compensation.level),
        "sample_interval_s": 1.0 / scenario.sampling.rate_hz,
        "launch_latitude_rad": site.latitude_rad,
        "launch_longitude_rad": site.longitude_rad,
        "launch_latitude_kind": _LATITUDE_KINDS.index(site.latitude_kind),
        "ellipsoid": _ELLIPSOIDS.index(scenario.ellipsoid),
        "gravity_model": _GRAVITY_MODELS.index(gravity_model),
        "earth_rotation": float(scenario.earth.rotation),
        "attitude_method": _ATTITUDE_METHODS.index(scenario.navigation.attitude_method),
    }
    if site.latitude_kind == "geodetic":
        values["launch_height_m"] = site.height_m
        values["launch_azimuth_rad"] = site.azimuth_rad
    if scenario.truth is not None:
        rate_hz = scenario.sampling.rate_hz
        # The truth's first state over the scenario's site and Earth, as `strapdown run` starts.
        first = simulation.scenario_truth(scenario, duration_s=2.0 / rate_hz).isel(time=0)
        euler = [float(first[name]) for name in ("yaw_rad", "pitch_rad", "roll_rad")]
        initial_fields = {
            "initial_euler_rad": euler,
            "initial_r_l_m": first["r_i_m"].to_numpy(),
            "initial_velocity_i_m_s": first["v_i_m_s"].to_numpy(),
        }
    else:
        initial_fields = simulation.initial_fields(scenario)
    values.update(_initial_parameters(initial_fields))
    block = simulation.sensor_block(scenario)
    for label, gyro in zip(("G1", "G2", "G3"), block.gyros, strict=True):
        for parameter in sensors.GYRO_PARAMETERS:
            values[f"instruments.{label}.{parameter.name}"] = getattr(gyro, parameter.name)
    for label, accelerometer in zip(("A1", "A2", "A3"), block.accelerometers, strict=True):
        for parameter in sensors.ACCELEROMETER_PARAMETERS:
            values[f"instruments.{label}.{parameter.name}"] = getattr(accelerometer, parameter.name)
    return values


def _initial_parameters(fields: dict[str, Any]) -> dict[str, float]:
    """The FMU parameters of the initial-state fields of a
    :class:`~strapdown.navigation.NavigationConfig` (the launch-frame attitude, position and
    inertial velocity, or the local-level attitude and NED velocity of a geodetic start)."""
    values: dict[str, float] = {}
    if "initial_euler_rad" in fields:
        for name, angle in zip(("yaw", "pitch", "roll"), fields["initial_euler_rad"], strict=True):
            values[f"initial_{name}_rad"] = float(angle)
    if "initial_attitude_local_rad" in fields:
        values["initial_attitude_local_given"] = 1.0
        angles = fields["initial_attitude_local_rad"]
        for name, angle in zip(("heading", "pitch", "roll"), angles, strict=True):
            values[f"initial_attitude_local_{name}_rad"] = float(angle)
    vectors = (
        ("initial_r_l_m", "initial_r_l_{}_m", "xyz", None),
        ("initial_velocity_i_m_s", "initial_velocity_i_{}_m_s", "xyz", "initial_velocity_given"),
        (
            "initial_velocity_ned_m_s",
            "initial_velocity_ned_{}_m_s",
            "ned",
            "initial_velocity_ned_given",
        ),
    )
    for field, pattern, axes, given in vectors:
        if field in fields:
            if given is not None:
                values[given] = 1.0
            for axis, component in zip(axes, fields[field], strict=True):
                values[pattern.format(axis)] = float(component)
    return values


def export_fmu(
    path: Path | str,
    model: str = "navigation",
    scenario: Any = None,
    *,
    force: bool = False,
) -> Path:
    """Writes the FMU of ``model`` (``"navigation"`` or ``"instruments"``) for this platform to
    ``path``, its parameters' start values from ``scenario`` (a
    :class:`~strapdown.scenario.Scenario`; None for ``paper``).

    Returns
    -------
    Path
        ``path``. The file is written under a temporary name and renamed when complete.

    Raises
    ------
    InvalidInputError
        An unknown model, a missing output folder, an existing file with ``force=False``, or
        parameter values the library refuses.
    """
    from strapdown.outputs import atomic_file
    from strapdown.scenario import load_scenario

    if model not in MODELS:
        raise InvalidInputError(f"model must be one of {sorted(MODELS)}, got {model!r}")
    path = Path(path)
    if path.suffix != ".fmu":
        raise InvalidInputError(f"the output file must end in .fmu, got {str(path)!r}")
    if not path.parent.is_dir():
        raise InvalidInputError(f"the folder of the output file does not exist: {path.parent}")
    if path.exists() and not force:
        raise InvalidInputError(f"{path} exists (give --force to replace it)")
    if scenario is None:
        scenario = load_scenario("paper")
    library = _Library()
    params = library.params(scenario_parameters(scenario))
    code = MODELS[model]
    parameters_text = library.fmu_file(code, 1, params, "")
    digest = hashlib.sha256(parameters_text.encode()).hexdigest()[:16]
    guid = f"strapdown-{model}-{__version__}-{digest}"
    description = library.fmu_file(code, 0, params, guid)
    identifier = f"strapdown_{model}"
    suffix = library.path.suffix
    platform_folder = fmi_platform()
    with (
        atomic_file(path) as temporary,
        zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as zf,
    ):
        zf.writestr("modelDescription.xml", description)
        zf.write(library.path, f"binaries/{platform_folder}/{identifier}{suffix}")
        zf.writestr("resources/parameters.txt", parameters_text)
        zf.writestr(
            "documentation/index.html",
            f"<html><body><p>strapdown {__version__} {model} FMU (FMI 2.0 co-simulation), "
            f"built on {platform.platform()}; see docs/embedding.md of strapdown.</p>"
            "</body></html>",
        )
    return path


def export_command(output: Path, model: str, scenario_or_file: str | None, force: bool) -> str:
    """The body of ``strapdown export-fmu``: returns the line to print."""
    from strapdown.scenario import load_scenario

    scenario = load_scenario(scenario_or_file) if scenario_or_file is not None else None
    written = export_fmu(output, model, scenario, force=force)
    name = scenario.name if scenario is not None else "paper"
    return (
        f"wrote {written} ({model} FMU, FMI 2.0 co-simulation, {fmi_platform()}, scenario {name})"
    )

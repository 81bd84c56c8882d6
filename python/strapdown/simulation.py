"""Running a scenario: the sensor angles of its laws through the whole navigation computer
(blocks 1–7, spec sections 4–8), at one compensation level or at all three (spec section 9).

:func:`simulate` samples the angle laws (the paper's Table 2), builds the sensor block (the
paper's Table 1 with the scenario's overrides) and calls :func:`strapdown.process_angles`; the
result is the dataset of ``docs/architecture.md`` ("Results as xarray") with the sensor angles
``beta_rad`` and ``phi_rad`` (time, axis; rad) added. :func:`compare` runs ``naive``, ``paper`` and
``full`` on the same angles, and :func:`comparison_table` measures how far each level is from the
``full`` one: the methodological error of the simpler inversions. No plotting or file I/O here.

A ``[truth]`` scenario flies its reference motion through the instruments instead
(:mod:`strapdown.evaluation`): :func:`simulate` then also holds the truth (``true_<name>``) and the
errors against it, and :func:`truth_comparison` gives the table of final and largest errors per
level with the ratios naive/paper and naive/full.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, TypeVar

import numpy as np
import xarray as xr
from pydantic import BaseModel

from strapdown import __version__, earth, evaluation
from strapdown._validation import FloatArray
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.instruments import PickoffErrors
from strapdown.navigation import NavigationConfig, process_angles
from strapdown.scenario import InstrumentErrorsSection, Level, Scenario
from strapdown.sensors import LEVELS, Accelerometer, Gyro, SensorBlock

__all__ = [
    "LEVELS",
    "compare",
    "comparison_table",
    "sensor_angles",
    "sensor_block",
    "simulate",
    "truth_comparison",
]

_Instrument = TypeVar("_Instrument", Gyro, Accelerometer)


_BETA_KEYS = ("beta_x", "beta_y", "beta_z")
_PHI_KEYS = ("phi_x", "phi_y", "phi_z")
_DIFFERENCE_VARIABLES = {
    "omega_b_rad_s": "max_abs_d_omega_rad_s",
    "w_b_m_s2": "max_abs_d_w_m_s2",
    "v_i_m_s": "max_abs_d_v_m_s",
    "r_i_m": "max_abs_d_r_m",
}


def _angles_at(scenario: Scenario, t_s: FloatArray, keys: tuple[str, str, str]) -> FloatArray:
    if scenario.angles is None:
        raise ScenarioError(f"scenario {scenario.name!r} has no [angles] laws (it is a truth run)")
    laws = scenario.angles.laws()
    columns = [
        laws[key].amplitude_rad * np.sin(laws[key].frequency_rad_s * t_s + laws[key].phase_rad)
        for key in keys
    ]
    return np.ascontiguousarray(np.column_stack(columns))


def sensor_angles(scenario: Scenario) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The sampled angle laws: times ``t_s`` (N,) in seconds from 0 to ``duration_s`` at
    ``rate_hz``, gyro angles ``beta_rad`` (N, 3) and accelerometer angles ``phi_rad`` (N, 3) in
    radians, columns about the body axes X, Y, Z."""
    sampling = scenario.sampling
    t_s = np.arange(sampling.sample_count, dtype=np.float64) / sampling.rate_hz
    return t_s, _angles_at(scenario, t_s, _BETA_KEYS), _angles_at(scenario, t_s, _PHI_KEYS)


def _overridden(instrument: _Instrument, overrides: BaseModel) -> _Instrument:
    return dataclasses.replace(instrument, **overrides.model_dump(exclude_none=True))


def sensor_block(scenario: Scenario) -> SensorBlock:
    """The :class:`strapdown.sensors.SensorBlock` of the scenario: ``SensorBlock.paper`` at its
    damping ratio with each instrument's overrides applied."""
    instruments = scenario.instruments
    try:
        paper = SensorBlock.paper(damping_ratio=instruments.damping_ratio)
        g1, g2, g3 = paper.gyros
        a1, a2, a3 = paper.accelerometers
        gyros = (
            _overridden(g1, instruments.g1),
            _overridden(g2, instruments.g2),
            _overridden(g3, instruments.g3),
        )
        accelerometers = (
            _overridden(a1, instruments.a1),
            _overridden(a2, instruments.a2),
            _overridden(a3, instruments.a3),
        )
        return dataclasses.replace(paper, gyros=gyros, accelerometers=accelerometers)
    except InvalidInputError as error:
        raise ScenarioError(f"scenario {scenario.name!r}, [instruments]: {error}") from None


def _initial_velocity_i_m_s(scenario: Scenario) -> FloatArray:
    """Inertial velocity at t = 0: the Earth-relative velocity plus the ground's own velocity when
    the Earth rotates (I and L coincide at t = 0)."""
    initial = scenario.initial
    velocity = np.asarray(initial.velocity_l_m_s, dtype=np.float64)
    if not scenario.earth.rotation:
        return velocity
    return velocity + earth.ground_velocity(
        np.asarray(initial.position_l_m, dtype=np.float64),
        scenario.launch.site(),
        scenario.earth.ellipsoid,
    )


def scenario_truth(scenario: Scenario, duration_s: float | None = None) -> xr.Dataset:
    """The reference motion of a ``[truth]`` scenario, sampled at its ``rate_hz`` from 0 to
    ``duration_s`` (default: the scenario's) over its launch site and Earth model: the Dataset of
    :func:`strapdown.evaluation.sample_truth`."""
    if scenario.truth is None:
        raise ScenarioError(f"scenario {scenario.name!r} has no [truth] (it is an angles run)")
    return evaluation.sample_truth(
        scenario.truth.trajectory(),
        rate_hz=scenario.sampling.rate_hz,
        duration_s=scenario.sampling.duration_s if duration_s is None else duration_s,
        launch_site=scenario.launch.site(),
        ellipsoid=scenario.earth.ellipsoid,
        gravity_model=scenario.earth.gravity_model,
        gravity_file=scenario.earth.gravity_file,
        gravity_degree=scenario.earth.gravity_degree,
        earth_rotation=scenario.earth.rotation,
        parameters=scenario.truth.parameters,
    )


def simulate(scenario: Scenario) -> xr.Dataset:
    """Run ``scenario`` at its compensation level.

    Returns
    -------
    xarray.Dataset
        The navigation result of :func:`strapdown.process_angles` (dimensions ``time`` with
        coordinate ``t_s`` in seconds and ``axis``), every ``outputs.decimation``-th sample, plus
        ``beta_rad`` and ``phi_rad`` (time, axis; rad, body axes) and the attributes
        ``scenario``, ``scenario_digest``, ``level`` and ``strapdown_version``.
    """
    if scenario.truth is not None:
        return truth_comparison(scenario, levels=(scenario.compensation.level,)).runs[
            scenario.compensation.level
        ]
    t_s, beta_rad, phi_rad = sensor_angles(scenario)
    initial = scenario.initial
    config = NavigationConfig(
        launch_site=scenario.launch.site(),
        ellipsoid=scenario.earth.ellipsoid,
        gravity_model=scenario.earth.gravity_model,
        gravity_file=scenario.earth.gravity_file,
        gravity_degree=scenario.earth.gravity_degree,
        earth_rotation=scenario.earth.rotation,
        initial_euler_rad=(
            math.radians(initial.yaw_deg),
            math.radians(initial.pitch_deg),
            math.radians(initial.roll_deg),
        ),
        initial_position_l_m=(
            initial.position_l_m[0],
            initial.position_l_m[1],
            initial.position_l_m[2],
        ),
        initial_velocity_i_m_s=tuple(_initial_velocity_i_m_s(scenario)),
        decimation=scenario.outputs.decimation,
        attitude_method=scenario.navigation.attitude_method,
    )
    result = process_angles(
        t_s,
        beta_rad,
        phi_rad,
        sensor_block(scenario),
        level=scenario.compensation.level,
        config=config,
    )
    return _with_angles_and_provenance(result, scenario)


def _with_angles_and_provenance(result: xr.Dataset, scenario: Scenario) -> xr.Dataset:
    output_t_s = np.asarray(result["t_s"].values, dtype=np.float64)
    angle_attributes = {"frame": "B"}
    result = result.assign(
        beta_rad=(
            ("time", "axis"),
            _angles_at(scenario, output_t_s, _BETA_KEYS),
            {**angle_attributes, "units": "rad", "long_name": "gyro deflection angles"},
        ),
        phi_rad=(
            ("time", "axis"),
            _angles_at(scenario, output_t_s, _PHI_KEYS),
            {**angle_attributes, "units": "rad", "long_name": "accelerometer deflection angles"},
        ),
    )
    return _with_provenance(result, scenario, scenario.compensation.level)


def _with_provenance(result: xr.Dataset, scenario: Scenario, level: str) -> xr.Dataset:
    result.attrs.update(
        scenario=scenario.name,
        scenario_digest=scenario.digest,
        level=level,
        strapdown_version=__version__,
    )
    return result


def instrument_errors(scenario: Scenario) -> evaluation.InstrumentErrors:
    """The :class:`strapdown.evaluation.InstrumentErrors` of the scenario's
    ``[instrument_errors]`` (none if the section is absent)."""
    return errors_of_section(scenario.instrument_errors)


def errors_of_section(section: InstrumentErrorsSection | None) -> evaluation.InstrumentErrors:
    """The :class:`strapdown.evaluation.InstrumentErrors` of an ``[instrument_errors]`` table
    (a scenario's, or a calibration plan's ``errors``); none for ``None``."""
    if section is None:
        return evaluation.InstrumentErrors()
    settings = section.by_instrument()
    pickoff = {
        name: PickoffErrors(
            noise_std_rad=entry.noise_std_rad,
            bias_rad=entry.bias_rad,
            scale_factor_error=entry.scale_factor_error,
            quantization_rad=entry.quantization_rad,
        )
        for name, entry in settings.items()
    }
    misalignment = {
        name: (entry.misalignment_rad[0], entry.misalignment_rad[1], entry.misalignment_rad[2])
        for name, entry in settings.items()
        if entry.misalignment_rad is not None
    }
    return evaluation.InstrumentErrors(
        pickoff={name: error for name, error in pickoff.items() if error != PickoffErrors()},
        misalignment_rad=misalignment,
        parameter_errors=dict(section.parameter_errors),
        seed=section.seed,
    )


def truth_comparison(
    scenario: Scenario,
    levels: tuple[Level, ...] = LEVELS,
    errors: evaluation.InstrumentErrors | None = None,
) -> evaluation.LevelComparison:
    """The ``[truth]`` scenario flown at each of ``levels`` on the same sensor readings: the
    runs (the datasets of :func:`strapdown.evaluation.evaluate` with the provenance attributes)
    and the table of their errors. ``errors`` replaces the scenario's ``[instrument_errors]``."""
    if scenario.truth is None:
        raise ScenarioError(f"scenario {scenario.name!r} has no [truth] section")
    sampling = scenario.sampling
    comparison = evaluation.compare_levels(
        scenario.truth.trajectory(),
        rate_hz=sampling.rate_hz,
        duration_s=sampling.duration_s,
        levels=levels,
        true_block=sensor_block(scenario),
        errors=instrument_errors(scenario) if errors is None else errors,
        decimation=scenario.outputs.decimation,
        attitude_method=scenario.navigation.attitude_method,
        launch_site=scenario.launch.site(),
        ellipsoid=scenario.earth.ellipsoid,
        gravity_model=scenario.earth.gravity_model,
        gravity_file=scenario.earth.gravity_file,
        gravity_degree=scenario.earth.gravity_degree,
        earth_rotation=scenario.earth.rotation,
        parameters=scenario.truth.parameters,
    )
    for level, run in comparison.runs.items():
        _with_provenance(run, scenario, level)
    return comparison


def compare(scenario: Scenario) -> evaluation.LevelComparison:
    """Run ``scenario`` at every level of :data:`LEVELS` on the same sensor angles.

    Returns
    -------
    strapdown.evaluation.LevelComparison
        ``runs``: level → the result of :func:`simulate` (``naive``, ``paper``, ``full``);
        ``levels`` is empty (there is no truth to measure against). Its
        :meth:`~strapdown.evaluation.LevelComparison.stacked` Dataset has the dimension
        ``level`` and the sensor angles, equal for all levels, once.
    """
    runs: dict[str, xr.Dataset] = {
        level: simulate(scenario.with_overrides(level=level)) for level in LEVELS
    }
    return evaluation.LevelComparison(runs)


def comparison_table(
    comparison: evaluation.LevelComparison, reference: Level = "full"
) -> list[dict[str, Any]]:
    """For every level of ``comparison`` (from :func:`compare`) but ``reference``: the largest
    norm over time of its difference from ``reference`` in ω (rad/s), W (m/s²), V_I (m/s) and
    r_I (m), and the norm of the position difference at the last sample (m)."""
    runs = comparison.stacked()
    rows: list[dict[str, Any]] = []
    for level in runs["level"].values:
        if level == reference:
            continue
        row: dict[str, Any] = {"level": str(level), "reference": reference}
        for variable, column in _DIFFERENCE_VARIABLES.items():
            difference = (
                runs[variable].sel(level=level) - runs[variable].sel(level=reference)
            ).transpose("time", "axis")
            row[column] = float(np.max(np.linalg.norm(difference.values, axis=1)))
        final = runs["r_i_m"].isel(time=-1)
        row["final_d_r_m"] = float(
            np.linalg.norm(final.sel(level=level).values - final.sel(level=reference).values)
        )
        rows.append(row)
    return rows

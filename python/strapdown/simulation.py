"""Running a scenario: the sensor angles of its laws through the whole navigation computer
(blocks 1–7, spec sections 4–8), at one compensation level or at all three (spec section 9).

:func:`plan` resolves the scenario into a :class:`strapdown.pipeline.RunPlan` (the angle laws of
the paper's Table 2, the sensor block of its Table 1 with the scenario's overrides, every default
filled in) and :func:`simulate` runs it chunk by chunk (:func:`strapdown.pipeline.run_plan`:
the compensation and navigation of :func:`strapdown.process_angles`, in bounded memory); the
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
import threading
from typing import Any, TypeVar

import numpy as np
import xarray as xr
from pydantic import BaseModel

from strapdown import __version__, earth, evaluation
from strapdown._validation import FloatArray
from strapdown.errors import InvalidInputError, RunStoppedError, ScenarioError
from strapdown.instruments import PickoffErrors
from strapdown.pipeline import RunPlan, run_plan
from strapdown.scenario import (
    GeodeticInitial,
    InitialState,
    InstrumentErrorsSection,
    Instruments,
    Level,
    Scenario,
)
from strapdown.sensors import LEVELS, Accelerometer, Gyro, SensorBlock

__all__ = [
    "LEVELS",
    "compare",
    "comparison_table",
    "plan",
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
    return block_of_instruments(scenario.instruments, f"scenario {scenario.name!r}")


def block_of_instruments(instruments: Instruments, source: str) -> SensorBlock:
    """The :class:`strapdown.sensors.SensorBlock` of an ``[instruments]`` table (a scenario's or
    a process configuration's); ``source`` names the file in the message of a bad value."""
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
        raise ScenarioError(f"{source}, [instruments]: {error}") from None


def _initial_velocity_i_m_s(scenario: Scenario) -> FloatArray:
    """Inertial velocity at t = 0: the Earth-relative velocity plus the ground's own velocity when
    the Earth rotates (I and L coincide at t = 0)."""
    initial = scenario.initial
    assert isinstance(initial, InitialState)  # the launch-frame form
    velocity = np.asarray(initial.velocity_l_m_s, dtype=np.float64)
    if not scenario.earth.rotation:
        return velocity
    return velocity + earth.ground_velocity(
        np.asarray(initial.r_l_m, dtype=np.float64),
        scenario.launch_site(),
        scenario.ellipsoid,
    )


def initial_fields(scenario: Scenario) -> dict[str, Any]:
    """The launch site, ellipsoid and initial state of ``scenario`` as NavigationConfig fields:
    the geodetic ``[initial]``'s (local level), or ``[launch]`` with the launch-frame ones."""
    initial = scenario.initial
    if isinstance(initial, GeodeticInitial):
        return initial.navigation_fields()
    return {
        "launch_site": scenario.launch_site(),
        "ellipsoid": scenario.ellipsoid,
        "initial_euler_rad": (
            math.radians(initial.yaw_deg),
            math.radians(initial.pitch_deg),
            math.radians(initial.roll_deg),
        ),
        "initial_r_l_m": (
            initial.r_l_m[0],
            initial.r_l_m[1],
            initial.r_l_m[2],
        ),
        "initial_velocity_i_m_s": tuple(_initial_velocity_i_m_s(scenario)),
    }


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
        **earth_fields(scenario),
        parameters=scenario.truth.parameters,
    )


def earth_fields(scenario: Scenario) -> dict[str, Any]:
    """The launch site, ellipsoid, gravity model (with its ``.gfc`` file and degree) and Earth
    rotation of ``scenario``, as the keyword arguments of
    :func:`strapdown.evaluation.sample_truth` and :func:`strapdown.evaluation.compare_levels`."""
    return {
        "launch_site": scenario.launch_site(),
        "ellipsoid": scenario.ellipsoid,
        "gravity_model": scenario.earth.gravity_model,
        "gravity_file": scenario.earth.gravity_file,
        "gravity_degree": scenario.earth.gravity_degree,
        "earth_rotation": scenario.earth.rotation,
    }


def plan(
    scenario: Scenario,
    *,
    levels: tuple[Level, ...] | None = None,
    errors: evaluation.InstrumentErrors | None = None,
) -> RunPlan:
    """The resolved :class:`strapdown.pipeline.RunPlan` of ``scenario`` at ``levels`` (default
    its own level): every default filled in, validated once; ``errors`` replaces its
    ``[instrument_errors]``."""
    return RunPlan.of_scenario(scenario, levels=levels, errors=errors)


def _run(
    scenario: Scenario, run_plan_: RunPlan, stop_event: threading.Event | None
) -> evaluation.LevelComparison:
    """The plan's runs, each with the scenario's provenance; a stopped run's ``partial`` too."""
    try:
        comparison = run_plan(run_plan_, stop_event=stop_event)
    except RunStoppedError as error:
        if isinstance(error.partial, xr.Dataset):
            _with_provenance(error.partial, scenario, run_plan_.levels[0])
        raise
    for level, run in comparison.runs.items():
        _with_provenance(run, scenario, level)
    return comparison


def simulate(scenario: Scenario, *, stop_event: threading.Event | None = None) -> xr.Dataset:
    """Run ``scenario`` at its compensation level, in chunks (:mod:`strapdown.pipeline`); a set
    ``stop_event`` ends it between chunks with :class:`strapdown.pipeline.StopRequestedError`.

    Returns
    -------
    xarray.Dataset
        The navigation result of :func:`strapdown.process_angles` (dimensions ``time`` with
        coordinate ``t_s`` in seconds and ``axis``), every ``outputs.decimation``-th sample and
        the last, plus ``beta_rad`` and ``phi_rad`` (time, axis; rad, body axes) and the
        attributes ``scenario``, ``scenario_digest``, ``level`` and ``strapdown_version``; a
        ``[truth]`` scenario also the truth and the errors against it
        (:func:`truth_comparison`).
    """
    level = scenario.compensation.level
    return _run(scenario, plan(scenario), stop_event).runs[level]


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
    return _run(scenario, plan(scenario, levels=levels, errors=errors), None)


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
    return _run(scenario, plan(scenario, levels=LEVELS), None)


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

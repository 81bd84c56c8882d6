"""Monte Carlo error budget of a ``[truth]`` scenario (issue 14): many runs of the evaluation
chain (:mod:`strapdown.evaluation`: truth → the true instruments' forward model → pick-off errors
→ the navigation computer at each compensation level → errors against the truth), each with its
own draw of the instruments' errors from the scenario's ``[[monte_carlo.draws]]`` and
``[[instrument_errors.draws]]`` (one schema, :class:`strapdown.scenario.MonteCarloDraw`) and the
``[monte_carlo]`` table's noise and quantization (:class:`strapdown.scenario.MonteCarloSection`).

- **Draws.** Each run i draws from its own stream ``numpy.random.SeedSequence(seed,
  spawn_key=(i,))`` (the i-th child of ``SeedSequence(seed).spawn``): standard normal and uniform
  numbers for every drawn slot and every correlated group, the computer's own draw, and the seed
  of the pick-off noise. A slot's value is σ z (normal) or σ (2u − 1) (uniform); with a
  correlated group g, z = ρ z_g + √(1 − ρ²) z_slot (uniform: u_g when ρ = 1). Run i's numbers
  depend only on (seed, i), whatever the order, the workers or a resume.
- **Cases.** ``all`` (every source at once) and, for the error budget, each source alone on the
  same draws (the other sources at their nominal values).
- **Execution.** A run's numerics (forward model, pick-off errors, the navigation computer
  at each level, the errors against the truth) are one call of the core,
  :func:`strapdown._core.evaluate_runs`, on a batch of runs (:class:`RunInputs`: typed, read
  by attribute) in a rayon pool with the GIL released; this module only draws. Runs go to that
  pool in-process (``threads``), or one by one to Dask distributed (:class:`distributed.Client`
  on a scheduler address, or a :class:`distributed.LocalCluster` of ``workers`` processes),
  whose worker calls the same core function on a batch of one: the same bits either way. The
  engine retries a run whose worker died. Only this process writes the store.
- **Store.** ``DIR/runs.zarr``: the decimated error series (case, run, level, time, axis), the
  final errors, the draws and a ``done`` flag per run written last; attributes: scenario digest,
  version, seed, runs, levels, cases, decimation. A resume computes only the runs not done.
- **Statistics** (:func:`statistics`): per time step the mean, σ, RMS and the 50/95/99
  percentiles of the error norms and components; for the final position the horizontal CEP50 and
  CEP95 (north and east of the launch frame I) and the SEP50; the budget: each source's RMS final
  error, their root-sum-square against the all-sources run, and a ranking.
- **Sharing.** When a case draws neither instrument parameters nor misalignments, the ideal
  forward angles are the same in every run: computed once per process and reused. A run with
  misalignments is one forward run too (each misaligned instrument on its own turned inputs).
"""

from __future__ import annotations

import concurrent.futures
import functools
import json
import math
import sys
import types
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from strapdown import __version__, _core, evaluation, instruments, sensors, simulation
from strapdown._validation import FloatArray
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.navigation import NavigationConfig
from strapdown.scenario import (
    InstrumentErrorsSection,
    MonteCarloDraw,
    MonteCarloSection,
    Scenario,
)
from strapdown.sensors import SensorBlock

__all__ = [
    "ERROR_SERIES",
    "BatchTruth",
    "MonteCarloResult",
    "RunInputs",
    "Slot",
    "montecarlo",
    "run_case",
    "run_cases",
    "run_inputs",
    "slots_of",
    "statistics",
]

ERROR_SERIES: dict[str, str] = {
    "attitude": "attitude_error_rad",
    "velocity": "velocity_error_m_s",
    "position": "position_error_m",
}
"""The error series stored per run: short name → variable of
:data:`strapdown.evaluation.ERROR_VARIABLES`."""

_FINAL_NAMES = {
    "attitude": "final_attitude_error_rad",
    "velocity": "final_velocity_error_m_s",
    "position": "final_position_error_m",
}
_PICKOFF_KINDS = ("bias_rad", "scale_factor_error", "misalignment_rad")
_WHO = {
    "all": instruments.INSTRUMENTS,
    "gyros": instruments.INSTRUMENTS[:3],
    "accelerometers": instruments.INSTRUMENTS[3:],
}
_PARAMETER_GROUPS = ("gyros", "accelerometers")


@dataclass(frozen=True)
class Slot:
    """One scalar drawn per run: its name (``"gyros.0.angular_momentum_kg_m2_s"``,
    ``"G1.bias_rad"``, ``"A2.misalignment_rad.1"``), budget source, kind (``parameter``,
    ``bias_rad``, ``scale_factor_error``, ``misalignment_rad``), instrument or parameter path,
    component, and its distribution."""

    name: str
    source: str
    kind: str
    path: str
    component: int
    distribution: str
    sigma: float
    correlated: str | None
    correlation: float


def _expand(draw: MonteCarloDraw, location: str) -> list[Slot]:
    head, _, rest = draw.target.partition(".")
    source = draw.source or draw.target.rsplit(".", 1)[-1]

    def slot(name: str, kind: str, path: str, component: int = 0) -> Slot:
        return Slot(
            name,
            source,
            kind,
            path,
            component,
            draw.distribution,
            draw.sigma,
            draw.correlated,
            draw.correlation,
        )

    # "gyros.bias_rad" is a pick-off error of every gyro, not a parameter.
    if head in _PARAMETER_GROUPS and rest not in _PICKOFF_KINDS:
        index_text, _, field_name = rest.partition(".")
        paths = (
            [f"{head}.{index_text}.{field_name}"]
            if index_text.isdigit() and field_name
            else [f"{head}.{n}.{rest}" for n in range(3)]
        )
        for path in paths:
            try:
                instruments.with_parameter_errors(SensorBlock.paper(), {path: 0.0})
            except InvalidInputError as error:
                raise ScenarioError(f"{location} = {draw.target!r}: {error}") from None
        return [slot(path, "parameter", path) for path in paths]
    who = _WHO.get(head, (head,) if head in instruments.INSTRUMENTS else None)
    if who is None or rest not in _PICKOFF_KINDS:
        raise ScenarioError(
            f"{location} = {draw.target!r}: give a parameter path (gyros.<field>, "
            "accelerometers.<n>.<field>) or <who>.<kind> with <who> one of "
            f"{[*instruments.INSTRUMENTS, *_WHO]} and <kind> one of {list(_PICKOFF_KINDS)}"
        )
    if rest == "misalignment_rad":
        return [slot(f"{n}.{rest}.{c}", rest, n, c) for n in who for c in range(3)]
    return [slot(f"{n}.{rest}", rest, n) for n in who]


def slots_of(
    section: MonteCarloSection, errors: InstrumentErrorsSection | None = None
) -> list[Slot]:
    """The scalar draws of ``section`` and then of ``errors`` (a scenario's
    ``[instrument_errors]``, whose ``draws`` have the same schema) in a fixed order; a name
    drawn twice is refused, naming both tables' keys."""
    located = [(f"monte_carlo.draws[{index}]", draw) for index, draw in enumerate(section.draws)]
    if errors is not None:
        located += [
            (f"instrument_errors.draws[{index}]", draw) for index, draw in enumerate(errors.draws)
        ]
    slots: list[Slot] = []
    where: dict[str, str] = {}
    for location, draw in located:
        for slot in _expand(draw, f"{location}.target"):
            if slot.name in where:
                raise ScenarioError(
                    f"{location}.target = {draw.target!r}: {slot.name!r} is drawn more than "
                    f"once (also by {where[slot.name]})"
                )
            where[slot.name] = location
            slots.append(slot)
    return slots


def _sources(section: MonteCarloSection, slots: list[Slot]) -> list[str]:
    sources = list(dict.fromkeys(slot.source for slot in slots))
    if section.gyro_noise_std_rad > 0.0 or section.accelerometer_noise_std_rad > 0.0:
        sources.append("noise")
    if section.gyro_quantization_rad > 0.0 or section.accelerometer_quantization_rad > 0.0:
        sources.append("quantization")
    return sources


def _values(slots: list[Slot], rng: np.random.Generator) -> FloatArray:
    """One draw of every slot from ``rng`` (always the same count of numbers)."""
    groups = sorted({slot.correlated for slot in slots if slot.correlated is not None})
    z = rng.standard_normal(len(slots))
    u = rng.random(len(slots))
    z_group = dict(zip(groups, rng.standard_normal(len(groups)), strict=True))
    u_group = dict(zip(groups, rng.random(len(groups)), strict=True))
    values = np.empty(len(slots))
    for k, slot in enumerate(slots):
        if slot.distribution == "normal":
            standard = z[k]
            if slot.correlated is not None:
                rho = slot.correlation
                standard = rho * z_group[slot.correlated] + math.sqrt(1.0 - rho * rho) * z[k]
            values[k] = slot.sigma * standard
        else:
            unit = (
                u[k]
                if slot.correlated is None or slot.correlation < 1.0
                else u_group[slot.correlated]
            )
            values[k] = slot.sigma * (2.0 * unit - 1.0)
    return values


@dataclass(frozen=True)
class _Draw:
    true_values: FloatArray
    computer_values: FloatArray
    noise_seed: int


def _draw(seed: int, run: int, slots: list[Slot]) -> _Draw:
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(run,)))
    true_values = _values(slots, rng)
    computer_values = _values(slots, rng)
    noise_seed = int(rng.integers(0, 2**63 - 1))
    return _Draw(true_values, computer_values, noise_seed)


@dataclass(frozen=True)
class _Context:
    """What a run needs, picklable: the scenario as JSON text, the case names."""

    scenario_json: str
    cases: tuple[str, ...]


@functools.lru_cache(maxsize=4)
def _setup(scenario_json: str) -> tuple[Scenario, xr.Dataset, list[Slot]]:
    """The scenario, its sampled truth and its slots, once per process."""
    scenario = Scenario.model_validate(json.loads(scenario_json))
    assert scenario.truth is not None
    assert scenario.monte_carlo is not None
    truth_dataset = simulation.scenario_truth(scenario)
    return scenario, truth_dataset, slots_of(scenario.monte_carlo, scenario.instrument_errors)


@dataclass(frozen=True)
class BatchTruth:
    """What every run of a study shares, as :func:`strapdown._core.evaluate_runs` reads it: the
    truth's samples (``t_s`` (N,), ``omega_b_rad_s``, ``omega_dot_b_rad_s2``, ``w_b_m_s2`` (N,
    3)), the nominal instruments' ideal angles ``ideal_beta_rad``, ``ideal_phi_rad`` (N, 3; the
    forward run shared by the runs that keep the true instruments), the true state at the stored
    times (``output_t_s`` (M,), ``q_ib`` (M, 4) scalar first, ``v_i_m_s``, ``r_i_m`` (M, 3), I),
    the navigation configuration, the levels, the decimation and the forward model's
    ``max_step_s``."""

    t_s: FloatArray
    omega_b_rad_s: FloatArray
    omega_dot_b_rad_s2: FloatArray
    w_b_m_s2: FloatArray
    ideal_beta_rad: FloatArray
    ideal_phi_rad: FloatArray
    output_t_s: FloatArray
    q_ib: FloatArray
    v_i_m_s: FloatArray
    r_i_m: FloatArray
    config: NavigationConfig
    levels: tuple[str, ...]
    decimation: int
    max_step_s: float


@dataclass(frozen=True)
class RunInputs:
    """One run's drawn instruments as :func:`strapdown._core.evaluate_runs` reads them: the
    true block (None: the nominal one, aligned, whose angles :class:`BatchTruth` holds) and its
    per-element ``turns`` (:func:`strapdown.instruments.element_turns`), the pick-off errors per
    element (gyros by body axis, then accelerometers), the standard normal draws of the noise
    (N, 6) (None without noise) and the navigation computer's block."""

    true_block: SensorBlock | None
    turns: list[list[list[float]] | None]
    pickoff: tuple[instruments.PickoffErrors, ...]
    standard_normal: FloatArray | None
    computer_block: SensorBlock


def _element(name: str) -> int:
    return instruments.ANGLE_COLUMN[name] + (0 if name.startswith("G") else 3)


def _output_indices(count: int, decimation: int) -> Any:
    """The samples a navigation run writes: every ``decimation``-th one and the last."""
    indices = np.arange(0, count, decimation)
    return indices if indices[-1] == count - 1 else np.append(indices, count - 1)


@functools.lru_cache(maxsize=4)
def _batch_truth(scenario_json: str) -> BatchTruth:
    """The study's :class:`BatchTruth`, once per process (the ideal angles are one forward run
    of the nominal instruments)."""
    scenario, truth_dataset, _ = _setup(scenario_json)
    section = scenario.monte_carlo
    assert section is not None
    ideal = evaluation.sensor_readings(truth_dataset, true_block=simulation.sensor_block(scenario))
    stored = truth_dataset.isel(
        time=_output_indices(truth_dataset.sizes["time"], section.decimation)
    )

    def array(dataset: xr.Dataset, name: str) -> FloatArray:
        return np.ascontiguousarray(dataset[name].to_numpy(), dtype=np.float64)

    return BatchTruth(
        t_s=array(truth_dataset, "t_s"),
        omega_b_rad_s=array(truth_dataset, "omega_b_rad_s"),
        omega_dot_b_rad_s2=array(truth_dataset, "omega_dot_b_rad_s2"),
        w_b_m_s2=array(truth_dataset, "w_b_m_s2"),
        ideal_beta_rad=np.ascontiguousarray(ideal.beta_rad),
        ideal_phi_rad=np.ascontiguousarray(ideal.phi_rad),
        output_t_s=array(stored, "t_s"),
        q_ib=array(stored, "q_ib"),
        v_i_m_s=array(stored, "v_i_m_s"),
        r_i_m=array(stored, "r_i_m"),
        config=evaluation.truth_navigation_config(
            truth_dataset,
            section.decimation,
            scenario.navigation.attitude_method,
            vertical_aiding=scenario.aiding.vertical_aiding(),
        ),
        levels=tuple(section.levels),
        decimation=section.decimation,
        max_step_s=sensors.DEFAULT_MAX_STEP_S,
    )


def run_inputs(context: _Context, case: int, run: int) -> tuple[RunInputs, FloatArray]:
    """Run ``run`` of case ``context.cases[case]``: its :class:`RunInputs` and the drawn
    values (zero for the slots that the case leaves at their nominal values)."""
    scenario, truth_dataset, slots = _setup(context.scenario_json)
    section = scenario.monte_carlo
    assert section is not None
    name = context.cases[case]
    draw = _draw(section.seed, run, slots)
    active = np.array([name in ("all", slot.source) for slot in slots], dtype=bool)
    if name == "none":
        active[:] = False
    true_values = np.where(active, draw.true_values, 0.0)
    nominal = simulation.sensor_block(scenario)
    parameter_errors: dict[str, float] = {}
    pickoff: dict[str, dict[str, float]] = {n: {} for n in instruments.INSTRUMENTS}
    misalignment: dict[str, list[float]] = {}
    for slot, value, on in zip(slots, true_values, active, strict=True):
        if not on:
            continue
        if slot.kind == "parameter":
            parameter_errors[slot.path] = float(value)
        elif slot.kind == "misalignment_rad":
            misalignment.setdefault(slot.path, [0.0, 0.0, 0.0])[slot.component] = float(value)
        else:
            pickoff[slot.path][slot.kind] = float(value)
    for n in instruments.INSTRUMENTS:
        gyro = n.startswith("G")
        if name in ("all", "noise"):
            noise = section.gyro_noise_std_rad if gyro else section.accelerometer_noise_std_rad
            pickoff[n]["noise_std_rad"] = noise
        if name in ("all", "quantization"):
            step = section.gyro_quantization_rad if gyro else section.accelerometer_quantization_rad
            pickoff[n]["quantization_rad"] = step
    errors = {n: instruments.PickoffErrors(**e) for n, e in pickoff.items()}
    # The noise of each instrument from its own stream of the run's noise seed, as
    # strapdown.instruments.apply_pickoff_errors draws it.
    standard_normal = None
    if any(error.noise_std_rad > 0.0 for error in errors.values()):
        samples = truth_dataset.sizes["time"]
        standard_normal = np.zeros((samples, 6))
        streams = instruments.instrument_streams(draw.noise_seed)
        for n, error in errors.items():
            if error.noise_std_rad > 0.0:
                standard_normal[:, _element(n)] = streams[n].standard_normal(samples)
    computer_block = nominal
    if section.computer == "drawn":
        computer_errors = {
            slot.path: float(value)
            for slot, value, on in zip(slots, draw.computer_values, active, strict=True)
            if on and slot.kind == "parameter"
        }
        computer_block = instruments.with_parameter_errors(nominal, computer_errors)
    by_element = sorted(errors, key=_element)
    inputs = RunInputs(
        true_block=(
            instruments.with_parameter_errors(nominal, parameter_errors)
            if parameter_errors or misalignment
            else None
        ),
        turns=instruments.element_turns(misalignment),
        pickoff=tuple(errors[n] for n in by_element),
        standard_normal=standard_normal,
        computer_block=computer_block,
    )
    return inputs, true_values


def run_cases(
    context: _Context, tasks: Sequence[tuple[int, int]], threads: int = 1
) -> list[dict[str, Any]]:
    """The runs ``tasks`` ((case, run) pairs) in one :func:`strapdown._core.evaluate_runs`
    batch on ``threads`` rayon threads: per run the error series (level, time, axis) of
    :data:`ERROR_SERIES` by short name, the final errors (level, axis) by their summary names,
    and the drawn values."""
    return _evaluate(
        context, tasks, [run_inputs(context, case, run) for case, run in tasks], threads
    )


def _evaluate(
    context: _Context,
    tasks: Sequence[tuple[int, int]],
    prepared: list[tuple[RunInputs, FloatArray]],
    threads: int,
) -> list[dict[str, Any]]:
    outputs = _core.evaluate_runs(
        _batch_truth(context.scenario_json), [inputs for inputs, _ in prepared], threads
    )
    return [
        {
            "case": case,
            "run": run,
            "draws": draws,
            **{short: output[variable] for short, variable in ERROR_SERIES.items()},
            **{name: output[name] for name in _FINAL_NAMES.values()},
        }
        for (case, run), (_, draws), output in zip(tasks, prepared, outputs, strict=True)
    ]


def run_case(context: _Context, case: int, run: int) -> dict[str, Any]:
    """Run ``run`` of case ``context.cases[case]`` alone (a batch of one, on one thread: the
    task of a Dask worker), as :func:`run_cases` gives it."""
    return run_cases(context, [(case, run)])[0]


# ---------------------------------------------------------------------------------------------
# The store


def _open_store(
    path: Path, context: _Context, scenario: Scenario, runs: int, t_s: FloatArray, resume: bool
) -> Any:
    import zarr

    section = scenario.monte_carlo
    assert section is not None
    slots = slots_of(section, scenario.instrument_errors)
    attributes = {
        "scenario": scenario.name,
        "scenario_digest": scenario.digest,
        "strapdown_version": __version__,
        "seed": section.seed,
        "runs": runs,
        "levels": list(section.levels),
        "cases": list(context.cases),
        "decimation": section.decimation,
        "draws": [slot.name for slot in slots],
    }
    if path.exists():
        if not resume:
            raise InvalidInputError(
                f"{path} exists; pass --resume to complete it or choose another -o folder"
            )
        group: Any = zarr.open_group(str(path), mode="r+")
        stored = dict(group.attrs)
        for key, value in attributes.items():
            if key != "strapdown_version" and stored.get(key) != value:
                raise InvalidInputError(
                    f"cannot resume {path}: its {key} is {stored.get(key)!r}, this job's is "
                    f"{value!r}"
                )
        return group
    new_group: Any = zarr.open_group(str(path), mode="w")
    group = new_group
    group.attrs.update(attributes)
    cases, levels, times = len(context.cases), len(section.levels), len(t_s)
    group.create_array("t_s", data=t_s)
    for short in ERROR_SERIES:
        group.create_array(
            ERROR_SERIES[short],
            shape=(cases, runs, levels, times, 3),
            chunks=(1, 1, levels, times, 3),
            dtype="float64",
            fill_value=np.nan,
        )
        group.create_array(
            _FINAL_NAMES[short],
            shape=(cases, runs, levels, 3),
            chunks=(1, 1, levels, 3),
            dtype="float64",
            fill_value=np.nan,
        )
    group.create_array(
        "draws",
        shape=(cases, runs, max(len(slots), 1)),
        chunks=(1, 1, max(len(slots), 1)),
        dtype="float64",
        fill_value=np.nan,
    )
    group.create_array("done", shape=(cases, runs), chunks=(1, 1), dtype="bool", fill_value=False)
    return group


def _write(group: Any, result: dict[str, Any]) -> None:
    case, run = result["case"], result["run"]
    for short, variable in ERROR_SERIES.items():
        group[variable][case, run] = result[short]
        group[_FINAL_NAMES[short]][case, run] = result[_FINAL_NAMES[short]]
    draws = result["draws"]
    if draws.size:
        group["draws"][case, run] = draws
    # Last: a run is done only once all its data are in the store.
    group["done"][case, run] = True


# ---------------------------------------------------------------------------------------------
# Execution


def _in_process(
    context: _Context, tasks: list[tuple[int, int]], threads: int
) -> Iterator[dict[str, Any]]:
    """The runs in batches on a rayon pool of ``threads`` threads. One helper thread holds the
    batch in flight, so that this thread draws the next batch and writes the last one's results
    meanwhile (the core releases the GIL)."""
    size = 4 * threads
    batches = [tasks[k : k + size] for k in range(0, len(tasks), size)]
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as runner:
        running: concurrent.futures.Future[list[dict[str, Any]]] | None = None
        for batch in batches:
            prepared = [run_inputs(context, case, run) for case, run in batch]
            following = runner.submit(_evaluate, context, batch, prepared, threads)
            if running is not None:
                yield from running.result()
            running = following
        if running is not None:
            yield from running.result()


def _dask(
    context: _Context, tasks: list[tuple[int, int]], workers: int | None, scheduler: str | None
) -> Iterator[dict[str, Any]]:
    import distributed

    engine: Any = distributed  # untyped
    Client, LocalCluster, as_completed = engine.Client, engine.LocalCluster, engine.as_completed

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=50,
        )
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        futures = [
            client.submit(run_case, context, case, run, key=f"strapdown-mc-{case}-{run}", retries=3)
            for case, run in tasks
        ]
        for future in as_completed(futures):
            yield future.result()
            future.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


@dataclass
class MonteCarloResult:
    """A finished study: the store's path, the statistics of :func:`statistics` (the summary
    and the per-time-step Dataset ``per_time``) and the count of runs computed now."""

    store: Path
    summary: dict[str, Any] = field(default_factory=dict)
    computed: int = 0
    per_time: xr.Dataset | None = None


def _validated(scenario: Scenario) -> MonteCarloSection:
    if scenario.truth is None:
        raise ScenarioError(f"scenario {scenario.name!r} has no [truth] section to draw on")
    section = scenario.monte_carlo
    if section is None:
        raise ScenarioError(f"scenario {scenario.name!r} has no [monte_carlo] table")
    errors = scenario.instrument_errors
    if errors is not None and (
        errors.parameter_errors
        or any(
            entry.model_dump() != type(entry)().model_dump()
            for entry in errors.by_instrument().values()
        )
    ):
        raise ScenarioError(
            f"scenario {scenario.name!r}: a Monte Carlo study draws its errors "
            "([[monte_carlo.draws]] or [[instrument_errors.draws]]); the fixed errors of "
            "[instrument_errors] (parameter_errors, G1 … A3) must be left off"
        )
    return section


def montecarlo(
    scenario: Scenario,
    directory: Path | str,
    *,
    runs: int | None = None,
    seed: int | None = None,
    budget: bool = False,
    threads: int = 1,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> MonteCarloResult:
    """Runs the Monte Carlo study of ``scenario``'s ``[monte_carlo]`` table into
    ``directory/runs.zarr`` and returns its statistics.

    Parameters
    ----------
    scenario
        A ``[truth]`` scenario with a ``[monte_carlo]`` table.
    directory
        Output folder (made if missing).
    runs, seed
        Override the table's ``runs`` (N ≥ 1) and ``seed``.
    budget
        Also run every error source alone on the same draws (the error budget).
    threads
        In-process rayon threads (when neither ``workers`` nor ``scheduler`` is given).
    workers, scheduler
        A Dask ``LocalCluster`` of ``workers`` processes, or the scheduler at ``scheduler``.
    resume
        Complete an existing store made with the same scenario, seed, N and cases.
    progress
        Called with (runs done, runs to do) after each run.
    """
    section = _validated(scenario)
    overrides: dict[str, Any] = {}
    if runs is not None:
        if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
            raise InvalidInputError(f"runs must be an integer ≥ 1, got {runs!r}")
        overrides["runs"] = runs
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
        overrides["seed"] = seed
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise InvalidInputError(f"threads must be an integer ≥ 1, got {threads!r}")
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise InvalidInputError(f"workers must be an integer ≥ 1, got {workers!r}")
    if workers is not None and scheduler is not None:
        raise InvalidInputError("give --workers or --scheduler, not both")
    if overrides:
        data = scenario.model_dump(mode="json", by_alias=True)
        data["monte_carlo"].update(overrides)
        scenario = Scenario.model_validate(data)
        section = _validated(scenario)
    slots = slots_of(section, scenario.instrument_errors)
    cases = ("all", *(("none", *_sources(section, slots)) if budget else ()))
    scenario_json = json.dumps(scenario.model_dump(mode="json", by_alias=True))
    context = _Context(scenario_json, cases)
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    store_path = folder / "runs.zarr"
    n = section.runs
    t_s = _stored_times(scenario)
    group = _open_store(store_path, context, scenario, n, t_s, resume)
    done = np.asarray(group["done"][...])
    # The case "none" (no error at all) is the same in every run: run 0 only.
    tasks = [
        (c, r)
        for c in range(len(cases))
        for r in range(1 if cases[c] == "none" else n)
        if not done[c, r]
    ]
    if workers is None and scheduler is None:
        results: Iterable[dict[str, Any]] = _in_process(context, tasks, threads)
    else:
        results = _dask(context, tasks, workers, scheduler)
    for count, result in enumerate(results, start=1):
        _write(group, result)
        if progress is not None:
            progress(count, len(tasks))
    summary, per_time = statistics(store_path)
    return MonteCarloResult(store_path, summary, len(tasks), per_time)


def _stored_times(scenario: Scenario) -> FloatArray:
    """The navigation output's times at the study's decimation (those of every run)."""
    section = scenario.monte_carlo
    assert section is not None
    indices = _output_indices(scenario.sampling.sample_count, section.decimation)
    times: FloatArray = indices / scenario.sampling.rate_hz
    return times


# ---------------------------------------------------------------------------------------------
# Statistics


def _moments(values: FloatArray, axis: int = 0) -> dict[str, Any]:
    return {
        "mean": np.mean(values, axis=axis),
        "std": np.std(values, axis=axis, ddof=1)
        if values.shape[axis] > 1
        else np.zeros_like(np.mean(values, axis=axis)),
        "rms": np.sqrt(np.mean(values**2, axis=axis)),
        "p50": np.percentile(values, 50, axis=axis),
        "p95": np.percentile(values, 95, axis=axis),
        "p99": np.percentile(values, 99, axis=axis),
    }


def _final(values: FloatArray) -> dict[str, float]:
    moments = _moments(values)
    return {key: float(moments[key]) for key in ("mean", "std", "rms", "p50", "p95", "p99")}


def statistics(store_path: Path) -> tuple[dict[str, Any], xr.Dataset]:
    """The statistics of a store (runs not done are left out and counted): the summary, per
    level the final error norms' ``{mean, std, rms, p50, p95, p99}``, horizontal CEP50/CEP95
    and SEP50 of the final position (m), and with budget cases the error budget of the final
    position; and the per-time-step statistics (level, time[, axis]) as a Dataset (the command
    writes it as ``statistics.nc``: this numerical module writes no result file)."""
    import zarr

    group: Any = zarr.open_group(str(store_path), mode="r")
    attrs: dict[str, Any] = dict(group.attrs)
    levels, cases = attrs["levels"], attrs["cases"]
    done = np.asarray(group["done"][...])
    t_s = np.asarray(group["t_s"][...])
    summary: dict[str, Any] = {
        "scenario": attrs["scenario"],
        "scenario_digest": attrs["scenario_digest"],
        "strapdown_version": attrs["strapdown_version"],
        "seed": attrs["seed"],
        "runs": attrs["runs"],
        "runs_done": int(done[0].sum()),
        "statistics": {},
    }
    complete = done[0]
    per_time: dict[str, Any] = {}
    for li, level in enumerate(levels):
        level_stats: dict[str, Any] = {}
        for short, variable in ERROR_SERIES.items():
            series = np.asarray(group[variable][0, :, li])[complete]
            norms = np.linalg.norm(series, axis=2)
            level_stats[_FINAL_NAMES[short]] = _final(norms[:, -1])
            for stat, value in _moments(norms).items():
                per_time[f"{variable.replace('_error_', '_error_norm_')}_{stat}"] = (
                    ("level", "time"),
                    value,
                    li,
                )
            for stat, value in _moments(series).items():
                per_time[f"{variable}_{stat}"] = (("level", "time", "axis"), value, li)
        final_position = np.asarray(group["final_position_error_m"][0, :, li])[complete]
        horizontal = np.hypot(final_position[:, 0], final_position[:, 2])
        spherical = np.linalg.norm(final_position, axis=1)
        level_stats["cep50_m"] = float(np.percentile(horizontal, 50))
        level_stats["cep95_m"] = float(np.percentile(horizontal, 95))
        level_stats["sep50_m"] = float(np.percentile(spherical, 50))
        summary["statistics"][level] = level_stats
        if len(cases) > 1:
            summary.setdefault("budget", {})[level] = _budget(group, cases, li, done)
    return summary, _per_time_dataset(per_time, levels, t_s)


def _budget(group: Any, cases: list[str], li: int, done: Any) -> dict[str, Any]:
    """Each source's RMS contribution to the final position error (its runs' final error minus
    that of the error-free run, RMS over the runs), their RSS and the all-sources one."""
    nominal = np.asarray(group["final_position_error_m"][cases.index("none"), 0, li])
    rms: dict[str, float] = {}
    for ci, case in enumerate(cases):
        if case == "none":
            continue
        final = np.asarray(group["final_position_error_m"][ci, :, li])[done[ci]] - nominal
        rms[case] = float(np.sqrt(np.mean(np.sum(final**2, axis=1)))) if len(final) else math.nan
    sources = {case: value for case, value in rms.items() if case != "all"}
    ranking = sorted(sources, key=lambda case: -sources[case])
    return {
        "rms_final_position_error_m": sources,
        "rss_m": float(math.sqrt(sum(v * v for v in sources.values()))),
        "all_sources_m": rms["all"],
        "nominal_final_position_error_m": float(np.linalg.norm(nominal)),
        "ranking": ranking,
    }


def _per_time_dataset(per_time: dict[str, Any], levels: list[str], t_s: FloatArray) -> xr.Dataset:
    arrays: dict[str, Any] = {}
    for name, (dims, value, li) in per_time.items():
        if name not in arrays:
            arrays[name] = (dims, np.full((len(levels), *value.shape), np.nan))
        arrays[name][1][li] = value
    return xr.Dataset(
        arrays,
        coords={"level": levels, "t_s": ("time", t_s, {"units": "s"}), "axis": ["x", "y", "z"]},
    )


class _CallableModule(types.ModuleType):
    """The module's type: ``strapdown.montecarlo(...)``, the call that issue 14 names, is
    :func:`montecarlo`; every other name of the module stays an attribute, as before."""

    def __call__(self, *args: Any, **kwargs: Any) -> MonteCarloResult:
        return montecarlo(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

"""One pass down (issue 11 item 7) in bounded memory (issue 12, "Long runs in bounded memory"):
a scenario becomes a resolved :class:`RunPlan` (every default filled in, validated once), and
:func:`run_plan` takes the plan through its stages — truth (spec sections 1, 6, 7), instruments
(section 3, with the errors of :mod:`strapdown.instruments`), compensation and navigation
(sections 4 to 8, :class:`strapdown.navigation.AngleNavigator` at each level) and the errors
against the truth (:mod:`strapdown.evaluation`) — chunk by chunk, each stage called once per
chunk from one place.

Every stage streams: the truth is pointwise (its quaternion's sign carried from chunk to chunk),
the forward model keeps its integrator state and the few samples its interpolant needs
(``strapdown._core.ForwardModel``), the pick-off noise draws from streams that persist across
chunks, and the navigators are fed chunk by chunk. Only the kept output rows (every
``decimation``-th sample and the last) are held, so memory follows the output, not the duration;
the numbers are bit for bit those of a single chunk (``tests/test_pipeline.py``).
"""

from __future__ import annotations

import json
import math
import threading
from collections.abc import Callable, Hashable, Iterator, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
import xarray as xr

from strapdown import __version__, _core, earth, instruments, sensors, truth
from strapdown._resources import check_expected_size
from strapdown._validation import FloatArray
from strapdown.errors import InvalidInputError, RunStoppedError
from strapdown.evaluation import (
    NO_ERRORS,
    InstrumentErrors,
    LevelComparison,
    LevelErrors,
    PendulumStabilityWatch,
    Readings,
    _combined,
    unstable_pendulum_flags,
)
from strapdown.navigation import AngleNavigator, AttitudeMethod, NavigationConfig, VerticalAiding
from strapdown.sensors import LEVELS, CompensationLevel, SensorBlock

__all__ = [
    "CHUNK_SAMPLES",
    "AngleLawPlan",
    "RunPlan",
    "StopRequestedError",
    "check_resources",
    "run_plan",
]

CHUNK_SAMPLES = 20_000
"""Input samples per chunk: large enough that the per-chunk overhead is small, small enough that
a chunk's arrays (about 10 MB of truth at this size) stay well below the kept output of a long
run, and that a stop request is seen within a fraction of a second."""

_TIME_TOLERANCE_S = 1e-9
_OUTPUT_ROW_BYTES = 8 * (_core.OUTPUT_WIDTH + 60)
"""Bytes per kept output row, over-estimated: the navigation row, the truth's variables, the
readings and the errors (float64), for the resource check."""
_FILE_ROW_BYTES = 24 * (_core.OUTPUT_WIDTH + 12)
"""Bytes per kept row in the result files (CSV text, MAT, NetCDF), over-estimated."""


@dataclass(frozen=True)
class AngleLawPlan:
    """One sensor-angle law of an ``[angles]`` scenario: ``amplitude_rad · sin(frequency_rad_s
    · t + phase_rad)``."""

    amplitude_rad: float
    frequency_rad_s: float
    phase_rad: float


_BETA_KEYS = ("beta_x", "beta_y", "beta_z")
_PHI_KEYS = ("phi_x", "phi_y", "phi_z")


@dataclass(frozen=True)
class RunPlan:
    """A run with every value in force: what :func:`run_plan` needs and nothing left to
    default. Build one with :meth:`of_scenario` or :meth:`of_truth`; :meth:`description` is the
    plan as JSON-ready data (summary.json's ``run_plan``).

    ``source`` is ``"angles"`` (the sensor-angle laws ``angle_laws`` are the readings) or
    ``"truth"`` (``trajectory`` flown through the instruments ``true_block`` with ``errors``).
    The times are ``k / rate_hz`` for k = 0 … ``sample_count`` − 1 (a replay: the file's own).
    Each of ``levels`` navigates the same readings with ``navigation`` and the navigation
    computer's description of the block, ``computer_block``.
    """

    name: str
    source: Literal["angles", "truth"]
    rate_hz: float
    duration_s: float
    sample_count: int
    levels: tuple[CompensationLevel, ...]
    navigation: NavigationConfig
    computer_block: SensorBlock
    true_block: SensorBlock
    errors: InstrumentErrors = NO_ERRORS
    max_step_s: float = sensors.DEFAULT_MAX_STEP_S
    angle_laws: Mapping[str, AngleLawPlan] = field(default_factory=dict)
    trajectory: truth.TrajectoryKind | truth.Waypoints | truth.Replay | None = None
    truth_parameters: Mapping[str, float] = field(default_factory=dict)
    chunk_samples: int = CHUNK_SAMPLES
    provenance: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.levels or any(level not in LEVELS for level in self.levels):
            raise InvalidInputError(
                f"levels must be a non-empty subset of {list(LEVELS)}, got {self.levels}"
            )
        if self.sample_count < 3:
            raise InvalidInputError(
                f"duration_s = {self.duration_s} s at rate_hz = {self.rate_hz} Hz gives "
                f"{self.sample_count} samples; at least 3 are needed"
            )
        if isinstance(self.chunk_samples, bool) or not (
            isinstance(self.chunk_samples, int) and self.chunk_samples >= 8
        ):
            raise InvalidInputError(
                f"chunk_samples must be an integer >= 8, got {self.chunk_samples!r}"
            )

    @classmethod
    def of_scenario(
        cls,
        scenario: Any,
        *,
        levels: tuple[CompensationLevel, ...] | None = None,
        errors: InstrumentErrors | None = None,
        chunk_samples: int = CHUNK_SAMPLES,
    ) -> RunPlan:
        """The plan of a validated :class:`strapdown.scenario.Scenario` at ``levels`` (default
        its own level); ``errors`` replaces its ``[instrument_errors]``."""
        from strapdown import simulation  # the scenario's readers

        chosen = (scenario.compensation.level,) if levels is None else levels
        provenance = {
            "scenario": scenario.name,
            "scenario_digest": scenario.digest,
            "strapdown_version": __version__,
        }
        block = simulation.sensor_block(scenario)
        sampling = scenario.sampling
        if scenario.truth is not None:
            return cls.of_truth(
                scenario.truth.trajectory(),
                name=scenario.name,
                rate_hz=sampling.rate_hz,
                duration_s=sampling.duration_s,
                levels=chosen,
                true_block=block,
                errors=simulation.instrument_errors(scenario) if errors is None else errors,
                decimation=scenario.outputs.decimation,
                attitude_method=scenario.navigation.attitude_method,
                vertical_aiding=scenario.aiding.vertical_aiding(),
                **simulation.earth_fields(scenario),
                parameters=scenario.truth.parameters,
                chunk_samples=chunk_samples,
                provenance=provenance,
            )
        navigation = NavigationConfig(
            **simulation.initial_fields(scenario),
            gravity_model=scenario.earth.gravity_model,
            gravity_file=scenario.earth.gravity_file,
            gravity_degree=scenario.earth.gravity_degree,
            earth_rotation=scenario.earth.rotation,
            decimation=scenario.outputs.decimation,
            attitude_method=scenario.navigation.attitude_method,
            vertical_aiding=scenario.aiding.vertical_aiding(),
        )
        laws = {
            key: AngleLawPlan(law.amplitude_rad, law.frequency_rad_s, law.phase_rad)
            for key, law in scenario.angles.laws().items()
        }
        return cls(
            name=scenario.name,
            source="angles",
            rate_hz=sampling.rate_hz,
            duration_s=sampling.duration_s,
            sample_count=sampling.sample_count,
            levels=chosen,
            navigation=navigation,
            computer_block=block,
            true_block=block,
            angle_laws=laws,
            chunk_samples=chunk_samples,
            provenance=provenance,
        )

    @classmethod
    def of_truth(
        cls,
        trajectory: truth.TrajectoryKind | truth.Waypoints | truth.Replay,
        *,
        rate_hz: float,
        duration_s: float | None = None,
        levels: tuple[CompensationLevel, ...] = LEVELS,
        block: SensorBlock | None = None,
        true_block: SensorBlock | None = None,
        errors: InstrumentErrors = NO_ERRORS,
        decimation: int = 1,
        attitude_method: AttitudeMethod = "rotation-vector",
        vertical_aiding: VerticalAiding | None = None,
        max_step_s: float = sensors.DEFAULT_MAX_STEP_S,
        launch_site: earth.Site = earth.KHARKIV,
        ellipsoid: str = "krasovsky_triaxial",
        gravity_model: earth.GravityModelName = "maccullagh",
        earth_rotation: bool = False,
        gravity_file: str | None = None,
        gravity_degree: int | None = None,
        parameters: Mapping[str, float] | None = None,
        name: str = "",
        chunk_samples: int = CHUNK_SAMPLES,
        provenance: Mapping[str, str] | None = None,
    ) -> RunPlan:
        """The plan of a truth flown through the instruments (the arguments of
        :func:`strapdown.evaluation.compare_levels`, and ``vertical_aiding``, the scenario's
        ``[aiding]``); the navigation starts from the truth's first state, configured like the
        truth."""
        from strapdown.evaluation import _block, sample_truth, truth_navigation_config

        if not levels or any(level not in LEVELS for level in levels):
            raise InvalidInputError(
                f"levels must be a non-empty subset of {list(LEVELS)}, got {levels}"
            )
        if not isinstance(errors, InstrumentErrors):
            raise InvalidInputError(f"errors must be an InstrumentErrors, got {errors!r}")
        instruments_block = _block(true_block, "true_block")
        computer_block = instruments.with_parameter_errors(
            instruments_block if block is None else _block(block, "block"),
            errors.parameter_errors,
        )
        # The span and the first state, checked once.
        if isinstance(trajectory, truth.Replay):
            head = sample_truth(
                trajectory,
                rate_hz=rate_hz,
                duration_s=duration_s,
                launch_site=launch_site,
                ellipsoid=ellipsoid,
                gravity_model=gravity_model,
                earth_rotation=earth_rotation,
                gravity_file=gravity_file,
                gravity_degree=gravity_degree,
                parameters=parameters,
            )
            # Flown at the file's own samples, cut at duration_s: the plan holds the cut.
            trajectory = truth.Replay(head, trajectory.source)
            file_t_s = head["t_s"].to_numpy()
            count = int(file_t_s.size)
            span_s = float(file_t_s[-1] - file_t_s[0])
        else:
            span_s = _span_s(trajectory, duration_s, rate_hz)
            count = math.floor(span_s * rate_hz + 1e-9) + 1
            if count < 3:
                raise InvalidInputError(
                    f"duration_s = {span_s} s at rate_hz = {rate_hz} Hz gives {count} samples; "
                    "at least 3 are needed"
                )
            head = sample_truth(
                trajectory,
                rate_hz=rate_hz,
                duration_s=2.0 / rate_hz,
                launch_site=launch_site,
                ellipsoid=ellipsoid,
                gravity_model=gravity_model,
                earth_rotation=earth_rotation,
                gravity_file=gravity_file,
                gravity_degree=gravity_degree,
                parameters=parameters,
            )
        navigation = truth_navigation_config(head, decimation, attitude_method, vertical_aiding)
        return cls(
            name=name,
            source="truth",
            rate_hz=float(rate_hz),
            duration_s=span_s,
            sample_count=count,
            levels=tuple(levels),
            navigation=navigation,
            computer_block=computer_block,
            true_block=instruments_block,
            errors=errors,
            max_step_s=max_step_s,
            trajectory=trajectory,
            truth_parameters=dict(parameters or {}),
            chunk_samples=chunk_samples,
            provenance=dict(provenance or {}),
        )

    @property
    def decimation(self) -> int:
        """Every ``decimation``-th sample is kept (and the last)."""
        return self.navigation.decimation

    @property
    def kept_rows(self) -> int:
        """Output rows per level: every ``decimation``-th sample and the last."""
        return -(-self.sample_count // self.decimation) + (
            1 if (self.sample_count - 1) % self.decimation else 0
        )

    def description(self) -> dict[str, Any]:
        """The plan as JSON-ready data: every value in force, defaults included."""
        trajectory: Any = None
        if isinstance(self.trajectory, str):
            trajectory = self.trajectory
        elif isinstance(self.trajectory, truth.Replay):
            trajectory = {"replay": self.trajectory.source}
        elif isinstance(self.trajectory, truth.Waypoints):
            trajectory = {"waypoints": int(self.trajectory.t_s.size)}
        return {
            "name": self.name,
            "source": self.source,
            "rate_hz": self.rate_hz,
            "duration_s": self.duration_s,
            "sample_count": self.sample_count,
            "levels": list(self.levels),
            "navigation": self.navigation.attributes(),
            "true_block": _block_description(self.true_block),
            "computer_block": _block_description(self.computer_block),
            "instrument_errors": json.loads(self.errors.description()),
            "max_step_s": self.max_step_s,
            "angle_laws": {key: asdict(law) for key, law in self.angle_laws.items()},
            "trajectory": trajectory,
            "truth_parameters": self._truth_parameters(),
            "chunk_samples": self.chunk_samples,
            "kept_rows": self.kept_rows,
        }

    def _truth_parameters(self) -> dict[str, float]:
        if isinstance(self.trajectory, str) and self.trajectory in truth.PARAMETERS:
            return {**truth.PARAMETERS[self.trajectory], **self.truth_parameters}
        return dict(self.truth_parameters)

    def times(self, start: int, stop: int) -> FloatArray:
        """The sample times (s) of samples ``start`` to ``stop`` (exclusive)."""
        if isinstance(self.trajectory, truth.Replay):
            file_t_s: FloatArray = np.ascontiguousarray(
                self.trajectory.dataset["t_s"].to_numpy()[start:stop]
            )
            return file_t_s
        return np.arange(start, stop, dtype=np.float64) / self.rate_hz

    @property
    def sample_interval_s(self) -> float:
        """The even sample interval (s): the one the batch check of the whole run gives."""
        last, first = self.times(self.sample_count - 1, self.sample_count)[0], 0.0
        if isinstance(self.trajectory, truth.Replay):
            first = float(self.times(0, 1)[0])
        return float((last - first) / (self.sample_count - 1))


def _span_s(
    trajectory: truth.TrajectoryKind | truth.Waypoints | truth.Replay,
    duration_s: float | None,
    rate_hz: float,
) -> float:
    from strapdown._validation import finite_scalar

    rate_hz = finite_scalar(rate_hz, "rate_hz")
    if not rate_hz > 0.0:
        raise InvalidInputError(f"rate_hz must be > 0 Hz, got {rate_hz} Hz")
    if duration_s is None:
        if isinstance(trajectory, truth.Waypoints):
            duration_s = float(trajectory.t_s[-1])
        elif isinstance(trajectory, str) and trajectory in truth.PARAMETERS:
            duration_s = truth.DEFAULT_DURATION_S[trajectory]
    return finite_scalar(duration_s, "duration_s")


def _block_description(block: SensorBlock) -> dict[str, Any]:
    return {
        "gyros": [asdict(gyro) for gyro in block.gyros],
        "accelerometers": [asdict(accelerometer) for accelerometer in block.accelerometers],
        "assumptions": list(block.assumptions),
    }


def check_resources(plan: RunPlan, folder: Path | None = None) -> None:
    """Refuses a plan whose kept output would not fit: the rows held in memory against the
    memory available, and the result files against the free space of ``folder``'s file system
    (when given). The message names the keys that set the size."""
    rows = plan.kept_rows * len(plan.levels)
    check_expected_size(
        f"the run keeps {rows} output rows (sample_count {plan.sample_count} / decimation "
        f"{plan.decimation})",
        rows * _OUTPUT_ROW_BYTES,
        rows * _FILE_ROW_BYTES,
        folder,
        "raise outputs.decimation or lower sampling.duration_s or sampling.rate_hz",
    )


class StopRequestedError(Exception):
    """A stop was requested (a signal) between chunks."""


# --- stages -------------------------------------------------------------------------------


def _truth_stage(
    plan: RunPlan, start: int, stop: int, previous_q_ib: FloatArray | None
) -> xr.Dataset:
    """The truth at samples ``start`` to ``stop``: sampled there (every kind is pointwise), its
    quaternion's sign continued from the sample before (``previous_q_ib``)."""
    trajectory = plan.trajectory
    assert trajectory is not None
    if isinstance(trajectory, truth.Replay):
        return truth.sample(trajectory).isel(time=slice(start, stop))
    config = plan.navigation
    dataset = truth.sample(
        trajectory,
        plan.times(start, stop),
        launch_site=config.launch_site,
        ellipsoid=config.shape,
        gravity_model=config.gravity_model,
        earth_rotation=config.earth_rotation,
        gravity_file=config.gravity_file,
        gravity_degree=config.gravity_degree,
        **dict(plan.truth_parameters),
    )
    if previous_q_ib is not None:
        q = dataset["q_ib"].to_numpy()
        # The core keeps q's sign continuous from [1, 0, 0, 0] at the chunk's start; the run's
        # chain would have continued from the sample before, which flips the whole chunk or not.
        dot = 0.0
        for a, b in zip(q[0], previous_q_ib, strict=True):
            dot += float(a) * float(b)
        if dot < 0.0:
            dataset["q_ib"] = dataset["q_ib"].copy(data=-q)
    return dataset


class _Forward:
    """The instruments' forward model over the run, chunk by chunk: one streaming model of the
    whole block, each misaligned instrument feeling the motion in its own turned axes (as
    :func:`strapdown.sensors.deflection_angles` with ``misalignment_rad``)."""

    def __init__(self, plan: RunPlan) -> None:
        self._model = _core.ForwardModel(
            plan.true_block,
            "full",
            plan.max_step_s,
            False,
            instruments.element_turns(plan.errors.misalignment_rad),
        )
        self._block = plan.true_block
        # The truth's ω and W fed but not yet read out (the readings lag a few samples), for the
        # stability flag of each reading.
        self._pending_omega: FloatArray = np.zeros((0, 3))
        self._pending_w: FloatArray = np.zeros((0, 3))
        self.stability = PendulumStabilityWatch(plan.true_block)

    @property
    def next_sample(self) -> int:
        """Index in the run of the first reading the next chunk completes."""
        next_sample: int = self._model.next_sample
        return next_sample

    def readings(
        self,
        t_s: FloatArray,
        chunk: xr.Dataset | None,
        errors: InstrumentErrors,
        streams: dict[str, np.random.Generator],
    ) -> Readings:
        """The readings the chunk ``chunk`` of the truth at ``t_s`` completes (None: the run's
        end), with the pick-off errors drawn from ``streams``."""
        if chunk is None:
            beta_rad, phi_rad, _, flags = self._model.finish()
            omega = w = np.zeros((0, 3))
        else:
            omega = chunk["omega_b_rad_s"].to_numpy()
            w = chunk["w_b_m_s2"].to_numpy()
            beta_rad, phi_rad, _, flags = self._model.feed(
                t_s,
                *(
                    np.ascontiguousarray(a)
                    for a in (omega, chunk["omega_dot_b_rad_s2"].to_numpy(), w)
                ),
            )
        self.stability.update(t_s, omega, w)
        omega_all = np.concatenate([self._pending_omega, omega])
        w_all = np.concatenate([self._pending_w, w])
        count = phi_rad.shape[0]
        self._pending_omega, self._pending_w = omega_all[count:], w_all[count:]
        flags = flags | unstable_pendulum_flags(
            omega_all[:count], w_all[:count], phi_rad, self._block
        )
        beta_rad, phi_rad = instruments.apply_pickoff_errors(
            beta_rad, phi_rad, errors.pickoff, errors.seed, streams=streams
        )
        return Readings(beta_rad, phi_rad, flags)


def _angle_stage(plan: RunPlan, t_s: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The sensor-angle laws of an ``[angles]`` plan at ``t_s``."""

    def at(keys: tuple[str, str, str]) -> FloatArray:
        laws = plan.angle_laws
        return np.ascontiguousarray(
            np.column_stack(
                [
                    laws[key].amplitude_rad
                    * np.sin(laws[key].frequency_rad_s * t_s + laws[key].phase_rad)
                    for key in keys
                ]
            )
        )

    return at(_BETA_KEYS), at(_PHI_KEYS)


def _kept(plan: RunPlan, start: int, stop: int) -> npt.NDArray[np.intp]:
    """Positions within samples ``start`` to ``stop`` of the kept ones."""
    index = np.arange(start, stop)
    keep = (index % plan.decimation == 0) | (index == plan.sample_count - 1)
    return np.flatnonzero(keep)


@dataclass
class _Kept:
    """The kept rows so far of the truth and the readings (at the kept samples). The truth is
    kept as arrays per chunk and made one Dataset at the end: a Dataset per chunk (and their
    concatenation) cost about 10 KB of objects each, 18 MB over a 10 h run's 1800 chunks."""

    truth: list[dict[str, np.ndarray[Any, Any]]] = field(default_factory=list)
    truth_layout: xr.Dataset | None = None
    beta_rad: list[FloatArray] = field(default_factory=list)
    phi_rad: list[FloatArray] = field(default_factory=list)
    flags: list[npt.NDArray[np.uint32]] = field(default_factory=list)

    def add_truth(self, chunk: xr.Dataset, positions: npt.NDArray[np.intp]) -> None:
        """Keeps the truth rows of ``chunk`` at ``positions``."""
        if self.truth_layout is None:
            self.truth_layout = chunk.isel(time=slice(0, 0))
        self.truth.append(
            {
                str(name): variable.values[positions]
                for name, variable in chunk.variables.items()
                if "time" in variable.dims
            }
        )

    def truth_dataset(self) -> xr.Dataset:
        """Every kept truth row, laid out as the truth's chunks."""
        layout = self.truth_layout
        assert layout is not None  # only called once a chunk was kept
        arrays = {
            name: np.concatenate([rows[name] for rows in self.truth]) for name in self.truth[0]
        }

        def variable(name: Hashable) -> Any:
            of = layout.variables[name]
            return (of.dims, arrays[str(name)], of.attrs) if str(name) in arrays else of

        return xr.Dataset(
            {name: variable(name) for name in layout.data_vars},
            coords={name: variable(name) for name in layout.coords},
            attrs=layout.attrs,
        )

    def readings(self) -> Readings:
        return Readings(
            np.concatenate(self.beta_rad) if self.beta_rad else np.zeros((0, 3)),
            np.concatenate(self.phi_rad) if self.phi_rad else np.zeros((0, 3)),
            np.concatenate(self.flags) if self.flags else np.zeros(0, np.uint32),
        )


def _chunks(plan: RunPlan) -> Iterator[tuple[int, int]]:
    for start in range(0, plan.sample_count, plan.chunk_samples):
        yield start, min(start + plan.chunk_samples, plan.sample_count)


def run_plan(
    plan: RunPlan,
    *,
    should_stop: Callable[[], bool] | None = None,
    stop_event: threading.Event | None = None,
) -> LevelComparison:
    """Runs ``plan`` chunk by chunk through its stages and returns the runs by level (with the
    errors against the truth and their summaries for a truth plan).

    Between chunks, ``should_stop()`` (or a set ``stop_event``) ends the run with
    :class:`StopRequestedError`. A level whose navigation stops raises
    :class:`RunStoppedError` whose ``partial`` is that level's result so far (with the truth,
    readings and errors when there is a truth).
    """

    def stop_requested() -> bool:
        return (stop_event is not None and stop_event.is_set()) or (
            should_stop is not None and should_stop()
        )

    navigators = {
        level: AngleNavigator(
            plan.sample_interval_s, plan.computer_block, level=level, config=plan.navigation
        )
        for level in plan.levels
    }
    kept = _Kept()
    forward = _Forward(plan) if plan.source == "truth" else None
    streams = instruments.instrument_streams(plan.errors.seed)
    pending_t_s: list[FloatArray] = []  # truth samples whose readings the forward model holds
    previous_q: FloatArray | None = None
    truth_attrs: dict[str, Any] = {}
    try:
        for start, stop in _chunks(plan):
            if stop_requested():
                raise StopRequestedError()
            t_s = plan.times(start, stop)
            positions = _kept(plan, start, stop)
            if forward is None:
                beta_rad, phi_rad = _angle_stage(plan, t_s)
                kept.beta_rad.append(beta_rad[positions])
                kept.phi_rad.append(phi_rad[positions])
                _feed(navigators, t_s, beta_rad, phi_rad)
                continue
            chunk = _truth_stage(plan, start, stop, previous_q)
            previous_q = chunk["q_ib"].to_numpy()[-1]
            truth_attrs = dict(chunk.attrs)
            kept.add_truth(chunk, positions)
            pending_t_s.append(t_s)
            _instrument_then_navigate(
                plan, forward, chunk, t_s, streams, pending_t_s, navigators, kept
            )
        if forward is not None:
            _instrument_then_navigate(
                plan, forward, None, np.zeros(0), streams, pending_t_s, navigators, kept
            )
    except RunStoppedError as error:
        if plan.source == "truth" and kept.truth:
            error.partial = _with_truth(plan, error.partial, kept, truth_attrs)
        raise
    if forward is not None:
        forward.stability.warn(stacklevel=3)
    runs: dict[str, xr.Dataset] = {
        level: navigator.result() for level, navigator in navigators.items()
    }
    if forward is None:
        readings = kept.readings()
        return LevelComparison({level: _with_angles(run, readings) for level, run in runs.items()})
    combined = {level: _with_truth(plan, run, kept, truth_attrs) for level, run in runs.items()}
    return LevelComparison(
        combined, tuple(LevelErrors.of(level, run) for level, run in combined.items())
    )


def _feed(
    navigators: dict[CompensationLevel, AngleNavigator],
    t_s: FloatArray,
    beta_rad: FloatArray,
    phi_rad: FloatArray,
) -> None:
    if t_s.size == 0:
        return
    for navigator in navigators.values():
        navigator.feed(t_s, beta_rad, phi_rad)


def _instrument_then_navigate(
    plan: RunPlan,
    forward: _Forward,
    chunk: xr.Dataset | None,
    t_s: FloatArray,
    streams: dict[str, np.random.Generator],
    pending_t_s: list[FloatArray],
    navigators: dict[CompensationLevel, AngleNavigator],
    kept: _Kept,
) -> None:
    """The readings this chunk completes (they lag the truth by a few samples), kept where the
    output is kept, and fed to every level."""
    first = forward.next_sample
    readings = forward.readings(t_s, chunk, plan.errors, streams)
    count = readings.beta_rad.shape[0]
    if count == 0:
        return
    waiting = np.concatenate(pending_t_s)
    times, rest = waiting[:count], waiting[count:]
    pending_t_s[:] = [rest] if rest.size else []
    positions = _kept(plan, first, first + count)
    kept.beta_rad.append(readings.beta_rad[positions])
    kept.phi_rad.append(readings.phi_rad[positions])
    kept.flags.append(readings.flags[positions])
    _feed(navigators, times, readings.beta_rad, readings.phi_rad)


def _with_angles(run: xr.Dataset, readings: Readings) -> xr.Dataset:
    count = run.sizes["time"]
    angle_attributes = {"frame": "B"}
    return run.assign(
        beta_rad=(
            ("time", "axis"),
            readings.beta_rad[:count],
            {**angle_attributes, "units": "rad", "long_name": "gyro deflection angles"},
        ),
        phi_rad=(
            ("time", "axis"),
            readings.phi_rad[:count],
            {**angle_attributes, "units": "rad", "long_name": "accelerometer deflection angles"},
        ),
    )


def _with_truth(
    plan: RunPlan, navigation: xr.Dataset, kept: _Kept, attrs: dict[str, Any]
) -> xr.Dataset:
    truth_dataset = kept.truth_dataset()
    truth_dataset.attrs.update(attrs, rate_hz=plan.rate_hz)
    readings = kept.readings()
    rows = min(truth_dataset.sizes["time"], readings.flags.size)
    truth_dataset = truth_dataset.isel(time=slice(0, rows))
    readings = Readings(readings.beta_rad[:rows], readings.phi_rad[:rows], readings.flags[:rows])
    return _combined(navigation, truth_dataset, readings, plan.errors)

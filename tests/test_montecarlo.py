"""Monte Carlo study (issue 14, :mod:`strapdown.montecarlo`): statistics against closed forms,
reproducibility across threads, Dask workers and a resume, a killed worker, the command.

Theory (static truth, Earth rotation off, ``naive`` level, where the reading of an
accelerometer angle φ gives W_i = k_Y φ / (m L)):

- a bias b on A1's angle gives an apparent-acceleration error δW = k_Y b / (m L) and a position
  error ½ δW t²; with b ~ N(0, σ_b²) the final position error norm r has E[r²] = σ², σ =
  ½ (k_Y / (m L)) σ_b t², so N·mean(r²)/σ² is χ²(N);
- white noise σ_n per sample on every accelerometer angle gives a velocity random walk of
  standard deviation (k_Y / (m L)) σ_n √(Δt · t) per axis; (N − 1) s² / σ² is χ²(N − 1).
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, cast

import numpy as np
import pytest
import zarr
from scipy.stats import chi2

from strapdown import _core, simulation
from strapdown import montecarlo as mc
from strapdown import scenario as sc
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.sensors import SensorBlock

_BASE = (
    sc.builtin_text("static")
    .replace("duration_s = 60.0", "duration_s = 4.0")
    .replace("rate_hz = 1000.0", "rate_hz = 100.0")
    .replace("rotation = true", "rotation = false")
    # The closed forms below are those of a free inertial navigation: no height aiding.
    .replace('vertical = "known-height"', 'vertical = "off"')
)
_ACCELEROMETER = SensorBlock.paper().accelerometers[0]
_W_PER_RAD = _ACCELEROMETER.spring_rate_n_m_rad / (_ACCELEROMETER.mass_kg * _ACCELEROMETER.arm_m)


def _scenario(table: str) -> sc.Scenario:
    return sc.parse_scenario(_BASE + "\n[monte_carlo]\n" + table, "test scenario")


def _chi2_interval(dof: int, probability: float = 0.999) -> tuple[float, float]:
    tail = (1.0 - probability) / 2.0
    return float(chi2.ppf(tail, dof)), float(chi2.ppf(1.0 - tail, dof))


def _study_and_nominal(study: sc.Scenario, tmp_path: Path) -> tuple[Any, Any]:
    """The study's store on two threads, and the error-free run at ``naive`` (whose own error,
    the level's model error, the tests take off each run's)."""
    result = mc.montecarlo(study, tmp_path, threads=2)
    store: Any = zarr.open_group(str(result.store), mode="r")
    nominal = simulation.truth_comparison(study, levels=("naive",)).runs["naive"]
    return store, nominal


def test_bias_at_rest_gives_half_b_t_squared(tmp_path: Path) -> None:
    sigma_b = 1e-5
    study = _scenario(
        f'runs = 500\nlevels = ["naive"]\ndecimation = 100\n'
        f'[[monte_carlo.draws]]\ntarget = "A1.bias_rad"\nsigma = {sigma_b}\n'
    )
    store, nominal = _study_and_nominal(study, tmp_path)
    final = (
        np.asarray(store["final_position_error_m"][0, :, 0])
        - nominal["position_error_m"].to_numpy()[-1]
    )
    duration_s = 4.0
    sigma_m = 0.5 * _W_PER_RAD * sigma_b * duration_s**2
    statistic = np.sum(np.sum(final**2, axis=1)) / sigma_m**2
    low, high = _chi2_interval(500)
    assert low < statistic < high, (statistic, low, high)
    # The drawn biases are stored; the error follows each one (to the small g-coupling).
    biases = np.asarray(store["draws"][0, :, 0])
    assert np.std(biases, ddof=1) == pytest.approx(sigma_b, rel=0.15)
    norms = np.linalg.norm(final, axis=1)
    np.testing.assert_allclose(norms, 0.5 * _W_PER_RAD * np.abs(biases) * duration_s**2, rtol=1e-3)


def test_white_angle_noise_gives_a_random_walk(tmp_path: Path) -> None:
    sigma_n = 1e-5
    study = _scenario(
        f'runs = 500\nlevels = ["naive"]\ndecimation = 100\n'
        f"accelerometer_noise_std_rad = {sigma_n}\n"
    )
    store, nominal = _study_and_nominal(study, tmp_path)
    velocity = (
        np.asarray(store["velocity_error_m_s"][0, :, 0])
        - nominal["velocity_error_m_s"].to_numpy()[::100]
    )
    t_s = np.asarray(store["t_s"][...])
    low, high = _chi2_interval(499, 0.9999)
    for k in range(1, len(t_s)):
        sigma = _W_PER_RAD * sigma_n * np.sqrt(0.01 * t_s[k])
        for axis in range(3):
            statistic = 499 * np.var(velocity[:, k, axis], ddof=1) / sigma**2
            assert low < statistic < high, (t_s[k], axis, statistic)


_SMALL = (
    'runs = 6\nlevels = ["naive", "full"]\ndecimation = 50\ngyro_noise_std_rad = 1e-7\n'
    '[[monte_carlo.draws]]\ntarget = "gyros.angular_momentum_kg_m2_s"\nsigma = 1e-3\n'
    'source = "H"\ncorrelated = "rotors"\ncorrelation = 0.8\n'
    '[[monte_carlo.draws]]\ntarget = "A2.misalignment_rad"\ndistribution = "uniform"\n'
    "sigma = 1e-4\n"
)


def _arrays(path: Path) -> dict[str, np.ndarray]:
    store: Any = zarr.open_group(str(path), mode="r")
    return {name: np.asarray(store[name][...]) for name in store.array_keys()}


def _assert_identical(a: Path, b: Path) -> None:
    first, second = _arrays(a), _arrays(b)
    assert first.keys() == second.keys()
    for name in first:
        # Bit for bit, NaN fill values included.
        assert first[name].tobytes() == second[name].tobytes(), name
    assert dict(zarr.open_group(str(a)).attrs) == dict(zarr.open_group(str(b)).attrs)


@pytest.fixture(scope="module")
def reference_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("reference")
    return mc.montecarlo(_scenario(_SMALL), folder, budget=True).store


@pytest.mark.parametrize("threads", [2, 4])
def test_same_store_on_any_rayon_thread_count(
    reference_store: Path, tmp_path: Path, threads: int
) -> None:
    _assert_identical(
        reference_store,
        mc.montecarlo(_scenario(_SMALL), tmp_path, budget=True, threads=threads).store,
    )


@pytest.mark.parametrize("workers", [1, 2, 4])
def test_same_store_on_a_local_cluster(reference_store: Path, tmp_path: Path, workers: int) -> None:
    _assert_identical(
        reference_store,
        mc.montecarlo(_scenario(_SMALL), tmp_path, budget=True, workers=workers).store,
    )


def test_a_killed_worker_loses_nothing(reference_store: Path, tmp_path: Path) -> None:
    import distributed

    engine: Any = distributed
    cluster = engine.LocalCluster(
        n_workers=2, threads_per_worker=1, dashboard_address=None, silence_logs=50
    )
    try:
        with engine.Client(cluster) as client:
            pids = sorted(client.run(os.getpid).values())
        killed: list[int] = []

        def kill_a_worker(done: int, total: int) -> None:
            if not killed and done == 3:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        result = mc.montecarlo(
            _scenario(_SMALL),
            tmp_path,
            budget=True,
            scheduler=cluster.scheduler_address,
            progress=kill_a_worker,
        )
    finally:
        cluster.close()
    assert killed
    _assert_identical(reference_store, result.store)


def test_resume_after_the_process_was_killed(reference_store: Path, tmp_path: Path) -> None:
    scenario_file = tmp_path / "study.toml"
    scenario_file.write_text(
        _BASE.replace('name = "static"', 'name = "study"') + "\n[monte_carlo]\n" + _SMALL
    )
    out = tmp_path / "out"
    command = [
        sys.executable,
        "-m",
        "strapdown",
        "montecarlo",
        str(scenario_file),
        "-o",
        str(out),
        "--budget",
        "--no-figures",
    ]
    job = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    done_folder = out / "runs.zarr" / "done" / "c"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if done_folder.exists() and sum(1 for p in done_folder.rglob("*") if p.is_file()) >= 4:
            break
        time.sleep(0.05)
    job.kill()
    job.wait()
    store: Any = zarr.open_group(str(out / "runs.zarr"), mode="r")
    assert not np.asarray(store["done"][...]).all(), "the job finished before it was killed"
    finished = subprocess.run([*command, "--resume"], capture_output=True, text=True)
    assert finished.returncode == 0, finished.stderr
    # The scenario's name differs from the reference's: compare the data only.
    first, second = _arrays(reference_store), _arrays(out / "runs.zarr")
    for name in first:
        assert first[name].tobytes() == second[name].tobytes(), name


def test_the_command_writes_the_summary_and_figures(tmp_path: Path) -> None:
    scenario_file = tmp_path / "study.toml"
    scenario_file.write_text(_BASE + "\n[monte_carlo]\n" + _SMALL)
    out = tmp_path / "out"
    finished = subprocess.run(
        [
            sys.executable,
            "-m",
            "strapdown",
            "montecarlo",
            str(scenario_file),
            "-o",
            str(out),
            "--runs",
            "4",
            "--budget",
        ],
        capture_output=True,
        text=True,
    )
    assert finished.returncode == 0, finished.stderr
    import json

    summary = json.loads((out / "summary.json").read_text())
    for level in ("naive", "full"):
        for name in (
            "final_position_error_m",
            "final_velocity_error_m_s",
            "final_attitude_error_rad",
        ):
            entry = summary["statistics"][level][name]
            assert set(entry) >= {"mean", "std", "p50", "p95", "p99"}
            assert entry["p50"] <= entry["p95"] <= entry["p99"]
    assert summary["budget"]["full"]["ranking"]
    for name in (
        "envelopes_naive.png",
        "envelopes_full.png",
        "final_position_ecdf.png",
        "budget.png",
    ):
        assert (out / name).stat().st_size > 1000
    # The folder's report (issue 17) shows the study's figures inline.
    page = (out / "report.html").read_text(encoding="utf-8")
    assert page.count("data:image/png;base64,") >= 4
    assert "error budget" in finished.stdout


def test_bad_input_is_refused_by_name(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"monte_carlo.draws\[0\].target"):
        mc.montecarlo(
            _scenario('[[monte_carlo.draws]]\ntarget = "G7.bias_rad"\nsigma = 1\n'), tmp_path
        )
    with pytest.raises(InvalidInputError, match="runs must be"):
        mc.montecarlo(_scenario("runs = 2\n"), tmp_path, runs=0)
    mc.montecarlo(_scenario("runs = 2\n"), tmp_path / "a")
    with pytest.raises(InvalidInputError, match="pass --resume"):
        mc.montecarlo(_scenario("runs = 2\n"), tmp_path / "a")
    with pytest.raises(InvalidInputError, match="cannot resume"):
        mc.montecarlo(_scenario("runs = 2\n"), tmp_path / "a", seed=5, resume=True)
    scenario_file = tmp_path / "bad.toml"
    scenario_file.write_text(
        _BASE + '\n[monte_carlo]\nruns = 2\n[[monte_carlo.draws]]\ntarget = "x"\nsigma = 1\n'
    )
    finished = subprocess.run(
        [
            sys.executable,
            "-m",
            "strapdown",
            "montecarlo",
            str(scenario_file),
            "-o",
            str(tmp_path / "b"),
        ],
        capture_output=True,
        text=True,
    )
    assert finished.returncode == 2
    assert "monte_carlo.draws[0].target" in finished.stderr


def test_draws_declared_inside_instrument_errors(tmp_path: Path) -> None:
    """``[[instrument_errors.draws]]``, the same schema as ``[[monte_carlo.draws]]``: a uniform
    bias of half-width a on A1, A2's in the same group (ρ = 1, the same draw). Each run's final
    position error is ½ (k_Y / (m L)) b t² (the closed form); over the runs E[r²] = (½ (k_Y /
    (m L)) t²)² a²/3 within 4 standard errors of the mean of r² (σ(b²) = 2 a² / √45)."""
    half_width = 2e-5
    runs = 200
    study = sc.parse_scenario(
        _BASE + '\n[[instrument_errors.draws]]\ntarget = "A1.bias_rad"\n'
        f'distribution = "uniform"\nsigma = {half_width}\ncorrelated = "pendulums"\n'
        '[[instrument_errors.draws]]\ntarget = "A2.bias_rad"\ndistribution = "uniform"\n'
        f'sigma = {half_width}\ncorrelated = "pendulums"\n'
        f'\n[monte_carlo]\nruns = {runs}\nlevels = ["naive"]\ndecimation = 100\n',
        "test scenario",
    )
    result = mc.montecarlo(study, tmp_path, threads=2)
    store: Any = zarr.open_group(str(result.store), mode="r")
    assert list(store.attrs["draws"]) == ["A1.bias_rad", "A2.bias_rad"]
    biases = np.asarray(store["draws"][0])
    np.testing.assert_array_equal(biases[:, 0], biases[:, 1])
    assert np.all(np.abs(biases) <= half_width)
    assert biases.max() > 0.9 * half_width
    assert biases.min() < -0.9 * half_width
    nominal = simulation.truth_comparison(study, levels=("naive",)).runs["naive"]
    final = (
        np.asarray(store["final_position_error_m"][0, :, 0])
        - nominal["position_error_m"].to_numpy()[-1]
    )
    duration_s = 4.0
    # Two pendulums with the same bias: two axes of ½ δW t² each.
    per_run_m = 0.5 * _W_PER_RAD * np.abs(biases[:, 0]) * duration_s**2 * np.sqrt(2.0)
    np.testing.assert_allclose(np.linalg.norm(final, axis=1), per_run_m, rtol=1e-3)
    expected_m2 = 2.0 * (0.5 * _W_PER_RAD * duration_s**2) ** 2 * half_width**2 / 3.0
    ratio = np.mean(np.sum(final**2, axis=1)) / expected_m2
    assert abs(ratio - 1.0) < 4.0 * 3.0 * (2.0 / np.sqrt(45.0)) / np.sqrt(runs), ratio


def test_draws_of_both_tables_are_checked_by_key(tmp_path: Path) -> None:
    # The built-in scenario declares [instrument_errors] (its seed) already.
    errors_table = '\n[[instrument_errors.draws]]\ntarget = "{}"\nsigma = 1\n'
    with pytest.raises(ScenarioError, match=r"instrument_errors.draws\[0\].target = 'G7.bias_rad'"):
        mc.montecarlo(
            sc.parse_scenario(
                _BASE + errors_table.format("G7.bias_rad") + "\n[monte_carlo]\nruns = 2\n", "t"
            ),
            tmp_path / "a",
        )
    with pytest.raises(
        ScenarioError, match=r"drawn more than once \(also by monte_carlo.draws\[0\]"
    ):
        mc.montecarlo(
            sc.parse_scenario(
                _BASE
                + errors_table.format("G1.bias_rad")
                + '\n[monte_carlo]\nruns = 2\n[[monte_carlo.draws]]\ntarget = "gyros.bias_rad"\n'
                "sigma = 1\n",
                "t",
            ),
            tmp_path / "b",
        )
    with pytest.raises(ScenarioError, match="fixed errors of \\[instrument_errors\\]"):
        mc.montecarlo(
            sc.parse_scenario(
                _BASE + "\n[instrument_errors.G1]\nbias_rad = 1e-6\n\n[monte_carlo]\nruns = 2\n",
                "t",
            ),
            tmp_path / "c",
        )


def test_runs_that_keep_the_true_instruments_share_one_forward_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Only bias and noise drawn: the forward model runs once for all runs (in this process),
    and each run's errors are those of the unshared path (the run's own forward run of the
    nominal instruments), bit for bit."""
    from strapdown import evaluation

    study = _scenario(
        'runs = 5\nlevels = ["naive"]\ndecimation = 100\naccelerometer_noise_std_rad = 1e-6\n'
        '[[monte_carlo.draws]]\ntarget = "gyros.bias_rad"\nsigma = 1e-6\n'
    )
    calls = []
    original = evaluation.sensor_readings

    def counted(*args: Any, **kwargs: Any) -> evaluation.Readings:
        calls.append(kwargs.get("errors"))
        return original(*args, **kwargs)

    monkeypatch.setattr(evaluation, "sensor_readings", counted)
    mc._batch_truth.cache_clear()
    mc.montecarlo(study, tmp_path, threads=1)
    assert len(calls) == 1
    assert calls[0] is None
    context = mc._Context(json.dumps(study.model_dump(mode="json", by_alias=True)), ("all",))
    inputs, _ = mc.run_inputs(context, 0, 3)
    assert inputs.true_block is None
    assert inputs.standard_normal is not None
    unshared = dataclasses.replace(inputs, true_block=simulation.sensor_block(study))
    batch_truth = mc._batch_truth(context.scenario_json)
    shared_errors, unshared_errors = _core.evaluate_runs(batch_truth, [inputs, unshared], 2)
    for name in mc.ERROR_SERIES.values():
        assert shared_errors[name].tobytes() == unshared_errors[name].tobytes(), name


def _independent_errors(study: sc.Scenario, inputs: mc.RunInputs, noise_seed: int) -> Any:
    """The errors of one run by the Python evaluation chain (the forward model, the pick-off
    errors of strapdown.instruments, the navigation Dataset and scipy's rotations against the
    truth): a path that shares none of the batch's orchestration."""
    from strapdown import evaluation, instruments

    truth_dataset = simulation.scenario_truth(study)
    names = sorted(instruments.INSTRUMENTS, key=mc._element)
    readings = evaluation.sensor_readings(
        truth_dataset,
        true_block=inputs.true_block,
        errors=evaluation.InstrumentErrors(
            pickoff=dict(zip(names, inputs.pickoff, strict=True)),
            misalignment_rad={"A2": _A2_MISALIGNMENT_RAD},
            seed=noise_seed,
        ),
    )
    navigation = evaluation.navigate_readings(
        truth_dataset, readings, level="full", block=inputs.computer_block, decimation=50
    )
    return evaluation.errors_against_truth(navigation, truth_dataset)


_A2_MISALIGNMENT_RAD = (1e-4, -2e-4, 3e-4)


def test_a_batch_run_is_the_python_evaluation_chain() -> None:
    """A run with drawn parameters, a misalignment, bias, noise and quantization: the core's
    batch gives the errors of the Python chain (velocity and position bit for bit, the attitude
    error, from quaternions by nalgebra instead of scipy, to 1e-15 rad)."""
    from strapdown import instruments

    study = _scenario(
        'runs = 1\nlevels = ["full"]\ndecimation = 50\naccelerometer_noise_std_rad = 1e-6\n'
        "gyro_quantization_rad = 1e-7\n"
        '[[monte_carlo.draws]]\ntarget = "gyros.angular_momentum_kg_m2_s"\nsigma = 1e-3\n'
        '[[monte_carlo.draws]]\ntarget = "G2.bias_rad"\nsigma = 1e-5\n'
    )
    context = mc._Context(json.dumps(study.model_dump(mode="json", by_alias=True)), ("all",))
    inputs, _ = mc.run_inputs(context, 0, 0)
    assert inputs.true_block is not None
    turned = dataclasses.replace(
        inputs, turns=instruments.element_turns({"A2": _A2_MISALIGNMENT_RAD})
    )
    _, _, slots = mc._setup(context.scenario_json)
    noise_seed = mc._draw(0, 0, slots).noise_seed
    (batch,) = _core.evaluate_runs(mc._batch_truth(context.scenario_json), [turned], 1)
    chain = _independent_errors(study, turned, noise_seed)
    for name in ("velocity_error_m_s", "position_error_m"):
        np.testing.assert_array_equal(batch[name][0], chain[name].to_numpy())
    np.testing.assert_allclose(
        batch["attitude_error_rad"][0], chain["attitude_error_rad"].to_numpy(), rtol=0, atol=1e-15
    )
    np.testing.assert_array_equal(
        batch["final_position_error_m"][0], batch["position_error_m"][0, -1]
    )


def test_bad_run_inputs_are_refused_by_name() -> None:
    from strapdown import instruments

    study = _scenario('runs = 1\nlevels = ["naive"]\ndecimation = 100\n')
    context = mc._Context(json.dumps(study.model_dump(mode="json", by_alias=True)), ("all",))
    inputs, _ = mc.run_inputs(context, 0, 0)
    batch_truth = mc._batch_truth(context.scenario_json)

    class Loose:
        """A pick-off error that skipped PickoffErrors' own checks."""

        noise_std_rad = 0.0
        bias_rad = 0.0
        scale_factor_error = -1.0
        quantization_rad = 0.0

    cases = [
        (dataclasses.replace(inputs, pickoff=inputs.pickoff[:5]), r"runs\[0\]\.pickoff must have"),
        (
            dataclasses.replace(
                inputs, pickoff=(*inputs.pickoff[:4], cast(Any, Loose()), inputs.pickoff[5])
            ),
            r"runs\[0\]: pickoff\[4\]\.scale_factor_error must be > -1, got -1",
        ),
        (
            dataclasses.replace(
                inputs, pickoff=(instruments.PickoffErrors(noise_std_rad=1e-6),) * 6
            ),
            r"runs\[0\]\.standard_normal is needed",
        ),
        (
            dataclasses.replace(inputs, standard_normal=np.zeros((3, 6))),
            r"runs\[0\]\.standard_normal must have shape \(401, 6\)",
        ),
        (
            dataclasses.replace(inputs, turns=instruments.element_turns({"G1": (0.0, 0.0, 1e-3)})),
            r"runs\[0\]\.turns need a true_block",
        ),
    ]
    for bad, message in cases:
        with pytest.raises(InvalidInputError, match=message):
            _core.evaluate_runs(batch_truth, [bad], 1)
    with pytest.raises(InvalidInputError, match="threads must be"):
        _core.evaluate_runs(batch_truth, [inputs], 0)
    late = dataclasses.replace(batch_truth, output_t_s=batch_truth.output_t_s + 0.5)
    with pytest.raises(InvalidInputError, match="output row 0 is at t_s = 0 s but its true state"):
        _core.evaluate_runs(late, [inputs], 1)


_SUMMARY: dict[str, Any] = {
    "scenario": "launch",
    "runs_done": 3,
    "seed": 0,
    "statistics": {
        level: {
            "final_position_error_m": {"mean": 1.6871234e-3 * scale, "p95": -2.5e-12 * scale},
            "cep50_m": 3.25e-7 * scale,
            "cep95_m": 4.75e-7 * scale,
            "sep50_m": 5.5e-7 * scale,
            "final_velocity_error_m_s": {"p95": 6.125e-9 * scale},
            "final_attitude_error_rad": {"p95": 7.0e-13 * scale},
        }
        for level, scale in (("naive", 1e6), ("paper", 1.0), ("full", 1e-3))
    },
    "budget": {
        "full": {
            "rms_final_position_error_m": {"H": 1.2345e-4, "noise": 9.875e-6},
            "ranking": ["H", "noise"],
            "rss_m": 1.2384e-4,
            "all_sources_m": 1.2401e-4,
        }
    },
}


@pytest.mark.parametrize("width", [60, 80, 200])
def test_the_console_table_never_cuts_a_number(width: int) -> None:
    """On a narrow console and on a non-terminal (rich's 80 columns), every number of the
    summary is printed in full, on one line, and nothing is cut to "…"."""
    import io

    from rich.console import Console

    from strapdown.montecarlo_cli import print_summary

    buffer = io.StringIO()
    console = Console(file=buffer, width=width, force_terminal=False)
    print_summary(console, _SUMMARY)
    text = buffer.getvalue()
    assert "…" not in text
    assert max(len(line) for line in text.splitlines()) <= width
    numbers = [
        value
        for stats in _SUMMARY["statistics"].values()
        for value in (
            stats["final_position_error_m"]["mean"],
            stats["final_position_error_m"]["p95"],
            stats["cep50_m"],
            stats["cep95_m"],
            stats["sep50_m"],
            stats["final_velocity_error_m_s"]["p95"],
            stats["final_attitude_error_rad"]["p95"],
        )
    ]
    budget = _SUMMARY["budget"]["full"]
    numbers += [*budget["rms_final_position_error_m"].values(), budget["rss_m"]]
    numbers.append(budget["all_sources_m"])
    lines = text.splitlines()
    for value in numbers:
        assert any(f"{value:.3e}" in line for line in lines), (value, text)


def test_the_package_calls_montecarlo_by_the_issues_name(monkeypatch: pytest.MonkeyPatch) -> None:
    """``strapdown.montecarlo(...)`` (issue 14) forwards every argument to
    :func:`strapdown.montecarlo.montecarlo`, whose module keeps its other names."""
    import strapdown

    received: list[tuple[tuple[Any, ...], dict[str, Any]]] = []

    def study(*args: Any, **kwargs: Any) -> str:
        received.append((args, kwargs))
        return "the study's result"

    monkeypatch.setattr(mc, "montecarlo", study)
    call = cast(Any, strapdown.montecarlo)
    assert call("scenario", "folder", runs=3, threads=2) == "the study's result"
    assert received == [(("scenario", "folder"), {"runs": 3, "threads": 2})]
    assert strapdown.montecarlo.ERROR_SERIES is mc.ERROR_SERIES

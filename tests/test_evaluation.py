"""strapdown.evaluation: the errors of the whole chain (truth → sensors → compensation →
navigation) against the truth behave as physics says — integration-level and second order in the
step for exact instruments, growing as predicted for a deliberate parameter error, a noise random
walk of the predicted spread with zero mean — and seeds reproduce end to end."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from strapdown import evaluation, instruments, outputs, plots, sensors, simulation, truth
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.evaluation import InstrumentErrors
from strapdown.instruments import PickoffErrors
from strapdown.scenario import Scenario, builtin_text, parse_scenario


@pytest.mark.parametrize("kind", ["launch", "manoeuvre"])
def test_full_with_exact_instruments_converges_at_second_order(kind: truth.TrajectoryKind) -> None:
    """The remaining error is the integrators' (second-order schemes of spec section 8): halving
    the step divides the position error by 4."""
    final = {}
    for rate_hz in (50.0, 100.0):
        run = evaluation.evaluate(kind, level="full", rate_hz=rate_hz, duration_s=8.0)
        final[rate_hz] = float(run["position_error_norm_m"][-1])
    assert final[100.0] < 1e-4
    order = math.log2(final[50.0] / final[100.0])
    assert 1.8 < order < 2.2, f"observed order {order:.3f}, errors {final}"


def test_earth_rotation_on_in_truth_and_navigation_changes_no_error() -> None:
    """With the Earth turning, the truth starts with the ground's velocity and the navigation
    starts from it and integrates in the same inertial frame: the errors are those of the
    non-rotating run (the rates and forces the instruments feel differ by ω_e terms only)."""
    final = {
        rotation: float(
            evaluation.evaluate(
                "launch", level="full", rate_hz=100.0, duration_s=8.0, earth_rotation=rotation
            )["position_error_norm_m"][-1]
        )
        for rotation in (False, True)
    }
    assert final[True] == pytest.approx(final[False], rel=1e-2)
    assert final[True] < 1e-4


def test_levels_rank_naive_paper_full_on_the_launch() -> None:
    comparison = evaluation.compare_levels("launch", rate_hz=100.0, duration_s=8.0)
    by_level = {row.level: row for row in comparison.levels}
    assert (
        by_level["full"].max_position_error_m
        < by_level["paper"].max_position_error_m
        < by_level["naive"].max_position_error_m
    )
    table = comparison.table()
    assert [row.level for row in table] == ["naive", "paper", "full", "naive/paper", "naive/full"]
    ratio = table[3]
    assert ratio.final_position_error_m == pytest.approx(
        by_level["naive"].final_position_error_m / by_level["paper"].final_position_error_m
    )


def test_static_at_rest_is_navigated_to_round_off_by_paper_and_full() -> None:
    """At rest nothing moves: the compensated levels invert the steady state exactly, so the
    errors stay at round-off, with and without Earth rotation."""
    for earth_rotation in (False, True):
        comparison = evaluation.compare_levels(
            "static",
            rate_hz=100.0,
            duration_s=10.0,
            levels=("paper", "full"),
            earth_rotation=earth_rotation,
        )
        for row in comparison.levels:
            assert row.max_position_error_m < 1e-6, (earth_rotation, row)
            assert row.max_velocity_error_m_s < 1e-7, (earth_rotation, row)
            assert row.max_attitude_error_rad < 1e-10, (earth_rotation, row)


def test_naive_at_rest_reads_less_than_gravity_and_sinks() -> None:
    """The naive level takes W = k_Y φ/(m L) while the pendulum balances m L W cos φ: at rest
    it reads less than the true 1 g up, so the computed position sinks as ½ δW t² (y is up)."""
    block = sensors.SensorBlock.paper()
    a2 = block.accelerometers[1]
    run = evaluation.evaluate("static", level="naive", rate_hz=100.0, duration_s=10.0)
    w_up_m_s2 = float(run["true_w_b_m_s2"][0, 1])
    phi_rad = float(
        sensors.deflection_angles(
            [0.0, 0.01, 0.02], [[0, 0, 0]] * 3, [[0, 0, 0]] * 3, [[0, w_up_m_s2, 0]] * 3, block
        ).phi_rad[0, 0]
    )
    read_m_s2 = a2.spring_rate_n_m_rad * phi_rad / (a2.mass_kg * a2.arm_m)
    expected_m = 0.5 * (read_m_s2 - w_up_m_s2) * 10.0**2
    assert expected_m < -1.0
    assert float(run["position_error_m"][-1, 1]) == pytest.approx(expected_m, rel=1e-3)


def test_spring_rate_error_of_the_vertical_accelerometer_grows_as_predicted() -> None:
    """A computer whose A2 (senses W_Y, up at rest) spring rate is 1 % high reads W_Y 1 % high:
    the position error is +½ · 0.01 · W_Y · t² upwards. The other axes see it only through the
    cross-axis term m L W_j sin φ of their own pendulums (φ ≈ 1e-3 rad at rest)."""
    errors = InstrumentErrors(parameter_errors={"accelerometers.1.spring_rate_n_m_rad": 0.01})
    run = evaluation.evaluate("static", level="full", rate_hz=100.0, duration_s=10.0, errors=errors)
    w_up_m_s2 = float(run["true_w_b_m_s2"][0, 1])
    t_s = run["t_s"].to_numpy()
    predicted_m = 0.5 * 0.01 * w_up_m_s2 * t_s**2
    error_m = run["position_error_m"].to_numpy()
    np.testing.assert_allclose(error_m[-1, 1], predicted_m[-1], rtol=2e-3)
    np.testing.assert_allclose(error_m[1:, 1] / predicted_m[1:], 1.0, atol=5e-3)
    assert np.max(np.abs(error_m[:, [0, 2]])) < 1e-3 * abs(error_m[-1, 1])


def test_angular_momentum_error_makes_the_attitude_lag_the_earth_turn() -> None:
    """At rest on the rotating Earth the gyros feel ω_e only. With every H 1 % high the computer
    takes ω = ω_e/1.01: the computed body lags, and C_true C_navᵀ is the turn by
    −(1 − 1/1.01) ω_e,b t (a rotation matrix exp(−[θ×]) for a body turned by θ)."""
    errors = InstrumentErrors(parameter_errors={"gyros.angular_momentum_kg_m2_s": 0.01})
    run = evaluation.evaluate(
        "static", level="full", rate_hz=100.0, duration_s=10.0, errors=errors, earth_rotation=True
    )
    omega_b_rad_s = run["true_omega_b_rad_s"].to_numpy()[0]
    assert np.linalg.norm(omega_b_rad_s) == pytest.approx(7.292115e-5, rel=1e-4)
    predicted_rad = -(1.0 - 1.0 / 1.01) * omega_b_rad_s * 10.0
    np.testing.assert_allclose(run["attitude_error_rad"][-1], predicted_rad, rtol=1e-3, atol=1e-12)


def test_pickoff_noise_gives_a_zero_mean_random_walk_of_the_predicted_spread() -> None:
    """White noise σ on the naive level's vertical accelerometer angle adds W noise
    σ k_Y/(m L) per sample; the velocity integrates it (trapezoid weights), a zero-mean random
    walk of spread σ_W h √(N − 1)."""
    rate_hz, duration_s, sigma_rad = 100.0, 5.0, 1e-4
    truth_dataset = evaluation.sample_truth("static", rate_hz=rate_hz, duration_s=duration_s)
    exact = evaluation.sensor_readings(truth_dataset)
    block = sensors.SensorBlock.paper()

    def final_velocity_y(readings: evaluation.Readings) -> float:
        run = evaluation.navigate_readings(truth_dataset, readings, level="naive", block=block)
        return float(
            evaluation.errors_against_truth(run, truth_dataset)["velocity_error_m_s"][-1, 1]
        )

    reference = final_velocity_y(exact)
    walks = []
    for seed in range(60):
        beta, phi = instruments.apply_pickoff_errors(
            exact.beta_rad, exact.phi_rad, {"A2": PickoffErrors(noise_std_rad=sigma_rad)}, seed
        )
        walks.append(final_velocity_y(evaluation.Readings(beta, phi, exact.flags)) - reference)
    a2 = block.accelerometers[1]
    sigma_w_m_s2 = sigma_rad * a2.spring_rate_n_m_rad / (a2.mass_kg * a2.arm_m)
    samples = truth_dataset.sizes["time"]
    spread_m_s = sigma_w_m_s2 / rate_hz * math.sqrt(samples - 1)
    walks_m_s = np.asarray(walks)
    assert abs(walks_m_s.mean()) < 4.0 * spread_m_s / math.sqrt(walks_m_s.size)
    assert walks_m_s.std(ddof=1) == pytest.approx(spread_m_s, rel=0.3)


def test_same_seed_same_run_other_seed_other_run() -> None:
    noisy = {
        name: PickoffErrors(noise_std_rad=1e-5, quantization_rad=1e-6)
        for name in instruments.INSTRUMENTS
    }

    def run(seed: int) -> np.ndarray:
        errors = InstrumentErrors(pickoff=noisy, seed=seed)
        result = evaluation.evaluate(
            "coning", level="paper", rate_hz=200.0, duration_s=2.0, errors=errors
        )
        return result["position_error_m"].to_numpy()

    first = run(7)
    np.testing.assert_array_equal(run(7), first)
    assert np.max(np.abs(run(8) - first)) > 1e-9


def test_misaligned_gyro_sees_the_rate_of_a_turned_axis() -> None:
    """Coning about x_I: a G1 (senses ω_X) whose axes are turned by δ about z senses
    C(δ) ω = ω − δ × ω, so its ω_X reads ω_X + δ ω_Y to first order. The other recovered
    components move only through the gyros' cross-axis terms H ω_j sin β (β ≈ 1e-3 rad)."""
    delta_rad = 1e-3
    aligned = evaluation.evaluate("coning", level="full", rate_hz=200.0, duration_s=1.0)
    turned = evaluation.evaluate(
        "coning",
        level="full",
        rate_hz=200.0,
        duration_s=1.0,
        errors=InstrumentErrors(misalignment_rad={"G1": (0.0, 0.0, delta_rad)}),
    )
    difference = turned["omega_b_rad_s"].to_numpy() - aligned["omega_b_rad_s"].to_numpy()
    expected_x = delta_rad * aligned["true_omega_b_rad_s"].to_numpy()[:, 1]
    scale = np.abs(expected_x).max()
    assert scale > 1e-5
    np.testing.assert_allclose(difference[:, 0], expected_x, atol=0.02 * scale)
    assert np.abs(difference[:, 1:]).max() < 0.01 * scale


def test_bad_arguments_are_refused_with_their_names() -> None:
    with pytest.raises(InvalidInputError, match="rate_hz"):
        evaluation.evaluate("static", level="full", rate_hz=-1.0, duration_s=1.0)
    with pytest.raises(InvalidInputError, match="at least 3"):
        evaluation.evaluate("static", level="full", rate_hz=1.0, duration_s=1.0)
    with pytest.raises(InvalidInputError, match="levels"):
        evaluation.compare_levels("static", rate_hz=10.0, duration_s=1.0, levels=("best",))  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="seed"):
        InstrumentErrors(seed=-3)
    with pytest.raises(InvalidInputError, match="unknown parameter"):
        evaluation.evaluate(
            "static",
            level="full",
            rate_hz=10.0,
            duration_s=1.0,
            errors=InstrumentErrors(parameter_errors={"gyros.mass_kg": 0.1}),
        )
    with pytest.raises(InvalidInputError, match="block"):
        evaluation.evaluate("static", level="full", rate_hz=10.0, duration_s=1.0, block="x")  # type: ignore[arg-type]


def test_decimated_output_is_compared_with_the_truth_at_its_own_times() -> None:
    """Every 4th sample out: the errors are those of the full-rate run at the same times (the
    compensation's latency is absorbed by the navigation's time stamps)."""
    every = evaluation.evaluate("manoeuvre", level="paper", rate_hz=100.0, duration_s=4.0)
    decimated = evaluation.evaluate(
        "manoeuvre", level="paper", rate_hz=100.0, duration_s=4.0, decimation=4
    )
    np.testing.assert_array_equal(decimated["t_s"], every["t_s"][::4])
    np.testing.assert_allclose(
        decimated["position_error_m"], every["position_error_m"][::4], rtol=0, atol=1e-9
    )
    assert float(every["position_error_norm_m"][-1]) > 1e-3


def truth_scenario(kind: str, extra: str = "") -> Scenario:
    """A short built-in truth scenario with ``extra`` TOML appended."""
    text = builtin_text(kind).replace("duration_s = ", "duration_s = 2.0  # was ", 1)
    text = text.replace("rate_hz = 1000.0", "rate_hz = 200.0").replace(
        "decimation = 10", "decimation = 2"
    )
    return parse_scenario(text + extra, f"short {kind}")


def test_builtin_truth_scenarios_run_at_their_level_with_exact_instruments() -> None:
    for kind in ("static", "coning", "launch", "manoeuvre"):
        scenario = truth_scenario(kind)
        assert scenario.truth is not None
        assert scenario.truth.kind == kind
        result = simulation.simulate(scenario)
        assert result.attrs["level"] == "full"
        assert result.attrs["scenario"] == kind
        assert float(result["position_error_norm_m"].max()) < 1e-5, kind


def test_scenario_seed_reproduces_and_changes_the_noise() -> None:
    noise = "\n[instrument_errors.A2]\nnoise_std_rad = 1e-5\n"

    def errors_with(seed: int) -> np.ndarray:
        scenario = parse_scenario(
            builtin_text("static")
            .replace("seed = 0", f"seed = {seed}")
            .replace("duration_s = 60.0", "duration_s = 2.0")
            .replace("rate_hz = 1000.0", "rate_hz = 200.0")
            + noise,
            "noisy static",
        )
        assert simulation.instrument_errors(scenario).seed == seed
        return simulation.simulate(scenario)["velocity_error_m_s"].to_numpy()

    first = errors_with(1)
    np.testing.assert_array_equal(errors_with(1), first)
    assert np.max(np.abs(errors_with(2) - first)) > 1e-6


def test_scenario_refuses_unknown_parameters_and_errors_without_truth() -> None:
    with pytest.raises(ScenarioError, match=r"truth.parameters.speed: not a parameter of kind"):
        parse_scenario(builtin_text("manoeuvre").replace("speed_m_s", "speed"), "bad")
    with pytest.raises(ScenarioError, match=r"unknown parameter 'gyros.mass_kg' of Gyro"):
        parse_scenario(
            builtin_text("static")
            + '\n[instrument_errors.parameter_errors]\n"gyros.mass_kg" = 0.1\n',
            "bad",
        )
    with pytest.raises(ScenarioError, match=r"launch truth is defined on \[0, 120\] s"):
        parse_scenario(
            builtin_text("launch").replace("duration_s = 120.0", "duration_s = 150.0"), "bad"
        )
    with pytest.raises(ScenarioError, match=r"\[instrument_errors\] applies to \[truth\]"):
        parse_scenario(builtin_text("paper") + "\n[instrument_errors]\nseed = 1\n", "bad")


def strapdown(*arguments: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "strapdown", *arguments],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def test_run_on_a_truth_scenario_writes_errors_against_an_independent_truth(
    tmp_path: Path,
) -> None:
    """errors.csv holds the trajectory's position minus the truth sampled here, independently."""
    folder = tmp_path / "launch"
    process = strapdown("run", "launch", "--duration-s", "2", "--rate-hz", "200", "-o", str(folder))
    assert process.returncode == 0, process.stderr
    for name in ("errors.csv", *plots.ERROR_FIGURES, *plots.RUN_FIGURES, "trajectory.csv"):
        assert (folder / name).is_file(), name
    errors = np.loadtxt(folder / "errors.csv", delimiter=",", skiprows=1)
    header = (folder / "errors.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == outputs.ERROR_CSV_COLUMNS
    trajectory = np.loadtxt(folder / "trajectory.csv", delimiter=",", skiprows=1)
    columns = (folder / "trajectory.csv").read_text().splitlines()[0].split(",")
    t_s = trajectory[:, 0]
    np.testing.assert_array_equal(errors[:, 0], t_s)
    reference = truth.sample("launch", t_s)["r_i_m"].to_numpy()
    navigated = trajectory[:, [columns.index(f"r_i_{axis}_m") for axis in "xyz"]]
    position = [header.index(f"position_error_{axis}_m") for axis in "xyz"]
    np.testing.assert_allclose(errors[:, position], navigated - reference, atol=1e-9)
    assert np.max(np.abs(errors[:, position])) < 1e-5


def test_compare_on_a_truth_scenario_writes_the_level_table(tmp_path: Path) -> None:
    folder = tmp_path / "compare"
    process = strapdown(
        "compare", "manoeuvre", "--duration-s", "2", "--rate-hz", "200", "-o", str(folder)
    )
    assert process.returncode == 0, process.stderr
    lines = (folder / "comparison.csv").read_text().splitlines()
    assert lines[0].split(",") == list(evaluation.LevelErrors._fields)
    rows = {line.split(",")[0]: [float(v) for v in line.split(",")[1:]] for line in lines[1:]}
    assert list(rows) == ["naive", "paper", "full", "naive/paper", "naive/full"]
    np.testing.assert_allclose(
        rows["naive/full"], np.divide(rows["naive"], rows["full"]), rtol=1e-12
    )
    assert rows["naive"][5] > rows["paper"][5] > rows["full"][5]
    for name in plots.LEVEL_ERROR_FIGURES:
        assert (folder / name).is_file(), name


def test_a_replayed_truth_is_evaluated_like_the_analytic_one(tmp_path: Path) -> None:
    """The manoeuvre written as trajectory.csv and replayed (ω̇ then from second-order finite
    differences) gives the analytic run's errors, at the replay's own times."""
    t_s = np.arange(801) / 200.0
    path = tmp_path / "trajectory.csv"
    outputs.write_csv(truth.sample("manoeuvre", t_s), path)
    replayed = evaluation.evaluate(truth.Replay.from_csv(path), level="full", rate_hz=200.0)
    analytic = evaluation.evaluate("manoeuvre", level="full", rate_hz=200.0, duration_s=4.0)
    np.testing.assert_array_equal(replayed["t_s"], t_s)
    final_m = float(analytic["position_error_norm_m"][-1])
    assert final_m > 1e-8
    assert float(replayed["position_error_norm_m"][-1]) == pytest.approx(final_m, rel=1e-4)

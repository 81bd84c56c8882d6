"""Tests of the bench calibration (issue 15). Each test names its independent truth: the "true"
block the simulated bench was built with (its ratios are what the estimates must recover), the
χ² distribution for the coverage of the stated σ, closed-form bench kinematics, the analytic
launch truth for the value of the calibration, and the Allan variance of white noise and of a
random walk of known strength (IEEE Std 952, appendix C).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy import stats

from strapdown import earth
from strapdown.calibration import allan, bench, estimation, plan, simulate, value
from strapdown.calibration.parameters import INSTRUMENT_SLICES, MISALIGNMENT_SCALE_RAD
from strapdown.errors import InvalidInputError, ScenarioError

SEEDS = range(8)
"""The seeds of the suite's coverage tests (the 200-seed run is ``benchmarks/bench_calibration.py
--coverage 200``)."""


def short_plan(*, oscillations: bool = True) -> plan.Plan:
    """The built-in bench plan at 100 Hz with 1 s segments (fast enough for the suite)."""
    full = plan.load_plan(_bench_path())
    segments = [
        s.model_copy(update={"duration_s": 1.0})
        for s in full.segments
        if oscillations or s.kind != "oscillation"
    ]
    return full.model_copy(update={"rate_hz": 100.0, "segments": segments})


def _bench_path() -> Any:
    from importlib import resources

    return resources.files("strapdown.calibration").joinpath("plans/bench.toml")


def true_vector(bench_plan: plan.Plan) -> np.ndarray:
    """The parameters the simulated bench was built with: the true block's ratios and dry
    friction, the plan's biases and misalignments, in the estimator's order."""
    assert bench_plan.true is not None
    return simulate.true_parameters(bench_plan)


def _is_ratio(key: str) -> bool:
    return not key.startswith(("bias", "misalignment", "friction"))


@pytest.fixture(scope="module")
def seed_runs() -> list[estimation.Calibration]:
    """The short plan estimated from the recordings of seeds 0 … 7."""
    bench_plan = short_plan()
    return [
        estimation.estimate(bench_plan, simulate.simulate_plan(bench_plan, seed=seed))
        for seed in SEEDS
    ]


@pytest.mark.slow
def test_recovery_within_three_sigma(seed_runs: list[estimation.Calibration]) -> None:
    # Truth: the plan's true block, biases and misalignments. With 51 parameters a seed has
    # about a 13 % chance of one beyond 3σ; seed 0 is the one shown, the coverage test checks
    # all seeds.
    calibration = seed_runs[0]
    truth = true_vector(calibration.plan)
    # The truth as the plan's tables state it (plans/bench.toml): G1's bias and misalignment,
    # A1's dry friction over m L = 30 g · 12 mm.
    g1, a1 = INSTRUMENT_SLICES[0], INSTRUMENT_SLICES[3]
    np.testing.assert_array_equal(truth[g1][4:8], [2e-4, 3e-4, -5e-4, 4e-4])
    assert truth[a1][8] == pytest.approx(4.3e-7 / (30e-3 * 12e-3), rel=1e-12)
    z = (calibration.estimate - truth) / calibration.sigma
    assert not calibration.warnings
    assert np.all(calibration.free)
    assert np.max(np.abs(z)) < 3.0, dict(zip(calibration.labels, np.round(z, 2), strict=True))
    # The estimate moved from nominal towards the truth by far more than its σ: the ratios by
    # more than 10σ, the misalignments (0.2-0.6 mrad) and Q_co/(mL) (10-20 % off) by more
    # than 3σ.
    nominal_z = np.abs((calibration.nominal - truth) / calibration.sigma)
    keys = [p.key for p in calibration.table]
    assert all(z > 10.0 for z, key in zip(nominal_z, keys, strict=True) if _is_ratio(key))
    assert all(
        z > 3.0
        for z, key in zip(nominal_z, keys, strict=True)
        if key.startswith(("misalignment", "friction"))
    )


def _mahalanobis(calibration: estimation.Calibration, truth: np.ndarray) -> float:
    """(estimate − truth)ᵀ Σ⁻¹ (estimate − truth), Σ = the stated covariance."""
    covariance = calibration.correlation * np.outer(calibration.sigma, calibration.sigma)
    error = calibration.estimate - truth
    return float(error @ np.linalg.solve(covariance, error))


@pytest.mark.slow
def test_stated_sigma_covers_the_errors_chi2(seed_runs: list[estimation.Calibration]) -> None:
    # Truth: the χ² distribution. If the stated covariance is right, the Mahalanobis distances of
    # the errors over 8 seeds sum to a χ² with 8 × 51 degrees of freedom and the normalised
    # errors have mean 0 and standard deviation 1. (The 200-seed run is in
    # benchmarks/bench_calibration.py --coverage, its result in docs/calibration.md.)
    truth = true_vector(seed_runs[0].plan)
    distances = [_mahalanobis(c, truth) for c in seed_runs]
    dof = len(seed_runs) * len(truth)
    total = sum(distances)
    p_value = 2.0 * min(stats.chi2.cdf(total, dof), stats.chi2.sf(total, dof))
    assert p_value > 0.01, (total, dof)
    z = np.array([(c.estimate - truth) / c.sigma for c in seed_runs])
    assert abs(z.mean()) < 4.0 / math.sqrt(z.size)
    assert 0.85 < z.std() < 1.15


@pytest.mark.slow
def test_fisher_sigma_matches_monte_carlo_scatter(seed_runs: list[estimation.Calibration]) -> None:
    # Truth: the scatter of the estimates about the true values over 8 seeds. The plan check's
    # σ (Fisher information at the nominal block, before any data) must match it within 20 %,
    # pooled over the 51 parameters (408 errors: a pooled σ known to about 3.5 %), and within
    # 20 % for the misalignments alone (144 errors: about ±6 %); Q_co/(mL) alone (24 errors,
    # about ±14 %) within 35 %.
    bench_plan = seed_runs[0].plan
    check = estimation.check_plan(bench_plan)
    truth = true_vector(bench_plan)
    errors = np.array([c.estimate - truth for c in seed_runs])
    ratio = math.sqrt(float(np.mean((errors / check.sigma) ** 2)))
    assert 0.8 < ratio < 1.2
    for kind, bound in (("misalignment", 0.2), ("friction", 0.35)):
        columns = [n for n, p in enumerate(check.table) if p.key.startswith(kind)]
        part = math.sqrt(float(np.mean((errors[:, columns] / check.sigma[columns]) ** 2)))
        assert abs(part - 1.0) < bound, (kind, part)
    per_parameter = np.sqrt(np.mean((errors / check.sigma) ** 2, axis=0))
    assert np.all(per_parameter < 2.4)  # 8 samples each: no parameter far off alone


def test_plan_without_oscillation_reports_b_and_big_b_unobservable() -> None:
    # Truth: the gyro equation. With the table at rest or turning steadily the gyro angles
    # hardly move (β̈, β̇, ω̇_k ≈ 0), so B/H and b/H have nothing to act on. (The pendulums'
    # I/mL and k_D/mL stay observable: a rate about a horizontal axis turns gravity round them.)
    steady = short_plan(oscillations=False)
    check = estimation.check_plan(steady)
    flagged = set(check.unobservable) | set(check.weak)
    for gyro in ("G1", "G2", "G3"):
        assert f"{gyro} B/H" in flagged
        assert f"{gyro} b/H" in flagged
    assert (
        check.relative_sigma[[n for n, label in enumerate(_labels(check)) if "B/H" in label]].min()
        > 0.05
    )
    # The same plan with oscillations observes every parameter to better than 5 %.
    full = estimation.check_plan(short_plan())
    assert not full.unobservable
    assert not full.weak
    # The estimator names them too, and holds the unobservable ones at nominal.
    calibration = estimation.estimate(steady, simulate.simulate_plan(steady, seed=3))
    assert any("G1 B/H" in message for message in calibration.warnings)
    held = ~calibration.free
    assert np.all(calibration.estimate[held] == calibration.nominal[held])
    assert np.all(np.isinf(calibration.sigma[held]))


def _labels(check: estimation.FisherCheck) -> list[str]:
    return [f"{p.instrument} {p.symbol}" for p in check.table]


def test_saturated_flags_and_outliers_are_left_out() -> None:
    # Truth: the true block. One sample in 50 of every reading is hit by a 1 mrad spike (1000σ)
    # and a stretch of samples is flagged saturated; the robust fit must still recover the
    # parameters within 3σ, leave the flagged samples out and count the spikes as outliers.
    bench_plan = short_plan()
    recordings = simulate.simulate_plan(bench_plan, seed=0)
    rng = np.random.default_rng(7)
    spoiled = []
    for recording in recordings:
        beta, phi = recording.beta_rad.copy(), recording.phi_rad.copy()
        for angles in (beta, phi):
            hits = rng.random(angles.shape) < 0.02
            angles[hits] += 1e-3 * rng.choice([-1.0, 1.0], size=int(hits.sum()))
        flags = recording.flags.copy()
        flags[10:20] |= simulate.SATURATED
        beta[10:20] = 0.4  # what a reading at a stop might show: must not be fitted
        spoiled.append(recording._replace(beta_rad=beta, phi_rad=phi, flags=flags))
    calibration = estimation.estimate(bench_plan, spoiled)
    z = (calibration.estimate - true_vector(bench_plan)) / calibration.sigma
    assert np.max(np.abs(z)) < 3.5
    assert all(n >= 10 * len(recordings) for n in calibration.samples_excluded)
    assert all(
        n > 0.01 * used
        for n, used in zip(calibration.outliers, calibration.samples_used, strict=True)
    )


def _as_run_by_the_table(segment: plan.Segment) -> plan.Segment:
    """The segment as a real table might run it: 2 % fast, 3 % wide, late in phase and started
    off zero."""
    if segment.kind in ("rate", "centrifuge"):
        return segment.model_copy(
            update={"rate_rad_s": 1.02 * (segment.rate_rad_s or 0.0), "table_angle0_rad": 0.05}
        )
    if segment.kind == "oscillation":
        return segment.model_copy(
            update={"amplitude_rad": 1.03 * (segment.amplitude_rad or 0.0), "phase_rad": 0.3}
        )
    return segment


def test_measured_table_motion_replaces_the_commanded_one() -> None:
    # Truth: the true block. The bench ran the table differently from the plan's commands and
    # recorded its angle; refitting the motion to that column must recover the parameters
    # within 3σ, while trusting the commands biases them far beyond it.
    commanded = short_plan()
    actual = commanded.model_copy(
        update={"segments": [_as_run_by_the_table(s) for s in commanded.segments]}
    )
    recordings = simulate.simulate_plan(actual, seed=0)
    measured = bench.measured_plan(
        commanded, [r.t_s for r in recordings], [r.table_angle_rad for r in recordings]
    )
    for fitted, true_segment in zip(measured.segments, actual.segments, strict=True):
        if true_segment.rate_rad_s is not None:
            assert fitted.rate_rad_s == pytest.approx(true_segment.rate_rad_s, rel=1e-9)
        if true_segment.amplitude_rad is not None:
            assert fitted.amplitude_rad == pytest.approx(true_segment.amplitude_rad, rel=1e-6)
            assert fitted.phase_rad == pytest.approx(0.3, abs=1e-6)
    truth = true_vector(commanded)
    calibration = estimation.estimate(measured, recordings)
    # 51 parameters: one beyond 3σ has a chance of 13 %, beyond 3.5σ of 2 %.
    assert np.max(np.abs((calibration.estimate - truth) / calibration.sigma)) < 3.5
    trusting = estimation.estimate(commanded, recordings)
    assert np.max(np.abs((trusting.estimate - truth) / trusting.sigma)) > 10.0


def test_value_of_the_calibration_on_launch() -> None:
    # Truth: the analytic launch trajectory. The instruments are the plan's true block; the
    # navigation computer gets the nominal block, the calibrated one or the true one. The
    # calibrated block must close most of the gap between nominal and true.
    bench_plan = short_plan()
    calibration = estimation.estimate(bench_plan, simulate.simulate_plan(bench_plan, seed=0))
    rows = value.navigation_errors(bench_plan, calibration.block, duration_s=20.0)
    final = {name: row.final_position_error_m for name, row in rows.items()}
    gap = final["nominal"] - final["true"]
    assert gap > 1.0  # the tolerances matter: metres after 20 s
    assert final["calibrated"] - final["true"] < 0.01 * gap, final


def test_bench_static_and_centrifuge_closed_forms() -> None:
    # Truth: closed forms. At rest the block feels the Earth rate (magnitude ω_e) and the plumb
    # gravity; on a centrifuge turning at Ω about y with arm r along x, W gains Ω² r towards the
    # axis (−x), and ω gains Ω along y.
    text = """
name = "kinematics"
rate_hz = 100.0
[[segments]]
kind = "static"
duration_s = 1.0
mount_euler_deg = [30.0, 10.0, -20.0]
[[segments]]
kind = "centrifuge"
duration_s = 1.0
axis_b = [0.0, 2.0, 0.0]
rate_rad_s = 4.0
radius_b_m = [0.25, 0.0, 0.0]
[[segments]]
kind = "rate"
duration_s = 1.0
axis_b = [0.0, 2.0, 0.0]
rate_rad_s = 4.0
"""
    bench_plan = plan.parse_plan(text)
    static = bench.segment_motion(bench_plan, 0)
    g_l = bench.plumb_gravity_l_m_s2(bench_plan.site)
    np.testing.assert_allclose(
        np.linalg.norm(static.omega_b_rad_s, axis=1), earth.EARTH_RATE_RAD_S, rtol=1e-12
    )
    np.testing.assert_allclose(np.linalg.norm(static.w_b_m_s2, axis=1), np.linalg.norm(g_l))
    assert 9.80 < np.linalg.norm(g_l) < 9.82  # plumb gravity at 50° N
    np.testing.assert_allclose(static.omega_dot_b_rad_s2, 0.0, atol=1e-20)
    spin = bench.segment_motion(bench_plan, 1)
    # Remove the Earth's share (at most ~1e-4 of Ω) before comparing with the closed form.
    np.testing.assert_allclose(spin.omega_b_rad_s[:, 1], 4.0, atol=1e-4)
    # The same turn without the arm gives the gravity share; the difference is Ω × (Ω × r) =
    # −Ω² r along x (the Earth rate changes it by about 2 Ω ω_e r ≈ 1.5e-4 m/s²).
    turn = bench.segment_motion(bench_plan, 2)
    centripetal = spin.w_b_m_s2 - turn.w_b_m_s2
    expected = np.tile([-(4.0**2) * 0.25, 0.0, 0.0], (centripetal.shape[0], 1))
    np.testing.assert_allclose(centripetal, expected, atol=5e-4)


def test_allan_white_noise_arw_within_5_percent() -> None:
    # Truth: white noise of σ per sample at f_s has the one-sided PSD 2σ²/f_s and the Allan
    # deviation N/√τ with N = σ/√f_s (IEEE Std 952, C.1).
    rng = np.random.default_rng(11)
    sigma_rad, rate_hz = 1e-6, 1000.0
    fit = allan.allan_deviation(sigma_rad * rng.standard_normal(200_000), rate_hz)
    assert fit.random_walk == pytest.approx(sigma_rad / math.sqrt(rate_hz), rel=0.05)
    assert allan.pickoff_noise_std_rad(fit) == pytest.approx(sigma_rad, rel=0.05)


def test_allan_random_walk_rrw_within_10_percent() -> None:
    # Truth: a random walk with increments K √Δt n has the Allan deviation K √(τ/3) (C.4).
    rng = np.random.default_rng(12)
    k, rate_hz = 1e-5, 1000.0
    walk = np.cumsum(k * math.sqrt(1.0 / rate_hz) * rng.standard_normal(200_000))
    fit = allan.allan_deviation(walk, rate_hz)
    assert fit.rate_random_walk == pytest.approx(k, rel=0.10)


def test_allan_refuses_bad_series() -> None:
    with pytest.raises(InvalidInputError, match="at least 64 samples"):
        allan.allan_deviation(np.zeros(10), 100.0)
    with pytest.raises(InvalidInputError, match="NaN"):
        allan.allan_deviation(np.full(100, np.nan), 100.0)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (
            'name = "p"\nrate_hz = 100.0\n[[segments]]\nkind = "rate"\nduration_s = 1.0\n',
            "segments.0 = ",
        ),
        (
            'name = "p"\nrate_hz = 100.0\n[[segments]]\nkind = "spin"\nduration_s = 1.0\n',
            "segments.0.kind",
        ),
        (
            'name = "p"\nrate_hz = 100.0\n[[segments]]\nkind = "static"\nduration_s = 1.0\n'
            "axis_b = [1.0, 0.0, 0.0]\n",
            "axis_b: not allowed for kind 'static'",
        ),
        (
            'name = "p"\nrate_hz = 100.0\n[[segments]]\nkind = "oscillation"\nduration_s = 1.0\n'
            "axis_b = [1.0, 0.0, 0.0]\namplitude_rad = 0.1\nfrequency_hz = 40.0\n",
            "frequency_hz = 40.0: must be below rate_hz / 8",
        ),
        ('name = "p"\nrate_hz = 100.0\nsegments = []\n', "segments"),
        (
            'name = "p"\nrate_hz = 100.0\nspeed = 3\n[[segments]]\nkind = "static"\n'
            "duration_s = 1.0\n",
            "speed: unknown key",
        ),
    ],
)
def test_bad_plans_name_the_key(text: str, fragment: str) -> None:
    with pytest.raises(ScenarioError) as error:
        plan.parse_plan(text, "test plan")
    assert fragment.replace("Value error, ", "") in str(error.value), str(error.value)


def test_recordings_that_do_not_match_the_plan_are_refused(tmp_path: Any) -> None:
    bench_plan = short_plan()
    recordings = simulate.simulate_plan(bench_plan)
    paths = []
    for index, recording in enumerate(recordings[:-1]):
        path = tmp_path / f"s{index}.csv"
        path.write_text(simulate.recording_text(index, recording), encoding="utf-8")
        paths.append(path)
    with pytest.raises(InvalidInputError, match="has segments"):
        simulate.read_recordings(paths, bench_plan)
    bad = tmp_path / "bad.csv"
    bad.write_text(",".join(simulate.RECORDING_COLUMNS) + "\n0,0.0,x,0,0,0,0,0,0,0\n", "utf-8")
    with pytest.raises(InvalidInputError, match=r"line 2 .*beta_x_rad.*not a number"):
        simulate.read_recordings([bad], bench_plan)


def _sensitivities(bench_plan: plan.Plan) -> list[np.ndarray]:
    """The estimator's Jacobian blocks at the plan's nominal block (per reading G1 … A3,
    d reading / d parameter in rad per unit of scale)."""
    nominal = simulate.block_of(bench_plan.nominal)
    model = estimation._Model(bench_plan, simulate.plan_motions(bench_plan), nominal)
    return estimation._jacobian_blocks(model, np.zeros(len(model.table)))[1]


def test_misalignment_sensitivity_matches_the_gyro_equation() -> None:
    # Truth: the steady gyro equation (spec section 3). On a rate Ω about body y (G1's third
    # axis j), G1's axes turned by δ about its output axis z sense ω_i = Ω sin δ, ω_j = Ω cos δ;
    # linear in β and δ, C/H β = Ω δ + Ω β − (Q/H) Ω² (β + δ), so
    # dβ/dδ = Ω (1 − (Q/H) Ω) / (C/H − Ω + (Q/H) Ω²).
    bench_plan = short_plan()
    rate_y = [s for s in bench_plan.segments if s.kind == "rate" and s.axis_b == [0.0, 1.0, 0.0]]
    one = bench_plan.model_copy(update={"segments": rate_y})
    blocks = _sensitivities(one)
    g1 = simulate.block_of(one.nominal).gyros[0]
    c = g1.spring_rate_n_m_rad / g1.angular_momentum_kg_m2_s
    q = g1.q_kg_m2 / g1.angular_momentum_kg_m2_s
    omega = float(rate_y[0].rate_rad_s or 0.0)
    expected = omega * (1.0 - q * omega) / (c - omega + q * omega**2)
    measured = blocks[0][:, 7] / MISALIGNMENT_SCALE_RAD  # G1 misalignment about z
    assert np.allclose(measured, expected, rtol=1e-2), (measured.mean(), expected)


def test_misalignment_and_friction_observable_from_the_bench_plan_not_from_rest() -> None:
    # Truth: the instrument equations. At rest a gyro senses only the Earth rate (7.3e-5 rad/s),
    # so a mrad misalignment moves β by about 6e-9 rad: far below 1 µrad noise over 1 s, and a
    # pendulum at rest only sticks, which tells nothing of Q_co; the bench plan's rates mix the
    # input axes at 2-3 rad/s and observe every misalignment, and its swinging pendulums the
    # dry friction (Q_co sgn φ̇ reverses with φ̇).
    check = estimation.check_plan(short_plan())
    assert not check.unobservable
    assert not check.weak
    assert any("misalignment" in label for label in _labels(check))
    bench_plan = short_plan()
    static = bench_plan.model_copy(
        update={"segments": [s for s in bench_plan.segments if s.kind == "static"]}
    )
    still = estimation.check_plan(static)
    flagged = set(still.unobservable) | set(still.weak)
    for gyro in ("G1", "G2", "G3"):
        assert any(label.startswith(f"{gyro} misalignment") for label in flagged)
    for accelerometer in ("A1", "A2", "A3"):
        assert f"{accelerometer} Q_co/(mL)" in flagged


def test_frictionless_nominal_block_holds_q_co_at_zero() -> None:
    # Truth: the friction model. From Q_co = 0 any Q_co > 0 starts a turning pendulum stuck, so
    # a fit cannot move off 0: a nominal block without friction keeps it and says so.
    bench_plan = short_plan()
    assert bench_plan.true is not None
    true = bench_plan.true
    block = true.model_copy(
        update={
            name: getattr(true, name).model_copy(update={"friction_n_m": 0.0})
            for name in ("a1", "a2", "a3")
        }
    )
    frictionless = bench_plan.model_copy(update={"nominal": block, "true": block})
    calibration = estimation.estimate(frictionless, simulate.simulate_plan(frictionless, seed=0))
    friction = [n for n, p in enumerate(calibration.table) if p.key.startswith("friction")]
    assert np.all(calibration.estimate[friction] == 0.0)
    assert not np.any(calibration.free[friction])
    assert any("A1 Q_co/(mL)" in m and "no dry friction" in m for m in calibration.warnings)


def test_recordings_read_through_the_process_readers_in_any_format(tmp_path: Any) -> None:
    # Truth: the values written. The same segments as CSV (the simulated bench's format) and as
    # Parquet with an extra column, read by strapdown.logs, give the recordings bit for bit.
    import pyarrow as pa
    import pyarrow.parquet as pq

    bench_plan = short_plan()
    recordings = simulate.simulate_plan(bench_plan, seed=1)
    csv_paths, parquet_paths = [], []
    for index, recording in enumerate(recordings):
        csv_path = tmp_path / f"segment_{index:03d}.csv"
        csv_path.write_text(simulate.recording_text(index, recording), encoding="utf-8")
        csv_paths.append(csv_path)
        columns: dict[str, Any] = {"segment": np.full(recording.t_s.shape, index, np.int64)}
        columns["t_s"] = recording.t_s
        for axis, name in enumerate("xyz"):
            columns[f"beta_{name}_rad"] = recording.beta_rad[:, axis]
            columns[f"phi_{name}_rad"] = recording.phi_rad[:, axis]
        columns["table_angle_rad"] = recording.table_angle_rad
        columns["flags"] = recording.flags.astype(np.int64)
        columns["operator_note"] = np.zeros(recording.t_s.shape)
        parquet_path = tmp_path / f"segment_{index:03d}.parquet"
        pq.write_table(pa.table(columns), parquet_path)
        parquet_paths.append(parquet_path)
    for paths in (csv_paths, parquet_paths):
        read = simulate.read_recordings(paths, bench_plan)
        for written, got in zip(recordings, read, strict=True):
            for a, b in zip(written, got, strict=True):
                np.testing.assert_array_equal(a, b)
    broken = tmp_path / "broken.csv"
    text = simulate.recording_text(0, recordings[0]).splitlines()
    row = text[3].split(",")
    row[4] = "nan"
    broken.write_text("\n".join([*text[:3], ",".join(row), *text[4:]]) + "\n", encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r"line 4.*beta_z_rad"):
        simulate.read_recordings([broken, *csv_paths[1:]], bench_plan)

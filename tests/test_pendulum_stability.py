"""The pendulum's static stability limit (docs/model.md section 3): the derived limit
k_Y/(m L) against the paper's parameters, the UNSTABLE_PENDULUM flag against that closed form
on the launch truth (whose axial specific force passes it), and the validation warning."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr

from strapdown import evaluation
from strapdown.errors import PendulumStabilityWarning
from strapdown.flags import Flag
from strapdown.sensors import SensorBlock

BLOCK = SensorBlock.paper()
A3 = BLOCK.accelerometers[2]  # hinge Y, input Z, arm along body x
LIMIT_M_S2 = 15.6e-3 / (30e-3 * 12e-3)  # k_Y / (m L) of the paper's instruments


def test_the_paper_instruments_limit_is_43_m_s2() -> None:
    assert A3.spring_rate_n_m_rad / (A3.mass_kg * A3.arm_m) == pytest.approx(LIMIT_M_S2, 1e-15)
    assert pytest.approx(43.33, abs=0.01) == LIMIT_M_S2


def test_stiffness_ratio_is_the_closed_form() -> None:
    # A3 at φ = 0.1 rad, W = (W_x, 0, W_z), no rotation: k_eff = k_Y + mL(W_z sin φ − W_x cos φ).
    w = np.array([[30.0, 0.0, 2.0], [LIMIT_M_S2, 0.0, 0.0], [50.0, 0.0, 0.0]])
    phi = np.array([[0.0, 0.1, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    ratio = evaluation.pendulum_stiffness_ratio(np.zeros_like(w), w, phi, BLOCK)
    m_l = A3.mass_kg * A3.arm_m
    expected = 1 + m_l * (2.0 * np.sin(0.1) - 30.0 * np.cos(0.1)) / A3.spring_rate_n_m_rad
    assert ratio[0, 1] == pytest.approx(expected, rel=1e-14)
    assert abs(ratio[1, 1]) < 1e-14  # exactly at the limit: no stiffness left
    assert ratio[2, 1] == pytest.approx(1 - 50.0 / LIMIT_M_S2, rel=1e-14)
    # Hinge X (A2) has its arm along z and hinge Z (A1) along y: W_x does not touch them.
    assert ratio[2, 0] == pytest.approx(1.0)
    assert ratio[2, 2] == pytest.approx(1.0)


@pytest.fixture(scope="module")
def launch() -> xr.Dataset:
    return evaluation.sample_truth("launch", rate_hz=100.0, duration_s=120.0)


def test_past_the_limit_the_pendulum_leaves_zero_and_is_flagged_until_it_finds_a_new_balance(
    launch: xr.Dataset,
) -> None:
    readings = evaluation.sensor_readings(launch, true_block=BLOCK)
    flagged = readings.flags & Flag.UNSTABLE_PENDULUM != 0
    w_x = launch["w_b_m_s2"].to_numpy()[:, 0]
    phi_a3 = readings.phi_rad[:, 1]
    over = np.nonzero(w_x > LIMIT_M_S2)[0]
    assert over.size > 0
    # Below the limit nothing is flagged and A3 stays near zero (W_z = 0 on this truth); the
    # first flagged sample is the first past the limit (the rates move it by < 0.05 m/s²).
    first = int(np.argmax(flagged))
    assert not flagged[w_x < LIMIT_M_S2 - 0.05].any()
    assert abs(w_x[first] - LIMIT_M_S2) < 0.05
    assert np.abs(phi_a3[: over[0]]).max() < 1e-3
    # Past it the small-angle balance is unstable and the pendulum swings out to the balance
    # k_Y φ = m L W_x sin φ, i.e. φ / sin φ = W_x / W_crit; there it is stiff again, unflagged.
    target = w_x[-1] / LIMIT_M_S2
    grid = np.linspace(1e-3, 1.2, 200_001)
    balance = grid[np.argmin(np.abs(grid / np.sin(grid) - target))]
    assert abs(phi_a3[-1] - balance) < 0.02, (phi_a3[-1], balance)
    assert not flagged[-1]


def test_a_truth_near_the_limit_warns_and_one_far_from_it_does_not(launch: xr.Dataset) -> None:
    with pytest.warns(PendulumStabilityWarning, match=r"A3 \(hinge axis Y\).*arm axis X") as caught:
        evaluation.warn_near_pendulum_instability(launch, BLOCK)
    assert len(caught) == 1
    assert "43.33 m/s²" in str(caught[0].message)
    early = launch.isel(time=slice(0, 800))  # the first 8 s: 1.4 g to ~2 g
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        evaluation.warn_near_pendulum_instability(early, BLOCK)


def test_the_chunked_run_flags_and_warns_as_the_one_shot_readings_do(launch: xr.Dataset) -> None:
    """The pipeline's forward stage, fed in chunks of 1000 samples, gives the same
    UNSTABLE_PENDULUM samples as one ``sensor_readings`` call, and one warning for the run."""
    from strapdown.pipeline import RunPlan, run_plan

    expected = evaluation.sensor_readings(launch, true_block=BLOCK).flags
    plan = RunPlan.of_truth(
        "launch", rate_hz=100.0, duration_s=120.0, levels=("naive",), chunk_samples=1000
    )
    with pytest.warns(PendulumStabilityWarning, match=r"A3 \(hinge axis Y\)") as caught:
        run = run_plan(plan).runs["naive"]
    assert len(caught) == 1
    got = run["sensor_flags"].to_numpy()
    assert (got & Flag.UNSTABLE_PENDULUM).any()
    np.testing.assert_array_equal(
        got & Flag.UNSTABLE_PENDULUM, expected[: got.size] & Flag.UNSTABLE_PENDULUM
    )

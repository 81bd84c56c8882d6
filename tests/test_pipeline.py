"""The run pipeline (issue 11 item 7, issue 12 "Long runs in bounded memory"): a scenario's one
pass down, scenario → :class:`strapdown.pipeline.RunPlan` → stages → result, computed in chunks.

The reference for every chunked result is the one-shot computation of the same stages on the
whole run (``strapdown._core.deflection_angles``, ``truth.sample`` on every time,
``evaluation.sensor_readings`` / ``navigate_readings``): chunking must not change a single bit.
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from strapdown import (
    _core,
    _resources,
    evaluation,
    instruments,
    pipeline,
    sensors,
    simulation,
    truth,
)
from strapdown.errors import InvalidInputError, ScenarioError
from strapdown.evaluation import InstrumentErrors
from strapdown.instruments import PickoffErrors
from strapdown.scenario import builtin_text, load_scenario, parse_scenario
from strapdown.sensors import SensorBlock

STRAPDOWN = (sys.executable, "-m", "strapdown")


def _motion(kind: truth.TrajectoryKind, rate_hz: float, duration_s: float) -> xr.Dataset:
    return evaluation.sample_truth(kind, rate_hz=rate_hz, duration_s=duration_s)


def _chunked_forward(
    motion: xr.Dataset, block: SensorBlock, physics: str, sizes: list[int]
) -> tuple[np.ndarray, ...]:
    model = _core.ForwardModel(block, physics, sensors.DEFAULT_MAX_STEP_S, False, [None] * 6)
    t_s = motion["t_s"].to_numpy()
    arrays = [
        motion[name].to_numpy() for name in ("omega_b_rad_s", "omega_dot_b_rad_s2", "w_b_m_s2")
    ]
    parts: list[tuple[np.ndarray, ...]] = []
    start, k = 0, 0
    while start < t_s.size:
        stop = min(start + sizes[k % len(sizes)], t_s.size)
        assert model.next_sample <= start
        parts.append(
            model.feed(t_s[start:stop], *(np.ascontiguousarray(a[start:stop]) for a in arrays))
        )
        start, k = stop, k + 1
    parts.append(model.finish())
    return tuple(np.concatenate([part[i] for part in parts]) for i in range(4))


@pytest.mark.parametrize("physics", ["full", "paper", "naive"])
@pytest.mark.parametrize("sizes", [[1], [2, 5, 1], [64], [10_000]])
def test_the_forward_model_in_chunks_is_the_one_shot_model_bit_for_bit(
    physics: str, sizes: list[int]
) -> None:
    """The pendulums with dry friction (stuck phases) on the launch's rising specific force,
    against one ``deflection_angles`` call over the whole run."""
    block = SensorBlock.paper(friction_n_m=2e-6)
    motion = _motion("launch", 1000.0, 0.6)
    one_shot = _core.deflection_angles(
        motion["t_s"].to_numpy(),
        motion["omega_b_rad_s"].to_numpy(),
        motion["omega_dot_b_rad_s2"].to_numpy(),
        motion["w_b_m_s2"].to_numpy(),
        block,
        physics,
        sensors.DEFAULT_MAX_STEP_S,
        False,
        [None] * 6,  # every instrument aligned
    )
    chunked = _chunked_forward(motion, block, physics, sizes)
    assert one_shot[3].any() if physics == "full" else True  # friction flags do occur
    for expected, got in zip(one_shot, chunked, strict=True):
        np.testing.assert_array_equal(got, expected)


def test_the_forward_model_refuses_times_that_go_back_across_chunks() -> None:
    motion = _motion("static", 100.0, 0.2)
    model = _core.ForwardModel(SensorBlock.paper(), "full", 1e-3, False, [None] * 6)
    t_s = motion["t_s"].to_numpy()
    arrays = [
        motion[name].to_numpy() for name in ("omega_b_rad_s", "omega_dot_b_rad_s2", "w_b_m_s2")
    ]
    model.feed(t_s[:10], *(np.ascontiguousarray(a[:10]) for a in arrays))
    with pytest.raises(InvalidInputError, match=r"t_s\[10\]"):
        model.feed(t_s[5:10], *(np.ascontiguousarray(a[5:10]) for a in arrays))


def test_a_truth_sampled_in_chunks_keeps_its_quaternion_sign() -> None:
    """Two full turns of yaw: q passes through sign changes that only the continuity across
    chunk boundaries keeps as in one call over every time."""
    knots = truth.Waypoints(
        t_s=np.array([0.0, 1.0, 2.0, 3.0]),
        r_i_m=np.zeros((4, 3)),
        euler_rad=np.column_stack([np.linspace(0.0, 4 * np.pi, 4), np.zeros(4), np.zeros(4)]),
    )
    plan = pipeline.RunPlan.of_truth(knots, rate_hz=200.0, levels=("paper",), chunk_samples=37)
    whole = truth.sample(knots, plan.times(0, plan.sample_count))
    previous = None
    parts = []
    for start in range(0, plan.sample_count, plan.chunk_samples):
        stop = min(start + plan.chunk_samples, plan.sample_count)
        part = pipeline._truth_stage(plan, start, stop, previous)
        previous = part["q_ib"].to_numpy()[-1]
        parts.append(part["q_ib"].to_numpy())
    q = np.concatenate(parts)
    assert np.any(q[:, 0] < 0.0)
    assert np.any(q[:, 0] > 0.0)
    np.testing.assert_array_equal(q, whole["q_ib"].to_numpy())


ERRORS = InstrumentErrors(
    pickoff={
        "G1": PickoffErrors(noise_std_rad=1e-5, bias_rad=2e-6),
        "A2": PickoffErrors(noise_std_rad=3e-5, quantization_rad=1e-6),
    },
    misalignment_rad={"G2": (1e-3, 0.0, -2e-3), "A3": (0.0, 5e-4, 0.0)},
    parameter_errors={"gyros.angular_momentum_kg_m2_s": 0.01},
    seed=7,
)


def _one_shot(
    kind: truth.TrajectoryKind, rate_hz: float, duration_s: float, decimation: int
) -> xr.Dataset:
    """The stages on the whole run at once, the way a single call computes them."""
    truth_dataset = evaluation.sample_truth(kind, rate_hz=rate_hz, duration_s=duration_s)
    readings = evaluation.sensor_readings(truth_dataset, errors=ERRORS)
    block = instruments.with_parameter_errors(SensorBlock.paper(), ERRORS.parameter_errors)
    navigation = evaluation.navigate_readings(
        truth_dataset, readings, level="full", block=block, decimation=decimation
    )
    return evaluation._combined(navigation, truth_dataset, readings, ERRORS)


@pytest.mark.parametrize("chunk_samples", [8, 333, 10_000])
def test_a_truth_run_in_chunks_is_the_one_shot_run_bit_for_bit(chunk_samples: int) -> None:
    """Noise, misalignment and parameter errors, decimation 7 (the last sample kept too)."""
    plan = pipeline.RunPlan.of_truth(
        "manoeuvre",
        rate_hz=200.0,
        duration_s=3.0,
        levels=("full",),
        errors=ERRORS,
        decimation=7,
        chunk_samples=chunk_samples,
    )
    assert plan.sample_count == 601
    assert plan.kept_rows == 87
    run = pipeline.run_plan(plan).runs["full"]
    xr.testing.assert_identical(run, _one_shot("manoeuvre", 200.0, 3.0, 7))


def test_an_angles_scenario_in_chunks_is_process_angles_bit_for_bit() -> None:
    """The paper's scenario, 3 s: the pipeline in chunks of 97 samples against one
    ``process_angles`` call on every sample (the call the scenario made before)."""
    scenario = load_scenario("paper").with_overrides(duration_s=3.0)
    plan = pipeline.RunPlan.of_scenario(scenario, chunk_samples=97)
    run = pipeline.run_plan(plan).runs[scenario.compensation.level]
    t_s, beta_rad, phi_rad = simulation.sensor_angles(scenario)
    expected = sd_process_angles(scenario, t_s, beta_rad, phi_rad, plan)
    xr.testing.assert_identical(run.drop_vars(["beta_rad", "phi_rad"]), expected)
    index = np.searchsorted(t_s, run["t_s"].to_numpy())
    np.testing.assert_array_equal(run["beta_rad"].to_numpy(), beta_rad[index])
    np.testing.assert_array_equal(run["phi_rad"].to_numpy(), phi_rad[index])


def sd_process_angles(
    scenario: object,
    t_s: np.ndarray,
    beta_rad: np.ndarray,
    phi_rad: np.ndarray,
    plan: pipeline.RunPlan,
) -> xr.Dataset:
    from strapdown.navigation import process_angles

    return process_angles(
        t_s, beta_rad, phi_rad, plan.computer_block, level=plan.levels[0], config=plan.navigation
    )


def test_the_plan_holds_every_value_in_force() -> None:
    plan = simulation.plan(load_scenario("static"))
    described = plan.description()
    assert described["sample_count"] == 60_001
    assert described["levels"] == ["full"]
    assert described["truth_parameters"] == truth.PARAMETERS["static"]
    assert described["navigation"]["earth_rotation"] == 1
    assert described["max_step_s"] == sensors.DEFAULT_MAX_STEP_S
    assert len(described["true_block"]["gyros"]) == 3
    with pytest.raises(AttributeError):
        plan.rate_hz = 1.0  # type: ignore[misc]


def test_a_run_larger_than_memory_is_refused_naming_the_keys(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    scenario = load_scenario("static").with_overrides(duration_s=36_000.0)
    plan = simulation.plan(scenario)
    monkeypatch.setattr(_resources, "available_memory_bytes", lambda: 10**8)
    with pytest.raises(InvalidInputError, match=r"outputs\.decimation") as caught:
        pipeline.check_resources(plan)
    assert "36000001 output rows" in str(caught.value)


def test_a_run_larger_than_the_free_disk_is_refused(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    plan = simulation.plan(load_scenario("static"))
    monkeypatch.setattr(shutil, "disk_usage", lambda path: type("U", (), {"free": 1000}))
    with pytest.raises(InvalidInputError, match=r"GB free; raise outputs\.decimation"):
        pipeline.check_resources(plan, tmp_path / "out")


def test_the_sample_cap_is_gone() -> None:
    """25 million samples (over the former cap of 20 million) make a valid scenario."""
    scenario = load_scenario("static").with_overrides(duration_s=25_000.0)
    assert scenario.sampling.sample_count == 25_000_001


def test_an_unknown_parameter_of_all_instruments_is_named_as_written() -> None:
    """Defect 9: ``gyros.foo`` was reported as ``gyros.0.foo``."""
    with pytest.raises(InvalidInputError, match=r"unknown parameter 'gyros\.foo' of Gyro"):
        instruments.with_parameter_errors(SensorBlock.paper(), {"gyros.foo": 0.01})


def test_a_run_past_the_last_waypoint_names_the_key_and_the_file(tmp_path: Path) -> None:
    text = builtin_text("static").replace(
        'kind = "static"                     # at rest on the Earth (fixed in P)',
        'kind = "waypoints"',
    )
    start = text.index("[truth.parameters]")
    end = text.index("# Errors of the real")
    knots = "".join(
        f"[[truth.waypoints]]\nt_s = {t}\nr_i_m = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\n\n"
        for t in (0.0, 5.0, 10.0)
    )
    path = tmp_path / "knots.toml"
    path.write_text(text[:start] + knots + text[end:], encoding="utf-8")
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    message = str(caught.value)
    assert str(path) in message
    assert "sampling.duration_s = 60" in message
    assert "truth.waypoints" in message
    assert "end at t_s = 10 s" in message
    parse_scenario(
        path.read_text(encoding="utf-8").replace("duration_s = 60.0", "duration_s = 10.0")
    )


@pytest.mark.parametrize("number", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_a_long_run_ends_it_at_once(tmp_path: Path, number: int) -> None:
    """Issue 12, defect 6: Ctrl-C (and SIGTERM) acted after 1.17-1.35 s, most of it the
    interpreter's teardown with the run still computing. The bound here is loose for a loaded
    host (5 s); docs/benchmarks.md gives the figure measured."""
    target = tmp_path / "out"
    run = subprocess.Popen(
        [*STRAPDOWN, "run", "static", "--duration-s", "3600", "-o", str(target), "--quiet"],
        stderr=subprocess.PIPE,
        text=True,
    )
    lock = tmp_path / ".out.lock"
    deadline = time.monotonic() + 300
    while not lock.exists():  # the folder is claimed just before the navigation starts
        assert run.poll() is None, run.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.02)
    time.sleep(0.5)
    sent = time.monotonic()
    run.send_signal(number)
    _, stderr = run.communicate(timeout=60)
    elapsed_s = time.monotonic() - sent
    assert run.returncode == 128 + number, stderr
    assert stderr.endswith(
        f"interrupted: {signal.Signals(number).name}; no output folder was written\n"
    )
    assert elapsed_s < 5.0
    assert list(tmp_path.iterdir()) == []


def test_summary_json_records_the_run_plan(tmp_path: Path) -> None:
    """The values in force are written from the plan the run used, defaults included."""
    target = tmp_path / "out"
    done = subprocess.run(
        [
            *STRAPDOWN,
            "run",
            "static",
            "--duration-s",
            "0.05",
            "--rate-hz",
            "100",
            "-o",
            str(target),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads((target / "summary.json").read_text(encoding="utf-8"))
    recorded = summary["metadata"]["run_plan"]
    expected = simulation.plan(
        load_scenario("static").with_overrides(duration_s=0.05, rate_hz=100.0)
    ).description()
    assert recorded == json.loads(json.dumps(expected))
    assert recorded["sample_count"] == summary["samples"] == 6

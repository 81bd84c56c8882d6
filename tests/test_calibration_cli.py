"""The calibration commands end to end (issue 15): simulate a bench, calibrate from its
recordings, and run the written scenario with `strapdown run`; bad input exits with code 2 and a
message naming the key. Truth: the plan's true block, which the written block must match within
the stated σ, and the scenario reader, which must give back exactly the block written."""

from __future__ import annotations

import json
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from test_cli import assert_bad_input, strapdown

from strapdown.calibration.parameters import ratios_of
from strapdown.calibration.plan import load_plan
from strapdown.calibration.simulate import block_of
from strapdown.scenario import load_scenario
from strapdown.simulation import sensor_block


def _short_plan_file(folder: Path) -> Path:
    text = resources.files("strapdown.calibration").joinpath("plans/bench.toml").read_text()
    text = text.replace("rate_hz = 1000.0", "rate_hz = 100.0").replace(
        "duration_s = 2.0", "duration_s = 1.0"
    )
    path = folder / "plan.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_simulate_calibrate_run_round_trip(tmp_path: Path) -> None:
    plan_file = _short_plan_file(tmp_path)
    recordings = tmp_path / "bench"
    process = strapdown("calibration", "simulate", str(plan_file), "-o", str(recordings))
    assert process.returncode == 0, process.stderr
    files = sorted(recordings.glob("segment_*.csv"))
    assert len(files) == 16
    out = tmp_path / "calibrated"
    process = strapdown(
        "calibrate",
        *map(str, files),
        "--plan",
        str(plan_file),
        "-o",
        str(out),
        "--scenario",
        "launch",
    )
    assert process.returncode == 0, process.stderr
    assert "G1" in process.stdout
    assert "C/H" in process.stdout
    for name in (
        "instruments.toml",
        "scenario.toml",
        "parameters.csv",
        "calibration.json",
        "correlation.png",
        "residuals.png",
        "allan.png",
    ):
        assert (out / name).is_file(), name
    # The folder's report (issue 17) holds the parameter table and the figures, inline.
    page = (out / "report.html").read_text(encoding="utf-8")
    header = (out / "parameters.csv").read_text(encoding="utf-8").splitlines()[0].split(",")
    assert all(f">{column}<" in page for column in header)
    assert page.count("data:image/png;base64,") >= 3
    report = json.loads((out / "calibration.json").read_text())
    # The written scenario's block is the calibrated one, and its ratios lie within 3σ of the
    # true block's.
    scenario = load_scenario(out / "scenario.toml")
    block = sensor_block(scenario)
    written = ratios_of(block).ravel()
    ratio_rows = [
        r
        for r in report["parameters"]
        if not r["key"].startswith(("bias", "misalignment", "friction"))
    ]
    estimates = np.array([r["estimate"] for r in ratio_rows])
    sigmas = np.array([r["sigma"] for r in ratio_rows])
    np.testing.assert_allclose(written, estimates, rtol=1e-12)
    # The estimated biases are the block's pick-off zero offsets, Q_co/(mL) its friction.
    items = (*block.gyros, *block.accelerometers)
    biases = [r["estimate"] for r in report["parameters"] if r["key"] == "bias_rad"]
    assert [item.pickoff_bias_rad for item in items] == biases
    frictions = [r["estimate"] for r in report["parameters"] if r["key"].startswith("friction")]
    for accelerometer, friction in zip(block.accelerometers, frictions, strict=True):
        ml = accelerometer.mass_kg * accelerometer.arm_m
        assert accelerometer.friction_n_m / ml == pytest.approx(friction, rel=1e-12)
    plan = load_plan(plan_file)
    assert plan.true is not None
    truth = ratios_of(block_of(plan.true)).ravel()
    assert np.max(np.abs(written - truth) / sigmas) < 3.0
    assert set(report["allan"]) == {"G1", "G2", "G3", "A1", "A2", "A3"}
    # The Allan noise, as the scenario's [instrument_errors] tables, is the bench's 1 µrad
    # within the scatter of a 2 s static segment (200 samples: about ±25 %).
    noise = tomllib.loads((out / "instrument_errors.toml").read_text())["instrument_errors"]
    for name in ("G1", "A1"):
        assert 0.6e-6 < noise[name]["noise_std_rad"] < 1.5e-6
    # `strapdown run` takes the written scenario as it is.
    process = strapdown(
        "run", str(out / "scenario.toml"), "--duration-s", "2", "-o", str(tmp_path / "run"), "-q"
    )
    assert process.returncode == 0, process.stderr
    assert (tmp_path / "run" / "summary.json").is_file()
    # `calibration check` names no unobservable parameter for this plan.
    process = strapdown("calibration", "check", str(plan_file))
    assert process.returncode == 0, process.stderr
    assert "unobservable" not in process.stdout


def test_bad_plan_and_recordings_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nrate_hz = 100.0\n[[segments]]\nkind = "rate"\nduration_s = 1.0\n')
    assert_bad_input(strapdown("calibration", "check", str(bad)), "axis_b", "required")
    assert_bad_input(
        strapdown("calibration", "simulate", str(tmp_path / "missing.toml"), "-o", "x"),
        "cannot read plan file",
    )
    plan_file = _short_plan_file(tmp_path)
    junk = tmp_path / "junk.csv"
    junk.write_text("a,b\n1,2\n")
    assert_bad_input(
        strapdown("calibrate", str(junk), "--plan", str(plan_file), "-o", str(tmp_path / "o")),
        "junk.csv",
        "has no column 'segment'",
    )
    assert not (tmp_path / "o").exists()
    assert_bad_input(
        strapdown("calibration", "check", str(plan_file), "--noise-std-rad", "-1"),
        "--noise-std-rad must be > 0",
    )

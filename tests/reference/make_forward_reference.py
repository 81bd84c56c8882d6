"""Writes ``forward_reference.npz``: the `full` forward model's deflection angles on the built-in
``launch`` (120 s) and ``manoeuvre`` (600 s) scenarios at 1 kHz, as computed by the base commit
44d535a (classical Runge–Kutta, sub-steps of 5e-5 s) before issue 14 changed the integrator.

Run from the repository root with the base commit's package installed:
``python tests/reference/make_forward_reference.py``. The file keeps every ``STRIDE``-th sample
(the test reruns the whole span and compares those rows), so it stays small.
"""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

import numpy as np

from strapdown import evaluation, scenario, simulation

STRIDE = {"launch": 100, "manoeuvre": 1000}
"""Every how many samples a row is kept."""


def angles(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """t_s, β, φ of the scenario's instruments on its truth (no instrument errors)."""
    loaded = scenario.load_scenario(name)
    assert loaded.truth is not None
    truth_dataset = simulation.scenario_truth(loaded)
    readings = evaluation.sensor_readings(truth_dataset, true_block=simulation.sensor_block(loaded))
    return truth_dataset["t_s"].to_numpy(), readings.beta_rad, readings.phi_rad


def main() -> None:
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
    ).stdout.strip()
    arrays: dict[str, Any] = {"commit": np.array(commit)}
    for name, stride in STRIDE.items():
        t_s, beta_rad, phi_rad = angles(name)
        arrays[f"{name}_stride"] = np.array(stride)
        arrays[f"{name}_t_s"] = t_s[::stride]
        arrays[f"{name}_beta_rad"] = beta_rad[::stride]
        arrays[f"{name}_phi_rad"] = phi_rad[::stride]
    np.savez_compressed(Path(__file__).with_name("forward_reference.npz"), **arrays)


if __name__ == "__main__":
    main()

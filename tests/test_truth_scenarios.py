"""``waypoints`` and ``replay`` truths from a scenario file (issue 6: every trajectory kind usable
from a scenario). Independent truth: motion quadratic in time, which the C² spline reproduces
exactly, so its end position is the closed form ½ a t²."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import strapdown
from strapdown import earth, outputs, truth
from strapdown.errors import ScenarioError
from strapdown.scenario import parse_scenario

ACCELERATION_NORTH_M_S2 = 0.2
KNOT_TIMES_S = (0.0, 5.0, 10.0)

HEADER = """
name = "spline"
[sampling]
duration_s = 10.0
rate_hz = 100.0
[compensation]
level = "full"
[launch]
latitude_deg = 50.0
longitude_deg = 36.25
"""


def waypoints_toml() -> str:
    knots = "".join(
        f"[[truth.waypoints]]\nt_s = {t}\n"
        f"r_i_m = [{0.5 * ACCELERATION_NORTH_M_S2 * t * t}, 0.0, 0.0]\n"
        "euler_deg = [0.0, 0.0, 0.0]\n"
        for t in KNOT_TIMES_S
    )
    return HEADER + '[truth]\nkind = "waypoints"\n' + knots


def test_a_waypoints_scenario_flies_its_spline_and_full_follows_it() -> None:
    result = strapdown.simulate(parse_scenario(waypoints_toml()))
    final_true_r = result["true_r_i_m"].isel(time=-1).to_numpy()
    # ½ a t² north after 10 s: the spline through knots of a quadratic motion is that motion.
    np.testing.assert_allclose(final_true_r, [10.0, 0.0, 0.0], atol=1e-9)
    # Exact instruments at the full level: only integration error is left (second order, 100 Hz).
    assert float(result["position_error_norm_m"].max()) < 1e-3


def test_a_replay_scenario_reads_a_trajectory_csv(tmp_path: Path) -> None:
    spline = parse_scenario(waypoints_toml()).truth
    assert spline is not None
    motion = spline.trajectory()
    assert isinstance(motion, truth.Waypoints)
    sampled = truth.sample(motion, np.arange(0.0, 10.0 + 1e-9, 0.01), launch_site=earth.KHARKIV)
    csv = tmp_path / "trajectory.csv"
    outputs.write_csv(sampled, csv)
    replay_text = HEADER + f'[truth]\nkind = "replay"\ncsv_path = "{csv}"\n'
    result = strapdown.simulate(parse_scenario(replay_text))
    np.testing.assert_allclose(
        result["true_r_i_m"].isel(time=-1).to_numpy(), [10.0, 0.0, 0.0], atol=1e-9
    )
    # ω̇ of a replay is a finite difference of the file's ω; here ω = 0, so it is exact too.
    assert float(result["position_error_norm_m"].max()) < 1e-3


@pytest.mark.parametrize(
    ("truth_section", "match"),
    [
        ('kind = "waypoints"\n', "truth.waypoints: required"),
        ('kind = "replay"\n', "truth.csv_path: required"),
        ('kind = "static"\ncsv_path = "x.csv"\n', "truth.csv_path: required for kind 'replay'"),
        ('kind = "waypoints"\n[truth.parameters]\nr_l_x_m = 1.0\n', "takes no parameters"),
        (
            'kind = "waypoints"\n[[truth.waypoints]]\nt_s = 0.0\n'
            "r_i_m = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\n",
            "at least 3 knots",
        ),
    ],
)
def test_a_truth_section_missing_what_its_kind_needs_is_refused(
    truth_section: str, match: str
) -> None:
    with pytest.raises(ScenarioError, match=match):
        parse_scenario(HEADER + "[truth]\n" + truth_section)

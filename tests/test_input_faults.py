"""Bad Python calls of issue 12, defect 9: each refused with a typed error that names the
argument, in the words of the argument the caller passed."""

from __future__ import annotations

import re
import sys

import numpy as np
import pytest

import strapdown
from strapdown.compensation import recover
from strapdown.errors import InvalidInputError, RunStoppedError
from strapdown.flags import Flag
from strapdown.navigation import process_angles
from strapdown.sensors import SensorBlock

T_S = np.arange(100) * 1e-3
ZEROS = np.zeros((100, 3))
W_REST = np.tile([0.0, 9.81, 0.0], (100, 1))


@pytest.mark.parametrize("decimation", [10**30, sys.maxsize + 1])
def test_a_decimation_beyond_the_cores_integers_is_refused_by_name(decimation: int) -> None:
    # It used to reach the compiled core and fail there with an untyped OverflowError.
    with pytest.raises(InvalidInputError, match=r"decimation must be an integer from 1 to \d+"):
        strapdown.NavigationConfig(decimation=decimation)


def test_the_largest_decimation_still_runs_and_keeps_first_and_final_samples() -> None:
    config = strapdown.NavigationConfig(decimation=sys.maxsize)
    result = strapdown.navigate(T_S, ZEROS, W_REST, config=config)
    np.testing.assert_array_equal(result["t_s"].values, [T_S[0], T_S[-1]])


@pytest.mark.parametrize("argument", ["omega_b_rad_s", "w_b_m_s2"])
def test_complex_arrays_are_refused_not_cast(argument: str) -> None:
    arrays = {"omega_b_rad_s": ZEROS, "w_b_m_s2": W_REST}
    arrays[argument] = arrays[argument] + 1e-3j
    with pytest.raises(InvalidInputError, match=rf"{argument} must be real, got complex"):
        strapdown.navigate(T_S, arrays["omega_b_rad_s"], arrays["w_b_m_s2"])


def test_complex_times_are_refused_by_name() -> None:
    with pytest.raises(InvalidInputError, match=r"t_s must be real, got complex"):
        recover(T_S.astype(complex), ZEROS, ZEROS, SensorBlock.paper())


def test_an_uneven_interval_names_both_samples_by_number() -> None:
    t_s = T_S.copy()
    t_s[16:] += 3e-4
    with pytest.raises(InvalidInputError) as caught:
        recover(t_s, ZEROS, ZEROS, SensorBlock.paper())
    message = str(caught.value)
    found = re.search(r"t_s\[(\d+)\] - t_s\[(\d+)\] = ", message)
    assert found is not None, message
    assert int(found[2]) == int(found[1]) - 1, message


def test_a_nan_angle_is_flagged_by_recover_and_refused_by_process_angles() -> None:
    # The documented split: recover returns every sample, a NaN one flagged INVALID_INPUT with
    # the samples its stencils reach; process_angles cannot navigate through a sample without
    # ω and W and refuses the call, naming the value.
    beta_rad = ZEROS.copy()
    beta_rad[50, 1] = np.nan
    recovered = recover(T_S, beta_rad, ZEROS, SensorBlock.paper())
    assert recovered.flags[50] & Flag.INVALID_INPUT
    assert np.isnan(recovered.omega_b_rad_s[50]).any()
    assert not recovered.flags[40] & Flag.INVALID_INPUT
    with pytest.raises(InvalidInputError, match=r"beta_rad\[50, 1\] is nan"):
        process_angles(T_S, beta_rad, ZEROS)


def test_a_specific_force_that_leaves_the_earths_sphere_stops_as_diverged() -> None:
    # W = 1e30 m/s² once ran on to r ≈ 4.9e30 m with flags 0; past MAX_RADIUS_M (1.5e9 m) the
    # run now stops, the rows before it finite.
    with pytest.raises(RunStoppedError) as caught:
        strapdown.navigate(T_S, ZEROS, np.tile([1e30, 0.0, 0.0], (100, 1)))
    assert caught.value.kind == "diverged"
    assert "1500000000 m (the Earth's sphere of influence)" in str(caught.value)
    partial = caught.value.partial
    assert partial is not None
    assert np.isfinite(partial["r_i_m"].values).all()
    assert (np.linalg.norm(partial["r_i_m"].values, axis=1) < 1.5e9).all()


def test_an_overflowing_total_acceleration_stops_naming_the_column() -> None:
    # Yawed 45° about y_L, C_IBᵀ W of x and z components near f64::MAX overflows in a_I.
    config = strapdown.NavigationConfig(initial_euler_rad=(np.pi / 4, 0.0, 0.0))
    with pytest.raises(RunStoppedError) as caught:
        strapdown.navigate(T_S, ZEROS, np.tile([1.7e308, 0.0, 1.7e308], (100, 1)), config=config)
    assert (caught.value.kind, caught.value.sample) == ("non-finite-output", 0)
    assert "a_i_m_s2 = inf" in str(caught.value)

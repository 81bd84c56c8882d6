"""Noise characterisation from static recordings by the overlapping Allan deviation (issue 15),
computed with allantools (``allantools.oadev``).

A static reading y (an angle, or its rate equivalent (C/H)·β for a gyro) sampled at f_s has the
Allan variance of the three noise terms of IEEE Std 952 (appendix C):

    σ²(τ) = N²/τ + (2 ln 2/π) B² + K² τ/3,

N the angle (or velocity) random walk (units·√s; white noise of σ per sample gives N = σ/√f_s,
slope −1/2 on the log-log plot), B the bias instability (flat, its floor is 0.664 B) and K the
rate random walk (units/√s, slope +1/2). The three coefficients are fitted to the Allan variance
at octave-spaced τ by non-negative least squares in relative error, each τ weighted by the square
root of its number of independent clusters. :func:`pickoff_noise_std_rad` turns N back into the
per-sample white-noise σ of the instrument-error model (``noise_std_rad``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import nnls

from strapdown._validation import FloatArray, column, finite_scalar
from strapdown.calibration.parameters import channel_of
from strapdown.calibration.plan import Plan
from strapdown.calibration.simulate import Recording
from strapdown.errors import InvalidInputError
from strapdown.instruments import INSTRUMENTS

__all__ = ["AllanFit", "allan_deviation", "pickoff_noise_std_rad", "static_allan_fits"]

_BIAS_FACTOR = 2.0 * math.log(2.0) / math.pi


class AllanFit(NamedTuple):
    """The Allan deviation of one series and its fit.

    ``tau_s`` (M,), ``adev`` (M,) in the series' units, ``clusters`` (M,) the number of
    independent clusters at each τ; ``random_walk`` N (units·√s), ``bias_instability`` B
    (units), ``rate_random_walk`` K (units/√s); ``rate_hz`` the sampling rate.
    """

    tau_s: FloatArray
    adev: FloatArray
    clusters: FloatArray
    random_walk: float
    bias_instability: float
    rate_random_walk: float
    rate_hz: float

    def model(self, tau_s: Any) -> FloatArray:
        """The fitted Allan deviation at ``tau_s`` (s)."""
        tau = np.asarray(tau_s, dtype=np.float64)
        variance = (
            self.random_walk**2 / tau
            + _BIAS_FACTOR * self.bias_instability**2
            + self.rate_random_walk**2 * tau / 3.0
        )
        result: FloatArray = np.sqrt(variance)
        return result


def allan_deviation(series: Any, rate_hz: float, scale: float = 1.0) -> AllanFit:
    """The overlapping Allan deviation of ``series`` (N,) sampled at ``rate_hz`` (Hz), times
    ``scale`` (e.g. C/H to get a gyro's rate equivalent), and its three-term fit.

    Raises
    ------
    InvalidInputError
        Fewer than 64 samples, a non-finite sample, or a bad rate or scale.
    """
    values, _ = column(series, "series")
    rate_hz = finite_scalar(rate_hz, "rate_hz")
    scale = finite_scalar(scale, "scale")
    if not rate_hz > 0.0:
        raise InvalidInputError(f"rate_hz must be > 0 Hz, got {rate_hz}")
    if values.shape[0] < 64:
        raise InvalidInputError(
            f"series must have at least 64 samples for an Allan deviation, got {values.shape[0]}"
        )
    if not np.all(np.isfinite(values)):
        raise InvalidInputError("series holds NaN or infinite values")
    import allantools

    tau_s, adev, _, _ = allantools.oadev(
        values * scale, rate=rate_hz, data_type="freq", taus="octave"
    )
    tau_s = np.asarray(tau_s, dtype=np.float64)
    adev = np.asarray(adev, dtype=np.float64)
    keep = np.isfinite(adev) & (adev > 0.0)
    tau_s, adev = tau_s[keep], adev[keep]
    clusters = values.shape[0] / (tau_s * rate_hz)
    keep = clusters >= 4.0
    tau_s, adev, clusters = tau_s[keep], adev[keep], clusters[keep]
    variance = adev**2
    weight = np.sqrt(clusters) / variance
    design = np.column_stack([1.0 / tau_s, np.full_like(tau_s, _BIAS_FACTOR), tau_s / 3.0])
    coefficients, _ = nnls(design * weight[:, None], variance * weight)
    return AllanFit(
        tau_s,
        adev,
        clusters,
        float(math.sqrt(coefficients[0])),
        float(math.sqrt(coefficients[1])),
        float(math.sqrt(coefficients[2])),
        rate_hz,
    )


def pickoff_noise_std_rad(fit: AllanFit) -> float:
    """The per-sample white-noise σ (rad) of an angle series whose fit is ``fit``: N √f_s."""
    return fit.random_walk * math.sqrt(fit.rate_hz)


def static_allan_fits(plan: Plan, recordings: Sequence[Recording]) -> dict[str, AllanFit]:
    """The Allan fit of each instrument's reading (rad) over the longest static segment of
    ``plan`` (its mean removed); empty if the plan has no static segment of 64 samples."""
    statics = [
        recording
        for recording, segment in zip(recordings, plan.segments, strict=True)
        if segment.kind == "static"
    ]
    if not statics:
        return {}
    longest = max(statics, key=lambda recording: recording.t_s.shape[0])
    if longest.t_s.shape[0] < 64:
        return {}
    fits = {}
    for name in INSTRUMENTS:
        kind, index = channel_of(name)
        series = (longest.beta_rad if kind == "beta" else longest.phi_rad)[:, index]
        fits[name] = allan_deviation(series - series.mean(), plan.rate_hz)
    return fits

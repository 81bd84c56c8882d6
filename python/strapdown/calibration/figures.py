"""Figures of a calibration (issue 15): the correlation heat map, the residuals per instrument and
segment, and the Allan deviations with their slopes marked (matplotlib, Agg, no pyplot). Imported
by the command only, never by the numerical modules.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from strapdown.calibration.allan import AllanFit
from strapdown.calibration.estimation import Calibration
from strapdown.instruments import INSTRUMENTS
from strapdown.outputs import atomic_file

__all__ = ["allan_figure", "correlation_figure", "residual_figure"]

_DPI = 110


def _save(figure: Figure, path: Path) -> None:
    with atomic_file(path) as temporary:
        figure.savefig(temporary, format="png", dpi=_DPI)


def correlation_figure(calibration: Calibration, path: Path) -> None:
    """The correlation matrix of the estimates as a heat map (−1 … 1)."""
    figure = Figure(figsize=(9.0, 8.0))
    axes = figure.add_subplot()
    image = axes.imshow(calibration.correlation, cmap="RdBu_r", vmin=-1.0, vmax=1.0)
    labels = calibration.labels
    axes.set_xticks(range(len(labels)), labels, rotation=90, fontsize=6)
    axes.set_yticks(range(len(labels)), labels, fontsize=6)
    axes.set_title(f"plan {calibration.plan.name}: correlations of the estimates")
    figure.colorbar(image, ax=axes, label="correlation")
    figure.tight_layout()
    _save(figure, path)


def residual_figure(calibration: Calibration, path: Path) -> None:
    """The residuals (reading − model) of each instrument over the samples used, in µrad, with
    the ±3σ band of the noise."""
    figure = Figure(figsize=(9.0, 9.0))
    for c, name in enumerate(INSTRUMENTS):
        axes = figure.add_subplot(6, 1, c + 1)
        residual = calibration.residuals[c] * 1e6
        axes.plot(residual, ",", color="C0")
        band = 3e6 * calibration.check.noise_std_rad[c]
        axes.axhline(band, color="C3", linewidth=0.8)
        axes.axhline(-band, color="C3", linewidth=0.8)
        axes.set_ylabel(f"{name}, µrad", fontsize=8)
        axes.tick_params(labelsize=7)
        axes.text(
            0.01,
            0.85,
            f"rms {calibration.residual_rms_rad[c] * 1e6:.3g} µrad, "
            f"χ²/dof {calibration.reduced_chi2[c]:.3f}, "
            f"lag-1 {calibration.lag1_autocorrelation[c]:+.3f}",
            transform=axes.transAxes,
            fontsize=7,
        )
    figure.axes[-1].set_xlabel("sample used (segments one after another)")
    figure.suptitle(f"plan {calibration.plan.name}: residuals, ±3σ of the noise in red")
    figure.tight_layout()
    _save(figure, path)


def allan_figure(fits: Mapping[str, AllanFit], path: Path, units: str = "rad") -> None:
    """Log-log Allan deviations of ``fits`` (by instrument) with the fitted model and the slopes
    −1/2 (random walk N), 0 (bias instability B) and +1/2 (rate random walk K) marked."""
    figure = Figure(figsize=(8.0, 6.0))
    axes = figure.add_subplot()
    marked = {"-1/2": False, "0": False, "+1/2": False}
    for n, (name, fit) in enumerate(fits.items()):
        color = f"C{n}"
        label = (
            f"{name}: N = {fit.random_walk:.3g}, B = {fit.bias_instability:.3g}, "
            f"K = {fit.rate_random_walk:.3g}"
        )
        axes.loglog(fit.tau_s, fit.adev, "o", color=color, markersize=3, label=label)
        tau = np.geomspace(fit.tau_s[0], fit.tau_s[-1], 100)
        axes.loglog(tau, fit.model(tau), "-", color=color, linewidth=0.8)
        # The slope lines of each term, each kind labelled once.
        if fit.random_walk > 0.0:
            line = fit.random_walk / np.sqrt(tau)
            axes.loglog(tau, line, ":", color=color, linewidth=0.8)
            if not marked["-1/2"]:
                axes.annotate("slope −1/2 (N)", (tau[10], line[10]), fontsize=8)
                marked["-1/2"] = True
        if fit.bias_instability > 0.0:
            axes.axhline(0.664 * fit.bias_instability, color=color, linewidth=0.6, linestyle="-.")
            if not marked["0"]:
                axes.annotate(
                    "slope 0 (0.664 B)", (tau[50], 0.664 * fit.bias_instability), fontsize=8
                )
                marked["0"] = True
        if fit.rate_random_walk > 0.0:
            line = fit.rate_random_walk * np.sqrt(tau / 3.0)
            axes.loglog(tau, line, "--", color=color, linewidth=0.8)
            if not marked["+1/2"]:
                axes.annotate("slope +1/2 (K)", (tau[80], line[80]), fontsize=8)
                marked["+1/2"] = True
    axes.set_xlabel("τ, s")
    axes.set_ylabel(f"Allan deviation, {units}")
    axes.set_title("Allan deviation of the static readings")
    axes.grid(True, which="both", linewidth=0.3)
    axes.legend(fontsize=7)
    figure.tight_layout()
    _save(figure, path)

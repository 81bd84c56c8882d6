"""Figures of a Monte Carlo study (issue 14), as PNG files (matplotlib, Agg, no pyplot): the
percentile and σ envelopes of the error norms over time with a few sample runs, the ECDF of the
final position error per level, and the error budget as a bar chart."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from strapdown.montecarlo import ERROR_SERIES
from strapdown.outputs import atomic_file

_UNITS = {"attitude": "rad", "velocity": "m/s", "position": "m"}
_SAMPLE_RUNS = 5


def _save(figure: Figure, path: Path) -> None:
    figure.subplots_adjust(left=0.12, right=0.97, bottom=0.1, top=0.92, hspace=0.3)
    with atomic_file(path) as temporary:
        figure.savefig(temporary, format="png", dpi=100)


def envelope_figure(store: Any, per_time: xr.Dataset, level: str, path: Path) -> None:
    """Mean ± σ and the 50/95/99 % envelopes of the three error norms at ``level``, with the
    first sample runs."""
    levels = list(store.attrs["levels"])
    li = levels.index(level)
    t_s = np.asarray(store["t_s"][...])
    figure = Figure(figsize=(8, 9))
    panels = figure.subplots(3, 1, sharex=True)
    for panel, (short, variable) in zip(panels, ERROR_SERIES.items(), strict=True):
        norm = variable.replace("_error_", "_error_norm_")
        stats = {
            k: per_time[f"{norm}_{k}"].sel(level=level).to_numpy()
            for k in ("mean", "std", "p50", "p95", "p99")
        }
        panel.fill_between(
            t_s,
            stats["mean"] - stats["std"],
            stats["mean"] + stats["std"],
            alpha=0.25,
            label="mean ± σ",
        )
        for key, style in (("p50", "-"), ("p95", "--"), ("p99", ":")):
            panel.plot(t_s, stats[key], style, color="k", label=key)
        runs = min(_SAMPLE_RUNS, int(store.attrs["runs"]))
        for run in range(runs):
            series = np.linalg.norm(np.asarray(store[variable][0, run, li]), axis=1)
            panel.plot(t_s, series, lw=0.6, alpha=0.7)
        panel.set_ylabel(f"|{short} error|, {_UNITS[short]}")
    panels[0].legend(loc="upper left", fontsize=8)
    panels[-1].set_xlabel("t, s")
    figure.suptitle(
        f"{store.attrs['scenario']}: error envelopes at {level}, N = {store.attrs['runs']}"
    )
    _save(figure, path)


def ecdf_figure(store: Any, path: Path) -> None:
    """The empirical distribution of the final position error norm, one curve per level."""
    done = np.asarray(store["done"][0])
    figure = Figure(figsize=(7, 4.5))
    panel = figure.subplots()
    for li, level in enumerate(store.attrs["levels"]):
        final = np.linalg.norm(np.asarray(store["final_position_error_m"][0, :, li])[done], axis=1)
        values = np.sort(final)
        panel.step(values, np.arange(1, len(values) + 1) / len(values), where="post", label=level)
    panel.set_xscale("log")
    panel.set_xlabel("final position error, m")
    panel.set_ylabel("fraction of runs")
    panel.legend()
    figure.suptitle(f"{store.attrs['scenario']}: ECDF of the final position error")
    _save(figure, path)


def budget_figure(summary: dict[str, Any], path: Path) -> None:
    """Each source's RMS contribution to the final position error per level (log bars)."""
    budget = summary["budget"]
    levels = list(budget)
    sources = budget[levels[0]]["ranking"]
    figure = Figure(figsize=(8, 4.5))
    panel = figure.subplots()
    width = 0.8 / len(levels)
    positions = np.arange(len(sources) + 1)
    for k, level in enumerate(levels):
        contributions = budget[level]["rms_final_position_error_m"]
        heights = [contributions[s] for s in sources] + [budget[level]["all_sources_m"]]
        panel.bar(positions + k * width, heights, width, label=level)
    panel.set_xticks(positions + 0.4 - width / 2, [*sources, "all"], rotation=30, ha="right")
    panel.set_yscale("log")
    panel.set_ylabel("RMS final position error, m")
    panel.legend()
    figure.suptitle(f"{summary['scenario']}: error budget (each source alone)")
    figure.subplots_adjust(bottom=0.25)
    with atomic_file(path) as temporary:
        figure.savefig(temporary, format="png", dpi=100)


def figures(store_path: Path, summary: dict[str, Any], directory: Path) -> list[Path]:
    """All the study's figures into ``directory``; returns their paths."""
    import zarr

    store: Any = zarr.open_group(str(store_path), mode="r")
    per_time = xr.load_dataset(directory / "statistics.nc", engine="h5netcdf")
    paths: list[Path] = []
    for level in store.attrs["levels"]:
        path = directory / f"envelopes_{level}.png"
        envelope_figure(store, per_time, level, path)
        paths.append(path)
    paths.append(directory / "final_position_ecdf.png")
    ecdf_figure(store, paths[-1])
    if "budget" in summary:
        paths.append(directory / "budget.png")
        budget_figure(summary, paths[-1])
    return paths

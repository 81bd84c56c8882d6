"""Figures of a run and of a comparison of levels, as PNG files (matplotlib, Agg, no pyplot).

:func:`run_figures` draws the paper's Figs. 3–5 (components of the total acceleration a_I, the
velocity V_I and the position r_I in the launch-centred inertial frame I; spec sections 6 and 9)
and the attitude, the recovered body rate ω and apparent acceleration W, and the sensor angles β
and φ. :func:`comparison_figures` draws, for ω, W, V_I and r_I, the difference of the ``naive``
and ``paper`` levels from the ``full`` one: the methodological error that compensation removes.
For a truth run, :func:`error_figures` draws the attitude, velocity and position errors against
the truth (:mod:`strapdown.evaluation`), and :func:`level_error_figures` the norms of those
errors at every level on a logarithmic scale: how much each compensation level improves on
``naive``. Every axis is labelled with its unit.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from strapdown._validation import FloatArray
from strapdown.outputs import atomic_file, flagged_spans

__all__ = [
    "COMPARISON_FIGURES",
    "ERROR_FIGURES",
    "LEVEL_ERROR_FIGURES",
    "RUN_FIGURES",
    "comparison_figures",
    "error_figures",
    "level_error_figures",
    "run_figures",
]

_LAUNCH_AXES = ("x (north)", "y (up)", "z (east)")
_BODY_AXES = ("x (longitudinal)", "y (normal)", "z (transverse)")
_DPI = 100
_BUCKETS = 2000
_BOTTOM_WITH_LEGEND = 0.13

RUN_FIGURES = (
    "acceleration.png",
    "velocity.png",
    "position.png",
    "attitude.png",
    "rates.png",
    "angles.png",
)
"""The files :func:`run_figures` writes."""

COMPARISON_FIGURES = (
    "difference_omega.png",
    "difference_w.png",
    "difference_velocity.png",
    "difference_position.png",
)
"""The files :func:`comparison_figures` writes."""

_VECTOR_FIGURES = {
    "acceleration.png": ("a_i_m_s2", "total acceleration a_I (paper's Fig. 3)", "a_{}, m/s²"),
    "velocity.png": ("v_i_m_s", "velocity V_I (paper's Fig. 4)", "V_{}, m/s"),
    "position.png": ("r_i_m", "position r_I (paper's Fig. 5)", "r_{}, m"),
}
_DIFFERENCES = {
    "difference_omega.png": ("omega_b_rad_s", "body rate ω", "Δω_{}, rad/s", _BODY_AXES),
    "difference_w.png": ("w_b_m_s2", "apparent acceleration W", "ΔW_{}, m/s²", _BODY_AXES),
    "difference_velocity.png": ("v_i_m_s", "velocity V_I", "ΔV_{}, m/s", _LAUNCH_AXES),
    "difference_position.png": ("r_i_m", "position r_I", "Δr_{}, m", _LAUNCH_AXES),
}


def _save(figure: Figure, path: Path, bottom: float = 0.08) -> None:
    # Fixed margins: tight_layout draws every figure twice, doubling the plotting time.
    figure.subplots_adjust(left=0.12, right=0.97, bottom=bottom, top=0.92, hspace=0.12)
    with atomic_file(path) as temporary:
        figure.savefig(temporary, format="png", dpi=_DPI)


def _legend_below(figure: Figure, panel: Any) -> None:
    """One legend for every panel, under the time axis, where it hides no data."""
    handles, names = panel.get_legend_handles_labels()
    figure.legend(handles, names, loc="lower center", ncol=3, frameon=False, fontsize="small")


def _title(dataset: xr.Dataset, what: str) -> str:
    scenario = dataset.attrs.get("scenario", "")
    level = dataset.attrs.get("level", "")
    context = ", ".join(str(part) for part in (scenario, level and f"level {level}") if part)
    return f"{what} ({context})" if context else what


def _line(panel: Any, t_s: FloatArray, values: Any, **style: Any) -> None:
    """Plot ``values`` against ``t_s`` through their envelope: in each of about
    :data:`_BUCKETS` runs of samples, the smallest and the largest, in time order. A figure a
    few hundred pixels wide looks the same, spikes included, and draws several times faster
    than with all 60 001 samples."""
    values = np.asarray(values, dtype=np.float64)
    per_bucket = len(t_s) // _BUCKETS
    if per_bucket < 2:
        panel.plot(t_s, values, linewidth=1.0, **style)
        return
    whole = len(t_s) // per_bucket * per_bucket
    buckets = values[:whole].reshape(-1, per_bucket)
    starts = np.arange(0, whole, per_bucket)
    lowest = starts + np.argmin(buckets, axis=1)
    highest = starts + np.argmax(buckets, axis=1)
    kept = np.unique(np.concatenate([lowest, highest, np.arange(whole, len(t_s))]))
    panel.plot(t_s[kept], values[kept], linewidth=1.0, **style)


_MAX_SPANS = 200
"""At most this many flagged spans are shaded; the rest are merged into the last one."""


def _shade_flagged(panel: Any, dataset: xr.Dataset) -> None:
    """Shades the spans of samples with any flag set (saturation, friction band, ...), so that a
    spike there is not read as the motion (issue 12, defect 7)."""
    if "flags" not in dataset:
        return
    spans = flagged_spans(dataset["t_s"].values, dataset["flags"].values)
    if len(spans) > _MAX_SPANS:
        spans = [*spans[: _MAX_SPANS - 1], (spans[_MAX_SPANS - 1][0], spans[-1][1])]
    step_s = float(np.median(np.diff(dataset["t_s"].values))) if dataset.sizes["time"] > 1 else 0
    for index, (start_s, end_s) in enumerate(spans):
        panel.axvspan(
            start_s - step_s / 2,
            end_s + step_s / 2,
            color="tab:red",
            alpha=0.15,
            linewidth=0,
            label="flagged samples" if index == 0 else None,
        )


class _Layouts:
    """Figures of 8 × 6.5 inches with ``rows`` panels over a shared time axis, one per layout,
    drawn again for every figure of that layout: the curves, shading, labels, titles and
    legends of the previous figure are removed first, and the axes, ticks and their text are
    kept. Matplotlib spends most of a figure's time making axes and ticks, not drawing the
    curves; the paper run's six figures use two layouts."""

    def __init__(self) -> None:
        self._made: dict[int, tuple[Figure, Any]] = {}

    def figure(self, rows: int) -> tuple[Figure, Any]:
        if rows not in self._made:
            figure = Figure(figsize=(8.0, 6.5))
            self._made[rows] = (figure, figure.subplots(rows, 1, sharex=True))
            return self._made[rows]
        figure, panels = self._made[rows]
        for panel in panels:
            for artist in [*panel.lines, *panel.patches, *panel.collections, *panel.texts]:
                artist.remove()
            panel.relim()  # the data limits of no curve: the next curves set them afresh
            panel.set_prop_cycle(None)  # colours start again from the first
            panel.set_xlabel("")
            panel.set_ylabel("")
        for legend in list(figure.legends):
            legend.remove()
        return figure, panels


def _time_s(dataset: xr.Dataset) -> FloatArray:
    return np.asarray(dataset["t_s"].values, dtype=np.float64)


def _components(
    dataset: xr.Dataset, variable: str, title: str, label: str, path: Path, layouts: _Layouts
) -> None:
    """One panel per component x, y, z (north, up, east at launch) of the I-frame ``variable``
    against time."""
    figure, panels = layouts.figure(3)
    t_s = _time_s(dataset)
    values = dataset[variable].transpose("time", "axis").values
    for index, (panel, axis) in enumerate(zip(panels, _LAUNCH_AXES, strict=True)):
        _line(panel, t_s, values[:, index])
        _shade_flagged(panel, dataset)
        panel.set_ylabel(label.format(axis))
        panel.grid(visible=True, alpha=0.3)
    panels[-1].set_xlabel("t, s")
    figure.suptitle(_title(dataset, f"{title}, I axes"))
    _save(figure, path)


def _broken_at_wraps(angle_rad: Any) -> FloatArray:
    """``angle_rad`` with NaN at each sample where it wraps by more than π, so that the line
    breaks there instead of crossing the panel."""
    angle = np.array(angle_rad, dtype=np.float64)
    angle[np.flatnonzero(np.abs(np.diff(angle)) > np.pi) + 1] = np.nan
    return angle


def _attitude(dataset: xr.Dataset, path: Path, layouts: _Layouts) -> None:
    figure, panels = layouts.figure(3)
    t_s = _time_s(dataset)
    for panel, name, label in zip(
        panels,
        ("yaw_rad", "pitch_rad", "roll_rad"),
        ("yaw ψ, rad", "pitch ϑ, rad", "roll γ, rad"),
        strict=True,
    ):
        _line(panel, t_s, _broken_at_wraps(dataset[name].values))
        panel.set_ylabel(label)
        panel.grid(visible=True, alpha=0.3)
    panels[-1].set_xlabel("t, s")
    figure.suptitle(_title(dataset, "attitude, Euler angles from I to body"))
    _save(figure, path)


def _pairs(
    dataset: xr.Dataset,
    variables: tuple[str, str],
    labels: tuple[str, str],
    title: str,
    path: Path,
    layouts: _Layouts,
) -> None:
    """Two panels, each with the three components of one body-axis variable."""
    figure, panels = layouts.figure(2)
    t_s = _time_s(dataset)
    for panel, variable, label in zip(panels, variables, labels, strict=True):
        values = dataset[variable].transpose("time", "axis").values
        for index, axis in enumerate(_BODY_AXES):
            _line(panel, t_s, values[:, index], label=f"body {axis}")
        _shade_flagged(panel, dataset)
        panel.set_ylabel(label)
        panel.grid(visible=True, alpha=0.3)
    _legend_below(figure, panels[0])
    panels[-1].set_xlabel("t, s")
    figure.suptitle(_title(dataset, title))
    _save(figure, path, bottom=_BOTTOM_WITH_LEGEND)


def run_figures(dataset: xr.Dataset, directory: Path) -> list[Path]:
    """Write :data:`RUN_FIGURES` into ``directory`` from a result dataset (with the sensor angles
    ``beta_rad`` and ``phi_rad`` that :func:`strapdown.simulate` adds); the paths written."""
    layouts = _Layouts()
    for name, (variable, title, label) in _VECTOR_FIGURES.items():
        _components(dataset, variable, title, label, directory / name, layouts)
    _attitude(dataset, directory / "attitude.png", layouts)
    _pairs(
        dataset,
        ("omega_b_rad_s", "w_b_m_s2"),
        ("ω, rad/s", "W, m/s²"),
        "recovered body rate ω and apparent acceleration W",
        directory / "rates.png",
        layouts,
    )
    if "beta_rad" not in dataset:  # a truth run stopped before its readings were attached
        return [directory / name for name in RUN_FIGURES if name != "angles.png"]
    _pairs(
        dataset,
        ("beta_rad", "phi_rad"),
        ("gyro angle β, rad", "accelerometer angle φ, rad"),
        "sensor deflection angles",
        directory / "angles.png",
        layouts,
    )
    return [directory / name for name in RUN_FIGURES]


def comparison_figures(runs: xr.Dataset, directory: Path, reference: str = "full") -> list[Path]:
    """Write :data:`COMPARISON_FIGURES` into ``directory``: per component, each level of ``runs``
    (dimension ``level``) minus the ``reference`` level, against time; the paths written."""
    t_s = _time_s(runs)
    others = [str(level) for level in runs["level"].values if level != reference]
    for name, (variable, what, label, axes) in _DIFFERENCES.items():
        figure = Figure(figsize=(8.0, 6.5))
        panels = figure.subplots(3, 1, sharex=True)
        reference_values = runs[variable].sel(level=reference).transpose("time", "axis").values
        for level in others:
            values = runs[variable].sel(level=level).transpose("time", "axis").values
            difference = values - reference_values
            for index, panel in enumerate(panels):
                _line(panel, t_s, difference[:, index], label=f"{level} − {reference}")
        for panel, axis in zip(panels, axes, strict=True):
            panel.set_ylabel(label.format(axis))
            panel.grid(visible=True, alpha=0.3)
        _legend_below(figure, panels[0])
        panels[-1].set_xlabel("t, s")
        scenario = runs.attrs.get("scenario", "")
        figure.suptitle(f"{what}: difference from level {reference} ({scenario})")
        _save(figure, directory / name, bottom=_BOTTOM_WITH_LEGEND)
    return [directory / name for name in COMPARISON_FIGURES]


_ERRORS = {
    "attitude_error.png": ("attitude_error_rad", "attitude error (C_true C_nav^T)", "δθ_{}, rad"),
    "velocity_error.png": ("velocity_error_m_s", "velocity error V_nav − V_true", "δV_{}, m/s"),
    "position_error.png": ("position_error_m", "position error r_nav − r_true", "δr_{}, m"),
}
ERROR_FIGURES = tuple(_ERRORS)
"""The files :func:`error_figures` writes."""

_ERROR_NORMS = {
    "level_attitude_error.png": ("attitude_error_norm_rad", "attitude error", "|δθ|, rad"),
    "level_velocity_error.png": ("velocity_error_norm_m_s", "velocity error", "|δV|, m/s"),
    "level_position_error.png": ("position_error_norm_m", "position error", "|δr|, m"),
}
LEVEL_ERROR_FIGURES = tuple(_ERROR_NORMS)
"""The files :func:`level_error_figures` writes."""


def error_figures(dataset: xr.Dataset, directory: Path) -> list[Path]:
    """Write :data:`ERROR_FIGURES` into ``directory`` from an evaluated truth run: per component,
    the attitude error (body axes) and the velocity and position errors (I axes) against time;
    the paths written."""
    t_s = _time_s(dataset)
    layouts = _Layouts()
    for name, (variable, what, label) in _ERRORS.items():
        figure, panels = layouts.figure(3)
        values = dataset[variable].transpose("time", "axis").values
        axes = _BODY_AXES if variable == "attitude_error_rad" else _LAUNCH_AXES
        for index, (panel, axis) in enumerate(zip(panels, axes, strict=True)):
            _line(panel, t_s, values[:, index])
            panel.set_ylabel(label.format(axis))
            panel.grid(visible=True, alpha=0.3)
        panels[-1].set_xlabel("t, s")
        figure.suptitle(_title(dataset, what))
        _save(figure, directory / name)
    return [directory / name for name in ERROR_FIGURES]


def level_error_figures(runs: dict[str, xr.Dataset], directory: Path) -> list[Path]:
    """Write :data:`LEVEL_ERROR_FIGURES` into ``directory``: the norm of each error against time
    for every level of ``runs`` (level → evaluated run), logarithmic; the paths written."""
    for name, (variable, what, label) in _ERROR_NORMS.items():
        figure = Figure(figsize=(8.0, 4.5))
        panel = figure.subplots(1, 1)
        for level, run in runs.items():
            t_s = _time_s(run)
            # The first sample is the exact initial state; zero has no place on a log axis.
            _line(panel, t_s[1:], run[variable].values[1:], label=f"level {level}")
        panel.set_yscale("log")
        panel.set_ylabel(label)
        panel.set_xlabel("t, s")
        panel.grid(visible=True, alpha=0.3, which="both")
        _legend_below(figure, panel)
        scenario = next(iter(runs.values())).attrs.get("scenario", "")
        figure.suptitle(f"{what} against the truth at each level ({scenario})")
        _save(figure, directory / name, bottom=0.2)
    return [directory / name for name in LEVEL_ERROR_FIGURES]

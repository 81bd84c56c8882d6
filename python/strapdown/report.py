"""``report.html``: one self-contained page per result folder (issue 17).

The page holds the run's summary (scenario, package version, scenario digest, the scenario's
assumptions, the per-sample flags of ``docs/architecture.md`` with their counts and time spans),
interactive time-series plots (zoom, pan, values on hover; flagged spans shaded), the folder's
tables (``comparison.csv``, error statistics of ``errors.csv``, and any other small CSV table such
as calibration estimates or an error budget) and the scenario's text. It makes no network request:
the plotting library (BokehJS: ``bokeh.min.js`` and its JavaScript plotting API
``bokeh-api.min.js``, from the installed bokeh package), the data and the images are inline. The
page builds its plots itself, in the browser, from the envelope's samples (exact float64, base64)
and a short description of each chart: building them as Bokeh's Python models took seconds per
report, in the browser it takes milliseconds.

The plots are decimated for display by a min/max envelope (:func:`envelope`): in each run of
samples, the smallest and the largest are kept in time order, so every peak and the global
extrema survive; no sample is dropped blindly. Without JavaScript each figure shows a static
fallback instead: the folder's matplotlib PNG of the same quantity, inline as base64, or else a
table of each curve's extrema.

:func:`write_report` is the hook every command calls with its staging folder, before the folder is
renamed into place (``run``, ``compare`` and ``calibrate``; ``montecarlo`` on its resumable
folder; ``process`` is to call it the same way), through :func:`report_or_warning`, which turns a
failure into a warning so that a report never costs a run its data. :func:`add_report` is the
wrapper of ``run`` and ``compare``: it also keeps the scenario's text (``scenario.toml``) and, for
a folder without ``summary.json``, the run's metadata (``metadata.json``). ``strapdown report
DIR`` remakes the report of an existing folder from its files.
"""

from __future__ import annotations

import base64
import datetime
import html
import importlib.util
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr

from strapdown import __version__
from strapdown._layout import AXES, CSV_COLUMNS, CSV_GROUPS
from strapdown._validation import FloatArray
from strapdown.errors import InvalidInputError
from strapdown.outputs import ERROR_CSV_COLUMNS, FLAG_BITS, atomic_file, write_json

if TYPE_CHECKING:
    from strapdown.scenario import Scenario

__all__ = [
    "DISPLAY_BUCKETS",
    "FLAG_COLOURS",
    "REPORT_NAME",
    "Chart",
    "Panel",
    "add_report",
    "comparison_charts",
    "envelope",
    "flag_spans",
    "level_error_charts",
    "report_or_warning",
    "run_charts",
    "write_report",
]

REPORT_NAME = "report.html"
"""The report's file name in a result folder."""

DISPLAY_BUCKETS = 1000
"""Runs of samples per curve in the display envelope: at most twice as many points per curve."""

FLAG_COLOURS = {
    "saturated": "#d62728",
    "singular": "#9467bd",
    "not_converged": "#8c564b",
    "invalid_input": "#e377c2",
    "friction_band": "#bcbd22",
    "edge_window": "#7f7f7f",
    "gimbal_lock": "#ff7f0e",
    "diverged": "#17becf",
}
"""The shading colour of each flag of :data:`strapdown.outputs.FLAG_BITS` on the plots."""

FLAG_ALPHA = 0.2
"""The opacity of a flagged span's shading."""

_SPANS_LISTED = 20
_SCENARIO_FILES = ("scenario.toml", "config.toml")
"""The text shown as the run's scenario: ``scenario.toml`` (``run``, ``compare``, ...) or the
configuration of ``strapdown process`` (``config.toml``), the first that the folder holds."""
_SMALL_TABLE_ROWS = 200
_LAUNCH_AXES = ("x (north)", "y (up)", "z (east)")
_BODY_AXES = ("x (longitudinal)", "y (normal)", "z (transverse)")


@dataclass(frozen=True)
class Panel:
    """One plot area: curves (legend label, values against the chart's time) sharing a y axis
    labelled ``y_label`` (with its unit); ``log_y`` for a logarithmic axis."""

    y_label: str
    curves: tuple[tuple[str, FloatArray], ...]
    log_y: bool = False


@dataclass(frozen=True)
class Chart:
    """Panels stacked over one time axis ``t_s``. ``fallback_png`` names the folder's matplotlib
    figure of the same quantity, shown when JavaScript is off; ``flags`` the per-sample flags to
    shade (or ``None``)."""

    title: str
    t_s: FloatArray
    panels: tuple[Panel, ...]
    fallback_png: str = ""
    flags: np.ndarray[Any, np.dtype[np.uint32]] | None = None


@dataclass
class _Folder:
    """What a result folder holds, read once."""

    path: Path
    metadata: dict[str, Any] = field(default_factory=dict)
    summary: dict[str, Any] | None = None
    scenario_text: str | None = None
    scenario_file: str = "scenario.toml"
    tables: list[tuple[str, list[str], list[list[str]]]] = field(default_factory=list)


def envelope(values: Any, buckets: int = DISPLAY_BUCKETS) -> np.ndarray[Any, np.dtype[np.intp]]:
    """The indices, in increasing order, of the samples kept to draw ``values`` (N,) or (N, K):
    the first and last sample and, in each of ``buckets`` runs of consecutive samples, the
    smallest and the largest value of every column (NaN samples that start a gap are kept too,
    so that a curve stays broken where it was). With N ≤ 2·buckets every index is kept.

    The global minimum and maximum of every column are always among the kept samples.
    """
    table = np.asarray(values, dtype=np.float64)
    if table.ndim == 1:
        table = table[:, np.newaxis]
    count = table.shape[0]
    if buckets < 1:
        raise InvalidInputError(f"buckets = {buckets}: must be at least 1")
    if count <= 2 * buckets:
        every: np.ndarray[Any, np.dtype[np.intp]] = np.arange(count)
        return every
    per_bucket = -(-count // buckets)
    padded = per_bucket * buckets
    missing = np.isnan(table)
    starts = np.arange(0, padded, per_bucket)
    kept = [np.array([0, count - 1]), np.flatnonzero(missing.any(axis=1))]
    for fill, pick in ((np.inf, np.argmin), (-np.inf, np.argmax)):
        # NaN and the padding past the last sample never win: +inf for the minimum, -inf for
        # the maximum.
        filled = np.full((padded, table.shape[1]), fill)
        filled[:count] = np.where(missing, fill, table)
        offsets = pick(filled.reshape(buckets, per_bucket, -1), axis=1)
        kept.append((starts[:, np.newaxis] + offsets).ravel())
    indices: np.ndarray[Any, np.dtype[np.intp]] = np.unique(np.concatenate(kept))
    inside: np.ndarray[Any, np.dtype[np.intp]] = indices[indices < count]
    return inside


def flag_spans(t_s: Any, flags: Any) -> dict[str, list[tuple[float, float, int]]]:
    """Per flag name of :data:`~strapdown.outputs.FLAG_BITS` set in ``flags``: the runs of
    consecutive flagged samples as (first time, last time, samples), in time order."""
    times = np.asarray(t_s, dtype=np.float64)
    bits = np.asarray(flags).astype(np.uint32)
    spans: dict[str, list[tuple[float, float, int]]] = {}
    for name, bit in FLAG_BITS.items():
        marked = (bits & np.uint32(1 << bit)) != 0
        if not marked.any():
            continue
        change = np.diff(np.concatenate([[0], marked.astype(np.int8), [0]]))
        starts = np.flatnonzero(change == 1)
        ends = np.flatnonzero(change == -1) - 1
        spans[name] = [
            (float(times[a]), float(times[b]), int(b - a + 1))
            for a, b in zip(starts, ends, strict=True)
        ]
    return spans


def _components(
    data: Mapping[str, Any], variable: str, label: str, axes: Sequence[str]
) -> tuple[Panel, ...]:
    values = np.asarray(data[variable], dtype=np.float64)
    return tuple(
        Panel(label.format(axis), ((f"{variable}[{axis.split()[0]}]", values[:, i]),))
        for i, axis in enumerate(axes)
    )


def _body_pair(data: Mapping[str, Any], pairs: Sequence[tuple[str, str]]) -> tuple[Panel, ...]:
    panels = []
    for variable, label in pairs:
        values = np.asarray(data[variable], dtype=np.float64)
        curves = tuple((f"body {axis}", values[:, i]) for i, axis in enumerate(_BODY_AXES))
        panels.append(Panel(label, curves))
    return tuple(panels)


def _broken_at_wraps(angle_rad: Any) -> FloatArray:
    angle = np.array(angle_rad, dtype=np.float64)
    angle[np.flatnonzero(np.abs(np.diff(angle)) > np.pi) + 1] = np.nan
    return angle


def run_charts(data: Mapping[str, Any], *, context: str = "") -> list[Chart]:
    """The charts of one run from its variables (names and layout of a result dataset; a
    variable that is absent is left out): the paper's Figs. 3–5 (a_I, V_I, r_I), the attitude,
    ω and W, the sensor angles β and φ, and for a truth run its errors against the truth."""
    t_s = np.asarray(data["t_s"], dtype=np.float64)
    flags = np.asarray(data["flags"]).astype(np.uint32) if "flags" in data else None
    suffix = f" ({context})" if context else ""
    specs: list[tuple[str, str, tuple[str, ...], Any]] = [
        ("acceleration.png", "total acceleration a_I (paper's Fig. 3)", ("a_i_m_s2",), None),
        ("velocity.png", "velocity V_I (paper's Fig. 4)", ("v_i_m_s",), None),
        ("position.png", "position r_I (paper's Fig. 5)", ("r_i_m",), None),
    ]
    labels = {"a_i_m_s2": "a_{}, m/s²", "v_i_m_s": "V_{}, m/s", "r_i_m": "r_{}, m"}
    charts: list[Chart] = []
    for png, title, (variable,), _ in specs:
        if variable in data:
            panels = _components(data, variable, labels[variable], _LAUNCH_AXES)
            charts.append(Chart(f"{title}, I axes{suffix}", t_s, panels, png, flags))
    if all(name in data for name in ("yaw_rad", "pitch_rad", "roll_rad")):
        panels = tuple(
            Panel(label, ((name, _broken_at_wraps(data[name])),))
            for name, label in (
                ("yaw_rad", "yaw ψ, rad"),
                ("pitch_rad", "pitch ϑ, rad"),
                ("roll_rad", "roll γ, rad"),
            )
        )
        charts.append(
            Chart(
                f"attitude, Euler angles from I to body{suffix}", t_s, panels, "attitude.png", flags
            )
        )
    for png, title, pairs in (
        (
            "rates.png",
            "recovered body rate ω and apparent acceleration W",
            (("omega_b_rad_s", "ω, rad/s"), ("w_b_m_s2", "W, m/s²")),
        ),
        (
            "angles.png",
            "sensor deflection angles",
            (("beta_rad", "gyro angle β, rad"), ("phi_rad", "accelerometer angle φ, rad")),
        ),
    ):
        if all(variable in data for variable, _ in pairs):
            charts.append(Chart(f"{title}{suffix}", t_s, _body_pair(data, pairs), png, flags))
    for png, variable, title, label, axes in (
        (
            "attitude_error.png",
            "attitude_error_rad",
            "attitude error (C_true C_nav^T)",
            "δθ_{}, rad",
            _BODY_AXES,
        ),
        (
            "velocity_error.png",
            "velocity_error_m_s",
            "velocity error V_nav − V_true",
            "δV_{}, m/s",
            _LAUNCH_AXES,
        ),
        (
            "position_error.png",
            "position_error_m",
            "position error r_nav − r_true",
            "δr_{}, m",
            _LAUNCH_AXES,
        ),
    ):
        if variable in data:
            charts.append(
                Chart(f"{title}{suffix}", t_s, _components(data, variable, label, axes), png, flags)
            )
    return charts


def comparison_charts(runs: xr.Dataset, reference: str = "full") -> list[Chart]:
    """The charts of ``strapdown compare`` on an ``[angles]`` scenario: each level of ``runs``
    (dimension ``level``) minus the ``reference`` level in ω, W, V_I and r_I, per component."""
    t_s = np.asarray(runs["t_s"].values, dtype=np.float64)
    others = [str(level) for level in runs["level"].values if level != reference]
    scenario = runs.attrs.get("scenario", "")
    charts = []
    for png, variable, what, label, axes in (
        ("difference_omega.png", "omega_b_rad_s", "body rate ω", "Δω_{}, rad/s", _BODY_AXES),
        ("difference_w.png", "w_b_m_s2", "apparent acceleration W", "ΔW_{}, m/s²", _BODY_AXES),
        ("difference_velocity.png", "v_i_m_s", "velocity V_I", "ΔV_{}, m/s", _LAUNCH_AXES),
        ("difference_position.png", "r_i_m", "position r_I", "Δr_{}, m", _LAUNCH_AXES),
    ):
        base = runs[variable].sel(level=reference).transpose("time", "axis").values
        differences = {
            level: runs[variable].sel(level=level).transpose("time", "axis").values - base
            for level in others
        }
        panels = tuple(
            Panel(
                label.format(axis),
                tuple((f"{level} − {reference}", d[:, i]) for level, d in differences.items()),
            )
            for i, axis in enumerate(axes)
        )
        title = f"{what}: difference from level {reference} ({scenario})"
        charts.append(Chart(title, t_s, panels, png))
    return charts


def level_error_charts(runs: Mapping[str, xr.Dataset]) -> list[Chart]:
    """The charts of ``strapdown compare`` on a ``[truth]`` scenario: the norm of each error
    against the truth at every level (level → evaluated run), on a logarithmic axis."""
    first = next(iter(runs.values()))
    t_s = np.asarray(first["t_s"].values, dtype=np.float64)[1:]
    scenario = first.attrs.get("scenario", "")
    charts = []
    for png, variable, what, label in (
        ("level_attitude_error.png", "attitude_error_norm_rad", "attitude error", "|δθ|, rad"),
        ("level_velocity_error.png", "velocity_error_norm_m_s", "velocity error", "|δV|, m/s"),
        ("level_position_error.png", "position_error_norm_m", "position error", "|δr|, m"),
    ):
        # The first sample is the exact initial state; zero has no place on a log axis.
        curves = tuple(
            (f"level {level}", np.asarray(run[variable].values, dtype=np.float64)[1:])
            for level, run in runs.items()
        )
        title = f"{what} against the truth at each level ({scenario})"
        charts.append(Chart(title, t_s, (Panel(label, curves, log_y=True),), png))
    return charts


# --- reading a folder ------------------------------------------------------------------------


def _read_json(path: Path) -> dict[str, Any]:
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise InvalidInputError(f"cannot read {str(path)!r}: {error}") from None
    if not isinstance(document, dict):
        raise InvalidInputError(f"{str(path)!r} holds no JSON object")
    return document


def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise InvalidInputError(f"cannot read {str(path)!r}: {error}") from None
    if not lines:
        raise InvalidInputError(f"{str(path)!r} is empty; a table needs a header line")
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:] if line]
    for number, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise InvalidInputError(
                f"{str(path)!r} line {number} has {len(row)} fields; the header has {len(header)}"
            )
    return header, rows


def _numeric_csv(path: Path, expected: Sequence[str]) -> dict[str, FloatArray]:
    try:
        with path.open(encoding="ascii") as stream:
            header = stream.readline().strip().split(",")
            table = np.loadtxt(stream, delimiter=",", dtype=np.float64, ndmin=2)
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise InvalidInputError(f"cannot read {str(path)!r} as numbers: {error}") from None
    missing = [name for name in expected if name not in header]
    if missing:
        raise InvalidInputError(
            f"{str(path)!r} lacks the columns {', '.join(missing)}; expected {', '.join(expected)}"
        )
    if table.shape[1] != len(header):
        raise InvalidInputError(
            f"{str(path)!r} has {table.shape[1]} numbers a row; its header names {len(header)}"
        )
    return {name: table[:, index] for index, name in enumerate(header)}


def _variables(dataset: xr.Dataset) -> dict[str, Any]:
    """``t_s`` and every variable over time alone or time and axis, as (N,) or (N, 3)."""
    data: dict[str, Any] = {"t_s": dataset["t_s"].values}
    for key, variable in dataset.data_vars.items():
        if "axis" in variable.dims or variable.dims == ("time",):
            data[str(key)] = variable.transpose("time", ...).values
    return data


def _trajectory(folder: Path) -> dict[str, Any] | None:
    """The run's variables from ``trajectory.nc`` or, without it, ``trajectory.csv`` and
    ``errors.csv``; ``None`` for a folder with neither."""
    netcdf = folder / "trajectory.nc"
    if netcdf.exists():
        try:
            with xr.open_dataset(netcdf, engine="h5netcdf") as dataset:
                return _variables(dataset)
        except (OSError, ValueError, KeyError) as error:
            raise InvalidInputError(f"cannot read {str(netcdf)!r}: {error}") from None
    csv = folder / "trajectory.csv"
    if not csv.exists():
        return None
    columns = _numeric_csv(csv, CSV_COLUMNS)
    data: dict[str, Any] = {"t_s": columns["t_s"], "flags": columns["flags"].astype(np.uint32)}
    for variable, prefix, unit in CSV_GROUPS:
        if prefix:
            data[variable] = np.column_stack([columns[f"{prefix}_{a}_{unit}"] for a in AXES])
        else:
            data[variable] = columns[variable]
    errors = folder / "errors.csv"
    if errors.exists():
        table = _numeric_csv(errors, ERROR_CSV_COLUMNS)
        for start in range(1, len(ERROR_CSV_COLUMNS), len(AXES) + 1):
            names = ERROR_CSV_COLUMNS[start : start + len(AXES)]
            vector = names[0].replace(f"_{AXES[0]}_", "_", 1)
            data[vector] = np.column_stack([table[name] for name in names])
            norm = ERROR_CSV_COLUMNS[start + len(AXES)]
            data[norm] = table[norm]
    return data


def _read_folder(path: Path) -> _Folder:
    if not path.is_dir():
        raise InvalidInputError(f"result folder {str(path)!r} does not exist or is not a folder")
    folder = _Folder(path)
    if (path / "summary.json").exists():
        folder.summary = _read_json(path / "summary.json")
        metadata = folder.summary.get("metadata", {})
        folder.metadata = dict(metadata) if isinstance(metadata, dict) else {}
    elif (path / "metadata.json").exists():
        folder.metadata = _read_json(path / "metadata.json")
    for name in _SCENARIO_FILES:
        if (path / name).exists():
            try:
                folder.scenario_text = (path / name).read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as error:
                raise InvalidInputError(f"cannot read {str(path / name)!r}: {error}") from None
            folder.scenario_file = name
            break
    for csv in sorted(path.glob("*.csv")):
        if csv.name in ("trajectory.csv", "errors.csv"):
            continue
        header, rows = _read_csv(csv)
        if len(rows) <= _SMALL_TABLE_ROWS:
            folder.tables.append((csv.name, header, rows))
    return folder


def _assumptions(text: str | None) -> list[str]:
    if text is None:
        return []
    import tomllib

    try:
        assumptions = tomllib.loads(text).get("assumptions", [])
    except tomllib.TOMLDecodeError:
        return []
    return [str(a) for a in assumptions] if isinstance(assumptions, list) else []


# --- the page --------------------------------------------------------------------------------


_PALETTE = ("#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd")


def _floats(values: Any) -> str:
    """Float64 values as base64 of their little-endian bytes: exact, and decoded by the page into
    a ``Float64Array`` without parsing text."""
    raw = np.ascontiguousarray(values, dtype="<f8").tobytes()
    return base64.b64encode(raw).decode("ascii")


def _chart_spec(chart: Chart, spans: dict[str, list[tuple[float, float, int]]]) -> dict[str, Any]:
    """What the page's script needs to build one chart with BokehJS: the title, the panels with
    their curves (each a column of the display envelope, named for the hover box by the panel's
    axis and the curve), and the flagged spans to shade (widened by half a sample period each
    side, so that a span of one sample still gets the width of one period)."""
    kept = envelope(np.column_stack([v for p in chart.panels for _, v in p.curves]))
    columns: dict[str, str] = {}
    panels = []
    for panel in chart.panels:
        curves = []
        for c_index, (label, values) in enumerate(panel.curves):
            key = f"{panel.y_label} · {label}"
            shown = np.asarray(values, dtype=np.float64)[kept]
            if panel.log_y:
                shown = np.where(shown > 0.0, shown, np.nan)
            columns[key] = _floats(shown)
            curves.append({"key": key, "label": label, "colour": _PALETTE[c_index % len(_PALETTE)]})
        panels.append({"y_label": panel.y_label, "log_y": panel.log_y, "curves": curves})
    period = float(np.median(np.diff(chart.t_s))) if len(chart.t_s) > 1 else 0.0
    shaded = [
        [name, first_s - period / 2, last_s + period / 2, FLAG_COLOURS[name]]
        for name, runs in spans.items()
        for first_s, last_s, _ in runs
    ]
    return {
        "title": chart.title,
        "t_s": _floats(chart.t_s[kept]),
        "columns": columns,
        "panels": panels,
        "spans": shaded,
    }


_BUILD_CHARTS = """
(function () {
  "use strict";
  const page = JSON.parse(document.getElementById("report-charts").textContent);
  function floats(text) {
    const bytes = Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
    return new Float64Array(bytes.buffer);
  }
  const doc = new Bokeh.Document();
  const targets = [];
  page.charts.forEach((spec, index) => {
    const data = {t_s: floats(spec.t_s)};
    for (const [key, text] of Object.entries(spec.columns)) data[key] = floats(text);
    const source = new Bokeh.ColumnDataSource({data: data});
    const plots = [];
    let x_range = null;
    spec.panels.forEach((panel, p_index) => {
      const options = {
        height: spec.panels.length > 1 ? 190 : 320,
        sizing_mode: "stretch_width",
        tools: "xpan,xwheel_zoom,box_zoom,reset,save",
        y_axis_label: panel.y_label,
        y_axis_type: panel.log_y ? "log" : "linear",
        output_backend: "canvas",
        min_border_left: 80,
      };
      if (p_index === 0) options.title = spec.title;
      if (p_index === spec.panels.length - 1) options.x_axis_label = "t, s";
      if (x_range !== null) options.x_range = x_range;
      const plot = Bokeh.Plotting.figure(options);
      x_range = plot.x_range;
      const lines = panel.curves.map((curve) => plot.line(
        {field: "t_s"}, {field: curve.key},
        {source: source, line_width: 1.2, color: curve.colour, name: curve.key}));
      plot.add_tools(new Bokeh.HoverTool({
        renderers: lines,
        tooltips: [["", "$name"], ["t, s", "@t_s{%.9g}"], ["value", "@$name{%.9g}"]],
        formatters: {"@t_s": "printf", "@$name": "printf"},
        line_policy: "nearest",
      }));
      if (lines.length > 1) {
        // Beside the frame, where it hides no data; a click on an entry hides its curve.
        const items = panel.curves.map((curve, i) =>
          new Bokeh.LegendItem({label: curve.label, renderers: [lines[i]]}));
        const legend = new Bokeh.Legend(
          {items: items, click_policy: "hide", label_text_font_size: "8pt"});
        plot.add_layout(legend, "right");
      }
      for (const [name, left, right, colour] of spec.spans) {
        plot.add_layout(new Bokeh.BoxAnnotation({
          left: left, right: right, fill_color: colour, fill_alpha: page.flag_alpha,
          line_alpha: 0.0, name: "flag-" + name,
        }));
      }
      plots.push([plot]);
    });
    const grid = Bokeh.Plotting.gridplot(
      plots, {sizing_mode: "stretch_width", merge_tools: true, toolbar_location: "right"});
    // Box zoom is the active drag; set on the merged toolbar (its proxy of every plot's box
    // zoom), since per-plot choices conflict there.
    const zoom = grid.toolbar.tools.find((tool) =>
      (tool.tools ?? [tool]).every((one) => one instanceof Bokeh.BoxZoomTool));
    if (zoom !== undefined) grid.toolbar.active_drag = zoom;
    doc.add_root(grid);
    targets.push(document.getElementById("chart-" + index));
  });
  Bokeh.embed.add_document_standalone(doc, document.body, targets);
})();
"""


def _bokeh_js() -> str:
    """BokehJS and its JavaScript plotting API, read from the installed bokeh package (which is
    not imported: building the plots' models in Python took seconds, in the page milliseconds)."""
    spec = importlib.util.find_spec("bokeh")
    if spec is None or not spec.submodule_search_locations:
        raise InvalidInputError("the bokeh package is not installed; report.html needs its BokehJS")
    static = Path(next(iter(spec.submodule_search_locations))) / "server" / "static" / "js"
    return "\n".join(
        f"/* BEGIN {name} */\n{(static / name).read_text(encoding='utf-8')}\n/* END {name} */"
        for name in ("bokeh.min.js", "bokeh-api.min.js")
    )


def _script_json(document: Any) -> str:
    """``document`` as JSON that can sit inside a ``<script>`` element (no ``</`` in it)."""
    return json.dumps(document, separators=(",", ":")).replace("</", "<\\/")


def _esc(value: Any) -> str:
    return html.escape(str(value), quote=True)


def _number(text: str) -> str:
    try:
        value = float(text)
    except ValueError:
        return _esc(text)
    if math.isfinite(value) and value == int(value) and abs(value) < 1e15 and "." not in text:
        return _esc(text)
    return f"{value:.6g}"


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = "") -> str:
    head = "".join(f"<th>{_esc(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{_number(str(cell))}</td>" for cell in row) + "</tr>" for row in rows
    )
    title = f"<caption>{_esc(caption)}</caption>" if caption else ""
    return f'<table class="data">{title}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def _fallback(chart: Chart, folder: Path) -> str:
    png = folder / chart.fallback_png if chart.fallback_png else None
    if png is not None and png.is_file():
        encoded = base64.b64encode(png.read_bytes()).decode("ascii")
        return (
            f'<img class="fallback" alt="{_esc(chart.title)}" '
            f'src="data:image/png;base64,{encoded}">'
        )
    rows = []
    for panel in chart.panels:
        for label, values in panel.curves:
            v = np.asarray(values, dtype=np.float64)
            finite = v[np.isfinite(v)]
            low, high = (finite.min(), finite.max()) if finite.size else (math.nan, math.nan)
            rows.append([panel.y_label, label, f"{low:.6g}", f"{high:.6g}", f"{v[-1]:.6g}"])
    return _table(("axis", "curve", "min", "max", "final"), rows, chart.title)


def _error_statistics(data: Mapping[str, Any]) -> str:
    rows = []
    for name in ("attitude_error_norm_rad", "velocity_error_norm_m_s", "position_error_norm_m"):
        if name not in data:
            continue
        v = np.asarray(data[name], dtype=np.float64)
        rows.append(
            [
                name,
                f"{v[-1]:.6g}",
                f"{np.max(v):.6g}",
                f"{np.sqrt(np.mean(v * v)):.6g}",
                f"{np.quantile(v, 0.75):.6g}",
                f"{np.quantile(v, 0.99):.6g}",
            ]
        )
    if not rows:
        return ""
    header = ("error norm", "final", "max", "RMS", "q75", "q99")
    return _table(header, rows, "error statistics against the truth (errors.csv)")


_STYLE = """
body{font-family:system-ui,sans-serif;margin:0 auto;max-width:1200px;padding:0 1em;color:#222}
h1{font-size:1.4em}h2{border-bottom:1px solid #ccc;font-size:1.15em;margin-top:1.6em}
table.data{border-collapse:collapse;font-size:.85em;margin:.6em 0}
table.data td,table.data th{border:1px solid #ccc;padding:2px 6px;text-align:right}
table.data th{background:#f3f3f3}table.data caption{text-align:left;font-weight:bold}
pre{background:#f7f7f7;border:1px solid #ddd;font-size:.8em;overflow:auto;padding:.6em}
.figure{margin:1em 0 2em}img.fallback{max-width:100%}
table.data th.key,table.data td.text{text-align:left}
.swatch{display:inline-block;height:.9em;width:1.6em;vertical-align:middle;margin-right:.3em}
nav a{margin-right:1em}
"""


def _values(value: Any) -> str:
    """A number or a list of them with 10 significant digits; nothing for ``None``."""
    if value is None:
        return ""
    if isinstance(value, list):
        return ", ".join(_values(v) for v in value)
    return f"{value:.10g}" if isinstance(value, float) else str(value)


def _summary_tables(summary: Mapping[str, Any]) -> str:
    """The final state and the extremes of every quantity, per component, from summary.json."""
    final = summary.get("final_state", {})
    extremes = summary.get("extremes", {})
    if not isinstance(final, dict) or not isinstance(extremes, dict):
        return ""
    rows = []
    for name in dict.fromkeys([*final, *extremes]):
        span = extremes.get(name, {}) if isinstance(extremes.get(name), dict) else {}
        rows.append(
            [name, *(_values(v) for v in (final.get(name), span.get("min"), span.get("max")))]
        )
    header = ("quantity", "final value", "min (per component)", "max (per component)")
    return _table(header, rows, "final state and extremes (summary.json)")


def _summary_section(
    folder: _Folder, spans: dict[str, list[tuple[float, float, int]]], *, has_flags: bool
) -> str:
    meta = folder.metadata
    rows = [
        ("scenario", meta.get("scenario", "")),
        ("scenario source", meta.get("scenario_source", "")),
        ("scenario digest (SHA-256)", meta.get("scenario_digest", "")),
        ("log processed", meta.get("log", "")),
        ("configuration file", meta.get("config_source", "")),
        ("input", meta.get("input", "")),
        ("log rows read", meta.get("rows_read", "")),
        ("gap policy", meta.get("gap_policy", "")),
        ("segment", meta.get("segment", "")),
        ("strapdown version of the run", meta.get("strapdown_version", "")),
        ("command", meta.get("command", "run" if folder.summary is not None else "")),
        ("compensation level", meta.get("level", "")),
        ("duration, s", meta.get("duration_s", "")),
        ("sensor rate, Hz", meta.get("rate_hz", "")),
        ("output decimation", meta.get("decimation", "")),
        ("created (UTC)", meta.get("created_utc", "")),
        ("samples", folder.summary.get("samples", "") if folder.summary else ""),
        ("report made by strapdown", __version__),
    ]
    parts = ['<h2 id="summary">Summary</h2><table class="data">']
    parts += [
        f'<tr><th class="key">{_esc(k)}</th><td class="text">{_esc(v)}</td></tr>'
        for k, v in rows
        if v not in ("", None)
    ]
    parts.append("</table>")
    defaults = meta.get("defaults")
    if isinstance(defaults, dict) and defaults:
        # strapdown process: every configuration key left out, with the value the run used.
        parts.append('<h3 id="defaults">Defaults in force</h3><table class="data defaults">')
        parts += [
            f'<tr><th class="key">{_esc(k)}</th><td class="text">{_esc(_values(v))}</td></tr>'
            for k, v in defaults.items()
        ]
        parts.append("</table>")
    assumptions = _assumptions(folder.scenario_text)
    parts.append("<h3>Assumptions</h3>")
    if assumptions:
        parts.append("<ul>" + "".join(f"<li>{_esc(a)}</li>" for a in assumptions) + "</ul>")
    else:
        parts.append("<p>The scenario lists no assumptions.</p>")
    parts.append('<h3 id="flags">Flags</h3>')
    counts = folder.summary.get("flagged_samples", {}) if folder.summary else {}
    if not has_flags and not counts:
        parts.append("<p>This folder holds no per-sample flags (no trajectory).</p>")
    elif not spans and not counts:
        parts.append("<p>No sample is flagged.</p>")
    else:
        rows_html = []
        for name in FLAG_BITS:
            runs = spans.get(name, [])
            count = counts.get(name, sum(n for _, _, n in runs))
            if not count and not runs:
                continue
            listed = ", ".join(f"{a:.6g}–{b:.6g} s" for a, b, _ in runs[:_SPANS_LISTED])
            more = f" and {len(runs) - _SPANS_LISTED} more" if len(runs) > _SPANS_LISTED else ""
            rows_html.append(
                f'<tr class="flag" data-flag="{name}" data-spans="{len(runs)}">'
                f'<td style="text-align:left"><span class="swatch" style="background:'
                f'{FLAG_COLOURS[name]};opacity:{FLAG_ALPHA * 2}"></span>{name}</td>'
                f"<td>{count}</td><td>{len(runs)}</td>"
                f'<td style="text-align:left">{_esc(listed + more)}</td></tr>'
            )
        parts.append(
            '<table class="data"><thead><tr><th>flag</th><th>samples</th><th>spans</th>'
            "<th>spans (first and last flagged sample), shaded on the plots</th></tr></thead>"
            f"<tbody>{''.join(rows_html)}</tbody></table>"
        )
    instruments = folder.summary.get("flagged_instruments", {}) if folder.summary else {}
    if instruments:
        listed = ", ".join(f"{_esc(name)}: {count}" for name, count in instruments.items())
        parts.append(f'<p class="instrument-flags">Samples per instrument: {listed}.</p>')
    return "".join(parts)


def _page(folder: _Folder, charts: Sequence[Chart], data: Mapping[str, Any] | None) -> str:
    spans: dict[str, list[tuple[float, float, int]]] = {}
    if data is not None and "flags" in data:
        spans = flag_spans(data["t_s"], data["flags"])
    specs = [_chart_spec(c, spans if c.flags is not None else {}) for c in charts]
    shown_pngs = {c.fallback_png for c in charts}
    title = folder.metadata.get("scenario") or folder.path.name
    parts = [
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>strapdown report: {_esc(title)}</title><style>{_STYLE}</style>",
        f"<script>{_bokeh_js()}</script>" if specs else "",
        "</head><body>",
        f"<h1>strapdown report: {_esc(title)}</h1>",
        '<nav><a href="#summary">summary</a><a href="#figures">figures</a>'
        '<a href="#tables">tables</a><a href="#scenario">scenario</a><a href="#files">files</a>'
        "</nav>",
        _summary_section(folder, spans, has_flags=data is not None and "flags" in data),
        '<h2 id="figures">Figures</h2>',
        "<p>Drag to zoom a box, wheel to zoom the time axis, reset with the toolbar; hover a "
        "curve for its values. Shaded bands are flagged samples (see Flags).</p>"
        if charts
        else "",
    ]
    for index, chart in enumerate(charts):
        parts.append(
            f'<div class="figure" id="figure-{index}" data-title="{_esc(chart.title)}">'
            f'<div id="chart-{index}" style="display: contents;"></div>'
            f"<noscript>{_fallback(chart, folder.path)}</noscript></div>"
        )
    for png in sorted(folder.path.glob("*.png")):
        if png.name in shown_pngs:
            continue
        encoded = base64.b64encode(png.read_bytes()).decode("ascii")
        parts.append(
            f'<div class="figure static"><p>{_esc(png.name)}</p><img class="fallback" '
            f'alt="{_esc(png.name)}" src="data:image/png;base64,{encoded}"></div>'
        )
    parts.append('<h2 id="tables">Tables</h2>')
    tables = [_table(header, rows, name) for name, header, rows in folder.tables]
    if data is not None:
        tables.append(_error_statistics(data))
    if folder.summary is not None:
        tables.append(_summary_tables(folder.summary))
    parts.append("".join(t for t in tables if t) or "<p>This folder has no tables.</p>")
    parts.append('<h2 id="scenario">Scenario</h2>')
    if folder.scenario_text is not None:
        parts.append(
            f"<p>{_esc(folder.scenario_file)}, as given:</p><pre>{_esc(folder.scenario_text)}</pre>"
        )
    else:
        parts.append("<p>The folder holds no scenario.toml (nor a process config.toml).</p>")
    files = sorted(p for p in folder.path.iterdir() if p.is_file() and not p.name.startswith("."))
    parts.append('<h2 id="files">Files</h2>')
    parts.append(
        _table(
            ("file", "bytes"), [(p.name, p.stat().st_size) for p in files if p.name != REPORT_NAME]
        )
    )
    if specs:
        document = {"flag_alpha": FLAG_ALPHA, "charts": specs}
        parts.append(
            f'<script type="application/json" id="report-charts">{_script_json(document)}</script>'
        )
        parts.append(f"<script>{_BUILD_CHARTS}</script>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_report(
    folder: Path,
    *,
    dataset: xr.Dataset | None = None,
    charts: Sequence[Chart] | None = None,
) -> Path:
    """Write ``report.html`` into the result ``folder`` (atomically) from the files there; the
    path written. This is the hook of every command that writes a result folder.

    ``dataset`` is the run's result already in memory (it saves reading ``trajectory.nc``);
    ``charts`` replaces the charts made from the folder's trajectory (``compare`` passes the
    differences between levels, which it does not store). A folder with neither a trajectory nor
    ``charts`` shows its PNG figures as images.

    Raises :class:`~strapdown.errors.InvalidInputError` for a missing folder or an unreadable
    file, naming it.
    """
    contents = _read_folder(folder)
    data = _variables(dataset) if dataset is not None else _trajectory(folder)
    if charts is None:
        context = str(contents.metadata.get("scenario", ""))
        level = contents.metadata.get("level")
        if level:
            context = f"{context}, level {level}" if context else f"level {level}"
        charts = run_charts(data, context=context) if data is not None else []
    page = _page(contents, charts, data)
    target = folder / REPORT_NAME
    with atomic_file(target) as temporary:
        temporary.write_text(page, encoding="utf-8")
    return target


def _scenario_text(source: str) -> str:
    from strapdown.scenario import builtin_text

    if source.endswith(".toml") or "/" in source:
        return Path(source).read_text(encoding="utf-8")
    return builtin_text(source)


def add_report(
    staging: Path,
    source: str,
    scenario: Scenario,
    *,
    command: str,
    dataset: xr.Dataset | None = None,
    charts: Sequence[Chart] | None = None,
) -> str | None:
    """What a command calls before its folder is renamed into place: keep the scenario's text as
    ``scenario.toml``, the run's metadata as ``metadata.json`` when the folder has no
    ``summary.json``, and write the report (:func:`write_report`).

    Returns ``None`` on success, else a one-line warning: a report that cannot be made (a bug,
    a full disk) never costs the run its data files, which are complete at this point; the
    command prints the warning and ``strapdown report DIR`` can try again.
    """
    try:
        text = _scenario_text(source)
        with atomic_file(staging / "scenario.toml") as temporary:
            temporary.write_text(text, encoding="utf-8")
        if not (staging / "summary.json").exists():
            write_json(
                {
                    "command": command,
                    "strapdown_version": __version__,
                    "scenario": scenario.name,
                    "scenario_source": source,
                    "scenario_digest": scenario.digest,
                    "duration_s": scenario.sampling.duration_s,
                    "rate_hz": scenario.sampling.rate_hz,
                    "created_utc": datetime.datetime.now(datetime.UTC).isoformat(
                        timespec="seconds"
                    ),
                },
                staging / "metadata.json",
            )
    except Exception as error:  # the report is derived; the run's data must survive it
        return _unreported(error)
    return report_or_warning(staging, dataset=dataset, charts=charts)


def report_or_warning(
    folder: Path,
    *,
    dataset: xr.Dataset | None = None,
    charts: Sequence[Chart] | None = None,
) -> str | None:
    """:func:`write_report`, for a command whose data files are complete: ``None`` on success,
    else the one-line warning to print (nothing of a failed report is left in ``folder``).
    ``montecarlo`` and ``calibrate`` call it on their folders (their tables and figures)."""
    try:
        write_report(folder, dataset=dataset, charts=charts)
    except Exception as error:  # the report is derived; the run's data must survive it
        (folder / REPORT_NAME).unlink(missing_ok=True)
        return _unreported(error)
    return None


def _unreported(error: Exception) -> str:
    return (
        f"report.html not written ({type(error).__name__}: {error}); the other files are "
        "complete, and `strapdown report DIR` makes the report again"
    )

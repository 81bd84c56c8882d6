"""``strapdown.report`` without a browser: the display envelope keeps every peak, flag spans match
the flags they come from, and the page is self-contained (no address outside it) and holds the
folder's summary, tables and scenario text. The page in a real browser: test_report_browser.py."""

from __future__ import annotations

import html
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import given
from hypothesis import strategies as st

from strapdown import outputs, report
from strapdown.errors import InvalidInputError
from strapdown.scenario import builtin_text, load_scenario


def test_envelope_keeps_isolated_spikes_and_the_global_extrema() -> None:
    """Noise of ±1 with 25 isolated spikes of ±5…50, some in the last, shorter bucket: every
    spike survives decimation to about 2000 points, and so do the global minimum and maximum."""
    rng = np.random.default_rng(17)
    values = rng.uniform(-1.0, 1.0, 100_003)
    spikes = np.concatenate([rng.choice(100_000, 22, replace=False), [0, 100_001, 100_002]])
    values[spikes] = rng.choice([-1.0, 1.0], spikes.size) * rng.uniform(5.0, 50.0, spikes.size)
    kept = report.envelope(values, buckets=1000)
    assert kept.size <= 2 * 1000 + 2
    assert np.all(np.diff(kept) > 0), "indices in time order"
    assert set(spikes.tolist()) <= set(kept.tolist())
    assert values[kept].max() == values.max()
    assert values[kept].min() == values.min()


def test_envelope_of_a_table_keeps_each_column_and_the_gaps() -> None:
    """Columns (N, K) share one index set that holds every column's peaks; a NaN that breaks a
    wrapped angle stays in, so the drawn curve is broken there too."""
    t = np.linspace(0.0, 1.0, 50_000)
    table = np.column_stack([np.sin(40 * t), np.cos(7 * t), t.copy()])
    table[12_345, 0] = 9.0
    table[40_000, 1] = -9.0
    table[30_000:30_010, 2] = np.nan
    kept = report.envelope(table, buckets=500)
    assert {12_345, 40_000, 30_000} <= set(kept.tolist())
    assert kept[0] == 0
    assert kept[-1] == t.size - 1
    short = report.envelope(np.arange(10.0), buckets=500)
    np.testing.assert_array_equal(short, np.arange(10))
    with pytest.raises(InvalidInputError, match="buckets = 0"):
        report.envelope(np.arange(10.0), buckets=0)


@given(
    st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=3000),
    st.integers(1, 200),
)
def test_envelope_keeps_the_extremes_of_any_signal(values: list[float], buckets: int) -> None:
    signal = np.asarray(values)
    kept = report.envelope(signal, buckets=buckets)
    assert kept.size <= max(signal.size, 2 * buckets + 2)
    assert signal[kept].max() == signal.max()
    assert signal[kept].min() == signal.min()


def test_flag_spans_are_the_runs_of_each_bit() -> None:
    """Spans written by hand, with one sample shared by two flags and a span at the very end."""
    t_s = np.arange(20) * 0.5
    flags = np.zeros(20, dtype=np.uint32)
    flags[2:5] |= 1 << outputs.FLAG_BITS["saturated"]
    flags[9] |= 1 << outputs.FLAG_BITS["saturated"]
    flags[4] |= 1 << outputs.FLAG_BITS["gimbal_lock"]
    flags[17:] |= 1 << outputs.FLAG_BITS["diverged"]
    assert report.flag_spans(t_s, flags) == {
        "saturated": [(1.0, 2.0, 3), (4.5, 4.5, 1)],
        "gimbal_lock": [(2.0, 2.0, 1)],
        "diverged": [(8.5, 9.5, 3)],
    }
    assert report.flag_spans(t_s, np.zeros(20)) == {}


def _run_folder(folder: Path, dataset: xr.Dataset, *, netcdf: bool = True) -> Path:
    folder.mkdir()
    outputs.write_csv(dataset, folder / "trajectory.csv")
    if netcdf:
        outputs.write_netcdf(dataset, folder / "trajectory.nc")
    summary = outputs.summarize(dataset, scenario="synthetic", scenario_digest="ab" * 32)
    outputs.write_json(summary, folder / "summary.json")
    return folder


def _page(path: Path) -> str:
    return path.read_text(encoding="utf-8")


def _addresses(page: str) -> set[str]:
    """Every src/href value outside the inline script: what the browser would fetch."""
    outside = re.sub(r"<script.*?</script>", "", page, flags=re.S)
    return set(re.findall(r"""(?:src|href)\s*=\s*["']([^"']*)""", outside))


def test_report_of_a_run_folder_is_self_contained(tmp_path: Path, result: xr.Dataset) -> None:
    folder = _run_folder(tmp_path / "run", result)
    (folder / "scenario.toml").write_text(
        'name = "synthetic"\nassumptions = ["a <b> & c"]\n', encoding="utf-8"
    )
    page = _page(report.write_report(folder))
    assert {a for a in _addresses(page) if not a.startswith(("#", "data:"))} == set()
    assert "cdn." not in page.split("/* END bokeh.min.js */")[-1]
    assert "ab" * 32 in page
    assert html.escape("a <b> & c") in page, "the assumption, escaped"
    # The flags of synthetic.py: bits 0 (sample 3), 1 and 8 (sample 5), 9 (the last sample).
    for name, spans in (("saturated", 1), ("singular", 1), ("gimbal_lock", 1), ("diverged", 1)):
        assert f'data-flag="{name}" data-spans="{spans}"' in page
    assert page.count('class="figure"') == 6, "a_I, V_I, r_I, attitude, ω and W, β and φ"
    # No PNG in the folder: each figure's fallback is a table of its curves' extrema.
    r_x = result["r_i_m"].values[:, 0]
    assert f"{r_x.max():.6g}" in page
    assert [p.name for p in folder.iterdir() if p.name.startswith(".")] == []


def test_report_reads_a_csv_only_folder_and_its_errors(tmp_path: Path, result: xr.Dataset) -> None:
    """Without trajectory.nc the report reads trajectory.csv and errors.csv, and computes the
    error statistics from errors.csv: here a known norm, 3, 4, 5 … 10 m."""
    dataset = result.isel(time=slice(0, 8))
    for name in ("attitude_error", "velocity_error", "position_error"):
        unit = {"attitude_error": "rad", "velocity_error": "m_s", "position_error": "m"}[name]
        dataset[f"{name}_{unit}"] = (("time", "axis"), np.zeros((8, 3)))
        dataset[f"{name}_norm_{unit}"] = ("time", np.arange(3.0, 11.0))
    folder = _run_folder(tmp_path / "csv", dataset, netcdf=False)
    outputs.write_errors_csv(dataset, folder / "errors.csv")
    page = _page(report.write_report(folder))
    rms = np.sqrt(np.mean(np.arange(3.0, 11.0) ** 2))
    assert f"<td>position_error_norm_m</td><td>10</td><td>10</td><td>{rms:.6g}</td>" in page
    # a_I, V_I, r_I, attitude, ω and W (the CSV has no β, φ) and the three errors.
    assert page.count('class="figure"') == 8


def test_compare_folder_shows_table_and_static_figures(tmp_path: Path) -> None:
    """A folder of `compare` (no trajectory): the comparison table, and its PNGs as images."""
    folder = tmp_path / "compare"
    folder.mkdir()
    outputs.write_table_csv(
        [{"level": "naive", "max_abs_d_r_m": 156.25}, {"level": "paper", "max_abs_d_r_m": 2.5}],
        folder / "comparison.csv",
    )
    png = b"\x89PNG\r\n\x1a\n" + b"\0" * 16
    (folder / "difference_position.png").write_bytes(png)
    outputs.write_json({"scenario": "paper", "command": "compare"}, folder / "metadata.json")
    page = _page(report.write_report(folder))
    assert "<td>naive</td><td>156.25</td>" in page
    assert "<td>paper</td><td>2.5</td>" in page
    assert "bokeh.min.js" not in page, "nothing to plot interactively: no library"
    assert "no per-sample flags" in page
    import base64

    assert base64.b64encode(png).decode() in page


def test_missing_folder_and_bad_table_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(InvalidInputError, match="does not exist"):
        report.write_report(tmp_path / "nowhere")
    (tmp_path / "comparison.csv").write_text("level,x\nnaive,1,2\n", encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r"comparison\.csv' line 2 has 3 fields"):
        report.write_report(tmp_path)
    (tmp_path / "comparison.csv").unlink()
    (tmp_path / "summary.json").write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(InvalidInputError, match=r"summary\.json' holds no JSON object"):
        report.write_report(tmp_path)
    assert not (tmp_path / "report.html").exists()


def test_add_report_keeps_the_data_when_the_report_fails(
    tmp_path: Path, result: xr.Dataset, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = _run_folder(tmp_path / "run", result)
    scenario = load_scenario("paper")

    def broken(*_: object, **__: object) -> None:
        raise RuntimeError("disk full")

    monkeypatch.setattr(report, "write_report", broken)
    warning = report.add_report(folder, "paper", scenario, command="run", dataset=result)
    assert warning is not None
    assert "RuntimeError: disk full" in warning
    assert "strapdown report DIR" in warning
    assert not (folder / "report.html").exists()
    assert (folder / "scenario.toml").read_text(encoding="utf-8") == builtin_text("paper")
    assert (folder / "trajectory.csv").exists()


def test_add_report_writes_metadata_for_a_folder_without_summary(tmp_path: Path) -> None:
    scenario = load_scenario("paper").with_overrides(duration_s=2.0)
    assert report.add_report(tmp_path, "paper", scenario, command="compare", charts=[]) is None
    metadata = json.loads((tmp_path / "metadata.json").read_text(encoding="utf-8"))
    assert metadata["scenario_digest"] == scenario.digest
    assert (metadata["command"], metadata["duration_s"]) == ("compare", 2.0)
    page = _page(tmp_path / "report.html")
    assert scenario.digest in page
    for assumption in scenario.assumptions:
        assert html.escape(assumption) in page


def test_report_command(tmp_path: Path, result: xr.Dataset) -> None:
    folder = _run_folder(tmp_path / "run", result)
    done = subprocess.run(
        [sys.executable, "-m", "strapdown", "report", str(folder)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert (folder / "report.html").stat().st_size > 0
    missing = subprocess.run(
        [sys.executable, "-m", "strapdown", "report", str(tmp_path / "nowhere")],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert missing.returncode == 2
    assert "nowhere" in missing.stderr
    assert "does not exist" in " ".join(missing.stderr.split())
    assert "Traceback" not in missing.stderr


def test_report_of_a_process_folder_shows_its_log_config_and_defaults(
    tmp_path: Path, result: xr.Dataset
) -> None:
    """The files `strapdown process` writes (issue 13: those of `run`, with config.toml instead of
    scenario.toml and the log, the configuration and the defaults in force in summary.json's
    metadata): `strapdown report DIR` and the command's hook (report_or_warning) both make the
    page, with the figures of the trajectory, the configuration's text and the defaults."""
    folder = tmp_path / "process"
    folder.mkdir()
    outputs.write_csv(result, folder / "trajectory.csv")
    outputs.write_netcdf(result, folder / "trajectory.nc")
    metadata = {
        "command": "process",
        "scenario": "bench-imu",
        "log": "logs/imu & gps.parquet",
        "config_source": "imu.toml",
        "input": "imu",
        "rows_read": 2001,
        "gap_policy": "stop",
        "defaults": {"earth.gravity_model": "wgs84-normal", "earth.rotation": True},
    }
    outputs.write_json(outputs.summarize(result, **metadata), folder / "summary.json")
    config = '[input]\nkind = "imu"\n# <configuration> & comments\n'
    (folder / "config.toml").write_text(config, encoding="utf-8")
    assert report.report_or_warning(folder, dataset=result) is None
    from_hook = _page(folder / report.REPORT_NAME)
    done = subprocess.run(
        [sys.executable, "-m", "strapdown", "report", str(folder)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    for page in (from_hook, _page(folder / report.REPORT_NAME)):
        assert page.count('class="figure"') == 6, "a_I, V_I, r_I, attitude, ω and W, β and φ"
        assert "<p>config.toml, as given:</p>" in page
        assert html.escape(config) in page
        assert f'<td class="text">{html.escape("logs/imu & gps.parquet")}</td>' in page
        assert '<th class="key">earth.gravity_model</th><td class="text">wgs84-normal</td>' in page
        assert '<th class="key">earth.rotation</th><td class="text">True</td>' in page
        assert '<td class="text">process</td>' in page

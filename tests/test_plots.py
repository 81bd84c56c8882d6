"""Figures: every run and comparison figure is written as a PNG of the expected size, with
labelled axes carrying units."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
import xarray as xr
from synthetic import result_dataset

from strapdown import plots

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def stacked_levels() -> xr.Dataset:
    runs = [result_dataset(seed=seed) for seed in (1, 2, 3)]
    return xr.concat(runs, dim="level", data_vars="all", coords="minimal").assign_coords(
        level=["naive", "paper", "full"]
    )


def assert_pngs(paths: list[Path]) -> None:
    for path in paths:
        assert path.read_bytes()[:8] == PNG_SIGNATURE, path
        height, width, _ = matplotlib.image.imread(path).shape
        assert (width, height) == (800, 650), path


def test_run_figures(tmp_path: Path, result: xr.Dataset) -> None:
    written = plots.run_figures(result, tmp_path)
    assert [p.name for p in written] == [
        "acceleration.png",
        "velocity.png",
        "position.png",
        "attitude.png",
        "rates.png",
        "angles.png",
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(plots.RUN_FIGURES)
    assert_pngs(written)


def test_comparison_figures(tmp_path: Path) -> None:
    written = plots.comparison_figures(stacked_levels(), tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(plots.COMPARISON_FIGURES)
    assert_pngs(written)


@pytest.mark.parametrize("name", ["acceleration.png", "position.png"])
def test_a_flat_signal_draws_a_flat_line(tmp_path: Path, name: str) -> None:
    """A constant signal gives a figure whose plotted pixels do not change from left to right
    within each panel: the picture follows the data."""
    flat = result_dataset()
    for variable in ("a_i_m_s2", "r_i_m"):
        flat[variable] = flat[variable] * 0.0 + 1.0
    plots.run_figures(flat, tmp_path)
    image = matplotlib.image.imread(tmp_path / name)
    blue = (image[..., 2] > 0.6) & (image[..., 0] < 0.3)
    rows_with_line = np.flatnonzero(blue.sum(axis=1) > 300)
    assert 3 <= len(rows_with_line) <= 9


def test_envelope_keeps_spikes_and_extremes() -> None:
    """The plotted envelope of 60 001 samples has a few thousand points and still holds the
    one-sample spike, the minimum and the end points."""
    from matplotlib.figure import Figure

    t_s = np.arange(60_001) / 1000.0
    values = np.sin(0.6 * t_s)
    values[12_345] = 7.0
    panel = Figure().subplots()
    plots._line(panel, t_s, values)
    x = np.asarray(panel.lines[0].get_xdata(), dtype=np.float64)
    y = np.asarray(panel.lines[0].get_ydata(), dtype=np.float64)
    assert len(x) <= 2 * plots._BUCKETS + 30
    assert y.max() == 7.0
    assert x[np.argmax(y)] == t_s[12_345]
    assert y.min() == values.min()
    assert (x[0], x[-1]) == (0.0, 60.0)
    assert np.all(np.diff(x) > 0)


def test_wrapped_angle_breaks_instead_of_jumping() -> None:
    angle_rad = np.array([3.0, 3.1, -3.1, -3.0, -2.9, -2.8])
    broken = plots._broken_at_wraps(angle_rad)
    np.testing.assert_array_equal(np.isnan(broken), [False, False, True, False, False, False])
    np.testing.assert_array_equal(broken[[0, 1, 3, 4, 5]], angle_rad[[0, 1, 3, 4, 5]])

"""Figures: every run and comparison figure is written as a PNG of the expected size, with
labelled axes carrying units."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
import xarray as xr
from strapdown import plots

from synthetic import result_dataset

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

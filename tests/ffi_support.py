"""Shared by the C-library and FMU tests (issue 16): builds ``libstrapdown`` and the C example,
and lays a navigation Dataset out as the rows of ``StrapdownState`` (the core's output row)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from strapdown import _core
from strapdown.scenario import Scenario

ROOT = Path(__file__).resolve().parent.parent
LIBRARY = ROOT / "target" / "release" / "libstrapdown.a"
HEADER_DIR = ROOT / "crates" / "strapdown-ffi" / "include"

# The doubles of StrapdownState in order, as Dataset variables (vectors by axis): the core's
# output fields.
STATE_VARIABLES = tuple(name for name, *_ in _core.output_fields())


def build_library() -> None:
    """``cargo build --release -p strapdown-ffi`` (incremental: quick when nothing changed)."""
    subprocess.run(
        ["cargo", "build", "--release", "-p", "strapdown-ffi", "--lib"], cwd=ROOT, check=True
    )


def build_example(directory: Path) -> Path:
    """``examples/c/navigate.c`` compiled with gcc against the static library."""
    build_library()
    compiler = shutil.which("gcc") or shutil.which("cc")
    assert compiler is not None, "a C compiler (gcc) is needed"
    executable = directory / "navigate"
    subprocess.run(
        [
            compiler,
            "-O2",
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-I",
            str(HEADER_DIR),
            str(ROOT / "examples" / "c" / "navigate.c"),
            str(LIBRARY),
            "-lm",
            "-lpthread",
            "-ldl",
            "-o",
            str(executable),
        ],
        check=True,
    )
    return executable


def every_sample(scenario: Scenario) -> Scenario:
    """``scenario`` with every sample written out (``[outputs] decimation = 1``)."""
    data = scenario.model_dump(by_alias=True)
    data["outputs"]["decimation"] = 1
    return Scenario.model_validate(data)


def state_rows(result: xr.Dataset) -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any]]:
    """The (N, OUTPUT_WIDTH) doubles and (N,) flags of ``result`` in the order of
    ``StrapdownState``; biaxial-only columns NaN where the Dataset has none (triaxial)."""
    n = result.sizes["time"]
    blocks = []
    for name in STATE_VARIABLES:
        if name == "t_s":
            blocks.append(result["t_s"].to_numpy()[:, np.newaxis])
        elif name in result:
            values = result[name].transpose("time", ...).to_numpy()
            blocks.append(values.reshape(n, -1))
        else:
            blocks.append(np.full((n, 1), np.nan))
    # The C state carries the core's whole flag word; the Dataset its two halves apart.
    flags = result["flags"].to_numpy().astype(np.uint32)
    if "instrument_flags" in result:
        flags = flags | result["instrument_flags"].to_numpy().astype(np.uint32)
    return np.hstack(blocks).astype(np.float64), flags


def assert_bit_identical(actual: np.ndarray[Any, Any], expected: np.ndarray[Any, Any]) -> None:
    """Same IEEE-754 bits everywhere (NaN where NaN), reporting the first differing cell."""
    assert actual.shape == expected.shape
    both_nan = np.isnan(actual) & np.isnan(expected)
    same = (actual.view(np.uint64) == expected.view(np.uint64)) | both_nan
    if not same.all():
        row, column = np.argwhere(~same)[0]
        raise AssertionError(
            f"row {row}, column {column}: {actual[row, column]!r} != {expected[row, column]!r} "
            f"({int((~same).sum())} cells differ)"
        )


def smooth_increments(
    h_s: float, samples: int
) -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any], np.ndarray[Any, Any]]:
    """Time stamps and the exact angle and velocity increments over (t − h, t] of a smooth
    rotation and specific force, each row tagged at the end of its interval
    (docs/increments.md): ``t_s`` (N,), ``dtheta_b_rad`` (N, 3), ``dv_b_m_s`` (N, 3)."""
    t_s = np.arange(samples) * h_s
    start = t_s - h_s
    dtheta = np.column_stack(
        [
            0.25 * (np.cos(0.8 * start) - np.cos(0.8 * t_s)),
            0.3 * (np.sin(t_s) - np.sin(start)),
            np.full_like(t_s, 0.1 * h_s),
        ]
    )
    dv = np.column_stack(
        [
            0.25 * (np.cos(2.0 * start) - np.cos(2.0 * t_s)),
            np.full_like(t_s, 9.8 * h_s),
            dtheta[:, 1],
        ]
    )
    return t_s, dtheta, dv

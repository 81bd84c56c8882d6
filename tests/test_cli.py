"""The ``strapdown`` command, run in a subprocess: listing and showing scenarios, and exit codes 0
(success), 2 (bad input: one paragraph, no traceback) and 1 (internal error)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import xarray as xr

from strapdown import __version__ as strapdown_version
from strapdown.scenario import builtin_text, load_scenario


def strapdown(*arguments: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "strapdown", *arguments],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
        check=False,
    )


def assert_bad_input(process: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert process.returncode == 2, process.stderr
    assert "Traceback" not in process.stderr
    message = " ".join(process.stderr.split())
    for fragment in fragments:
        assert fragment in message, (fragment, message)


def test_scenarios_lists_paper() -> None:
    process = strapdown("scenarios")
    assert process.returncode == 0, process.stderr
    assert "paper" in process.stdout
    assert "Table 1" in process.stdout


def test_show_prints_the_file_with_its_comments() -> None:
    process = strapdown("show", "paper")
    assert process.returncode == 0, process.stderr
    assert process.stdout == builtin_text("paper")
    assert "# ASSUMPTION" in process.stdout
    assert tomllib.loads(process.stdout)["sampling"]["rate_hz"] == 1000.0


def test_show_a_file(tmp_path: Path) -> None:
    copy = tmp_path / "mine.toml"
    copy.write_text(builtin_text("paper").replace('name = "paper"', 'name = "mine"'), "utf-8")
    process = strapdown("show", str(copy))
    assert process.returncode == 0, process.stderr
    assert 'name = "mine"' in process.stdout


def test_unknown_scenario_name_exits_2(tmp_path: Path) -> None:
    assert_bad_input(
        strapdown("run", "papr", "-o", str(tmp_path / "out")),
        "no built-in scenario 'papr'",
        "'paper'",
    )
    assert not (tmp_path / "out").exists()


def test_missing_file_exits_2(tmp_path: Path) -> None:
    assert_bad_input(strapdown("run", str(tmp_path / "nowhere.toml")), "cannot read scenario file")


def test_bad_scenario_file_exits_2_naming_the_key(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(
        builtin_text("paper").replace("[instruments.G1]", "[instruments.G1]\nspring_n_m = 2.0"),
        encoding="utf-8",
    )
    assert_bad_input(
        strapdown("run", str(bad), "-o", str(tmp_path / "out")),
        "instruments.G1.spring_n_m: unknown key (value 2.0)",
        "spring_rate_n_m_rad",
    )
    assert not (tmp_path / "out").exists()


def test_renamed_key_exits_2_naming_the_new_key(tmp_path: Path) -> None:
    old = tmp_path / "old.toml"
    old.write_text(builtin_text("paper").replace("r_l_m = [", "position_l_m = ["), encoding="utf-8")
    assert_bad_input(
        strapdown("run", str(old), "-o", str(tmp_path / "out")),
        "initial.position_l_m: renamed to initial.r_l_m",
    )
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("options", "fragment"),
    [
        (
            ["--rate-hz", "5"],
            "sampling.rate_hz = 5.0: Input should be greater than or equal to 100",
        ),
        (["--duration-s", "-1"], "sampling.duration_s = -1.0: Input should be greater than 0"),
        (["--level", "exact"], "Invalid value for '--level'"),
        (["--duration-s", "ten"], "Invalid value for '--duration-s'"),
    ],
)
def test_bad_option_exits_2(tmp_path: Path, options: list[str], fragment: str) -> None:
    assert_bad_input(strapdown("run", "paper", "-o", str(tmp_path / "out"), *options), fragment)
    assert not (tmp_path / "out").exists()


def test_existing_output_folder_exits_2_and_is_kept(tmp_path: Path) -> None:
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "mine.txt").write_text("keep", encoding="utf-8")
    assert_bad_input(strapdown("run", "paper", "-o", str(folder)), "already exists", "--force")
    assert [p.name for p in folder.iterdir()] == ["mine.txt"]


def test_internal_error_exits_1(tmp_path: Path) -> None:
    """A failure that is not bad input (here a numerical one, injected) exits 1, leaves no
    output folder behind and prints a message."""
    inject = (
        "import strapdown.simulation as simulation\n"
        "from strapdown.errors import NumericalError\n"
        "def fail(scenario, **keywords):\n"
        "    raise NumericalError('navigation diverged at t = 1.0 s')\n"
        "simulation.simulate = fail\n"
        "from strapdown.cli import main\n"
        "main()\n"
    )
    process = subprocess.run(
        [sys.executable, "-c", inject, "run", "paper", "-o", str(tmp_path / "out"), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert process.returncode == 1, process.stderr
    assert "navigation diverged at t = 1.0 s" in process.stderr
    assert "Traceback" not in process.stderr
    assert list(tmp_path.iterdir()) == []


def test_help_and_version() -> None:
    help_run = strapdown("--help")
    assert help_run.returncode == 0
    assert "Usage" in help_run.stdout
    version_run = strapdown("--version")
    assert version_run.returncode == 0
    assert version_run.stdout.strip() == f"strapdown {strapdown_version}"


def test_ellipsoids_lists_the_presets() -> None:
    result = strapdown("ellipsoids")
    assert result.returncode == 0
    for name in ("krasovsky_triaxial", "krasovsky_1940", "wgs84"):
        assert name in result.stdout.replace("…", "") or name[:10] in result.stdout


def test_unknown_command_is_a_usage_error() -> None:
    result = strapdown("fly-to-the-moon")
    assert result.returncode == 2


def test_background_returns_the_time_and_raises_a_failure() -> None:
    from strapdown.cli import _Background
    from strapdown.errors import InternalError

    assert 0.05 <= _Background(lambda: time.sleep(0.05)).wait() < 5.0
    with pytest.raises(InternalError, match="drawing the figures failed: ZeroDivisionError"):
        _Background(lambda: 1 / 0).wait()


REPORT_FILES = {"report.html", "scenario.toml"}
"""What strapdown.report adds to every result folder (tested in test_report*.py)."""
RUN_FILES = {
    "trajectory.csv",
    "trajectory.mat",
    "trajectory.nc",
    "summary.json",
    "acceleration.png",
    "velocity.png",
    "position.png",
    "attitude.png",
    "rates.png",
    "angles.png",
}


def test_run_paper_writes_every_file(tmp_path: Path) -> None:
    """The README's command, `strapdown run paper` (60 s at 1 kHz), into the default folder."""
    process = strapdown("run", "paper", cwd=tmp_path)
    assert process.returncode == 0, process.stderr
    (folder,) = (tmp_path / "runs").iterdir()
    assert folder.name.startswith("paper-")
    assert {p.name for p in folder.iterdir()} == RUN_FILES | REPORT_FILES
    with (folder / "trajectory.csv").open(encoding="ascii") as stream:
        header = stream.readline().strip().split(",")
        assert sum(1 for _ in stream) == 60_001
    assert header[:4] == ["t_s", "a_i_x_m_s2", "a_i_y_m_s2", "a_i_z_m_s2"]
    assert header[-2:] == ["flags", "instrument_flags"]
    # 23 of issue 5, then r_p_{x,y,z}_m and v_rel_p_{x,y,z}_m_s (issue 13; the geodetic and
    # local-level columns are left out on the paper's triaxial ellipsoid), then the
    # per-instrument flags (issue 12).
    assert len(header) == 30
    assert header[-8:-2] == [
        "r_p_x_m",
        "r_p_y_m",
        "r_p_z_m",
        "v_rel_p_x_m_s",
        "v_rel_p_y_m_s",
        "v_rel_p_z_m_s",
    ]
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    metadata = summary["metadata"]
    assert metadata["level"] == "paper"
    assert metadata["scenario_digest"] == load_scenario("paper").digest
    assert metadata["strapdown_version"] == strapdown_version
    assert metadata["wall_time_s"] > 0.0
    assert {"navigation", "csv", "mat", "netcdf", "figures_in_parallel"} <= set(
        metadata["stage_wall_time_s"]
    )
    assert summary["final_state"]["t_s"] == 60.0
    for name in RUN_FILES - {"trajectory.csv", "trajectory.mat", "trajectory.nc", "summary.json"}:
        assert (folder / name).read_bytes()[:4] == b"\x89PNG"
    assert f"written to runs/{folder.name}" in " ".join(process.stdout.split())
    table = np.loadtxt(folder / "trajectory.csv", delimiter=",", skiprows=1)
    mat = scipy.io.loadmat(folder / "trajectory.mat")
    with xr.open_dataset(folder / "trajectory.nc", engine="h5netcdf") as netcdf:
        for name, columns in (("r_i_m", slice(7, 10)), ("w_b_m_s2", slice(19, 22))):
            np.testing.assert_array_equal(netcdf[name].values, table[:, columns], err_msg=name)
            np.testing.assert_array_equal(mat[name], table[:, columns], err_msg=name)
        np.testing.assert_array_equal(netcdf["flags"].values, table[:, -2])
        np.testing.assert_array_equal(netcdf["instrument_flags"].values, table[:, -1])
        np.testing.assert_array_equal(netcdf["t_s"].values, table[:, 0])


def test_run_options_and_force(tmp_path: Path) -> None:
    folder = tmp_path / "short"
    options = ["--duration-s", "1", "--rate-hz", "200", "--level", "naive", "--quiet"]
    first = strapdown("run", "paper", "-o", str(folder), *options)
    assert first.returncode == 0, first.stderr
    assert (first.stdout, first.stderr) == ("", "")
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert (summary["samples"], summary["metadata"]["level"]) == (201, "naive")
    again = strapdown("run", "paper", "-o", str(folder), *options, "--force")
    assert again.returncode == 0, again.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["short"]


def test_compare_writes_table_and_figures(tmp_path: Path) -> None:
    folder = tmp_path / "compare"
    process = strapdown("compare", "paper", "-o", str(folder), "--duration-s", "2")
    assert process.returncode == 0, process.stderr
    assert {p.name for p in folder.iterdir()} == {
        "comparison.csv",
        "difference_omega.png",
        "difference_w.png",
        "difference_velocity.png",
        "difference_position.png",
        "metadata.json",
        *REPORT_FILES,
    }
    lines = (folder / "comparison.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0] == (
        "level,reference,max_abs_d_omega_rad_s,max_abs_d_w_m_s2,max_abs_d_v_m_s,max_abs_d_r_m,"
        "final_d_r_m"
    )
    assert [line.split(",")[0] for line in lines[1:]] == ["naive", "paper"]
    assert "difference of each level from level full" in process.stdout


def test_unwritable_output_folder_exits_2(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder", encoding="utf-8")
    assert_bad_input(
        strapdown("run", "paper", "-o", str(blocker / "out"), "--duration-s", "1"),
        "cannot create output folder",
    )


# Defect 1 of issue 12: rich markup ate user text and table names.
MINIMAL_SCENARIO = (
    'name = "minimal"\n[sampling]\nduration_s = 1.0\nrate_hz = 100.0\n'
    "[launch]\nlatitude_deg = 50.0\nlongitude_deg = 36.25\n"
)


@pytest.mark.parametrize("name", ["[/x].toml", "runs/[red]x", "[bold]y.toml", ":smile:.toml"])
def test_user_paths_are_printed_literally(tmp_path: Path, name: str) -> None:
    assert_bad_input(strapdown("run", name, cwd=tmp_path), f"cannot read scenario file {name!r}")


def test_table_names_in_messages_are_kept(tmp_path: Path) -> None:
    scenario = tmp_path / "minimal.toml"
    scenario.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    assert_bad_input(
        strapdown("run", str(scenario), "-o", str(tmp_path / "out")),
        "give exactly one of [angles] (sensor-angle laws) and [truth] (a reference motion)",
    )


def test_help_keeps_brackets_and_shows_flags_as_flags() -> None:
    process = strapdown("run", "--help")
    assert process.returncode == 0, process.stderr
    text = " ".join(process.stdout.split())
    assert "Output folder [default: runs/<scenario>-<UTC timestamp>]" in text
    assert "a [truth] scenario also errors.csv" in text
    assert "<bool>" not in text
    assert "--force Replace the output folder" in text


def test_output_folder_with_brackets_is_reported_literally(tmp_path: Path) -> None:
    folder = tmp_path / "[red]out"
    process = strapdown(
        "run", "paper", "-o", str(folder), "--duration-s", "0.05", "--rate-hz", "100"
    )
    assert process.returncode == 0, process.stderr
    assert (folder / "summary.json").is_file()
    assert f"written to {folder} in " in process.stdout

"""Issue 12 fault tests of the ``strapdown`` command, run in subprocesses: concurrent runs into
one folder (defect 2) and OS errors on the output path (defect 4: a name too long, a folder not
allowed, a file over the size limit) give one line naming the path, exit code 2 for a bad path
given by the user and 1 for a failing environment, and leave nothing half-written."""

from __future__ import annotations

import dataclasses
import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_cli import assert_bad_input, strapdown

import strapdown as sd
from strapdown import compensation, outputs, sensors, simulation
from strapdown.errors import InvalidInputError
from strapdown.scenario import Scenario, builtin_text, load_scenario
from strapdown.sensors import SensorBlock

STRAPDOWN = (sys.executable, "-m", "strapdown")
SHORT_RUN = ("--duration-s", "0.05", "--rate-hz", "100", "--quiet")


def test_a_run_into_a_folder_being_written_is_refused(tmp_path: Path) -> None:
    """Defect 2: the folder is claimed at the start; a second run fails at once, naming it."""
    target = tmp_path / "shared"
    with outputs.output_directory(target) as staging:
        (staging / "first.txt").write_text("first run", encoding="ascii")
        for extra in ((), ("--force",)):
            assert_bad_input(
                strapdown("run", "paper", "-o", str(target), *SHORT_RUN, *extra),
                f"output folder {str(target)!r} is being written by another run",
            )
    assert [p.name for p in target.iterdir()] == ["first.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["shared"]


def test_a_missing_scenario_file_is_named_once(tmp_path: Path) -> None:
    """Defect 4: the OS error's own text repeated the path ("[Errno 2] ...: 'x.toml'")."""
    process = strapdown("run", str(tmp_path / "nowhere.toml"))
    assert process.returncode == 2, process.stderr
    assert process.stderr.strip() == (
        f"error: cannot read scenario file {str(tmp_path / 'nowhere.toml')!r}: "
        "No such file or directory"
    )


def test_the_same_folder_is_refused_in_process_too(tmp_path: Path) -> None:
    target = tmp_path / "shared"
    with outputs.output_directory(target) as staging:
        (staging / "first.txt").write_text("first run", encoding="ascii")
        with (
            pytest.raises(InvalidInputError, match="another run"),
            outputs.output_directory(target, force=True),
        ):
            pass
    assert [p.name for p in target.iterdir()] == ["first.txt"]


def test_two_runs_started_at_once_one_wins(tmp_path: Path) -> None:
    """Defect 2: of two runs started together into one folder exactly one writes it; the other
    exits 2 (the folder is being written, or exists by the time it looks)."""
    target = tmp_path / "shared"
    command = [*STRAPDOWN, "run", "paper", "-o", str(target), "--duration-s", "0.5", "--quiet"]
    runs = [
        subprocess.Popen(command, stderr=subprocess.PIPE, text=True, cwd=tmp_path) for _ in range(2)
    ]
    outcomes = sorted((run.wait(timeout=300), run.communicate()[1]) for run in runs)
    assert [code for code, _ in outcomes] == [0, 2], outcomes
    message = " ".join(outcomes[1][1].split())
    assert str(target) in message
    assert "being written by another run" in message or "already exists" in message
    assert [p.name for p in tmp_path.iterdir()] == ["shared"]


def test_a_name_too_long_exits_2_naming_it(tmp_path: Path) -> None:
    """Defect 4: ENAMETOOLONG was a traceback from outside the try."""
    target = tmp_path / ("x" * 300)
    assert_bad_input(
        strapdown("run", "paper", "-o", str(target), *SHORT_RUN),
        f"cannot create output folder {str(target)!r}: File name too long",
    )
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not Path("/sys/kernel").is_dir(), reason="needs Linux sysfs")
def test_a_folder_not_allowed_exits_2_naming_it() -> None:
    """Defect 4: sysfs refuses new files even to root, so this holds when tests run as root."""
    assert_bad_input(
        strapdown("run", "paper", "-o", "/sys/strapdown-run", *SHORT_RUN),
        "cannot create output folder '/sys/strapdown-run': Permission denied",
    )


def _file_size_limit() -> None:
    limit = 1_000_000
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))


def test_a_full_disk_exits_1_naming_the_file_and_leaves_nothing(tmp_path: Path) -> None:
    """Defect 4: a write refused by the system (EFBIG under RLIMIT_FSIZE, as ENOSPC on a full
    disk) was an OSError traceback from numpy's savetxt."""
    target = tmp_path / "big"
    process = subprocess.run(
        [*STRAPDOWN, "run", "paper", "-o", str(target), "--duration-s", "5", "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        preexec_fn=_file_size_limit,
    )
    assert process.returncode == 1, process.stderr
    assert "Traceback" not in process.stderr
    assert process.stderr.strip() == (
        f"error: cannot write {str(target / 'trajectory.csv')!r}: File too large"
    )
    assert list(tmp_path.iterdir()) == []


def test_temporary_folders_of_killed_runs_are_removed(tmp_path: Path) -> None:
    """Defect 6: a run killed by SIGKILL leaves its hidden temporary folder; the next run into
    the same folder removes it (and leaves other folders' alone)."""
    stale = [tmp_path / ".run.4242-0123abcd.partial", tmp_path / ".run.4242-89abcdef.old"]
    others = [tmp_path / ".run.x.4242-0123abcd.partial", tmp_path / ".run.mine"]
    for folder in stale + others:
        folder.mkdir()
        (folder / "trajectory.csv").write_text("t_s\n0.0\n", encoding="ascii")
    with outputs.output_directory(tmp_path / "run") as staging:
        (staging / "summary.json").write_text("{}", encoding="ascii")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["run", *(folder.name for folder in others)]
    )


def test_an_ascii_terminal_gets_escapes_not_a_traceback(tmp_path: Path) -> None:
    """Defect 9: PYTHONIOENCODING=ascii gave a UnicodeEncodeError traceback (the compare table
    prints |Δω|)."""
    process = subprocess.run(
        [*STRAPDOWN, "compare", "paper", "-o", str(tmp_path / "c"), "--duration-s", "0.05"],
        capture_output=True,
        text=True,
        encoding="ascii",
        timeout=300,
        check=False,
        env={**os.environ, "PYTHONIOENCODING": "ascii"},
    )
    assert process.returncode == 0, process.stderr
    assert "max |\\u0394\\u03c9|" in process.stdout


def _rotating_inputs(samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t_s = np.arange(samples) * 1e-3
    omega = np.column_stack([0.2 * np.sin(t_s), 0.1 + 0 * t_s, 0.05 * np.cos(3 * t_s)])
    w = np.column_stack([0.5 + 0 * t_s, 9.8 + 0.1 * np.sin(t_s), 0 * t_s])
    return t_s, omega, w


@pytest.mark.parametrize("decimation", [3, 7, 1000, 100_000])
def test_the_final_sample_is_kept_whatever_the_decimation(decimation: int) -> None:
    """Defect 8: the last row was the last kept sample (decimation 3 on a 1 s run gave 0.999 s,
    100000 gave 0.0 s). The first and final rows are the undecimated run's first and last."""
    t_s, omega, w = _rotating_inputs(1001)
    every = sd.navigate(t_s, omega, w)
    kept = sd.navigate(t_s, omega, w, sd.NavigationConfig(decimation=decimation))
    picked = list(range(0, 1001, decimation))
    if picked[-1] != 1000:
        picked.append(1000)
    assert kept["t_s"].values.tolist() == t_s[picked].tolist()
    assert kept["t_s"].values[-1] == 1.0
    for name in ("r_i_m", "v_i_m_s", "q_ib", "height_m"):
        np.testing.assert_array_equal(kept[name].values, every[name].values[picked])


def test_summary_final_state_is_the_end_of_the_run(tmp_path: Path) -> None:
    """Defect 8 through the command: decimation 100000 on a 1 s run."""
    scenario = tmp_path / "coarse.toml"
    text = builtin_text("paper").replace('name = "paper"', 'name = "coarse"')
    scenario.write_text(text.replace("decimation = 1", "decimation = 100000"), encoding="utf-8")
    folder = tmp_path / "out"
    process = strapdown("run", str(scenario), "-o", str(folder), "--duration-s", "1", "--quiet")
    assert process.returncode == 0, process.stderr
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert summary["final_state"]["t_s"] == 1.0
    assert summary["samples"] == 2


def test_a_divergence_exits_3_and_writes_the_samples_before_it(tmp_path: Path) -> None:
    """Defect 3: a numerical stop was 'internal error', exit 1, and nothing was kept. Thrown
    down at 50 km/s from the launch point, the body is below min_radius_m (about 110 km under
    the surface) after about 2.2 s; the run stops there with exit code 3."""
    scenario = tmp_path / "thrown.toml"
    text = builtin_text("paper").replace('name = "paper"', 'name = "thrown"')
    scenario.write_text(
        text.replace("velocity_l_m_s = [0.0, 0.0, 0.0]", "velocity_l_m_s = [0.0, -5.0e4, 0.0]"),
        encoding="utf-8",
    )
    folder = tmp_path / "out"
    process = strapdown(
        "run", str(scenario), "-o", str(folder), "--duration-s", "10", "--rate-hz", "100", "--quiet"
    )
    assert process.returncode == 3, process.stderr
    message = " ".join(process.stderr.split())
    assert message.startswith("stopped: ")
    assert "internal error" not in message
    assert "the run diverged at t = 2." in message
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert summary["status"] == "stopped"
    assert "diverged" in summary["stop_reason"]["message"]
    samples = summary["samples"]
    # 110 km below the surface at 50 km/s: about 2.2 s; the stopping sample is the first not kept.
    reason = summary["stop_reason"]
    assert reason["kind"] == "diverged"
    assert reason["sample"] == samples
    assert reason["time_s"] == pytest.approx(samples * 0.01)
    assert 2.1 < reason["time_s"] < 2.4
    assert f"The {samples} samples before the stop are written to {folder}" in message
    lines = (folder / "trajectory.csv").read_text(encoding="ascii").splitlines()
    assert len(lines) == samples + 1
    # 0.01 s steps from 0: the last row is the last sample before the stop, above the limit.
    last_t_s = float(lines[-1].split(",")[0])
    assert last_t_s == summary["final_state"]["t_s"] == pytest.approx((samples - 1) * 0.01)
    assert 2.0 < last_t_s < 2.5
    assert {p.name for p in folder.iterdir()} >= {"trajectory.mat", "trajectory.nc", "rates.png"}


def test_the_paper_scenario_states_its_usable_duration() -> None:
    assert "usable for about 148 s" in load_scenario("paper").description


def _paper_variant(tmp_path: Path, old: str, new: str) -> Path:
    text = builtin_text("paper")
    assert old in text
    path = tmp_path / "variant.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        (
            "spring_rate_n_m_rad = 2.8",
            "spring_rate_n_m_rad = 1e300",
            "instruments.G1.spring_rate_n_m_rad = 1e+300: outside 1e-12 to 1e+09 in magnitude",
        ),
        (
            "velocity_l_m_s = [0.0, 0.0, 0.0]",
            "velocity_l_m_s = [1e300, 0.0, 0.0]",
            "initial.velocity_l_m_s = [1e+300, 0.0, 0.0]: speed 1e+300 m/s, at most 100000 m/s",
        ),
        (
            "r_l_m = [0.0, 0.0, 0.0]",
            "r_l_m = [0.0, 0.0, 1e20]",
            "initial.r_l_m = [0.0, 0.0, 1e+20]: 1e+20 m from the launch point",
        ),
        (
            'name = "paper"',
            'name = ".hidden"',
            "name = '.hidden': String should match pattern",
        ),
    ],
)
def test_meaningless_parameters_are_refused_at_validation(
    tmp_path: Path, old: str, new: str, fragment: str
) -> None:
    """Defect 3: spring_rate_n_m_rad = 1e300 and velocity_l_m_s = [1e300, 0, 0] ran and stopped
    on 'the position is NaN m'; defect 9: a leading dot made a hidden default folder."""
    scenario = _paper_variant(tmp_path, old, new)
    assert_bad_input(strapdown("run", str(scenario), *SHORT_RUN, cwd=tmp_path), fragment)
    assert list(tmp_path.iterdir()) == [scenario]


def test_scenario_messages_do_not_leak_internals(tmp_path: Path) -> None:
    """Defect 9: pydantic's union tags (truth.kind.literal['static',…]) and whole tables."""
    truth = tmp_path / "truth.toml"
    truth.write_text(builtin_text("static").replace('kind = "static"', 'kind = "statik"'), "utf-8")
    process = strapdown("run", str(truth), *SHORT_RUN)
    assert_bad_input(
        process,
        "truth.kind = 'statik': Input should be 'static', 'coning', 'launch' or 'manoeuvre' or "
        "'waypoints' or 'replay'",
    )
    assert "literal[" not in process.stderr
    # No sample cap any more (issue 12): the kept output is checked against the memory.
    long_run = strapdown("run", "paper", "--duration-s", "1e6", "--quiet")
    assert_bad_input(
        long_run, "the run keeps 1000000001 output rows", "raise outputs.decimation or lower"
    )
    assert "{'duration_s'" not in long_run.stderr


def test_a_warning_is_one_line_without_source(tmp_path: Path) -> None:
    """Defect 9: the paper-printed warning showed a Python source line."""
    scenario = _paper_variant(
        tmp_path, 'gravity_model = "maccullagh"', 'gravity_model = "paper-printed"'
    )
    process = strapdown("run", str(scenario), "-o", str(tmp_path / "out"), *SHORT_RUN)
    assert process.returncode == 0, process.stderr
    assert process.stderr.splitlines() == [
        "warning: gravity model 'paper-printed' reproduces the paper's eq. (19), whose "
        "coefficients swap the moments B and C; use 'maccullagh' for the correct field"
    ]


def _started(target: Path, *options: str) -> subprocess.Popen[str]:
    """A run into ``target``, returned once it has claimed the folder (its lock file exists)."""
    run = subprocess.Popen(
        [*STRAPDOWN, "run", "paper", "-o", str(target), "--quiet", *options],
        stderr=subprocess.PIPE,
        text=True,
    )
    lock = target.parent / f".{target.name}.lock"
    deadline = time.monotonic() + 120
    while not lock.exists():
        assert run.poll() is None, run.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.02)
    return run


@pytest.mark.parametrize("delay_s", [0.3, 1.5])
@pytest.mark.parametrize("number", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_in_any_stage_acts_at_once_and_leaves_nothing(
    tmp_path: Path, number: int, delay_s: float
) -> None:
    """Defect 6: SIGTERM left a hidden .NAME.XXXX.partial folder; SIGINT waited for the whole
    navigation (up to 28 s). 140 s of the paper run take seconds: the signal arrives during the
    navigation or while the files and figures are written."""
    run = _started(tmp_path / "out", "--duration-s", "140")
    time.sleep(delay_s)
    assert run.poll() is None, "the run ended before the signal"
    sent = time.monotonic()
    run.send_signal(number)
    _, stderr = run.communicate(timeout=60)
    elapsed_s = time.monotonic() - sent
    assert run.returncode == 128 + number, stderr
    assert stderr.endswith(
        f"interrupted: {signal.Signals(number).name}; no output folder was written\n"
    )
    assert elapsed_s < 4.0
    assert list(tmp_path.iterdir()) == []


def _alive(pid: int) -> bool:
    try:  # /proc/PID/stat: "pid (name) state ..."; a zombie (Z) has ended
        state = Path(f"/proc/{pid}/stat").read_text(encoding="ascii").rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state not in {"Z", "X"}


CHILD_OF_A_KILLED_PARENT = """
import sys, time
from strapdown.cli import _Background
background = _Background(lambda: time.sleep(60))
print(background._process.pid, flush=True)
time.sleep(60)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_the_background_process_dies_with_its_parent() -> None:
    """Defect 6: after kill -9 of the command, its forked figure process went on drawing."""
    parent = subprocess.Popen(
        [sys.executable, "-c", CHILD_OF_A_KILLED_PARENT], stdout=subprocess.PIPE, text=True
    )
    assert parent.stdout is not None
    child = int(parent.stdout.readline())
    assert _alive(child)
    parent.kill()
    parent.wait(timeout=60)
    parent.stdout.close()  # the child may hold the pipe open: do not wait for its end
    killed = time.monotonic()
    while _alive(child) and time.monotonic() < killed + 2.0:
        time.sleep(0.01)
    assert not _alive(child)


def test_kill_9_debris_is_removed_by_the_next_run(tmp_path: Path) -> None:
    """Defect 6: kill -9 left a hidden partial folder (145 MB seen) that nothing removed."""
    target = tmp_path / "out"
    run = _started(target, "--duration-s", "140")
    time.sleep(0.3)
    run.kill()
    run.communicate(timeout=60)
    assert not target.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".partial")]
    again = strapdown("run", "paper", "-o", str(target), *SHORT_RUN)
    assert again.returncode == 0, again.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_flags_are_warned_about_with_count_and_first_time(tmp_path: Path) -> None:
    """Defect 7: saturated samples appeared only in summary.json. With A1's stop at 0.5 rad,
    φ_z = sin(0.6 t) is at its stop wherever |sin(0.6 t)| ≥ 0.5: counted here from the law, and
    widened by the `paper` level's stencil half-width, whose derivatives use those samples."""
    scenario = _paper_variant(tmp_path, "[instruments.A1]\n", "[instruments.A1]\nstop_rad = 0.5\n")
    t_s = np.arange(201) / 100.0
    reach = compensation.latency_samples("paper", 100.0)  # the centred stencil's half-width
    at_stop_law = np.abs(np.sin(0.6 * t_s)) >= 0.5
    at_stop = np.convolve(at_stop_law, np.ones(2 * reach + 1), mode="same") > 0
    process = strapdown(
        "run", str(scenario), "-o", str(tmp_path / "out"), "--duration-s", "2", "--rate-hz", "100"
    )
    assert process.returncode == 0, process.stderr
    assert (
        f"warning: {int(at_stop.sum())} samples flagged saturated, the first at "
        f"t = {t_s[at_stop][0]:g} s"
    ) in process.stderr
    assert "edge_window" not in process.stderr  # every run's stencil edges: not a warning


def test_flagged_spans_are_the_runs_of_flagged_samples() -> None:
    t_s = np.arange(8) * 0.5
    flags = np.array([32, 1, 1, 0, 16, 0, 0, 1], dtype=np.uint32)  # 32 = edge_window: not shaded
    assert outputs.flagged_spans(t_s, flags) == [(0.5, 1.0), (2.0, 2.0), (3.5, 3.5)]


def test_flagged_spans_are_shaded_on_the_figures(tmp_path: Path) -> None:
    """Defect 7: rates.png showed a spike with nothing marked."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    from strapdown import plots

    t_s = np.arange(11) * 0.1
    dataset = xr.Dataset(
        {"flags": ("time", np.array([0, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0], dtype=np.uint32))},
        coords={"t_s": ("time", t_s)},
    )
    panel = Figure().subplots()
    plots._shade_flagged(panel, dataset)
    (patch,) = panel.patches
    assert isinstance(patch, Rectangle)
    x_min, _, width, _ = patch.get_bbox().bounds
    assert x_min == pytest.approx(0.25)  # half a step either side of samples 3 to 5
    assert x_min + width == pytest.approx(0.55)


# --- per-instrument flags (defect 10, last bullet) -----------------------------------------

_STOP_TOLERANCE = 1e-4
"""The inversion's stop test, |angle| ≥ stop (1 − 1e-4) (``compensation::STOP_TOLERANCE``,
docs/model.md "Flags")."""


def _one_axis_ramp(axis: int, *, rate: bool) -> tuple[np.ndarray, ...]:
    """2 s at 1 kHz of a motion along one body axis only: the body rate about ``axis`` ramping
    0 → 12 rad/s (``rate``; a gyro's stop, 0.5 rad, is near C·0.5/(H cos 0.5) ≈ 6.7 rad/s), or
    the specific force along it ramping 0 → 300 m/s² (a pendulum's stop, 1.2 rad, is near
    k_Y·1.2/(m L cos 1.2) ≈ 143 m/s²)."""
    t_s = np.arange(2001) / 1000.0
    omega = np.zeros((t_s.size, 3))
    omega_dot = np.zeros((t_s.size, 3))
    w = np.zeros((t_s.size, 3))
    if rate:
        omega[:, axis] = 6.0 * t_s
        omega_dot[:, axis] = 6.0
    else:
        w[:, axis] = 150.0 * t_s
    return t_s, omega, omega_dot, w


@pytest.mark.parametrize(("axis", "rate"), [(0, True), (2, True), (1, False), (2, False)])
def test_only_the_driven_instrument_is_flagged_exactly_where_it_is_at_its_stop(
    axis: int, rate: bool
) -> None:
    """A motion along one body axis drives one instrument to its stop. The forward model flags
    that instrument's bit, and no other, on exactly the samples whose angle is at ±stop (found
    from the angles and the block's stops); the inversion flags it where the angle is within its
    tolerance of the stop, widened by the `paper` stencil's half-width, and on no other
    instrument. The kind bit SATURATED is the union of the instrument bits."""
    from strapdown.flags import INSTRUMENT_BITS, Flag, InstrumentFlag, split

    block = SensorBlock.paper()
    t_s, omega, omega_dot, w = _one_axis_ramp(axis, rate=rate)
    angles = sensors.deflection_angles(t_s, omega, omega_dot, w, block)
    read = np.column_stack([angles.beta_rad, angles.phi_rad])
    stops = np.array([g.stop_rad for g in block.gyros] + [a.stop_rad for a in block.accelerometers])
    # The paper's instruments by output axis (G1, G2, G3: Z, X, Y; A1, A2, A3: Z, X, Y).
    stops = stops[[1, 2, 0, 4, 5, 3]]
    bits = [
        InstrumentFlag.GYRO_X_SATURATED,
        InstrumentFlag.GYRO_Y_SATURATED,
        InstrumentFlag.GYRO_Z_SATURATED,
        InstrumentFlag.ACCEL_X_SATURATED,
        InstrumentFlag.ACCEL_Y_SATURATED,
        InstrumentFlag.ACCEL_Z_SATURATED,
    ]
    at_stop = np.abs(read) >= stops
    driven = np.flatnonzero(at_stop.any(axis=0))
    assert driven.size == 1  # one instrument only reaches its stop
    (element,) = driven
    assert (element < 3) == rate
    assert 100 < at_stop[:, element].sum() < 1900  # reached within the run, held to its end
    kinds, instrument = split(angles.flags)
    for k, bit in enumerate(bits):
        np.testing.assert_array_equal((instrument & bit) != 0, at_stop[:, element] & (k == element))
    assert int(np.bitwise_or.reduce(instrument)) == int(bits[element])
    np.testing.assert_array_equal((kinds & Flag.SATURATED) != 0, at_stop[:, element])
    assert not (kinds & INSTRUMENT_BITS).any()

    recovered = compensation.recover(t_s, angles.beta_rad, angles.phi_rad, block, "paper")
    reach = compensation.latency_samples("paper", 1000.0)
    near = np.abs(read[:, element]) >= stops[element] * (1.0 - _STOP_TOLERANCE)
    widened = np.convolve(near, np.ones(2 * reach + 1), mode="same") > 0
    kinds, instrument = split(recovered.flags)
    np.testing.assert_array_equal((instrument & bits[element]) != 0, widened)
    assert int(np.bitwise_or.reduce(instrument)) == int(bits[element])
    np.testing.assert_array_equal((kinds & Flag.SATURATED) != 0, widened)


def test_a_stuck_pendulum_is_named_by_its_own_bit() -> None:
    """Dry friction in the φ_Y pendulum only (A3): the forward model's stuck state is held
    exactly, so the stuck samples are those whose φ_Y does not move; only ACCEL_Y_STUCK is set,
    on exactly the FRICTION_BAND samples."""
    from strapdown.flags import Flag, InstrumentFlag, split

    paper = SensorBlock.paper()
    a1, a2, a3 = paper.accelerometers
    block = SensorBlock(paper.gyros, (a1, a2, dataclasses.replace(a3, friction_n_m=2e-5)))
    t_s = np.arange(2001) / 1000.0
    w = np.zeros((t_s.size, 3))
    w[:, :] = 0.5 * np.sin(2.0 * np.pi * t_s)[:, None]  # reversals: stick, slip, stick
    zeros = np.zeros_like(w)
    angles = sensors.deflection_angles(t_s, zeros, zeros, w, block)
    kinds, instrument = split(angles.flags)
    stuck = (kinds & Flag.FRICTION_BAND) != 0
    assert 10 < stuck.sum() < t_s.size - 10
    np.testing.assert_array_equal((instrument & InstrumentFlag.ACCEL_Y_STUCK) != 0, stuck)
    assert int(np.bitwise_or.reduce(instrument)) == int(InstrumentFlag.ACCEL_Y_STUCK)
    # Held: φ_Y equal to the previous sample's wherever the next sample is stuck as well.
    held = stuck[1:] & stuck[:-1]
    assert np.all(np.diff(angles.phi_rad[:, 1])[held] == 0.0)
    assert np.all(np.diff(angles.phi_rad[:, 1])[~stuck[1:] & ~stuck[:-1]] != 0.0)


def test_instrument_flags_are_in_every_output_and_warned_about(tmp_path: Path) -> None:
    """With A1's stop at 0.5 rad, φ_z = sin(0.6 t) is at its stop wherever |sin(0.6 t)| ≥ 0.5
    (counted from the law, widened by the stencil half-width): the console names the
    accelerometer, summary.json counts it in flagged_instruments, and the CSV, MAT and NetCDF
    files carry the same instrument_flags column, with ACCEL_Z_SATURATED only."""
    from scipy.io import loadmat

    from strapdown.flags import InstrumentFlag

    scenario = _paper_variant(tmp_path, "[instruments.A1]\n", "[instruments.A1]\nstop_rad = 0.5\n")
    t_s = np.arange(201) / 100.0
    reach = compensation.latency_samples("paper", 100.0)
    at_stop_law = np.abs(np.sin(0.6 * t_s)) >= 0.5
    at_stop = np.convolve(at_stop_law, np.ones(2 * reach + 1), mode="same") > 0
    folder = tmp_path / "out"
    process = strapdown(
        "run", str(scenario), "-o", str(folder), "--duration-s", "2", "--rate-hz", "100"
    )
    assert process.returncode == 0, process.stderr
    assert (
        f"warning: accel z saturated: {int(at_stop.sum())} samples, the first at "
        f"t = {t_s[at_stop][0]:g} s"
    ) in " ".join(process.stderr.split())
    assert "gyro" not in process.stderr
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert summary["flagged_instruments"] == {"accel_z_saturated": int(at_stop.sum())}
    expected = np.where(at_stop, int(InstrumentFlag.ACCEL_Z_SATURATED), 0)
    lines = (folder / "trajectory.csv").read_text(encoding="ascii").splitlines()
    header = lines[0].split(",")
    assert header[-2:] == ["flags", "instrument_flags"]
    csv_bits = [int(line.rsplit(",", 1)[1]) for line in lines[1:]]
    assert csv_bits == expected.tolist()
    np.testing.assert_array_equal(
        loadmat(folder / "trajectory.mat")["instrument_flags"][:, 0], expected
    )
    with xr.open_dataset(folder / "trajectory.nc", engine="h5netcdf") as netcdf:
        np.testing.assert_array_equal(netcdf["instrument_flags"].values, expected)


# --- long runs: aiding in scenarios, --decimation (issue 12, "Memory target") ---------------


def test_the_static_scenario_holds_its_known_height() -> None:
    """A block at rest on a bench is at a known height: the built-in static scenario aids its
    vertical channel with it (unaided it diverges with τ ≈ 570 s and a 10 h run stops at 4.9 h);
    the other built-ins leave the navigation unaided."""
    plan = simulation.plan(load_scenario("static"))
    assert plan.navigation.vertical_aiding == sd.VerticalAiding(source="known-height")
    for name in ("paper", "coning", "launch", "manoeuvre"):
        assert simulation.plan(load_scenario(name)).navigation.vertical_aiding is None


def test_scenario_aiding_holds_the_given_height_with_the_loop_response(tmp_path: Path) -> None:
    """``[aiding]`` in a run scenario reaches the navigation: a reference d = 10 m above the
    start is approached as the loop's step response, δ/d = 1 − e^{−t/τ}(1 − 2t/τ + (1/τ² −
    2g/r) t²/2) (docs/increments.md), here τ = 5 s over 40 s at 100 Hz."""
    unaided = load_scenario("static").model_dump(by_alias=True)
    unaided["aiding"] = {"vertical": "off"}
    unaided["sampling"] = {"duration_s": 0.1, "rate_hz": 100.0}
    start = simulation.simulate(Scenario.model_validate(unaided))
    h0_m = float(start["height_m"][0])
    aided = dict(unaided)
    aided["aiding"] = {"vertical": "known-height", "height_m": h0_m + 10.0, "time_constant_s": 5.0}
    aided["sampling"] = {"duration_s": 40.0, "rate_hz": 100.0}
    result = simulation.simulate(Scenario.model_validate(aided))
    t_s = result["t_s"].values
    tau_s, gradient = 5.0, 2.0 * 9.81 / 6.37e6
    response = 1.0 - np.exp(-t_s / tau_s) * (
        1.0 - 2.0 * t_s / tau_s + (1.0 / tau_s**2 - gradient) * t_s**2 / 2.0
    )
    np.testing.assert_allclose(result["height_m"].values - h0_m, 10.0 * response, atol=2e-2)
    assert result.attrs["vertical_aiding"] == "known-height"


@pytest.mark.parametrize(
    ("aiding", "fragment"),
    [
        (
            '[aiding]\nvertical = "barometric"\nheight_column = "h"\n',
            "aiding.vertical = 'barometric' reads a height column of a recorded log",
        ),
        ('[aiding]\nvertical = "gps"\n', "aiding.vertical"),
        ('[aiding]\nvertical = "known-height"\ntime_constant_s = 0.0\n', "time_constant_s"),
        ('[aiding]\nvertical = "off"\nheight_m = 3.0\n', "height_m is the known height"),
    ],
)
def test_bad_scenario_aiding_is_refused_naming_the_key(
    tmp_path: Path, aiding: str, fragment: str
) -> None:
    scenario = _paper_variant(tmp_path, "[outputs]\n", f"{aiding}\n[outputs]\n")
    assert_bad_input(strapdown("run", str(scenario), *SHORT_RUN, cwd=tmp_path), fragment)


def test_decimation_is_set_from_the_command_line(tmp_path: Path) -> None:
    """``--decimation 7`` on 1 s at 100 Hz keeps samples 0, 7, …, 98 and the final one."""
    folder = tmp_path / "out"
    process = strapdown(
        "run", "static", "-o", str(folder), "--duration-s", "1", "--rate-hz", "100",
        "--decimation", "7", "--quiet",
    )  # fmt: skip
    assert process.returncode == 0, process.stderr
    lines = (folder / "trajectory.csv").read_text(encoding="ascii").splitlines()[1:]
    kept_t_s = [float(line.split(",", 1)[0]) for line in lines]
    assert kept_t_s == [k / 100.0 for k in [*range(0, 101, 7), 100]]
    bad = strapdown("run", "static", "-o", str(tmp_path / "bad"), "--decimation", "0", "--quiet")
    assert_bad_input(bad, "outputs.decimation")


# --- calibration plans: the size check instead of a cap (issue 12, "No sample cap") ---------

_PLAN = """name = "long"
rate_hz = 1000.0
[[segments]]
kind = "static"
duration_s = {duration_s}
mount_euler_deg = [0.0, 0.0, 0.0]
"""


def test_a_plan_larger_than_memory_is_refused_naming_the_keys(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The former fixed cap (20 M samples) is replaced by the run's check: 25 M samples pass
    where the memory allows them, and are refused naming the keys where it does not."""
    from strapdown import _resources
    from strapdown.calibration.plan import PLAN_SAMPLE_MEMORY_BYTES, PlanError, parse_plan

    text = _PLAN.format(duration_s=25_000.0)
    monkeypatch.setattr(_resources, "available_memory_bytes", lambda: 10**14)
    assert parse_plan(text).sample_count == 25_000_001
    monkeypatch.setattr(_resources, "available_memory_bytes", lambda: 10**9)
    with pytest.raises(PlanError) as caught:
        parse_plan(text)
    message = str(caught.value)
    assert "the segments give 25000001 samples at rate_hz = 1000.0" in message
    assert f"about {25_000_001 * PLAN_SAMPLE_MEMORY_BYTES / 1e9:.3g} GB in memory" in message
    assert "1 GB are available; shorten segments[*].duration_s or lower rate_hz" in message


def test_a_plan_larger_than_the_free_disk_is_refused(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import shutil

    plan_file = tmp_path / "long.toml"
    plan_file.write_text(_PLAN.format(duration_s=10.0), encoding="utf-8")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: type("U", (), {"free": 1000}))
    from strapdown.calibration.plan import PlanError, load_plan

    with pytest.raises(PlanError, match=r"GB free; shorten segments\[\*\]\.duration_s"):
        load_plan(plan_file).check_resources(tmp_path / "out")


def test_the_report_lists_the_flagged_instruments(tmp_path: Path) -> None:
    """report.html names the instrument that summary.json counts in flagged_instruments."""
    scenario = _paper_variant(tmp_path, "[instruments.A1]\n", "[instruments.A1]\nstop_rad = 0.5\n")
    folder = tmp_path / "out"
    process = strapdown(
        "run", str(scenario), "-o", str(folder), "--duration-s", "2", *SHORT_RUN[2:]
    )
    assert process.returncode == 0, process.stderr
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    (count,) = summary["flagged_instruments"].values()
    html = (folder / "report.html").read_text(encoding="utf-8")
    assert f"Samples per instrument: accel_z_saturated: {count}." in html

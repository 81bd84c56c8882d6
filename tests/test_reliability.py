"""Issue 12 fault tests of the ``strapdown`` command, run in subprocesses: concurrent runs into
one folder (defect 2) and OS errors on the output path (defect 4: a name too long, a folder not
allowed, a file over the size limit) give one line naming the path, exit code 2 for a bad path
given by the user and 1 for a failing environment, and leave nothing half-written."""

from __future__ import annotations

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
from strapdown import compensation, outputs
from strapdown.errors import InvalidInputError
from strapdown.scenario import builtin_text, load_scenario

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

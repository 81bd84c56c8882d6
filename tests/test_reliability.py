"""Issue 12 fault tests of the ``strapdown`` command, run in subprocesses: concurrent runs into
one folder (defect 2) and OS errors on the output path (defect 4: a name too long, a folder not
allowed, a file over the size limit) give one line naming the path, exit code 2 for a bad path
given by the user and 1 for a failing environment, and leave nothing half-written."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest
from test_cli import assert_bad_input, strapdown

from strapdown import outputs
from strapdown.errors import InvalidInputError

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

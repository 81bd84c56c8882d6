"""The ``strapdown`` command as a user runs it: in a subprocess, reading its exit code."""

from __future__ import annotations

import subprocess
import sys

import strapdown


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "strapdown", *args], capture_output=True, text=True, check=False
    )


def test_help_and_version() -> None:
    help_run = run("--help")
    assert help_run.returncode == 0
    assert "Usage" in help_run.stdout
    version_run = run("--version")
    assert version_run.returncode == 0
    assert version_run.stdout.strip() == f"strapdown {strapdown.__version__}"


def test_ellipsoids_lists_the_presets() -> None:
    result = run("ellipsoids")
    assert result.returncode == 0
    for name in ("krasovsky_triaxial", "krasovsky_1940", "wgs84"):
        assert name in result.stdout.replace("…", "") or name[:10] in result.stdout


def test_unknown_command_is_a_usage_error() -> None:
    result = run("fly-to-the-moon")
    assert result.returncode == 2

"""The built wheel checked as a user gets it (``make wheel-check``, issue 11 item 10): the abi3
wheel that ``pip wheel .`` wrote through the project's build backend (maturin, after the C library
of ``crates/strapdown-ffi``) is installed into a fresh venv, with every folder
holding ``cargo``, ``rustc`` or ``maturin`` taken off ``PATH`` and only binary packages allowed
(so nothing can be compiled), and ``strapdown run paper`` is run from outside the source tree.

Checked: the wheel's tag is ``cp311-abi3`` (one wheel for every CPython from 3.11 on); it carries
both license files, ``License-Expression: MIT OR Apache-2.0`` and the FMU binary
``strapdown/_fmu/libstrapdown.so``; ``strapdown export-fmu`` works from it; the installed package
is the venv's, not the source tree's; the run exits 0 and writes the trajectory (60 s at 1 kHz,
every sample); its final state has the same digits as the same run of the build that ``make test``
tested (``sys.executable``), so the wheel holds the code that was tested.

Usage: ``python tests/wheel_check.py WHEEL_FOLDER`` (the folder holds exactly one wheel).
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TOOLCHAIN = ("cargo", "rustc", "maturin")
EXPECTED_TAG = "cp311-abi3"
LICENSE_FILES = ("LICENSE-MIT", "LICENSE-APACHE")
FMU_BINARY = "strapdown/_fmu/libstrapdown.so"
"""The C library that ``strapdown export-fmu`` packs into an FMU (issue 16)."""
PAPER_SAMPLES = 60 * 1000 + 1
"""``strapdown run paper`` writes 60 s at 1 kHz, both ends included (``paper.toml``)."""


def _fail(message: str) -> None:
    print(f"wheel-check: {message}", file=sys.stderr)
    raise SystemExit(1)


def _version() -> str:
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text(encoding="utf-8"))
    return str(cargo["workspace"]["package"]["version"])


def _the_wheel(folder: Path) -> Path:
    wheels = sorted(folder.glob("*.whl"))
    if len(wheels) != 1:
        _fail(f"{folder} should hold one wheel, it holds {[w.name for w in wheels]}")
    wheel = wheels[0]
    name, version, python_tag, abi_tag, _platform = wheel.stem.split("-")
    if (name, version) != ("strapdown", _version()):
        _fail(f"{wheel.name}: expected strapdown {_version()}")
    if f"{python_tag}-{abi_tag}" != EXPECTED_TAG:
        _fail(f"{wheel.name}: tag {python_tag}-{abi_tag}, expected {EXPECTED_TAG}")
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        metadata = archive.read(f"strapdown-{version}.dist-info/METADATA").decode("utf-8")
    for license_file in LICENSE_FILES:
        if f"strapdown-{version}.dist-info/licenses/{license_file}" not in names:
            _fail(f"{wheel.name} lacks {license_file}")
    if FMU_BINARY not in names:
        _fail(f"{wheel.name} lacks {FMU_BINARY}, the binary of export-fmu's FMUs")
    if "License-Expression: MIT OR Apache-2.0" not in metadata.splitlines():
        _fail(f"{wheel.name}: METADATA lacks License-Expression: MIT OR Apache-2.0")
    return wheel


def _without_toolchain(venv: Path) -> dict[str, str]:
    """The environment with the venv first on ``PATH`` and no folder that has a Rust tool."""
    kept = [
        folder
        for folder in os.environ.get("PATH", "").split(os.pathsep)
        if folder and not any(shutil.which(tool, path=folder) for tool in TOOLCHAIN)
    ]
    path = os.pathsep.join([str(venv / "bin"), *kept])
    for tool in TOOLCHAIN:
        if shutil.which(tool, path=path) is not None:
            _fail(f"{tool} is still on the stripped PATH {path}")
    environment = {
        key: value
        for key, value in os.environ.items()
        if not key.startswith(("CARGO", "RUSTUP", "VIRTUAL_ENV", "PYTHON"))
    }
    environment["PATH"] = path
    return environment


def _run(command: list[str], environment: dict[str, str], cwd: Path) -> str:
    print("wheel-check: $", " ".join(command), flush=True)
    done = subprocess.run(
        command, env=environment, cwd=cwd, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        _fail(f"{command[0]} exited {done.returncode}\n{done.stdout}\n{done.stderr}")
    return done.stdout


def main(folder: Path) -> None:
    wheel = _the_wheel(folder.resolve())
    with tempfile.TemporaryDirectory(prefix="strapdown-wheel-check-") as scratch:
        place = Path(scratch)
        venv = place / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        environment = _without_toolchain(venv)
        python = str(venv / "bin" / "python")
        _run(
            [python, "-m", "pip", "install", "--quiet", "--only-binary", ":all:", str(wheel)],
            environment,
            place,
        )
        where = _run(
            [python, "-c", "import strapdown; print(strapdown.__file__)"], environment, place
        )
        if not Path(where.strip()).is_relative_to(venv):
            _fail(f"strapdown was imported from {where.strip()}, not from the fresh venv")
        out = place / "run"
        strapdown = str(venv / "bin" / "strapdown")
        _run([strapdown, "run", "paper", "-o", str(out), "--quiet"], environment, place)
        with (out / "trajectory.csv").open(encoding="utf-8", newline="") as handle:
            samples = sum(1 for _ in csv.DictReader(handle))
        if samples != PAPER_SAMPLES:
            _fail(f"trajectory.csv has {samples} samples, expected {PAPER_SAMPLES}")
        fmu = place / "navigation.fmu"
        _run([strapdown, "export-fmu", "-o", str(fmu)], environment, place)
        with zipfile.ZipFile(fmu) as archive:
            if "modelDescription.xml" not in archive.namelist():
                _fail(f"{fmu.name} from the wheel lacks modelDescription.xml")
        final = json.loads((out / "summary.json").read_text(encoding="utf-8"))["final_state"]
        tested = place / "tested"
        _run(
            [sys.executable, "-m", "strapdown", "run", "paper", "-o", str(tested), "--quiet"],
            dict(os.environ),
            place,
        )
        reference = json.loads((tested / "summary.json").read_text(encoding="utf-8"))
        if final != reference["final_state"]:
            _fail(
                f"the wheel's final state {final} differs from the tested build's "
                f"{reference['final_state']} ({sys.executable})"
            )
        print(
            f"wheel-check: {wheel.name} installed without a Rust toolchain; "
            f"`strapdown run paper` wrote {samples} samples and ended at r_i_m = "
            f"{final['r_i_m']}, the same digits as the tested build",
            flush=True,
        )


if __name__ == "__main__":
    if len(sys.argv) != 2:
        _fail("usage: python tests/wheel_check.py WHEEL_FOLDER")
    main(Path(sys.argv[1]))

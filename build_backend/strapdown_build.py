"""PEP 517 build backend of ``strapdown``: maturin, after building the C library of
``crates/strapdown-ffi`` (issue 16) into the package.

``strapdown export-fmu`` packs that library into the FMUs as their binary, so it must be inside
the installed package. Maturin builds only the extension module's crate; this wrapper builds
``libstrapdown`` with the same cargo first and copies it to ``python/strapdown/_fmu/``, which
maturin then puts into the wheel as package data. A wheel built so needs no Rust toolchain
where it is installed. Every other hook is maturin's own.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import maturin
from maturin import (  # noqa: F401 (re-exported PEP 517 hooks)
    build_sdist,
    get_requires_for_build_editable,
    get_requires_for_build_sdist,
    get_requires_for_build_wheel,
    prepare_metadata_for_build_editable,
    prepare_metadata_for_build_wheel,
)

ROOT = Path(__file__).resolve().parent.parent
LIBRARY_NAMES = {
    "linux": "libstrapdown.so",
    "darwin": "libstrapdown.dylib",
    "win32": "strapdown.dll",
}


def build_ffi_library() -> Path:
    """Builds ``libstrapdown`` (release) and copies it into ``python/strapdown/_fmu``."""
    subprocess.run(
        ["cargo", "build", "--release", "-p", "strapdown-ffi", "--lib"],
        cwd=ROOT,
        check=True,
        stdout=sys.stderr,
    )
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    name = LIBRARY_NAMES.get(sys.platform, "libstrapdown.so")
    destination = ROOT / "python" / "strapdown" / "_fmu" / name
    shutil.copyfile(target / "release" / name, destination)
    return destination


def build_wheel(
    wheel_directory: str,
    config_settings: dict[str, Any] | None = None,
    metadata_directory: str | None = None,
) -> str:
    build_ffi_library()
    return str(maturin.build_wheel(wheel_directory, config_settings, metadata_directory))


def build_editable(
    wheel_directory: str,
    config_settings: dict[str, Any] | None = None,
    metadata_directory: str | None = None,
) -> str:
    build_ffi_library()
    return str(maturin.build_editable(wheel_directory, config_settings, metadata_directory))

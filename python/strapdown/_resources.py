"""Whether a job's expected output fits: its size in memory against the memory available, and
its files against the free space of the output folder's file system (issue 12, "No sample
cap"). Shared by ``strapdown run`` (:func:`strapdown.pipeline.check_resources`), the MATLAB v5
log reader (:mod:`strapdown.logs`) and the bench calibration's plans
(:mod:`strapdown.calibration.plan`), so each refuses a job that cannot fit with the same rule,
before it starts, instead of a fixed cap on the samples."""

from __future__ import annotations

import shutil
from pathlib import Path

from strapdown.errors import InvalidInputError

__all__ = ["available_memory_bytes", "check_expected_size"]


def available_memory_bytes() -> int | None:
    """MemAvailable of ``/proc/meminfo`` (Linux), else None (the memory check is skipped)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def check_expected_size(
    what: str,
    memory_bytes: int,
    disk_bytes: int,
    folder: Path | None,
    remedy: str,
    *,
    error: type[Exception] = InvalidInputError,
) -> None:
    """Raises ``error`` when ``what`` (e.g. "the run keeps 36000001 output rows") needs more than
    the memory available (``memory_bytes``) or, with a ``folder``, more than the free space of
    its file system (``disk_bytes``); ``remedy`` names the keys that set the size."""
    available = available_memory_bytes()
    if available is not None and memory_bytes > available:
        raise error(
            f"{what}, about {memory_bytes / 1e9:.3g} GB in memory, but {available / 1e9:.3g} GB "
            f"are available; {remedy}"
        )
    if folder is None:
        return
    try:
        probe = Path(folder).absolute()
        while not probe.exists() and probe != probe.parent:
            probe = probe.parent
        free = shutil.disk_usage(probe).free
    except OSError:
        return  # a path that cannot be used: the output folder's own check names it
    if disk_bytes > free:
        raise error(
            f"{what}, whose files need about {disk_bytes / 1e9:.3g} GB, but {str(probe)!r} has "
            f"{free / 1e9:.3g} GB free; {remedy}"
        )

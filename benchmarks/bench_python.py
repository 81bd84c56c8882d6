"""Whole-array timings of the Python API, for docs/benchmarks.md.

Run: ``python benchmarks/bench_python.py`` (after ``pip install .``). Prints the best of several
repeats for each case; the machine is shared, so the best time is the one that measures the code.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable

import numpy as np

from strapdown import earth


def best_of(function: Callable[[], object], repeats: int = 7) -> float:
    """Best wall time of ``repeats`` calls, seconds."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    rng = np.random.default_rng(20101)
    n = 1_000_000
    direction = rng.normal(size=(n, 3))
    r_p_m = direction / np.linalg.norm(direction, axis=1, keepdims=True) * 6.4e6
    cases: dict[str, Callable[[], object]] = {
        "earth.gravity maccullagh, 1e6 points": lambda: earth.gravity(r_p_m),
        "earth.gravity j2, 1e6 points": lambda: earth.gravity(r_p_m, model="j2"),
        "earth.planetocentric, 1e6 points": lambda: earth.planetocentric(r_p_m),
        "earth.geodetic wgs84, 1e6 points": lambda: earth.geodetic(r_p_m),
    }
    print(f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    for name, case in cases.items():
        print(f"{name}: {best_of(case) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()

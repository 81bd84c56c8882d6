"""Whole-run timings of strapdown.navigate and strapdown.navigate_batch, for
docs/benchmarks/navigation.md.

Run: ``python benchmarks/bench_navigation.py`` (after ``pip install .``). Prints the best of
several repeats; the machine is shared, so the best time is the one that measures the code.
Batch scaling runs the same batch in child processes with ``RAYON_NUM_THREADS`` = 1 and 2 (the
rayon pool reads it once per process).
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from collections.abc import Callable

import numpy as np
from bench_python import best_of

import strapdown as sd
from strapdown import earth

SITE = earth.LaunchSite.from_degrees(50.0, 36.25)


def still_run(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """n samples at 1 kHz of a vehicle at rest on the non-rotating Earth, with a small wobble."""
    frame = earth.launch_frame(SITE)
    t = np.arange(n) * 1e-3
    omega = np.stack([1e-3 * np.sin(t), 2e-3 * np.cos(t), 1e-3 * np.sin(0.5 * t)], axis=1)
    w = np.tile(-frame.m_lp.T @ earth.gravity(frame.r_o_p_m), (n, 1))
    return t, omega, w


def batch_seconds() -> float:
    runs = [still_run(200_000) for _ in range(8)]
    return best_of(lambda: sd.navigate_batch(runs, sd.NavigationConfig(decimation=1000)), repeats=3)


def main() -> None:
    if "--batch-child" in sys.argv:
        print(batch_seconds())
        return
    n = 3_600_000
    t, omega, w = still_run(n)
    print(f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    cases: dict[str, Callable[[], object]] = {
        "navigate, 1 h at 1 kHz, decimation 1000": lambda: sd.navigate(
            t, omega, w, sd.NavigationConfig(decimation=1000)
        ),
        "navigate, 1 h at 1 kHz, Earth rotation, decimation 1000": lambda: sd.navigate(
            t, omega, w, sd.NavigationConfig(decimation=1000, earth_rotation=True)
        ),
        "navigate, 1 h at 1 kHz, every sample out": lambda: sd.navigate(t, omega, w),
    }
    for name, case in cases.items():
        seconds = best_of(case, repeats=3)
        print(f"{name}: {seconds * 1e3:.1f} ms ({seconds / n * 1e9:.0f} ns/sample)")
    samples = 8 * 200_000
    timings = {}
    for threads in (1, 2):
        env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
        result = subprocess.run(
            [sys.executable, __file__, "--batch-child"],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        timings[threads] = float(result.stdout.strip())
        print(
            f"navigate_batch, 8 runs x 2e5 samples, {threads} thread(s): "
            f"{timings[threads] * 1e3:.1f} ms ({timings[threads] / samples * 1e9:.0f} ns/sample)"
        )
    print(f"batch speed-up on 2 threads: {timings[1] / timings[2]:.2f}x")


if __name__ == "__main__":
    main()

"""Wall time of sampling truth trajectories through the Python API (strapdown.truth.sample, which
includes building the xarray Dataset and the planetocentric coordinates) and of applying
pick-off errors. Run: ``python benchmarks/bench_truth.py``."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from strapdown import instruments, truth


def best_of(repeats: int, work: Callable[[], object]) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    cases = [
        ("launch", np.linspace(0.0, 120.0, 120_001)),
        ("manoeuvre", np.linspace(0.0, 600.0, 600_001)),
    ]
    for kind, t_s in cases:
        seconds = best_of(
            3, lambda kind=kind, t_s=t_s: truth.sample(kind, t_s, earth_rotation=True)
        )
        print(
            f"truth.sample({kind!r}), {t_s.size} samples (1 kHz): {seconds * 1e3:.1f} ms "
            f"({seconds / t_s.size * 1e9:.0f} ns/sample)"
        )
    angles = np.zeros((600_001, 3))
    errors = {
        name: instruments.PickoffErrors(noise_std_rad=1e-5, bias_rad=1e-6, quantization_rad=1e-6)
        for name in instruments.INSTRUMENTS
    }
    seconds = best_of(3, lambda: instruments.apply_pickoff_errors(angles, angles, errors, seed=1))
    print(f"apply_pickoff_errors, all 6 instruments, 600001 samples: {seconds * 1e3:.1f} ms")


if __name__ == "__main__":
    main()

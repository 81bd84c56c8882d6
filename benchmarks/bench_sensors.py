"""Timing of the sensor block from Python: ``strapdown.compensation.recover`` on 10^6 samples of
the paper's Table 2 angle laws (1 kHz) at each level (the issue's target: under 0.3 s), and the
forward model ``strapdown.sensors.deflection_angles`` on 10^5 samples.

Run: ``python benchmarks/bench_sensors.py`` (best of ``--repeat`` runs, default 5).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from strapdown.compensation import LEVELS, paper_table2_angles, recover
from strapdown.sensors import SensorBlock, deflection_angles


def best_of(repeat: int, work: Callable[[], object]) -> float:
    """The shortest wall-clock time (s) of ``repeat`` runs of ``work``."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--samples", type=int, default=1_000_000)
    args = parser.parse_args()
    block = SensorBlock.paper()
    t_s = np.arange(args.samples) / 1000.0
    beta, phi = paper_table2_angles(t_s)
    print(f"recover, {args.samples} samples at 1 kHz (best of {args.repeat}):")
    for level in LEVELS:
        elapsed = best_of(args.repeat, lambda level=level: recover(t_s, beta, phi, block, level))
        print(f"  {level:<6} {elapsed:8.3f} s  {elapsed / args.samples * 1e9:7.1f} ns/sample")
    n = 100_000
    t = np.arange(n) / 1000.0
    omega = np.column_stack([0.3 * np.sin(0.8 * t), 0.2 * np.cos(1.1 * t), 0.1 + 0 * t])
    omega_dot = np.column_stack([0.24 * np.cos(0.8 * t), -0.22 * np.sin(1.1 * t), 0 * t])
    w = np.column_stack([9.8 + np.sin(3 * t), np.cos(2 * t), -1.0 + 0 * t])
    print(f"deflection_angles, {n} samples at 1 kHz, sub-steps <= 50 us (best of {args.repeat}):")
    for physics in LEVELS:
        elapsed = best_of(
            args.repeat,
            lambda physics=physics: deflection_angles(
                t, omega, omega_dot, w, block, physics=physics
            ),
        )
        print(f"  {physics:<6} {elapsed:8.3f} s  {elapsed / n * 1e9:9.1f} ns/sample")


if __name__ == "__main__":
    main()

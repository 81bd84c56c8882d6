"""Calibration benchmarks (issue 15).

``--speed`` (default): the built-in ``bench`` plan stretched to 30 minutes at 1 kHz (its 16
segments 112.5 s each, 1.8 million samples per instrument): the bench's recordings are simulated
(full physics, 5e-5 s sub-steps; not timed as calibration) and then the calibration from them is
timed; the target is under 60 s.

``--coverage N``: N seeds of the short plan of the tests (100 Hz, 1 s segments): the χ² test of
the stated covariance (sum of the Mahalanobis distances of the errors of the fitted parameters
against χ² with 51 N degrees of freedom: ratios, biases, misalignments, Q_co/(mL)), the mean and
σ of the normalised errors (also per kind of parameter), and per parameter the Monte Carlo
scatter against the plan check's Fisher σ (target: within 20 %).

``--value``: navigate ``launch`` at level ``full`` (120 s, 1 kHz) with the instruments of the
plan's true block and the navigation computer's block nominal, calibrated (from the short plan,
seed 0) or true: the final and largest errors against the truth.

Run: ``python benchmarks/bench_calibration.py [--speed] [--coverage 200] [--value]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
from importlib import resources

import numpy as np
from scipy import stats

from strapdown.calibration import estimation, plan, simulate


def bench_plan(rate_hz: float, segment_s: float) -> plan.Plan:
    path = resources.files("strapdown.calibration").joinpath("plans/bench.toml")
    full = plan.parse_plan(path.read_text(encoding="utf-8"), "bench")
    segments = [s.model_copy(update={"duration_s": segment_s}) for s in full.segments]
    return full.model_copy(update={"rate_hz": rate_hz, "segments": segments})


def truth(bench: plan.Plan) -> np.ndarray:
    assert bench.true is not None
    return simulate.true_parameters(bench)


def _group(key: str) -> str:
    """The kind of a parameter key: ratio, bias, misalignment or friction."""
    for group in ("bias", "misalignment", "friction"):
        if key.startswith(group):
            return group
    return "ratio"


def speed() -> None:
    bench = bench_plan(1000.0, 1800.0 / 16)
    start = time.perf_counter()
    recordings = simulate.simulate_plan(bench)
    simulated_s = time.perf_counter() - start
    samples = sum(r.t_s.shape[0] for r in recordings)
    load_before = os.getloadavg()[0]
    # The reference, in the same run: one forward run of the nominal block over the whole plan
    # with the fit's sub-steps, on one thread (what one Gauss-Newton evaluation costs).
    motions = simulate.plan_motions(bench)
    steps = estimation.segment_steps_s(bench, simulate.block_of(bench.nominal))
    start, cpu_start = time.perf_counter(), time.process_time()
    for motion, step in zip(motions, steps, strict=True):
        simulate.forward_angles([motion], simulate.block_of(bench.nominal), step)
    reference_s = time.perf_counter() - start
    reference_cpu_s = time.process_time() - cpu_start
    start, cpu_start = time.perf_counter(), time.process_time()
    calibration = estimation.estimate(bench, recordings)
    elapsed_s = time.perf_counter() - start
    cpu_s = time.process_time() - cpu_start
    load_after = os.getloadavg()[0]
    z = (calibration.estimate - truth(bench)) / calibration.sigma
    machine = platform.processor() or platform.machine()
    print(
        f"30-minute plan at 1 kHz ({samples} samples per instrument; {machine}, "
        f"{os.cpu_count()} cores, load average {load_before:.1f} -> {load_after:.1f}):\n"
        f"  bench simulation {simulated_s:.1f} s (not part of the target)\n"
        f"  reference: one full-length forward run (fit sub-steps, no static shortcut) "
        f"{reference_s:.2f} s wall, {reference_cpu_s:.2f} s CPU\n"
        f"  calibration {elapsed_s:.1f} s wall, {cpu_s:.1f} s CPU (two threads), "
        f"{calibration.forward_runs} forward runs; "
        f"{elapsed_s / reference_s:.1f} x the reference's wall, "
        f"{cpu_s / reference_cpu_s:.1f} x its CPU "
        f"(target < 60 s wall: {'met' if elapsed_s < 60 else 'NOT met'})\n"
        f"  largest |estimate - truth| / sigma = {np.max(np.abs(z)):.2f}; warnings: "
        f"{calibration.warnings or 'none'}"
    )


def coverage(seeds: int) -> None:
    """The coverage over ``seeds`` seeds; a running summary every 25 seeds (flushed), so a run
    cut short still reports the seeds it finished."""
    bench = bench_plan(100.0, 1.0)
    true = truth(bench)
    check = estimation.check_plan(bench)
    run = simulate.ideal_run(bench)
    errors, distances, normalised = [], [], []
    start = time.perf_counter()
    held = 0
    for seed in range(seeds):
        calibration = estimation.estimate(bench, simulate.read_with_errors(bench, run, seed))
        free = calibration.free
        held += int((~free).sum())
        error = calibration.estimate - true
        covariance = calibration.correlation * np.outer(calibration.sigma, calibration.sigma)
        inner = covariance[np.ix_(free, free)]
        distances.append(float(error[free] @ np.linalg.solve(inner, error[free])))
        errors.append(error)
        normalised.append(np.where(free, error / calibration.sigma, np.nan))
        if (seed + 1) % 25 == 0 or seed + 1 == seeds:
            elapsed_s = time.perf_counter() - start
            _coverage_summary(check, np.array(errors), np.array(normalised), distances, held)
            print(f"  ({elapsed_s:.0f} s, load {os.getloadavg()[0]:.1f})", flush=True)


def _coverage_summary(
    check: estimation.FisherCheck,
    errors_array: np.ndarray,
    z: np.ndarray,
    distances: list[float],
    held: int,
) -> None:
    seeds = z.shape[0]
    total = sum(distances)
    dof = int(np.isfinite(z).sum())
    p_value = 2.0 * min(stats.chi2.cdf(total, dof), stats.chi2.sf(total, dof))
    scatter = errors_array.std(axis=0, ddof=0)
    ratio = np.sqrt(np.mean(errors_array**2, axis=0)) / check.sigma
    labels = [f"{p.instrument} {p.symbol}" for p in check.table]
    print(f"coverage over {seeds} seeds ({held} parameter fits held as unobservable):")
    print(f"  chi2 = {total:.1f} for {dof} dof, two-sided p = {p_value:.3f}")
    kinds = np.array([_group(p.key) for p in check.table])
    for group in ("all", "ratio", "bias", "misalignment", "friction"):
        part = z if group == "all" else z[:, kinds == group]
        part = part[np.isfinite(part)]
        print(
            f"  normalised errors, {group:12s}: n {part.size:5d}, mean {part.mean():+.4f} "
            f"(se {1 / math.sqrt(part.size):.4f}), std {part.std():.4f}"
        )
        if group != "all":
            ratios = ratio[kinds == group]
            print(f"    RMS error / Fisher sigma: min {ratios.min():.3f}, max {ratios.max():.3f}")
    print(
        f"  RMS error / Fisher sigma per parameter: min {ratio.min():.3f}, max {ratio.max():.3f}, "
        f"pooled {math.sqrt(float(np.mean(ratio**2))):.3f}"
    )
    print(f"  expected spread of one ratio from {seeds} seeds: ±{1 / math.sqrt(2 * seeds):.3f}")
    worst = np.argsort(np.abs(ratio - 1.0))[-5:]
    for n in worst:
        print(
            f"    {labels[n]:22s} MC scatter {scatter[n]:.3e}  Fisher {check.sigma[n]:.3e}  "
            f"ratio {ratio[n]:.3f}"
        )


def value() -> None:
    from strapdown.calibration.value import navigation_errors

    bench = bench_plan(100.0, 1.0)
    calibration = estimation.estimate(bench, simulate.simulate_plan(bench, seed=0))
    print("launch at level full, 120 s at 1 kHz; instruments = the plan's true block:")
    print("  computer block | final |dr|, m | max |dr|, m | final |dV|, m/s | final |dθ|, rad")
    for name, row in navigation_errors(bench, calibration.block).items():
        print(
            f"  {name:14s} | {row.final_position_error_m:13.4e} | {row.max_position_error_m:11.4e}"
            f" | {row.final_velocity_error_m_s:15.4e} | {row.final_attitude_error_rad:.4e}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--speed", action="store_true")
    parser.add_argument("--coverage", type=int, default=0, metavar="SEEDS")
    parser.add_argument("--value", action="store_true")
    args = parser.parse_args()
    if args.coverage:
        coverage(args.coverage)
    if args.value:
        value()
    if args.speed or not (args.coverage or args.value):
        speed()


if __name__ == "__main__":
    main()

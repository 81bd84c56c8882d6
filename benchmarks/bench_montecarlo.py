"""Throughput of the Monte Carlo study (issue 14, :mod:`strapdown.montecarlo`) on ``launch``
(120 s at 1 kHz, full forward physics, the three levels on the same draws), with the tolerances
of the worked example ``docs/results/montecarlo/launch_budget.toml``:

1. **Where a run's time goes**, in this process (best of ``--repeat``): the forward model of the
   drawn instruments, the pick-off errors, each level's navigation and its errors against the
   truth, and the store write.
2. **Throughput and scaling**: the same job of ``--runs`` runs on a ``LocalCluster`` of 1 and
   then 2 worker processes, one after the other in one sitting (the host's load is printed
   before and after); the ratio of the two wall times is the 1 → 2 scaling, and the 2-worker
   time per run gives the time of 1000 runs. The workers' CPU time per run is printed too:
   on a host shared with other jobs it shows whether the runs themselves got slower.
3. **Memory per worker**: each worker's peak resident set (``ru_maxrss``) after the job,
   against the peak of a fresh process that did a single run.
4. The same job in-process on 1 and 2 rayon threads (``threads=``, one
   :func:`strapdown._core.evaluate_runs` batch after another), alternately ``--repeat`` times:
   the 1 → 2 thread scaling of each pair, and the 2-thread time per run for 1000 runs.

Run: ``python benchmarks/bench_montecarlo.py [--runs 40] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from bench_sensors import best_of

from strapdown import evaluation, instruments, simulation
from strapdown import montecarlo as mc
from strapdown.scenario import Scenario, load_scenario

EXAMPLE = Path(__file__).resolve().parent.parent / "docs/results/montecarlo/launch_budget.toml"


def _load() -> str:
    return " ".join(f"{value:.1f}" for value in os.getloadavg())


def _study(runs: int) -> Scenario:
    scenario = load_scenario(str(EXAMPLE))
    data = scenario.model_dump(mode="json", by_alias=True)
    data["monte_carlo"]["runs"] = runs
    return Scenario.model_validate(data)


def stages(scenario: Scenario, repeat: int) -> dict[str, float]:
    """The time (s) of each stage of one run (run 0 of case ``all``)."""
    context = mc._Context(json.dumps(scenario.model_dump(mode="json", by_alias=True)), ("all",))
    section = scenario.monte_carlo
    assert section is not None
    started = time.perf_counter()
    _, truth_dataset, slots = mc._setup(context.scenario_json)
    times = {"truth (once per process)": time.perf_counter() - started}
    nominal = simulation.sensor_block(scenario)
    draw = mc._draw(section.seed, 0, slots)
    parameters = {
        slot.path: float(value)
        for slot, value in zip(slots, draw.true_values, strict=True)
        if slot.kind == "parameter"
    }
    true_block = instruments.with_parameter_errors(nominal, parameters)
    times["forward model, drawn block"] = best_of(
        repeat, lambda: evaluation.sensor_readings(truth_dataset, true_block=true_block)
    )
    ideal = evaluation.sensor_readings(truth_dataset, true_block=true_block)
    noise = {n: instruments.PickoffErrors(noise_std_rad=1e-6) for n in instruments.INSTRUMENTS}
    times["pick-off noise"] = best_of(
        repeat,
        lambda: instruments.apply_pickoff_errors(ideal.beta_rad, ideal.phi_rad, noise, 1),
    )
    for level in section.levels:
        navigation = evaluation.navigate_readings(
            truth_dataset, ideal, level=level, block=nominal, decimation=section.decimation
        )
        times[f"navigation at {level}"] = best_of(
            repeat,
            lambda level=level: evaluation.navigate_readings(
                truth_dataset, ideal, level=level, block=nominal, decimation=section.decimation
            ),
        )
        times[f"errors against the truth, {level}"] = best_of(
            repeat,
            lambda navigation=navigation: evaluation.errors_against_truth(
                navigation, truth_dataset
            ),
        )
    times["whole run (run_case)"] = best_of(repeat, lambda: mc.run_case(context, 0, 0))
    result = mc.run_case(context, 0, 0)
    with tempfile.TemporaryDirectory() as folder:
        group = mc._open_store(
            Path(folder) / "runs.zarr",
            context,
            scenario,
            1,
            mc._stored_times(scenario),
            resume=False,
        )
        times["store write of one run"] = best_of(repeat, lambda: mc._write(group, result))
    return times


def _one_run_peak_rss_mib() -> float:
    """Peak resident set (MiB) of a fresh process that does one run."""
    code = (
        "import json, resource\n"
        "import bench_montecarlo as b\n"
        "from strapdown import montecarlo as mc\n"
        "s = b._study(1)\n"
        "c = mc._Context(json.dumps(s.model_dump(mode='json', by_alias=True)), ('all',))\n"
        "mc.run_case(c, 0, 0)\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    )
    environment = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent)}
    finished = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=environment
    )
    return int(finished.stdout.split()[-1]) / 1024.0


def _peak_rss_kib() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def _cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def cluster_job(scenario: Scenario, workers: int) -> tuple[float, float, list[float]]:
    """Wall time (s) of the job on a fresh ``LocalCluster`` of ``workers`` processes (the
    cluster's start not counted), the CPU time (s) its workers spent on it, and each worker's
    peak RSS (MiB) after it."""
    import distributed

    engine: Any = distributed
    with (
        engine.LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=50,
        ) as cluster,
        engine.Client(cluster) as client,
        tempfile.TemporaryDirectory() as folder,
    ):
        cpu_before = client.run(_cpu_s)
        started = time.perf_counter()
        mc.montecarlo(scenario, folder, scheduler=cluster.scheduler_address)
        elapsed = time.perf_counter() - started
        cpu_after = client.run(_cpu_s)
        peaks = client.run(_peak_rss_kib)
    cpu_s = sum(cpu_after[worker] - cpu_before[worker] for worker in cpu_after)
    return elapsed, cpu_s, [value / 1024.0 for value in peaks.values()]


def stage_report(scenario: Scenario, repeat: int) -> None:
    print(f"one launch run, best of {repeat}:")
    for name, seconds in stages(scenario, repeat).items():
        print(f"  {name:<34} {seconds:8.3f} s")
    print(f"load average: {_load()}")


def cluster_report(scenario: Scenario, runs: int) -> None:
    one_run_mib = _one_run_peak_rss_mib()
    print(f"peak RSS of a fresh process doing one run: {one_run_mib:.0f} MiB")
    wall = {}
    for workers in (1, 2):
        elapsed, cpu_s, peaks = cluster_job(scenario, workers)
        wall[workers] = elapsed
        print(
            f"LocalCluster, {workers} worker(s), {runs} runs: {elapsed:.1f} s "
            f"({elapsed / runs:.3f} s per run; workers' CPU {cpu_s / runs:.3f} s "
            "per run); worker peak RSS " + ", ".join(f"{peak:.0f}" for peak in peaks) + " MiB"
        )
        print(f"load average: {_load()}")
    print(f"scaling 1 -> 2 workers: {wall[1] / wall[2]:.2f}x")
    print(f"1000 runs at the 2-worker rate: {1000 * wall[2] / runs:.0f} s (goal < 180 s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=40)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument(
        "--parts",
        default="stages,cluster,threads",
        help="comma-separated parts to run: stages, cluster, threads",
    )
    args = parser.parse_args()
    parts = set(args.parts.split(","))
    print(f"load average before: {_load()} (os.cpu_count() = {os.cpu_count()})")
    scenario = _study(args.runs)
    if "stages" in parts:
        stage_report(scenario, args.repeat)
    if "cluster" in parts:
        cluster_report(scenario, args.runs)
    if "threads" not in parts:
        return
    pairs = []
    for _ in range(args.repeat):
        threads_wall = {}
        for threads in (1, 2):
            with tempfile.TemporaryDirectory() as folder:
                started = time.perf_counter()
                mc.montecarlo(scenario, folder, threads=threads)
                threads_wall[threads] = time.perf_counter() - started
            print(
                f"in-process, {threads} rayon thread(s): {threads_wall[threads]:.1f} s "
                f"({threads_wall[threads] / args.runs:.3f} s per run); load average: {_load()}"
            )
        pairs.append(threads_wall)
        print(f"scaling 1 -> 2 rayon threads: {threads_wall[1] / threads_wall[2]:.2f}x")
    best_two = min(pair[2] for pair in pairs)
    print(f"1000 runs at the best 2-thread rate: {1000 * best_two / args.runs:.0f} s")


if __name__ == "__main__":
    main()

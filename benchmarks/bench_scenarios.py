"""Wall time of `strapdown run paper` (60 s at 1 kHz), whole and per stage.

Usage: ``python benchmarks/bench_scenarios.py [--repeat N]``. Prints a Markdown table of the
median and the best of N repeats for each stage in one process (imports, scenario, navigation,
each file, the figures, the summary) and for the whole command in a fresh subprocess, as
``docs/benchmarks/scenarios.md`` records it.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path


def timed(action: Callable[[], object]) -> float:
    start = time.perf_counter()
    action()
    return time.perf_counter() - start


def stages_once(folder: Path) -> dict[str, float]:
    """Seconds per stage of one run in this process; imports cost only in the first."""
    marks = [("start", time.perf_counter())]

    def mark(stage: str) -> None:
        marks.append((stage, time.perf_counter()))

    import strapdown
    from strapdown import outputs, plots

    mark("imports")
    scenario = strapdown.load_scenario("paper")
    mark("scenario")
    result = strapdown.simulate(scenario)
    mark("navigation")
    outputs.write_csv(result, folder / "trajectory.csv")
    mark("csv")
    outputs.write_mat(result, folder / "trajectory.mat")
    mark("mat")
    outputs.write_netcdf(result, folder / "trajectory.nc")
    mark("netcdf")
    plots.run_figures(result, folder)
    mark("figures")
    outputs.write_json(outputs.summarize(result), folder / "summary.json")
    mark("summary")
    return {stage: t - marks[i][1] for i, (stage, t) in enumerate(marks[1:])}


def command_once(folder: Path) -> float:
    return timed(
        lambda: subprocess.run(
            [sys.executable, "-m", "strapdown", "run", "paper", "-o", str(folder), "--quiet"],
            check=True,
        )
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    repeat = parser.parse_args().repeat
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch)
        runs = []
        for index in range(repeat):
            folder = root / f"stages-{index}"
            folder.mkdir()
            runs.append(stages_once(folder))
        commands = [command_once(root / f"command-{index}") for index in range(repeat)]
    print(f"imports in a fresh process: {runs[0]['imports']:.3f} s")
    print("| stage | median, s | best, s |")
    print("|---|---|---|")
    for stage in list(runs[0])[1:]:
        values = [run[stage] for run in runs]
        print(f"| {stage} | {statistics.median(values):.3f} | {min(values):.3f} |")
    print(
        f"| **`strapdown run paper`, whole command** | {statistics.median(commands):.3f} | "
        f"{min(commands):.3f} |"
    )


if __name__ == "__main__":
    main()

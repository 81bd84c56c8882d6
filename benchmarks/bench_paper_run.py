"""Wall and CPU time of ``strapdown run paper`` (60 s at 1 kHz, every file and report.html),
issue 12's target: under 1.5 s of wall time.

Usage: ``python benchmarks/bench_paper_run.py [--repeat N] [--python PATH]``. Runs the command N
times into a temporary folder (a fresh one each time) and prints a Markdown table: the wall time
of the whole command (process start to exit, so imports included), its CPU time (user + system
of the command and its figures process), the stage times the run records in ``summary.json``,
the size of each file, and the load average (``os.getloadavg``) before and after: on a shared
host only the CPU time and ratios taken in the same session mean much.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_TARGET_S = 1.5


def _one(python: str, folder: Path) -> tuple[float, float, dict[str, float]]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        [python, "-m", "strapdown", "run", "paper", "-o", str(folder), "-q"],
        check=True,
    )
    wall_s = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    stages: dict[str, float] = summary["metadata"]["stage_wall_time_s"]
    return wall_s, cpu_s, stages


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--python", default=sys.executable)
    arguments = parser.parse_args()
    load_before = os.getloadavg()[0]
    walls, cpus, all_stages = [], [], []
    with tempfile.TemporaryDirectory() as temporary:
        for index in range(arguments.repeat):
            folder = Path(temporary) / f"paper-{index}"
            wall_s, cpu_s, stages = _one(arguments.python, folder)
            walls.append(wall_s)
            cpus.append(cpu_s)
            all_stages.append(stages)
        sizes = {p.name: p.stat().st_size for p in sorted(folder.iterdir()) if p.is_file()}
    load_after = os.getloadavg()[0]
    print(f"load average (1 min): {load_before:.1f} before, {load_after:.1f} after")
    print("| measure | median | best | target |")
    print("|---|---|---|---|")
    print(
        f"| `strapdown run paper`, wall | {statistics.median(walls):.2f} s | {min(walls):.2f} s "
        f"| < {_TARGET_S:g} s |"
    )
    print(f"| CPU (user + system) | {statistics.median(cpus):.2f} s | {min(cpus):.2f} s | |")
    for name in all_stages[0]:
        values = [stages.get(name, 0.0) for stages in all_stages]
        print(f"| stage {name} | {statistics.median(values):.3f} s | {min(values):.3f} s | |")
    for name, size in sizes.items():
        print(f"| size of {name} | {size / 1e6:.2f} MB | | |")


if __name__ == "__main__":
    main()

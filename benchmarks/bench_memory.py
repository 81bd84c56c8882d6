"""Peak memory of long runs (issue 12, "Long runs in bounded memory"): ``strapdown run static``
at 1 kHz with ``decimation = 1000`` for several durations, each in a fresh process measured by
GNU time (``/usr/bin/time -v``, "Maximum resident set size"; ``make gnu-time`` installs it).

Usage: ``python benchmarks/bench_memory.py [--durations 600 6000 36000] [--decimation 1000]``
(each run is ``strapdown run static --decimation N --duration-s D --rate-hz 1000``).
Prints a Markdown table of the peak RSS, the wall time and the time per sample, as
``docs/benchmarks.md`` ("Long runs in bounded memory") records it; a flat RSS column is the
claim (memory follows the kept output, not the duration). Also measures how long a SIGINT
takes to end a run in its navigation stage (issue 12, defect 6: within 1 s).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

GNU_TIME = "/usr/bin/time"


def peak_rss(decimation: int, duration_s: float, output: Path) -> tuple[float, float, float, str]:
    """(peak RSS in MB, wall time in s, user CPU time in s, how it ended) of one ``strapdown
    run static --decimation N`` in a fresh process. A run stopped by its numerics (exit 3: the
    unaided vertical channel diverges, spec section 8; the built-in static scenario holds its
    known height, so it does not) has still streamed every sample up to the stop."""
    command = [
        GNU_TIME,
        "-v",
        sys.executable,
        "-m",
        "strapdown",
        "run",
        "static",
        "--decimation",
        str(decimation),
        "--duration-s",
        f"{duration_s:g}",
        "--rate-hz",
        "1000",
        "-o",
        str(output),
        "--quiet",
    ]
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    wall_s = time.perf_counter() - start
    if done.returncode not in (0, 3):
        raise SystemExit(f"the run failed ({done.returncode}):\n{done.stderr}")
    ended = "complete"
    if done.returncode == 3:
        summary = json.loads((output / "summary.json").read_text(encoding="utf-8"))
        ended = f"stopped at t = {summary['stop_reason']['time_s']:.0f} s"
    match = re.search(r"Maximum resident set size \(kbytes\): (\d+)", done.stderr)
    if match is None:
        raise SystemExit(f"no peak RSS in GNU time's output:\n{done.stderr}")
    user = re.search(r"User time \(seconds\): ([0-9.]+)", done.stderr)
    user_s = float(user.group(1)) if user is not None else float("nan")
    return int(match.group(1)) / 1024.0, wall_s, user_s, ended


def interrupt_delay(decimation: int, output: Path) -> float:
    """Seconds from SIGINT (sent 2 s into the navigation of a long run: the run has claimed its
    folder) to the exit."""
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "strapdown",
            "run",
            "static",
            "--decimation",
            str(decimation),
            "--duration-s",
            "3600",
            "--rate-hz",
            "1000",
            "-o",
            str(output),
            "--quiet",
        ],
        stderr=subprocess.PIPE,
        text=True,
    )
    lock = output.parent / f".{output.name}.lock"
    while not lock.exists():
        if process.poll() is not None:
            raise SystemExit(f"the run ended before the signal: {process.communicate()}")
        time.sleep(0.02)
    time.sleep(2.0)
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    process.communicate(timeout=120)
    return time.perf_counter() - sent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--durations", type=float, nargs="+", default=[600.0, 6000.0, 36000.0])
    parser.add_argument("--decimation", type=int, default=1000)
    parser.add_argument("--interrupts", type=int, default=3)
    arguments = parser.parse_args()
    if not Path(GNU_TIME).exists():
        raise SystemExit(f"{GNU_TIME} is missing: `make gnu-time` installs GNU time")
    print(f"load average: {os.getloadavg()}")
    print(
        "| duration_s | samples | kept rows | peak RSS, MB | wall, s | user CPU, s "
        "| µs CPU per sample | run |"
    )
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as temporary:
        folder = Path(temporary)
        for duration_s in arguments.durations:
            output = folder / f"run-{duration_s:g}"
            rss_mb, wall_s, user_s, ended = peak_rss(arguments.decimation, duration_s, output)
            samples = int(duration_s * 1000) + 1
            kept = -(-samples // arguments.decimation) + (
                1 if (samples - 1) % arguments.decimation else 0
            )
            print(
                f"| {duration_s:g} | {samples} | {kept} | {rss_mb:.0f} | {wall_s:.1f} | "
                f"{user_s:.1f} | {user_s / samples * 1e6:.2f} | {ended} |"
            )
            shutil.rmtree(output)
        delays = [
            interrupt_delay(arguments.decimation, folder / f"interrupted-{k}")
            for k in range(arguments.interrupts)
        ]
        print(f"SIGINT to exit during navigation: {', '.join(f'{d:.2f}' for d in delays)} s")


if __name__ == "__main__":
    main()

"""Throughput and memory of ``strapdown process`` (issue 13, item 5), for docs/benchmarks.md.

Run: ``python benchmarks/bench_process.py [ROWS]`` (default 5e6 rows). Writes a static IMU log
of ROWS samples over 500 s (10 kHz for 5e6 rows; 500 s stay well within the unaided vertical
channel's divergence) as Parquet and as CSV under ``target/bench-process``, block by block: FRD
axes, rad/s and m/s², the Earth's rate at the site plus a slow sinusoidal wobble on two gyros
and one accelerometer. It prints, best of three, the samples per second in wall time and in
CPU time of this process (CPU time is what a shared host distorts least) of: reading the
Parquet log alone (pyarrow batches to numpy), the streaming navigator fed in-memory (N, 3)
arrays (the reference, same configuration and chunks), ``processing.run`` on the Parquet and
on the CSV log (decimation 1000, the real-data defaults); then the peak RSS of
``processing.run`` in child processes on logs of ROWS/4 and ROWS rows, to show that memory does
not follow the file.

``python benchmarks/bench_process.py --write ROWS PATH`` only writes the Parquet log of ROWS
rows to PATH (in row groups of 10^6 rows, never holding the file in memory), and
``--config PATH`` the TOML of the same configuration, for a run of ``strapdown process`` under
``/usr/bin/time -v`` (the 10^8-row run of docs/benchmarks.md).
"""

from __future__ import annotations

import os
import platform
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from strapdown import logs, navigation, processing

FOLDER = Path("target/bench-process")
COLUMNS = ["t_s", "gx", "gy", "gz", "ax", "ay", "az"]
BLOCK = 1_000_000
DURATION_S = 500.0


def _block(start: int, stop: int, rows: int) -> pa.Table:
    t_s = np.arange(start, stop) * (DURATION_S / rows)
    wobble = 1e-4 * np.sin(t_s)
    # Specific force at rest in FRD: -g along down, Earth rate and a wobble on the gyros.
    return pa.table(
        {
            "t_s": t_s,
            "gx": 4.7e-5 + wobble,
            "gy": np.full(t_s.size, 1e-6),
            "gz": -5.6e-5 + wobble,
            "ax": np.full(t_s.size, 0.0),
            "ay": wobble,
            "az": np.full(t_s.size, -9.81),
        }
    )


def write_parquet(rows: int, path: Path) -> None:
    """The Parquet log of ``rows`` samples at ``path``, one row group per block."""
    with pq.ParquetWriter(path, _block(0, 1, rows).schema) as writer:
        for start in range(0, rows, BLOCK):
            writer.write_table(_block(start, min(rows, start + BLOCK), rows))


def write_logs(rows: int) -> tuple[Path, Path]:
    """The Parquet and CSV logs of ``rows`` samples, written block by block."""
    FOLDER.mkdir(parents=True, exist_ok=True)
    parquet, csv = FOLDER / f"imu-{rows}.parquet", FOLDER / f"imu-{rows}.csv"
    if not parquet.exists():
        write_parquet(rows, parquet)
    if not csv.exists():
        with pacsv.CSVWriter(csv, _block(0, 1, rows).schema) as writer:
            for start in range(0, rows, BLOCK):
                writer.write_table(_block(start, min(rows, start + BLOCK), rows))
    return parquet, csv


CONFIG_TOML = """name = "bench"

[input]
kind = "imu"
time_column = "t_s"
gyro_columns = ["gx", "gy", "gz"]
gyro_unit = "rad_s"
accel_columns = ["ax", "ay", "az"]
accel_unit = "m_s2"
body_axes = "frd"

[initial]
latitude_deg = 50.0
longitude_deg = 36.25

[outputs]
decimation = 1000
"""
"""The configuration of every run: the real-data defaults (WGS-84, normal gravity, the Earth
rotating), chunks of 65 536 rows, every 1000th sample kept."""


def config() -> processing.ProcessConfig:
    return processing.parse_config(CONFIG_TOML, "bench config")


def read_only(path: Path) -> None:
    reader = logs.open_log(path, COLUMNS)
    for chunk in reader.chunks():
        np.column_stack([chunk.columns[c] for c in COLUMNS[1:4]])
        np.column_stack([chunk.columns[c] for c in COLUMNS[4:]])


def in_memory(rows: int) -> tuple[float, float]:
    table = pq.read_table(FOLDER / f"imu-{rows}.parquet")
    t_s = table["t_s"].to_numpy()
    from strapdown.frames import body_axes_matrix

    frd = body_axes_matrix("frd")
    omega = np.column_stack([table[c].to_numpy() for c in COLUMNS[1:4]]) @ frd.T
    w = np.column_stack([table[c].to_numpy() for c in COLUMNS[4:]]) @ frd.T
    settings = processing.navigation_config(config())

    def feed() -> None:
        navigator = navigation.Navigator(settings)
        for start in range(0, rows, logs.DEFAULT_CHUNK_ROWS):
            stop = start + logs.DEFAULT_CHUNK_ROWS
            navigator.feed(t_s[start:stop], omega[start:stop], w[start:stop])
        navigator.result()

    return best_of_both(feed)


def best_of_both(function: Callable[[], object], repeats: int = 3) -> tuple[float, float]:
    """The best wall time and the best CPU time of this process over ``repeats`` calls, s."""
    wall, cpu = [], []
    for _ in range(repeats):
        start_wall, start_cpu = time.perf_counter(), time.process_time()
        function()
        wall.append(time.perf_counter() - start_wall)
        cpu.append(time.process_time() - start_cpu)
    return min(wall), min(cpu)


def peak_rss_mb() -> float:
    """This process's peak RSS, MB: VmHWM of its own address space (``ru_maxrss`` would keep
    the parent's peak across fork and exec, which here holds the whole in-memory reference)."""
    for line in Path("/proc/self/status").read_text(encoding="ascii").splitlines():
        if line.startswith("VmHWM:"):
            return float(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def rss_child(path: str) -> None:
    if path != "-":
        processing.run(path, config())
    print(peak_rss_mb())


def main() -> None:
    if sys.argv[1:2] == ["--rss-child"]:
        rss_child(sys.argv[2])
        return
    if sys.argv[1:2] == ["--write"]:
        write_parquet(int(float(sys.argv[2])), Path(sys.argv[3]))
        return
    if sys.argv[1:2] == ["--config"]:
        Path(sys.argv[2]).write_text(CONFIG_TOML, encoding="utf-8")
        return
    rows = int(float(sys.argv[1])) if len(sys.argv) > 1 else 5_000_000
    print(f"# {platform.machine()}, Python {platform.python_version()}, load {load()}")
    parquet, csv = write_logs(rows)
    print(
        f"# {rows} rows: Parquet {parquet.stat().st_size / 1e6:.0f} MB, CSV "
        f"{csv.stat().st_size / 1e6:.0f} MB"
    )
    reference = in_memory(rows)
    cases = {
        "read Parquet only (pyarrow -> numpy)": lambda: read_only(parquet),
        "process Parquet": lambda: processing.run(parquet, config()),
        "read CSV only": lambda: read_only(csv),
        "process CSV": lambda: processing.run(csv, config()),
    }
    print(
        "navigator fed in-memory arrays (reference): "
        f"{rows / reference[0] / 1e6:.2f} M samples/s wall, {rows / reference[1] / 1e6:.2f} M CPU"
    )
    for name, case in cases.items():
        wall, cpu = best_of_both(case, repeats=3 if "Parquet" in name else 1)
        extra = ""
        if "CSV" in name:
            extra = f", {csv.stat().st_size / cpu / 1e6:.0f} MB/s CPU"
        print(
            f"{name}: {rows / wall / 1e6:.2f} M samples/s wall, {rows / cpu / 1e6:.2f} M CPU"
            f"{extra} ({cpu / reference[1]:.2f}x the reference's CPU time)"
        )
    print(f"# load {load()}")
    for size in (rows // 4, rows):
        for log in write_logs(size):
            peak = subprocess.run(
                [sys.executable, __file__, "--rss-child", str(log)],
                capture_output=True,
                text=True,
                check=True,
            ).stdout.split()[-1]
            print(
                f"peak RSS, process {log.suffix[1:]} of {size} rows "
                f"({log.stat().st_size / 1e6:.0f} MB), decimation 1000: {float(peak):.0f} MB"
            )
    print(f"peak RSS of importing strapdown.processing alone: {import_rss():.0f} MB")


def load() -> str:
    return ", ".join(f"{x:.1f}" for x in os.getloadavg())


def import_rss() -> float:
    done = subprocess.run(
        [sys.executable, __file__, "--rss-child", "-"], capture_output=True, text=True, check=True
    )
    return float(done.stdout.split()[-1])


if __name__ == "__main__":
    main()

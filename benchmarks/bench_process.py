"""Throughput and memory of ``strapdown process`` (issue 13, item 5), for docs/benchmarks.md.

Run: ``python benchmarks/bench_process.py [ROWS]`` (default 5e6 rows). Writes a static IMU log
of ROWS samples at 10 kHz (5e6 rows are 500 s, well within the unaided vertical channel's
divergence; FRD axes, rad/s and m/s²) as Parquet and as CSV under ``target/bench-process``, block
by block, and prints, best of three, the samples per second of: reading the
Parquet log alone (pyarrow batches to numpy), the streaming navigator fed in-memory arrays (the
reference, same configuration), ``processing.run`` on the Parquet and on the CSV log; then the
peak RSS of ``processing.run`` (decimation 1000) in child processes on logs of ROWS/4 and ROWS
rows, to show that memory does not follow the file.
"""

from __future__ import annotations

import os
import platform
import resource
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
from bench_python import best_of

from strapdown import logs, navigation, processing

FOLDER = Path("target/bench-process")
COLUMNS = ["t_s", "gx", "gy", "gz", "ax", "ay", "az"]
BLOCK = 1_000_000


def _block(start: int, stop: int) -> pa.Table:
    t_s = np.arange(start, stop) / 10_000.0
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


def write_logs(rows: int) -> tuple[Path, Path]:
    """The Parquet and CSV logs of ``rows`` samples, written block by block."""
    FOLDER.mkdir(parents=True, exist_ok=True)
    parquet, csv = FOLDER / f"imu-{rows}.parquet", FOLDER / f"imu-{rows}.csv"
    if not parquet.exists():
        with pq.ParquetWriter(parquet, _block(0, 1).schema) as writer:
            for start in range(0, rows, BLOCK):
                writer.write_table(_block(start, min(rows, start + BLOCK)))
    if not csv.exists():
        with pacsv.CSVWriter(csv, _block(0, 1).schema) as writer:
            for start in range(0, rows, BLOCK):
                writer.write_table(_block(start, min(rows, start + BLOCK)))
    return parquet, csv


def config(decimation: int = 1000) -> processing.ProcessConfig:
    return processing.ProcessConfig.model_validate(
        {
            "name": "bench",
            "input": {
                "kind": "imu",
                "time_column": "t_s",
                "gyro_columns": ["gx", "gy", "gz"],
                "gyro_unit": "rad_s",
                "accel_columns": ["ax", "ay", "az"],
                "accel_unit": "m_s2",
                "body_axes": "frd",
            },
            "initial": {"latitude_deg": 50.0, "longitude_deg": 36.25},
            "outputs": {"decimation": decimation},
        }
    )


def read_only(path: Path) -> None:
    reader = logs.open_log(path, COLUMNS)
    for chunk in reader.chunks():
        np.column_stack([chunk.columns[c] for c in COLUMNS[1:4]])
        np.column_stack([chunk.columns[c] for c in COLUMNS[4:]])


def in_memory(rows: int) -> float:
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

    return best_of(feed, repeats=3)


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
    rows = int(float(sys.argv[1])) if len(sys.argv) > 1 else 5_000_000
    load = os.getloadavg()[0]
    print(f"# {platform.machine()}, Python {platform.python_version()}, load {load:.1f}")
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
    print(f"navigator fed in-memory arrays (reference): {rows / reference / 1e6:.2f} M samples/s")
    for name, case in cases.items():
        seconds = best_of(case, repeats=3 if "Parquet" in name else 1)
        extra = ""
        if "CSV" in name:
            extra = f", {csv.stat().st_size / seconds / 1e6:.0f} MB/s"
        print(
            f"{name}: {rows / seconds / 1e6:.2f} M samples/s{extra} "
            f"({seconds / reference:.2f}x the reference)"
        )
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


def import_rss() -> float:
    done = subprocess.run(
        [sys.executable, __file__, "--rss-child", "-"], capture_output=True, text=True, check=True
    )
    return float(done.stdout.split()[-1])


if __name__ == "__main__":
    main()

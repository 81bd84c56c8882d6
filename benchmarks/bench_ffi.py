"""Benchmarks of the C library and the FMUs (issue 16), recorded in docs/benchmarks.md
("C library and FMUs"):

1. the real-time table: every ``strapdown_step_*`` call timed over 10^7 samples (p50, p99.9,
   max; ``cargo bench -p strapdown-ffi --bench realtime``);
2. the navigation FMU over 60 s of the paper's angles at a 1 ms communication step: in a
   minimal C master (``benchmarks/fmu_run.c``, dlopen of the FMU binary: the FMU's own cost),
   and in fmpy (``simulate_fmu``, whose per-step Python work dominates).

Run: ``python benchmarks/bench_ffi.py [SAMPLES]`` (SAMPLES default 10^7) from the repository.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def best_of(runs: int, action: object) -> list[float]:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        action()  # type: ignore[operator]
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    samples = sys.argv[1] if len(sys.argv) > 1 else "10000000"
    subprocess.run(
        ["cargo", "bench", "-p", "strapdown-ffi", "--bench", "realtime", "--", samples],
        cwd=ROOT,
        check=True,
    )
    from fmpy import read_model_description, simulate_fmu

    from strapdown.compensation import paper_table2_angles
    from strapdown.fmu import export_fmu

    with tempfile.TemporaryDirectory() as folder:
        directory = Path(folder)
        path = export_fmu(directory / "navigation.fmu")
        guid = read_model_description(str(path)).guid
        extracted = directory / "fmu"
        with zipfile.ZipFile(path) as archive:
            archive.extractall(extracted)
        master = directory / "fmu_run"
        compiler = shutil.which("gcc") or "cc"
        subprocess.run(
            [
                compiler,
                "-O2",
                str(ROOT / "benchmarks" / "fmu_run.c"),
                "-o",
                str(master),
                "-ldl",
                "-lm",
            ],
            check=True,
        )
        c_times = []
        for _ in range(5):
            out = subprocess.run(
                [str(master), str(extracted), guid], capture_output=True, text=True, check=True
            )
            c_times.append(float(out.stdout.split()[0]))
        print(f"FMU in a C master, 60 s at 1 ms (60 000 steps), 5 runs: {sorted(c_times)} s")

        t_s = np.arange(60001) / 1000.0
        beta, phi = paper_table2_angles(t_s)
        names = ["beta_x_rad", "beta_y_rad", "beta_z_rad", "phi_x_rad", "phi_y_rad", "phi_z_rad"]
        signals = np.zeros(
            t_s.shape[0], dtype=[("time", np.float64)] + [(n, np.float64) for n in names]
        )
        signals["time"] = t_s
        values = np.hstack([beta, phi])
        for k, name in enumerate(names):
            signals[name] = values[:, k]

        def fmpy_run() -> None:
            simulate_fmu(
                str(path),
                stop_time=60.0,
                step_size=1e-3,
                output_interval=1e-3,
                input=signals,
                output=["state_time_s", "r_i_x_m", "r_i_y_m", "r_i_z_m"],
            )

        print(f"FMU in fmpy.simulate_fmu, 60 s at 1 ms, 3 runs: {sorted(best_of(3, fmpy_run))} s")


if __name__ == "__main__":
    main()

"""Benchmarks of the C library and the FMUs (issue 16), recorded in docs/benchmarks.md
("C library and FMUs"):

1. the real-time table: every ``strapdown_step_*`` call timed over 10^7 samples (p50, p99.9,
   max; ``cargo bench -p strapdown-ffi --bench realtime``);
2. the navigation FMU over 60 s of the paper's angles at a 1 ms communication step, three
   masters timed in turn (so that the host's load falls on all three alike): a minimal C master
   (``benchmarks/fmu_run.c``, dlopen of the FMU binary: the FMU's own cost), fmpy's
   ``simulate_fmu`` (whose per-step Python work dominates), and the fast Python loop of
   docs/embedding.md (fmpy's ``FMU2Slave`` with C arrays made once; the documentation's own
   blocks are executed, the run block timed).

Run: ``python benchmarks/bench_ffi.py [SAMPLES]`` (SAMPLES default 10^7; 0 skips the real-time
table) from the repository.
"""

from __future__ import annotations

import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
ROUNDS = 3


def timed(action: Any) -> tuple[float, float]:
    """Wall and CPU seconds of ``action()`` (its process and its children): on a loaded host the
    CPU time is the better estimate of the wall time on a quiet one."""

    def cpu() -> float:
        own = resource.getrusage(resource.RUSAGE_SELF)
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime

    start_wall, start_cpu = time.perf_counter(), cpu()
    action()
    return time.perf_counter() - start_wall, cpu() - start_cpu


def docs_blocks() -> tuple[str, str]:
    """The set-up and run blocks of docs/embedding.md's fast Python loop."""
    text = (ROOT / "docs" / "embedding.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)
    setup = next(block for block in blocks if "duration_s, h = 60.0, 1e-3" in block)
    run = next(block for block in blocks if "FMU2Slave(" in block)
    return setup, run


def main() -> None:
    samples = sys.argv[1] if len(sys.argv) > 1 else "10000000"
    if samples != "0":
        subprocess.run(
            ["cargo", "bench", "-p", "strapdown-ffi", "--bench", "realtime", "--", samples],
            cwd=ROOT,
            check=True,
        )
    from fmpy import read_model_description, simulate_fmu

    with tempfile.TemporaryDirectory() as folder:
        directory = Path(folder)
        os.chdir(directory)
        setup, run = docs_blocks()
        namespace: dict[str, Any] = {"__name__": "bench"}
        exec(compile(setup, "docs/embedding.md", "exec"), namespace)
        path = Path(namespace["path"])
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

        t_s = np.arange(60001) / 1000.0
        names = namespace["input_names"]
        signals = np.zeros(
            t_s.shape[0], dtype=[("time", np.float64)] + [(n, np.float64) for n in names]
        )
        signals["time"] = t_s
        signals_values = np.vstack([namespace["samples"], namespace["samples"][-1:]])
        for k, name in enumerate(names):
            signals[name] = signals_values[:, k]

        def c_master() -> None:
            subprocess.run(
                [str(master), str(extracted), guid], capture_output=True, text=True, check=True
            )

        def fmpy_run() -> None:
            simulate_fmu(
                str(path),
                stop_time=60.0,
                step_size=1e-3,
                output_interval=1e-3,
                input=signals,
                output=namespace["output_names"],
            )

        def docs_run() -> None:
            exec(compile(run, "docs/embedding.md", "exec"), namespace)

        masters = {"C master": c_master, "simulate_fmu": fmpy_run, "docs loop": docs_run}
        times: dict[str, list[tuple[float, float]]] = {name: [] for name in masters}
        for _ in range(ROUNDS):
            for name, action in masters.items():
                times[name].append(timed(action))
        shutil.rmtree(namespace["unzipped"])
        os.chdir(ROOT)
        print(f"load average after the runs: {os.getloadavg()}")
        print("navigation FMU, 60 s at 1 ms (60 000 steps), the masters in turn (wall / CPU s;")
        print("the C master's includes its process start and the FMU's instantiation):")
        reference = sorted(wall for wall, _ in times["simulate_fmu"])[ROUNDS // 2]
        for name, values in times.items():
            median = sorted(wall for wall, _ in values)[ROUNDS // 2]
            runs = ", ".join(f"{wall:.3f} / {cpu:.3f}" for wall, cpu in values)
            print(
                f"  {name:>12}: {runs} (median wall {median:.3f} s, "
                f"{median / reference:.3f} x simulate_fmu)"
            )


if __name__ == "__main__":
    main()

"""Wall time of each stage of an evaluation (strapdown.evaluation): sampling the truth, the
instruments' full forward model, navigating the readings at each level, and the errors against
the truth, for the built-in launch (120 s) and manoeuvre (600 s) at 1 kHz, output every 10th
sample. Run: ``python benchmarks/bench_evaluation.py``."""

from __future__ import annotations

from collections.abc import Callable

from bench_python import best_of

from strapdown import evaluation, sensors

CASES = (("launch", 120.0), ("manoeuvre", 600.0))
RATE_HZ = 1000.0
DECIMATION = 10


def bench_case(kind: str, duration_s: float, block: sensors.SensorBlock) -> None:
    truth_dataset = evaluation.sample_truth(kind, rate_hz=RATE_HZ, duration_s=duration_s)
    samples = truth_dataset.sizes["time"]
    readings = evaluation.sensor_readings(truth_dataset)
    navigation = evaluation.navigate_readings(
        truth_dataset, readings, level="full", block=block, decimation=DECIMATION
    )
    stages: dict[str, Callable[[], object]] = {
        "truth": lambda: evaluation.sample_truth(kind, rate_hz=RATE_HZ, duration_s=duration_s),
        "forward model (full)": lambda: evaluation.sensor_readings(truth_dataset),
    }
    for level in evaluation.LEVELS:
        stages[f"navigation ({level})"] = lambda level=level: evaluation.navigate_readings(
            truth_dataset, readings, level=level, block=block, decimation=DECIMATION
        )
    stages["errors against the truth"] = lambda: evaluation.errors_against_truth(
        navigation, truth_dataset
    )
    print(f"{kind}: {samples} samples at {RATE_HZ:g} Hz, every {DECIMATION}th out")
    for name, work in stages.items():
        seconds = best_of(work, repeats=3)
        print(f"  {name:<26} {seconds:8.3f} s  ({seconds / samples * 1e9:6.0f} ns/sample)")


def main() -> None:
    block = sensors.SensorBlock.paper()
    for kind, duration_s in CASES:
        bench_case(kind, duration_s, block)


if __name__ == "__main__":
    main()

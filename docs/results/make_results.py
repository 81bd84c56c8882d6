"""Makes the evaluation results in ``docs/results/`` (issue 6): how much each compensation level
improves on ``naive`` when the built-in truth scenarios ``launch`` and ``manoeuvre`` are flown
through the paper's instruments, and how the ``full`` level's error shrinks with the step.

Run from the repository root: ``python docs/results/make_results.py`` (about two minutes on two
cores). Writes, for each scenario: ``<name>_compare.csv`` / ``.md`` (exact instruments: the table
of ``strapdown compare <name>``), ``<name>_compare_inaccurate.csv`` / ``.md`` (the same with
pick-off noise and quantization on every instrument) and the figures ``<name>/*.png`` of the
error norms at each level; and ``convergence.csv`` / ``.md`` (``full``, exact instruments, at
three sampling rates, with the observed order).
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

from strapdown import evaluation, outputs, plots, simulation
from strapdown.instruments import INSTRUMENTS, PickoffErrors
from strapdown.scenario import load_scenario

RESULTS = Path(__file__).resolve().parent
SCENARIOS = ("launch", "manoeuvre")
CONVERGENCE_RATES_HZ = (250.0, 500.0, 1000.0)
INACCURATE = evaluation.InstrumentErrors(
    pickoff={
        name: PickoffErrors(noise_std_rad=1e-6, quantization_rad=1e-6) for name in INSTRUMENTS
    },
    seed=2010,
)
"""The 'inaccurate instruments' case: white noise of 1e-6 rad per sample and a 1e-6 rad
quantization step on every angle reading (about 1.2e-5 rad/s of gyro rate and 4.3e-5 m/s² of
specific force per 1e-6 rad with the paper's C/H and k_Y/(m L))."""

_HEADINGS = (
    "level",
    "final \\|δθ\\|, rad",
    "max \\|δθ\\|, rad",
    "final \\|δV\\|, m/s",
    "max \\|δV\\|, m/s",
    "final \\|δr\\|, m",
    "max \\|δr\\|, m",
)


def _markdown(rows: list[tuple[object, ...]], headings: tuple[str, ...]) -> str:
    lines = ["| " + " | ".join(headings) + " |", "|" + "---|" * len(headings)]
    for row in rows:
        cells = [f"{v:.3g}" if isinstance(v, float) else str(v) for v in row]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def table_rows(comparison: evaluation.LevelComparison) -> list[dict[str, object]]:
    """The rows of ``<name>_compare*.csv``: one dict per level and per ratio of levels."""
    return [row._asdict() for row in comparison.table()]


def _write_table(comparison: evaluation.LevelComparison, stem: str, title: str) -> None:
    rows = comparison.table()
    outputs.write_table_csv(table_rows(comparison), RESULTS / f"{stem}.csv")
    text = f"{title}\n\n" + _markdown([tuple(row) for row in rows], _HEADINGS)
    (RESULTS / f"{stem}.md").write_text(text, encoding="utf-8")


def comparison(
    name: str, errors: evaluation.InstrumentErrors | None = None
) -> evaluation.LevelComparison:
    """The built-in scenario ``name`` at every level, with exact instruments (``errors`` None)
    or with ``errors`` (:data:`INACCURATE`)."""
    return simulation.truth_comparison(load_scenario(name), errors=errors)


def compare(name: str) -> None:
    scenario = load_scenario(name)
    sampling = scenario.sampling
    setting = f"{sampling.duration_s:g} s at {sampling.rate_hz:g} Hz"
    exact = comparison(name)
    _write_table(
        exact,
        f"{name}_compare",
        f"`strapdown compare {name}`: exact instruments, {setting}",
    )
    figures = RESULTS / name
    if figures.exists():
        shutil.rmtree(figures)
    figures.mkdir()
    plots.level_error_figures(exact.runs, figures)
    inaccurate = comparison(name, INACCURATE)
    _write_table(
        inaccurate,
        f"{name}_compare_inaccurate",
        f"`{name}` with pick-off noise 1e-6 rad and quantization 1e-6 rad on every instrument "
        f"(seed {INACCURATE.seed}), {setting}",
    )
    for run in inaccurate.runs.values():
        run.attrs["scenario"] = f"{name}, inaccurate instruments"
    (figures / "inaccurate").mkdir()
    plots.level_error_figures(inaccurate.runs, figures / "inaccurate")


def convergence_rows() -> list[dict[str, object]]:
    """The rows of ``convergence.csv``: level ``full``, exact instruments, each scenario at each
    of :data:`CONVERGENCE_RATES_HZ`, with the observed order against the previous rate."""
    csv_rows: list[dict[str, object]] = []
    for name in SCENARIOS:
        scenario = load_scenario(name)
        previous: float | None = None
        for rate_hz in CONVERGENCE_RATES_HZ:
            run = simulation.truth_comparison(
                scenario.with_overrides(rate_hz=rate_hz), levels=("full",)
            ).runs["full"]
            final_m = float(run["position_error_norm_m"][-1])
            largest_m = float(run["position_error_norm_m"].max())
            order = math.log2(previous / final_m) if previous is not None else math.nan
            previous = final_m
            csv_rows.append(
                {
                    "scenario": name,
                    "rate_hz": rate_hz,
                    "step_s": 1.0 / rate_hz,
                    "final_position_error_m": final_m,
                    "max_position_error_m": largest_m,
                    "observed_order": order,
                }
            )
    return csv_rows


def convergence() -> None:
    csv_rows = convergence_rows()
    rows: list[tuple[object, ...]] = []
    for row in csv_rows:
        order = float(str(row["observed_order"]))
        rate_hz = float(str(row["rate_hz"]))
        order_text = "" if math.isnan(order) else f"{order:.3f}"
        rows.append(
            (
                row["scenario"],
                f"{rate_hz:g}",
                row["step_s"],
                row["final_position_error_m"],
                row["max_position_error_m"],
                order_text,
            )
        )
    outputs.write_table_csv(csv_rows, RESULTS / "convergence.csv")
    headings = ("scenario", "rate, Hz", "step, s", "final \\|δr\\|, m", "max \\|δr\\|, m", "order")
    text = (
        "Level `full`, exact instruments: position error against the sampling step "
        "(order = log2 of the ratio of final errors at half the step)\n\n"
        + _markdown(rows, headings)
    )
    (RESULTS / "convergence.md").write_text(text, encoding="utf-8")


if __name__ == "__main__":
    for scenario_name in SCENARIOS:
        compare(scenario_name)
    convergence()

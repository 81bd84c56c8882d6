"""The body of ``strapdown montecarlo`` (issue 14): run the study of a scenario's
``[monte_carlo]`` table (:func:`strapdown.montecarlo.montecarlo`), write ``DIR/summary.json``
and the per-time-step statistics ``DIR/statistics.nc``, draw the figures and print the
statistics as a table."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.table import Table

from strapdown.montecarlo import montecarlo
from strapdown.outputs import write_json, write_netcdf
from strapdown.report import report_or_warning
from strapdown.scenario import load_scenario


def run_montecarlo(
    scenario_or_file: str,
    *,
    runs: int | None,
    seed: int | None,
    workers: int | None,
    scheduler: str | None,
    threads: int,
    output: Path,
    resume: bool,
    budget: bool,
    figures: bool,
) -> dict[str, Any]:
    """Runs the study and writes its outputs into ``output``; returns the summary."""
    scenario = load_scenario(scenario_or_file)
    console = Console()
    result = montecarlo(
        scenario,
        output,
        runs=runs,
        seed=seed,
        budget=budget,
        threads=threads,
        workers=workers,
        scheduler=scheduler,
        resume=resume,
    )
    summary = result.summary
    write_json(summary, output / "summary.json")
    if result.per_time is not None:
        write_netcdf(result.per_time, output / "statistics.nc")
    if figures:
        from strapdown.montecarlo_plots import figures as draw

        draw(result.store, summary, output)
    unreported = report_or_warning(output)
    if unreported is not None:
        typer.echo(f"warning: {unreported}", err=True)
    table = Table(
        title=f"{summary['scenario']}: {summary['runs_done']} runs, seed {summary['seed']}"
    )
    for column in (
        "level",
        "final |δr| mean, m",
        "p95, m",
        "CEP50, m",
        "CEP95, m",
        "SEP50, m",
        "final |δv| p95, m/s",
        "final |δθ| p95, rad",
    ):
        table.add_column(column)
    for level, stats in summary["statistics"].items():
        position = stats["final_position_error_m"]
        table.add_row(
            level,
            *(
                f"{value:.3e}"
                for value in (
                    position["mean"],
                    position["p95"],
                    stats["cep50_m"],
                    stats["cep95_m"],
                    stats["sep50_m"],
                    stats["final_velocity_error_m_s"]["p95"],
                    stats["final_attitude_error_rad"]["p95"],
                )
            ),
        )
    console.print(table)
    for level, entry in summary.get("budget", {}).items():
        budget_table = Table(
            title=f"error budget at {level}: RMS contribution to the final position error"
        )
        budget_table.add_column("source")
        budget_table.add_column("RMS, m")
        for source in entry["ranking"]:
            budget_table.add_row(source, f"{entry['rms_final_position_error_m'][source]:.3e}")
        budget_table.add_row("RSS of the sources", f"{entry['rss_m']:.3e}")
        budget_table.add_row("all sources at once", f"{entry['all_sources_m']:.3e}")
        console.print(budget_table)
    console.print(f"{result.computed} runs computed; written to {output}")
    return summary

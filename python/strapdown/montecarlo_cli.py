"""The body of ``strapdown montecarlo`` (issue 14): run the study of a scenario's
``[monte_carlo]`` table (:func:`strapdown.montecarlo.montecarlo`), write ``DIR/summary.json``
and the per-time-step statistics ``DIR/statistics.nc``, draw the figures and print the
statistics as a table."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import typer
from rich.console import Console
from rich.measure import Measurement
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
    print_summary(console, summary)
    console.print(f"{result.computed} runs computed; written to {output}")
    return summary


_LEVEL_COLUMNS = (
    "final |δr| mean, m",
    "p95, m",
    "CEP50, m",
    "CEP95, m",
    "SEP50, m",
    "final |δv| p95, m/s",
    "final |δθ| p95, rad",
)


def _number(value: float) -> str:
    return f"{value:.3e}"


def _number_column(values: Iterable[str]) -> dict[str, Any]:
    """A column of numbers: never wrapped, never cut to "…", at least as wide as the widest."""
    return {
        "justify": "right",
        "no_wrap": True,
        "overflow": "fold",
        "min_width": max((len(value) for value in values), default=0),
    }


def _print_table(
    console: Console, title: str, header: tuple[str, ...], rows: list[list[str]]
) -> None:
    """A table of a label column and number columns. The numbers never wrap nor shorten: when
    the console is narrower than the table, each row is printed as a table of its own, one
    (column, value) pair a line."""
    table = Table(title=title)
    table.add_column(header[0])
    for index, name in enumerate(header[1:], start=1):
        table.add_column(name, **_number_column(row[index] for row in rows))
    for row in rows:
        table.add_row(*row)
    # Measured without the console's width limit: the narrowest the table can be with its
    # headers wrapped and its numbers whole.
    unlimited = console.options.update_width(1_000_000)
    if Measurement.get(console, unlimited, table).minimum <= console.width:
        console.print(table)
        return
    console.print(title)
    for row in rows:
        narrow = Table(title=row[0])
        narrow.add_column("quantity")
        narrow.add_column("value", **_number_column(row[1:]))
        for name, value in zip(header[1:], row[1:], strict=True):
            narrow.add_row(name, value)
        console.print(narrow)


def print_summary(console: Console, summary: dict[str, Any]) -> None:
    """Prints a study's summary (:func:`strapdown.montecarlo.statistics`): the final errors per
    level and, with budget cases, the error budget per level, every number in full."""
    rows = []
    for level, stats in summary["statistics"].items():
        position = stats["final_position_error_m"]
        values = (
            position["mean"],
            position["p95"],
            stats["cep50_m"],
            stats["cep95_m"],
            stats["sep50_m"],
            stats["final_velocity_error_m_s"]["p95"],
            stats["final_attitude_error_rad"]["p95"],
        )
        rows.append([level, *(_number(value) for value in values)])
    title = f"{summary['scenario']}: {summary['runs_done']} runs, seed {summary['seed']}"
    _print_table(console, title, ("level", *_LEVEL_COLUMNS), rows)
    for level, entry in summary.get("budget", {}).items():
        budget_rows = [
            [source, _number(entry["rms_final_position_error_m"][source])]
            for source in entry["ranking"]
        ]
        budget_rows.append(["RSS of the sources", _number(entry["rss_m"])])
        budget_rows.append(["all sources at once", _number(entry["all_sources_m"])])
        _print_table(
            console,
            f"error budget at {level}: RMS contribution to the final position error",
            ("source", "RMS, m"),
            budget_rows,
        )

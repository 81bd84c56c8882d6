"""The calibration commands (issue 15): ``strapdown calibration simulate PLAN -o DIR``,
``strapdown calibration check PLAN`` and ``strapdown calibrate RECORDINGS... --plan PLAN -o DIR``
(also ``strapdown calibration estimate``). Registered in :mod:`strapdown.cli`; the numerical
modules are imported inside the commands, matplotlib only where figures are drawn.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.table import Table

if TYPE_CHECKING:
    pass

__all__ = ["calibrate", "calibration_app"]

calibration_app = typer.Typer(
    name="calibration",
    help="Calibrate the instruments from test-bench recordings (plans, simulation, check).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

PlanArgument = Annotated[
    Path, typer.Argument(metavar="PLAN", help="A calibration plan TOML file.", show_default=False)
]
ForceOption = Annotated[
    bool, typer.Option("--force", help="Replace the output folder if it exists.")
]


@calibration_app.command("simulate")
def simulate(
    plan_file: PlanArgument,
    output: Annotated[Path, typer.Option("-o", "--output", help="Output folder.")],
    seed: Annotated[
        int | None, typer.Option("--seed", help="Noise seed [default: the plan's].")
    ] = None,
    force: ForceOption = False,
) -> None:
    """Write the recordings a bench would give for PLAN: one CSV per segment, the plan, and the
    true block's [instruments] tables (for reference)."""
    from strapdown import outputs
    from strapdown.calibration.plan import load_plan
    from strapdown.calibration.report import instruments_tables, toml_text
    from strapdown.calibration.simulate import block_of, recording_text, simulate_plan

    plan = load_plan(plan_file)
    if seed is not None and seed < 0:
        from strapdown.errors import InvalidInputError

        raise InvalidInputError(f"--seed must be a non-negative integer, got {seed}")
    plan.check_resources(output)
    recordings = simulate_plan(plan, seed=seed)
    true_block = block_of(plan.true if plan.true is not None else plan.nominal)
    with outputs.output_directory(output, force=force) as staging:
        for index, recording in enumerate(recordings):
            (staging / f"segment_{index:03d}.csv").write_text(
                recording_text(index, recording), encoding="utf-8"
            )
        (staging / "plan.toml").write_text(plan_file.read_text(encoding="utf-8"), "utf-8")
        tables = {"instruments": {"damping_ratio": 0.7, **instruments_tables(true_block)}}
        (staging / "true_instruments.toml").write_text(toml_text(tables), encoding="utf-8")
    samples = sum(r.t_s.shape[0] for r in recordings)
    Console().print(
        f"plan {plan.name}: {len(recordings)} segments, {samples} samples at {plan.rate_hz:g} Hz "
        f"written to {output}"
    )


@calibration_app.command("check")
def check(
    plan_file: PlanArgument,
    noise_std_rad: Annotated[
        float | None,
        typer.Option(
            "--noise-std-rad", help="Reading noise σ per sample (rad) [default: the plan's]."
        ),
    ] = None,
) -> None:
    """Predict the σ of every parameter from PLAN before anything is run (Fisher information
    at the nominal block) and name the parameters it cannot observe."""
    from strapdown.calibration.estimation import check_plan
    from strapdown.calibration.plan import load_plan
    from strapdown.errors import InvalidInputError

    if noise_std_rad is not None and not (math.isfinite(noise_std_rad) and noise_std_rad > 0):
        raise InvalidInputError(f"--noise-std-rad must be > 0 rad, got {noise_std_rad}")
    plan = load_plan(plan_file)
    result = check_plan(plan, noise_std_rad)
    table = Table(
        "instrument",
        "parameter",
        "unit",
        "nominal",
        "Fisher σ",
        "σ / scale",
        title=f"plan {plan.name}: predicted σ",
    )
    for p, sigma, relative in zip(result.table, result.sigma, result.relative_sigma, strict=True):
        table.add_row(
            p.instrument, p.symbol, p.unit, f"{p.nominal:.6g}", f"{sigma:.3e}", f"{relative:.2e}"
        )
    console = Console()
    console.print(table)
    if result.unobservable:
        console.print("unobservable with this plan: " + ", ".join(result.unobservable))
    if result.weak:
        console.print("weakly observable (σ > 5 % of scale): " + ", ".join(result.weak))


def calibrate(
    recordings: Annotated[
        list[Path],
        typer.Argument(
            metavar="RECORDINGS...",
            help="Recording CSV files (one per segment).",
            show_default=False,
        ),
    ],
    plan_file: Annotated[Path, typer.Option("--plan", help="The plan the recordings follow.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output folder.")],
    scenario: Annotated[
        str,
        typer.Option("--scenario", help="Scenario to write with the calibrated block."),
    ] = "launch",
    measured_table: Annotated[
        bool,
        typer.Option(
            "--measured-table",
            help="Refit each segment's table motion to the recorded table_angle_rad column "
            "instead of trusting the plan's commands.",
        ),
    ] = False,
    force: ForceOption = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Print nothing but errors.")] = False,
) -> None:
    """Estimate the instruments' ratios, biases, misalignments and dry friction from bench
    RECORDINGS of a plan; write the
    block as [instruments] tables (instruments.toml), a scenario with it (scenario.toml, for
    `strapdown run`), the parameter table, correlations, residual and Allan figures, and the
    Allan noise as [instrument_errors] tables (instrument_errors.toml)."""
    from strapdown import outputs
    from strapdown.calibration import figures
    from strapdown.calibration.allan import pickoff_noise_std_rad, static_allan_fits
    from strapdown.calibration.estimation import estimate
    from strapdown.calibration.plan import load_plan
    from strapdown.calibration.report import (
        calibrated_scenario_text,
        instruments_tables,
        parameter_rows,
        summary,
        toml_text,
    )
    from strapdown.calibration.simulate import read_recordings
    from strapdown.report import report_or_warning

    plan = load_plan(plan_file)
    data = read_recordings(recordings, plan)
    if measured_table:
        from strapdown.calibration.bench import measured_plan

        plan = measured_plan(plan, [r.t_s for r in data], [r.table_angle_rad for r in data])
    result = estimate(plan, data)
    fits = static_allan_fits(plan, data)
    scenario_text = calibrated_scenario_text(scenario, result.block, "calibrated")
    with outputs.output_directory(output, force=force) as staging:
        tables = {"instruments": {"damping_ratio": 0.7, **instruments_tables(result.block)}}
        (staging / "instruments.toml").write_text(toml_text(tables), encoding="utf-8")
        (staging / "scenario.toml").write_text(scenario_text, encoding="utf-8")
        rows = parameter_rows(result)
        outputs.write_table_csv(
            [{k: ("" if v is None else v) for k, v in row.items()} for row in rows],
            staging / "parameters.csv",
        )
        document = summary(result)
        document["allan"] = {
            name: {
                "random_walk_rad_sqrt_s": fit.random_walk,
                "bias_instability_rad": fit.bias_instability,
                "rate_random_walk_rad_per_sqrt_s": fit.rate_random_walk,
                "noise_std_rad": pickoff_noise_std_rad(fit),
            }
            for name, fit in fits.items()
        }
        outputs.write_json(document, staging / "calibration.json")
        figures.correlation_figure(result, staging / "correlation.png")
        figures.residual_figure(result, staging / "residuals.png")
        if fits:
            figures.allan_figure(fits, staging / "allan.png")
            # The Allan fits as the noise of the scenario's instrument-error model.
            noise = {
                name: {"noise_std_rad": pickoff_noise_std_rad(fit)} for name, fit in fits.items()
            }
            (staging / "instrument_errors.toml").write_text(
                toml_text({"instrument_errors": noise}), encoding="utf-8"
            )
        unreported = report_or_warning(staging)
    if unreported is not None:
        typer.echo(f"warning: {unreported}", err=True)
    if quiet:
        return
    table = Table(
        "instrument",
        "parameter",
        "unit",
        "nominal",
        "estimate",
        "σ",
        title=f"plan {plan.name}: estimates",
    )
    for row in rows:
        sigma = row["sigma"]
        table.add_row(
            row["instrument"],
            row["symbol"],
            row["unit"],
            f"{row['nominal']:.6g}",
            f"{row['estimate']:.8g}",
            "held (unobservable)" if sigma is None else f"{sigma:.3e}",
        )
    console = Console()
    console.print(table)
    for message in result.warnings:
        console.print(f"warning: {message}")
    console.print(
        f"{result.forward_runs} forward runs in {result.wall_time_s:.2f} s; written to {output}"
    )


calibration_app.command("estimate")(calibrate)

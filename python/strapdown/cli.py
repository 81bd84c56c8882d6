"""The ``strapdown`` command: list the ellipsoids and scenarios, show a scenario, run one
(``strapdown run paper`` is the paper's simulation, spec section 9) and compare the compensation
levels on it.

Exit codes: 0 on success, 2 on bad input (a one-paragraph message, no traceback), 1 on an internal
error.
"""

from __future__ import annotations

import contextlib
import datetime
import enum
import multiprocessing
import sys
import time
from collections.abc import Callable, Iterator
from multiprocessing.connection import Connection
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from strapdown import __version__, earth
from strapdown.errors import InternalError, InvalidInputError, StrapdownError

if TYPE_CHECKING:
    from strapdown.scenario import Scenario

app = typer.Typer(
    name="strapdown",
    help="Strapdown inertial navigation with spring-restrained rate gyros and pendulous "
    "accelerometers (Gordin & Kopysov, 2010).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
_stderr = Console(stderr=True)


def _show_version(value: bool) -> None:
    if value:
        typer.echo(f"strapdown {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_show_version, is_eager=True, help="Print the version and exit."
        ),
    ] = False,
) -> None:
    """Strapdown inertial navigation with spring-restrained rate gyros and pendulous
    accelerometers (Gordin & Kopysov, 2010)."""


@app.command("ellipsoids")
def ellipsoids() -> None:
    """List the preset ellipsoids (semi-axes in metres, a-axis longitude in degrees)."""
    table = Table("name", "a_m", "b_m", "c_m", "a_axis_longitude_deg", "biaxial")
    for shape in earth.ELLIPSOIDS.values():
        table.add_row(
            shape.name,
            f"{shape.a_m:.3f}",
            f"{shape.b_m:.3f}",
            f"{shape.c_m:.3f}",
            f"{shape.a_axis_longitude_deg:g}",
            "yes" if shape.is_biaxial else "no",
        )
    Console().print(table)


class LevelChoice(enum.StrEnum):
    """The compensation levels of spec section 4."""

    naive = "naive"
    paper = "paper"
    full = "full"


ScenarioArgument = Annotated[
    str,
    typer.Argument(
        metavar="SCENARIO_OR_FILE",
        help="A built-in scenario name (see `strapdown scenarios`) or a scenario TOML file.",
        show_default=False,
    ),
]
OutputOption = Annotated[
    Path | None,
    typer.Option(
        "-o",
        "--output",
        help="Output folder [default: runs/<scenario>-<UTC timestamp>].",
        show_default=False,
    ),
]
DurationOption = Annotated[
    float | None, typer.Option("--duration-s", help="Override sampling.duration_s (s).")
]
RateOption = Annotated[
    float | None, typer.Option("--rate-hz", help="Override sampling.rate_hz (Hz).")
]
ForceOption = Annotated[
    bool, typer.Option("--force", help="Replace the output folder if it exists.")
]
QuietOption = Annotated[
    bool, typer.Option("--quiet", "-q", help="Print nothing but errors; no progress bar.")
]


class _Stages:
    """Times each stage of a command and shows a progress bar of the stages done."""

    def __init__(self, progress: Progress, total: int) -> None:
        self._progress = progress
        self._task = progress.add_task("starting", total=total)
        self.seconds: dict[str, float] = {}

    @contextlib.contextmanager
    def stage(self, name: str) -> Iterator[None]:
        self._progress.update(self._task, description=name, refresh=True)
        start = time.perf_counter()
        yield
        self.seconds[name] = round(time.perf_counter() - start, 4)
        self._progress.update(self._task, advance=1, refresh=True)


def _progress(quiet: bool) -> Progress:
    # No refresh thread (auto_refresh=False): the figures are drawn in a forked process, and
    # forking a process that runs threads can deadlock the child.
    return Progress(
        TextColumn("{task.description:<14}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        console=_stderr,
        transient=True,
        disable=quiet,
        auto_refresh=False,
    )


def _report_to(sender: Connection, action: Callable[[], object]) -> None:
    start = time.perf_counter()
    try:
        action()
        sender.send(("done", time.perf_counter() - start))
    except BaseException as error:  # sent to the parent, which raises it as an InternalError
        sender.send(("failed", f"{type(error).__name__}: {error}"))
    finally:
        sender.close()


class _Background:
    """``action`` in a forked child process, so that the figures are drawn while this process
    writes the data files (the paper run has two busy stages of about a second each). Without
    ``fork`` (Windows, macOS) the action runs when :meth:`wait` is called."""

    def __init__(self, action: Callable[[], object]) -> None:
        self._action = action
        self._process: Any = None
        if "fork" in multiprocessing.get_all_start_methods():
            context = multiprocessing.get_context("fork")
            self._receiver, sender = context.Pipe(duplex=False)
            self._process = context.Process(target=_report_to, args=(sender, action), daemon=True)
            self._process.start()
            sender.close()

    def wait(self) -> float:
        """Seconds the action took; its failure raises :class:`InternalError`."""
        if self._process is None:
            start = time.perf_counter()
            self._action()
            return time.perf_counter() - start
        try:
            outcome, value = self._receiver.recv()
        except EOFError:
            outcome, value = "failed", f"the process ended with exit code {self._process.exitcode}"
        self._process.join()
        if outcome == "failed":
            raise InternalError(f"drawing the figures failed: {value}")
        seconds: float = value
        return seconds

    def stop(self) -> None:
        """End the child if it still runs (this process failed or was interrupted)."""
        if self._process is not None and self._process.is_alive():
            self._process.terminate()
            self._process.join()


def _draw_run_figures(result: Any, folder: Path, *, with_errors: bool = False) -> None:
    # Imported here, in the drawing process: matplotlib's half-second import then overlaps the
    # data files instead of delaying them.
    from strapdown import plots

    plots.run_figures(result, folder)
    if with_errors:
        plots.error_figures(result, folder)


@contextlib.contextmanager
def _in_background(action: Callable[[], object]) -> Iterator[_Background]:
    background = _Background(action)
    try:
        yield background
    finally:
        background.stop()


def _load(
    scenario_or_file: str,
    *,
    level: LevelChoice | None = None,
    duration_s: float | None = None,
    rate_hz: float | None = None,
) -> Scenario:
    from strapdown.scenario import load_scenario

    scenario = load_scenario(scenario_or_file)
    return scenario.with_overrides(
        level=level.value if level is not None else None, duration_s=duration_s, rate_hz=rate_hz
    )


def _default_folder(scenario: Scenario, kind: str = "") -> Path:
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%SZ")
    return Path("runs") / f"{scenario.name}{kind}-{stamp}"


@app.command("scenarios")
def scenarios() -> None:
    """List the built-in scenarios."""
    from strapdown.scenario import builtin_scenarios, load_scenario

    table = Table("name", "description")
    for name in builtin_scenarios():
        table.add_row(name, load_scenario(name).description)
    Console().print(table)


@app.command("show")
def show(scenario: ScenarioArgument) -> None:
    """Print a built-in scenario's TOML (comments included), to copy and edit."""
    from strapdown.scenario import builtin_text, load_scenario

    if Path(scenario).suffix == ".toml" or "/" in scenario:
        load_scenario(scenario)
        typer.echo(Path(scenario).read_text(encoding="utf-8"), nl=False)
    else:
        typer.echo(builtin_text(scenario), nl=False)


def _metadata(scenario: Scenario, source: str, stages: _Stages, started: float) -> dict[str, Any]:
    return {
        "strapdown_version": __version__,
        "scenario": scenario.name,
        "scenario_source": source,
        "scenario_digest": scenario.digest,
        "level": scenario.compensation.level,
        "duration_s": scenario.sampling.duration_s,
        "rate_hz": scenario.sampling.rate_hz,
        "decimation": scenario.outputs.decimation,
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "stage_wall_time_s": dict(stages.seconds),
        "wall_time_s": round(time.perf_counter() - started, 4),
    }


@app.command("run")
def run(
    scenario_or_file: ScenarioArgument,
    output: OutputOption = None,
    level: Annotated[
        LevelChoice | None,
        typer.Option("--level", help="Override compensation.level.", show_default=False),
    ] = None,
    duration_s: DurationOption = None,
    rate_hz: RateOption = None,
    force: ForceOption = False,
    quiet: QuietOption = False,
) -> None:
    """Run a scenario and write its result files and figures.

    Writes trajectory.csv, trajectory.mat, trajectory.nc, summary.json and six figures into one
    folder, which appears only when complete; a [truth] scenario also errors.csv and figures of
    the attitude, velocity and position errors against the truth.
    """
    from strapdown import outputs
    from strapdown.simulation import simulate

    started = time.perf_counter()
    with _progress(quiet) as progress:
        stages = _Stages(progress, total=8)
        with stages.stage("scenario"):
            scenario = _load(scenario_or_file, level=level, duration_s=duration_s, rate_hz=rate_hz)
        folder = output if output is not None else _default_folder(scenario)
        with outputs.output_directory(folder, force=force) as staging:
            with stages.stage("navigation"):
                result = simulate(scenario)
            wanted = scenario.outputs
            is_truth = scenario.truth is not None
            draw: Callable[[], object] = (
                (lambda: _draw_run_figures(result, staging, with_errors=is_truth))
                if wanted.figures
                else (lambda: None)
            )
            with _in_background(draw) as figures:
                with stages.stage("csv"):
                    if wanted.csv:
                        outputs.write_csv(result, staging / "trajectory.csv")
                with stages.stage("mat"):
                    if wanted.mat:
                        outputs.write_mat(result, staging / "trajectory.mat")
                with stages.stage("netcdf"):
                    if wanted.netcdf:
                        outputs.write_netcdf(result, staging / "trajectory.nc")
                with stages.stage("errors"):
                    if is_truth:
                        outputs.write_errors_csv(result, staging / "errors.csv")
                with stages.stage("figures_wait"):
                    stages.seconds["figures_in_parallel"] = round(figures.wait(), 4)
            with stages.stage("summary"):
                summary = outputs.summarize(
                    result, **_metadata(scenario, scenario_or_file, stages, started)
                )
                outputs.write_json(summary, staging / "summary.json")
    if not quiet and scenario.truth is not None:
        Console().print(
            f"errors against the truth at the end: attitude "
            f"{float(result['attitude_error_norm_rad'][-1]):.3e} rad, velocity "
            f"{float(result['velocity_error_norm_m_s'][-1]):.3e} m/s, position "
            f"{float(result['position_error_norm_m'][-1]):.3e} m"
        )
    if not quiet:
        final = summary["final_state"]
        Console().print(
            f"{scenario.name} (level {scenario.compensation.level}, "
            f"{summary['samples']} samples): final r_I = "
            f"{', '.join(f'{x:.6g}' for x in final['r_i_m'])} m, height "
            f"{final['height_m']:.6g} m; written to {folder} "
            f"in {time.perf_counter() - started:.2f} s"
        )


@app.command("compare")
def compare(
    scenario_or_file: ScenarioArgument,
    output: OutputOption = None,
    duration_s: DurationOption = None,
    rate_hz: RateOption = None,
    force: ForceOption = False,
    quiet: QuietOption = False,
) -> None:
    """Compare the naive, paper and full levels on a scenario's angles.

    Writes comparison.csv and figures of each level's difference from full in ω, W, velocity and
    position. A [truth] scenario writes instead the final and largest errors against the truth
    per level with the ratios naive/paper and naive/full, and figures of the errors at each
    level.
    """
    from strapdown import outputs, plots, simulation

    with _progress(quiet) as progress:
        stages = _Stages(progress, total=4)
        with stages.stage("scenario"):
            scenario = _load(scenario_or_file, duration_s=duration_s, rate_hz=rate_hz)
        folder = output if output is not None else _default_folder(scenario, "-compare")
        if scenario.truth is not None:
            _compare_against_truth(scenario, folder, stages, force=force, quiet=quiet)
            return
        with outputs.output_directory(folder, force=force) as staging:
            with stages.stage("navigation"):
                runs = simulation.compare(scenario)
            with stages.stage("table"):
                rows = simulation.comparison_table(runs)
                outputs.write_table_csv(rows, staging / "comparison.csv")
            with stages.stage("figures"):
                plots.comparison_figures(runs, staging)
    if not quiet:
        table = Table(
            "level",
            "max |Δω|, rad/s",
            "max |ΔW|, m/s²",
            "max |ΔV|, m/s",
            "max |Δr|, m",
            "final |Δr|, m",
            title=f"{scenario.name}: difference of each level from level full",
        )
        for row in rows:
            table.add_row(
                row["level"],
                *(
                    f"{row[key]:.3e}"
                    for key in (
                        "max_abs_d_omega_rad_s",
                        "max_abs_d_w_m_s2",
                        "max_abs_d_v_m_s",
                        "max_abs_d_r_m",
                        "final_d_r_m",
                    )
                ),
            )
        console = Console()
        console.print(table)
        console.print(f"written to {folder}")


def _compare_against_truth(
    scenario: Scenario, folder: Path, stages: _Stages, *, force: bool, quiet: bool
) -> None:
    from strapdown import outputs, plots, simulation

    with outputs.output_directory(folder, force=force) as staging:
        with stages.stage("navigation"):
            comparison = simulation.truth_comparison(scenario)
        rows = comparison.table()
        with stages.stage("table"):
            outputs.write_table_csv([row._asdict() for row in rows], staging / "comparison.csv")
        with stages.stage("figures"):
            plots.level_error_figures(comparison.runs, staging)
    if quiet:
        return
    table = Table(
        "level",
        "final |δθ|, rad",
        "max |δθ|, rad",
        "final |δV|, m/s",
        "max |δV|, m/s",
        "final |δr|, m",
        "max |δr|, m",
        title=f"{scenario.name}: errors against the truth (final and largest norms)",
    )
    for row in rows:
        table.add_row(row.level, *(f"{value:.2e}" for value in row[1:]))
    console = Console()
    console.print(table)
    console.print(f"written to {folder}")


@app.command("montecarlo")
def montecarlo(
    scenario: ScenarioArgument,
    output: Annotated[Path, typer.Option("-o", "--output", help="Output folder.")],
    runs: Annotated[int | None, typer.Option("--runs", min=1, help="Runs N.")] = None,
    seed: Annotated[int | None, typer.Option("--seed", min=0, help="Seed.")] = None,
    workers: Annotated[
        int | None, typer.Option("--workers", min=1, help="LocalCluster workers.")
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="Dask scheduler address.")
    ] = None,
    threads: Annotated[int, typer.Option("--threads", min=1, help="In-process threads.")] = 1,
    resume: Annotated[
        bool, typer.Option("--resume", help="Compute only the missing runs.")
    ] = False,
    budget: Annotated[bool, typer.Option("--budget", help="Each error source alone too.")] = False,
    figures: Annotated[bool, typer.Option("--figures/--no-figures", help="Draw figures.")] = True,
) -> None:
    """Monte Carlo error budget of a [truth] scenario's [monte_carlo] table (issue 14)."""
    from strapdown.montecarlo_cli import run_montecarlo

    run_montecarlo(
        scenario,
        runs=runs,
        seed=seed,
        workers=workers,
        scheduler=scheduler,
        threads=threads,
        output=output,
        resume=resume,
        budget=budget,
        figures=figures,
    )


def main() -> None:
    """Entry point of the ``strapdown`` command."""
    try:
        app(standalone_mode=True)
    except InvalidInputError as error:
        _stderr.print(f"[bold red]error:[/] {error}", highlight=False)
        sys.exit(2)
    except StrapdownError as error:
        _stderr.print(f"[bold red]internal error:[/] {error}", highlight=False)
        sys.exit(1)

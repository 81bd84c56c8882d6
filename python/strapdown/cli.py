"""The ``strapdown`` command: list the ellipsoids and scenarios, show a scenario, run one
(``strapdown run paper`` is the paper's simulation, spec section 9) and compare the compensation
levels on it.

Exit codes (README "Exit codes"): 0 success; 2 bad input, including an output path that cannot be
used (a one-line message naming the key, path or value, no traceback); 3 a run stopped by its
numerics (divergence, a sample that cannot be compensated) after writing the samples before the
stop, marked ``status: stopped`` in ``summary.json``; 1 a failing environment (a full disk) or an
internal error. Everything the user typed is printed literally (no rich markup).
"""

from __future__ import annotations

import contextlib
import ctypes
import datetime
import enum
import importlib
import io
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from multiprocessing.connection import Connection
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, TypeVar

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table
from rich.text import Text

from strapdown import __version__, earth
from strapdown.errors import (
    InternalError,
    InvalidInputError,
    OutputError,
    RunStoppedError,
    StrapdownError,
)

if TYPE_CHECKING:
    from strapdown.scenario import Scenario

app = typer.Typer(
    name="strapdown",
    help="Strapdown inertial navigation with spring-restrained rate gyros and pendulous "
    "accelerometers (Gordin & Kopysov, 2010).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _console(*, stderr: bool = False) -> Console:
    """A console that prints text literally: no rich markup, emoji codes or highlighting, so a
    path such as ``runs/[red]x`` or a table name such as ``[truth]`` appears as typed; long lines
    are not broken (a path stays on one line, to copy)."""
    return Console(stderr=stderr, markup=False, emoji=False, highlight=False, soft_wrap=True)


_stderr = _console(stderr=True)


def _print_error(label: str, error: BaseException | str, style: str = "bold red") -> None:
    line = Text(f"{label}:", style=style)
    line.append(f" {error}")
    _stderr.print(line)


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
    _console().print(table)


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


def _die_with_parent(parent_pid: int) -> None:
    """In a forked child: be killed when the parent dies (Linux ``PR_SET_PDEATHSIG``), and end
    now if the parent died before that was set. Elsewhere the parent's ``stop`` must do."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent_pid:
        os._exit(1)


_PR_SET_PDEATHSIG = 1
_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _report_to(sender: Connection, action: Callable[[], object], parent_pid: int) -> None:
    _die_with_parent(parent_pid)
    for number in _STOP_SIGNALS:  # the parent's handlers are not for the child
        signal.signal(number, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)
    start = time.perf_counter()
    try:
        action()
        sender.send(("done", time.perf_counter() - start))
    except OutputError as error:  # a full disk: the parent raises it as it is
        sender.send(("output-failed", str(error)))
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
            self._process = context.Process(
                target=_report_to, args=(sender, action, os.getpid()), daemon=True
            )
            # No SIGINT/SIGTERM handler may run inside fork's hooks, which swallow exceptions:
            # held back until the child exists (the child unblocks them for itself).
            signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
            try:
                self._process.start()
            finally:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)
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
        if outcome == "output-failed":
            raise OutputError(value)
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


_FIGURE_MODULES = ("strapdown.plots",)
"""What the figures process needs (matplotlib): imported while the run navigates, so that the
process forked after the navigation starts drawing at once; see :func:`_preload`."""

_FILE_MODULES = ("h5netcdf", "scipy.io")
"""What trajectory.nc and trajectory.mat need: imported while trajectory.csv is formatted in
compiled code without the GIL; see :func:`_preload`."""


def _preload(names: tuple[str, ...]) -> threading.Thread:
    """Import ``names`` in a thread while this one runs compiled code without the GIL (the
    navigation, the CSV formatting), on the other core: the imports leave the run's critical
    path. A thread started before the figures process is forked is joined before the fork (a
    fork must not copy a running thread). A module that fails to import here fails again, with
    its message, where it is used."""

    def load() -> None:
        for name in names:
            with contextlib.suppress(Exception):
                importlib.import_module(name)

    thread = threading.Thread(target=load, name="strapdown-preload", daemon=True)
    thread.start()
    return thread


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
    decimation: int | None = None,
) -> Scenario:
    from strapdown.scenario import load_scenario

    scenario = load_scenario(scenario_or_file)
    return scenario.with_overrides(
        level=level.value if level is not None else None,
        duration_s=duration_s,
        rate_hz=rate_hz,
        decimation=decimation,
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
    _console().print(table)


@app.command("show")
def show(scenario: ScenarioArgument) -> None:
    """Print a built-in scenario's TOML (comments included), to copy and edit."""
    from strapdown.scenario import builtin_text, load_scenario

    if scenario in ("process-imu", "process-angles"):  # issue 13: commented process configs
        from strapdown.processing import example_text

        typer.echo(example_text(scenario), nl=False)
        return
    if Path(scenario).suffix == ".toml" or "/" in scenario:
        load_scenario(scenario)
        typer.echo(Path(scenario).read_text(encoding="utf-8"), nl=False)
    else:
        typer.echo(builtin_text(scenario), nl=False)


def _warn_about_flags(result: Any) -> None:
    """One warning line per flag kind the run set, then one per instrument flagged (which one is
    saturated or stuck): how many samples, and the first time."""
    from strapdown import outputs

    lines = [
        f"{count} samples flagged {name}, the first at t = {first_t_s:g} s (summary.json "
        "flagged_samples; shaded on the figures)"
        for name, (count, first_t_s) in outputs.flag_report(result).items()
    ] + [
        f"{name}: {count} samples, the first at t = {first_t_s:g} s (summary.json "
        "flagged_instruments)"
        for name, (count, first_t_s) in outputs.instrument_flag_report(result).items()
    ]
    for line in lines:
        _print_error("warning", line, style="bold yellow")


class StoppedRunError(Exception):
    """A run stopped by the numerics (exit code 3) after its samples so far were written."""

    def __init__(self, stop: RunStoppedError, samples: int, folder: Path) -> None:
        super().__init__(
            f"{stop}. The {samples} samples before the stop are written to {folder} "
            "(summary.json: status 'stopped' and the reason)"
        )


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived: the command cleans up (no folder is left) and exits with
    128 + the signal number. Not a KeyboardInterrupt, which click would turn into exit 1."""

    def __init__(self, number: int) -> None:
        super().__init__(signal.Signals(number).name)
        self.number = number


_received: list[int] = []
"""Signals received: raising from the handler can land in a place that swallows exceptions
(a ``__del__``, an at-fork hook), so the run also checks this before it finishes."""


_stop_requested = threading.Event()
"""Set by a signal: the run's worker thread stops at its next chunk (strapdown.pipeline)."""


def _on_signal(number: int, frame: object) -> None:
    _received.append(number)
    _stop_requested.set()
    raise Interrupted(number)


def _check_interrupted() -> None:
    """Raises :class:`Interrupted` if a signal arrived whose exception was swallowed."""
    if _received:
        raise Interrupted(_received[0])


_finished = threading.Event()
"""Set by a command whose files are complete and closed and whose child processes have ended
(``run``): :func:`main` then ends the process with ``os._exit`` once the output streams are
flushed, instead of tearing down the interpreter, which with xarray, matplotlib and scipy
loaded costs about 0.3 s of the paper run's critical path and leaves nothing to clean up."""


_T = TypeVar("_T")
_WORKER_GRACE_S = 0.1


def _interruptible(action: Callable[[], _T]) -> _T:
    """``action()`` in a worker thread while this (main) thread waits in short steps, so that
    SIGINT and SIGTERM act within a fraction of a second even while one long call into the core
    runs. On a signal the worker is left to end with the process (a daemon thread)."""
    outcome: list[Any] = []

    def work() -> None:
        try:
            outcome.append((True, action()))
        except BaseException as error:  # raised again in the main thread
            outcome.append((False, error))

    worker = threading.Thread(target=work, name="strapdown-run", daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(0.1)
    except Interrupted:
        # The pipeline sees the request between chunks (a fraction of a second): let it end
        # before the folder is cleaned up, so that nothing writes into it afterwards.
        _stop_requested.set()
        worker.join(_WORKER_GRACE_S)
        raise
    succeeded, value = outcome[0]
    if not succeeded:
        raise value
    result: _T = value
    return result


def _simulate_or_stop(scenario: Scenario) -> tuple[Any, RunStoppedError | None]:
    """The run's result, or, if the numerics stopped it part-way, the samples before the stop
    (:attr:`RunStoppedError.partial`, with the sensor angles of an [angles] scenario) and why."""
    from strapdown import simulation

    try:
        return _interruptible(
            lambda: simulation.simulate(scenario, stop_event=_stop_requested)
        ), None
    except RunStoppedError as error:
        partial: Any = error.partial
        if not hasattr(partial, "data_vars") or partial.sizes.get("time", 0) == 0:
            raise  # nothing to keep (or a batch's list): reported as it is
        if scenario.angles is not None:
            partial = simulation._with_angles_and_provenance(partial, scenario)
        return partial, error


def _status(stop: RunStoppedError | None) -> dict[str, Any]:
    """``status`` of summary.json and, for a stopped run, the reason: its ``kind``, the input
    ``sample`` and ``time_s`` where it stopped (null where the error does not know them) and the
    message."""
    if stop is None:
        return {"status": "complete"}
    reason = {
        "kind": stop.kind or None,
        "sample": stop.sample if stop.sample >= 0 else None,
        "time_s": stop.time_s if math.isfinite(stop.time_s) else None,
        "message": str(stop),
    }
    return {"status": "stopped", "stop_reason": reason}


def _metadata(
    scenario: Scenario, source: str, stages: _Stages, started: float, plan: Any
) -> dict[str, Any]:
    return {
        "run_plan": plan.description(),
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


def _checked_plan(
    scenario: Scenario, folder: Path | None, *, every_level: bool = False, plan: Any = None
) -> Any:
    """The scenario's run plan (or ``plan`` again), refused (exit 2) if its kept output cannot
    fit in memory, or, given ``folder`` (the claimed staging folder, so that a path that cannot
    be used is reported first by the output folder's own check), in its free disk space."""
    from strapdown import pipeline, simulation
    from strapdown.sensors import LEVELS

    if plan is None:
        plan = simulation.plan(scenario, levels=LEVELS if every_level else None)
    pipeline.check_resources(plan, folder)
    return plan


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
    decimation: Annotated[
        int | None,
        typer.Option(
            "--decimation",
            help="Override outputs.decimation (keep every N-th sample, and the last).",
            show_default=False,
        ),
    ] = None,
    force: ForceOption = False,
    quiet: QuietOption = False,
) -> None:
    """Run a scenario and write its result files and figures.

    Writes trajectory.csv, trajectory.mat, trajectory.nc, summary.json and six figures into one
    folder, which appears only when complete; a [truth] scenario also errors.csv and figures of
    the attitude, velocity and position errors against the truth.
    """
    from strapdown import outputs, report

    started = time.perf_counter()
    with _progress(quiet) as progress:
        stages = _Stages(progress, total=8)
        with stages.stage("scenario"):
            scenario = _load(
                scenario_or_file,
                level=level,
                duration_s=duration_s,
                rate_hz=rate_hz,
                decimation=decimation,
            )
        folder = output if output is not None else _default_folder(scenario)
        plan = _checked_plan(scenario, None)
        with outputs.output_directory(folder, force=force) as staging:
            _checked_plan(scenario, staging, plan=plan)
            with stages.stage("navigation"):
                preloading = _preload(_FIGURE_MODULES)
                result, stop = _simulate_or_stop(scenario)
                preloading.join()
            wanted = scenario.outputs
            is_truth = scenario.truth is not None and stop is None
            draw: Callable[[], object] = (
                (lambda: _draw_run_figures(result, staging, with_errors=is_truth))
                if wanted.figures
                else (lambda: None)
            )
            with _in_background(draw) as figures:
                preloading = _preload(_FILE_MODULES)
                with stages.stage("csv"):
                    if wanted.csv:
                        outputs.write_csv(result, staging / "trajectory.csv")
                preloading.join()
                with stages.stage("mat"):
                    if wanted.mat:
                        outputs.write_mat(result, staging / "trajectory.mat")
                with stages.stage("netcdf"):
                    if wanted.netcdf:
                        outputs.write_netcdf(result, staging / "trajectory.nc")
                with stages.stage("errors"):
                    if is_truth:
                        outputs.write_errors_csv(result, staging / "errors.csv")
                with stages.stage("summary"):  # its numbers, while the figures are drawn
                    summary = outputs.summarize(result)
                with stages.stage("figures_wait"):
                    stages.seconds["figures_in_parallel"] = round(figures.wait(), 4)
            _check_interrupted()
            summary["metadata"] = _metadata(scenario, scenario_or_file, stages, started, plan)
            summary.update(_status(stop))
            outputs.write_json(summary, staging / "summary.json")
            unreported = report.add_report(
                staging, scenario_or_file, scenario, command="run", dataset=result
            )
            _check_interrupted()  # the last moment before the folder appears
    _warn_unreported(unreported)
    if not quiet:
        _warn_about_flags(result)
    if stop is not None:
        raise StoppedRunError(stop, summary["samples"], folder)
    if not quiet and scenario.truth is not None:
        _console().print(
            f"errors against the truth at the end: attitude "
            f"{float(result['attitude_error_norm_rad'][-1]):.3e} rad, velocity "
            f"{float(result['velocity_error_norm_m_s'][-1]):.3e} m/s, position "
            f"{float(result['position_error_norm_m'][-1]):.3e} m"
        )
    if not quiet:
        final = summary["final_state"]
        _console().print(
            f"{scenario.name} (level {scenario.compensation.level}, "
            f"{summary['samples']} samples): final r_I = "
            f"{', '.join(f'{x:.6g}' for x in final['r_i_m'])} m, height "
            f"{final['height_m']:.6g} m; written to {folder} "
            f"in {time.perf_counter() - started:.2f} s"
        )
    _finished.set()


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
    from strapdown import outputs, plots, report, simulation

    with _progress(quiet) as progress:
        stages = _Stages(progress, total=4)
        with stages.stage("scenario"):
            scenario = _load(scenario_or_file, duration_s=duration_s, rate_hz=rate_hz)
        folder = output if output is not None else _default_folder(scenario, "-compare")
        if scenario.truth is not None:
            _compare_against_truth(
                scenario, folder, stages, force=force, quiet=quiet, source=scenario_or_file
            )
            return
        plan = _checked_plan(scenario, None, every_level=True)
        with outputs.output_directory(folder, force=force) as staging:
            _checked_plan(scenario, staging, plan=plan)
            with stages.stage("navigation"):
                runs = simulation.compare(scenario)
                stacked = runs.stacked()
            with stages.stage("table"):
                rows = simulation.comparison_table(runs)
                outputs.write_table_csv(rows, staging / "comparison.csv")
            with stages.stage("figures"):
                plots.comparison_figures(stacked, staging)
            unreported = report.add_report(
                staging,
                scenario_or_file,
                scenario,
                command="compare",
                charts=report.comparison_charts(stacked),
            )
    _warn_unreported(unreported)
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
        console = _console()
        console.print(table)
        console.print(f"written to {folder}")


def _compare_against_truth(
    scenario: Scenario, folder: Path, stages: _Stages, *, force: bool, quiet: bool, source: str
) -> None:
    from strapdown import outputs, plots, report, simulation

    plan = _checked_plan(scenario, None, every_level=True)
    with outputs.output_directory(folder, force=force) as staging:
        _checked_plan(scenario, staging, plan=plan)
        with stages.stage("navigation"):
            comparison = simulation.truth_comparison(scenario)
        rows = comparison.table()
        with stages.stage("table"):
            outputs.write_table_csv([row._asdict() for row in rows], staging / "comparison.csv")
        with stages.stage("figures"):
            plots.level_error_figures(comparison.runs, staging)
        unreported = report.add_report(
            staging,
            source,
            scenario,
            command="compare",
            charts=report.level_error_charts(comparison.runs),
        )
    _warn_unreported(unreported)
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
    console = _console()
    console.print(table)
    console.print(f"written to {folder}")


def _warn_unreported(warning: str | None) -> None:
    """Print why report.html is missing (the run's other files are complete); even with -q."""
    if warning is not None:
        _print_error("warning", warning, style="bold yellow")


@app.command("report")
def report_command(
    folder: Annotated[
        Path,
        typer.Argument(help="A result folder of `strapdown run` or `strapdown compare`."),
    ],
) -> None:
    """Write report.html into an existing result folder: one self-contained page with the
    summary, interactive figures, tables and scenario text, readable offline."""
    from strapdown.report import write_report

    written = write_report(folder)
    _console().print(f"written {written}")


@app.command("export-fmu")
def export_fmu(
    output: Annotated[Path, typer.Option("--output", "-o", help="The .fmu file to write.")],
    model: Annotated[
        str, typer.Option("--model", help="navigation (the computer) or instruments.")
    ] = "navigation",
    scenario: Annotated[
        str | None, typer.Option("--scenario", "-c", help="Scenario (name or TOML file).")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace the file if it exists.")] = False,
) -> None:
    """Write an FMI 2.0 co-simulation FMU for this platform (docs/embedding.md)."""
    from strapdown.fmu import export_command

    typer.echo(export_command(output, model, scenario, force))


def _register_calibration() -> None:
    # Issue 15: the bodies live in strapdown.calibration.command.
    from strapdown.calibration.command import calibrate, calibration_app

    app.add_typer(calibration_app, name="calibration")
    app.command("calibrate")(calibrate)


_register_calibration()


@app.command("process")
def process(
    log: Annotated[Path, typer.Argument(help="The recorded log (CSV, Parquet, HDF5, .mat).")],
    config: Annotated[Path, typer.Option("-c", "--config", help="The process CONFIG.toml.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output folder.")],
    force: ForceOption = False,
    quiet: QuietOption = False,
) -> None:
    """Navigate a recorded log (issue 13; `strapdown show process-imu` for a config)."""
    from strapdown.process_cli import process_command

    process_command(log, config, output, force=force, quiet=quiet)


def _tolerant_streams() -> None:
    """Characters the terminal's encoding lacks (``PYTHONIOENCODING=ascii``) are written as
    escapes instead of raising ``UnicodeEncodeError``."""
    for stream in (sys.stdout, sys.stderr):
        if isinstance(stream, io.TextIOWrapper):
            stream.reconfigure(errors="backslashreplace")


def _os_error_text(error: OSError) -> str:
    reason = error.strerror or str(error)
    return f"{error.filename!r}: {reason}" if error.filename else reason


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: Any = None,
    line: str | None = None,
) -> None:
    """A warning as one line, ``warning: <message>``, without the Python source line."""
    _print_error("warning", str(message), style="bold yellow")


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
    threads: Annotated[int, typer.Option("--threads", min=1, help="In-process rayon threads.")] = 1,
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


def _exit_now(code: int) -> None:
    """Ends the process at once with ``code`` once the output streams are flushed: a normal
    exit would first tear down the interpreter, which with the run's worker thread still inside
    the core took a second or more (issue 12, defect 6: act on Ctrl-C within 1 s; the output
    folder is removed first), and after a complete run about 0.3 s (see :data:`_finished`)."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):
            stream.flush()
    os._exit(code)


def main() -> None:
    """Entry point of the ``strapdown`` command; exit codes in the module note."""
    _tolerant_streams()
    warnings.showwarning = _show_warning
    for number in _STOP_SIGNALS:
        signal.signal(number, _on_signal)
    try:
        app(standalone_mode=True)
    except SystemExit as ending:
        if _finished.is_set() and not ending.code:
            _exit_now(0)
        raise
    except Interrupted as interruption:
        _print_error("interrupted", f"{interruption}; no output folder was written")
        _exit_now(128 + interruption.number)
    except InvalidInputError as error:
        _print_error("error", error)
        sys.exit(2)
    except StoppedRunError as error:
        _print_error("stopped", error)
        sys.exit(3)
    except RunStoppedError as error:  # compare, or a stop before the first sample
        _print_error("stopped", f"{error}. No result files were written")
        sys.exit(3)
    except OutputError as error:
        _print_error("error", error)
        sys.exit(1)
    except OSError as error:  # the environment failed outside the result files
        _print_error("error", _os_error_text(error))
        sys.exit(1)
    except StrapdownError as error:
        _print_error("internal error", error)
        sys.exit(1)

"""The body of ``strapdown process LOG -c CONFIG.toml -o DIR`` (issue 13, item 5): navigate a
recorded log (:func:`strapdown.processing.run`) and write the same files as ``strapdown run``
(``trajectory.csv``, ``.mat``, ``.nc``, the figures, ``summary.json``, ``report.html``) into
``DIR``, which appears only when complete (:func:`strapdown.outputs.output_directory`). A log
split at its gaps (``time.gap_policy = "split"``) writes one folder ``segment-NNN`` per segment
inside ``DIR`` and an index ``summary.json`` at the top. The defaults in force (the real-data
defaults among them) are printed and written to ``summary.json``; the progress bar shows the
ETA from the bytes read.
"""

from __future__ import annotations

import dataclasses
import datetime
import time
from pathlib import Path
from typing import Any

import xarray as xr
from rich.progress import (
    BarColumn,
    Progress,
    TaskProgressColumn,
    TextColumn,
    TimeRemainingColumn,
)

from strapdown import __version__, outputs
from strapdown.errors import RunStoppedError
from strapdown.processing import (
    CONTEXT_DEFAULTS,
    ProcessConfig,
    ProcessRun,
    defaults_in_force,
    load_config,
    run,
)

__all__ = ["process_command"]


def _write_folder(
    result: xr.Dataset, folder: Path, config: ProcessConfig, metadata: dict[str, Any]
) -> dict[str, Any]:
    """The run's files of one segment into ``folder``; returns its summary."""
    from strapdown import plots

    wanted = config.outputs
    if wanted.csv:
        outputs.write_csv(result, folder / "trajectory.csv")
    if wanted.mat:
        outputs.write_mat(result, folder / "trajectory.mat")
    if wanted.netcdf:
        outputs.write_netcdf(result, folder / "trajectory.nc")
    if wanted.figures:
        plots.run_figures(result, folder)
    summary = outputs.summarize(result, **metadata)
    summary["status"] = "complete"
    outputs.write_json(summary, folder / "summary.json")
    return summary


def _gap_records(outcome: ProcessRun) -> list[dict[str, Any]]:
    return [dataclasses.asdict(gap) for gap in outcome.gaps]


def _bytes_progress(quiet: bool) -> Progress:
    from strapdown.cli import _stderr

    return Progress(
        TextColumn("{task.description:<10}"),
        BarColumn(),
        TaskProgressColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=_stderr,
        transient=True,
        disable=quiet,
        auto_refresh=False,
    )


def process_command(
    log: Path, config_path: Path, output: Path, *, force: bool, quiet: bool
) -> dict[str, Any]:
    """Runs ``strapdown process`` and returns the top-level summary (module note)."""
    from strapdown import report
    from strapdown.cli import StoppedRunError, _check_interrupted, _console, _warn_about_flags

    started = time.perf_counter()
    config = load_config(config_path)
    console = _console()
    if not quiet:
        console.print(f"{config.name}: defaults in force (summary.json defaults):")
        for key, value in defaults_in_force(config, log).items():
            why = CONTEXT_DEFAULTS.get(key)
            console.print(f"  {key} = {value!r}" + (f"  ({why})" if why else ""))
    stop: RunStoppedError | None = None
    with outputs.output_directory(output, force=force) as staging:
        with _bytes_progress(quiet) as bar:
            task = bar.add_task("reading", total=max(log.stat().st_size if log.exists() else 1, 1))

            def advance(done: int, total: int) -> None:
                bar.update(task, completed=done, total=max(total, 1), refresh=True)
                _check_interrupted()

            navigation_started = time.perf_counter()
            try:
                outcome = run(log, config, progress=advance)
            except RunStoppedError as error:
                partial = error.partial
                if not hasattr(partial, "data_vars") or partial.sizes.get("time", 0) == 0:
                    raise
                stop = error
                outcome = ProcessRun([partial], [], -1, defaults_in_force(config, log))
            navigation_s = time.perf_counter() - navigation_started
        metadata: dict[str, Any] = {
            "command": "process",
            "strapdown_version": __version__,
            "scenario": config.name,
            "log": str(log),
            "config_source": str(config_path),
            "kind": config.input.kind,
            "input": "increments" if config.input.increments else config.input.kind,
            "level": config.compensation.level if config.input.kind == "angles" else None,
            "rows_read": outcome.rows,
            "defaults": outcome.defaults,
            "gap_policy": config.time.gap_policy,
            "gaps": _gap_records(outcome),
            "segments": len(outcome.segments),
            "decimation": config.outputs.decimation,
            "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "navigation_wall_time_s": round(navigation_s, 4),
        }
        (staging / "config.toml").write_text(
            config_path.read_text(encoding="utf-8"), encoding="utf-8"
        )
        if len(outcome.segments) == 1:
            summary = _write_folder(outcome.segments[0], staging, config, metadata)
            if stop is not None:
                summary.update(_stopped(stop))
                outputs.write_json(summary, staging / "summary.json")
            folders = [staging]
        else:
            folders = []
            for number, segment in enumerate(outcome.segments, start=1):
                folder = staging / f"segment-{number:03d}"
                folder.mkdir()
                _write_folder(segment, folder, config, {**metadata, "segment": number})
                folders.append(folder)
            summary = {"metadata": metadata, "status": "complete"}
            outputs.write_json(summary, staging / "summary.json")
        _check_interrupted()
        unreported = [
            report.report_or_warning(folder, dataset=segment)
            for folder, segment in zip(folders, outcome.segments, strict=True)
        ]
        _check_interrupted()
    for warning in unreported:
        if warning is not None:
            from strapdown.cli import _warn_unreported

            _warn_unreported(warning)
    if not quiet:
        for segment in outcome.segments:
            _warn_about_flags(segment)
    if stop is not None:
        raise StoppedRunError(stop, int(outcome.segments[0].sizes["time"]), output)
    if not quiet:
        last = outcome.segments[-1]
        console.print(
            f"{config.name}: {outcome.rows} rows of {log} in {len(outcome.segments)} "
            f"segment(s), {len(outcome.gaps)} gap(s); last t = {float(last['t_s'][-1]):.9g} s; "
            f"written to {output} in {time.perf_counter() - started:.2f} s"
        )
    return summary


def _stopped(stop: RunStoppedError) -> dict[str, Any]:
    from strapdown.cli import _status

    return _status(stop)

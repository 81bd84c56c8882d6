"""The ``strapdown`` command.

Exit codes: 0 on success, 2 on bad input (a one-paragraph message, no traceback), 1 on an internal
error.
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from strapdown import __version__, earth
from strapdown.errors import InvalidInputError, StrapdownError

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

"""The typer application every ``rearrange`` sub-command module adds its commands to."""

from __future__ import annotations

import sys
from typing import NoReturn

import typer

app = typer.Typer(
    name="rearrange",
    help="Plan the rearrangement of identical discs: generate, inspect, solve, check, render.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


class CliError(Exception):
    """An error to report as one line on stderr with an exit code (2: bad input)."""

    def __init__(self, message: str, code: int = 2) -> None:
        super().__init__(message)
        self.code = code


def fail(message: str, code: int = 2) -> NoReturn:
    """Stop the command with a one-line message on stderr and exit code ``code``."""
    raise CliError(message, code)


def echo_err(message: str) -> None:
    print(message, file=sys.stderr)


@app.command()
def version() -> None:
    """Print the package version."""
    from rearrange import __version__

    print(__version__)


@app.callback()
def _root() -> None:
    """Plan the rearrangement of identical discs: generate, inspect, solve, check, render."""

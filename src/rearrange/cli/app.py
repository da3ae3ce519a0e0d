"""The typer application every ``rearrange`` sub-command module adds its commands to."""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

import typer

if TYPE_CHECKING:
    from rearrange.instance import Instance

app = typer.Typer(
    name="rearrange",
    help="Plan the rearrangement of discs (one size or many): generate, solve, check, render.",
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
    """Print ``message`` on stderr as exactly one line."""
    print(" ".join(message.splitlines()), file=sys.stderr)


def emit(text: str = "", end: str = "\n") -> None:
    """Print ``text`` on stdout now; a failed write (full disk, closed pipe) is a one-line error.

    Flushing at once means the error is found here, where it can be reported, and not when
    the interpreter exits (a traceback-like "Exception ignored" and exit code 120).
    """
    try:
        sys.stdout.write(text + end)
        sys.stdout.flush()
    except OSError as err:
        stdout_failed(err)


def load_source(instance: Path | None, example: str | None) -> Instance:
    """The instance of a command taking ``INSTANCE`` or ``--example NAME`` (exactly one)."""
    from rearrange import examples
    from rearrange.instance import load_instance

    if (instance is None) == (example is None):
        fail("give either an INSTANCE file or --example NAME")
    return load_instance(instance) if instance is not None else examples.load(example or "")


@contextlib.contextmanager
def sigterm_raises(exc: type[BaseException] = KeyboardInterrupt) -> Iterator[None]:
    """While inside, ``SIGTERM`` raises ``exc`` in the main thread, so ``finally`` blocks run."""

    def handler(signum: int, frame: object) -> None:
        raise exc

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def stdout_failed(err: OSError) -> NoReturn:
    """Report a failed write to stdout as a one-line error, dropping what could not be written."""
    try:  # point fd 1 at /dev/null so the interpreter's final flush has somewhere to go
        fd = sys.stdout.fileno()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # captured or already closed: nothing to do
        pass
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - what is left to print goes nowhere
    fail(f"cannot write to standard output: {err.strerror or err}")


@app.command()
def version() -> None:
    """Print the package version."""
    from rearrange import __version__

    emit(__version__)


@app.callback()
def _root() -> None:
    """Plan the rearrangement of discs (one size or many): generate, solve, check, render."""

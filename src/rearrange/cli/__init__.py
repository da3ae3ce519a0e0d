"""The ``rearrange`` command line: one module per group of sub-commands.

Every error path ends with a one-line message on stderr and exit code 2 (bad input), never a
traceback: :func:`main` runs the click command in non-standalone mode and maps errors.
"""

from __future__ import annotations

import os
import sys

import typer

try:  # typer >= 0.20 vendors its own copy of click
    from typer._click import exceptions as click_exc
except ImportError:  # pragma: no cover - older typer on real click
    from click import exceptions as click_exc

from rearrange.cli import bench, bound, core, render, solve  # noqa: F401  (registers commands)
from rearrange.cli.app import CliError, app, echo_err, stdout_failed
from rearrange.instance import InstanceError

__all__ = ["app", "main"]


#: Set to 1 to see the traceback of an internal error instead of its one-line summary.
TRACEBACK_ENV = "REARRANGE_TRACEBACK"
#: Exit code of an internal error (a bug, not bad input): sysexits' EX_SOFTWARE.
INTERNAL_ERROR = 70


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code.

    Whatever happens, the outcome is an exit code and at most one line on stderr: bad input
    is exit 2; a bug is exit 70 with a one-line summary (the traceback with
    ``REARRANGE_TRACEBACK=1``).  Standard output is flushed here, so a full disk or a closed
    pipe is reported as a one-line error rather than when the interpreter exits.
    """
    try:
        code = _main(argv)
        sys.stdout.flush()
    except CliError as err:  # raised by stdout_failed
        echo_err(f"error: {err}")
        return err.code
    except OSError as err:
        try:
            stdout_failed(err)
        except CliError as failed:
            echo_err(f"error: {failed}")
            return failed.code
    return code


def _main(argv: list[str] | None) -> int:
    command = typer.main.get_command(app)
    try:
        rv = command.main(args=argv, prog_name="rearrange", standalone_mode=False)
    except CliError as err:
        echo_err(f"error: {err}")
        return err.code
    except InstanceError as err:
        echo_err(f"error: {err}")
        return 2
    except click_exc.NoArgsIsHelpError as err:
        # click prints the help text itself; nothing more to say
        del err
        return 2
    except click_exc.UsageError as err:
        hint = (
            f" (see: rearrange {err.ctx.command_path.split(' ', 1)[-1]} --help)"
            if (err.ctx and " " in err.ctx.command_path)
            else " (see: rearrange --help)"
        )
        echo_err(f"error: {err.format_message()}{hint}")
        return 2
    except (EOFError, typer.Abort):
        echo_err("error: aborted")
        return 130
    except typer.Exit as err:
        return err.exit_code
    except click_exc.ClickException as err:
        echo_err(f"error: {err.format_message()}")
        return 2
    except KeyboardInterrupt:
        echo_err("error: interrupted")
        return 130
    except RecursionError:
        echo_err("error: the input is nested too deeply")
        return 2
    except MemoryError:
        echo_err("error: out of memory")
        return 2
    except OSError as err:  # a file the command did not expect to fail on
        where = f"{err.filename}: " if err.filename else ""
        echo_err(f"error: {where}{err.strerror or err}")
        return 2
    except Exception as err:
        if os.environ.get(TRACEBACK_ENV) == "1":
            raise
        echo_err(
            f"error: internal error ({type(err).__name__}: {err}); please report it "
            f"(set {TRACEBACK_ENV}=1 for the traceback)"
        )
        return INTERNAL_ERROR
    if isinstance(rv, int):
        return rv
    return 0


def run() -> None:  # pragma: no cover - thin wrapper
    sys.exit(main())

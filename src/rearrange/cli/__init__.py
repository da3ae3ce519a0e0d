"""The ``rearrange`` command line: one module per group of sub-commands.

Every error path ends with a one-line message on stderr and exit code 2 (bad input), never a
traceback: :func:`main` runs the click command in non-standalone mode and maps errors.
"""

from __future__ import annotations

import sys

import typer

try:  # typer >= 0.20 vendors its own copy of click
    from typer._click import exceptions as click_exc
except ImportError:  # pragma: no cover - older typer on real click
    from click import exceptions as click_exc

from rearrange.cli import bench, bound, core, render, solve  # noqa: F401  (registers commands)
from rearrange.cli.app import CliError, app, echo_err
from rearrange.instance import InstanceError

__all__ = ["app", "main"]


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code."""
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
    if isinstance(rv, int):
        return rv
    return 0


def run() -> None:  # pragma: no cover - thin wrapper
    sys.exit(main())

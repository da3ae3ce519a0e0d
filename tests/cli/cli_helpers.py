"""Shared helpers of the CLI tests: run a command in-process, assert a one-line error."""

from __future__ import annotations

import pytest

from rearrange.cli import main


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    """Run ``rearrange ARGS`` through :func:`main`; return (exit code, stdout, stderr)."""
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str, *parts: str) -> None:
    """``err`` is exactly one ``error: ...`` line mentioning every one of ``parts``."""
    assert err.count("\n") == 1 and err.startswith("error: "), err
    for part in parts:
        assert part in err, err
    assert "Traceback" not in err

"""`rearrange bench` (run a sweep) and `rearrange report` (figures and tables from results)."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from rearrange.cli.app import app, fail, sigterm_raises

if TYPE_CHECKING:
    from rearrange.bench.config import BenchConfig


class SweepTerminated(KeyboardInterrupt):
    """``SIGTERM`` reached the sweep: it stops as on Ctrl-C (runs in flight are killed)."""


class ExecutorKind(StrEnum):
    local = "local"
    ray = "ray"


@app.command()
def bench(
    config: Annotated[
        Path | None, typer.Argument(help="Sweep configuration (TOML); or use --preset.")
    ] = None,
    output: Annotated[
        Path, typer.Option("--output", "-o", help="Results folder (created if needed).")
    ] = Path("results"),
    preset: Annotated[
        str | None,
        typer.Option(
            help="A shipped experiment: paper-density, paper-monotone, paper-nonmonotone."
        ),
    ] = None,
    quick: Annotated[
        bool, typer.Option("--quick", help="The preset's reduced variant (minutes on 2 cores).")
    ] = False,
    resume: Annotated[
        bool, typer.Option("--resume", help="Skip the runs already in the results folder.")
    ] = False,
    jobs: Annotated[
        int | None, typer.Option("--jobs", "-j", help="Runs at a time (default: the cores).")
    ] = None,
    executor: Annotated[
        ExecutorKind, typer.Option(help="Where runs happen: local processes or Ray.")
    ] = ExecutorKind.local,
    address: Annotated[
        str | None, typer.Option(help="Ray cluster address (with --executor ray).")
    ] = None,
    progress: Annotated[
        bool, typer.Option("--progress/--no-progress", help="Show the progress bar and summary.")
    ] = True,
    dry_run: Annotated[
        bool, typer.Option("--dry-run", help="Say how many runs the sweep has, and stop.")
    ] = False,
    show_config: Annotated[
        bool, typer.Option("--show-config", help="Print the configuration's TOML and stop.")
    ] = False,
) -> None:
    """Run a benchmark sweep: every instance x planner x seed, each run isolated."""
    from rearrange.bench.config import (
        ConfigError,
        load_config,
        load_preset,
        preset_text,
        read_config_text,
    )
    from rearrange.bench.executors import ExecutorError
    from rearrange.bench.store import StoreError
    from rearrange.bench.sweep import run_sweep

    if (config is None) == (preset is None):
        fail("give either a CONFIG file or --preset NAME (not both)")
    if quick and preset is None:
        fail("--quick applies to --preset only")
    if jobs is not None and jobs < 1:
        fail(f"--jobs must be at least 1, got {jobs}")
    try:
        if show_config:
            text = preset_text(preset, quick) if preset else read_config_text(config)  # type: ignore[arg-type]
            print(text, end="")
            return
        cfg = load_preset(preset, quick) if preset else load_config(config)  # type: ignore[arg-type]
        if dry_run:
            print(describe(cfg, jobs))
            return
        with sigterm_raises(SweepTerminated):
            result = run_sweep(
                cfg,
                output,
                resume=resume,
                jobs=jobs,
                executor=executor.value,
                address=address,
                progress=progress,
            )
    except (ConfigError, StoreError, ExecutorError) as err:
        fail(str(err))
    except OSError as err:
        fail(f"{err.filename or output}: {err.strerror or err}")
    except KeyboardInterrupt as err:
        how, code = (
            ("terminated", 143) if isinstance(err, SweepTerminated) else ("interrupted", 130)
        )
        fail(f"{how}; the finished runs are in {output}: re-run with --resume", code)
    print(f"{len(result.rows)} runs done ({result.skipped} skipped as already done) -> {output}")


def describe(cfg: BenchConfig, jobs: int | None) -> str:
    """One line: runs, the cross product behind them, and the worst-case duration."""
    from rearrange.bench.executors import default_jobs

    n_inst, n_plan, n_seed = cfg.count_instances(), len(cfg.planners), cfg.n_seeds
    runs = n_inst * n_plan * n_seed
    j = jobs or default_jobs()
    worst = runs * cfg.time_limit / j
    return (
        f"{cfg.name}: {runs} runs ({n_inst} instances x {n_plan} planners x {n_seed} seeds); "
        f"at most {worst / 60:.1f} min on {j} jobs if every run took its {cfg.time_limit:g} s limit"
    )


@app.command()
def report(
    results: Annotated[Path, typer.Argument(help="A results folder written by `rearrange bench`.")],
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Figure folder (default RESULTS/figures).")
    ] = None,
) -> None:
    """Draw the paper-style figures (PNG and SVG) and a Markdown summary from results."""
    from rearrange.bench.report import write_report
    from rearrange.bench.store import StoreError

    out = output or (results / "figures")
    try:
        files = write_report(results, out)
    except StoreError as err:
        fail(str(err))
    except OSError as err:
        fail(f"{err.filename or out}: {err.strerror or err}")
    for f in files:
        print(f)

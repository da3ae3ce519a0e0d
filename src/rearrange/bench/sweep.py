"""Run a whole sweep: plan the tasks, skip what is done, execute, store, export, summarise."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console

from rearrange.bench.config import BenchConfig
from rearrange.bench.executors import make_executor
from rearrange.bench.progress import SweepProgress, summary_table
from rearrange.bench.store import ResultStore, export_all


@dataclass
class SweepResult:
    """What a sweep did: the rows it added, how many it skipped as already done."""

    out_dir: Path
    total: int
    skipped: int
    rows: list[dict[str, Any]] = field(default_factory=list)
    exports: list[Path] = field(default_factory=list)
    interrupted: bool = False


def run_sweep(
    config: BenchConfig,
    out_dir: str | Path,
    *,
    resume: bool = False,
    jobs: int | None = None,
    executor: str = "local",
    address: str | None = None,
    progress: bool = True,
    console: Console | None = None,
) -> SweepResult:
    """Run every task of ``config`` not yet in ``out_dir``; each row is stored as it ends.

    On Ctrl-C the runs in flight are stopped, the rows so far stay stored, and
    ``KeyboardInterrupt`` propagates (``--resume`` finishes the rest).
    """
    store = ResultStore(out_dir)
    ex = make_executor(executor, jobs=jobs, address=address)
    done = store.open(config.to_json_dict(), resume=resume)
    try:
        return _run(config, store, done, ex, progress, console)
    finally:
        store.close()


def _run(
    config: BenchConfig,
    store: ResultStore,
    done: set[str],
    ex: Any,
    progress: bool,
    console: Console | None,
) -> SweepResult:
    previous = store.previous_config
    out_dir = store.folder
    total = config.count_runs()
    skipped = sum(1 for t in config.iter_tasks() if t.key in done) if done else 0
    todo = (t for t in config.iter_tasks() if t.key not in done)
    result = SweepResult(Path(out_dir), total=total, skipped=skipped)
    console = console or Console(stderr=True)
    if result.skipped:
        console.print(f"resuming: {result.skipped} of {total} runs already done")
    if previous is not None and previous != config.to_json_dict():
        console.print(
            "note: the configuration differs from the stored one; runs already done are kept "
            "as they are (their rows hold the limits they ran with)"
        )
    log_dir = store.folder / "logs"
    with SweepProgress(total - skipped, console=console, enabled=progress) as bar:
        for row in ex.map(todo, log_dir):
            store.append(row)
            result.rows.append(row)
            bar.advance(row)
    result.exports = export_all(out_dir)
    if progress:
        order = [p.key for p in config.planners]
        table = summary_table(store.rows(), config.report.success, title=config.name, order=order)
        console.print(table)
    return result

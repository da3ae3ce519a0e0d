"""Terminal feedback for a sweep: a progress bar and the closing summary table."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import pandas as pd
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskProgressColumn,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

#: Statuses that count as a failure of the run itself (not of the planner's search).
FAILURES = ("error", "invalid", "killed", "crashed", "out_of_memory")


def success_mask(df: pd.DataFrame, success: Iterable[str]) -> pd.Series:
    """Which rows count as a success: their status is listed, or they are a proof.

    ``proved_infeasible`` in ``success`` counts ``infeasible`` rows of planners declared
    complete (column ``planner_complete``), not those of incomplete planners giving up.
    """
    wanted = set(success)
    ok = df["status"].isin(wanted - {"proved_infeasible"})
    if "proved_infeasible" in wanted and "planner_complete" in df.columns:
        complete = df["planner_complete"].map(lambda v: v is True or v == 1 or v == "True")
        ok |= (df["status"] == "infeasible") & complete
    return ok


class SweepProgress:
    """A rich progress bar: done/total, failures so far, elapsed time and ETA."""

    def __init__(self, total: int, console: Console | None = None, enabled: bool = True) -> None:
        self.console = console or Console(stderr=True)
        self.failures = 0
        self.done = 0
        self._progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TaskProgressColumn(),
            TextColumn("failures: {task.fields[failures]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=self.console,
            disable=not enabled,
            transient=False,
        )
        self._task = self._progress.add_task("runs", total=total, failures=0)

    def __enter__(self) -> SweepProgress:
        self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._progress.stop()

    def advance(self, row: dict[str, Any]) -> None:
        self.done += 1
        if row.get("status") in FAILURES:
            self.failures += 1
        self._progress.update(self._task, advance=1, failures=self.failures)


def summary_frame(
    rows: Iterable[dict[str, Any]] | pd.DataFrame,
    success: Iterable[str] = ("solved",),
    order: Iterable[str] = (),
) -> pd.DataFrame:
    """Per planner and cell (objects, density): runs, success rate, median time, transfers."""
    df = rows if isinstance(rows, pd.DataFrame) else pd.DataFrame(list(rows))
    if df.empty:
        return pd.DataFrame(
            columns=[
                "planner",
                "n_objects",
                "density",
                "runs",
                "success",
                "median_time",
                "mean_transfers",
                "failures",
            ]
        )
    ok = set(success)
    df = df.copy()
    df["_ok"] = success_mask(df, ok)
    df["_fail"] = df["status"].isin(FAILURES)
    df["time"] = pd.to_numeric(df.get("time"), errors="coerce")
    df["transfers"] = pd.to_numeric(df.get("transfers"), errors="coerce")
    df["n_objects"] = df["n_objects"].astype("Int64")
    keys = ["planner", "n_objects", "density"]
    order = list(dict.fromkeys([*order, *df["planner"]]))
    out = []
    for (planner, n, d), g in df.groupby(keys, dropna=False, sort=True):
        solved = g[g["status"] == "solved"]
        out.append(
            {
                "planner": planner,
                "n_objects": n,
                "density": d,
                "runs": len(g),
                "success": float(g["_ok"].mean()),
                "median_time": float(g.loc[g["_ok"], "time"].median()) if g["_ok"].any() else None,
                "mean_transfers": float(solved["transfers"].mean()) if len(solved) else None,
                "failures": int(g["_fail"].sum()),
            }
        )
    res = pd.DataFrame(out)
    res["_order"] = res["planner"].map({p: i for i, p in enumerate(order)})
    return res.sort_values(["_order", "n_objects", "density"]).drop(columns="_order")


def summary_table(
    rows: Iterable[dict[str, Any]] | pd.DataFrame,
    success: Iterable[str] = ("solved",),
    title: str = "",
    order: Iterable[str] = (),
) -> Table:
    """The summary as a rich table (planners in ``order`` first, as the config lists them)."""
    frame = summary_frame(rows, success, order)
    table = Table(title=title or None)
    width = max([len(str(p)) for p in frame["planner"]] + [7])
    table.add_column("planner", no_wrap=True, min_width=width)
    for col in ("n", "D", "runs", "success", "median s", "transfers", "failures"):
        table.add_column(col, justify="right", no_wrap=True)
    for r in frame.itertuples(index=False):
        table.add_row(
            str(r.planner),
            _fmt_int(r.n_objects),
            "-" if pd.isna(r.density) else f"{r.density:.4g}",
            str(r.runs),
            f"{100 * r.success:.0f} %",
            "-" if r.median_time is None or pd.isna(r.median_time) else f"{r.median_time:.3g}",
            "-"
            if r.mean_transfers is None or pd.isna(r.mean_transfers)
            else f"{r.mean_transfers:.2f}",
            str(r.failures),
        )
    return table


def _fmt_int(v: Any) -> str:
    return "-" if v is None or pd.isna(v) else str(int(v))

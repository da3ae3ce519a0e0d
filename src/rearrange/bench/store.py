"""The results store: one JSON line per finished run, appended (and fsynced) at once.

A sweep that is killed loses at most the runs in flight; ``--resume`` reads the store and
skips every run key already there.  A half-written last line (the process died while
writing) is cut off before appending.  The store folder holds::

    runs.jsonl        the tidy table, one row per run (the source of truth)
    config.json       the validated configuration of the experiment
    runs.csv / runs.parquet / ompl.db   exports (written by :func:`export_all`)
    logs/             what runs printed (only non-empty logs are kept)
"""

from __future__ import annotations

import json
import math
import os
import threading
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import pandas as pd

RUNS = "runs.jsonl"
CONFIG = "config.json"

#: Columns in the order exports use (any other column follows, sorted).
COLUMNS = [
    "experiment",
    "run_key",
    "instance_id",
    "instance_hash",
    "instance_source",
    "instance_seed",
    "n_objects",
    "density",
    "measured_density",
    "radius",
    "width",
    "height",
    "instance_buffers",
    "planner",
    "planner_name",
    "planner_params",
    "planner_complete",
    "planner_optimal",
    "n_buffers",
    "seed",
    "status",
    "time",
    "graph_seconds",
    "planning_seconds",
    "path_seconds",
    "transfers",
    "additional_actions",
    "buffers_used",
    "nodes",
    "faces",
    "checked",
    "peak_memory_mib",
    "generation_seconds",
    "wall_seconds",
    "time_limit",
    "memory_limit",
    "message",
    "stats",
    "log",
    "host",
    "version",
    "python",
    "started_at",
]


class StoreError(ValueError):
    """The results folder cannot be used as asked (one line saying why)."""


class ResultStore:
    """Append-only JSON-lines table of runs in ``folder`` (thread-safe appends)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / RUNS
        self._lock = threading.Lock()

    # ------------------------------------------------------------------ writing
    def open(self, config: dict[str, Any] | None = None, resume: bool = False) -> set[str]:
        """Prepare the folder; return the run keys already done (empty unless ``resume``).

        Without ``resume`` a folder that already holds runs is refused, so results are never
        mixed or overwritten by accident.
        """
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise StoreError(f"cannot create {self.folder}: {err.strerror or err}") from None
        has_runs = self.path.exists() and self.path.stat().st_size > 0
        if has_runs and not resume:
            raise StoreError(
                f"{self.folder} already holds results ({RUNS}); pass --resume to finish that "
                "sweep, or choose another output folder"
            )
        if config is not None:
            cfg_path = self.folder / CONFIG
            if resume and cfg_path.exists():
                old = json.loads(cfg_path.read_text())
                if old.get("name") != config.get("name"):
                    raise StoreError(
                        f"{self.folder} holds experiment {old.get('name')!r}, not "
                        f"{config.get('name')!r}; choose another output folder"
                    )
            cfg_path.write_text(json.dumps(config, indent=2, sort_keys=True) + "\n")
        self._repair_tail()
        self.path.touch()
        return {r["run_key"] for r in self.rows()} if resume else set()

    def append(self, row: dict[str, Any]) -> None:
        """Write one row and force it to disk before returning."""
        row = {k: _clean(v) for k, v in row.items()}
        line = json.dumps(row, sort_keys=True, default=_json_default, allow_nan=False)
        with self._lock, self.path.open("a", encoding="utf-8") as fh:
            fh.write(line + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def _repair_tail(self) -> None:
        """Cut a half-written last line (a sweep killed mid-write) so appends stay valid."""
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            cut = data.rfind(b"\n") + 1
            with self.path.open("r+b") as fh:
                fh.truncate(cut)

    # ------------------------------------------------------------------ reading
    def rows(self) -> list[dict[str, Any]]:
        """Every complete row (a broken line, from a crash mid-write, is skipped)."""
        if not self.path.exists():
            return []
        out = []
        with self.path.open(encoding="utf-8") as fh:
            for line in fh:
                line = line.strip()
                if not line:
                    continue
                try:
                    out.append(json.loads(line))
                except json.JSONDecodeError:
                    continue
        return out

    def config(self) -> dict[str, Any] | None:
        p = self.folder / CONFIG
        return json.loads(p.read_text()) if p.exists() else None

    def frame(self) -> pd.DataFrame:
        return rows_frame(self.rows())


def rows_frame(rows: Iterable[dict[str, Any]]) -> pd.DataFrame:
    """The rows as a DataFrame with the standard column order."""
    df = pd.DataFrame(list(rows))
    for col in COLUMNS:
        if col not in df.columns:
            df[col] = None
    rest = sorted(c for c in df.columns if c not in COLUMNS)
    return df[COLUMNS + rest]


def load_results(folder: str | Path) -> pd.DataFrame:
    """The results table of a folder written by ``rearrange bench``."""
    store = ResultStore(folder)
    if not store.path.exists():
        raise StoreError(f"{folder} holds no results ({RUNS} not found)")
    return store.frame()


def export_all(folder: str | Path) -> list[Path]:
    """Write ``runs.csv``, ``runs.parquet`` and the Planner Arena database ``ompl.db``."""
    from rearrange.bench.ompl import write_ompl_db

    store = ResultStore(folder)
    df = store.frame()
    out = [store.folder / "runs.csv", store.folder / "runs.parquet", store.folder / "ompl.db"]
    df.to_csv(out[0], index=False)
    parquet_frame(df).to_parquet(out[1], index=False)
    write_ompl_db(df, out[2], store.config() or {})
    return out


def parquet_frame(df: pd.DataFrame) -> pd.DataFrame:
    """A copy with one type per column (parquet needs it): mixed columns become text."""
    typed = df.copy()
    for col in typed.columns:
        if typed[col].dtype == object:
            kinds = {type(v) for v in typed[col] if v is not None and v == v}
            if len(kinds) > 1 and not kinds <= {int, float}:
                typed[col] = typed[col].map(lambda v: None if v is None else str(v))
    return typed.convert_dtypes()


def _clean(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _json_default(v: Any) -> Any:
    if hasattr(v, "item"):
        return v.item()
    return str(v)

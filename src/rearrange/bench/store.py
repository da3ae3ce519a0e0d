"""The results store: one JSON line per finished run, appended (and fsynced) at once.

A sweep that is killed loses at most the runs in flight; ``--resume`` reads the store and
skips every run key already there.  A half-written last line (the process died while
writing) is cut off before appending.  The store folder holds::

    runs.jsonl        the tidy table, one row per run (the source of truth)
    config.json       the validated configuration of the experiment
    .lock             locked (flock) while a sweep writes the folder
    runs.csv / runs.parquet / ompl.db   exports (written by :func:`export_all`)
    logs/             what runs printed (only non-empty logs are kept)
"""

from __future__ import annotations

import contextlib
import fcntl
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
LOCK = ".lock"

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
    "lower_bound",
    "transfers_per_bound",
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
    """Append-only JSON-lines table of runs in ``folder`` (thread-safe appends).

    :meth:`open` takes an exclusive lock on the folder (``fcntl.flock`` on ``.lock``), held
    until :meth:`close` or the end of the process however it ends, so that two sweeps never
    write one folder.  Reading is strict: a line that is not a row stops with the file and
    line named, and a store that cannot be read is never rewritten.
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / RUNS
        self.previous_config: dict[str, Any] | None = None
        self._lock = threading.Lock()
        self._lock_fd: int | None = None

    # ------------------------------------------------------------------ writing
    def open(self, config: dict[str, Any] | None = None, resume: bool = False) -> set[str]:
        """Lock and prepare the folder; return the run keys already done (empty unless ``resume``).

        Without ``resume`` a folder that already holds runs is refused, so results are never
        mixed or overwritten by accident.  With it, the stored rows and configuration are
        read (and must be sound) before anything is written.
        """
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise StoreError(f"cannot create {self.folder}: {err.strerror or err}") from None
        self._acquire()
        try:
            return self._prepare(config, resume)
        except BaseException:
            self.close()
            raise

    def _prepare(self, config: dict[str, Any] | None, resume: bool) -> set[str]:
        if self.path.is_dir():
            raise StoreError(f"{self.path} is a folder, not a results file")
        has_runs = self.path.exists() and self.path.stat().st_size > 0
        if has_runs and not resume:
            raise StoreError(
                f"{self.folder} already holds results ({RUNS}); pass --resume to finish that "
                "sweep, or choose another output folder"
            )
        done: set[str] = set()
        if resume:
            self.previous_config = old = self.config()
            if config is not None and old is not None and old.get("name") != config.get("name"):
                raise StoreError(
                    f"{self.folder} holds experiment {old.get('name')!r}, not "
                    f"{config.get('name')!r}; choose another output folder"
                )
            done = {r["run_key"] for r in self.rows()}
        if config is not None:
            tmp = self.folder / f".{CONFIG}.tmp"
            tmp.write_text(json.dumps(config, indent=2, sort_keys=True) + "\n")
            os.replace(tmp, self.folder / CONFIG)
        self._repair_tail()
        self.path.touch()
        return done

    def close(self) -> None:
        """Release the folder's lock (the operating system also does when the process ends)."""
        if self._lock_fd is not None:
            with contextlib.suppress(OSError):
                os.close(self._lock_fd)
            self._lock_fd = None

    def _acquire(self) -> None:
        if self._lock_fd is not None:
            return
        path = self.folder / LOCK
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as err:
            raise StoreError(f"cannot lock {path}: {err.strerror or err}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = ""
            with contextlib.suppress(OSError, ValueError):
                holder = f" (pid {int(os.pread(fd, 32, 0).decode().split()[0])})"
            os.close(fd)
            raise StoreError(
                f"{self.folder} is in use by another sweep{holder}; wait for it to end, "
                "or choose another output folder"
            ) from None
        with contextlib.suppress(OSError):
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._lock_fd = fd

    def append(self, row: dict[str, Any]) -> None:
        """Write one row and force it to disk before returning."""
        row = {k: _clean(v) for k, v in row.items()}
        line = json.dumps(row, sort_keys=True, default=_json_default, allow_nan=False)
        with self._lock, self.path.open("a", encoding="utf-8") as fh:
            fh.write(line + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def _repair_tail(self) -> None:
        """End the file on a line break: cut a half-written last row (a sweep killed mid-write).

        Only called once :meth:`rows` has read the file: the tail is then known to be either
        a complete row missing its line break (kept) or the start of one (cut).
        """
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if not data or data.endswith(b"\n"):
            return
        tail = data[data.rfind(b"\n") + 1 :]
        if _parse_json(tail) is not None:
            with self.path.open("ab") as fh:
                fh.write(b"\n")
            return
        with self.path.open("r+b") as fh:
            fh.truncate(len(data) - len(tail))

    # ------------------------------------------------------------------ reading
    def rows(self) -> list[dict[str, Any]]:
        """Every row; raises :class:`StoreError` naming the file and line of a bad one.

        A last line without its line break that is the start of a row (the sweep died while
        writing it) is skipped; anything else that is not a row is an error.
        """
        if not self.path.exists():
            return []
        try:
            data = self.path.read_bytes()
        except OSError as err:
            raise StoreError(f"cannot read {self.path}: {err.strerror or err}") from None
        return parse_rows(data, str(self.path))

    def config(self) -> dict[str, Any] | None:
        """The stored configuration (validated), or ``None`` if there is none."""
        p = self.folder / CONFIG
        if not p.exists():
            return None
        try:
            data = json.loads(p.read_bytes().decode("utf-8"))
        except OSError as err:
            raise StoreError(f"cannot read {p}: {err.strerror or err}") from None
        except UnicodeDecodeError:
            raise StoreError(f"{p} is not text (is it a binary file?)") from None
        except json.JSONDecodeError as err:
            raise StoreError(f"{p}: line {err.lineno}: not valid JSON ({err.msg})") from None
        except RecursionError:
            raise StoreError(f"{p}: nested too deeply to be a configuration") from None
        from rearrange.bench.config import ConfigError, validate_config

        try:
            validate_config(data)
        except ConfigError as err:
            raise StoreError(f"{p}: {err}") from None
        return data

    def frame(self) -> pd.DataFrame:
        return rows_frame(self.rows())


#: Columns that hold numbers (or null) in every row.
NUMERIC = {
    "instance_seed",
    "n_objects",
    "density",
    "measured_density",
    "radius",
    "width",
    "height",
    "instance_buffers",
    "n_buffers",
    "seed",
    "time",
    "graph_seconds",
    "planning_seconds",
    "path_seconds",
    "transfers",
    "additional_actions",
    "buffers_used",
    "nodes",
    "faces",
    "lower_bound",
    "transfers_per_bound",
    "peak_memory_mib",
    "generation_seconds",
    "wall_seconds",
    "time_limit",
    "memory_limit",
}
#: Columns that every row has, as text.
REQUIRED_TEXT = ("run_key", "planner", "status")


def parse_rows(data: bytes, source: str) -> list[dict[str, Any]]:
    """The rows of a ``runs.jsonl`` file's bytes; :class:`StoreError` names a bad line."""
    lines = data.split(b"\n")
    tail = lines.pop()  # what follows the last line break (empty for a whole file)
    rows: list[dict[str, Any]] = []
    seen: dict[str, int] = {}
    for number, raw in enumerate(lines, 1):
        if raw.strip():
            rows.append(_row_at(raw, source, number, seen))
    if tail.strip():
        number = len(lines) + 1
        if _parse_json(tail) is not None:
            rows.append(_row_at(tail, source, number, seen))
        elif not _torn_row(tail):
            _row_at(tail, source, number, seen)  # raises, naming what is wrong
    return rows


def _row_at(raw: bytes, source: str, number: int, seen: dict[str, int]) -> dict[str, Any]:
    where = f"{source}: line {number}"
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise StoreError(f"{where} is not text (is it a binary file?)") from None
    try:
        row = json.loads(text)
    except json.JSONDecodeError as err:
        raise StoreError(f"{where} is not JSON ({err.msg}, column {err.colno})") from None
    except RecursionError:
        raise StoreError(f"{where} is nested too deeply to be a row") from None
    if not isinstance(row, dict):
        raise StoreError(f"{where} is not a JSON object")
    for col in REQUIRED_TEXT:
        if not isinstance(row.get(col), str) or not row[col]:
            raise StoreError(f"{where} has no {col} (a text column every row has)")
    for col, value in row.items():
        if isinstance(value, dict | list):
            raise StoreError(f"{where}: column {col!r} holds a JSON {type(value).__name__}")
        if col in NUMERIC and value is not None and not _number(value):
            raise StoreError(f"{where}: column {col!r} must be a number, got {value!r:.40}")
        if _number(value) and isinstance(value, int) and not -(2**63) <= value < 2**63:
            raise StoreError(f"{where}: column {col!r} holds an integer beyond 64 bits")
    key = row["run_key"]
    if key in seen:
        raise StoreError(f"{where} repeats run_key {key!r:.60} of line {seen[key]}")
    seen[key] = number
    return row


def _torn_row(tail: bytes) -> bool:
    """Whether ``tail`` looks like the start of a row cut off mid-write."""
    try:
        text = tail.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return text.lstrip().startswith('{"') and "\x00" not in text


def _parse_json(raw: bytes) -> Any:
    try:
        return json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        return None


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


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

"""Export results as the SQLite database OMPL's benchmark tools write, for Planner Arena.

The schema follows ``ompl_benchmark_statistics.py``: tables ``experiments`` (one row per
problem: here one per instance, named after its cell so that Planner Arena groups the
instances of a cell), ``plannerConfigs`` (planner label + settings), ``enums`` (the labels of
enum-typed run columns), ``runs`` (one row per run, typed columns) and ``progress`` (empty).
Experiment parameters (objects, density, instance id and hash) are extra typed columns of
``experiments``, as OMPL's experiment properties are.
"""

from __future__ import annotations

import json
import math
import sqlite3
from pathlib import Path
from typing import Any

import pandas as pd

from rearrange.bench.config import STATUSES

_SCHEMA = """
CREATE TABLE experiments
    (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL,
     timelimit REAL, memorylimit REAL, runcount INTEGER, version VARCHAR(128),
     hostname VARCHAR(1024), cpuinfo TEXT, date DATETIME, seed VARCHAR(24), setup TEXT,
     n_objects INTEGER, density REAL, instance_id TEXT, instance_hash TEXT);
CREATE TABLE plannerConfigs
    (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE enums
    (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
CREATE TABLE runs
    (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
     seed INTEGER, status ENUM, solved BOOLEAN, time REAL, graph_time REAL,
     planning_time REAL, path_time REAL, transfers INTEGER, additional_actions INTEGER,
     buffers_used INTEGER, nodes INTEGER, faces INTEGER, memory REAL, valid BOOLEAN,
     wall_time REAL,
     FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
     FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE progress
    (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
     FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
"""

#: runs column -> results column
_RUN_COLUMNS = {
    "seed": "seed",
    "time": "time",
    "graph_time": "graph_seconds",
    "planning_time": "planning_seconds",
    "path_time": "path_seconds",
    "transfers": "transfers",
    "additional_actions": "additional_actions",
    "buffers_used": "buffers_used",
    "nodes": "nodes",
    "faces": "faces",
    "memory": "peak_memory_mib",
    "valid": "checked",
    "wall_time": "wall_seconds",
}


def write_ompl_db(df: pd.DataFrame, path: str | Path, config: dict[str, Any]) -> None:
    """Write ``df`` (the results table) to a fresh OMPL benchmark database at ``path``."""
    path = Path(path)
    if path.exists():
        path.unlink()
    con = sqlite3.connect(path)
    try:
        con.execute("PRAGMA foreign_keys = ON")
        con.executescript(_SCHEMA)
        con.executemany(
            "INSERT INTO enums VALUES (?, ?, ?)",
            [("status", i, s) for i, s in enumerate(STATUSES)],
        )
        status_value = {s: i for i, s in enumerate(STATUSES)}
        planner_ids: dict[str, int] = {}
        for label, group in df.groupby("planner", sort=False):
            first = group.iloc[0]
            params = _params(first.get("planner_params"))
            settings = "".join(f"{k} = {v}\n;" for k, v in sorted(params.items()))
            settings = f"planner = {first['planner_name']}\n;" + settings
            cur = con.execute(
                "INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)", (str(label), settings)
            )
            planner_ids[str(label)] = int(cur.lastrowid)
        experiment = config.get("name") or (df["experiment"].iloc[0] if len(df) else "rearrange")
        for _inst, group in df.groupby("instance_id", sort=False):
            first = group.iloc[0]
            cell = _cell_name(experiment, first)
            runcount = int(group.groupby("planner").size().max())
            cur = con.execute(
                "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, "
                "version, hostname, cpuinfo, date, seed, setup, n_objects, density, "
                "instance_id, instance_hash) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
                (
                    cell,
                    _num(pd.to_numeric(group["wall_seconds"], errors="coerce").sum()),
                    _num(first.get("time_limit")),
                    _num(first.get("memory_limit")) or 0.0,
                    runcount,
                    f"rearrange {first.get('version')}",
                    str(first.get("host")),
                    None,
                    str(group["started_at"].min()),
                    str(_int(first.get("instance_seed")) or 0),
                    json.dumps({"instance": first.get("instance_source")}),
                    _int(first.get("n_objects")),
                    _num(first.get("density")),
                    str(first.get("instance_id")),
                    None if _missing(first.get("instance_hash")) else str(first["instance_hash"]),
                ),
            )
            exp_id = int(cur.lastrowid)
            for _, row in group.iterrows():
                values = [exp_id, planner_ids[str(row["planner"])]]
                status = str(row["status"])
                values.append(status_value.get(status, status_value["error"]))
                values.append(1 if status == "solved" else 0)
                for col, src in _RUN_COLUMNS.items():
                    v = row.get(src)
                    if col == "valid":
                        values.append(None if _missing(v) else int(bool(v)))
                    elif col in (
                        "time",
                        "graph_time",
                        "planning_time",
                        "path_time",
                        "memory",
                        "wall_time",
                    ):
                        values.append(_num(v))
                    else:
                        values.append(_int(v))
                names = ["experimentid", "plannerid", "status", "solved", *_RUN_COLUMNS]
                con.execute(
                    f"INSERT INTO runs ({', '.join(names)}) VALUES ({', '.join('?' * len(names))})",
                    values,
                )
        con.commit()
    finally:
        con.close()


def _cell_name(experiment: str, row: pd.Series) -> str:
    n, d = row.get("n_objects"), row.get("density")
    parts = [str(experiment)]
    if not _missing(n):
        parts.append(f"n={int(n)}")
    if not _missing(d):
        parts.append(f"D={float(d):g}")
    return " ".join(parts)


def _missing(v: Any) -> bool:
    if v is None:
        return True
    try:
        return bool(pd.isna(v))
    except (TypeError, ValueError):
        return False


def _num(v: Any) -> float | None:
    if _missing(v):
        return None
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def _int(v: Any) -> int | None:
    """An integer SQLite can hold (64 bits), or ``None``."""
    f = _num(v)
    if f is None or not -(2**63) <= f < 2**63:
        return None
    return int(f)


def _params(text: Any) -> dict[str, Any]:
    """The planner parameters of a row (a JSON object as text; anything else: none)."""
    if not isinstance(text, str):
        return {}
    try:
        params = json.loads(text)
    except (json.JSONDecodeError, RecursionError):
        return {}
    return params if isinstance(params, dict) else {}

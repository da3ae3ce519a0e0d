"""The Planner Arena export has the tables and typed columns OMPL's benchmark script writes."""

from __future__ import annotations

import sqlite3

import pandas as pd

from rearrange.bench.ompl import write_ompl_db
from rearrange.bench.store import rows_frame


def results() -> pd.DataFrame:
    rows = []
    for inst, n in (("i1", 5), ("i2", 10)):
        for planner, params in (("dfs_dp", "{}"), ("plain", '{"pruning": false}')):
            for seed in (0, 1):
                rows.append(
                    {
                        "experiment": "demo",
                        "run_key": f"{inst}|{planner}|{seed}",
                        "instance_id": inst,
                        "instance_hash": "abc",
                        "n_objects": n,
                        "density": 0.1,
                        "planner": planner,
                        "planner_name": "dfs_dp",
                        "planner_params": params,
                        "seed": seed,
                        "status": "solved" if seed == 0 else "killed",
                        "time": 0.25,
                        "transfers": n if seed == 0 else None,
                        "nodes": 12,
                        "peak_memory_mib": 80.5,
                        "checked": True if seed == 0 else None,
                        "time_limit": 30.0,
                        "version": "0.1.0",
                        "host": "h",
                        "started_at": "2026-01-01T00:00:00+00:00",
                        "wall_seconds": 0.3,
                    }
                )
    return rows_frame(rows)


def test_schema_matches_ompl(tmp_path):
    db = tmp_path / "ompl.db"
    write_ompl_db(results(), db, {"name": "demo"})
    con = sqlite3.connect(db)
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert {"experiments", "plannerConfigs", "runs", "enums", "progress"} <= tables
    exp_cols = {r[1]: r[2] for r in con.execute("PRAGMA table_info(experiments)")}
    for col in (
        "id",
        "name",
        "totaltime",
        "timelimit",
        "memorylimit",
        "runcount",
        "version",
        "hostname",
        "cpuinfo",
        "date",
        "seed",
        "setup",
    ):
        assert col in exp_cols
    run_cols = {r[1]: r[2] for r in con.execute("PRAGMA table_info(runs)")}
    assert run_cols["experimentid"] == "INTEGER" and run_cols["plannerid"] == "INTEGER"
    assert run_cols["time"] == "REAL" and run_cols["solved"] == "BOOLEAN"
    assert run_cols["status"] == "ENUM" and run_cols["memory"] == "REAL"
    assert run_cols["transfers"] == "INTEGER"
    assert con.execute("PRAGMA foreign_key_check").fetchall() == []


def test_contents(tmp_path):
    db = tmp_path / "ompl.db"
    write_ompl_db(results(), db, {"name": "demo"})
    con = sqlite3.connect(db)
    assert con.execute("SELECT name, settings FROM plannerConfigs ORDER BY id").fetchall() == [
        ("dfs_dp", "planner = dfs_dp\n;"),
        ("plain", "planner = dfs_dp\n;pruning = False\n;"),
    ]
    exps = con.execute("SELECT name, runcount, version, n_objects FROM experiments").fetchall()
    assert exps == [
        ("demo n=5 D=0.1", 2, "rearrange 0.1.0", 5),
        ("demo n=10 D=0.1", 2, "rearrange 0.1.0", 10),
    ]
    assert con.execute("SELECT count(*) FROM runs").fetchone()[0] == 8
    solved = con.execute(
        "SELECT r.solved, e.description, r.transfers FROM runs r JOIN enums e "
        "ON e.name = 'status' AND e.value = r.status ORDER BY r.id LIMIT 2"
    ).fetchall()
    assert solved == [(1, "solved", 5), (0, "killed", None)]
    # Planner Arena's own query shape: per planner, the runs of one problem
    rows = con.execute(
        "SELECT plannerConfigs.name, avg(runs.time) FROM runs "
        "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
        "JOIN experiments ON runs.experimentid = experiments.id "
        "WHERE experiments.name = 'demo n=10 D=0.1' GROUP BY plannerConfigs.name"
    ).fetchall()
    assert sorted(rows) == [("dfs_dp", 0.25), ("plain", 0.25)]


def test_rewrites_an_old_database(tmp_path):
    db = tmp_path / "ompl.db"
    write_ompl_db(results(), db, {"name": "demo"})
    write_ompl_db(results(), db, {"name": "demo"})
    assert sqlite3.connect(db).execute("SELECT count(*) FROM runs").fetchone()[0] == 8

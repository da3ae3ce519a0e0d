"""The results store: rows on disk at once, resume, repair of a torn last line, exports."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from rearrange.bench.store import COLUMNS, ResultStore, StoreError, export_all, load_results


def row(key: str, **kw):
    base = {"experiment": "t", "run_key": key, "planner": "p", "status": "solved", "time": 0.1}
    base.update(kw)
    return base


def test_append_is_on_disk_at_once_and_read_back(tmp_path):
    store = ResultStore(tmp_path)
    assert store.open({"name": "t"}) == set()
    store.append(row("a", transfers=3))
    assert json.loads((tmp_path / "runs.jsonl").read_text())["transfers"] == 3
    store.append(row("b", time=float("inf")))
    assert [r["run_key"] for r in store.rows()] == ["a", "b"]
    assert store.rows()[1]["time"] is None  # not JSON's Infinity


def test_existing_results_need_resume(tmp_path):
    store = ResultStore(tmp_path)
    store.open({"name": "t"})
    store.append(row("a"))
    with pytest.raises(StoreError, match=r"already holds results.*--resume"):
        ResultStore(tmp_path).open({"name": "t"})
    assert ResultStore(tmp_path).open({"name": "t"}, resume=True) == {"a"}
    with pytest.raises(StoreError, match="holds experiment 't', not 'u'"):
        ResultStore(tmp_path).open({"name": "u"}, resume=True)


def test_torn_last_line_is_cut_before_appending(tmp_path):
    store = ResultStore(tmp_path)
    store.open({"name": "t"})
    store.append(row("a"))
    with store.path.open("a") as fh:
        fh.write('{"run_key": "b", "stat')  # the sweep died mid-write
    assert [r["run_key"] for r in store.rows()] == ["a"]
    again = ResultStore(tmp_path)
    assert again.open({"name": "t"}, resume=True) == {"a"}
    again.append(row("c"))
    assert [r["run_key"] for r in again.rows()] == ["a", "c"]


def test_frame_has_the_standard_columns_first(tmp_path):
    store = ResultStore(tmp_path)
    store.open()
    store.append(row("a", zeta=1))
    df = load_results(tmp_path)
    assert list(df.columns[: len(COLUMNS)]) == COLUMNS and df.columns[-1] == "zeta"
    with pytest.raises(StoreError, match="holds no results"):
        load_results(tmp_path / "nothing")


def test_csv_and_parquet_exports_round_trip(tmp_path):
    store = ResultStore(tmp_path)
    store.open({"name": "t"})
    store.append(row("a", checked=True, n_objects=3, message=None, planner_params="{}"))
    store.append(
        row("b", status="killed", checked=None, n_objects=3, message="late", planner_params="{}")
    )
    paths = export_all(tmp_path)
    assert [p.name for p in paths] == ["runs.csv", "runs.parquet", "ompl.db"]
    csv = pd.read_csv(paths[0])
    pq = pd.read_parquet(paths[1])
    assert list(csv["run_key"]) == list(pq["run_key"]) == ["a", "b"]
    assert list(pq["status"]) == ["solved", "killed"]
    assert pq["n_objects"].tolist() == [3, 3]

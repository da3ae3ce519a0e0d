"""The results store: rows on disk at once, resume, repair of a torn last line, exports."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pandas as pd
import pytest

from rearrange.bench.config import parse_config
from rearrange.bench.store import COLUMNS, ResultStore, StoreError, export_all, load_results


def config(name: str = "t") -> dict:
    text = f'name = "{name}"\ntime_limit = 1\n[[planners]]\nname = "p"\n'
    text += "[[instances]]\nobjects = [3]\ndensity = [0.1]\n"
    return parse_config(text, check_planners=False).to_json_dict()


def row(key: str, **kw):
    base = {"experiment": "t", "run_key": key, "planner": "p", "status": "solved", "time": 0.1}
    base.update(kw)
    return base


def test_append_is_on_disk_at_once_and_read_back(tmp_path):
    store = ResultStore(tmp_path)
    assert store.open(config()) == set()
    store.append(row("a", transfers=3))
    assert json.loads((tmp_path / "runs.jsonl").read_text())["transfers"] == 3
    store.append(row("b", time=float("inf")))
    assert [r["run_key"] for r in store.rows()] == ["a", "b"]
    assert store.rows()[1]["time"] is None  # not JSON's Infinity


def test_existing_results_need_resume(tmp_path):
    store = ResultStore(tmp_path)
    store.open(config())
    store.append(row("a"))
    store.close()
    with pytest.raises(StoreError, match=r"already holds results.*--resume"):
        ResultStore(tmp_path).open(config())
    again = ResultStore(tmp_path)
    assert again.open(config(), resume=True) == {"a"}
    again.close()
    with pytest.raises(StoreError, match="holds experiment 't', not 'u'"):
        ResultStore(tmp_path).open(config("u"), resume=True)


def test_torn_last_line_is_cut_before_appending(tmp_path):
    store = ResultStore(tmp_path)
    store.open(config())
    store.append(row("a"))
    with store.path.open("a") as fh:
        fh.write('{"run_key": "b", "stat')  # the sweep died mid-write
    store.close()
    assert [r["run_key"] for r in store.rows()] == ["a"]
    again = ResultStore(tmp_path)
    assert again.open(config(), resume=True) == {"a"}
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
    store.open(config())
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


def test_a_second_writer_is_refused_while_the_first_holds_the_folder(tmp_path):
    first = ResultStore(tmp_path)
    first.open(config())
    with pytest.raises(StoreError, match=rf"is in use by another sweep \(pid {os.getpid()}\)"):
        ResultStore(tmp_path).open(config(), resume=True)
    first.close()
    second = ResultStore(tmp_path)
    assert second.open(config(), resume=True) == set()
    second.close()


def test_the_lock_goes_with_the_process_however_it_ends(tmp_path):
    code = (
        "import os, sys; from rearrange.bench.store import ResultStore; "
        f"ResultStore({str(tmp_path)!r}).open(); print('locked', flush=True); "
        "sys.stdin.read(); os.kill(os.getpid(), 9)"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "locked"
    with pytest.raises(StoreError, match="in use by another sweep"):
        ResultStore(tmp_path).open()
    proc.communicate("", timeout=30)  # the holder is killed with SIGKILL
    assert proc.returncode == -9
    ResultStore(tmp_path).open()


def mkstore(tmp_path, data: bytes, cfg: bytes | None = None) -> ResultStore:
    (tmp_path / "runs.jsonl").write_bytes(data)
    if cfg is not None:
        (tmp_path / "config.json").write_bytes(cfg)
    return ResultStore(tmp_path)


GOOD = json.dumps(row("a")).encode() + b"\n"


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe", r"line 1 is not text"),
        (GOOD + b"\x00\x01\x02\xff\n", r"line 2 is not text"),
        (GOOD + b"not json\n", r"line 2 is not JSON"),
        (GOOD + b"[1, 2]\n", r"line 2 is not a JSON object"),
        (
            GOOD + json.dumps({"planner": "p", "status": "solved"}).encode() + b"\n",
            "line 2 has no run_key",
        ),
        (GOOD + json.dumps(row("b", status=3)).encode() + b"\n", "line 2 has no status"),
        (
            GOOD + json.dumps(row("b", time="fast")).encode() + b"\n",
            "line 2: column 'time' must be a number",
        ),
        (
            GOOD + json.dumps(row("b", nodes=[1])).encode() + b"\n",
            "line 2: column 'nodes' holds a JSON list",
        ),
        (GOOD + GOOD, r"line 2 repeats run_key 'a' of line 1"),
        (
            GOOD + json.dumps(row("b", zeta=2**64)).encode() + b"\n",
            "line 2: column 'zeta' holds an integer beyond",
        ),
        (GOOD + b"\x00\xff garbage without a line break", r"line 2 is not text"),
        (b"[" * 100_000 + b"\n", r"line 1 is nested too deeply"),
    ],
)
def test_a_bad_line_is_named_and_resume_leaves_the_store_alone(tmp_path, data, message):
    store = mkstore(tmp_path, data, json.dumps(config()).encode())
    with pytest.raises(StoreError, match=rf"runs\.jsonl: {message}"):
        load_results(tmp_path)
    with pytest.raises(StoreError, match=message):
        store.open(config(), resume=True)
    assert (tmp_path / "runs.jsonl").read_bytes() == data  # never truncated or rewritten
    assert json.loads((tmp_path / "config.json").read_text()) == config()


@pytest.mark.parametrize(
    ("cfg", "message"),
    [
        (b'{"name": "t", ', r"config\.json: line 1: not valid JSON"),
        (b"\xff\xfe\x00binary", r"config\.json is not text"),
        (b"[1]", r"config\.json: not a configuration"),
        (b'{"name": 5}', r"config\.json: .*name"),
        (b'{"report": {"success": ["won"]}}', r"config\.json: .*unknown status 'won'"),
    ],
)
def test_a_corrupt_config_is_named_and_resume_leaves_it_alone(tmp_path, cfg, message):
    store = mkstore(tmp_path, GOOD, cfg)
    with pytest.raises(StoreError, match=message):
        store.open(config(), resume=True)
    assert (tmp_path / "config.json").read_bytes() == cfg
    assert (tmp_path / "runs.jsonl").read_bytes() == GOOD


def test_a_complete_last_row_without_its_line_break_is_kept(tmp_path):
    store = mkstore(tmp_path, GOOD + json.dumps(row("b")).encode())
    assert store.open(resume=True) == {"a", "b"}
    store.append(row("c"))
    assert [r["run_key"] for r in store.rows()] == ["a", "b", "c"]

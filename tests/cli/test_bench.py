"""`rearrange bench` and `rearrange report`: exit codes, one-line errors, files written."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from cli_helpers import one_line_error, run

# every test leaves the planner registry as it found it (tests/conftest.py)
pytestmark = pytest.mark.usefixtures("forget_test_doubles")

EXE = str(Path(sys.executable).parent / "rearrange")

SWEEP = """name = "cli"
time_limit = 0.5
imports = ["rearrange.bench.fakes"]
solver = "rearrange.bench.fakes:solve"
[[planners]]
name = "bench_echo"
[[planners]]
name = "bench_crash"
[[instances]]
objects = [3, 4]
density = [0.1]
count = 2
"""


@pytest.fixture
def sweep(tmp_path: Path) -> Path:
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP)
    return path


def test_bench_then_report(capsys, sweep, tmp_path):
    out = tmp_path / "res"
    code, stdout, _ = run(capsys, "bench", str(sweep), "-o", str(out), "--jobs", "2")
    assert code == 0 and "8 runs done" in stdout
    rows = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert sorted({r["status"] for r in rows}) == ["crashed", "solved"]
    code, _, err = run(capsys, "bench", str(sweep), "-o", str(out))
    assert code == 2
    one_line_error(err, "already holds results", "--resume")
    code, stdout, _ = run(capsys, "bench", str(sweep), "-o", str(out), "--resume")
    assert code == 0 and "0 runs done (8 skipped" in stdout
    code, stdout, _ = run(capsys, "report", str(out), "-o", str(tmp_path / "fig"))
    assert code == 0 and "success_rate.png" in stdout
    assert (tmp_path / "fig" / "summary.md").exists()


@pytest.mark.parametrize(
    ("args", "parts"),
    [
        ((), ["give either a CONFIG file or --preset"]),
        (("--preset", "paper-density", "x.toml"), ["not both"]),
        (("--quick", "x.toml"), ["--quick applies to --preset only"]),
        (("--preset", "paper-mono"), ["unknown preset 'paper-mono'"]),
        (("/no/such.toml",), ["cannot read /no/such.toml"]),
        (("--jobs", "0", "x.toml"), ["--jobs must be at least 1"]),
        (("--executor", "dask", "x.toml"), ["dask"]),
    ],
)
def test_bad_invocations(capsys, tmp_path, args, parts):
    code, _, err = run(capsys, "bench", *args, "-o", str(tmp_path / "o"))
    assert code == 2
    one_line_error(err, *parts)


def test_config_errors_name_the_field(capsys, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(SWEEP.replace('name = "bench_crash"', 'name = "no_such_planner"'))
    code, _, err = run(capsys, "bench", str(path), "-o", str(tmp_path / "o"))
    assert code == 2
    one_line_error(err, "bad.toml", "planners[1].name", "unknown planner 'no_such_planner'")
    path.write_text(SWEEP.replace("time_limit = 0.5", 'time_limit = "soon"'))
    code, _, err = run(capsys, "bench", str(path), "-o", str(tmp_path / "o"))
    assert code == 2
    one_line_error(err, "time_limit")


def test_show_config_prints_the_preset(capsys):
    code, out, _ = run(capsys, "bench", "--preset", "paper-monotone", "--quick", "--show-config")
    assert code == 0 and 'name = "paper-monotone-quick"' in out


def test_report_without_results(capsys, tmp_path):
    code, _, err = run(capsys, "report", str(tmp_path))
    assert code == 2
    one_line_error(err, "holds no results")


@pytest.mark.slow
def test_real_process(sweep, tmp_path):
    out = tmp_path / "res"
    proc = subprocess.run(
        [EXE, "bench", str(sweep), "-o", str(out), "--jobs", "2"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "failures: 4" in proc.stderr  # the progress bar
    assert "bench_crash" in proc.stderr  # the summary table
    assert {"runs.csv", "runs.parquet", "ompl.db", "runs.jsonl"} <= {p.name for p in out.iterdir()}
    proc = subprocess.run(
        [EXE, "bench", str(tmp_path / "nope.toml")], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1


def test_ctrl_c_stops_runs_in_flight_and_says_resume(tmp_path):
    import signal
    import time

    import psutil

    path = tmp_path / "hang.toml"
    path.write_text(
        SWEEP.replace("time_limit = 0.5", "time_limit = 60").replace(
            'name = "bench_crash"', 'name = "bench_sleep"'
        )
    )
    proc = subprocess.Popen(
        [EXE, "bench", str(path), "-o", str(tmp_path / "res"), "--jobs", "2", "--no-progress"],
        stderr=subprocess.PIPE,
        text=True,
    )
    runs = tmp_path / "res" / "runs.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # the echo runs are done, two sleepers are in flight
        if runs.exists() and len(runs.read_text().splitlines()) >= 1:
            kids = psutil.Process(proc.pid).children(recursive=True)
            if len(kids) >= 3:
                break
        time.sleep(0.1)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 10
    assert proc.returncode == 130
    assert err.strip().splitlines()[-1].startswith("error: interrupted")
    assert "--resume" in err
    time.sleep(0.5)
    alive = [k for k in kids if k.is_running() and k.status() != psutil.STATUS_ZOMBIE]
    assert alive == []


def test_dry_run_counts_the_runs(capsys, sweep, tmp_path):
    code, out, _ = run(capsys, "bench", str(sweep), "--dry-run", "--jobs", "2")
    assert code == 0
    assert out.startswith("cli: 8 runs (4 instances x 2 planners x 1 seeds); at most 0.0 min")
    assert not (tmp_path / "results").exists()


def test_dry_run_of_a_huge_sweep_returns(tmp_path):
    path = tmp_path / "huge.toml"
    path.write_text(SWEEP.replace("count = 2", "count = 100000000"))
    proc = subprocess.run(
        [EXE, "bench", str(path), "--dry-run", "--jobs", "2"],
        capture_output=True,
        text=True,
        timeout=120,  # a hang guard, not a speed test: listing the runs took hours and GBs
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("cli: 400000000 runs (200000000 instances x 2 planners")


def test_a_second_sweep_on_a_folder_in_use_is_refused(capsys, sweep, tmp_path):
    from rearrange.bench.store import ResultStore

    out = tmp_path / "res"
    holder = ResultStore(out)
    holder.open()  # as a sweep running in another process would
    try:
        code, _, err = run(capsys, "bench", str(sweep), "-o", str(out))
        assert code == 2
        one_line_error(err, str(out), "is in use by another sweep")
        code, _, err = run(capsys, "bench", str(sweep), "-o", str(out), "--resume")
        assert code == 2
        one_line_error(err, "is in use by another sweep")
    finally:
        holder.close()
    code, _, _ = run(capsys, "bench", str(sweep), "-o", str(out), "--resume")
    assert code == 0


@pytest.mark.parametrize(
    ("name", "data", "parts"),
    [
        ("runs.jsonl", b"\x00\xff\xfe binary\n", ["runs.jsonl: line 1 is not text"]),
        ("runs.jsonl", b'{"planner": "p", "status": "solved"}\n', ["line 1 has no run_key"]),
        ("config.json", b"{oops", ["config.json: line 1: not valid JSON"]),
    ],
)
def test_corrupt_store_is_one_line_for_report_and_resume(
    capsys, sweep, tmp_path, name, data, parts
):
    out = tmp_path / "res"
    code, _, _ = run(capsys, "bench", str(sweep), "-o", str(out), "--no-progress")
    assert code == 0
    (out / name).write_bytes(data)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    code, _, err = run(capsys, "report", str(out), "-o", str(tmp_path / "fig"))
    assert code == 2
    one_line_error(err, *parts)
    code, _, err = run(capsys, "bench", str(sweep), "-o", str(out), "--resume")
    assert code == 2
    one_line_error(err, *parts)
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    assert after == before  # nothing rewritten, truncated or exported

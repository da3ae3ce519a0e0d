"""The isolated runner: every way a planner can misbehave becomes a row; the sweep goes on."""

from __future__ import annotations

import time
from types import SimpleNamespace

import pytest
from bench_helpers import fake_task

from rearrange.bench.rows import outcome_row
from rearrange.bench.runner import run_isolated


def test_solved_run_has_identity_measurements_and_provenance(tmp_path):
    row = run_isolated(fake_task("bench_echo", seed=4), tmp_path / "logs")
    assert row["status"] == "solved"
    assert row["transfers"] == 3 and row["additional_actions"] == 0 and row["buffers_used"] == 0
    assert row["nodes"] >= 1
    assert row["instance_id"] == "n3-d0.1-s0" and len(row["instance_hash"]) == 16
    assert row["n_objects"] == 3 and row["density"] == 0.1
    assert row["measured_density"] == pytest.approx(0.1, rel=1e-6)
    assert row["planner"] == "bench_echo" and row["seed"] == 4
    assert row["planner_complete"] is False and row["planner_optimal"] is False
    assert row["peak_memory_mib"] > 1 and row["time"] >= 0 and row["host"] and row["version"]
    assert not (tmp_path / "logs").exists() or not list((tmp_path / "logs").iterdir())


def test_seed_reaches_the_planner_and_rows_repeat():
    a = run_isolated(fake_task("bench_echo", seed=1))
    b = run_isolated(fake_task("bench_echo", seed=1))
    c = run_isolated(fake_task("bench_echo", seed=2))
    assert a["nodes"] == b["nodes"] != c["nodes"]
    assert a["instance_hash"] == b["instance_hash"] == c["instance_hash"]


def test_planner_ignoring_its_deadline_is_killed_after_the_grace_period():
    t0 = time.perf_counter()
    row = run_isolated(fake_task("bench_sleep", time_limit=0.3, grace=0.3))
    wall = time.perf_counter() - t0
    assert row["status"] == "killed"
    assert 0.6 <= row["time"] < 2.0
    assert wall < 5.0
    assert "deadline" in row["message"]


def test_cooperative_timeout_is_the_planner_status():
    row = run_isolated(fake_task("bench_slow", time_limit=0.2, grace=2.0))
    assert row["status"] == "timeout"
    assert 0.2 <= row["time"] < 1.0


@pytest.mark.parametrize(("mode", "how"), [("exit", "exit code 3"), ("segv", "SIGSEGV")])
def test_crashing_process_becomes_crashed(mode, how):
    row = run_isolated(fake_task("bench_crash", params={"mode": mode}))
    assert row["status"] == "crashed"
    assert how in row["message"]


def test_memory_error_under_the_limit_is_out_of_memory():
    row = run_isolated(fake_task("bench_hog", memory_limit=200, time_limit=20, grace=5))
    assert row["status"] == "out_of_memory"
    assert row["message"] == "MemoryError"
    assert row["peak_memory_mib"] > 100


def test_process_dying_at_its_memory_limit_is_out_of_memory():
    row = run_isolated(
        fake_task("bench_hog", params={"die": True}, memory_limit=200, time_limit=20, grace=5)
    )
    assert row["status"] == "out_of_memory"
    assert "SIGABRT" in row["message"]


def test_exception_is_error_with_message_and_log(tmp_path):
    row = run_isolated(fake_task("bench_raise"), tmp_path)
    assert row["status"] == "error"
    assert row["message"] == "RuntimeError: planner bug"
    assert "Traceback" in (tmp_path / row["log"]).read_text()


def test_generation_failure_is_a_row():
    row = run_isolated(fake_task(instance={"n_objects": 40, "density": 0.8, "id": "x"}))
    assert row["status"] == "generation_failed"
    assert row["message"]
    assert row["instance_id"] == "x"


def test_instance_file(tmp_path):
    from rearrange.generation import generate_instance

    path = tmp_path / "a.json"
    generate_instance(4, 0.2, seed=3).save(path)
    row = run_isolated(fake_task(instance={"kind": "file", "path": str(path), "id": "a.json"}))
    assert row["status"] == "solved"
    assert row["n_objects"] == 4 and row["density"] == pytest.approx(0.2)
    assert row["instance_source"] == str(path)


def test_unknown_solver_module_is_an_error_row():
    row = run_isolated(fake_task(solver="rearrange.no_such_module:solve"))
    assert row["status"] == "error"
    assert "no_such_module" in row["message"]


def test_outcome_row_marks_a_rejected_plan_invalid():
    plan = SimpleNamespace(status="solved", stats={"time": 0.5, "nodes": 7}, moves=[1, 2, 3])
    report = SimpleNamespace(
        valid=False, transfers=3, buffers_used=0, summary=lambda: "move 1 collides"
    )
    row = outcome_row(SimpleNamespace(plan=plan, result=None, report=report), 3)
    assert row["status"] == "invalid" and row["message"] == "move 1 collides"
    assert row["checked"] is False and row["nodes"] == 7 and row["time"] == 0.5


def test_outcome_row_takes_counts_from_the_checker_and_keeps_extra_stats():
    plan = SimpleNamespace(status="solved", stats={"transfers": 99, "improvements": 2}, moves=[])
    report = SimpleNamespace(valid=True, transfers=5, buffers_used=1)
    row = outcome_row(SimpleNamespace(plan=plan, result=None, report=report), 4)
    assert row["status"] == "solved" and row["checked"] is True
    assert row["transfers"] == 5 and row["buffers_used"] == 1 and row["additional_actions"] == 1
    assert '"improvements": 2' in row["stats"]


def test_real_pipeline_run_is_checked():
    """The default solver (region graph, dfs_dp, paths, exact checker) through the harness."""
    real = {
        "solver": "rearrange.pipeline:solve_outcome",
        "imports": (),
        "time_limit": 20,
        "grace": 5,
    }
    row = run_isolated(fake_task("dfs_dp", instance={"seed": 1, "id": "s1"}, **real))
    assert row["status"] == "solved", row.get("message")
    assert row["checked"] is True and row["transfers"] == 3 and row["buffers_used"] == 0
    assert row["planner_complete"] is True and row["faces"] > 0
    assert 0 < row["graph_seconds"] <= row["time"]
    # seed 0 is not monotone: dfs_dp proves it
    row = run_isolated(fake_task("dfs_dp", **real))
    assert row["status"] == "infeasible" and row.get("checked") is None


def test_instance_file_text_travels_with_the_task(tmp_path):
    """Files are read where the sweep starts: a run on another node needs no shared disk."""
    from rearrange.bench.config import parse_config
    from rearrange.generation import generate_instance

    generate_instance(3, 0.1, seed=2).save(tmp_path / "i.json")
    cfg = parse_config(
        'name = "t"\ntime_limit = 1\nsolver = "rearrange.bench.fakes:solve"\n'
        'imports = ["rearrange.bench.fakes"]\n[[planners]]\nname = "bench_echo"\n'
        '[[instances]]\nfiles = ["*.json"]\n',
        base_dir=tmp_path,
        check_planners=False,
    )
    (task,) = cfg.tasks()
    (tmp_path / "i.json").unlink()
    row = run_isolated(task)
    assert row["status"] == "solved" and row["instance_id"] == "i.json"


REAL = {"solver": "rearrange.pipeline:solve_outcome", "time_limit": 20, "grace": 5}


def test_memory_exhausted_inside_the_pipeline_is_out_of_memory():
    """The pipeline catches the planner's MemoryError as `error`; the row says out_of_memory."""
    task = fake_task("bench_hog", instance={"seed": 1, "id": "s1"}, memory_limit=300, **REAL)
    row = run_isolated(task)
    assert row["status"] == "out_of_memory", row
    assert "MemoryError" in row["message"]


def test_plan_the_checker_rejects_is_invalid():
    row = run_isolated(fake_task("bench_partial", instance={"seed": 1, "id": "s1"}, **REAL))
    assert row["status"] == "invalid", row
    assert row["checked"] is False and row["message"]


def test_a_flooded_log_is_cut_with_a_line_saying_so(tmp_path):
    row = run_isolated(fake_task("bench_print", time_limit=1.0, log_limit=0.25), tmp_path)
    assert row["status"] == "timeout"
    text = (tmp_path / row["log"]).read_text()
    assert row["log_cut_bytes"] > 0
    assert 0.2 * 2**20 < len(text) <= 0.25 * 2**20 + 200
    assert text.startswith("line 0 ") and text.rstrip().endswith("the last line")
    assert f"log cut: {row['log_cut_bytes']} bytes of output dropped here" in text


def test_a_planner_subprocess_dies_with_its_run():
    import psutil

    before = {p.pid for p in psutil.process_iter()}
    row = run_isolated(fake_task("bench_spawn", time_limit=0.5, grace=0.5))
    assert row["status"] == "killed"
    left = []
    for p in psutil.process_iter():
        try:
            new = p.pid not in before and p.status() != psutil.STATUS_ZOMBIE
            if new and "bench_spawn child" in " ".join(p.cmdline()):
                left.append(p)
        except psutil.Error:
            continue
    assert left == []

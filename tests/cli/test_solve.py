"""`rearrange solve` and `rearrange planners`: exit codes, output files, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from rearrange.cli import main
from rearrange.cli.solve import parse_param
from rearrange.plan import load_plan


def test_solve_example_writes_a_checked_plan(tmp_path: Path, capsys) -> None:
    out = tmp_path / "plan.json"
    rc = main(["solve", "--example", "l-with-post", "-p", "dfs_dp", "-o", str(out)])
    assert rc == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("solved: 2 transfers, 0 buffers")
    plan = load_plan(out)
    assert plan.status == "solved" and len(plan.moves) == 2
    assert main(["check", str(out)]) == 0


def test_unsolved_instance_exits_1_and_still_writes_the_plan(tmp_path: Path, capsys) -> None:
    out = tmp_path / "plan.json"
    rc = main(["solve", "--example", "swap-and-shift", "-p", "mrs", "-o", str(out)])
    assert rc == 1
    assert capsys.readouterr().out.startswith("infeasible")
    plan = load_plan(out)
    assert plan.status == "infeasible" and plan.moves == []


def test_solve_file_with_params_and_seed(tmp_path: Path, capsys) -> None:
    from rearrange import examples

    src = examples.path("l-with-post")
    out = tmp_path / "p.json"
    rc = main(
        [
            "solve",
            str(src),
            "-p",
            "dfs_dp",
            "--param",
            "pruning=false",
            "--seed",
            "4",
            "-o",
            str(out),
        ]
    )
    assert rc == 0
    stats = json.loads(out.read_text())["stats"]
    assert stats["params"] == {"pruning": False, "max_memory_mib": 4096}
    assert stats["seed"] == 4


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["solve"], "either an INSTANCE"),
        (["solve", "--example", "nope"], "unknown example"),
        (["solve", "--example", "l-with-post", "-p", "nope"], "unknown planner"),
        (["solve", "--example", "l-with-post", "--param", "speed=3"], "no parameter"),
        (["solve", "--example", "l-with-post", "--param", "pruning"], "key=value"),
        (["solve", "--example", "l-with-post", "--param", "pruning=3"], "true or false"),
        (["solve", "--example", "l-with-post", "--time-limit", "0"], "--time-limit"),
        (["solve", "--example", "l-with-post", "--seed", "-1"], "--seed"),
        (["solve", "/does/not/exist.json"], "exist.json"),
    ],
)
def test_bad_input_gives_one_line_and_exit_2(args: list[str], needle: str, capsys) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err
    assert len(err.splitlines()) == 1
    assert "Traceback" not in err


def test_bad_output_path_is_a_one_line_error(capsys) -> None:
    rc = main(["solve", "--example", "l-with-post", "-o", "/no/such/dir/plan.json"])
    assert rc == 2
    assert "cannot write" in capsys.readouterr().err


def test_render_writes_a_picture(tmp_path: Path, capsys) -> None:
    out = tmp_path / "plan.png"
    rc = main(["solve", "--example", "l-with-post", "-p", "fmrs", "--render", str(out)])
    assert rc == 0
    assert out.stat().st_size > 0


def test_bad_render_name_fails_before_solving(tmp_path: Path, capsys) -> None:
    out = tmp_path / "plan.json"
    rc = main(
        ["solve", "--example", "l-with-post", "-o", str(out), "--render", str(tmp_path / "x.jpg")]
    )
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "x.jpg" in err[0] and "picture type" in err[0]
    assert not out.exists()  # nothing was solved


def test_parse_param_reads_json_values() -> None:
    assert parse_param("pruning=false") == ("pruning", False)
    assert parse_param("candidates=4") == ("candidates", 4)
    assert parse_param("grace = 0.5") == ("grace", 0.5)
    assert parse_param("name=abc") == ("name", "abc")


def test_planners_lists_every_planner_once(capsys) -> None:
    from rearrange.planners import planner_names

    assert main(["planners"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    names = [line.split(":")[0].split(" ")[0] for line in lines]
    assert names == planner_names()
    dfs = next(line for line in lines if line.startswith("dfs_dp"))
    assert "complete" in dfs and "pruning=true" in dfs
    assert any("(default)" in line for line in lines)


def test_real_console_script_runs(tmp_path: Path) -> None:
    exe = Path(sys.executable).with_name("rearrange")
    out = tmp_path / "p.json"
    proc = subprocess.run(
        [str(exe), "solve", "--example", "l-with-post", "-p", "dfs_dp", "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("solved")
    bad = subprocess.run(
        [str(exe), "solve", "--example", "l-with-post", "-p", "nope"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2
    assert len(bad.stderr.strip().splitlines()) == 1

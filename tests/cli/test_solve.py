"""`rearrange solve` and `rearrange planners`: exit codes, output files, one-line errors."""

from __future__ import annotations

import json
import os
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
    assert line.startswith("solved: 2 transfers (lower bound 2 = 1.00x), 0 buffers")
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


# -------------------------------------------------- issue 11: outputs checked before solving
def instance_file(tmp_path: Path) -> Path:
    from rearrange import examples

    path = tmp_path / "i.json"
    examples.load("l-with-post").save(path)
    return path


def test_solve_refuses_to_overwrite_its_instance(tmp_path: Path, capsys) -> None:
    inst = instance_file(tmp_path)
    before = inst.read_text()
    for same in (str(inst), str(tmp_path / "." / "i.json")):
        assert main(["solve", str(inst), "-o", same]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "it is the input file" in err
    assert inst.read_text() == before


@pytest.mark.parametrize(
    ("output", "needle"),
    [
        ("{tmp}/missing/p.json", "directory {tmp}/missing does not exist"),
        ("{tmp}", "it is a directory"),
        ("{tmp}/i.json/p.json", "is not a directory"),
    ],
)
def test_unwritable_output_is_found_before_solving(
    tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch, output: str, needle: str
) -> None:
    import rearrange.pipeline as run_module

    def no_solving(*args: object, **kwargs: object) -> None:
        raise AssertionError("solved although the output cannot be written")

    monkeypatch.setattr(run_module, "solve_outcome", no_solving)
    inst = instance_file(tmp_path)
    assert main(["solve", str(inst), "-o", output.format(tmp=tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle.format(tmp=tmp_path) in err, err


def test_a_folder_that_takes_no_new_file_is_found_before_solving(
    tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    import tempfile

    import rearrange.pipeline as run_module

    inst = instance_file(tmp_path)
    monkeypatch.setattr(run_module, "solve_outcome", None)  # calling it would be a TypeError

    def refuse(*args: object, **kwargs: object) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    assert main(["solve", str(inst), "-o", str(tmp_path / "p.json")]) == 2
    err = capsys.readouterr().err
    assert err == f"error: cannot write {tmp_path / 'p.json'}: Permission denied\n"


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a read-only folder")
def test_read_only_folder_is_found_before_solving(tmp_path: Path, capsys) -> None:
    inst = instance_file(tmp_path)
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        assert main(["solve", str(inst), "-o", str(locked / "p.json")]) == 2
    finally:
        locked.chmod(0o755)
    assert "cannot write" in capsys.readouterr().err


def test_a_failed_write_leaves_the_old_plan_and_no_temporary_file(
    tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    import os as os_module

    out = tmp_path / "p.json"
    out.write_text("old")
    inst = instance_file(tmp_path)

    def full_disk(src: object, dst: object) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os_module, "replace", full_disk)
    assert main(["solve", str(inst), "-o", str(out)]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert out.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["i.json", "p.json"]


def test_render_and_output_must_differ(tmp_path: Path, capsys) -> None:
    inst = instance_file(tmp_path)
    out = str(tmp_path / "p.png")
    assert main(["solve", str(inst), "-o", out, "--render", out]) == 2
    assert "--render and --output are both" in capsys.readouterr().err


# ---------------------------------------------------------------- issue 11: planner flags
def test_an_empty_planner_name_is_an_error(capsys) -> None:
    assert main(["solve", "--example", "l-with-post", "-p", ""]) == 2
    assert capsys.readouterr().err == (
        "error: --planner is empty: name a planner (see: rearrange planners)\n"
    )


def test_a_repeated_param_is_an_error(capsys) -> None:
    args = ["solve", "--example", "l-with-post", "-p", "dfs_dp"]
    assert main([*args, "--param", "pruning=true", "--param", "pruning=false"]) == 2
    err = capsys.readouterr().err
    assert err == "error: --param pruning is given twice (True and False): give it once\n"

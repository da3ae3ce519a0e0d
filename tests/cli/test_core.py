"""`rearrange generate | check | schema | graph`: outputs, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from cli_helpers import one_line_error, run

from rearrange import examples
from rearrange.instance import load_instance
from rearrange.schema import schema_text

RUN = [sys.executable, "-m", "rearrange"]


# ------------------------------------------------------------------------------ generate
def test_generate_to_file_and_stdout_are_identical(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out_file = tmp_path / "g.json"
    args = ["generate", "--objects", "6", "--density", "0.2", "--buffers", "2", "--seed", "5"]
    code, out, err = run(capsys, *args, "-o", str(out_file))
    assert (code, out, err) == (0, "", "")
    code, out, _ = run(capsys, *args)
    assert code == 0
    assert out == out_file.read_text()
    inst = load_instance(out_file)
    assert inst.n == 6 and len(inst.buffers) == 2
    assert inst.metadata["seed"] == 5 and inst.metadata["density"] == 0.2


def test_generate_width_height(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_file = tmp_path / "g.json"
    code, _, _ = run(
        capsys, "generate", "-n", "3", "-d", "0.1", "--width", "50", "--height", "20",
        "-o", str(out_file),
    )  # fmt: skip
    assert code == 0
    assert load_instance(out_file).workspace.model_dump() == {"width": 50.0, "height": 20.0}


@pytest.mark.parametrize(
    ("flags", "expected"),
    [
        (["--objects", "0", "--density", "0.2"], "--objects must be >= 1, got 0"),
        (["--objects", "5", "--density", "0"], "--density must be in (0, 1), got 0"),
        (["--objects", "5", "--density", "1.5"], "--density must be in (0, 1)"),
        (["--objects", "5", "--density", "nan"], "--density must be in (0, 1), got nan"),
        (["-n", "5", "-d", "0.2", "--width", "-3"], "--width must be a finite number > 0"),
        (["-n", "5", "-d", "0.2", "--height", "inf"], "--height must be a finite number > 0"),
        (["-n", "5", "-d", "0.2", "--buffers", "-1"], "--buffers must be >= 0"),
        (["-n", "5", "-d", "0.2", "--seed", "-1"], "--seed must be >= 0"),
        (["-n", "five", "-d", "0.2"], "'--objects'"),
        (["-d", "0.2"], "--objects"),
        (["-n", "60", "-d", "0.7"], "density 0.7 is too high"),
    ],
)
def test_generate_bad_flags(
    flags: list[str], expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = run(capsys, "generate", *flags)
    assert code == 2 and out == ""
    one_line_error(err, expected)


def test_generate_unwritable_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "generate", "-n", "2", "-d", "0.1", "-o", str(tmp_path / "x/y"))
    assert code == 2
    one_line_error(err, "cannot write")


# ------------------------------------------------------------------------------ check
def test_check_valid_plan(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "check", str(examples.path("swap-and-shift", "plan")))
    assert code == 0 and err == ""
    assert out == "valid plan: 4 transfers, 1 buffer move, every disc ends on its goal\n"


def test_check_invalid_plan_exits_1_with_the_violation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = json.loads(examples.path("swap-and-shift", "plan").read_text())
    data["moves"][0]["path"][1] = [9.5, 4.0]  # object 2 first goes up (fine), then...
    data["moves"][0]["path"].append([6.5, 4.0])  # ...drives into object 1 at (6, 4)
    bad = tmp_path / "bad.plan.json"
    bad.write_text(json.dumps(data))
    code, out, _ = run(capsys, "check", str(bad))
    assert code == 1
    assert out.startswith("invalid plan: move 0 (object 2), segment 1")
    assert "from object 1" in out and "at least 2 (2 x radius)" in out
    assert out.count("\n") == 1


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (None, "cannot read"),
        ("{", "is not valid JSON"),
        ('{"format": "rearrangement-plan/1", "x": NaN}', "NaN is not a finite number"),
        ('{"format": "rearrangement-plan/1"}', "missing field 'instance'"),
    ],
)
def test_check_unreadable_files_exit_2(
    tmp_path: Path, content: str | None, expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "p.json"
    if content is not None:
        path.write_text(content)
    code, _, err = run(capsys, "check", str(path))
    assert code == 2
    one_line_error(err, expected)


def test_check_an_instance_file_by_mistake(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "check", str(examples.path("swap-and-shift")))
    assert code == 2
    one_line_error(err, "this is an instance")


# ------------------------------------------------------------------------------ schema
@pytest.mark.parametrize("kind", ["instance", "plan"])
def test_schema_prints_the_committed_text(kind: str, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "schema", kind)
    assert code == 0 and out == schema_text(kind)  # type: ignore[arg-type]


def test_schema_unknown_kind(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "schema", "board")
    assert code == 2
    one_line_error(err, "unknown schema 'board'")


# ------------------------------------------------------------------------------ graph
def test_graph_text_and_json(capsys: pytest.CaptureFixture[str]) -> None:
    path = str(examples.path("swap-and-shift"))
    code, out, _ = run(capsys, "graph", path, "--json")
    assert code == 0
    info = json.loads(out)
    assert info["objects"] == 3 and info["poses"] == 7
    assert info["faces"] > 1 and info["adjacencies"] >= info["faces"] - 1
    assert info["build_seconds"] >= 0
    code, out, _ = run(capsys, "graph", path)
    assert code == 0
    assert out.startswith(f"{info['faces']} faces, {info['adjacencies']} adjacencies, 7 poses")
    code, out2, _ = run(capsys, "graph", "--example", "swap-and-shift", "--json")
    assert code == 0 and json.loads(out2)["faces"] == info["faces"]


def test_graph_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "graph", str(tmp_path / "none.json"))
    assert code == 2
    one_line_error(err, "cannot read")
    code, _, err = run(capsys, "graph")
    assert code == 2
    one_line_error(err, "give either an INSTANCE file or --example NAME")
    code, _, err = run(capsys, "graph", "--example", "nope")
    assert code == 2
    one_line_error(err, "unknown example instance 'nope'")


# ------------------------------------------------------------------------------ real processes
def test_console_script_round_trip(tmp_path: Path) -> None:
    exe = Path(sys.executable).with_name("rearrange")
    cmd = [str(exe)] if exe.exists() else RUN
    gen = subprocess.run(
        [*cmd, "generate", "-n", "4", "-d", "0.1", "--seed", "1"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert gen.returncode == 0, gen.stderr
    assert json.loads(gen.stdout)["metadata"]["seed"] == 1
    ok = subprocess.run(
        [*cmd, "check", str(examples.path("swap-and-shift", "plan"))],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert ok.returncode == 0 and ok.stdout.startswith("valid plan")
    bad = subprocess.run(
        [*cmd, "generate", "-n", "0", "-d", "0.1"], capture_output=True, text=True, check=False
    )
    assert bad.returncode == 2
    assert bad.stderr == "error: --objects must be >= 1, got 0\n"


# -------------------------------------------- issue 11: check --instance (an edited copy)
def plan_and_instance(tmp_path: Path) -> tuple[Path, Path, dict]:
    plan = json.loads(examples.path("swap-and-shift", "plan").read_text())
    inst_file = tmp_path / "i.json"
    inst_file.write_text(json.dumps(plan["instance"]))
    return tmp_path / "p.json", inst_file, plan


def test_check_against_the_posed_instance(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan_file, inst_file, plan = plan_and_instance(tmp_path)
    plan_file.write_text(json.dumps(plan))
    code, out, err = run(capsys, "check", str(plan_file), "--instance", str(inst_file))
    assert (code, err) == (0, "") and out.startswith("valid plan")


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (lambda i: i.update(radius=i["radius"] / 2), "radius is 0.5 in the plan's copy, 1.0"),
        (lambda i: i["goals"].reverse(), "goals[0] is"),
        (lambda i: (i["starts"].pop(), i["goals"].pop()), "copy has 2 goals, the instance 3"),
        (lambda i: i["workspace"].update(width=100), "workspace is"),
    ],
)
def test_a_plan_whose_copy_of_the_instance_was_edited_fails(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], edit: object, expected: str
) -> None:
    plan_file, inst_file, plan = plan_and_instance(tmp_path)
    edit(plan["instance"])  # type: ignore[operator]
    plan["moves"] = [m for m in plan["moves"] if m["object"] < len(plan["instance"]["starts"])]
    plan_file.write_text(json.dumps(plan))
    code, out, err = run(capsys, "check", str(plan_file), "--instance", str(inst_file))
    assert (code, err) == (1, "")
    assert out.startswith(f"invalid plan: it was not made for {inst_file}: ") and expected in out


def test_metadata_of_the_copy_may_differ(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan_file, inst_file, plan = plan_and_instance(tmp_path)
    plan["instance"]["metadata"] = {"note": "solved on a train"}
    plan_file.write_text(json.dumps(plan))
    code, _, _ = run(capsys, "check", str(plan_file), "--instance", str(inst_file))
    assert code == 0


def test_check_instance_must_be_an_instance(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan_file, _, plan = plan_and_instance(tmp_path)
    plan_file.write_text(json.dumps(plan))
    code, _, err = run(capsys, "check", str(plan_file), "--instance", str(plan_file))
    assert code == 2
    one_line_error(err, "p.json")


# ------------------------------------------------- issue 11: stdout to a full disk, limits
class FullDisk:
    """A standard output on a full disk: every write fails with ENOSPC."""

    def write(self, text: str) -> int:
        raise OSError(28, "No space left on device")

    def flush(self) -> None:
        raise OSError(28, "No space left on device")


@pytest.mark.parametrize(
    "args",
    [
        ["schema", "plan"],
        ["generate", "-n", "3", "-d", "0.1"],
        ["solve", "--example", "l-with-post", "-p", "dfs_dp"],
        ["check", str(examples.path("swap-and-shift", "plan"))],
        ["graph", "--example", "l-with-post"],
        ["planners"],
        ["version"],
    ],
)
def test_a_full_stdout_is_a_one_line_error(
    args: list[str], capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from rearrange.cli import main

    monkeypatch.setattr(sys, "stdout", FullDisk())
    code = main(args)
    err = capsys.readouterr().err
    assert code == 2
    one_line_error(err, "cannot write to standard output: No space left on device")


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["schema", "plan"], ["generate", "-n", "3", "-d", "0.1"]])
def test_console_script_to_dev_full(args: list[str]) -> None:
    with open("/dev/full", "w") as full:
        done = subprocess.run([*RUN, *args], stdout=full, stderr=subprocess.PIPE, text=True)
    assert done.returncode == 2
    one_line_error(done.stderr, "cannot write to standard output")


NESTED = "[" * 100_000 + "]" * 100_000


@pytest.mark.parametrize(
    "command",
    [
        ["solve", "{f}"],
        ["check", "{f}"],
        ["graph", "{f}"],
        ["render", "{f}", "-o", "{tmp}/a.png"],
        ["check", str(examples.path("swap-and-shift", "plan")), "--instance", "{f}"],
    ],
)
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (NESTED, "nested 100000 levels deep; at most 64 are supported"),
        ('{"format": "rearrangement-instance/1", "radius": ' + "7" * 5000 + "}",
         "an integer has 5000 digits; at most 300 are supported"),
        ('{"format": "rearrangement-plan/1", "stats": ' + '{"a":' * 70 + "1" + "}" * 70 + "}",
         "nested 71 levels deep"),
    ],
)  # fmt: skip
def test_hostile_files_give_one_line(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    command: list[str],
    text: str,
    expected: str,
) -> None:
    f = tmp_path / "hostile.json"
    f.write_text(text)
    code, _, err = run(capsys, *[a.format(f=f, tmp=tmp_path) for a in command])
    assert code == 2
    one_line_error(err, expected)


def test_binary_files_give_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "noise.json"
    f.write_bytes(bytes(range(256)) * 8)
    for command in (["render", str(f), "-o", str(tmp_path / "a.png")], ["check", str(f)]):
        code, _, err = run(capsys, *command)
        assert code == 2
        one_line_error(err, "it is not UTF-8 text")


@pytest.mark.parametrize(
    ("workspace", "radius", "expected"),
    [
        ({"width": 1e155, "height": 8}, 1, "workspace.width is 1e+155: magnitudes above 1e+100"),
        ({"width": 10, "height": 8}, 1e-200, "radius is 1e-200: radii below 1e-100"),
    ],
)
def test_graph_refuses_what_doubles_cannot_hold(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    workspace: dict,
    radius: float,
    expected: str,
) -> None:
    f = tmp_path / "i.json"
    inst = {"format": "rearrangement-instance/1", "workspace": workspace, "radius": radius,
            "starts": [[3, 4]], "goals": [[5, 4]]}  # fmt: skip
    f.write_text(json.dumps(inst))
    code, _, err = run(capsys, "graph", str(f))
    assert code == 2
    one_line_error(err, expected)

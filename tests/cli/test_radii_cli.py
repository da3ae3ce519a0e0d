"""The command line with discs of different sizes: generate --radii, solve, check, render."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
from cli_helpers import one_line_error, run

from rearrange import examples
from rearrange.instance import load_instance
from rearrange.plan import Plan, PlanMove
from rearrange.planners import get_planner, planner_names

#: the planners that still take discs of one size only

MIXED = {
    "format": "rearrangement-instance/2",
    "workspace": {"width": 20, "height": 10},
    "radii": [1.5, 1.5, 1.0],
    "starts": [[10, 2], [10, 8], [3, 5]],
    "goals": [[10, 2], [10, 8], [17, 5]],
}


@pytest.fixture
def mixed_file(tmp_path: Path) -> Path:
    p = tmp_path / "mixed.json"
    p.write_text(json.dumps(MIXED))
    return p


@pytest.mark.parametrize("planner", [None, "dfs_dp"])
def test_solve_plans_mixed_radii(
    mixed_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], planner: str | None
) -> None:
    args = ["solve", str(mixed_file), "-o", str(tmp_path / "p.json")]
    args += ["-p", planner] if planner else []
    code, _, _ = run(capsys, *args)
    assert code == 0
    plan = Plan.model_validate_json((tmp_path / "p.json").read_text())
    assert plan.status == "solved" and [m.object for m in plan.moves] == [2]
    code, out, _ = run(capsys, "check", str(tmp_path / "p.json"))
    assert code == 0, out


def test_solve_refuses_mixed_radii_with_exit_2_for_one_radius_planners(
    mixed_file: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    name = "dense"  # every planner takes mixed radii now: make one refuse them for the test
    cls = get_planner(name)
    monkeypatch.setattr(cls, "capabilities", replace(cls.capabilities, mixed_radii=False))
    args = ["solve", str(mixed_file), "-o", str(tmp_path / "p.json"), "-p", name]
    code, _, err = run(capsys, *args)
    assert code == 2
    one_line_error(err, f"planner {name!r} does not support discs of different")
    assert not (tmp_path / "p.json").exists()


def test_graph_of_mixed_radii_counts_every_graph_per_radius(
    mixed_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, _ = run(capsys, "graph", str(mixed_file), "--json")
    assert code == 0
    info = json.loads(out)
    # 6 poses, and the small disc's start and goal again as buffers for the big discs
    assert info["poses"] == 8 and info["faces"] > 0 and info["adjacencies"] > 0


def test_generate_with_radii_writes_v2_and_without_v1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "g.json"
    code, _, _ = run(
        capsys, "generate", "-n", "12", "-d", "0.25", "--radii", "0.5:1.5", "-o", str(out)
    )
    assert code == 0
    inst = load_instance(out)
    assert inst.format == "rearrangement-instance/2" and len(set(inst.radii)) == 12
    code, text, _ = run(capsys, "generate", "-n", "12", "-d", "0.25")
    assert code == 0 and json.loads(text)["format"] == "rearrangement-instance/1"
    code, same, _ = run(capsys, "generate", "-n", "12", "-d", "0.25", "--radii", "2:2")
    assert code == 0 and same == text


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ("1", "--radii expects MIN:MAX"),
        ("a:b", "--radii expects MIN:MAX"),
        ("1:nan", "--radii expects MIN:MAX"),
        ("1.5:0.5", "--radii needs 0 < MIN <= MAX"),
        ("-1:1", "--radii needs 0 < MIN <= MAX"),
    ],
)
def test_generate_bad_radii(value: str, expected: str, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "generate", "-n", "5", "-d", "0.2", f"--radii={value}")
    assert code == 2 and out == ""
    one_line_error(err, expected)


def test_check_judges_each_pair_by_its_radii(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from rearrange.instance import parse_instance

    through = [PlanMove(object=2, path=[(3, 5), (10, 5), (17, 5)])]
    small = Plan(instance=parse_instance(MIXED), planner="hand", status="solved", moves=through)
    (tmp_path / "small.json").write_text(small.dumps())
    code, out, _ = run(capsys, "check", str(tmp_path / "small.json"))
    assert code == 0 and out.startswith("valid plan")
    big = Plan(
        instance=parse_instance({**MIXED, "radii": [1.5, 1.5, 2.0]}),
        planner="hand",
        status="solved",
        moves=through,
    )
    (tmp_path / "big.json").write_text(big.dumps())
    code, out, _ = run(capsys, "check", str(tmp_path / "big.json"))
    assert code == 1 and "(radius 2 + radius 0)" in out


def test_render_draws_mixed_discs_and_the_regions_of_each_size(
    mixed_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, _ = run(capsys, "render", str(mixed_file), "-o", str(tmp_path / "m.png"))
    assert code == 0 and (tmp_path / "m.png").stat().st_size > 0
    pictures = []
    for obj in ("0", "1", "2"):
        out = tmp_path / f"r{obj}.png"
        code, _, _ = run(capsys, "render", str(mixed_file), "-o", str(out), "--regions-for", obj)
        assert code == 0
        pictures.append(out.read_bytes())
    big, big_too, small = pictures
    assert big == big_too and big != small  # one graph per radius


def test_regions_for_shows_the_same_graph_for_equal_discs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = str(examples.path("swap-and-shift"))
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert run(capsys, "render", src, "-o", str(a), "--regions")[0] == 0
    assert run(capsys, "render", src, "-o", str(b), "--regions-for", "2")[0] == 0
    assert a.read_bytes() == b.read_bytes()
    code, _, err = run(capsys, "render", src, "-o", str(b), "--regions-for", "9")
    assert code == 2
    one_line_error(err, "--regions-for 9: the instance has 3 objects (0..2)")


def test_schema_describes_both_formats(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "schema", "instance")
    schema = json.loads(out)
    assert code == 0 and schema["properties"]["format"]["enum"][1] == "rearrangement-instance/2"
    assert schema["oneOf"] == [{"required": ["radius"]}, {"required": ["radii"]}]


def test_planners_say_which_take_discs_of_different_sizes(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from rearrange.planners import get_planner

    code, out, _ = run(capsys, "planners")
    assert code == 0
    lines = {line.split(":")[0].split(" ")[0]: line for line in out.splitlines()}
    for name in planner_names():
        flag = "any sizes" if get_planner(name).capabilities.mixed_radii else "one size"
        assert f", {flag}]" in lines[name], name
    assert ", any sizes]" in lines["dfs_dp"]

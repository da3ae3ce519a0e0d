"""The CLI fuzz suite over rearrangement-instance/2 files and the --radii / --regions-for flags.

Same contract as :mod:`test_cli_fuzz`: exit 0/1 with a silent stderr, or exit 2 with exactly
one ``error:`` line; never a traceback, an internal error or a hang.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_cli_fuzz import (
    FUZZ,
    OPTION_VALUES,
    assert_clean_outcome,
    mangled_text,
    mutated,
    run_cli,
    to_text,
    write,
)

from rearrange.generation import generate_instance
from rearrange.plan import Plan, PlanMove

MIXED = generate_instance(5, 0.2, width=20, height=10, seed=1, radii_spread=(0.5, 1.5))
MIXED_JSON = MIXED.to_json_dict()
GAP = {
    "format": "rearrangement-instance/2",
    "workspace": {"width": 20, "height": 10},
    "radii": [1.5, 1.5, 1.0],
    "starts": [[10, 2], [10, 8], [3, 5]],
    "goals": [[10, 2], [10, 8], [17, 5]],
}
GAP_PLAN = json.loads(
    Plan.model_validate(
        {
            "instance": GAP,
            "planner": "hand",
            "status": "solved",
            "moves": [PlanMove(object=2, path=[(3, 5), (10, 5), (17, 5)])],
        }
    ).dumps()
)

V2_FILES = st.one_of(
    mutated(MIXED_JSON).map(to_text),
    mutated(GAP).map(to_text),
    mutated(GAP_PLAN).map(to_text),
    mangled_text(GAP_PLAN),
)


@FUZZ
@given(text=V2_FILES)
def test_check_and_graph_never_crash_on_v2_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str
) -> None:
    f = write(tmp_path, "fuzz.json", text)
    for args in (["check", str(f)], ["graph", str(f)]):
        code, _, err = run_cli(capsys, args)
        assert_clean_outcome(args, code, err)


@FUZZ
@given(text=V2_FILES, planner=st.sampled_from(["dfs_dp", "informed", "clearing"]))
def test_solve_never_crashes_on_v2_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, planner: str
) -> None:
    f = write(tmp_path, "fuzz.json", text)
    args = ["solve", str(f), "-p", planner, "-t", "2", "-o", str(tmp_path / "plan.json")]
    code, _, err = run_cli(capsys, args)
    assert_clean_outcome(args, code, err)
    if code in (0, 1):  # whatever was solved checks valid
        code, out, _ = run_cli(capsys, ["check", str(tmp_path / "plan.json"), "--instance", str(f)])
        assert code == 0, out


@settings(FUZZ, max_examples=15)
@given(
    text=V2_FILES,
    regions=st.one_of(st.none(), OPTION_VALUES, st.sampled_from(["0", "1", "2", "-1", "99"])),
)
def test_render_never_crashes_on_v2_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, regions: str | None
) -> None:
    out = tmp_path / "picture.png"
    args = ["render", str(write(tmp_path, "fuzz.json", text)), "-o", str(out), "--width", "160"]
    if regions is not None:
        args += [f"--regions-for={regions}"]
    code, _, err = run_cli(capsys, args)
    assert_clean_outcome(args, code, err)
    out.unlink(missing_ok=True)


SPREADS = st.one_of(
    OPTION_VALUES,
    st.tuples(OPTION_VALUES, OPTION_VALUES).map(lambda t: f"{t[0]}:{t[1]}"),
    st.sampled_from(["0.5:1.5", "1:1", "1:3", ":", "1:", ":1", "1:2:3", "1e-300:1", "1:1e300"]),
)


@FUZZ
@given(
    objects=st.sampled_from(["1", "5", "30"]),
    density=st.sampled_from(["0.1", "0.3", "0.6"]),
    spread=SPREADS,
)
def test_generate_with_radii_never_crashes(
    capsys: pytest.CaptureFixture[str], objects: str, density: str, spread: str
) -> None:
    args = ["generate", "--objects", objects, "--density", density, f"--radii={spread}"]
    code, out, err = run_cli(capsys, args)
    assert_clean_outcome(args, code, err)
    if code == 0:
        assert json.loads(out)["format"].startswith("rearrangement-instance/")

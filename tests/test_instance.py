"""Instance validation: every bad input gives an InstanceError naming the field, disc or pair."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import shapely

from rearrange import examples
from rearrange.instance import Instance, InstanceError, load_instance, parse_instance

BASE: dict[str, Any] = {
    "format": "rearrangement-instance/1",
    "workspace": {"width": 10, "height": 10},
    "radius": 1,
    "starts": [[2, 2], [5, 5]],
    "goals": [[8, 8], [5, 2]],
}
SQUARE = [[0, 0], [10, 0], [10, 10], [0, 10]]


def variant(**changes: Any) -> dict[str, Any]:
    data = copy.deepcopy(BASE)
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    return data


def error_of(data: Any) -> str:
    with pytest.raises(InstanceError) as info:
        parse_instance(data)
    return str(info.value)


def test_valid_instance_loads_with_derived_geometry() -> None:
    inst = parse_instance(BASE)
    assert inst.n == 2
    assert inst.size == 10
    assert inst.tolerance == pytest.approx(1e-7)
    assert inst.poses().shape == (4, 2)
    assert inst.free_space.equals(shapely.box(1, 1, 9, 9))


def test_round_trip_through_json_is_identical(tmp_path: Path) -> None:
    inst = parse_instance(BASE)
    inst.save(tmp_path / "i.json")
    again = load_instance(tmp_path / "i.json")
    assert again == inst
    assert again.dumps() == inst.dumps()


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("{not json", "is not valid JSON"),
        ('{"radius": NaN}', "NaN is not a finite number"),
        ('{"radius": Infinity}', "Infinity is not a finite number"),
        ("[1, 2]", "must be a JSON object, got list"),
        (json.dumps(BASE).replace('"radius": 1', '"radius": 1e400'), "radius is inf"),
    ],
)
def test_file_level_errors(tmp_path: Path, text: str, expected: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(InstanceError, match=expected) as info:
        load_instance(path)
    assert str(path) in str(info.value)


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(InstanceError, match=r"cannot read .*missing\.json"):
        load_instance(tmp_path / "missing.json")
    binary = tmp_path / "bin.json"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InstanceError, match="not UTF-8"):
        load_instance(binary)


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        (variant(format="rearrangement-instance/9"), "unknown format 'rearrangement-instance/9'"),
        (variant(format=None), "missing field 'format'"),
        (variant(radius=None), "missing field 'radius'"),
        (variant(starts=None), "missing field 'starts'"),
        (variant(workspace={"width": 10}), "missing field 'workspace.height'"),
        (variant(workspace=5), "workspace must be an object"),
        (variant(workspace={"size": 3}), 'workspace needs either "width" and "height"'),
        (variant(radius="1"), "radius must be a number, got '1'"),
        (variant(radius=True), "radius must be a number, got True"),
        (variant(radius=math.nan), "radius is nan, which is not a finite number"),
        (variant(radius=math.inf), "radius is inf"),
        (variant(radius=0), "radius must be greater than 0, got 0"),
        (variant(radius=-2.5), "radius must be greater than 0, got -2.5"),
        (variant(workspace={"width": -1, "height": 3}), "workspace.width must be greater than 0"),
        (variant(workspace={"width": 10, "height": math.inf}), "workspace.height is inf"),
        (variant(starts=5), "starts must be a list of"),
        (variant(starts=[[2, 2], [5]]), "starts[1] must be a pair [x, y]"),
        (variant(starts=[[2, 2], [5, "a"]]), "starts[1] y must be a number, got 'a'"),
        (variant(goals=[[math.nan, 2], [5, 2]]), "goals[0] x is nan"),
        (variant(buffers=[[5, math.inf]]), "buffers[0] y is inf"),
        (variant(extra=1), "unknown field 'extra'"),
        (variant(metadata=[1]), "metadata"),
        (variant(metadata={"a": {"b": [1, math.inf]}}), "metadata.a.b[1] is inf"),
        (variant(starts=[], goals=[]), "starts is empty"),
    ],
)
def test_field_errors_name_the_field(data: dict[str, Any], expected: str) -> None:
    msg = error_of(data)
    assert expected in msg, msg


def test_lengths_differ() -> None:
    msg = error_of(variant(starts=[[2, 2], [5, 5], [8, 3]]))
    assert "starts has 3 discs but goals has 2" in msg


def test_disc_poking_out_of_rectangle_says_which_and_by_how_much() -> None:
    msg = error_of(variant(starts=[[2, 2], [9.25, 5]]))
    assert msg.startswith("starts[1] at (9.25, 5) pokes out of the workspace by 0.25")


def test_disc_outside_workspace() -> None:
    msg = error_of(variant(goals=[[8, 8], [-3, 5]]))
    assert msg.startswith("goals[1] at (-3, 5) is outside the workspace")
    assert "pokes out by 4" in msg


def test_disc_inside_a_hole() -> None:
    ws = {"polygon": SQUARE, "holes": [[[4, 4], [6, 4], [6, 6], [4, 6]]]}
    msg = error_of(variant(workspace=ws))
    assert msg.startswith("starts[1] at (5, 5) is inside hole 0")
    assert "overlaps the obstacle by 2" in msg


def test_disc_poking_into_a_hole() -> None:
    ws = {"polygon": SQUARE, "holes": [[[4, 5.5], [6, 5.5], [6, 8], [4, 8]]]}
    msg = error_of(variant(workspace=ws))
    assert msg.startswith("starts[1] at (5, 5) pokes into hole 0 by 0.5")


def test_buffer_poking_out_is_rejected_but_buffers_may_overlap_discs() -> None:
    assert "buffers[0] at (0.5, 5) pokes out" in error_of(variant(buffers=[[0.5, 5]]))
    inst = parse_instance(variant(buffers=[[5, 5.5], [5, 6]]))
    assert len(inst.buffers) == 2


def test_pair_closer_than_two_radii_names_pair_and_distance() -> None:
    msg = error_of(variant(starts=[[5, 3.5], [5, 5]]))
    assert msg.startswith("starts[0] and starts[1] overlap: their centres are 1.5 apart")
    msg = error_of(variant(goals=[[8, 8], [8, 8]]))
    assert "goals[0] and goals[1] overlap: their centres are 0 apart" in msg


def test_touching_discs_and_walls_are_feasible() -> None:
    inst = parse_instance(variant(starts=[[5, 3], [5, 5]], goals=[[1, 1], [9, 9]]))
    assert inst.n == 2


def test_tolerance_is_relative_to_the_radius_not_the_workspace() -> None:
    big = {"width": 1e6, "height": 1000}
    eps = 1e-7  # radius 1
    ok = variant(workspace=big, starts=[[5, 5], [5, 7 - 0.5 * eps]], goals=[[100, 100], [1, 200]])
    assert parse_instance(ok).tolerance == pytest.approx(eps)
    bad = variant(workspace=big, starts=[[5, 5], [5, 7 - 3 * eps]], goals=[[100, 100], [1, 200]])
    assert "overlap" in error_of(bad)


def test_starts_far_apart_from_overlapping_in_a_huge_workspace_are_refused() -> None:
    # issue 11 item 2: the tolerance was 1e-9 x the workspace size, 1 radius here
    wide = variant(workspace={"width": 1e9, "height": 8}, starts=[[3, 4], [4.2, 4]],
                   goals=[[9, 4], [6, 4]])  # fmt: skip
    assert "starts[0] and starts[1] overlap: their centres are 1.2 apart" in error_of(wide)


def test_tolerance_never_below_what_doubles_resolve_at_the_coordinates() -> None:
    inst = parse_instance(variant(workspace={"width": 1e9, "height": 8}, starts=[[3, 4], [6, 4]],
                                  goals=[[9, 4], [1e9 - 2, 4]]))  # fmt: skip
    assert inst.tolerance == pytest.approx(8 * math.ulp(1e9))
    assert inst.tolerance > 1e-7 * inst.radius


def test_overlap_message_prints_enough_digits_to_show_the_difference() -> None:
    msg = error_of(variant(starts=[[2, 2], [2, 4 - 1e-5]]))
    assert "their centres are 1.99999 apart, at least 2 (2 x radius)" in msg
    msg = error_of(variant(starts=[[2, 2], [2, 4 - 1e-6]]))
    assert "1.999999 apart" in msg


@pytest.mark.parametrize(
    ("changes", "expected"),
    [
        ({"radius": 1e-200}, "radius is 1e-200: radii below 1e-100 are not supported"),
        ({"workspace": {"width": 1e155, "height": 10}}, "magnitudes above 1e+100 are not"),
        ({"starts": [[2, 2], [5, -1e101]]}, "starts[1] y is -1e+101: magnitudes above"),
        ({"starts": [[2, 2], [5, 10**400]]}, "starts[1] y is an integer too large"),
        ({"radius": 10**400}, "radius is an integer too large for a double"),
        (
            {"workspace": {"width": 1e11, "height": 10}},
            "the workspace reaches 1e+11 from the origin, more than 1e+10 x the radius (1)",
        ),
    ],
)
def test_limits_of_what_doubles_hold_are_refused(changes: dict[str, Any], expected: str) -> None:
    assert expected in error_of(variant(**changes))


def test_starts_may_overlap_goals() -> None:
    # start and goal discs never coexist for the same arrangement
    parse_instance(variant(starts=[[2, 2], [5, 5]], goals=[[2.5, 2], [5, 5.5]]))


@pytest.mark.parametrize(
    ("workspace", "expected"),
    [
        ({"polygon": [[0, 0], [10, 10], [10, 0], [0, 10]]}, "workspace polygon is invalid"),
        ({"polygon": [[0, 0], [10, 0]]}, "workspace.polygon needs at least 3 vertices"),
        ({"polygon": [[0, 0], [10, 0], [20, 0]]}, "workspace polygon"),
        ({"polygon": SQUARE, "holes": [[[20, 20], [30, 20], [30, 30]]]}, "invalid"),
        ({"polygon": SQUARE, "holes": [[[1, 1], [2, 1]]]}, "workspace.holes[0] needs"),
        ({"polygon": SQUARE, "holes": 3}, "workspace.holes must be a list"),
        ({"polygon": [[0, 0], [10, 0], [10, "x"]]}, "workspace.polygon[2] y must be a number"),
    ],
)
def test_invalid_polygon(workspace: dict[str, Any], expected: str) -> None:
    assert expected in error_of(variant(workspace=workspace))


def test_polygon_workspace_example_loads() -> None:
    inst = examples.load("l-with-post")
    assert inst.n == 2
    assert len(inst.workspace_polygon.interiors) == 1
    # the conservative free space lies inside the exact eroded workspace
    exact = inst.workspace_polygon.buffer(-inst.radius, quad_segs=256)
    assert exact.buffer(1e-9).covers(inst.free_space)


def test_placement_problem_reports_first_bad_point() -> None:
    inst = parse_instance(BASE)
    assert inst.placement_problem(np.array([[5.0, 5.0], [1.0, 1.0]])) is None
    found = inst.placement_problem(np.array([[5.0, 5.0], [0.5, 5.0], [-1.0, 5.0]]))
    assert found is not None and found[0] == 1


def test_python_construction_defaults_format() -> None:
    inst = Instance.model_validate({k: v for k, v in BASE.items() if k != "format"})
    assert inst.format == "rearrangement-instance/1"
    assert json.loads(inst.dumps())["format"] == "rearrangement-instance/1"


def test_docstring_examples_run() -> None:
    import doctest

    import rearrange.instance.model as module

    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0

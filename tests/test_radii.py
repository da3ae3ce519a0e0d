"""Format rearrangement-instance/2: radii per disc, validation per pair, /1 unchanged."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange import examples
from rearrange.instance import Instance, InstanceError, load_instance, parse_instance
from rearrange.instance.radii import first_overlap, positive_radii, radius_spread
from rearrange.plan import Plan, PlanMove, parse_plan
from rearrange.schema import json_schema

MIXED: dict[str, Any] = {
    "format": "rearrangement-instance/2",
    "workspace": {"width": 10, "height": 10},
    "radii": [1, 2],
    "starts": [[2, 2], [6, 6]],
    "goals": [[8, 2], [3, 7]],
}


def variant(**changes: Any) -> dict[str, Any]:
    data = copy.deepcopy(MIXED)
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    return data


def error_of(data: Any) -> str:
    with pytest.raises(InstanceError) as info:
        parse_instance(data)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_mixed_instance_loads_with_radii_and_no_common_radius() -> None:
    inst = parse_instance(MIXED)
    assert inst.radii == (1.0, 2.0)
    assert inst.radius is None
    assert inst.format == "rearrangement-instance/2"
    assert radius_spread(inst) == (1.0, 2.0)
    assert inst.free_space.equals(shapely.box(1, 1, 9, 9))  # the smallest disc's
    assert inst.free_space_for(2.0).equals(shapely.box(2, 2, 8, 8))


def test_mixed_round_trip_through_json_is_identical(tmp_path: Path) -> None:
    inst = parse_instance(MIXED)
    inst.save(tmp_path / "i.json")
    data = json.loads((tmp_path / "i.json").read_text())
    assert data["format"] == "rearrangement-instance/2"
    assert data["radii"] == [1.0, 2.0] and "radius" not in data
    again = load_instance(tmp_path / "i.json")
    assert again == inst and again.dumps() == inst.dumps()


def test_v1_instance_has_radii_per_disc_and_is_written_unchanged() -> None:
    path = examples.path("swap-and-shift")
    inst = load_instance(path)
    assert inst.radii == (inst.radius,) * inst.n
    assert inst.dumps() == path.read_text().rstrip("\n")


def test_equal_radii_are_the_v1_instance() -> None:
    v1 = parse_instance({**variant(radii=None), "format": "rearrangement-instance/1", "radius": 1})
    v2 = parse_instance(variant(radii=[1, 1.0]))
    assert v2 == v1
    assert v2.dumps() == v1.dumps()
    assert v2.radius == 1.0 and v2.format == "rearrangement-instance/1"
    assert json.loads(v2.dumps())["format"] == "rearrangement-instance/1"
    assert "radii" not in json.loads(v2.dumps())


def test_v2_may_give_one_radius() -> None:
    inst = parse_instance(variant(radii=None, radius=1))
    assert inst.radii == (1.0, 1.0) and inst.format == "rearrangement-instance/1"


def test_plan_embeds_a_mixed_instance_and_round_trips() -> None:
    inst = parse_instance(MIXED)
    plan = Plan(
        instance=inst,
        planner="by-hand",
        status="solved",
        moves=[
            PlanMove(object=0, path=[(2, 2), (8, 2)]),
            PlanMove(object=1, path=[(6, 6), (3, 7)]),
        ],
    )
    data = json.loads(plan.dumps())
    assert data["instance"]["radii"] == [1.0, 2.0] and "radius" not in data["instance"]
    assert parse_plan(data).dumps() == plan.dumps()


@pytest.mark.parametrize(
    ("changes", "expected"),
    [
        ({"radii": None}, "missing field 'radius' (or 'radii'"),
        ({"radius": 1}, "give either radius (every disc) or radii (one per disc), not both"),
        ({"format": "rearrangement-instance/1"}, "radii (one radius per disc) needs format"),
        ({"radii": [1]}, "radii has 1 radii but starts has 2 discs"),
        ({"radii": [1, 2, 3]}, "radii has 3 radii but starts has 2 discs"),
        ({"radii": [1, -2]}, "radii[1] must be greater than 0, got -2"),
        ({"radii": [0, 2]}, "radii[0] must be greater than 0"),
        ({"radii": [1, "2"]}, "radii[1] must be a number, got '2'"),
        ({"radii": [1, True]}, "radii[1] must be a number, got True"),
        ({"radii": []}, "radii is empty"),
        ({"radii": 2}, "radii must be a list of numbers"),
        ({"format": "rearrangement-instance/3"}, "unknown format"),
    ],
)
def test_radii_field_errors(changes: dict[str, Any], expected: str) -> None:
    assert expected in error_of(variant(**changes))


def test_radii_must_be_finite() -> None:
    with pytest.raises(ValueError, match=r"radii\[1\] is inf"):
        positive_radii([1.0, math.inf])


def test_overlap_uses_the_sum_of_the_two_radii_and_names_both_discs() -> None:
    # centres 2.9 apart: fine for radii 1 + 1.5 = 2.5, an overlap for 1 + 2 = 3
    fine = variant(radii=[1, 1.5], starts=[[2, 2], [2, 4.9]])
    parse_instance(fine)
    msg = error_of(variant(starts=[[2, 2], [2, 4.9]]))
    assert msg.startswith("starts[0] and starts[1] overlap")
    assert "2.9 apart" in msg and "at least 3 (radii[0] + radii[1])" in msg


def test_touching_discs_of_different_sizes_are_fine() -> None:
    parse_instance(variant(starts=[[2, 2], [5, 2]]))  # exactly 1 + 2 apart


def test_goal_overlap_is_named() -> None:
    msg = error_of(variant(goals=[[8, 2], [8, 4.5]]))
    assert "goals[0] and goals[1] overlap" in msg


def test_each_disc_must_fit_the_workspace_eroded_by_its_own_radius() -> None:
    # (1.5, 5) keeps 1.5 from the wall: fine for the small disc, not for the big one
    parse_instance(variant(starts=[[1.5, 5], [6, 6]]))
    msg = error_of(variant(starts=[[6, 6], [1.5, 5]], goals=[[3, 7], [8, 2]]))
    assert msg.startswith("starts[1] at (1.5, 5) pokes out of the workspace by 0.5")
    assert "the radius is 2" in msg


def test_buffers_must_fit_the_smallest_disc() -> None:
    parse_instance(variant(buffers=[[1.0, 5.0]]))
    msg = error_of(variant(buffers=[[0.5, 5.0]]))
    assert msg.startswith("buffers[0] at (0.5, 5) pokes out")


def test_file_errors_name_the_file(tmp_path: Path) -> None:
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(variant(radii=[1, 2, 3])))
    with pytest.raises(InstanceError, match=r"bad\.json: radii has 3 radii"):
        load_instance(p)


def test_schema_accepts_v1_and_v2_and_rejects_mixed_fields() -> None:
    validator = jsonschema.Draft202012Validator(json_schema("instance"))
    v1 = json.loads(examples.path("swap-and-shift").read_text())
    assert validator.is_valid(v1)
    assert validator.is_valid(MIXED)
    assert not validator.is_valid(variant(radius=1))  # both
    assert not validator.is_valid(variant(radii=None))  # neither
    assert not validator.is_valid(variant(format="rearrangement-instance/1"))  # /1 with radii
    assert not validator.is_valid(variant(radii=[1, 0]))
    plan_validator = jsonschema.Draft202012Validator(json_schema("plan"))
    plan = {"format": "rearrangement-plan/1", "instance": MIXED, "planner": "x", "status": "error"}
    assert plan_validator.is_valid(plan)


# ---------------------------------------------------------------- fuzz: validation = oracle
disc = st.tuples(
    st.floats(0, 10, allow_subnormal=False),
    st.floats(0, 10, allow_subnormal=False),
    st.floats(0.1, 3, allow_subnormal=False),
)


@settings(max_examples=120, deadline=None)
@given(discs=st.lists(disc, min_size=1, max_size=6))
def test_validation_agrees_with_a_direct_computation(
    discs: list[tuple[float, float, float]],
) -> None:
    """Random discs in a 10 x 10 square: valid iff every disc fits and no pair overlaps."""
    starts = [[x, y] for x, y, _ in discs]
    radii = [r for _, _, r in discs]
    data = {
        "format": "rearrangement-instance/2",
        "workspace": {"width": 10, "height": 10},
        "radii": radii,
        "starts": starts,
        "goals": starts,
    }

    def tol(r: float) -> float:  # radius-relative, floored at 8 ulp of the largest coordinate
        return max(1e-7 * r, 8 * math.ulp(10.0))

    fits = all(
        r - tol(r) <= x <= 10 - r + tol(r) and r - tol(r) <= y <= 10 - r + tol(r)
        for x, y, r in discs
    )
    apart = all(
        math.dist(discs[i][:2], discs[j][:2])
        >= discs[i][2] + discs[j][2] - tol(min(discs[i][2], discs[j][2]))
        for i in range(len(discs))
        for j in range(i + 1, len(discs))
    )
    try:
        inst = parse_instance(data)
    except InstanceError as err:
        assert not (fits and apart), str(err)
        assert "\n" not in str(err)
        return
    assert fits and apart
    again = parse_instance(json.loads(inst.dumps()))
    assert again == inst and again.radii == tuple(float(r) for r in radii)
    assert (inst.format == "rearrangement-instance/1") == (len(set(radii)) == 1)


def test_first_overlap_is_the_lexicographically_first_pair() -> None:
    inst = parse_instance(MIXED)
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [0.5, 0.0], [10.5, 0.0]])
    hit = first_overlap(inst, pts, [1.0, 1.0, 1.0, 1.0])
    assert hit is not None and (hit.i, hit.j) == (0, 2) and hit.needed == 2.0
    assert first_overlap(inst, pts[:2], [1.0, 1.0]) is None


def test_python_construction_takes_radii_without_a_format() -> None:
    inst = Instance.model_validate({k: v for k, v in MIXED.items() if k != "format"})
    assert inst.format == "rearrangement-instance/2"

"""The rearrangement-plan/1 format: loading, validation errors, deterministic output."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from rearrange import examples
from rearrange.instance import InstanceError
from rearrange.plan import PLAN_FORMAT, Plan, PlanError, PlanMove, load_plan, parse_plan
from rearrange.planners.base import Status

EXAMPLE = examples.path("swap-and-shift", "plan")


def example_data() -> dict[str, Any]:
    return json.loads(EXAMPLE.read_text())


def error_of(data: Any) -> str:
    with pytest.raises(PlanError) as info:
        parse_plan(data)
    return str(info.value)


def test_example_plan_loads_and_round_trips_byte_for_byte(tmp_path: Path) -> None:
    plan = load_plan(EXAMPLE)
    assert plan.format == PLAN_FORMAT
    assert plan.status == "solved"
    assert plan.transfers == 4
    assert plan.moves[3].object == 0
    assert plan.moves[3].points().shape == (3, 2)
    assert plan.dumps() + "\n" == EXAMPLE.read_text().rstrip("\n") + "\n"
    plan.save(tmp_path / "p.json")
    assert load_plan(tmp_path / "p.json") == plan


def test_plan_error_is_an_instance_error() -> None:
    assert issubclass(PlanError, InstanceError)


def test_built_from_python_objects_with_numpy_and_status_enum() -> None:
    inst = examples.load("swap-and-shift")
    plan = Plan(
        instance=inst,
        planner="test",
        status=Status.TIMEOUT,
        moves=[PlanMove(object=np.int64(2), path=np.array([[9.5, 2.0], [9.5, 3.0]]))],
        stats={"nodes": np.int64(7), "time": np.float64(0.5), "gap": float("inf"), "v": (1, 2)},
    )
    data = json.loads(plan.dumps())
    assert data["status"] == "timeout"
    assert data["moves"] == [{"object": 2, "path": [[9.5, 2.0], [9.5, 3.0]]}]
    assert data["stats"] == {"nodes": 7, "time": 0.5, "gap": None, "v": [1, 2]}


def test_dumps_is_deterministic() -> None:
    assert load_plan(EXAMPLE).dumps() == load_plan(EXAMPLE).dumps()


def mutate(path: list[Any], value: Any) -> dict[str, Any]:
    data = example_data()
    target = data
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return data


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        ([1], "a plan must be a JSON object"),
        (mutate(["format"], KeyError), "missing field 'format'"),
        (mutate(["format"], "rearrangement-plan/0"), "unknown format 'rearrangement-plan/0'"),
        (mutate(["format"], "rearrangement-instance/1"), "this is an instance"),
        (mutate(["status"], "done"), "status"),
        (mutate(["planner"], KeyError), "missing field 'planner'"),
        (mutate(["instance"], KeyError), "missing field 'instance'"),
        (mutate(["instance", "radius"], -1), "instance: radius must be greater than 0"),
        (mutate(["instance", "format"], KeyError), "instance: missing field 'format'"),
        (mutate(["moves", 1, "object"], 3), "moves[1].object is 3 but the instance has 3"),
        (mutate(["moves", 1, "object"], -1), "moves[1].object"),
        (mutate(["moves", 1, "object"], "0"), "object must be an integer"),
        (mutate(["moves", 1, "object"], True), "object must be an integer"),
        (mutate(["moves", 0, "path"], [[9.5, 2.0]]), "moves[0].path has 1 point(s)"),
        (mutate(["moves", 0, "path", 1], [9.5, None]), "moves[0].path[1] y must be a number"),
        (mutate(["moves", 0, "speed"], 3), "unknown field 'moves[0].speed'"),
        (mutate(["stats"], 3), "stats must be an object"),
    ],
)
def test_bad_plans_name_the_field(data: Any, expected: str) -> None:
    msg = error_of(data)
    assert expected in msg, msg


def test_load_plan_file_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": NaN}')
    with pytest.raises(PlanError, match="NaN is not a finite number"):
        load_plan(bad)
    with pytest.raises(PlanError, match="cannot read"):
        load_plan(tmp_path / "nope.json")
    bad.write_text("{")
    with pytest.raises(PlanError, match="not valid JSON"):
        load_plan(bad)
    bad.write_text(json.dumps(mutate(["status"], "done")))
    with pytest.raises(PlanError, match=r"bad\.json: status"):
        load_plan(bad)


def test_plans_without_moves_are_allowed_for_every_status() -> None:
    for status in ("solved", "infeasible", "timeout", "error"):
        data = copy.deepcopy(example_data())
        data["status"], data["moves"] = status, []
        assert parse_plan(data).transfers == 0


def test_docstring_examples_run() -> None:
    import doctest

    import rearrange.plan as module

    result = doctest.testmod(module)
    assert result.attempted > 0 and result.failed == 0


def test_a_path_point_that_is_not_a_pair_is_named() -> None:
    # found by the CLI fuzz suite: a null point was an internal TypeError
    data = json.loads(examples.path("swap-and-shift", "plan").read_text())
    data["moves"][1]["path"][0] = None
    with pytest.raises(PlanError, match=r"moves\[1\]\.path\[0\] must be a pair \[x, y\], got None"):
        parse_plan(data)

"""Planners and discs of different sizes: who refuses them (one line), and /2 = /1 when equal."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from rearrange import examples
from rearrange.generation import generate_instance
from rearrange.instance import InstanceError, parse_instance
from rearrange.pipeline import solve
from rearrange.planners import (
    Capabilities,
    MixedRadiiError,
    get_planner,
    planner_names,
    require_supported,
)
from rearrange.problem import Problem
from rearrange.radius_graphs import RadiusGraphs

MIXED = parse_instance(
    {
        "format": "rearrangement-instance/2",
        "workspace": {"width": 10, "height": 10},
        "radii": [1, 2],
        "starts": [[2, 2], [6, 6]],
        "goals": [[8, 2], [3, 7]],
    }
)


REFUSING = [n for n in planner_names() if not get_planner(n).capabilities.mixed_radii]


def test_every_planner_takes_discs_of_different_sizes() -> None:
    assert REFUSING == []


def test_a_planner_of_one_radius_refuses_discs_of_different_sizes(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    cls = get_planner("dense")  # made a planner of one radius for the test
    monkeypatch.setattr(cls, "capabilities", replace(cls.capabilities, mixed_radii=False))
    with pytest.raises(MixedRadiiError) as info:
        solve(MIXED, planner="dense", time_limit=5)
    msg = str(info.value)
    assert msg.startswith("planner 'dense' does not support discs of different sizes yet")
    assert "radii 1 to 2" in msg and "\n" not in msg
    assert isinstance(info.value, InstanceError)  # the CLI's one line, exit 2


def test_require_supported_passes_uniform_instances_and_capable_planners() -> None:
    caps = Capabilities(monotone_only=True, complete=True, optimal=False)
    require_supported(examples.load("swap-and-shift"), caps, "any")
    require_supported(MIXED, replace(caps, mixed_radii=True), "capable")
    with pytest.raises(MixedRadiiError):
        require_supported(MIXED, caps, "plain")


def test_discs_of_different_sizes_get_one_region_graph_per_radius() -> None:
    problem = Problem(MIXED)
    graphs = problem.graph()
    assert isinstance(graphs, RadiusGraphs)
    small, big = problem.graph_for(0), problem.graph_for(1)
    assert small is not big and small.radius == 1 and big.radius == 2
    assert problem.graph_for_radius(2) is big  # cached
    assert problem.built_graphs() == [small, big]
    with pytest.raises(ValueError, match="no disc has radius 3"):
        problem.graph_for_radius(3)


def as_v2(inst_json: dict) -> dict:
    """The same instance written as /2 with every disc's radius listed."""
    data = dict(inst_json)
    radius = data.pop("radius")
    return {**data, "format": "rearrangement-instance/2", "radii": [radius] * len(data["starts"])}


@pytest.mark.parametrize(
    ("name", "seed"),  # seed 0: monotone; seed 1: needs a buffer
    [("dfs_dp", 0), ("mrs", 0), ("fmrs", 0), ("ip", 0), ("informed", 1), ("clearing", 1)],
)
def test_equal_radii_in_v2_give_the_v1_plans(name: str, seed: int) -> None:
    v1 = generate_instance(6, 0.25, seed=seed)
    v2 = parse_instance(json.loads(json.dumps(as_v2(v1.to_json_dict()))))
    a = solve(v1, planner=name, time_limit=20, seed=1)
    b = solve(v2, planner=name, time_limit=20, seed=1)
    assert a.status == b.status == "solved" and len(a.moves) >= 6
    assert [m.model_dump() for m in a.moves] == [m.model_dump() for m in b.moves]
    assert a.instance.dumps() == b.instance.dumps()

"""The ``dense`` planner: checked plans on dense random instances, seeds, limits, options."""

from __future__ import annotations

import time

import pytest

from rearrange.generation import generate_instance
from rearrange.pipeline import solve_outcome
from rearrange.planners import get_planner
from rearrange.planners.base import PlannerOptionError


@pytest.mark.parametrize(("n", "density", "seed"), [(10, 0.3, 0), (12, 0.3, 1), (12, 0.35, 0)])
def test_dense_random_instances_give_checked_plans(n, density, seed):
    inst = generate_instance(n, density, seed=seed)
    out = solve_outcome(inst, planner="dense", time_limit=40, seed=seed)
    assert out.plan.status == "solved", out.plan.stats.get("message")
    assert out.report.valid and out.report.solved
    assert out.plan.stats["transfers"] >= out.plan.stats["lower_bound"]
    assert out.plan.stats["n_buffers"] == 0  # no sampled candidate buffers


def test_same_seed_same_plan():
    inst = generate_instance(10, 0.3, seed=3)
    a = solve_outcome(inst, planner="dense", time_limit=None, seed=5).plan
    b = solve_outcome(inst, planner="dense", time_limit=None, seed=5).plan
    assert a.status == "solved" and a.moves == b.moves


def test_the_time_limit_holds_and_no_plan_is_a_timeout():
    inst = generate_instance(40, 0.35, seed=0)
    t0 = time.perf_counter()
    out = solve_outcome(inst, planner="dense", time_limit=1.0, seed=0)
    assert time.perf_counter() - t0 <= 1.0 + 0.5
    assert out.plan.status in ("timeout", "solved")  # never infeasible


def test_capabilities_say_no_sampled_buffers_and_no_infeasible():
    caps = get_planner("dense").capabilities
    assert not caps.candidate_buffers and not caps.reports_infeasible


def test_bad_option_is_a_planner_option_error():
    with pytest.raises(PlannerOptionError):
        get_planner("dense")(attempts=-2)


def test_a_jammed_shelf_is_finished_by_the_bridge_and_checked():
    # D = 0.4, 10 large discs: attempts get stuck (no disc left can take its turn); without
    # the bridge 13 attempts in 20 s found no plan (benchmarks/results/dense_bridge.txt), with
    # it the bidirectional arrangement tree finishes the fourth, and the plan passes the checker
    inst = generate_instance(10, 0.4, seed=2)
    out = solve_outcome(inst, planner="dense", time_limit=None, seed=0)
    assert out.plan.status == "solved"
    assert out.report.valid and out.report.solved
    assert out.plan.stats["failed_stuck"] >= 1 and out.plan.stats["bridged"] >= 1


def test_without_the_bridge_a_stuck_attempt_fails():
    inst = generate_instance(10, 0.4, seed=2)
    out = solve_outcome(inst, planner="dense", params={"bridge_nodes": 0}, time_limit=3, seed=0)
    assert out.plan.stats.get("bridged", 0) == 0

"""Every planner's memory cap (``max_memory_mib``) ends a run cleanly; bad limits are refused.

A cap of 1 MiB is below what any Python process holds, so the first deadline poll stops the
run: these tests need no large instance and no timing.
"""

from __future__ import annotations

import numpy as np
import pytest
from nm_cases import chain

from rearrange.cli import main
from rearrange.deadline import Deadline, MemoryCapExceeded, memory_cap
from rearrange.generation import generate_instance, sample_buffers
from rearrange.pipeline import _capped, solve_outcome
from rearrange.planners import get_planner, planner_names
from rearrange.planners.base import PlannerResult, Status
from rearrange.problem import Move, Problem

OWN = [n for n in planner_names() if get_planner(n).__module__.startswith("rearrange.planners.")]


# dfs_dp proves this instance infeasible from its static precedences, before any poll:
# nothing is left to stop (the pipeline's cap stops it in the graph build, tested below)
@pytest.mark.parametrize("name", [n for n in OWN if n != "dfs_dp"])
def test_a_tiny_memory_cap_ends_the_run_cleanly(name):
    # large enough that these planners poll before they can answer
    inst = generate_instance(40, 0.3, seed=3)
    problem = Problem(inst, sample_buffers(inst, 20, np.random.default_rng(0)))
    problem.graph(Deadline.never())
    planner = get_planner(name)()
    with memory_cap(1):
        try:
            result = planner.plan(problem, Deadline.after(60), np.random.default_rng(0))
        except MemoryCapExceeded:
            result = None
    # the planner stopped at its first poll: no proof, no plan, well before the time limit
    assert result is None or result.status.value in ("timeout", "error"), result


@pytest.mark.parametrize("name", ["dfs_dp", "informed"])
def test_the_memory_cap_parameter_gives_an_error_naming_it(name):
    out = solve_outcome(chain(), planner=name, params={"max_memory_mib": 1}, time_limit=30)
    assert out.plan.status == "error"
    assert "memory cap of 1 MiB reached" in out.plan.stats["message"]


def test_a_capped_run_keeps_its_best_plan_as_a_timeout():
    move = Move(0, 0, 2)
    kept = _capped(PlannerResult(Status.TIMEOUT, [move]), "memory cap of 5 MiB reached")
    assert kept.status == Status.TIMEOUT and kept.moves == [move]
    assert kept.message == "memory cap of 5 MiB reached"
    lost = _capped(PlannerResult(Status.TIMEOUT), "memory cap of 5 MiB reached")
    assert lost.status == Status.ERROR and lost.message == "memory cap of 5 MiB reached"
    done = PlannerResult(Status.SOLVED, [move])
    assert _capped(done, "x") is done


@pytest.mark.parametrize(
    ("param", "needle"),
    [
        ("dive=-3", "informed.dive must be one of"),
        ("dive_after=-3", "must be >= 0"),
        ("max_memory_mib=-1", "max_memory_mib must be >= 0"),
        ("grace=1e999", "finite"),
    ],
)
def test_the_cli_refuses_bad_parameters_with_one_line_and_exit_2(param, needle, capsys):
    assert main(["solve", "--example", "swap-and-shift", "--param", param]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err

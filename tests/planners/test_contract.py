"""The promises every registered planner keeps (in the spirit of OMPL's shared planner test).

Parametrised over :func:`~rearrange.planners.planner_names` (the project's own planners; the
bench harness's test doubles break these promises on purpose): a short deadline is honoured,
the same seed gives the same plan, every solved plan passes the exact checker, parameters
round-trip and bad ones are refused when the planner is built.  Plus the layering of the
plugins: they import engines and the plugin API, never each other.
"""

from __future__ import annotations

import ast
import dataclasses
import math
import time
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

import numpy as np
import pytest
from mixed_cases import big_first, gap
from nm_cases import chain, swap

from rearrange.deadline import Deadline, DeadlineExceeded
from rearrange.generation import generate_instance, sample_buffers
from rearrange.instance import MixedRadiiError
from rearrange.pipeline import solve_outcome
from rearrange.planners import get_planner, planner_names
from rearrange.planners.base import CommonOptions, PlannerOptionError
from rearrange.problem import Problem
from rearrange.search.options import is_validated

SRC = Path(__file__).resolve().parents[2] / "src" / "rearrange"
OWN = [n for n in planner_names() if get_planner(n).__module__.startswith("rearrange.planners.")]
GRACE = 5.0  # seconds past the deadline a loaded machine may need to unwind (generous)


def test_every_planner_module_registers_a_planner():
    modules = {get_planner(n).__module__.rsplit(".", 1)[1] for n in OWN}
    files = {p.stem for p in (SRC / "planners").glob("*.py")} - {"__init__", "base"}
    assert files == modules


@pytest.mark.parametrize("name", OWN)
def test_a_short_deadline_is_honoured(name):
    inst = generate_instance(14, 0.35, seed=3)  # dense: no planner here finishes in 0.3 s
    problem = Problem(inst, sample_buffers(inst, 20, np.random.default_rng(0)))
    problem.graph(Deadline.never())
    planner = get_planner(name)()
    t0 = time.perf_counter()
    try:  # raising DeadlineExceeded is allowed: the pipeline reports it as a timeout
        result = planner.plan(problem, Deadline.after(0.3), np.random.default_rng(0))
    except DeadlineExceeded:
        result = None
    assert time.perf_counter() - t0 < 0.3 + GRACE
    assert result is None or result.status.value in ("solved", "infeasible", "timeout")


@pytest.mark.parametrize("name", OWN)
@pytest.mark.parametrize("make", [swap, chain], ids=["swap", "chain"])
def test_same_seed_same_plan_and_solved_plans_check(name, make):
    _assert_same_plan_twice_and_checked(name, make(), time_limit=20)


def _assert_same_plan_twice_and_checked(name, inst, time_limit: float) -> None:
    """Two runs with one seed: the same plan (or status), every solved plan checked."""
    runs = [solve_outcome(inst, planner=name, time_limit=time_limit, seed=7) for _ in range(2)]
    for out in runs:
        assert out.plan.status in ("solved", "infeasible", "timeout"), out.plan.stats
        if out.plan.status == "solved":
            assert out.report is not None and out.report.solved
    a, b = runs
    if a.plan.status == b.plan.status == "solved":
        assert [m.model_dump() for m in a.plan.moves] == [m.model_dump() for m in b.plan.moves]
    if get_planner(name).capabilities.complete:
        assert a.plan.status == b.plan.status


@pytest.mark.parametrize("name", OWN)
@pytest.mark.parametrize(
    "make",
    [
        lambda: gap(1.4),
        big_first,
        lambda: generate_instance(6, 0.2, seed=2, radii_spread=(0.5, 1.5)),
    ],
    ids=["gap", "big_first", "random"],
)
def test_discs_of_different_sizes_same_seed_same_plan_or_one_line_refusal(name, make):
    inst = make()
    if not get_planner(name).capabilities.mixed_radii:
        with pytest.raises(MixedRadiiError, match="does not support discs of different sizes"):
            solve_outcome(inst, planner=name, time_limit=5)
        return
    _assert_same_plan_twice_and_checked(name, inst, time_limit=10)


@pytest.mark.parametrize("name", OWN)
def test_parameters_round_trip(name):
    cls = get_planner(name)
    params = cls.parameters()
    built = cls(**params)
    assert dataclasses.asdict(built.options) | dataclasses.asdict(built.common) == params
    assert built.options == cls().options
    if is_validated(cls.Options):
        meanings = cls.parameter_meanings()
        assert all(meanings[k] for k in params), meanings
        for key in dataclasses.asdict(built.options):
            with pytest.raises(dataclasses.FrozenInstanceError):
                setattr(built.options, key, None)


def _bad_values(default, field_info, validated: bool) -> list:
    """Values a field of this default must refuse: wrong types, and past its bounds.

    Plain-dataclass options (not declared with ``@options``) promise less: no NaN check.
    """
    if isinstance(default, bool):
        return [1, "yes"]
    if isinstance(default, int):
        bad = [1.5, "3", True]
    elif isinstance(default, float):
        bad = ["3", True] + ([math.nan, math.inf] if validated else [])
    elif isinstance(default, str):
        return ["no-such-choice", 3]
    else:
        return []
    bad.append(-1)  # every number of our planners is >= 0
    for meta in getattr(field_info, "metadata", []):
        if getattr(meta, "le", None) is not None:
            bad.append(meta.le + 1)
        if getattr(meta, "ge", None) is not None:
            bad.append(meta.ge - 1)
    return bad


@pytest.mark.parametrize("name", OWN)
def test_bad_parameters_are_refused_at_construction_in_one_line(name):
    cls = get_planner(name)
    with pytest.raises(PlannerOptionError, match="no parameter"):
        cls(no_such_parameter=1)
    fields = getattr(cls.Options, "__pydantic_fields__", {}) | CommonOptions.__pydantic_fields__
    for key, default in cls.parameters().items():
        validated = is_validated(cls.Options) or key in CommonOptions.__pydantic_fields__
        for value in _bad_values(default, fields.get(key), validated):
            with pytest.raises(PlannerOptionError) as err:
                cls(**{key: value})
            text = str(err.value)
            assert "\n" not in text and key in text, text


def _imports(path: Path) -> set[str]:
    """Every ``rearrange`` module ``path`` imports, at module level or inside functions."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("rearrange"):
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("rearrange")}
    return out


def test_plugins_import_engines_never_each_other():
    for path in (SRC / "planners").glob("*.py"):
        if path.stem in ("__init__", "base"):
            continue
        for module in _imports(path):
            if module.startswith("rearrange.planners") and module != "rearrange.planners.base":
                raise AssertionError(f"{path.name} imports {module}")


def test_engines_never_import_plugins_and_have_no_cycle():
    graph = TopologicalSorter()
    for path in (SRC / "search").rglob("*.py"):
        parts = path.relative_to(SRC).with_suffix("").parts
        name = ".".join(("rearrange", *(parts[:-1] if parts[-1] == "__init__" else parts)))
        deps = _imports(path)
        assert not any(d.startswith("rearrange.planners") for d in deps), (path.name, deps)
        graph.add(name, *(d for d in deps if d.startswith("rearrange.search")))
    try:
        list(graph.static_order())
    except CycleError as err:
        pytest.fail(f"import cycle among the engines: {err.args[1]}")

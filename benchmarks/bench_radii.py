"""Benchmark: discs of different sizes (issue 13) against uniform discs of the same n and D.

Instances: n discs at density D in a 1000 x 1000 square.  "1 radius" is the uniform
generator; "k radii" draws the factors of ``generate --radii 0.5:1.5`` (uniform in
[0.5, 1.5] times the mean), snaps them to k evenly spaced levels of that range, rescales to
the density and places the discs largest first with the generator's own sampler; "all" is
``generate_instance(..., radii_spread=(0.5, 1.5))`` itself (every disc its own radius).

1. *Graph build* (n = 30, D = 0.2): the region graphs a problem needs (one per distinct
   radius, over the starts, goals and the pipeline's sampled buffers), median over the
   instances of the total build time, per number of distinct radii.  Goal: it grows no faster
   than the number of distinct radii.
2. *Planning time* (n = 30, D = 0.2): the default planner's median planning time on each
   kind, and its ratio to the uniform one's (solved runs).  Goal: mixed within 2x of uniform.
   Also the median CPU seconds of the whole solve (``time.process_time``: the wall clock of
   a loaded machine is not the planner's) and how many runs were handed over to ``dense``.
3. *Solved %* of the default planner with all radii distinct, ``--per-cell`` instances per
   (n, D) for n = 10, 20, 30 and D = 0.15, 0.2, ``--time-limit`` (60 s) each.  Goal: 100 %.

4. *Dense shelves* (not a goal of issue 13, not in the default parts): the ``dense``
   planner's solved % and median transfers at D = 0.3, n = 10, 20, 30, uniform against all
   radii distinct, ``--per-cell`` instances per cell (``benchmarks/results/radii_dense.txt``).

Run:  ``python benchmarks/bench_radii.py`` (full: up to 120 runs of 60 s in part 3),
``--quick`` (fewer instances, 20 s limit), ``--per-cell N``, ``--time-limit S``,
``--parts 1,2,3``.  Results: ``benchmarks/results/radii.txt``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
from bench_dense import parse_params

from rearrange.generation import generate_instance, sample_buffers
from rearrange.generation.instances import _sample_sized_arrangement
from rearrange.instance import Instance, parse_instance
from rearrange.pipeline import DEFAULT_PLANNER, solve
from rearrange.problem import Problem
from rearrange.search.buffers import default_buffer_count

SIZE = 1000.0
SPREAD = (0.5, 1.5)
KINDS = ("1", "2", "5", "all")


def snapped_instance(n: int, density: float, levels: int, seed: int) -> Instance:
    """n discs whose radii take ``levels`` values of the spread, at ``density``."""
    rng = np.random.default_rng(seed)
    lo, hi = SPREAD
    f = rng.uniform(lo, hi, size=n)
    steps = np.round((f - lo) / (hi - lo) * (levels - 1)) / (levels - 1)
    f = lo + (hi - lo) * steps
    radii = f * math.sqrt(density * SIZE * SIZE / (math.pi * float(np.sum(f * f))))
    starts = _sample_sized_arrangement(radii, SIZE, SIZE, rng, "start", density)
    goals = _sample_sized_arrangement(radii, SIZE, SIZE, rng, "goal", density)
    return parse_instance(
        {
            "format": "rearrangement-instance/2",
            "workspace": {"width": SIZE, "height": SIZE},
            "radii": radii.tolist(),
            "starts": starts.tolist(),
            "goals": goals.tolist(),
            "metadata": {"seed": seed, "density": density, "radius_levels": levels},
        }
    )


def make(kind: str, n: int, density: float, seed: int) -> Instance:
    if kind == "1":
        return generate_instance(n, density, SIZE, SIZE, seed=seed)
    if kind == "all":
        return generate_instance(n, density, SIZE, SIZE, seed=seed, radii_spread=SPREAD)
    return snapped_instance(n, density, int(kind), seed)


def build_seconds(inst: Instance, seed: int) -> tuple[float, int]:
    """Seconds to build every region graph the problem needs, and how many there are."""
    rng = np.random.default_rng(seed)
    extra = sample_buffers(inst, default_buffer_count(inst.n), rng)
    problem = Problem(inst, extra)
    t = time.perf_counter()
    problem.graph()
    return time.perf_counter() - t, len(problem.built_graphs())


def part_build(seeds: range, n: int, density: float) -> None:
    print(f"1. graph build, n = {n}, D = {density}, {len(seeds)} instances (median)")
    base = None
    for kind in KINDS:
        times, graphs = [], []
        for seed in seeds:
            # a radius per disc is kept (sizes may repeat after snapping): count distinct ones
            inst = make(kind, n, density, seed)
            s, k = build_seconds(inst, seed)
            times.append(s)
            graphs.append(k)
        med = statistics.median(times)
        base = base or med
        k = statistics.median(graphs)
        print(
            f"   {kind:>3} radii: {k:4.0f} graphs, {1000 * med:8.1f} ms "
            f"({med / base:5.2f} x uniform, {1000 * med / k:6.1f} ms per graph)"
        )


def part_planning(seeds: range, n: int, density: float, limit: float) -> None:
    print(
        f"2. {DEFAULT_PLANNER} planning time, n = {n}, D = {density}, {len(seeds)} instances, "
        f"{limit:g} s limit (median over solved runs)"
    )
    base = cpu_base = None
    for kind in KINDS:
        plan_s, total_s, cpu_s, solved, handed = [], [], [], 0, 0
        for seed in seeds:
            inst = make(kind, n, density, seed)
            cpu = time.process_time()
            plan = solve(inst, time_limit=limit, seed=seed, params=PARAMS)
            cpu = time.process_time() - cpu
            if plan.status == "solved":
                solved += 1
                plan_s.append(plan.stats["planning_seconds"])
                total_s.append(plan.stats["time"])
                cpu_s.append(cpu)
                handed += "handed_over" in plan.stats
        if not plan_s:
            print(f"   {kind:>3} radii: nothing solved")
            continue
        med = statistics.median(plan_s)
        base = base or med
        whole = statistics.median(total_s)
        cpu_med = statistics.median(cpu_s)
        cpu_base = cpu_base or cpu_med
        print(
            f"   {kind:>3} radii: solved {solved}/{len(seeds)}, planning {1000 * med:8.1f} ms "
            f"({med / base:5.2f} x uniform), whole solve {1000 * whole:8.1f} ms, "
            f"CPU {1000 * cpu_med:8.1f} ms ({cpu_med / cpu_base:5.2f} x), "
            f"handed over {handed}",
            flush=True,
        )


PARAMS: dict = {}  # the default planner's parameters (--param)


def part_solved(per_cell: int, limit: float) -> None:
    print(
        f"3. {DEFAULT_PLANNER} solved %, radii all distinct ({SPREAD[0]}:{SPREAD[1]}), "
        f"{per_cell} instances per cell, {limit:g} s limit"
    )
    for density in (0.15, 0.2):
        for n in (10, 20, 30):
            statuses: dict[str, int] = {}
            times = []
            for seed in range(per_cell):
                plan = solve(
                    make("all", n, density, seed), time_limit=limit, seed=seed, params=PARAMS
                )
                statuses[plan.status] = statuses.get(plan.status, 0) + 1
                if plan.status == "solved":
                    times.append(plan.stats["time"])
            solved = statuses.get("solved", 0)
            med = f"{statistics.median(times):6.2f} s" if times else "     -"
            other = ", ".join(f"{k} {v}" for k, v in sorted(statuses.items()) if k != "solved")
            print(
                f"   D = {density:4}, n = {n:2}: {100 * solved / per_cell:5.1f} % "
                f"({solved}/{per_cell}; median {med}){'; ' + other if other else ''}",
                flush=True,
            )


def part_dense(per_cell: int, limit: float, density: float = 0.3) -> None:
    print(
        f"4. dense solved % and median transfers, D = {density}, uniform vs radii all distinct "
        f"({SPREAD[0]}:{SPREAD[1]}), {per_cell} instances per cell, {limit:g} s limit"
    )
    for n in (10, 20, 30):
        for kind in ("1", "all"):
            solved, transfers, times = 0, [], []
            for seed in range(per_cell):
                plan = solve(make(kind, n, density, seed), "dense", time_limit=limit, seed=seed)
                if plan.status == "solved":
                    solved += 1
                    transfers.append(plan.stats["transfers"])
                    times.append(plan.stats["time"])
            med = (
                f"median {statistics.median(transfers):5.1f} transfers, "
                f"{statistics.median(times):6.2f} s"
                if times
                else "-"
            )
            label = "uniform" if kind == "1" else "mixed"
            print(
                f"   n = {n:2}, {label:>7}: {100 * solved / per_cell:5.1f} % "
                f"({solved}/{per_cell}; {med})",
                flush=True,
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="5 instances, 20 s limit, 5 per cell")
    ap.add_argument("--instances", type=int, default=10, help="instances of parts 1 and 2")
    ap.add_argument("--per-cell", type=int, default=20, help="instances per cell of part 3")
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds per solve")
    ap.add_argument("--parts", default="1,2,3", help="which parts to run, e.g. 1,2")
    ap.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a parameter of the default planner (JSON value), e.g. mixed_budget=0",
    )
    args = ap.parse_args()
    if args.quick:
        args.instances, args.per_cell, args.time_limit = 5, 5, 20.0
    parts = {int(p) for p in args.parts.split(",") if p.strip()}
    PARAMS.update(parse_params(args.param))
    if PARAMS:
        print(f"(parameters {PARAMS})")
    seeds = range(args.instances)
    t = time.perf_counter()
    if 1 in parts:
        part_build(seeds, 30, 0.2)
    if 2 in parts:
        part_planning(seeds, 30, 0.2, args.time_limit)
    if 3 in parts:
        part_solved(args.per_cell, args.time_limit)
    if 4 in parts:
        part_dense(args.per_cell, args.time_limit)
    print(f"({time.perf_counter() - t:.0f} s)")


if __name__ == "__main__":
    main()

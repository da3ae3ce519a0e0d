"""Benchmark of the path finder: time per move, on the moves a plan makes.

Workload per (n, density): seeded random instances (the paper's generator); plan-like states
(from the starts, random discs moved onto their goals where those are free); a move takes a
disc whose other pose is free to that pose.  The region graph decides which moves are
feasible; ``find_path`` is timed on feasible moves without a guide and with the guide that
``realize_moves`` derives from the graph's walk, and on infeasible moves (no path to find).
With ``--plans``, whole plans of the ``informed`` planner are realized as well (slow: the
plans have to be computed first).

Run from the repository root::

    .venv/bin/python benchmarks/bench_paths.py            # n = 30, 50, 100 at D = 0.1 .. 0.3
    .venv/bin/python benchmarks/bench_paths.py --quick    # n = 100, D = 0.3 only
    .venv/bin/python benchmarks/bench_paths.py --plans    # plus realized informed plans

Timings are CPU times of this process (``time.process_time``: on a machine shared with other
jobs they vary less than wall time), as medians, means and 90th percentiles in milliseconds
per move.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from rearrange.generation import generate_instance
from rearrange.geometry.paths import find_path
from rearrange.geometry.region_graph import RegionGraph
from rearrange.realize import walk_guide


def plan_like_moves(inst, rng: np.random.Generator, states: int, per_state: int):
    """``(config, obj, src_pose, dst_pose, at)`` for moves of discs whose other pose is free."""
    n, r = inst.n, inst.radius
    S, G = np.asarray(inst.starts), np.asarray(inst.goals)
    for _ in range(states):
        config, at = S.copy(), list(range(n))
        share = rng.random()
        for j in rng.permutation(n):
            if rng.random() < share:
                others = np.delete(config, j, axis=0)
                if np.hypot(*(others - G[j]).T).min(initial=np.inf) >= 2 * r:
                    config[j], at[j] = G[j], n + int(j)
        other_pose = [n + j if at[j] == j else j for j in range(n)]
        other = np.asarray([G[j] if at[j] == j else S[j] for j in range(n)])
        d2 = ((other[:, None, :] - config[None, :, :]) ** 2).sum(axis=2)
        np.fill_diagonal(d2, np.inf)
        free = np.flatnonzero(d2.min(axis=1) >= (2 * r) ** 2)
        for i in rng.permutation(free)[:per_state]:
            yield config, int(i), at[i], other_pose[i], at


def _fmt(times: list[float]) -> str:
    if not times:
        return "       -"
    ms = np.asarray(times) * 1e3
    return f"{np.median(ms):7.2f} {ms.mean():7.2f} {np.percentile(ms, 90):7.2f} ({len(ms)})"


def bench_setting(n: int, density: float, seeds: int, states: int, per_state: int) -> None:
    t_plain: list[float] = []
    t_guided: list[float] = []
    t_none: list[float] = []
    graph_only = path_only = 0
    for seed in range(seeds):
        inst = generate_instance(n, density, seed=seed)
        poses = inst.poses()
        graph = RegionGraph.build(inst.free_space, poses, inst.radius)
        rng = np.random.default_rng(seed)
        for config, i, src, dst, at in plan_like_moves(inst, rng, states, per_state):
            occupied = 0
            for j, p in enumerate(at):
                if j != i:
                    occupied |= 1 << p
            q = graph.query(src, dst, occupied)
            obs = np.delete(config, i, axis=0)
            t0 = time.process_time()
            path = find_path(inst, config[i], poses[dst], obs)
            t1 = time.process_time()
            if not q.ok:
                t_none.append(t1 - t0)
                path_only += path is not None
                continue
            t_plain.append(t1 - t0)
            graph_only += path is None
            t0 = time.process_time()
            guide = walk_guide(graph, q.walk, poses)
            guided = find_path(inst, config[i], poses[dst], obs, guide=guide)
            t_guided.append(time.process_time() - t0)
            graph_only += guided is None
    print(
        f"n={n:3d} D={density:.1f} | feasible {_fmt(t_plain)} | guided {_fmt(t_guided)} | "
        f"infeasible {_fmt(t_none)} | graph-only {graph_only} path-only {path_only}"
    )


def bench_plans(settings: list[tuple[int, float]], seeds: int) -> None:
    from rearrange.pipeline import solve_outcome

    print("\nrealized informed plans (path_seconds of solve / transfers):")
    for n, density in settings:
        per_move = []
        for seed in range(seeds):
            out = solve_outcome(
                generate_instance(n, density, seed=seed), planner="informed", time_limit=30
            )
            st = out.plan.stats
            if out.plan.status == "solved" and st["transfers"]:
                per_move.append(st["path_seconds"] / st["transfers"] * 1e3)
        if per_move:
            print(
                f"n={n:3d} D={density:.1f}: median {statistics.median(per_move):.2f} ms/move "
                f"over {len(per_move)} plans"
            )
        else:
            print(f"n={n:3d} D={density:.1f}: no solved plan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="only n = 100, D = 0.3")
    ap.add_argument("--plans", action="store_true", help="also realize informed plans")
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args()
    settings = (
        [(100, 0.3)] if args.quick else [(n, d) for n in (30, 50, 100) for d in (0.1, 0.2, 0.3)]
    )
    print("ms per move: median mean p90 (count)")
    for n, d in settings:
        bench_setting(n, d, args.seeds, states=8, per_state=10)
    if args.plans:
        bench_plans([(30, 0.2), (50, 0.2), (100, 0.1)], args.seeds)


if __name__ == "__main__":
    main()

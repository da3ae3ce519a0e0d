"""Benchmark: region-graph construction and the reachability query.

For n = 10, 30, 50, 100 discs at densities 0.1, 0.2, 0.3 in a 1000 x 1000 square (2n poses
plus 2 buffers, as the planners build it), and 400 poses at density 0.3, this measures

* the median build time of the region graph over ``--instances`` seeded instances
  (``--repeats`` builds each, the median kept per instance);
* the median time of a reachability query that is *not settled at once*: a disc moves from
  its start to its goal with a random half of the other discs on their starts and the rest
  on their goals, keeping only queries whose start and goal faces are free (so the search
  really runs).  Queries are timed in batches to keep the timer's overhead out.

Run:  ``python benchmarks/bench_region_graph.py`` (about a minute), ``--quick`` for less.
Goals (issue 2): build <= 15 ms at 100 poses and <= 80 ms at 400 poses (D = 0.3); a query
that is not settled at once <= 50 us at 100 poses.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from rearrange.generation import generate_instance
from rearrange.geometry.region_graph import RegionGraph


def build_times(inst, repeats: int) -> tuple[float, RegionGraph]:
    poses, free, r = inst.poses(), inst.free_space, inst.radius
    times = []
    g = None
    for _ in range(repeats):
        t = time.perf_counter()
        g = RegionGraph.build(free, poses, r)
        times.append(time.perf_counter() - t)
    return statistics.median(times), g


def unsettled_queries(g: RegionGraph, n: int, rng: np.random.Generator, count: int):
    out = []
    tries = 0
    while len(out) < count and tries < 50 * count:
        tries += 1
        obj = int(rng.integers(n))
        occ = 0
        for o in range(n):
            if o == obj:
                continue
            occ |= 1 << (o if rng.random() < 0.5 else n + o)
        fs, fd = g.pose_face[obj], g.pose_face[n + obj]
        if fs < 0 or fd < 0 or g.labels[fs] & occ or g.labels[fd] & occ:
            continue
        out.append((obj, n + obj, occ))
    return out


def query_time(g: RegionGraph, queries, rounds: int = 20) -> tuple[float, float]:
    if not queries:
        return float("nan"), float("nan")
    q = g.query
    t = time.perf_counter()
    for _ in range(rounds):
        for src, dst, occ in queries:
            q(src, dst, occ)
    per = (time.perf_counter() - t) / (rounds * len(queries))
    ok = sum(q(*x).ok for x in queries) / len(queries)
    return per, ok


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="3 instances, 3 repeats")
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args()
    if args.quick:
        args.instances, args.repeats = 3, 3
    cells = [(n, d) for n in (10, 30, 50, 100) for d in (0.1, 0.2, 0.3)] + [(199, 0.3)]
    print(
        f"{'n':>4} {'D':>5} {'poses':>5} {'faces':>6} {'build ms':>9} "
        f"{'query us':>9} {'reached':>8}"
    )
    for n, d in cells:
        builds, faces, queries, reached = [], [], [], []
        for i in range(args.instances):
            inst = generate_instance(n, d, n_buffers=2, seed=args.seed + 1000 * n + i)
            t, g = build_times(inst, args.repeats)
            builds.append(t)
            faces.append(g.n_faces)
            rng = np.random.default_rng(args.seed + i)
            qt, ok = query_time(g, unsettled_queries(g, n, rng, 40))
            if qt == qt:  # not NaN
                queries.append(qt)
                reached.append(ok)
        poses = 2 * n + 2
        qmed = statistics.median(queries) * 1e6 if queries else float("nan")
        rmean = statistics.mean(reached) if reached else float("nan")
        print(
            f"{n:>4} {d:>5.2f} {poses:>5} {statistics.median(faces):>6.0f} "
            f"{statistics.median(builds) * 1e3:>9.2f} {qmed:>9.1f} {rmean:>8.2f}"
        )


if __name__ == "__main__":
    main()

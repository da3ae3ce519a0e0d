"""Benchmark: region-graph builds for discs of different sizes, and uniform before/after.

1. **Distinct radii.**  For n = 30 discs at D = 0.2 (``generate_instance(30, 0.2, seed=s,
   radii_spread=(0.5, 1.5))``, 60 poses), the radii are snapped down to 2 or 5 levels or
   kept all distinct, and one region graph is built per distinct radius (the moving disc of
   that radius, every pose's circle ``r + r_owner``), as a planner needs them; the row of 1
   radius is the uniform instance of the same n, D and seed.  Printed: the median total
   build time per instance and per graph.
2. **Uniform before/after** (``--before SRC``, a source tree such as ``/work/main/src``):
   its ``region_graph`` package is loaded under another name next to this one and both
   build the same uniform instances, interleaved, so the machine's load hits both alike;
   printed: the median build times and their ratio (after / before).

Run:  ``python benchmarks/bench_region_graph_radii.py [--before /work/main/src]``.
Goals (issue 13): graph build time grows no faster than the number of distinct radii;
uniform builds no more than 5 % slower than before.
"""

from __future__ import annotations

import argparse
import importlib
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rearrange.generation import generate_instance
from rearrange.geometry.region_graph import RegionGraph

PACKAGE = "rearrange.geometry.region_graph"


def snapped(radii: np.ndarray, levels: int | None) -> np.ndarray:
    """``radii`` with ``levels`` distinct values: split by rank, each part takes its
    smallest radius (smaller discs keep the arrangement valid); ``None``: unchanged."""
    if levels is None:
        return radii
    order = np.argsort(radii, kind="stable")
    out = radii.copy()
    for part in np.array_split(order, levels):
        out[part] = radii[part].min()
    return out


def build_all(inst, radii: np.ndarray, repeats: int) -> tuple[float, int, float]:
    """Median time to build one graph per distinct radius; the number of graphs; their
    mean number of faces."""
    poses = inst.poses()
    pose_radii = np.concatenate([radii, radii])
    movers = sorted(set(radii.tolist()))
    times = []
    faces = 0
    for _ in range(repeats):
        t = time.perf_counter()
        for r in movers:
            g = RegionGraph.build(inst.free_space_for(r), poses, r, pose_radii=pose_radii)
            faces += g.n_faces
        times.append(time.perf_counter() - t)
    return statistics.median(times), len(movers), faces / (repeats * len(movers))


def distinct_radii(instances: int, repeats: int) -> None:
    warm = generate_instance(30, 0.2, seed=0, radii_spread=(0.5, 1.5))
    build_all(warm, np.asarray(warm.radii), 1)  # imports and caches out of the timings
    print("n = 30, D = 0.2, radii spread 0.5-1.5, one graph per distinct radius")
    print(
        f"{'radii':>6} {'graphs':>6} {'faces':>6} {'total ms':>9} {'ms/graph':>9} "
        f"{'vs uniform':>10} {'us/face':>8}"
    )
    base = None
    for levels in (1, 2, 5, None):
        totals, per, faces = [], [], []
        for s in range(instances):
            if levels == 1:
                inst = generate_instance(30, 0.2, seed=s)
                radii = np.full(inst.n, inst.radius)
            else:
                inst = generate_instance(30, 0.2, seed=s, radii_spread=(0.5, 1.5))
                radii = snapped(np.asarray(inst.radii), levels)
            t, k, f = build_all(inst, radii, repeats)
            totals.append(t)
            per.append(t / k)
            faces.append(f)
        tot, pg = statistics.median(totals), statistics.median(per)
        fm = statistics.median(faces)
        base = base or pg
        name = "all" if levels is None else str(levels)
        print(
            f"{name:>6} {k:>6} {fm:>6.0f} {tot * 1e3:>9.2f} {pg * 1e3:>9.2f} "
            f"{pg / base:>10.2f} {pg / fm * 1e6:>8.1f}"
        )


def load_before(src: Path):
    """The ``region_graph`` package of the source tree ``src``, imported as ``rg_before``."""
    tmp = Path(tempfile.mkdtemp())
    shutil.copytree(src / PACKAGE.replace(".", "/"), tmp / "rg_before")
    for f in (tmp / "rg_before").glob("*.py"):
        f.write_text(re.sub(re.escape(PACKAGE), "rg_before", f.read_text()))
    sys.path.insert(0, str(tmp))
    return importlib.import_module("rg_before").RegionGraph


def before_after(src: Path, instances: int, repeats: int) -> None:
    old = load_before(src)
    warm = generate_instance(30, 0.2, seed=0)
    for cls in (old, RegionGraph):
        cls.build(warm.free_space, warm.poses(), warm.radius)
    print(f"uniform builds, before = {src}, after = this tree (interleaved)")
    print(f"{'n':>4} {'D':>5} {'before ms':>10} {'after ms':>9} {'after/before':>12}")
    ratios = []
    for n, d in ((30, 0.2), (50, 0.3), (100, 0.2), (199, 0.3)):
        tb, ta = [], []
        for i in range(instances):
            inst = generate_instance(n, d, n_buffers=2, seed=2026 + 1000 * n + i)
            args = (inst.free_space, inst.poses(), inst.radius)
            per_b, per_a = [], []
            pair = [(old, per_b), (RegionGraph, per_a)]
            for k in range(repeats):
                for cls, acc in pair[:: 1 if k % 2 else -1]:  # who goes first alternates
                    t = time.perf_counter()
                    cls.build(*args)
                    acc.append(time.perf_counter() - t)
            tb.append(statistics.median(per_b))
            ta.append(statistics.median(per_a))
        b, a = statistics.median(tb), statistics.median(ta)
        ratios.append(a / b)
        print(f"{n:>4} {d:>5.2f} {b * 1e3:>10.2f} {a * 1e3:>9.2f} {a / b:>12.3f}")
    print(f"median after/before: {statistics.median(ratios):.3f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--before", type=Path, help="source tree to compare uniform builds with")
    args = ap.parse_args()
    distinct_radii(args.instances, args.repeats)
    if args.before is not None:
        print()
        before_after(args.before, args.instances, args.repeats)


if __name__ == "__main__":
    main()

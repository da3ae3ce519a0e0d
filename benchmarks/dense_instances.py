"""Per instance: lower bound, transfers, ratio, seconds of the `dense` planner (one run at a time).

Run: `PYTHONPATH=src python benchmarks/dense_instances.py [D:N,...] [SEEDS] [LIMIT]`, default
D=0.35 n=30, D=0.4 n=20, D=0.3 n=30, seeds 0-3, 60 s.  Results: benchmarks/results/dense_bridge.txt.
"""

import sys
import time

from rearrange.generation import generate_instance
from rearrange.pipeline import solve_outcome
from rearrange.search.lower_bound import lower_bound

cells = [(0.35, 30), (0.4, 20), (0.3, 30)]
seeds = range(4)
limit = 60.0
if len(sys.argv) > 1:
    cells = [(float(c.split(":")[0]), int(c.split(":")[1])) for c in sys.argv[1].split(",")]
if len(sys.argv) > 2:
    seeds = [int(s) for s in sys.argv[2].split(",")]
if len(sys.argv) > 3:
    limit = float(sys.argv[3])
for d, n in cells:
    for s in seeds:
        inst = generate_instance(n, d, seed=s)
        lb = lower_bound(inst).value
        t0 = time.perf_counter()
        out = solve_outcome(inst, planner="dense", time_limit=limit, seed=0)
        took = time.perf_counter() - t0
        st = out.plan.stats
        if out.plan.status == "solved":
            t = st["transfers"]
            print(
                f"| {n}, {d}, {s} | {lb} | {t} ({t / lb:.2f}), {took:.1f} s | att {st.get('attempts')} first {st.get('first_plan_transfers')}@{st.get('first_plan_seconds', 0):.1f}",
                flush=True,
            )
        else:
            print(
                f"| {n}, {d}, {s} | {lb} | no plan ({out.plan.status}), {took:.1f} s | att {st.get('attempts')}",
                flush=True,
            )

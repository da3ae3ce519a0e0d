"""Per instance: lower bound, transfers, ratio, seconds of the ``dense`` planner (one at a time).

Run: ``PYTHONPATH=src python benchmarks/dense_instances.py [D:N,...] [SEEDS] [LIMIT]``, default
D=0.35 n=30, D=0.4 n=20, D=0.3 n=30, seeds 0-3, 60 s (``solve_outcome`` with seed 0: the plan
passes the exact checker).  Results: ``benchmarks/results/dense_bridge.txt``.
"""

from __future__ import annotations

import sys
import time

from rearrange.generation import generate_instance
from rearrange.pipeline import solve_outcome
from rearrange.search.lower_bound import lower_bound


def main(argv: list[str]) -> int:
    cells = [(0.35, 30), (0.4, 20), (0.3, 30)]
    seeds: list[int] = [0, 1, 2, 3]
    limit = 60.0
    if len(argv) > 0:
        cells = [(float(c.split(":")[0]), int(c.split(":")[1])) for c in argv[0].split(",")]
    if len(argv) > 1:
        seeds = [int(s) for s in argv[1].split(",")]
    if len(argv) > 2:
        limit = float(argv[2])
    for d, n in cells:
        for s in seeds:
            inst = generate_instance(n, d, seed=s)
            lb = lower_bound(inst).value
            t0 = time.perf_counter()
            out = solve_outcome(inst, planner="dense", time_limit=limit, seed=0)
            took = time.perf_counter() - t0
            st = out.plan.stats
            head = f"| {n}, {d}, {s} | {lb} | "
            if out.plan.status == "solved":
                t = st["transfers"]
                first = f"{st.get('first_plan_transfers')}@{st.get('first_plan_seconds', 0):.1f}"
                tail = f"att {st.get('attempts')} first {first}"
                print(f"{head}{t} ({t / lb:.2f}), {took:.1f} s | {tail}", flush=True)
            else:
                tail = f"att {st.get('attempts')}"
                print(f"{head}no plan ({out.plan.status}), {took:.1f} s | {tail}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

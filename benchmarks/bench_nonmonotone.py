"""Benchmark: the paper's non-monotone experiment (section "Evaluation on Non-monotone Problems").

Density 0.225 in a 1000 x 1000 square, n = 5, 8, 10, 13, 15, 18, 20.  Seeded random instances
are classified by ``brute_force`` (the fewest buffer visits over the candidate poses: 0, 1, 2
or more) into the paper's 1-buffer and 2-buffer sets, up to ``--per-cell`` instances per set
and size (seeds are tried in order; monotone, >2-buffer and unclassified ones are dropped).
Every planner then runs on the same instances, side by side, each run in its own process
(``rearrange.bench.run_isolated``: hard kill past the deadline), with the same seed so all get
the same sampled candidate buffers.  Reported per set, size and planner: success rate, mean
buffers used (solved runs), median time (unsolved runs count as the limit) and the median
time ratio to ``informed``.  Then density 0.3 with n = 30 and 40 for ``--dense-planners``
(default ``informed`` and ``clearing``, side by side; the goal: 95 % solved within 60 s).

Goals for ``informed`` (issue 4): 100 % success, mean buffers <= 1.03 (1-buffer set) and
<= 2.05 (2-buffer set), median time <= 1 s at n = 20, ahead of every baseline.

Run:  ``python benchmarks/bench_nonmonotone.py`` (the paper's 300 s limit: hours), or
``--quick`` (fewer instances, 10 s limit: about half an hour on 2 cores).  Results go to
``--out`` (``results.jsonl`` with every run, ``summary.md`` with the tables).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections import defaultdict
from pathlib import Path

from rearrange.bench.executors import LocalExecutor
from rearrange.bench.runner import Task

PLANNERS = ["informed", "supernode_rrt", "rrt_dfs_dp", "rrt_fmrs", "rrt_mrs", "edfs_dp"]
SIZES = [5, 8, 10, 13, 15, 18, 20]
DENSITY = 0.225
DENSE = (0.3, [30, 40])


def spec(n: int, density: float, seed: int) -> dict:
    return {
        "id": f"D{density}-n{n}-s{seed}",
        "kind": "generated",
        "n_objects": n,
        "density": density,
        "width": 1000.0,
        "height": 1000.0,
        "buffers": 0,
        "seed": seed,
    }


def task(experiment: str, inst: dict, planner: str, limit: float, params=None) -> Task:
    return Task(
        experiment=experiment,
        instance=inst,
        planner=planner,
        label=planner,
        params=dict(params or {}),
        seed=0,  # the same seed for every planner: the same sampled buffers
        time_limit=limit,
        grace=2.0,
    )


def classify(args, executor, log_dir, out) -> dict[tuple[int, int], list[dict]]:
    """``{(buffers_needed, n): [instance specs]}`` for 1 and 2 buffers, by ``brute_force``."""
    sets: dict[tuple[int, int], list[dict]] = defaultdict(list)
    for n in args.sizes:
        seed = 0
        while seed < args.max_seeds and (
            len(sets[(1, n)]) < args.per_cell or len(sets[(2, n)]) < args.per_cell
        ):
            batch = [spec(n, DENSITY, s) for s in range(seed, min(seed + 8, args.max_seeds))]
            seed += len(batch)
            tasks = [task("classify", b, "brute_force", args.classify_limit) for b in batch]
            rows = {r["instance_id"]: r for r in executor.map(tasks, log_dir)}
            for b in batch:  # in seed order, so the sets do not depend on timing order
                row = rows.get(b["id"], {})
                out.write(json.dumps(row) + "\n")
                k = row.get("buffers_used") if row.get("status") == "solved" else None
                if k in (1, 2) and len(sets[(k, n)]) < args.per_cell:
                    sets[(k, n)].append(b)
        print(
            f"n={n}: {len(sets[(1, n)])} one-buffer, {len(sets[(2, n)])} two-buffer "
            f"instances from {seed} seeds",
            flush=True,
        )
    return sets


def summarize(rows: list[dict], limit: float) -> dict:
    """Success rate, mean buffers of the solved runs, median time.

    A run that did not finish in time counts as the limit; one that ended early without a
    plan (``infeasible``: its search space is exhausted) counts with its own time.
    """
    solved = [r for r in rows if r.get("status") == "solved"]
    times = [
        float(r["time"]) if r.get("status") in ("solved", "infeasible") and r.get("time") else limit
        for r in rows
    ]
    bufs = [r["buffers_used"] for r in solved if r.get("buffers_used") is not None]
    return {
        "runs": len(rows),
        "success": len(solved) / len(rows) if rows else float("nan"),
        "buffers": statistics.mean(bufs) if bufs else float("nan"),
        "median_time": statistics.median(times) if times else float("nan"),
        "invalid": sum(1 for r in rows if r.get("status") in ("invalid", "error", "crashed")),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer instances, 10 s limit")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="bench-results/nonmonotone")
    ap.add_argument("--limit", type=float, default=None, help="seconds per run (300)")
    ap.add_argument("--classify-limit", type=float, default=None, help="brute_force seconds")
    ap.add_argument("--per-cell", type=int, default=None, help="instances per set and size")
    ap.add_argument("--max-seeds", type=int, default=None, help="seeds tried per size")
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)))
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument("--dense-seeds", type=int, default=None, help="instances per dense size")
    ap.add_argument("--dense-limit", type=float, default=60.0)
    ap.add_argument("--dense-planners", default="informed,clearing")
    args = ap.parse_args()
    q = args.quick
    args.limit = args.limit or (10.0 if q else 300.0)
    args.classify_limit = args.classify_limit or (30.0 if q else 300.0)
    args.per_cell = args.per_cell or (4 if q else 20)
    args.max_seeds = args.max_seeds or (24 if q else 200)
    args.dense_seeds = args.dense_seeds if args.dense_seeds is not None else (5 if q else 20)
    args.sizes = [int(x) for x in args.sizes.split(",") if x]
    planners = [p for p in args.planners.split(",") if p]

    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    log_dir = out_dir / "logs"
    executor = LocalExecutor(args.jobs)
    t0 = time.perf_counter()
    lines: list[str] = []
    with open(out_dir / "results.jsonl", "w") as out:
        sets = classify(args, executor, log_dir, out)
        tasks = [
            task(f"set{k}", inst, p, args.limit)
            for (k, n), insts in sorted(sets.items())
            for inst in insts
            for p in planners
        ]
        by_cell: dict[tuple[int, int, str], list[dict]] = defaultdict(list)
        for row in executor.map(tasks, log_dir):
            out.write(json.dumps(row) + "\n")
            k = int(row["experiment"][3:])
            by_cell[(k, int(row["n_objects"]), row["planner"])].append(row)
        dense_rows: dict[tuple[int, str], list[dict]] = defaultdict(list)
        dense_planners = [p for p in args.dense_planners.split(",") if p]
        dense_tasks = [
            task("dense", spec(n, DENSE[0], s), p, args.dense_limit)
            for n in DENSE[1]
            for s in range(args.dense_seeds)
            for p in dense_planners
        ]
        for row in executor.map(dense_tasks, log_dir):
            out.write(json.dumps(row) + "\n")
            dense_rows[(int(row["n_objects"]), row["planner"])].append(row)

    for k in (1, 2):
        lines.append(f"\n## {k}-buffer set (density {DENSITY}, limit {args.limit:g} s)\n")
        lines.append("| n | planner | runs | success | mean buffers | median s | vs informed |")
        lines.append("|---|---|---|---|---|---|---|")
        for n in args.sizes:
            ref = summarize(by_cell.get((k, n, "informed"), []), args.limit)
            for p in planners:
                rows = by_cell.get((k, n, p), [])
                if not rows:
                    continue
                s = summarize(rows, args.limit)
                ratio = s["median_time"] / ref["median_time"] if ref["runs"] else float("nan")
                bad = f" ({s['invalid']} invalid/error)" if s["invalid"] else ""
                lines.append(
                    f"| {n} | {p} | {s['runs']} | {100 * s['success']:.0f} %{bad} | "
                    f"{s['buffers']:.2f} | {s['median_time']:.3f} | {ratio:.1f}x |"
                )
    lines.append(f"\n## density {DENSE[0]}, limit {args.dense_limit:g} s\n")
    lines.append("| n | planner | runs | success | mean buffers | median s |")
    lines.append("|---|---|---|---|---|---|")
    for n in DENSE[1]:
        for p in dense_planners:
            s = summarize(dense_rows.get((n, p), []), args.dense_limit)
            lines.append(
                f"| {n} | {p} | {s['runs']} | {100 * s['success']:.0f} % | {s['buffers']:.2f} | "
                f"{s['median_time']:.3f} |"
            )
    lines.append(f"\ntotal wall time {time.perf_counter() - t0:.0f} s, jobs {args.jobs}")
    text = "\n".join(lines)
    (out_dir / "summary.md").write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()

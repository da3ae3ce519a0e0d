"""Benchmark: the paper's monotone experiment, every monotone planner side by side.

A 1000 x 1000 square, n = 10, 20, 30, 50, 100 discs, densities 0.1, 0.15, 0.2, 20 seeded
instances per cell (``rearrange.generation.generate_instance``, seeds 0..), a 30 s limit per
run.  Each planner run happens in its own process with a hard kill (the harness
:func:`rearrange.bench.run_sweep`), on the same instances: ``dfs_dp`` (our pruning),
``dfs_dp (plain)`` (the paper's algorithm), ``mrs``, ``fmrs`` and ``ip``.

Reported per cell and planner: the share *decided* (solved, or proved that no monotone plan
exists; for fmrs and ip "infeasible" is no proof but still ends the run), the median and
maximum planning time (the region-graph build is reported apart, in its own column), the
median number of states expanded, and the ratios ``median time of the reference / median
time of the planner`` against plain DFS_DP and mRS measured in the same run (> 1: faster).

Run:   ``.venv/bin/python benchmarks/bench_monotone.py`` (the full experiment: hours on 2
cores, because the baselines time out), ``--quick`` (n = 10, 20, 30, densities 0.1, 0.2,
3 instances per cell, 3 s: a couple of minutes).  Results go to ``--out`` (JSONL + CSV by the
harness); the table is printed and written as ``summary.md`` there.

Goals (issue 3) for ``dfs_dp``: every cell up to n = 50 decided 100 %, median 10 ms or less
and maximum 0.1 s or less up to n = 30; n = 100 decided 100 % at D <= 0.15 within 1 s and at
least 95 % at D = 0.2 within 30 s.  Timings are only meaningful on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import pandas as pd

PLANNERS = [
    ("dfs_dp", "dfs_dp", {}),
    ("dfs_dp (plain)", "dfs_dp", {"pruning": False}),
    ("mrs", "mrs", {}),
    ("fmrs", "fmrs", {}),
    ("ip", "ip", {}),
]
DECIDED = ("solved", "infeasible")


def config_text(
    objects: list[int], densities: list[float], count: int, limit: float, planners: list[str]
) -> str:
    lines = [
        'name = "bench-monotone"',
        'description = "Monotone planners side by side (paper Fig. 5, issue 3)"',
        f"time_limit = {limit}",
        "memory_limit = 4096",
        "repetitions = 1",
        "",
    ]
    for label, name, params in PLANNERS:
        if label not in planners:
            continue
        lines += ["[[planners]]", f'name = "{name}"', f'label = "{label}"']
        if params:
            inner = ", ".join(f"{k} = {str(v).lower()}" for k, v in params.items())
            lines.append(f"params = {{ {inner} }}")
        lines.append("")
    lines += [
        "[[instances]]",
        f"objects = {objects}",
        f"density = {densities}",
        f"count = {count}",
        "seed = 0",
        "",
        "[report]",
        'success = ["solved", "infeasible"]',
    ]
    return "\n".join(lines) + "\n"


def _ratio(ref: float, mine: float) -> float:
    if not (math.isfinite(ref) and math.isfinite(mine)) or mine <= 0:
        return math.nan
    return ref / mine


def summarize(df: pd.DataFrame, limit: float) -> pd.DataFrame:
    """One row per (n, density, planner): decided share, times, nodes, ratios."""
    df = df.copy()
    df["decided"] = df["status"].isin(DECIDED)
    # undecided runs count at the limit, as the paper counts its timeouts
    plan_t = df["planning_seconds"].astype(float)
    df["t"] = plan_t.where(df["decided"], limit)
    rows = []
    for (n, d), cell in df.groupby(["n_objects", "density"]):
        med = {p: float(g["t"].median()) for p, g in cell.groupby("planner")}
        for planner, g in cell.groupby("planner"):
            rows.append(
                {
                    "n": int(n),
                    "D": float(d),
                    "planner": planner,
                    "runs": len(g),
                    "decided %": 100.0 * g["decided"].mean(),
                    "solved": int((g["status"] == "solved").sum()),
                    "median s": med[planner],
                    "max s": float(g["t"].max()),
                    "graph median s": float(g["graph_seconds"].astype(float).median()),
                    "median nodes": float(g["nodes"].astype(float).median()),
                    "x plain": _ratio(med.get("dfs_dp (plain)", math.nan), med[planner]),
                    "x mrs": _ratio(med.get("mrs", math.nan), med[planner]),
                    "invalid": int((g["status"].isin(["invalid", "error"])).sum()),
                }
            )
    order = {label: i for i, (label, _, _) in enumerate(PLANNERS)}
    out = pd.DataFrame(rows)
    out["_o"] = out["planner"].map(order)
    return out.sort_values(["n", "D", "_o"]).drop(columns="_o").reset_index(drop=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="n <= 30, 3 instances per cell, 3 s")
    ap.add_argument("--objects", type=int, nargs="+")
    ap.add_argument("--density", type=float, nargs="+")
    ap.add_argument("--count", type=int)
    ap.add_argument("--time-limit", type=float)
    ap.add_argument("--planners", nargs="+", default=[p[0] for p in PLANNERS])
    ap.add_argument("--jobs", type=int, default=1, help="parallel runs (1 for clean timings)")
    ap.add_argument("--out", type=Path, help="results folder (default: a temporary one)")
    ap.add_argument("--resume", action="store_true")
    args = ap.parse_args(argv)

    from rearrange.bench import parse_config, run_sweep
    from rearrange.bench.store import load_results

    quick = args.quick
    objects = args.objects or ([10, 20, 30] if quick else [10, 20, 30, 50, 100])
    densities = args.density or ([0.1, 0.2] if quick else [0.1, 0.15, 0.2])
    count = args.count or (3 if quick else 20)
    limit = args.time_limit or (3.0 if quick else 30.0)
    unknown = set(args.planners) - {p[0] for p in PLANNERS}
    if unknown:
        print(f"unknown planner label(s): {', '.join(sorted(unknown))}", file=sys.stderr)
        return 2
    text = config_text(objects, densities, count, limit, args.planners)
    cfg = parse_config(text, "bench_monotone")
    out = args.out or Path(tempfile.mkdtemp(prefix="bench-monotone-"))
    run_sweep(cfg, out, resume=args.resume, jobs=args.jobs, progress=True)
    df = load_results(out)
    table = summarize(df, limit)
    pd.set_option("display.width", 200)
    pd.set_option("display.max_rows", 500)
    text_table = table.to_string(index=False, float_format=lambda v: f"{v:.4g}")
    print(text_table)
    (out / "summary.md").write_text(
        f"# bench_monotone (limit {limit} s, {count} per cell)\n\n```\n{text_table}\n```\n"
    )
    print(f"\nresults in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

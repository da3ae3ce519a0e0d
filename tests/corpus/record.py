"""Record the regression corpus: fixed instances x every planner at fixed seeds.

The corpus pins down behaviour across refactors that must not change it: for every kept
(instance, planner) pair it stores the status, the planner's moves as pose indices, a digest
of the realized polylines and a digest of the instance's region graph.  ``tests/test_corpus.py``
replays every entry and demands the same.  A run is kept only when it ended ``solved`` or
``infeasible`` in well under its time limit (nothing time-dependent decided it), so the
replay is deterministic on any machine.

Run from the project root (about fifteen minutes on 2 cores, most of it in runs that are
then dropped)::

    python tests/corpus/record.py                 # writes tests/corpus/corpus.json
    python tests/corpus/record.py --only LOG      # only the runs LOG's "keep" lines name

``LOG`` is the output of an earlier full run (its ``keep ...`` lines).  Re-record only for a
change meant to alter plans, and say why in the commit message.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "planners"))

TIME_LIMIT = 30.0  # the limit every entry is solved and replayed with
KEEP_BELOW = 2.0  # seconds: runs slower than this are not kept (CI time, determinism)

MONOTONE = [
    ("dfs_dp", {}),
    ("dfs_dp", {"pruning": False}),
    ("mrs", {}),
    ("fmrs", {}),
    ("ip", {}),
]
NON_MONOTONE = [
    ("edfs_dp", {}),
    ("informed", {}),
    ("brute_force", {}),
    ("rrt_dfs_dp", {}),
    ("rrt_mrs", {}),
    ("rrt_fmrs", {}),
    ("supernode_rrt", {}),
    ("clearing", {}),
    ("dense", {}),
]


def instances() -> list[tuple[str, dict, list[tuple[str, dict]]]]:
    """(id, instance JSON, planners to run) for every corpus instance."""
    import nm_cases

    from rearrange import examples
    from rearrange.generation import generate_instance

    every = MONOTONE + NON_MONOTONE
    out: list[tuple[str, dict, list[tuple[str, dict]]]] = []
    for name in examples.names():
        out.append((f"example:{name}", examples.load(name).to_json_dict(), every))
    hand = {
        "swap": nm_cases.swap(),
        "ring6": nm_cases.ring(6),
        "two_swaps": nm_cases.two_swaps(),
        "chain": nm_cases.chain(),
        "corridor_swap": nm_cases.corridor_swap(),
        "room_with_post": nm_cases.room_with_post(),
    }
    for name, inst in hand.items():
        out.append((f"hand:{name}", inst.to_json_dict(), every))
    for n in (10, 20, 30, 50, 100):
        for density in (0.1, 0.2):
            for seed in (0, 1):
                inst = generate_instance(n, density, seed=seed)
                out.append((f"mono:n{n}-D{density}-s{seed}", inst.to_json_dict(), MONOTONE))
    for seed in range(4):
        inst = generate_instance(30, 0.15, seed=seed)
        out.append((f"mono:n30-D0.15-s{seed}", inst.to_json_dict(), MONOTONE))
    for n in (5, 8, 10, 13, 15):
        for seed in range(4):
            inst = generate_instance(n, 0.225, seed=seed)
            out.append((f"nm:n{n}-D0.225-s{seed}", inst.to_json_dict(), every))
    for n in (10, 20, 30):
        for seed in (0, 1):
            inst = generate_instance(n, 0.3, seed=seed)
            out.append((f"dense:n{n}-D0.3-s{seed}", inst.to_json_dict(), NON_MONOTONE))
    for seed in (0, 1):
        inst = generate_instance(10, 0.35, seed=seed)
        out.append((f"dense:n10-D0.35-s{seed}", inst.to_json_dict(), NON_MONOTONE))
    return out


def _digest(obj) -> str:
    return hashlib.sha1(json.dumps(obj, separators=(",", ":")).encode()).hexdigest()[:16]


def graph_digest(instance_json: dict) -> dict:
    """Faces, adjacencies and a digest of labels, neighbours and pose faces."""
    from rearrange.instance import parse_instance
    from rearrange.problem import Problem

    g = Problem(parse_instance(instance_json)).graph()
    return {
        "faces": g.n_faces,
        "adjacencies": g.n_adjacencies,
        "digest": _digest(
            [[str(x) for x in g.labels], [list(nb) for nb in g.neighbors], list(g.pose_face)]
        ),
    }


def _solve_outcome():
    from rearrange.pipeline import solve_outcome

    return solve_outcome


def run_entry(instance_json: dict, planner: str, params: dict, seed: int = 0) -> dict:
    """Solve and summarise one (instance, planner): what the corpus stores and compares."""
    from rearrange.instance import parse_instance

    inst = parse_instance(instance_json)
    t0 = time.perf_counter()
    out = _solve_outcome()(inst, planner, params=params, time_limit=TIME_LIMIT, seed=seed)
    seconds = time.perf_counter() - t0
    moves = [[m.obj, m.src, m.dst] for m in (out.result.moves or [])]
    paths = [[m.object, [[f"{x:.10g}", f"{y:.10g}"] for x, y in m.path]] for m in out.plan.moves]
    return {
        "status": out.plan.status,
        "moves": moves,
        "paths": _digest(paths),
        "transfers": len(out.plan.moves),
        "seconds": round(seconds, 3),
    }


def _job(args):
    iid, inst, planner, params = args
    try:
        res = run_entry(inst, planner, params)
    except Exception as err:  # recorded as a dropped entry
        res = {"status": f"raised {type(err).__name__}: {err}"}
    return iid, planner, params, res


def _keep_lines(log: Path) -> set[str]:
    return {
        line.rsplit(" ", 2)[0][5:]
        for line in log.read_text().splitlines()
        if line.startswith("keep ")
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", type=Path, help="record only the runs this log kept")
    args = parser.parse_args()
    cases = instances()
    jobs = [(iid, inst, p, prm) for iid, inst, planners in cases for p, prm in planners]
    if args.only:
        wanted = _keep_lines(args.only)
        jobs = [j for j in jobs if f"{j[0]} {j[2]} {j[3]}" in wanted]
    print(f"{len(cases)} instances, {len(jobs)} runs", flush=True)
    graphs = {iid: graph_digest(inst) for iid, inst, _ in cases}
    kept: dict[str, list] = {iid: [] for iid, _, _ in cases}
    dropped = 0
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        for iid, planner, params, res in pool.imap(_job, jobs):
            ok = res["status"] in ("solved", "infeasible") and res["seconds"] < KEEP_BELOW
            if ok:
                kept[iid].append({"planner": planner, "params": params, **res})
            else:
                dropped += 1
            print(
                f"{'keep' if ok else 'drop'} {iid} {planner} {params} {res.get('status')} "
                f"{res.get('seconds', '')}",
                flush=True,
            )
    corpus = {
        "time_limit": TIME_LIMIT,
        "seed": 0,
        "instances": [
            {"id": iid, "instance": inst, "graph": graphs[iid], "runs": kept[iid]}
            for iid, inst, _ in cases
        ],
    }
    path = HERE / "corpus.json"
    path.write_text(json.dumps(corpus, indent=1) + "\n")
    total = sum(r["seconds"] for c in corpus["instances"] for r in c["runs"])
    print(f"kept {len(jobs) - dropped} runs ({total:.0f} s in all), dropped {dropped}: {path}")


if __name__ == "__main__":
    main()

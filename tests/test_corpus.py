"""The regression corpus: every recorded (instance, planner) pair still gives the same plan.

``tests/corpus/corpus.json`` holds about 60 instances (the built-in examples, the hand-made
test cases, generated monotone, non-monotone and dense ones) and, for each, every planner's
status, moves (pose indices) and a digest of the realized polylines at seed 0, plus a digest
of the region graph.  Refactors that must not change behaviour are held to it: a difference
is a behaviour change.  ``tests/corpus/record.py`` says how entries were chosen and how to
re-record (only for a change meant to alter plans, said so in its commit).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

CORPUS_DIR = Path(__file__).parent / "corpus"
sys.path.insert(0, str(CORPUS_DIR))

from record import graph_digest, run_entry  # noqa: E402

CORPUS = json.loads((CORPUS_DIR / "corpus.json").read_text())
RUNS = [
    pytest.param(case, run, id=f"{case['id']}|{run['planner']}|{json.dumps(run['params'])}")
    for case in CORPUS["instances"]
    for run in case["runs"]
]


@pytest.mark.parametrize("case", CORPUS["instances"], ids=lambda c: c["id"])
def test_region_graph_is_unchanged(case: dict) -> None:
    assert graph_digest(case["instance"]) == case["graph"]


@pytest.mark.parametrize(("case", "run"), RUNS)
def test_plan_is_unchanged(case: dict, run: dict) -> None:
    got = run_entry(case["instance"], run["planner"], run["params"], CORPUS["seed"])
    assert got["status"] == run["status"]
    assert got["moves"] == run["moves"]
    assert got["paths"] == run["paths"]


def test_corpus_covers_every_planner() -> None:
    from rearrange.planners import planner_names

    covered = {run["planner"] for case in CORPUS["instances"] for run in case["runs"]}
    assert covered == set(planner_names())

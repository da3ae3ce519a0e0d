"""The progress bar counts failures; the summary is per planner and cell."""

from __future__ import annotations

import io

from rich.console import Console

from rearrange.bench.progress import SweepProgress, summary_frame, summary_table


def rows():
    out = []
    for n in (5, 10):
        for i, status in enumerate(["solved", "solved", "timeout", "crashed"]):
            out.append(
                {
                    "planner": "a",
                    "n_objects": n,
                    "density": 0.1,
                    "status": status,
                    "time": 0.1 * (i + 1),
                    "transfers": n + i,
                }
            )
    out.append(
        {
            "planner": "b",
            "n_objects": 5,
            "density": 0.1,
            "status": "infeasible",
            "time": 0.5,
            "transfers": None,
        }
    )
    return out


def test_summary_per_planner_and_cell():
    f = summary_frame(rows())
    a5 = f[(f.planner == "a") & (f.n_objects == 5)].iloc[0]
    assert a5.runs == 4 and a5.success == 0.5 and a5.failures == 1
    assert abs(a5.median_time - 0.15) < 1e-9 and a5.mean_transfers == 5.5
    assert list(f.planner) == ["a", "a", "b"]
    b = summary_frame(rows(), success=["solved", "infeasible"])
    assert b[b.planner == "b"].iloc[0].success == 1.0


def test_table_and_bar_render():
    buf = io.StringIO()
    console = Console(file=buf, width=120, force_terminal=False)
    console.print(summary_table(rows(), title="demo"))
    text = buf.getvalue()
    assert "demo" in text and "50 %" in text and "5.50" in text
    with SweepProgress(3, console=console) as bar:
        for r in rows()[:4]:
            bar.advance(r)
    assert bar.done == 4 and bar.failures == 1
    assert "failures: 1" in buf.getvalue()


def test_proved_infeasible_counts_only_complete_planners():
    rows = [
        {
            "planner": "dfs_dp",
            "n_objects": 5,
            "density": 0.1,
            "status": "infeasible",
            "planner_complete": True,
            "time": 0.1,
        },
        {
            "planner": "fmrs",
            "n_objects": 5,
            "density": 0.1,
            "status": "infeasible",
            "planner_complete": False,
            "time": 0.1,
        },
    ]
    f = summary_frame(rows, success=["solved", "proved_infeasible"])
    assert dict(zip(f.planner, f.success, strict=True)) == {"dfs_dp": 1.0, "fmrs": 0.0}

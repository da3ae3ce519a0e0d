"""Figures and the Markdown summary drawn from a results folder."""

from __future__ import annotations

import json

import pytest
from PIL import Image

from rearrange.bench.report import cell_summary, prepare, write_report
from rearrange.bench.store import ResultStore, StoreError, rows_frame


def fill(folder, rows, report=None):
    store = ResultStore(folder)
    store.open({"name": "demo", "report": report or {}})
    for r in rows:
        store.append(r)


def runs():
    out = []
    for d in (0.1, 0.2):
        for n in (5, 10, 20):
            for inst in range(2):
                for planner, extra in (("fast", 0), ("slow", 1), ("brute_force", inst + 1)):
                    ok = planner != "slow" or n < 20
                    out.append(
                        {
                            "experiment": "demo",
                            "run_key": f"{d}{n}{inst}{planner}",
                            "instance_id": f"n{n}-d{d}-s{inst}",
                            "n_objects": n,
                            "density": d,
                            "planner": planner,
                            "status": "solved" if ok else "timeout",
                            "time": 0.01 * n * (10 if planner == "slow" else 1) if ok else 2.0,
                            "time_limit": 2.0,
                            "transfers": n + extra if ok else None,
                            "additional_actions": extra if ok else None,
                            "buffers_used": extra if ok else None,
                            "seed": 0,
                        }
                    )
    return out


def test_cells_and_panels():
    df = prepare(rows_frame(runs()), {})
    s = cell_summary(df)
    slow20 = s[(s.planner == "slow") & (s.n_objects == 20) & (s.panel == "density 0.1")].iloc[0]
    assert slow20.success_rate == 0 and slow20.time == 2.0  # unfinished counted at the limit
    fast = s[(s.planner == "fast") & (s.n_objects == 10)]
    assert set(fast.panel) == {"density 0.1", "density 0.2"}
    split = cell_summary(prepare(rows_frame(runs()), {"split_by": "brute_force"}))
    assert set(split.panel) == {"1-buffer set", "2-buffer set"}
    assert split[split.planner == "brute_force"].groupby("panel").buffers_used.mean().to_dict() == {
        "1-buffer set": 1.0,
        "2-buffer set": 2.0,
    }


def test_write_report(tmp_path):
    fill(tmp_path / "res", runs(), {"reference": ["fast"]})
    files = write_report(tmp_path / "res", tmp_path / "fig")
    names = {f.name for f in files}
    for stem in ("success_rate", "time", "additional_actions", "buffers_used"):
        assert {f"{stem}.png", f"{stem}.svg"} <= names
    with Image.open(tmp_path / "fig" / "time.png") as im:
        assert im.width > 800 and im.height > 300
    svg = (tmp_path / "fig" / "success_rate.svg").read_text()
    assert "density 0.1" in svg and "slow" in svg
    md = (tmp_path / "fig" / "summary.md").read_text()
    assert md.startswith("# demo") and "| slow | density 0.1 | 20 | 2 | 0 % | 2 | 2 |" in md
    assert "time / fast |" in md
    slow10 = next(line for line in md.splitlines() if line.startswith("| slow | density 0.1 | 10"))
    assert slow10.endswith("| 10 |")  # 1 s against 0.1 s in the same cell


def test_density_figure(tmp_path):
    rows = []
    for d, statuses in (
        (0.1, ["solved"] * 3),
        (0.3, ["solved", "infeasible", "generation_failed"]),
    ):
        for i, st in enumerate(statuses):
            rows.append(
                {
                    "run_key": f"{d}{i}",
                    "instance_id": f"{d}{i}",
                    "planner": "dfs_dp",
                    "n_objects": 10,
                    "density": d,
                    "status": st,
                    "time": 0.1,
                    "time_limit": 5.0,
                    "experiment": "dens",
                }
            )
    fill(tmp_path / "res", rows, {"density_figure": True, "success": ["solved", "infeasible"]})
    files = write_report(tmp_path / "res", tmp_path / "fig")
    assert {"density.png", "density.svg", "density.csv"} <= {f.name for f in files}
    csv = (tmp_path / "fig" / "density.csv").read_text().splitlines()
    assert csv[0] == "density,monotone,non-monotone,generation failed"
    assert csv[2] == "0.3,33.3,33.3,33.3"


def test_empty_results(tmp_path):
    fill(tmp_path / "res", [])
    with pytest.raises(StoreError, match="holds no runs"):
        write_report(tmp_path / "res", tmp_path / "fig")
    assert json.loads((tmp_path / "res" / "config.json").read_text())["name"] == "demo"


def test_drawing_leaves_the_users_matplotlib_backend_alone(tmp_path):
    import subprocess
    import sys

    fill(tmp_path / "res", runs())
    code = (
        "import matplotlib; matplotlib.use('svg'); "
        "from rearrange.bench.report import write_report; "
        f"write_report({str(tmp_path / 'res')!r}, {str(tmp_path / 'fig')!r}); "
        "print(matplotlib.get_backend())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "svg"

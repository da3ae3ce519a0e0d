"""Paper-style figures and a Markdown summary from a results folder.

Figures (PNG and SVG), one line per planner and one panel per density (or per buffer set,
when the experiment's ``report.split_by`` names a classifying planner such as
``brute_force``): success rate vs n, time vs n (log scale), additional actions (transfers
beyond one per disc) vs n, buffers used vs n.  With ``report.density_figure`` also the
paper's density figure: shares of monotone / non-monotone / failed instances per density.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from rearrange.bench.progress import success_mask
from rearrange.bench.store import ResultStore, StoreError, load_results

METRICS = {
    "success_rate": ("success rate (%)", False),
    "time": ("time (s), failed runs at the limit", True),
    "additional_actions": ("additional actions (transfers - n), solved runs", False),
    "buffers_used": ("buffers used, solved runs", False),
}


def prepare(df: pd.DataFrame, report: dict[str, Any]) -> pd.DataFrame:
    """Add the columns the figures need: ``ok`` (a success), ``panel`` (its panel's name)."""
    df = df.copy()
    success = set(report.get("success") or ["solved"])
    df["ok"] = success_mask(df, success)
    for col in (
        "time",
        "transfers",
        "additional_actions",
        "buffers_used",
        "time_limit",
        "graph_seconds",
        "nodes",
        "transfers_per_bound",
    ):
        if col not in df:  # stores written before the column existed
            df[col] = np.nan
        df[col] = pd.to_numeric(df[col], errors="coerce")
    df["n_objects"] = pd.to_numeric(df["n_objects"], errors="coerce")
    df["density"] = pd.to_numeric(df["density"], errors="coerce")
    # the time figure counts runs that failed at the limit, as the paper does
    df["time_at_limit"] = np.where(df["ok"], df["time"], df["time_limit"])
    df["time_at_limit"] = df["time_at_limit"].fillna(df["time"])
    split = report.get("split_by")
    if split:
        cls = df[(df["planner"] == split) & (df["status"] == "solved")]
        sets = cls.groupby("instance_id")["buffers_used"].min()
        df["set_buffers"] = df["instance_id"].map(sets)
        df = df[df["set_buffers"].notna()].copy()
        df["panel"] = df["set_buffers"].map(lambda k: f"{int(k)}-buffer set")
        df["panel_key"] = df["set_buffers"]
    else:
        df["panel"] = df["density"].map(lambda d: "all" if pd.isna(d) else f"density {d:g}")
        df["panel_key"] = df["density"].fillna(-1)
    return df


def cell_summary(df: pd.DataFrame, order: list[str] | None = None) -> pd.DataFrame:
    """Per planner, panel and n: runs, success, median time, mean transfers and buffers."""
    rows = []
    for (planner, key, panel, n), g in df.groupby(
        ["planner", "panel_key", "panel", "n_objects"], sort=True, dropna=False
    ):
        solved = g[g["status"] == "solved"]
        rows.append(
            {
                "planner": planner,
                "panel_key": key,
                "panel": panel,
                "n_objects": n,
                "runs": len(g),
                "success_rate": 100.0 * g["ok"].mean(),
                "time": g["time_at_limit"].median(),
                "max_time": g["time_at_limit"].max(),
                "median_success_time": g.loc[g["ok"], "time"].median(),
                "graph_time": g["graph_seconds"].median(),
                "nodes": g["nodes"].median(),
                "additional_actions": solved["additional_actions"].mean(),
                "transfers": solved["transfers"].mean(),
                "buffers_used": solved["buffers_used"].mean(),
                "transfers_per_bound": solved["transfers_per_bound"].mean(),
                "radius_min": g["radius_min"].min() if "radius_min" in g else None,
                "radius_max": g["radius_max"].max() if "radius_max" in g else None,
            }
        )
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    rank = {p: i for i, p in enumerate(dict.fromkeys([*(order or []), *df["planner"]]))}
    out["_o"] = out["planner"].map(rank)
    return out.sort_values(["panel_key", "_o", "n_objects"]).drop(columns="_o")


def write_report(results: str | Path, out_dir: str | Path) -> list[Path]:
    """Draw every figure and the Markdown summary of ``results`` into ``out_dir``."""
    df = load_results(results)
    if df.empty:
        raise StoreError(f"{results} holds no runs yet")
    config = ResultStore(results).config() or {}
    report = config.get("report") or {}
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    name = config.get("name") or str(df["experiment"].iloc[0])
    prepared = prepare(df, report)
    order = [p.get("label") or _label(p) for p in config.get("planners", [])]
    summary = cell_summary(prepared, order)
    if not summary.empty:
        planners = list(dict.fromkeys([*order, *df["planner"]]))
        colours = {p: matplotlib.colormaps["tab10"](i % 10) for i, p in enumerate(planners)}
        for metric, (label, log) in METRICS.items():
            if summary[metric].notna().any():
                files += _line_figure(summary, metric, label, log, colours, name, out)
    if report.get("density_figure"):
        files += _density_figure(df, name, out)
    md = out / "summary.md"
    md.write_text(markdown_summary(summary, name, df, report, order))
    files.append(md)
    return files


def _line_figure(
    summary: pd.DataFrame,
    metric: str,
    label: str,
    log: bool,
    colours: dict[str, Any],
    name: str,
    out: Path,
) -> list[Path]:
    panels = list(dict.fromkeys(summary.sort_values("panel_key")["panel"]))
    fig = Figure(figsize=(4.2 * len(panels) + 1.8, 3.6))  # no pyplot: the backend stays
    axes = fig.subplots(1, len(panels), squeeze=False, sharey=True)
    markers = "osD^vP*Xh<>"
    for ax, panel in zip(axes[0], panels, strict=True):
        sub = summary[summary["panel"] == panel]
        for i, (planner, g) in enumerate(sub.groupby("planner", sort=False)):
            g = g.sort_values("n_objects")
            if g[metric].notna().any():
                ax.plot(
                    g["n_objects"],
                    g[metric],
                    marker=markers[i % len(markers)],
                    color=colours.get(planner),
                    label=planner,
                    linewidth=2.2 - 0.2 * (i % 5),  # lines on top of each other stay visible
                    markersize=7 - (i % 3),
                    markerfacecolor="none" if i % 2 else colours.get(planner),
                    zorder=3 + len(colours) - i,
                )
        ax.set_title(panel)
        ax.set_xlabel("number of objects n")
        ax.grid(True, alpha=0.3)
        ns = sorted(sub["n_objects"].dropna().unique())
        if ns:
            ax.set_xticks(ns)
        if log:
            ax.set_yscale("log")
        if metric == "success_rate":
            ax.set_ylim(-5, 105)
    axes[0][0].set_ylabel(label)
    handles, labels = [], []
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    fig.suptitle(f"{name}: {metric.replace('_', ' ')}")
    fig.tight_layout()
    return _save(fig, out / metric)


def _density_figure(df: pd.DataFrame, name: str, out: Path) -> list[Path]:
    """Stacked shares: monotone (solved), non-monotone (infeasible), generation failed."""
    d = df.copy()
    d["density"] = pd.to_numeric(d["density"], errors="coerce")
    cats = {
        "monotone": d["status"] == "solved",
        "non-monotone": d["status"] == "infeasible",
        "generation failed": d["status"] == "generation_failed",
    }
    d["class"] = "undecided"
    for k, mask in cats.items():
        d.loc[mask, "class"] = k
    table = d.groupby(["density", "class"]).size().unstack(fill_value=0)
    order = ["monotone", "non-monotone", "generation failed", "undecided"]
    table = table.reindex(columns=[c for c in order if c in table.columns], fill_value=0)
    share = table.div(table.sum(axis=1), axis=0) * 100
    colours = {
        "monotone": "#fc860f",
        "non-monotone": "#1a821a",
        "generation failed": "#4682b4",
        "undecided": "#b0b0b0",
    }
    fig = Figure(figsize=(max(7.5, 2.5 + 0.42 * len(share)), 3.8))
    ax = fig.subplots()
    xs = np.arange(len(share))
    bottom = np.zeros(len(share))
    for col in share.columns:
        ax.bar(xs, share[col].to_numpy(), bottom=bottom, color=colours[col], label=col, width=0.8)
        bottom += share[col].to_numpy()
    ax.set_xticks(xs)
    many = len(xs) > 10
    ax.set_xticklabels(
        [f"{v:g}" for v in share.index],
        rotation=45 if many else 0,
        ha="right" if many else "center",
    )
    ax.set_xlabel("density")
    ax.set_ylabel("share of instances (%)")
    per = int(table.sum(axis=1).max())
    ax.set_title(f"{name}: {per} instances per density")
    ax.set_ylim(0, 100)
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    fig.tight_layout()
    share.round(1).to_csv(out / "density.csv")
    return [*_save(fig, out / "density"), out / "density.csv"]


def _save(fig: Any, stem: Path) -> list[Path]:
    paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    fig.savefig(paths[0], dpi=150, bbox_inches="tight")
    fig.savefig(paths[1], bbox_inches="tight")
    return paths


def markdown_summary(
    summary: pd.DataFrame,
    name: str,
    df: pd.DataFrame,
    report: dict[str, Any],
    order: list[str] | None = None,
) -> str:
    """Markdown: status counts per planner, then one line per planner and cell.

    Per cell: runs, success share, median and maximum time (failed runs at the limit),
    median region-graph build time, median nodes expanded, mean additional actions and
    buffers over solved runs, and the ratio of the median time to each ``report.reference``
    planner's median time in the same cell (same instances, same run).
    """
    success = ", ".join(report.get("success") or ["solved"])
    lines = [f"# {name}", "", f"{len(df)} runs; success = {success}.", ""]
    planners = list(dict.fromkeys([*(order or []), *df["planner"]]))
    counts = df.groupby(["planner", "status"]).size().unstack(fill_value=0)
    lines += ["| planner | " + " | ".join(counts.columns) + " |"]
    lines += ["|---|" + "---:|" * len(counts.columns)]
    for planner in planners:
        if planner in counts.index:
            vals = counts.loc[planner]
            lines.append(f"| {planner} | " + " | ".join(str(int(v)) for v in vals) + " |")
    refs = [r for r in report.get("reference") or [] if r in set(summary.get("planner", []))]
    head = (
        "| planner | panel | n | runs | success | median time (s) | max time (s) "
        "| median graph (s) | median nodes | mean additional actions | mean buffers "
        "| mean transfers / lower bound |"
    )
    head += "".join(f" time / {r} |" for r in refs)
    spread = _mixed_radii(summary)  # the radius spread column, only when discs differ
    head += " radii |" * spread
    lines += ["", head, "|---|---|" + "---:|" * (10 + len(refs) + spread)]
    ref_time = {(r.planner, r.panel, r.n_objects): r.time for r in summary.itertuples(index=False)}
    for r in summary.itertuples(index=False):
        line = (
            f"| {r.planner} | {r.panel} | {_i(r.n_objects)} | {r.runs} | {r.success_rate:.0f} % "
            f"| {_g(r.time)} | {_g(r.max_time)} | {_g(r.graph_time)} | {_n(r.nodes)} "
            f"| {_g(r.additional_actions, 2)} | {_g(r.buffers_used, 2)} "
            f"| {_g(r.transfers_per_bound, 3)} |"
        )
        for ref in refs:
            base = ref_time.get((ref, r.panel, r.n_objects))
            ratio = None if not base or pd.isna(base) or pd.isna(r.time) else r.time / base
            line += f" {_g(ratio)} |"
        if spread:
            line += f" {_g(r.radius_min)} to {_g(r.radius_max)} |"
        lines.append(line)
    return "\n".join(lines) + "\n"


def _mixed_radii(summary: pd.DataFrame) -> bool:
    """Whether some cell holds discs of different sizes (radius_min < radius_max)."""
    if "radius_min" not in summary or "radius_max" not in summary:
        return False
    lo = pd.to_numeric(summary["radius_min"], errors="coerce")
    hi = pd.to_numeric(summary["radius_max"], errors="coerce")
    return bool((lo < hi).any())


def _label(planner: dict[str, Any]) -> str:
    from rearrange.bench.config import PlannerSpec

    return PlannerSpec.model_validate(planner).key


def _g(v: Any, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.{digits}f}" if digits == 2 else f"{v:.3g}"


def _i(v: Any) -> str:
    return "-" if v is None or pd.isna(v) else str(int(v))


def _n(v: Any) -> str:
    return "-" if v is None or pd.isna(v) else f"{v:.0f}"

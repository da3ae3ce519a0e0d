"""Result columns from what a run produced: the instance it built and the solver's outcome."""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import re
from typing import Any

#: A message naming a memory exhaustion (``MemoryError``, numpy's ``_ArrayMemoryError``, ...).
_MEMORY_ERROR = re.compile(r"\w*MemoryError\b")


def instance_info(instance: Any, spec: dict[str, Any]) -> dict[str, Any]:
    """Columns describing the instance: content hash, size, radius (spread), density.

    ``radius`` is the common radius (``None`` when the discs differ in size); ``radius_min``
    and ``radius_max`` the spread; the density is ``sum(pi r_i^2) / area``.
    """
    text = json.dumps(instance.to_json_dict(), sort_keys=True, separators=(",", ":"))
    area = float(instance.workspace_polygon.area)
    radii = getattr(instance, "radii", None) or (instance.radius,) * instance.n
    if instance.radius is not None:  # the same number as before for equal discs
        density = instance.n * math.pi * instance.radius**2 / area if area > 0 else None
    else:
        density = math.pi * sum(r * r for r in radii) / area if area > 0 else None
    x0, y0, x1, y1 = instance.workspace_polygon.bounds
    info = {
        "instance_hash": hashlib.sha256(text.encode()).hexdigest()[:16],
        "n_objects": instance.n,
        "radius": instance.radius,
        "radius_min": min(radii),
        "radius_max": max(radii),
        "measured_density": None if density is None else round(density, 6),
        "instance_buffers": len(instance.buffers),
    }
    if spec["kind"] == "file":
        info.update(density=info["measured_density"], width=x1 - x0, height=y1 - y0)
    return info


def outcome_row(outcome: Any, n_objects: int) -> dict[str, Any]:
    """Turn a :class:`~rearrange.pipeline.SolveOutcome` into result columns.

    Statuses the pipeline folds into ``error`` are told apart here: a plan the exact checker
    rejected (the outcome carries the checker's report) is ``invalid``; a memory exhaustion
    the pipeline caught (its message names a ``MemoryError``) is ``out_of_memory``.
    """
    plan = getattr(outcome, "plan", None)
    result = getattr(outcome, "result", None)
    report = getattr(outcome, "report", None)
    stats: dict[str, Any] = {}
    if result is not None and getattr(result, "stats", None):
        stats.update(result.stats)
    if plan is not None and getattr(plan, "stats", None):
        stats.update(plan.stats)
    status = getattr(plan, "status", None) or getattr(result, "status", None) or "error"
    status = str(getattr(status, "value", status))
    row: dict[str, Any] = {"status": status}
    msg = str(getattr(result, "message", "") or "")
    if report is not None:
        row["checked"] = bool(getattr(report, "valid", False))
        rejected = status == "error" or (status == "solved" and not row["checked"])
        if rejected:
            row["checked"] = False
            row["status"] = "invalid"
            summary = getattr(report, "summary", None)
            row["message"] = summary() if callable(summary) else "the exact checker rejected it"
        if status == "solved" and row["checked"]:
            row["transfers"] = getattr(report, "transfers", None)
            row["buffers_used"] = getattr(report, "buffers_used", None)
    if row["status"] == "error" and _MEMORY_ERROR.search(msg):
        row["status"] = "out_of_memory"
    if msg and "message" not in row:
        row["message"] = msg.splitlines()[0][:300]
    for col, keys in _STAT_KEYS.items():
        if row.get(col) is None:
            for k in keys:
                if stats.get(k) is not None:
                    row[col] = _plain(stats[k])
                    break
    if row.get("transfers") is None and status == "solved" and plan is not None:
        moves = getattr(plan, "moves", None)
        if moves is not None:
            row["transfers"] = len(moves)
    if row.get("transfers") is not None and row["status"] == "solved":
        row["additional_actions"] = int(row["transfers"]) - n_objects
    extra = {k: _plain(v) for k, v in stats.items() if k not in _KNOWN_STATS and _scalar(v)}
    if extra:
        row["stats"] = json.dumps(extra, sort_keys=True, default=str)
    return row


_STAT_KEYS = {
    "time": ("time",),
    "graph_seconds": ("graph_seconds",),
    "planning_seconds": ("planning_seconds",),
    "path_seconds": ("path_seconds",),
    "nodes": ("nodes", "nodes_expanded"),
    "transfers": ("transfers",),
    "buffers_used": ("buffers_used", "buffers"),
    "faces": ("faces",),
    "lower_bound": ("lower_bound",),
    "transfers_per_bound": ("transfers_per_bound",),
}
_KNOWN_STATS = {k for keys in _STAT_KEYS.values() for k in keys} | {"seed", "params"}


def _scalar(v: Any) -> bool:
    return isinstance(v, str | int | float | bool) or v is None


def _plain(v: Any) -> Any:
    if hasattr(v, "item") and callable(v.item):  # numpy scalars
        with contextlib.suppress(Exception):
            return v.item()
    return v

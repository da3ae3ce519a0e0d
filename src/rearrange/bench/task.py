"""What one benchmark run is: a picklable :class:`Task` and the row columns known up front."""

from __future__ import annotations

import hashlib
import json
import platform
import socket
from dataclasses import dataclass, field
from typing import Any

#: The pipeline a run calls unless the sweep names another (``solver = "module:function"``).
DEFAULT_SOLVER = "rearrange.pipeline:solve_outcome"
#: Bytes of a run's printed output kept in its log (the rest is cut, with a line saying so).
DEFAULT_LOG_LIMIT_MIB = 10.0


@dataclass(frozen=True)
class Task:
    """Everything one run needs; picklable, so it travels to a process or a Ray worker."""

    experiment: str
    instance: dict[str, Any]
    planner: str
    label: str
    params: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    time_limit: float = 30.0
    grace: float = 2.0
    memory_limit: float | None = None
    n_buffers: int | None = None
    imports: tuple[str, ...] = ()
    solver: str = DEFAULT_SOLVER
    log_limit: float = DEFAULT_LOG_LIMIT_MIB

    @property
    def key(self) -> str:
        """Identifies the run within its experiment (what ``--resume`` skips)."""
        return f"{self.instance['id']}|{self.label}|{self.seed}"

    @property
    def slug(self) -> str:
        """A file-name-safe name for the run's log."""
        digest = hashlib.sha1(self.key.encode()).hexdigest()[:10]
        safe = "".join(c if c.isalnum() or c in "-._" else "_" for c in self.key)[:80]
        return f"{safe}-{digest}"


def base_row(task: Task) -> dict[str, Any]:
    """The columns known before the run (identity, parameters, provenance)."""
    from rearrange import __version__

    spec = task.instance
    return {
        "experiment": task.experiment,
        "run_key": task.key,
        "instance_id": spec["id"],
        "instance_source": spec.get("path", "generated"),
        "instance_seed": spec.get("seed"),
        "n_objects": spec.get("n_objects"),
        "density": spec.get("density"),
        "width": spec.get("width"),
        "height": spec.get("height"),
        "instance_buffers": spec.get("buffers"),
        "planner": task.label,
        "planner_name": task.planner,
        "planner_params": json.dumps(task.params, sort_keys=True),
        "n_buffers": task.n_buffers,
        "seed": task.seed,
        "time_limit": task.time_limit,
        "memory_limit": task.memory_limit,
        "host": socket.gethostname(),
        "version": __version__,
        "python": platform.python_version(),
    }

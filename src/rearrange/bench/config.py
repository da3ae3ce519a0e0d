"""The benchmark configuration: a TOML file naming the experiment, planners and instances.

A sweep is the cross product *instances x planners x seeds*.  The file is validated with
pydantic; every error becomes one line that names the field (``planners[1].params: ...``),
like the instance files.  See ``docs/README-bench.md`` for a complete example.

Examples
--------
>>> cfg = parse_config('''
... name = "demo"
... time_limit = 5
... [[planners]]
... name = "dfs_dp"
... [[instances]]
... objects = [5]
... density = [0.1]
... count = 2
... ''', check_planners=False)
>>> [t.instance_id for t in cfg.tasks()][:2]
['n5-d0.1-s0', 'n5-d0.1-s1']
"""

from __future__ import annotations

import hashlib
import importlib
import json
import tomllib
from collections.abc import Iterator, Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from rearrange.bench.instance_sets import (
    FileInstances,
    GeneratedInstances,
    count_specs,
    expand_files,
    iter_specs,
)
from rearrange.bench.task import DEFAULT_LOG_LIMIT_MIB, DEFAULT_SOLVER
from rearrange.instance import InstanceError, format_validation_error, load_instance

if TYPE_CHECKING:
    from rearrange.bench.task import Task

#: Statuses a run can end with (planner statuses plus the harness's own).
STATUSES = (
    "solved",
    "infeasible",
    "timeout",
    "error",
    "invalid",  # the planner said solved but the exact checker rejected the plan
    "killed",  # still running a grace period after its deadline: hard-killed
    "crashed",  # the process died (segfault, os._exit, uncaught signal)
    "out_of_memory",
    "generation_failed",
)

#: A success criterion beside the statuses: ``infeasible`` from a planner declared complete
#: (a proof, for ``dfs_dp`` that no monotone plan exists), not an incomplete one giving up.
PROVED_INFEASIBLE = "proved_infeasible"

PRESETS = ("paper-density", "paper-monotone", "paper-nonmonotone")


class ConfigError(ValueError):
    """A benchmark configuration is invalid; the message is one line naming the field."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PlannerSpec(_Strict):
    """One planner configuration: a registry name, its parameters and a label."""

    name: str = Field(min_length=1)
    label: str | None = None
    params: dict[str, Any] = Field(default_factory=dict)
    n_buffers: int | None = Field(default=None, ge=0)

    @property
    def key(self) -> str:
        """The label rows carry: ``label`` or the name (plus parameters when given)."""
        if self.label:
            return self.label
        if not self.params:
            return self.name
        inner = ",".join(f"{k}={_fmt(v)}" for k, v in sorted(self.params.items()))
        return f"{self.name}[{inner}]"


class ReportOptions(_Strict):
    """How ``rearrange report`` reads the results of this experiment."""

    success: list[str] = Field(default_factory=lambda: ["solved"])
    split_by: str | None = None  # planner label whose buffers_used splits instances into sets
    density_figure: bool = False  # stacked monotone / non-monotone / failed shares per density
    reference: list[str] = Field(default_factory=list)  # labels to report time ratios against

    @field_validator("success")
    @classmethod
    def _known_statuses(cls, v: list[str]) -> list[str]:
        for i, s in enumerate(v):
            if s not in (*STATUSES, PROVED_INFEASIBLE):
                known = ", ".join((*STATUSES, PROVED_INFEASIBLE))
                raise ValueError(f"success[{i}]: unknown status {s!r} (statuses: {known})")
        return v


class BenchConfig(_Strict):
    """A whole sweep."""

    name: str = Field(min_length=1)
    description: str = ""
    time_limit: float = Field(gt=0, allow_inf_nan=False)
    grace: float | None = Field(default=None, ge=0, allow_inf_nan=False)
    memory_limit: float | None = Field(default=None, gt=0, allow_inf_nan=False)
    log_limit: float = Field(default=DEFAULT_LOG_LIMIT_MIB, gt=0, allow_inf_nan=False)
    repetitions: int = Field(default=1, ge=1)
    seed: int = Field(default=0, ge=0)
    seeds: list[int] | None = None
    imports: list[str] = Field(default_factory=list)
    solver: str = DEFAULT_SOLVER
    planners: list[PlannerSpec] = Field(min_length=1)
    instances: list[GeneratedInstances | FileInstances] = Field(min_length=1)
    report: ReportOptions = Field(default_factory=ReportOptions)
    base_dir: str = Field(default=".", exclude=True)

    @field_validator("instances", mode="before")
    @classmethod
    def _pick_instances(cls, v: Any) -> Any:
        if not isinstance(v, list):
            return v
        out = []
        for i, item in enumerate(v):
            if isinstance(item, dict):
                if "files" in item and "objects" in item:
                    raise ValueError(
                        f"instances[{i}] has both 'files' and 'objects'; use two [[instances]]"
                    )
                if "files" in item:
                    out.append(_validate_at(FileInstances, item, f"instances[{i}]"))
                elif "objects" in item or "density" in item:
                    out.append(_validate_at(GeneratedInstances, item, f"instances[{i}]"))
                else:
                    raise ValueError(
                        f"instances[{i}] needs either 'files' or 'objects' and 'density'"
                    )
            else:
                out.append(item)
        return out

    @model_validator(mode="after")
    def _unique_labels(self) -> BenchConfig:
        seen: dict[str, int] = {}
        for i, p in enumerate(self.planners):
            if p.key in seen:
                raise ValueError(
                    f"planners[{i}] has the same label {p.key!r} as planners[{seen[p.key]}]; "
                    "give one of them a distinct 'label'"
                )
            seen[p.key] = i
        if self.seeds is not None and len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds must not repeat")
        if self.report.split_by is not None and self.report.split_by not in seen:
            raise ValueError(
                f"report.split_by names {self.report.split_by!r}, which is no planner label "
                f"(labels: {', '.join(seen)})"
            )
        for i, ref in enumerate(self.report.reference):
            if ref not in seen:
                raise ValueError(
                    f"report.reference[{i}] names {ref!r}, which is no planner label "
                    f"(labels: {', '.join(seen)})"
                )
        if ":" not in self.solver:
            raise ValueError(f"solver must be 'module:function', got {self.solver!r}")
        return self

    # ------------------------------------------------------------------ derived
    @property
    def grace_seconds(self) -> float:
        """Seconds after the deadline before a hard kill (default: max(2 s, 10 % of the limit))."""
        if self.grace is not None:
            return self.grace
        return max(2.0, 0.1 * self.time_limit)

    @property
    def run_seeds(self) -> Sequence[int]:
        """The seed of each repetition (a lazy range unless ``seeds`` lists them)."""
        if self.seeds is not None:
            return list(self.seeds)
        return range(self.seed, self.seed + self.repetitions)

    @property
    def n_seeds(self) -> int:
        """How many seeds each (instance, planner) runs with."""
        return len(self.seeds) if self.seeds is not None else self.repetitions

    def instance_specs(self) -> list[dict[str, Any]]:
        """Every instance of the sweep as a picklable spec (generated ones are not built here)."""
        return list(self.iter_instance_specs())

    def iter_instance_specs(self) -> Iterator[dict[str, Any]]:
        """:meth:`instance_specs` one at a time (a huge sweep is never held in memory)."""
        return iter_specs(self.instances, Path(self.base_dir))

    def count_instances(self) -> int:
        """How many instances :meth:`instance_specs` gives, counted without listing them."""
        return count_specs(self.instances, Path(self.base_dir))

    def count_runs(self) -> int:
        """How many runs the sweep has: instances x planners x seeds."""
        return self.count_instances() * len(self.planners) * self.n_seeds

    def tasks(self) -> list[Task]:
        """The sweep: one :class:`Task` per (instance, planner, seed), in a stable order."""
        return list(self.iter_tasks())

    def iter_tasks(self) -> Iterator[Task]:
        """:meth:`tasks` one at a time."""
        from rearrange.bench.task import Task

        seeds = self.run_seeds
        for spec in self.iter_instance_specs():
            for planner in self.planners:
                for seed in seeds:
                    yield (
                        Task(
                            experiment=self.name,
                            instance=spec,
                            planner=planner.name,
                            label=planner.key,
                            params=dict(planner.params),
                            n_buffers=planner.n_buffers,
                            seed=seed,
                            time_limit=self.time_limit,
                            grace=self.grace_seconds,
                            memory_limit=self.memory_limit,
                            log_limit=self.log_limit,
                            imports=tuple(self.imports),
                            solver=self.solver,
                        )
                    )

    def to_json_dict(self) -> dict[str, Any]:
        return self.model_dump(mode="json")

    def fingerprint(self) -> str:
        """A short hash of the configuration (stored with the results)."""
        text = json.dumps(self.to_json_dict(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


# ---------------------------------------------------------------------- loading
def parse_config(
    text: str, source: str = "config", base_dir: str | Path = ".", check_planners: bool = True
) -> BenchConfig:
    """Validate TOML text as a :class:`BenchConfig`; raise :class:`ConfigError` if bad.

    ``check_planners`` also checks that every planner is registered (after importing the
    config's ``imports``) and accepts its parameters, and that instance globs match files.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{source} is not valid TOML: {err}") from None
    data["base_dir"] = str(base_dir)
    try:
        cfg = BenchConfig.model_validate(data)
    except ValidationError as err:
        raise ConfigError(f"{source}: {_one_line(err)}") from None
    except ValueError as err:  # raised inside a before-validator of a nested block
        raise ConfigError(f"{source}: {err}") from None
    try:
        _check_files(cfg)
        if check_planners:
            check_planner_specs(cfg)
    except ConfigError as err:
        raise ConfigError(f"{source}: {err}") from None
    return cfg


class StoredConfig(BaseModel):
    """The parts of a stored ``config.json`` that resuming and reporting read."""

    model_config = ConfigDict(extra="allow", frozen=True)

    name: str | None = None
    report: ReportOptions = Field(default_factory=ReportOptions)
    planners: list[PlannerSpec] = Field(default_factory=list)


def validate_config(data: Any) -> StoredConfig:
    """Check a configuration read back from a results folder; :class:`ConfigError` if bad."""
    if not isinstance(data, dict):
        raise ConfigError("not a configuration (a JSON object is needed)")
    try:
        return StoredConfig.model_validate(data)
    except ValidationError as err:
        raise ConfigError(_one_line(err)) from None


def load_config(path: str | Path, check_planners: bool = True) -> BenchConfig:
    """Read and validate a benchmark TOML file (instance globs are relative to its folder)."""
    p = Path(path)
    text = read_config_text(p)
    return parse_config(text, str(p), base_dir=p.parent, check_planners=check_planners)


def read_config_text(path: str | Path) -> str:
    """A sweep file's text; :class:`ConfigError` if it cannot be read as UTF-8 text."""
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"cannot read {p}: not UTF-8 text (is it a binary file?)") from None
    except OSError as err:
        raise ConfigError(f"cannot read {p}: {err.strerror or err}") from None


def preset_text(name: str, quick: bool = False) -> str:
    """The TOML text of a shipped preset (``paper-density``, ``paper-monotone``, ...)."""
    if name not in PRESETS:
        raise ConfigError(f"unknown preset {name!r} (presets: {', '.join(PRESETS)})")
    fname = f"{name}-quick.toml" if quick else f"{name}.toml"
    return resources.files("rearrange.bench").joinpath("presets", fname).read_text("utf-8")


def load_preset(name: str, quick: bool = False, check_planners: bool = True) -> BenchConfig:
    """A shipped preset as a validated config."""
    source = f"preset {name}{' (quick)' if quick else ''}"
    return parse_config(preset_text(name, quick), source, check_planners=check_planners)


def check_planner_specs(cfg: BenchConfig) -> None:
    """Every planner is registered and accepts its parameters; else :class:`ConfigError`."""
    for i, module in enumerate(cfg.imports):
        try:
            importlib.import_module(module)
        except Exception as err:  # any import failure is a config problem
            raise ConfigError(f"imports[{i}]: cannot import {module!r}: {err}") from None
    from rearrange.planners import get_planner, planner_names

    known = planner_names()
    for i, spec in enumerate(cfg.planners):
        if spec.name not in known:
            raise ConfigError(
                f"planners[{i}].name: unknown planner {spec.name!r} "
                f"(registered: {', '.join(known) or 'none'})"
            )
        cls = get_planner(spec.name)
        try:
            cls(**spec.params)
        except (TypeError, ValueError) as err:
            raise ConfigError(f"planners[{i}].params: {err}") from None


# ---------------------------------------------------------------------- helpers
def _validate_at(model: type[BaseModel], data: Any, where: str) -> BaseModel:
    try:
        return model.model_validate(data)
    except ValidationError as err:
        raise ValueError(f"{where}.{_one_line(err)}") from None


def _one_line(err: ValidationError) -> str:
    first = err.errors()[0]
    if first["type"] == "union_tag_invalid" or not first["loc"]:
        return str(first["msg"]).removeprefix("Value error, ")
    msg = format_validation_error(err, expected_format="")
    return msg


def _check_files(cfg: BenchConfig) -> None:
    base = Path(cfg.base_dir)
    for i, block in enumerate(cfg.instances):
        if isinstance(block, FileInstances):
            for j, pattern in enumerate(block.files):
                if not expand_files([pattern], base):
                    raise ConfigError(
                        f"instances[{i}].files[{j}]: {pattern!r} matches no file "
                        f"(relative to {base.resolve()})"
                    )
            for path in expand_files(block.files, base):
                try:
                    load_instance(path)
                except InstanceError as err:
                    raise ConfigError(f"instances[{i}].files: {err}") from None


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)

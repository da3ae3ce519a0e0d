"""The planner interface, modelled on OMPL's concepts in plain Python.

A planner is given a :class:`~rearrange.problem.Problem` (an instance with its region graph),
a :class:`~rearrange.deadline.Deadline` it polls, and a private ``numpy.random.Generator``.
It returns a :class:`PlannerResult`: a status, the symbolic moves when solved (which disc goes
from which pose to which pose), and statistics.  Turning moves into polylines and checking
them exactly is done once, for every planner, by :func:`rearrange.pipeline.solve`.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from rearrange.instance import MixedRadiiError
from rearrange.problem import Move
from rearrange.search.options import (
    OptionError,
    build_options,
    is_validated,
    meanings,
    option,
    options,
)

if TYPE_CHECKING:
    from rearrange.deadline import Deadline
    from rearrange.instance import Instance
    from rearrange.problem import Problem


class Status(StrEnum):
    """How a planner run ended."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"  # the planner's search space is exhausted without a solution
    TIMEOUT = "timeout"
    ERROR = "error"


@dataclass
class PlannerResult:
    """What a planner returns: a status, the moves when solved (or best so far), statistics."""

    status: Status
    moves: list[Move] | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    message: str = ""
    #: The problem whose pose indices ``moves`` use, when the planner added poses of its own
    #: (buffers chosen during the search); ``None``: the problem the planner was given.
    problem: Problem | None = None


@dataclass(frozen=True)
class Capabilities:
    """What a planner promises."""

    monotone_only: bool
    complete: bool
    optimal: bool
    notes: str = ""
    #: Whether the planner handles discs of different sizes (format rearrangement-instance/2).
    mixed_radii: bool = False
    #: whether the planner uses candidate buffers sampled before the search (the pipeline
    #: samples none for planners that choose their buffers during the search)
    candidate_buffers: bool = True
    #: whether ``infeasible`` from this planner is a claim about the instance (``False``: it
    #: never says ``infeasible`` and keeps trying until the deadline)
    reports_infeasible: bool = True


def require_supported(instance: Instance, capabilities: Capabilities, planner: str) -> None:
    """Raise :class:`MixedRadiiError` if ``planner`` cannot take ``instance``'s discs.

    A planner without ``mixed_radii`` refuses an instance whose discs differ in size; an
    instance with equal ``radii`` is a uniform one and is accepted.
    """
    if instance.radius is None and not capabilities.mixed_radii:
        raise MixedRadiiError(
            f"planner {planner!r} does not support discs of different sizes yet (radii "
            f"{min(instance.radii):g} to {max(instance.radii):g}); give every disc one radius"
        )


@options
class NoOptions:
    """A planner without parameters of its own."""


@options
class CommonOptions:
    """Parameters every planner takes, whatever its own ``Options``."""

    max_memory_mib: int = option(
        4096, "resident memory (MiB) of the process at which the run ends (0: no cap)", ge=0
    )


#: A parameter a planner does not have, or a value of the wrong type or out of range.
PlannerOptionError = OptionError


class Planner(ABC):
    """Base class of every planner: declare ``name``, ``summary``, ``capabilities``, ``Options``.

    ``Options`` is a class declared with :func:`~rearrange.search.options.options` whose fields
    are the planner's parameters with their defaults, meanings and ranges; constructing the
    planner validates them (:class:`PlannerOptionError`, one line).  A plain dataclass is still
    accepted (its numbers must be >= 0, its booleans booleans).  Every planner also takes the
    :class:`CommonOptions` (``self.common``).
    """

    name: ClassVar[str]
    summary: ClassVar[str]
    capabilities: ClassVar[Capabilities]
    Options: ClassVar[type] = NoOptions

    def __init__(self, **params: Any) -> None:
        known = self.parameters()
        for key in params:
            if key not in known:
                names = ", ".join(sorted(known)) or "none"
                raise PlannerOptionError(
                    f"planner {self.name!r} has no parameter {key!r} (parameters: {names})"
                )
        common_names = {f.name for f in dataclasses.fields(CommonOptions)}
        common = {k: v for k, v in params.items() if k in common_names}
        own = {k: v for k, v in params.items() if k not in common_names}
        self.common: CommonOptions = build_options(CommonOptions, self.name, common)
        if is_validated(self.Options):
            self.options = build_options(self.Options, self.name, own)
        else:
            _check_plain(self.name, self.Options, own)
            self.options = self.Options(**own)

    @classmethod
    def parameters(cls) -> dict[str, Any]:
        """The planner's parameters and their defaults (its own, then the common ones)."""
        return dataclasses.asdict(cls.Options()) | dataclasses.asdict(CommonOptions())

    @classmethod
    def parameter_meanings(cls) -> dict[str, str]:
        """Each parameter's one-line meaning (empty for a plain dataclass's fields)."""
        return meanings(cls.Options) | meanings(CommonOptions)

    @abstractmethod
    def plan(self, problem: Problem, deadline: Deadline, rng: np.random.Generator) -> PlannerResult:
        """Solve ``problem`` before ``deadline``; never touch global random state."""


_REGISTRY: dict[str, type[Planner]] = {}


def register(cls: type[Planner]) -> type[Planner]:
    """Class decorator adding a planner to the registry under ``cls.name``."""
    if cls.name in _REGISTRY and _REGISTRY[cls.name] is not cls:
        raise ValueError(f"two planners are named {cls.name!r}")
    _REGISTRY[cls.name] = cls
    return cls


def registered_capabilities(name: str) -> Capabilities | None:
    """The capabilities of the planner registered as ``name`` (``None``: no such planner).

    For a planner that hands over to another one by name without importing it.
    """
    cls = _REGISTRY.get(name)
    return None if cls is None else cls.capabilities


def _check_plain(owner: str, cls: type, params: dict[str, Any]) -> None:
    """The checks of a plain-dataclass ``Options``: types of the defaults, numbers >= 0."""
    defaults = cls()
    for key, value in params.items():
        default = getattr(defaults, key)
        if isinstance(default, bool) and not isinstance(value, bool):
            raise PlannerOptionError(f"{owner}.{key} must be true or false, got {value!r}")
        if (
            isinstance(default, int | float)
            and not isinstance(default, bool)
            and (isinstance(value, bool) or not isinstance(value, int | float))
        ):
            raise PlannerOptionError(f"{owner}.{key} must be a number, got {value!r}")
        if type(default) is int and not isinstance(value, int):
            raise PlannerOptionError(f"{owner}.{key} must be an integer, got {value!r}")
        if isinstance(default, int | float) and not isinstance(default, bool) and value < 0:
            # every count, weight, share and time of our planners is non-negative
            raise PlannerOptionError(f"{owner}.{key} must be >= 0, got {value!r}")

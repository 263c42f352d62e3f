"""The planner protocol, option handling and the registry of planners by name.

A planner is told the :class:`~vulturenav.core.Task` once at :meth:`Planner.reset` and then
answers one :class:`~vulturenav.core.Observation` per step with a
:class:`~vulturenav.core.Command`. Its options are a pydantic model (``Options``), so a bad
``--set key=value`` is one clear line, not a traceback.
"""

from __future__ import annotations

import difflib
import types
from typing import Any, Callable, ClassVar, Literal, Mapping, Union, get_args, get_origin

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError

from vulturenav.core import Command, Observation, Task


class PlannerOptionError(ValueError):
    """A user asked for an unknown planner or gave it an unknown or ill-typed option."""


class PlannerOptions(BaseModel):
    """Base of every planner's options: frozen, strict about unknown keys, finite numbers only."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)


class Planner:
    """Base class of planners: ``reset(task, rng)`` then ``plan(observation) -> Command``."""

    name: ClassVar[str] = "planner"
    description: ClassVar[str] = ""
    Options: ClassVar[type[PlannerOptions]] = PlannerOptions

    def __init__(self, **options: Any) -> None:
        self.options = parse_options(self.name, self.Options, options)
        self.task: Task | None = None
        self.rng = np.random.default_rng(0)

    def reset(self, task: Task, rng: np.random.Generator | None = None) -> None:
        """Start a new episode: remember the task and take the episode's random generator."""
        self.task = task
        self.rng = rng if rng is not None else np.random.default_rng(task.seed)

    def plan(self, observation: Observation) -> Command:  # pragma: no cover - abstract
        """Choose the next command from the observation alone."""
        raise NotImplementedError

    def config(self) -> dict[str, Any]:
        """The planner's name and full option set (defaults included), JSON-ready."""
        return {"planner": self.name, **self.options.model_dump(mode="json")}


def parse_options(planner: str, model: type[PlannerOptions], options: Mapping[str, Any]) -> PlannerOptions:
    """Validate ``options`` against ``model``; raise PlannerOptionError with one line on error."""
    known = list(model.model_fields)
    for key in options:
        if key not in known:
            hint = difflib.get_close_matches(key, known, n=1)
            extra = f" (did you mean '{hint[0]}'?)" if hint else ""
            raise PlannerOptionError(
                f"planner '{planner}': unknown option '{key}'{extra}; known: {', '.join(known) or 'none'}"
            )
    for key, value in options.items():
        if isinstance(value, bool) and not _admits_bool(model.model_fields[key].annotation):
            raise PlannerOptionError(f"planner '{planner}': option '{key}': expected a number or a name, got the "
                                     f"boolean {value!r}")  # pydantic would read true/yes as 1
        if isinstance(value, (set, frozenset)):  # pydantic takes a set as a sequence, in hash order
            raise PlannerOptionError(f"planner '{planner}': option '{key}': expected a list, got a set (unordered)")
    try:
        return model(**options)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "options"
        raise PlannerOptionError(f"planner '{planner}': option '{where}': {err['msg']}") from None


def _admits_bool(annotation: Any) -> bool:
    """Whether an option's type annotation accepts a boolean as such (bool, Any, a union or literal of them)."""
    if annotation is bool or annotation is Any:
        return True
    origin = get_origin(annotation)
    if origin is Literal:
        return any(isinstance(a, bool) for a in get_args(annotation))
    if origin is Union or origin is types.UnionType:
        return any(_admits_bool(a) for a in get_args(annotation))
    return False


# Filled as planner modules are imported; the built-ins always are: importing this module first runs
# vulturenav/planners/__init__.py, which imports every built-in planner.
_REGISTRY: dict[str, Callable[..., Planner]] = {}
_DESCRIPTIONS: dict[str, str] = {}


def register(name: str, factory: Callable[..., Planner] | None = None, description: str | None = None):
    """Register a planner class or factory under ``name`` (a class takes it as its ``name``); a decorator."""

    def deco(obj: Callable[..., Planner]) -> Callable[..., Planner]:
        if isinstance(obj, type):
            declared = obj.__dict__.get("name", name)
            if declared != name:
                raise ValueError(f"{obj.__qualname__}.name is '{declared}' but it is registered as '{name}'")
            obj.name = name
        _REGISTRY[name] = obj
        doc = description or getattr(obj, "description", "") or (obj.__doc__ or "").strip().split("\n")[0]
        _DESCRIPTIONS[name] = doc
        return obj

    return deco(factory) if factory is not None else deco


def available() -> list[tuple[str, str]]:
    """The registered planners as (name, one-line description), sorted by name."""
    return sorted(_DESCRIPTIONS.items())


def make_planner(name: str, options: Mapping[str, Any] | None = None) -> Planner:
    """Build the planner registered as ``name`` with ``options``; PlannerOptionError if unknown."""
    if not isinstance(name, str):
        raise PlannerOptionError(f"the planner's name must be a string (got {type(name).__name__})")
    if name not in _REGISTRY:
        hint = difflib.get_close_matches(name, list(_REGISTRY), n=1)
        extra = f" (did you mean '{hint[0]}'?)" if hint else ""
        raise PlannerOptionError(f"unknown planner '{name}'{extra}; known: {', '.join(sorted(_REGISTRY))}")
    if options is not None and not (isinstance(options, Mapping) and all(isinstance(k, str) for k in options)):
        what = "a mapping with a key that is not a string" if isinstance(options, Mapping) else type(options).__name__
        raise PlannerOptionError(f"planner '{name}': options must be a mapping of option names to values (got {what})")
    return _REGISTRY[name](**dict(options or {}))



WARM_UP_SCENARIO = {  # a wall beside the path, a crossing disc, the bounds a step away: every kernel runs
    "name": "warm-up", "world": {"bounds": [-1, -1, 6, 4], "dt": 0.5, "max_steps": 12},
    "robot": {"start": [0, 0], "radius": 0.5, "speed": 1.0},
    "sensor": {"range": 3.0, "fov_deg": 360, "beams": 36},
    "target": {"position": [5, 3], "tolerance": 0.5},
    "obstacles": [{"type": "wall", "from": [2, -1], "to": [2, 1.5], "thickness": 0.2},
                  {"type": "circle", "center": [4, 0], "radius": 0.3,
                   "motion": {"type": "linear", "velocity": [0.0, 0.6], "bounce": True}}],
}
_WARMED: set[type] = set()


def warm_up_once(cls: type[Planner]) -> None:
    """Run one tiny episode of ``cls`` per process, so its numba kernels compile (or load) outside a timed plan()."""
    if cls in _WARMED:
        return
    _WARMED.add(cls)
    from vulturenav.scenario import Scenario
    from vulturenav.sim import simulate

    simulate(Scenario.model_validate(WARM_UP_SCENARIO), cls(), seed=0, record_infos=False)

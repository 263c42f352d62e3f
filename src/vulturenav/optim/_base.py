"""The ``minimize`` front door, the method registry and helpers shared by the methods.

Every method is a function of whole populations: ``fun`` receives an ``(n, d)`` array and returns
``n`` values.  ``minimize`` validates its arguments once (cheaply: the planner calls it every control
step) and hands the method plain arrays and a ``numpy.random.Generator``.
"""

from __future__ import annotations

import functools
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from .result import OptimizeResult

__all__ = [
    "MethodSpec",
    "evaluate",
    "initial_population",
    "method_options",
    "methods",
    "minimize",
    "nan_error",
    "register_method",
    "scalar_objective",
]

_Generator = np.random.Generator
_default_rng = np.random.default_rng
_asarray = np.asarray
_float = np.float64
_REAL_KINDS = "biuf"  # numpy dtype kinds of real numbers: bool, int, unsigned, float


@dataclass(frozen=True)
class MethodSpec:
    """A registered method: its solver function, option defaults and citation."""

    name: str
    func: Callable[..., OptimizeResult]
    options: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""
    citation: str = ""


_REGISTRY: dict[str, MethodSpec] = {}
# name -> (its MethodSpec, the spec's options as a plain dict): ``**`` of a mappingproxy costs 3x as much (0.9 us)
_DEFAULTS: dict[str, tuple[MethodSpec, dict]] = {}


def register_method(name: str, func: Callable | None = None, *, options: Mapping[str, Any] | None = None,
                    description: str = "", citation: str = "", overwrite: bool = False):
    """Register a solver under ``name`` (usable as a decorator); see docs/optimizers.md for its signature."""
    if not isinstance(name, str) or not name:
        raise ValueError("method name must be a non-empty string")

    def _register(f: Callable) -> Callable:
        if not callable(f):
            raise ValueError(f"method {name!r}: solver must be callable")  # noqa: TRY004 (user error)
        if name in _REGISTRY and not overwrite:
            raise ValueError(f"method {name!r} is already registered (pass overwrite=True to replace it)")
        spec = _REGISTRY[name] = MethodSpec(name, f, MappingProxyType(dict(options or {})), description, citation)
        _DEFAULTS[name] = (spec, dict(spec.options))
        return f

    return _register if func is None else _register(func)


def methods() -> list[str]:
    """Sorted names of the registered methods."""
    return sorted(_REGISTRY)


def method_options(name: str) -> dict[str, Any]:
    """The options of method ``name`` with their default values."""
    return dict(_spec(name).options)


def _spec(name) -> MethodSpec:
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown method {name!r}; registered methods: {', '.join(methods())}") from None


def scalar_objective(f: Callable[[np.ndarray], float]) -> Callable[[np.ndarray], np.ndarray]:
    """Wrap ``f(x) -> float`` of one ``(d,)`` point into the batched form ``(n, d) -> (n,)``."""

    @functools.wraps(f)
    def batched(X: np.ndarray) -> np.ndarray:
        return np.fromiter((f(x) for x in X), dtype=float, count=len(X))

    return batched


_BOUNDS_CACHE: dict = {}


def _bounds(bounds) -> tuple[np.ndarray, np.ndarray]:
    """Validated (lb, ub), read-only; hashable bounds (tuples of numbers) are cached."""
    if bounds.__class__ is not np.ndarray:
        try:
            key = tuple(bounds)
            hit = _BOUNDS_CACHE.get(key)
        except TypeError:                                   # lists inside: not hashable
            key = hit = None
        if hit is not None:
            return hit
        out = _parse_bounds(bounds)
        if key is not None:
            if len(_BOUNDS_CACHE) >= 128:
                _BOUNDS_CACHE.clear()
            _BOUNDS_CACHE[key] = out
        return out
    return _parse_bounds(bounds)


def _parse_bounds(bounds) -> tuple[np.ndarray, np.ndarray]:
    try:
        b = _asarray(bounds, dtype=_float)
    except (TypeError, ValueError):
        raise ValueError("bounds must be a sequence of (lo, hi) pairs of numbers") from None
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] == 0:
        raise ValueError(f"bounds must be a sequence of (lo, hi) pairs, shape (d, 2); got shape {b.shape}"
                         + (" (for one variable write [(lo, hi)])" if b.shape == (2,) else ""))
    lb = b[:, 0].copy()
    ub = b[:, 1].copy()
    span = ub - lb
    if not (span.min() > 0.0 and span.max() < np.inf):
        bad = np.flatnonzero(~((span > 0.0) & (span < np.inf)))[0]
        raise ValueError(f"bounds[{bad}] = ({lb[bad]}, {ub[bad]}): need finite lo < hi")
    lb.flags.writeable = False
    ub.flags.writeable = False
    return lb, ub


def _x0(x0, lb, ub, pop_size) -> np.ndarray:
    d = lb.shape[0]
    try:
        x = _asarray(x0, dtype=_float)
    except (TypeError, ValueError):
        raise ValueError("x0 must be an array of numbers of shape (d,) or (m, d)") from None
    if x.ndim <= 1 and d == 1:                 # one variable: a scalar or m values are m points
        x = x.reshape(-1, 1)
    elif x.ndim == 1:
        x = x.reshape(1, -1)
    if x.ndim != 2 or x.shape[1] != d:
        raise ValueError(f"x0 must have shape ({d},) or (m, {d}); got shape {np.shape(x0)}")
    if x.shape[0] > pop_size:
        raise ValueError(f"x0 has {x.shape[0]} points but pop_size is {pop_size}")
    if not np.isfinite(x).all():
        raise ValueError("x0 contains NaN or infinite values")
    return np.minimum(np.maximum(x, lb), ub)


MAX_POPULATION_VALUES = 10 ** 8  # pop_size x dimensions: one (n, d) float array is then 800 MB
MAX_ITERATIONS = 10 ** 7  # the history holds one value per iteration


def minimize(fun: Callable[[np.ndarray], np.ndarray], bounds, method: str = "avoa", *,
             pop_size: int = 30, iterations: int = 500, seed=None, x0=None, record: bool = False,
             **options) -> OptimizeResult:
    """Minimise the batched objective ``fun`` over the box ``bounds`` with a registered method."""
    spec = _REGISTRY.get(method) if method.__class__ is str else None
    if spec is None:
        spec = _spec(method)
    if options:
        unknown = options.keys() - spec.options.keys()
        if unknown:
            known = ", ".join(sorted(spec.options)) or "none"
            raise ValueError(f"unknown option(s) {', '.join(sorted(unknown))} for method {spec.name!r}; "
                             f"its options: {known}")
        opts = {**spec.options, **options}
    else:
        plain = _DEFAULTS.get(spec.name)
        opts = plain[1] if plain is not None and plain[0] is spec else spec.options
    if not callable(fun):
        raise ValueError("fun must be callable: (n, d) array -> (n,) values")  # noqa: TRY004
    lb, ub = _bounds(bounds)
    try:
        n = operator.index(pop_size)
        T = operator.index(iterations)
    except TypeError:
        raise ValueError(f"pop_size and iterations must be integers; got {pop_size!r}, {iterations!r}") from None
    if n < 2:
        raise ValueError(f"pop_size must be >= 2; got {n}")
    if T < 1:
        raise ValueError(f"iterations must be >= 1; got {T}")
    if n * lb.shape[0] > MAX_POPULATION_VALUES or T > MAX_ITERATIONS:  # before allocating: no swapping machine
        raise ValueError(f"pop_size x dimensions must be at most {MAX_POPULATION_VALUES:,} and iterations at most "
                         f"{MAX_ITERATIONS:,}; got {n:,} x {lb.shape[0]:,} and {T:,}")
    if seed.__class__ is not _Generator:
        if isinstance(seed, _Generator):
            rng = seed
        else:
            try:
                rng = _default_rng(seed)
            except (TypeError, ValueError) as e:
                raise ValueError(f"seed must be an int, a numpy Generator or None ({e})") from None
    else:
        rng = seed
    if x0 is not None:
        x0 = _x0(x0, lb, ub, n)
    return spec.func(fun, lb, ub, n, T, rng, x0, record, **opts)


# ---------------------------------------------------------------------------------------------------
# helpers for the methods


def initial_population(rng: np.random.Generator, lb: np.ndarray, ub: np.ndarray, n: int,
                       x0: np.ndarray | None) -> np.ndarray:
    """Uniform random ``(n, d)`` population in the box, its first rows replaced by ``x0``."""
    X = rng.random((n, lb.shape[0]))
    X *= ub - lb
    X += lb
    if x0 is not None:
        X[: x0.shape[0]] = x0
    return X


def evaluate(fun: Callable, X: np.ndarray, v=None) -> np.ndarray:
    """``fun(X)`` (or its already computed value ``v``) as a float ``(n,)`` array; ValueError on a bad shape."""
    if v is None:
        v = fun(X)
    if v.__class__ is not np.ndarray or v.dtype != _float:
        try:
            v = _asarray(v)
        except (TypeError, ValueError):
            raise ValueError("fun must return n numbers for an (n, d) input") from None
        if v.dtype.kind not in _REAL_KINDS:  # complex (its imaginary part would be dropped), objects, strings
            raise ValueError(f"fun must return real numbers (floats or integers); got {v.dtype} values")
        v = v.astype(_float)
    if v.shape != (X.shape[0],):
        if v.size == X.shape[0]:
            v = v.reshape(X.shape[0])
        else:
            raise ValueError(f"fun returned shape {v.shape} for input shape {X.shape}; expected ({X.shape[0]},)")
    return v


def evaluate_checked(fun: Callable, X: np.ndarray) -> np.ndarray:
    """``evaluate(fun, X)``, raising ValueError when a value is NaN."""
    v = evaluate(fun, X)
    k = v.argmin()  # argmin stops at the first NaN: a cheap test for any NaN
    if v[k] != v[k]:  # noqa: PLR0124
        raise nan_error(v, X)
    return v


class Trace:
    """The positions and values of every iteration, kept only when ``record`` (for the inspector)."""

    def __init__(self, record: bool):
        self.positions = [] if record else None
        self.values = [] if record else None

    def add(self, X: np.ndarray, v: np.ndarray) -> None:
        """Keep copies of one iteration's population and values."""
        if self.positions is not None:
            self.positions.append(X.copy())
            self.values.append(v.copy())


def nan_error(v: np.ndarray, X: np.ndarray) -> ValueError:
    """The ValueError raised when ``fun`` returned NaN (names the first offending point)."""
    i = int(np.flatnonzero(np.isnan(v))[0])
    return ValueError(f"fun returned NaN at point {np.array2string(X[i], precision=6, threshold=6)}")

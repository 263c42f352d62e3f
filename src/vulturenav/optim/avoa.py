"""African Vultures Optimization Algorithm (AVOA), as its authors' MATLAB code runs it, compiled with numba.

Abdollahzadeh, B., Gharehchopogh, F. S., Mirjalili, S. (2021). African vultures optimization algorithm:
a new nature-inspired metaheuristic algorithm for global optimization problems. Computers & Industrial
Engineering 158: 107408. https://doi.org/10.1016/j.cie.2021.107408
Reference code: github.com/Benyamin-abdollahzadeh/African-vultures-optimization-algorithm (after the
July/August 2021 fixes).  Equation numbers in comments are those of the seed paper (Abed, Lutfy &
Al-Doori 2022, Eqs. 7-22), which restates the algorithm; docs/avoa.md lists where text and code differ.

Every random number AVOA draws is independent of the positions, so all of them (F, the guide
choice, the branch choices, the scalar rands, the Levy steps) are drawn by the numpy Generator for
a block of iterations at once and folded into per-vulture coefficients (avoa_kernels.fold); each
iteration then evaluates ``fun`` (any Python callable of a population) and moves every vulture in
one compiled call (avoa_kernels.step).  A readable per-vulture version of the moves is the oracle
of tests/test_optim_avoa.py.
"""

from __future__ import annotations

import functools
import inspect
import math
from typing import NamedTuple

import numpy as np

from . import avoa_kernels as kernels
from ._base import evaluate, initial_population, nan_error, register_method
from .result import OptimizeResult

__all__ = ["avoa", "levy_sigma"]

_INF = math.inf


@functools.lru_cache(maxsize=16)
def levy_sigma(beta: float = 1.5) -> float:
    """Mantegna's sigma for a Levy-stable step of index ``beta`` (0.6966 for beta = 1.5)."""
    return (math.gamma(1 + beta) * math.sin(math.pi * beta / 2)
            / (math.gamma((1 + beta) / 2) * beta * 2 ** ((beta - 1) / 2))) ** (1 / beta)   # Eq. 22


_SCHEDULES: dict = {}


def _schedule(t0, t1, T, gamma):
    """Per-iteration constants for t0 <= t < t1 (cached; a Schedule as a plain tuple): 4h, 2h, 2(1 - t/T), 1 - t/T
    with h = sin^g + cos - 1."""
    key = (t0, t1, T, gamma)
    out = _SCHEDULES.get(key)
    if out is None:
        frac = np.arange(t0, t1, dtype=float) / T                     # current_iter / max_iter
        h = np.pi / 2 * frac
        trig = (np.sin(h) ** gamma + np.cos(h) - 1.0).reshape(-1, 1, 1)
        om = (1.0 - frac).reshape(-1, 1, 1)
        out = tuple(kernels.Schedule(4.0 * trig, 2.0 * trig, 2.0 * om, om))  # a plain tuple: kernels.codes
        if len(_SCHEDULES) > 256:
            _SCHEDULES.clear()
        _SCHEDULES[key] = out
    return out


def levy_steps(rng, m, d, levy_beta):
    """``m`` Levy steps of dimension ``d`` by Mantegna's method (Eq. 22, without a 0.01 factor), as the pair
    (numerator, denominator): the step is numerator / denominator · sigma (avoa_kernels.fold divides)."""
    z = rng.standard_normal((2, m, d))
    if levy_beta == 1.5:
        w = z[1]
        return z[0], np.cbrt(w * w)  # numpy's cbrt: not the C library's to the last bit
    return z[0], np.abs(z[1]) ** (1.0 / levy_beta)


class _Setup(NamedTuple):
    """What avoa() derives from its arguments alone (cached: the planner solves the same shape every step)."""

    thresholds: np.ndarray  # (p1, p3, p2) of Eq. 9, by |F| region
    p_best1: float  # roulette wheel over [alpha, beta]
    sigma: float  # Mantegna's sigma (Eq. 22)
    guides0: np.ndarray  # (3, d): the code's origin, clipped into the box (read-only)
    box: kernels.Box
    block: int  # iterations whose randomness is drawn at once
    values0: np.ndarray  # (3,) inf (read-only)
    no_steps: np.ndarray  # (0, d): no Levy step (empty: never written)


_SETUPS: dict = {}


def _setup(lb, ub, n, T, p1, p2, p3, alpha, beta, levy_beta, variant) -> _Setup:
    """avoa()'s option checks and constants (cached by value)."""
    try:
        key = (lb.tobytes(), ub.tobytes(), n, T, p1, p2, p3, alpha, beta, levy_beta, variant)
        hit = _SETUPS.get(key)
    except TypeError:  # an unhashable option value: checked below, never cached
        key = hit = None
    if hit is not None:
        return hit
    if variant not in ("authors", "mealpy"):
        raise ValueError(f"avoa: variant must be 'authors' or 'mealpy'; got {variant!r}")
    if not (alpha >= 0 and beta >= 0 and alpha + beta > 0):
        raise ValueError("avoa: alpha and beta must be >= 0 with alpha + beta > 0")
    d = lb.shape[0]
    guides0 = np.empty((3, d))                                         # guide 1, guide 2, best ever (mealpy)
    guides0[:] = np.minimum(np.maximum(np.zeros(d), lb), ub)           # the code's origin, clipped into the box
    values0 = np.full(3, _INF)
    thresholds = np.array([p1, p3, p2])
    no_steps = np.empty((0, d))  # writable, like the drawn steps: numba would compile a read-only one apart
    for a in (guides0, values0, thresholds):
        a.flags.writeable = False
    out = _Setup(thresholds, alpha / (alpha + beta), levy_sigma(levy_beta), guides0, kernels.Box(lb, ub),
                 max(1, min(T, 65536 // (n * d))), values0, no_steps)
    if key is not None:
        if len(_SETUPS) >= 64:
            _SETUPS.clear()
        _SETUPS[key] = out
    return out


def _draw_block(rng, t0, t1, T, n, d, gamma, levy_beta, setup, U=None, plain=False) -> kernels.Draws:
    """Draw the randomness of iterations t0 <= t < t1 (Eqs. 8-9, 22), to be folded by kernels.folded.

    ``U`` may pass the block's uniforms (6, nb, n, 1), already drawn in this order; ``plain``: the Draws' fields
    as a plain tuple (for a fused objective's compiled call, which takes its records so).
    """
    nb = t1 - t0
    if U is None:
        U = rng.random((6, nb, n, 1))
    F = np.empty((nb, n))
    code = np.empty((nb, n), dtype=np.int8)
    count = kernels.codes(U, _schedule(t0, t1, T, gamma), setup.thresholds, F, code)   # Eqs. 8-9
    num, den = levy_steps(rng, count, d, levy_beta) if count else (setup.no_steps, setup.no_steps)   # Eq. 22
    if plain:
        return U, F, code, num, den, setup.sigma, np.arctan2(U[4], U[3])
    return kernels.Draws(U, F, code, num, den, setup.sigma, np.arctan2(U[4], U[3]))


def avoa(fun, lb, ub, n, T, rng, x0, record, *, p1=0.6, p2=0.4, p3=0.6, alpha=0.8, beta=0.2,
         gamma=2.5, levy_beta=1.5, variant="authors"):
    """AVOA solver (see module docstring); called through ``minimize(..., method="avoa")``."""
    setup = _setup(lb, ub, n, T, p1, p2, p3, alpha, beta, levy_beta, variant)
    d = lb.shape[0]
    # a compiled objective may run every iteration itself (the planner's Eq. 5 does)
    fused = None if record else getattr(fun, "avoa_fused", None)
    U = None
    unit = fused is not None and setup.block >= T and x0 is None
    if unit:
        # the initial population's uniforms and the whole run's in one draw: the same stream as two draws; the
        # fused objective maps the population's uniforms into the box itself (initial_population's arithmetic)
        R = rng.random(n * d + 6 * T * n)
        X = R[:n * d].reshape(n, d)
        U = R[n * d:].reshape(6, T, n, 1)
    else:
        X = initial_population(rng, lb, ub, n, x0)
    guides = setup.guides0.copy()
    values = setup.values0.copy()
    box = setup.box
    history = np.empty(T)
    best = 2 if variant == "mealpy" else 0
    if fused is not None and setup.block >= T:                         # the whole run in one compiled call
        # the records as plain tuples (the fused call takes them so); guides is this call's own: x is a view of it
        bad, X_bad, v_bad = fused(X, (guides, values, variant == "mealpy"),
                                  _draw_block(rng, 0, T, T, n, d, gamma, levy_beta, setup, U, True), box,
                                  setup.p_best1, history, unit)
        if bad >= 0:
            raise nan_error(v_bad, X_bad)
        return OptimizeResult(guides[best], float(values[best]), n * T, T, history, "avoa")
    archive = kernels.Archive(guides, values, variant == "mealpy")
    pop_hist = [] if record else None
    val_hist = [] if record else None
    block = setup.block
    shape = (n,)
    t0 = t1 = 0
    last = T - 1
    for t in range(T):
        if t == t1:                                                    # draw and fold the randomness of a block
            t0, t1 = t, min(T, t + block)
            draws = _draw_block(rng, t0, t1, T, n, d, gamma, levy_beta, setup)
            if fused is not None and t1 == T:                          # the rest of the run in one compiled call
                bad, X_bad, v_bad = fused(X, archive, draws, box, setup.p_best1, history[t0:])
                if bad >= 0:
                    raise nan_error(v_bad, X_bad)
                break
            folded = kernels.folded(draws, box, setup.p_best1)
        v = fun(X)
        if not isinstance(v, np.ndarray) or v.dtype != np.float64 or v.shape != shape:
            v = evaluate(fun, X, v)
        if record:
            pop_hist.append(X.copy())
            val_hist.append(v.copy())
        move = t != last                                               # the last move is never evaluated
        Y = np.empty((n, d)) if move else X
        if not kernels.step(X, v, archive, folded, t - t0, box, move, Y):
            raise nan_error(v, X)
        history[t] = archive.values[0]
        X = Y
    return OptimizeResult(guides[best].copy(), float(archive.values[best]), n * T, T, history, "avoa", pop_hist,
                          val_hist)


def _options() -> dict:
    """avoa()'s keyword options and their defaults (the signature is the one source)."""
    sig = inspect.signature(avoa)
    return {k: p.default for k, p in sig.parameters.items() if p.kind is inspect.Parameter.KEYWORD_ONLY}


register_method(
    "avoa", avoa,
    options=_options(),
    description="African Vultures Optimization Algorithm, as the authors' MATLAB code runs it",
    citation="Abdollahzadeh, Gharehchopogh & Mirjalili 2021, Computers & Industrial Engineering 158:107408",
)

"""AVOA's per-iteration arithmetic compiled with numba (the optional ``fast`` extra).

The same run as :mod:`vulturenav.optim.avoa`'s numpy loop, operation for operation: the random
numbers are drawn by the same numpy Generator in the same order, the coefficients are folded with
the same formulas, and each vulture's move repeats the numpy loop's sequence of IEEE operations, so
the two engines give identical results wherever numpy's and the C library's ``cos``/``hypot``/
``atan2`` agree (tests/test_engines.py checks it).  What changes is the cost: one
compiled call per iteration replaces about thirty numpy calls, which at the planner's size (10
vultures, one variable) is most of the time of a solve.

Without numba this module still imports; ``AVAILABLE`` is then False and avoa() uses numpy.  numba
itself (about 0.3 s to import) is loaded on the first compiled run, not with vulturenav.optim.
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np

from .result import OptimizeResult

__all__ = ["AVAILABLE", "run"]

AVAILABLE = importlib.util.find_spec("numba") is not None   # optional: pip install "vulturenav[fast]"

_HELPERS = None


def _helpers():
    """The kernels and the numpy engine's shared helpers, imported on first use (numba loads here)."""
    global _HELPERS
    from . import _avoa_kernels, avoa
    from ._base import evaluate, initial_population, nan_error
    _HELPERS = (_avoa_kernels, avoa, evaluate, initial_population, nan_error)
    return _HELPERS


def run(fun, lb, ub, n, T, rng, x0, record, *, thresholds, p_best1, gamma, levy_beta, sigma):
    """The authors' AVOA, numba engine; same arguments and result as avoa.avoa for variant 'authors'."""
    kernels, shared, evaluate, initial_population, nan_error = _HELPERS or _helpers()
    step_kernel = kernels.step
    d = lb.shape[0]
    X = initial_population(rng, lb, ub, n, x0)
    Bv = np.empty((2, d))
    Bv[:] = shared._constants(lb, ub, n)[4]            # the code's origin, clipped into the box
    state = np.array([math.inf, math.inf])             # the two guides' values
    tiny = shared._TINY
    history = np.empty(T)
    pop_hist = [] if record else None
    val_hist = [] if record else None
    block = max(1, min(T, 65536 // (n * d)))
    ndarray, float64, shape = np.ndarray, np.float64, (n,)
    t0 = t1 = 0
    last = T - 1
    # a compiled objective may run every iteration itself (the planner's cost does: _cost_kernel.py)
    fused = None if record else getattr(fun, "_avoa_fused", None)
    for t in range(T):
        if t == t1:                                    # draw and fold the randomness of a block
            t0, t1 = t, min(T, t + block)
            nb = t1 - t0
            trig4, trig2, om2, om = shared._schedule(t0, t1, T, gamma)
            U = rng.random((6, nb, n, 1))
            F = np.empty((nb, n))
            code = np.empty((nb, n), dtype=np.int8)
            count = kernels.codes(U, trig4, trig2, om2, om, thresholds, F, code)
            step = shared.levy_steps(rng, count, d, levy_beta, sigma) if count else np.empty((0, d))
            CO = np.empty((6, nb, n))
            G = np.empty((nb, n, d))
            DL = np.empty((nb, n, d))
            bits = np.empty(nb, dtype=np.int64)
            r1, r2 = U[3], U[4]
            kernels.fold(U, F, code, step, np.hypot(r1, r2), np.arctan2(r2, r1), lb, ub, p_best1,
                         shared._TABLES, CO, G, DL, bits)
            if fused is not None and t1 == T:           # the whole run in one compiled call
                bad, pops, values = fused(X, Bv, state, code, CO, G, DL, bits, lb, ub, tiny, history)
                if bad >= 0:
                    raise nan_error(values[bad], pops[bad])
                break
        v = fun(X)
        if v.__class__ is not ndarray or v.dtype != float64 or v.shape != shape:
            v = evaluate(fun, X, v)
        if record:
            pop_hist.append(X.copy())
            val_hist.append(v.copy())
        move = t != last                               # the last move is never evaluated
        Y = np.empty((n, d)) if move else X
        if not step_kernel(X, v, Bv, state, t - t0, code, CO, G, DL, bits, lb, ub, tiny, move, Y):
            raise nan_error(v, X)
        history[t] = state[0]
        X = Y
    return OptimizeResult(Bv[0].copy(), float(state[0]), n * T, T, history, "avoa", pop_hist, val_hist)

"""African Vultures Optimization Algorithm (AVOA), as its authors' MATLAB code runs it.

Abdollahzadeh, B., Gharehchopogh, F. S., Mirjalili, S. (2021). African vultures optimization algorithm:
a new nature-inspired metaheuristic algorithm for global optimization problems. Computers & Industrial
Engineering 158: 107408. https://doi.org/10.1016/j.cie.2021.107408
Reference code: github.com/Benyamin-abdollahzadeh/African-vultures-optimization-algorithm (after the
July/August 2021 fixes).  Equation numbers in comments are those of the seed paper (Abed, Lutfy &
Al-Doori 2022, Eqs. 7-22), which restates the algorithm; docs/avoa.md lists where text and code differ.

Speed: every random number AVOA draws is independent of the positions, so all of them (F, the guide
choice, the branch choices, the scalar rands, the Levy steps) are drawn and folded into per-vulture
coefficients for a block of iterations at once.  The loop over iterations then only does the
position-dependent arithmetic, on the whole population, once per branch family:

    new X = alpha*R + beta*X + G*|c*R - X| + delta + kappa*R*X*cos(X - phi)   (E1, E2, P2b, P3a, P3b)
    new X = (A + B)/2                                                          (P2a, rows by mask)
"""

from __future__ import annotations

import functools
import math

import numpy as np

from . import _avoa_compiled as _compiled
from ._base import evaluate, initial_population, nan_error, register_method
from .result import OptimizeResult

__all__ = ["avoa", "levy_sigma"]

_TWO_PI = 2.0 * math.pi
_TINY = np.finfo(float).tiny                                   # 2.2e-308
_INF = math.inf


@functools.lru_cache(maxsize=16)
def levy_sigma(beta: float = 1.5) -> float:
    """Mantegna's sigma for a Levy-stable step of index ``beta`` (0.6966 for beta = 1.5)."""
    return (math.gamma(1 + beta) * math.sin(math.pi * beta / 2)
            / (math.gamma((1 + beta) / 2) * beta * 2 ** ((beta - 1) / 2))) ** (1 / beta)   # Eq. 22


# branch codes: 0 E1 (Eq. 10), 1 E2 (Eq. 12), 2 P3a (Eq. 14), 3 P3b (Eq. 16), 4 P2a (Eq. 19), 5 P2b (Eq. 21)
# per-code constants (1-D tables: a lookup _X[code] costs one cheap numpy call)
#                      E1    E2    P3a   P3b          P2a   P2b
_ALPHA = np.array([1.0, 1.0, -1.0, 1.0, 1.0, 1.0])                    # coefficient of R
_G_F = np.array([-1.0, 0.0, 1.0, 0.0, 0.0, -1.0])                     # G = g_F F + g_r r2
_G_R = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])                       #   (times Levy for P2b)
_C_R = np.array([2.0, 0.0, 2.0, 0.0, 0.0, 0.0])                       # c = c_r r1 + c_1 in |c R - X|
_C_1 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
_W_E2 = np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0])                      # weight of the Eq. 12 term
_W_P3B = np.array([0.0, 0.0, 0.0, -1.0 / _TWO_PI, 0.0, 0.0])          # weight of the Eq. 17 term
_W_P2A = np.array([0.0, 0.0, 0.0, 0.0, -0.5, 0.0])                    # weight of the Eq. 20 term
_IS_P3A = np.array([False, False, True, False, False, False])
_IS_P2A = np.array([False, False, False, False, True, False])
_IS_P2B = np.array([False, False, False, False, False, True])
_BIT = np.array([1, 2, 4, 8, 16, 32], dtype=np.intp)
_TABLES = np.stack([_ALPHA, _G_F, _G_R, _C_R, _C_1, _W_E2, _W_P3B, _W_P2A])   # for the compiled engine
_REGION_EDGES = np.array([0.5, 1.0])                                  # |F| < 0.5, < 1, >= 1
_SCHEDULES: dict = {}
_THRESHOLDS: dict = {}


def _schedule(t0, t1, T, gamma):
    """Per-iteration constants for t0 <= t < t1 (cached): 4h, 2h, 2(1 - t/T), 1 - t/T with h = sin^g + cos - 1."""
    key = (t0, t1, T, gamma)
    out = _SCHEDULES.get(key)
    if out is None:
        frac = np.arange(t0, t1, dtype=float) / T                     # current_iter / max_iter
        h = np.pi / 2 * frac
        trig = (np.sin(h) ** gamma + np.cos(h) - 1.0).reshape(-1, 1, 1)
        om = (1.0 - frac).reshape(-1, 1, 1)
        out = (4.0 * trig, 2.0 * trig, 2.0 * om, om)
        if len(_SCHEDULES) > 256:
            _SCHEDULES.clear()
        _SCHEDULES[key] = out
    return out


def levy_steps(rng, m, d, levy_beta, sigma):
    """``m`` Levy steps of dimension ``d`` by Mantegna's method (Eq. 22, without a 0.01 factor)."""
    z = rng.standard_normal((2, m, d))
    if levy_beta == 1.5:
        step = z[0] / np.cbrt(z[1] * z[1])
    else:
        step = z[0] / np.abs(z[1]) ** (1.0 / levy_beta)
    step *= sigma
    return step


def _coefficients(rng, t0, t1, T, n, lb, ub, thresholds, p_best1, gamma, levy_beta, sigma):
    """Draw the randomness of iterations t0..t1-1 and fold it into per-vulture coefficient arrays."""
    nb = t1 - t0
    d = lb.shape[0]
    trig4, trig2, om2, om = _schedule(t0, t1, T, gamma)
    U = rng.random((6, nb, n, 1))
    # per iteration, drawn once for all vultures (authors' code)
    a = U[5, :, :1] * trig4
    a -= trig2                                                         # a = U(-2, 2) (sin^g + cos - 1)
    P1 = U[5, :, 1:2] * om2
    P1 += om
    P1 += a                                                            # (2 rand + 1)(1 - t/T) + a
    F = U[0] * (P1 + P1)
    F -= P1                                                            # Eq. 8 as coded: F = P1 (2 rand - 1)
    absF = np.abs(F)
    region = 2 - np.searchsorted(_REGION_EDGES, absF, side="right")    # 0: |F| >= 1 (Eq. 9), 1: Eq. 13, 2: Eq. 18
    code = region + region
    code += U[2] >= thresholds[region]                                 # rand < p1 / p3 / p2 picks the first
    r1, r2 = U[3], U[4]
    G = _G_F[code] * F
    G += _G_R[code] * r2                                               # Eq. 10: -F; Eq. 14: F + rand4
    C = _C_R[code] * r1
    C += _C_1[code]                                                    # Eq. 11: X = 2 rand; Eq. 21: 1
    it_bits = np.bitwise_or.reduce(_BIT[code], axis=1).ravel().tolist()
    bits = 0
    for b in it_bits:
        bits |= b
    if bits & 32:                                                      # Eq. 21: -F * Levy(d)
        p2b = _IS_P2B[code[..., 0]]
        step = levy_steps(rng, int(np.count_nonzero(p2b)), d, levy_beta, sigma)
        if d > 1:
            G = np.repeat(G, d, axis=2)
        G[p2b] *= step
    A = _ALPHA[code]
    M3A = _IS_P3A[code]                                                # rows that add X (Eq. 15)
    DL = K = PHI = HF = M2A = None
    if bits & 2:                                                       # Eq. 12: - F + rand2 ((ub-lb) rand3 + lb)
        DL = (r1 * ((ub - lb) * r2 + lb) - F) * _W_E2[code]
    if bits & 8:                                                       # Eq. 17: r5 cos X + r6 sin X
        K = np.hypot(r1, r2) * _W_P3B[code]                            #        = rho cos(X - phi)
        PHI = np.arctan2(r2, r1)
    if bits & 16:                                                      # Eq. 20 weight -(F/2)
        M2A = _IS_P2A[code]
        HF = F * _W_P2A[code]
    idx = (U[1, :, :, 0] >= p_best1).view(np.int8)                     # Eq. 7: guide 0 w.p. L1 = alpha
    return idx, A, M3A, C, G, DL, K, PHI, HF, M2A, it_bits


_CONSTANTS: dict = {}


def _constants(lb, ub, n):
    """Read-only full-shape arrays for the loop (cached per box and size): a numpy call without
    broadcasting or Python scalars costs about half as much at the planner's sizes."""
    key = (lb.tobytes(), ub.tobytes(), n)
    out = _CONSTANTS.get(key)
    if out is None:
        d = lb.shape[0]
        UB = np.empty((n, d))
        UB[:] = ub
        LB = np.empty((n, d))
        LB[:] = lb
        out = (UB, LB, np.full((2, n, d), _TINY), np.full(n, _INF),
               np.minimum(np.maximum(np.zeros(d), lb), ub))           # the code's origin, clipped
        for a in out:
            a.flags.writeable = False
        if len(_CONSTANTS) >= 64:
            _CONSTANTS.clear()
        _CONSTANTS[key] = out
    return out


def update_archive(v, X, i, fmin, f1, f2, Bv, inf=_INF):
    """The authors' two-best update, vectorised; returns (f1, f2, changed) and writes Bv[0], Bv[1].

    The code visits vultures in order: if v_k < f1 then f1 = v_k (the old best is *not* demoted);
    elif f1 < v_k < f2 then f2 = v_k.  Equivalently f1 becomes min(v), and f2 the smallest v_k that
    exceeds the running minimum seen before vulture k (first such index on ties).
    """
    if fmin < f1:
        prev = np.empty_like(v)                                        # f1 as seen by each vulture:
        prev[0] = f1                                                   # the running minimum before it
        prev[1:] = v[:-1]
        np.minimum.accumulate(prev, out=prev)
        cand = np.where(v > prev, v, inf)
        k = cand.argmin()
        if cand[k] < f2:
            f2 = cand[k]
            Bv[1] = X[k]
        Bv[0] = X[i]
        return fmin, f2, True
    if fmin > f1:
        if fmin < f2:
            Bv[1] = X[i]
            return f1, fmin, True
        return f1, f2, False
    cand = np.where(v > f1, v, _INF)                                   # some vulture sits at f1
    k = cand.argmin()
    if cand[k] < f2:
        Bv[1] = X[k]
        return f1, cand[k], True
    return f1, f2, False


def _use_compiled(engine, authors: bool) -> bool:
    """Whether this run takes the numba engine: 'auto' does when numba is installed."""
    if engine == "auto":
        return authors and _compiled.AVAILABLE
    if engine == "numpy":
        return False
    if engine == "numba":
        if not _compiled.AVAILABLE:
            raise ValueError("avoa: engine 'numba' needs numba (pip install \"vulturenav[fast]\")")
        if not authors:
            raise ValueError("avoa: engine 'numba' runs variant 'authors' only")
        return True
    raise ValueError(f"avoa: engine must be 'auto', 'numpy' or 'numba'; got {engine!r}")


def avoa(fun, lb, ub, n, T, rng, x0, record, *, p1=0.6, p2=0.4, p3=0.6, alpha=0.8, beta=0.2,
         gamma=2.5, levy_beta=1.5, variant="authors", engine="auto"):
    """AVOA solver (see module docstring); called through ``minimize(..., method="avoa")``."""
    if variant not in ("authors", "mealpy"):
        raise ValueError(f"avoa: variant must be 'authors' or 'mealpy'; got {variant!r}")
    if not (alpha >= 0 and beta >= 0 and alpha + beta > 0):
        raise ValueError("avoa: alpha and beta must be >= 0 with alpha + beta > 0")
    authors = variant == "authors"
    d = lb.shape[0]
    thresholds = _THRESHOLDS.get((p1, p3, p2))
    if thresholds is None:
        thresholds = _THRESHOLDS.setdefault((p1, p3, p2), np.array([p1, p3, p2]))
    p_best1 = alpha / (alpha + beta)                                   # roulette wheel over [alpha, beta]
    sigma = levy_sigma(levy_beta)
    if _use_compiled(engine, authors):
        return _compiled.run(fun, lb, ub, n, T, rng, x0, record, thresholds=thresholds, p_best1=p_best1,
                             gamma=gamma, levy_beta=levy_beta, sigma=sigma)
    X = initial_population(rng, lb, ub, n, x0)
    UB, LB, TINY, INF, ORIGIN = _constants(lb, ub, n)
    # archive of the two guides; the authors' code starts both at the origin (clipped here into the box)
    B12 = np.empty((2, 1, d))
    B12[:] = ORIGIN
    Bv = B12.reshape(2, d)
    B1 = B12[0]
    B2 = B12[1]
    mid = None
    f1 = f2 = _INF                                                     # their values
    best_x, best_f = Bv[0].copy(), _INF                                # best ever (mealpy variant)
    history = np.empty(T)
    pop_hist = [] if record else None
    val_hist = [] if record else None
    block = max(1, min(T, 65536 // (n * d)))
    t1 = 0
    last = T - 1
    ndarray = np.ndarray
    float64 = np.float64
    shape = (n,)

    for t in range(T):
        if t == t1:
            t0, t1 = t, min(T, t + block)
            IDX, A, M3A, C, G, DL, K, PHI, HF, M2A, BITS = _coefficients(
                rng, t0, t1, T, n, lb, ub, thresholds, p_best1, gamma, levy_beta, sigma)
        j = t - t0
        # ---- evaluate, then update the two best vultures (Eq. 7 archive) ----
        v = fun(X)
        if v.__class__ is not ndarray or v.dtype != float64 or v.shape != shape:
            v = evaluate(fun, X, v)
        i = v.argmin()
        fmin = v[i]
        if fmin != fmin:                                               # noqa: PLR0124 (NaN, cheap)
            raise nan_error(v, X)
        if record:
            pop_hist.append(X.copy())
            val_hist.append(v.copy())
        if authors:
            f1, f2, changed = update_archive(v, X, i, fmin, f1, f2, Bv, INF)
            if changed:
                mid = None
            history[t] = f1
        else:
            # mealpy's OriginalAVOA: the guides are the two best of the current population
            order = np.argsort(v)[:2]
            Bv[0] = X[order[0]]
            Bv[1] = X[order[1]]
            mid = None
            if fmin < best_f:
                best_f = float(fmin)
                best_x = X[i].copy()
            history[t] = best_f
        if t == last:                                                  # the last move is never evaluated
            break
        # ---- move every vulture (Eqs. 9-21), branch choices folded into the coefficients ----
        bits = BITS[j]
        R = Bv[IDX[j]]                                                 # Eq. 7: C(i)
        D = C[j] * R
        D -= X
        np.abs(D, out=D)                                               # Eq. 11 D(i) / Eq. 21 |d(t)|
        D *= G[j]
        if bits & 4:                                                   # Eq. 14: D (F + rand4) - d(t), Eq. 15
            Y = A[j] * R
            Y += D
            np.add(Y, X, out=Y, where=M3A[j])
        else:                                                          # Eqs. 10, 21: C(i) - D F (...)
            Y = R + D
        if bits & 2:
            Y += DL[j]                                                 # Eq. 12
        if bits & 8:                                                   # Eqs. 16-17: C(i) - (S1 + S2)
            E = X - PHI[j]
            np.cos(E, out=E)
            E *= X
            E *= R
            E *= K[j]
            Y += E
        if bits & 16:                                                  # Eqs. 19-20: (AS1 + AS2) / 2
            den = B12 - X * X                                          # BV - Po^2, both guides
            den += TINY                                                # guard: moves only an exact 0
            Q = B12 / den
            q = Q[0] + Q[1]
            q *= X * HF[j]
            if mid is None:
                mid = 0.5 * (B1 + B2)
            q += mid
            np.copyto(Y, q, where=M2A[j])
        np.fmin(Y, UB, out=Y)                                          # boundaryCheck (clip)
        np.fmax(Y, LB, out=Y)
        X = Y                                                          # no greedy selection

    if authors:
        best_x, best_f = Bv[0].copy(), float(f1)
    return OptimizeResult(best_x, best_f, n * T, T, history, "avoa", pop_hist, val_hist)


register_method(
    "avoa", avoa,
    options={"p1": 0.6, "p2": 0.4, "p3": 0.6, "alpha": 0.8, "beta": 0.2, "gamma": 2.5,
             "levy_beta": 1.5, "variant": "authors", "engine": "auto"},
    description="African Vultures Optimization Algorithm, as the authors' MATLAB code runs it",
    citation="Abdollahzadeh, Gharehchopogh & Mirjalili 2021, Computers & Industrial Engineering 158:107408",
)

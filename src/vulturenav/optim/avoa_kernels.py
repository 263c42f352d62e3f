"""AVOA's moves compiled with numba: branch codes, folded coefficients, one iteration's archive update and moves.

The driver is :func:`vulturenav.optim.avoa.avoa`; a compiled objective may run its own loop over
:func:`step` (the planner's Eq. 5 does: planners/metaheuristic/cost.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

__all__ = ["BRANCHES", "Archive", "Block", "Box", "Branches", "Coefficients", "Draws", "Schedule", "codes", "fold",
           "folded", "step"]


class Archive(NamedTuple):
    """The guides of AVOA (Eq. 7), updated in place by :func:`step`."""

    guides: np.ndarray  # (3, d): guide 1, guide 2, the best point ever (mealpy variant)
    values: np.ndarray  # (3,): their values f1, f2, best ever
    mealpy: bool  # False: the authors' two-best archive; True: the two best of each population


class Branches(NamedTuple):
    """Per-branch constants, each indexed by the branch code 0..5 (E1 E2 P3a P3b P2a P2b)."""

    alpha: np.ndarray  # (6,) coefficient of R
    g_f: np.ndarray  # (6,) G = g_f F + g_r r2 (times the Levy step for P2b)
    g_r: np.ndarray  # (6,)
    c_r: np.ndarray  # (6,) c = c_r r1 + c_1 in |c R - X|
    c_1: np.ndarray  # (6,)
    w_e2: np.ndarray  # (6,) weight of the Eq. 12 term
    w_p3b: np.ndarray  # (6,) weight of the Eq. 17 term
    w_p2a: np.ndarray  # (6,) weight of the Eq. 20 term


class Coefficients(NamedTuple):
    """Per-vulture coefficients of a block of iterations, each (nb, n), written by :func:`fold`."""

    alpha: np.ndarray  # coefficient of R (Eqs. 14-15)
    c: np.ndarray  # c of |c R - x| (Eqs. 11, 21)
    kappa: np.ndarray  # rho times the Eq. 17 weight
    phi: np.ndarray  # the angle of Eqs. 16-17 as rho cos(X - phi)
    half_f: np.ndarray  # -F/2 of Eq. 20
    guide: np.ndarray  # 0.0 or 1.0: which guide R is (Eq. 7)


class Schedule(NamedTuple):
    """Per-iteration constants of a block, each (nb, 1, 1): 4h, 2h, 2(1 - t/T), 1 - t/T."""

    trig4: np.ndarray
    trig2: np.ndarray
    om2: np.ndarray
    om: np.ndarray


class Draws(NamedTuple):
    """The random numbers of a block: uniforms, F, branch codes, Levy steps, arctan2 of (r1, r2)."""

    U: np.ndarray  # (6, nb, n, 1)
    F: np.ndarray  # (nb, n)
    code: np.ndarray  # (nb, n) int8
    levy_num: np.ndarray  # (count, d): the Levy steps (Eq. 22), in the order of the P2b vultures, are
    levy_den: np.ndarray  # (count, d)   levy_num / levy_den · levy_sigma
    levy_sigma: float
    phi: np.ndarray  # (nb, n, 1)


class Block(NamedTuple):
    """The folded randomness of a block of iterations (see :func:`fold`)."""

    code: np.ndarray  # (nb, n) int8: each vulture's branch, 0..5 (E1 E2 P3a P3b P2a P2b)
    coeff: Coefficients  # per-vulture coefficients
    gain: np.ndarray  # (nb, n, d): G of |c R - x| (times the Levy step for P2b)
    shift: np.ndarray  # (nb, n, d): the Eq. 12 term
    bits: np.ndarray  # (nb,) int64: which branches occur in each iteration (bit = 1 << code)


class Box(NamedTuple):
    """The search box."""

    lower: np.ndarray  # (d,)
    upper: np.ndarray  # (d,)


# branch codes: 0 E1 (Eq. 10), 1 E2 (Eq. 12), 2 P3a (Eq. 14), 3 P3b (Eq. 16), 4 P2a (Eq. 19), 5 P2b (Eq. 21)
# per-code constants, read by fold by name (a constant of the compiled code: folded() reads it as a global)
#                                E1    E2    P3a   P3b          P2a   P2b
BRANCHES = Branches(
    alpha=np.array([1.0, 1.0, -1.0, 1.0, 1.0, 1.0]),                  # coefficient of R
    g_f=np.array([-1.0, 0.0, 1.0, 0.0, 0.0, -1.0]),                   # G = g_f F + g_r r2
    g_r=np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]),                     #   (times Levy for P2b)
    c_r=np.array([2.0, 0.0, 2.0, 0.0, 0.0, 0.0]),                     # c = c_r r1 + c_1 in |c R - X|
    c_1=np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
    w_e2=np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),                    # weight of the Eq. 12 term
    w_p3b=np.array([0.0, 0.0, 0.0, -0.5 / math.pi, 0.0, 0.0]),         # weight of the Eq. 17 term: -1/(2 pi)
    w_p2a=np.array([0.0, 0.0, 0.0, 0.0, -0.5, 0.0]),                  # weight of the Eq. 20 term
)

_TINY = np.finfo(np.float64).tiny  # guards Eq. 20's denominator: moves only an exact 0

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def codes(U, sched, thresholds, F, code):
    """F = P1 (2 rand - 1) and the branch code of every vulture of a block into F, code (Eqs. 8-9, as coded).

    ``sched``: a :class:`Schedule`, or its fields as a plain tuple (numba types a namedtuple argument in Python,
    ~0.3 us a field; a tuple in C)."""
    trig4, trig2, om2, om = sched
    nb, n = U.shape[1], U.shape[2]
    count = 0
    for t in range(nb):
        a = U[5, t, 0, 0] * trig4[t, 0, 0]
        a = a - trig2[t, 0, 0]
        P1 = U[5, t, 1, 0] * om2[t, 0, 0]
        P1 = P1 + om[t, 0, 0]
        P1 = P1 + a
        for i in range(n):
            f = U[0, t, i, 0] * (P1 + P1)
            f = f - P1
            af = abs(f)
            region = 0 if af >= 1.0 else (1 if af >= 0.5 else 2)
            c = 2 * region + (1 if U[2, t, i, 0] >= thresholds[region] else 0)
            F[t, i] = f
            code[t, i] = c
            if c == 5:
                count += 1
    return count


@_jit
def fold(draws, box, p_best1, tables, out):
    """The per-vulture coefficients of a block (``out``, a :class:`Block`) from its draws and the :class:`Branches`.

    ``phi`` (arctan2 of rand5, rand6) comes from numpy, whose arctan2 is not the C library's to the last bit;
    rho (their hypot) is the C library's here, as numpy's is."""
    U, F, code, phi = draws.U, draws.F, draws.code, draws.phi
    num, den, sigma = draws.levy_num, draws.levy_den, draws.levy_sigma
    lb, ub = box.lower, box.upper
    CO, G, DL, bits = out.coeff, out.gain, out.shift, out.bits
    nb, n = code.shape
    d = lb.shape[0]
    p = 0
    for t in range(nb):
        b = 0
        for i in range(n):
            c = code[t, i]
            f = F[t, i]
            r1 = U[3, t, i, 0]
            r2 = U[4, t, i, 0]
            g = tables.g_f[c] * f
            g = g + tables.g_r[c] * r2
            cc = tables.c_r[c] * r1
            CO.c[t, i] = cc + tables.c_1[c]
            if c == 5:
                for k in range(d):
                    step = num[p, k] / den[p, k]  # Eq. 22 (levy_steps' numpy arithmetic, in its order)
                    step = step * sigma
                    G[t, i, k] = g * step
                p += 1
            else:
                for k in range(d):
                    G[t, i, k] = g
            CO.alpha[t, i] = tables.alpha[c]
            for k in range(d):
                e2 = (ub[k] - lb[k]) * r2
                e2 = e2 + lb[k]
                e2 = r1 * e2
                e2 = e2 - f
                DL[t, i, k] = e2 * tables.w_e2[c]
            CO.kappa[t, i] = math.hypot(r1, r2) * tables.w_p3b[c]  # rho of Eq. 16
            CO.phi[t, i] = phi[t, i, 0]
            CO.half_f[t, i] = f * tables.w_p2a[c]
            CO.guide[t, i] = 1.0 if U[1, t, i, 0] >= p_best1 else 0.0
            b |= 1 << c
        bits[t] = b


@_jit
def folded(draws, box, p_best1):
    """A new :class:`Block` of the draws, folded with :data:`BRANCHES` (:func:`fold` into fresh arrays)."""
    nb, n = draws.code.shape
    d = box.lower.shape[0]
    co = np.empty((6, nb, n))
    gs = np.empty((2, nb, n, d))
    out = Block(draws.code, Coefficients(co[0], co[1], co[2], co[3], co[4], co[5]), gs[0], gs[1],
                np.empty(nb, dtype=np.int64))
    fold(draws, box, p_best1, BRANCHES, out)
    return out


@_jit
def step(X, v, archive, block, j, box, move, Y):
    """Update the guides from ``v``, then (if ``move``) move every vulture into Y with iteration j of ``block``.

    The authors' rule keeps a two-best archive; mealpy's takes the two best of the current population
    and tracks the best ever apart (Eqs. 7-21). Returns False, having changed nothing, when ``v``
    holds a NaN."""
    Bv, state = archive.guides, archive.values
    code, CO, G, DL, bits = block.code, block.coeff, block.gain, block.shift, block.bits
    lb, ub = box.lower, box.upper
    tiny = _TINY
    n, d = X.shape
    for k in range(n):
        if v[k] != v[k]:
            return False
    f1 = state[0]
    f2 = state[1]
    if archive.mealpy:                            # mealpy: the current population's two best
        i0 = 0
        for k in range(1, n):
            if v[k] < v[i0]:
                i0 = k
        i1 = 1 if i0 == 0 else 0
        for k in range(n):
            if k != i0 and v[k] < v[i1]:
                i1 = k
        for c in range(d):
            Bv[0, c] = X[i0, c]
            Bv[1, c] = X[i1, c]
        if v[i0] < state[2]:
            state[2] = v[i0]
            for c in range(d):
                Bv[2, c] = X[i0, c]
        f1, f2 = state[2], v[i1]
    else:
        for k in range(n):                        # the authors' loop over vultures, literally
            vk = v[k]
            if vk < f1:
                f1 = vk
                for c in range(d):
                    Bv[0, c] = X[k, c]
            if vk > f1 and vk < f2:
                f2 = vk
                for c in range(d):
                    Bv[1, c] = X[k, c]
    state[0] = f1
    state[1] = f2
    if not move:
        return True
    b = bits[j]
    wide = G.shape[2] > 1
    for i in range(n):
        ci = code[j, i]
        gi = int(CO.guide[j, i])
        for c in range(d):
            x = X[i, c]
            R = Bv[gi, c]                          # Eq. 7
            D = CO.c[j, i] * R                   # Eq. 11 / Eq. 21
            D = D - x
            D = abs(D)
            D = D * G[j, i, c if wide else 0]
            if b & 4:                              # Eqs. 14-15
                y = CO.alpha[j, i] * R
                y = y + D
                if ci == 2:
                    y = y + x
            else:                                  # Eqs. 10, 21
                y = R + D
            if b & 2:                              # Eq. 12
                y = y + DL[j, i, c]
            if b & 8:                              # Eqs. 16-17 as rho cos(X - phi)
                e = x - CO.phi[j, i]
                e = math.cos(e)
                e = e * x
                e = e * R
                e = e * CO.kappa[j, i]
                y = y + e
            if b & 16 and ci == 4:                 # Eqs. 19-20
                den = Bv[0, c] - x * x
                den = den + tiny
                q0 = Bv[0, c] / den
                den = Bv[1, c] - x * x
                den = den + tiny
                q1 = Bv[1, c] / den
                q = q0 + q1
                q = q * (x * CO.half_f[j, i])
                mid = Bv[0, c] + Bv[1, c]
                q = q + 0.5 * mid
                y = q
            if not y <= ub[c]:                     # np.fmin: NaN becomes the bound too
                y = ub[c]
            if y < lb[c]:
                y = lb[c]
            Y[i, c] = y
    return True

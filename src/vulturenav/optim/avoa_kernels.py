"""AVOA's moves compiled with numba: branch codes, folded coefficients, one iteration's archive update and moves.

The driver is :func:`vulturenav.optim.avoa.avoa`; a compiled objective may run its own loop over
:func:`step` (the planner's Eq. 5 does: planners/metaheuristic/cost.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

__all__ = ["Archive", "Block", "Box", "codes", "fold", "step"]


class Archive(NamedTuple):
    """The guides of AVOA (Eq. 7), updated in place by :func:`step`."""

    guides: np.ndarray  # (3, d): guide 1, guide 2, the best point ever (mealpy variant)
    values: np.ndarray  # (3,): their values f1, f2, best ever
    mealpy: bool  # False: the authors' two-best archive; True: the two best of each population


class Block(NamedTuple):
    """The folded randomness of a block of iterations (see :func:`fold`)."""

    code: np.ndarray  # (nb, n) int8: each vulture's branch, 0..5 (E1 E2 P3a P3b P2a P2b)
    coeff: np.ndarray  # (6, nb, n): per-vulture alpha, c, kappa, phi, -F/2 and guide index (rows _A .. _IDX)
    gain: np.ndarray  # (nb, n, d): G of |c R - x| (times the Levy step for P2b)
    shift: np.ndarray  # (nb, n, d): the Eq. 12 term
    bits: np.ndarray  # (nb,) int64: which branches occur in each iteration (bit = 1 << code)


class Box(NamedTuple):
    """The search box."""

    lower: np.ndarray  # (d,)
    upper: np.ndarray  # (d,)


_TINY = np.finfo(np.float64).tiny  # guards Eq. 20's denominator: moves only an exact 0

# rows of Block.coeff (see fold)
_A, _C, _K, _PHI, _HF, _IDX = range(6)

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def codes(U, trig4, trig2, om2, om, thresholds, F, code):
    """F = P1 (2 rand - 1) and the branch code of every vulture of a block (Eqs. 8-9, as coded)."""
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
def fold(U, F, code, step, rho, phi, lb, ub, p_best1, tables, CO, G, DL, bits):
    """The per-vulture coefficients of avoa._coefficients, element by element.

    ``rho`` and ``phi`` (hypot and arctan2 of rand5, rand6) come from numpy, whose arctan2 is
    not the C library's to the last bit."""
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
            g = tables[1, c] * f
            g = g + tables[2, c] * r2
            cc = tables[3, c] * r1
            CO[_C, t, i] = cc + tables[4, c]
            if c == 5:
                for k in range(d):
                    G[t, i, k] = g * step[p, k]
                p += 1
            else:
                for k in range(d):
                    G[t, i, k] = g
            CO[_A, t, i] = tables[0, c]
            for k in range(d):
                e2 = (ub[k] - lb[k]) * r2
                e2 = e2 + lb[k]
                e2 = r1 * e2
                e2 = e2 - f
                DL[t, i, k] = e2 * tables[5, c]
            CO[_K, t, i] = rho[t, i, 0] * tables[6, c]
            CO[_PHI, t, i] = phi[t, i, 0]
            CO[_HF, t, i] = f * tables[7, c]
            CO[_IDX, t, i] = 1.0 if U[1, t, i, 0] >= p_best1 else 0.0
            b |= 1 << c
        bits[t] = b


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
        gi = int(CO[_IDX, j, i])
        for c in range(d):
            x = X[i, c]
            R = Bv[gi, c]                          # Eq. 7
            D = CO[_C, j, i] * R                   # Eq. 11 / Eq. 21
            D = D - x
            D = abs(D)
            D = D * G[j, i, c if wide else 0]
            if b & 4:                              # Eqs. 14-15
                y = CO[_A, j, i] * R
                y = y + D
                if ci == 2:
                    y = y + x
            else:                                  # Eqs. 10, 21
                y = R + D
            if b & 2:                              # Eq. 12
                y = y + DL[j, i, c]
            if b & 8:                              # Eqs. 16-17 as rho cos(X - phi)
                e = x - CO[_PHI, j, i]
                e = math.cos(e)
                e = e * x
                e = e * R
                e = e * CO[_K, j, i]
                y = y + e
            if b & 16 and ci == 4:                 # Eqs. 19-20
                den = Bv[0, c] - x * x
                den = den + tiny
                q0 = Bv[0, c] / den
                den = Bv[1, c] - x * x
                den = den + tiny
                q1 = Bv[1, c] / den
                q = q0 + q1
                q = q * (x * CO[_HF, j, i])
                mid = Bv[0, c] + Bv[1, c]
                q = q + 0.5 * mid
                y = q
            if not y <= ub[c]:                     # np.fmin: NaN becomes the bound too
                y = ub[c]
            if y < lb[c]:
                y = lb[c]
            Y[i, c] = y
    return True

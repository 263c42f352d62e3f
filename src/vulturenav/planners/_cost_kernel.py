"""The metaheuristic planner's population cost (Eq. 5 plus feasibility) compiled with numba.

The numpy version is ``MetaheuristicPlanner._cost_function``; this one computes the same quantities
candidate by candidate, column by column, in one compiled call instead of about twenty numpy calls.
The values agree to rounding (numpy's matrix product fuses multiply-adds; this loop does not), so
an episode planned with either engine is the same method but not always the same bits.  Imported
only when the planner runs with engine 'numba' (or 'auto' with numba installed).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from vulturenav.optim._avoa_kernels import step as avoa_step

__all__ = ["PAR", "avoa_eq5", "context_arrays", "eq5_cost"]

# layout of the scalar parameter vector ``par``
PAR = ("base", "m", "mn", "lo2", "hi2", "r", "a2", "a3", "ref", "no_obstacle", "s", "horizon",
       "px", "py", "xlo", "ylo", "xhi", "yhi", "has_bounds", "penalty")
_BASE, _M, _MN, _LO2, _HI2, _R, _A2, _A3, _REF, _NOOBS, _S, _H, _PX, _PY, _XLO, _YLO, _XHI, _YHI, _HASB, _PEN = (
    range(len(PAR)))
_TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, error_model="numpy", nogil=True)
def eq5_cost(X, B, R, K, MOV, par, th_out, cost_out):
    """Costs of the candidate headings X[:, 0] into cost_out (their world headings into th_out).

    B (2, m+1) and R (m+1,) give |q - p'|² = R - u·B for every column q (static points, the nearest
    ``mn`` first, then predicted moving points, then the goal scaled by α1); K (mn,) the swept-step
    thresholds; MOV (5, k) the moving points' relative x, y, per-step vx, vy and contact thresholds.
    """
    n = X.shape[0]
    m = int(par[_M])
    mn = int(par[_MN])
    s = par[_S]
    h = par[_H]
    for i in range(n):
        th = X[i, 0] + par[_BASE]
        u0 = math.cos(th)                                # Eqs. 1-2: p' = p + V dt u
        u1 = math.sin(th)
        e = R[m] - (u0 * B[0, m] + u1 * B[1, m])
        cost = math.sqrt(max(e, 0.0))                    # α1·dRG (Eq. 3)
        bad = False
        if m > 0:
            cmin = math.inf
            for q in range(m):
                uq = u0 * B[0, q] + u1 * B[1, q]
                e = R[q] - uq
                cmin = min(cmin, e)
                if q < mn and uq > K[q]:                 # the swept step touches a near static point
                    bad = True
            c = min(max(cmin, par[_LO2]), par[_HI2])
            c = math.sqrt(c) - par[_R]                   # dRO (Eq. 4), saturated
            cost += par[_A2] / c
        else:
            cost += par[_NOOBS]
        turn = (th - par[_REF]) % _TWO_PI - math.pi
        cost += par[_A3] * abs(turn)                     # Eq. 5
        for k in range(MOV.shape[1]):                    # moving points over the horizon
            wx = h * (s * u0 - MOV[2, k])
            wy = h * (s * u1 - MOV[3, k])
            ww = wx * wx + wy * wy + 1e-12
            t = min(max((MOV[0, k] * wx + MOV[1, k] * wy) / ww, 0.0), 1.0)
            dx = MOV[0, k] - t * wx
            dy = MOV[1, k] - t * wy
            if dx * dx + dy * dy < MOV[4, k]:
                bad = True
        if par[_HASB] != 0.0:                            # the step's end leaves the shrunk bounds
            x = par[_PX] + s * u0
            y = par[_PY] + s * u1
            if x < par[_XLO] or x > par[_XHI] or y < par[_YLO] or y > par[_YHI]:
                bad = True
        if bad:
            cost += par[_PEN]
        th_out[i] = th
        cost_out[i] = cost


@numba.njit(cache=True, error_model="numpy", nogil=True)
def avoa_eq5(pops, Bv, state, code, CO, G, DL, bits, lb, ub, tiny, history, th_log, cost_log,
             B, R, K, MOV, par):
    """All iterations of the compiled AVOA engine on this cost, in one call (see optim/_avoa_compiled).

    ``pops[0]`` holds the initial population; iteration t evaluates pops[t] into cost_log[t] and
    moves it into pops[t + 1].  Returns the first iteration whose costs hold a NaN, else -1.
    """
    T = pops.shape[0]
    for t in range(T):
        eq5_cost(pops[t], B, R, K, MOV, par, th_log[t], cost_log[t])
        move = t != T - 1
        Y = pops[t + 1] if move else pops[t]
        if not avoa_step(pops[t], cost_log[t], Bv, state, t, code, CO, G, DL, bits, lb, ub, tiny, move, Y):
            return t
        history[t] = state[0]
    return -1


@numba.njit(cache=True, error_model="numpy", nogil=True)
def context_arrays(d, rho2, mov_pts, mov_vel, p, g, dt, s, near2, a1sq, r_eff2, r_last):
    """The arrays of MetaheuristicPlanner._context (B, R, K, the moving rows, mn), element for element.

    Same operations in the same order as the numpy code there, so the same bits: static points
    within one step (rho2 < near2) first in their original order, then the others; then the
    moving points predicted one step ahead; then the goal scaled by α1² (its R is ``r_last``).
    """
    nd = d.shape[0]
    k = mov_pts.shape[0]
    cols = nd + k + 1
    B = np.empty((2, cols))
    R = np.empty(cols)
    rows = np.empty((5, k))
    s2 = 2.0 * s
    ss = s * s
    mn = 0
    for i in range(nd):
        if rho2[i] < near2:
            mn += 1
    K = np.empty(mn)
    j_near, j_far = 0, mn
    for i in range(nd):
        if rho2[i] < near2:
            j = j_near
            j_near += 1
            thr = min(r_eff2, rho2[i] * (1.0 - 1e-9))
            tangent = math.sqrt(rho2[i] - thr)
            kappa = tangent if tangent <= s else (rho2[i] + ss - thr) / s2
            K[j] = s2 * kappa
        else:
            j = j_far
            j_far += 1
        B[0, j] = s2 * d[i, 0]
        B[1, j] = s2 * d[i, 1]
        R[j] = rho2[i] + ss
    for i in range(k):
        rx = mov_pts[i, 0] - p[0]
        ry = mov_pts[i, 1] - p[1]
        vx = mov_vel[i, 0] * dt
        vy = mov_vel[i, 1] * dt
        qx = rx + vx
        qy = ry + vy
        B[0, nd + i] = s2 * qx
        B[1, nd + i] = s2 * qy
        R[nd + i] = (qx * qx + qy * qy) + ss
        rows[0, i] = rx
        rows[1, i] = ry
        rows[2, i] = vx
        rows[3, i] = vy
        rows[4, i] = min(r_eff2, (rx * rx + ry * ry) * (1.0 - 1e-9))
    B[0, cols - 1] = s2 * (a1sq * g[0])
    B[1, cols - 1] = s2 * (a1sq * g[1])
    R[cols - 1] = r_last
    return B, R, K, rows, mn

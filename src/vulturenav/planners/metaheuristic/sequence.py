"""Option ``sequence`` (part of the layer ``feasibility``; ours, not the seed paper's): a look-ahead over short
command sequences among moving obstacles.

The one-step ranking (Eq. 5 with the feasibility test and its contact look-ahead) scores each heading as if
the robot drove on along it; some crowds need a *sequence* of moves — step aside to the wall, then wait for
the disc to pass — that no single held heading shows (docs/results/crowds.md, "The sequence look-ahead"). Each
optimising step with a moving point in view, the one-step choice is tested as the first move of a *plan*:

    plan = (first move for T1 steps, then a second move held to the horizon H)

first moves: the one-step choice, stopping, and ``HEADINGS`` headings at full and half speed; T1: 0.5, 1
and 2 s, and "until just before the first static contact along the first move" (step aside up to the wall);
second moves: stopping, ``HEADINGS_2`` headings and the goal bearing at full speed, or the first move held.
Every moving point is extrapolated at its tracked velocity, static points (the remembered ones within reach)
stand still, both with the feasibility test's contact distance (r + margin, less for a point already closer);
the world's bounds shrunk by r + margin count as static. A plan is *clear* when it meets none of them within
H = ``HORIZON_SHARE`` x ``contact_lookahead`` (6 s at the defaults: a robot fleeing a faster disc is caught within
that, one waiting beside it is not). If some plan holding the one-step choice for at least ``COMMIT_S`` (0.5 s)
is clear, the one-step choice stands. Otherwise the plans are tried in order of their end's distance to the
goal and the first move of the first clear one is taken (mode ``…+seq``; the one-step choice itself when that
plan is one of its own); with no clear plan the one-step ranking and its fallback decide, as without the option.

Static safety: a first move at full or half speed is only tried along a heading whose *full* step the
one-step swept test (:func:`feasibility.add_layer_costs` without the moving points, as
:func:`feasibility.static_infeasible`) finds feasible, and stopping moves into nothing,
so no move infeasible against a static point is taken where the one-step choice was feasible.
Work is bounded whatever the input: no contact evaluation (a point against one piece of a plan, closed form) is
begun once ``BUDGET`` are made in the step, so at most ``BUDGET`` + one plan's points; a plan is dropped at the
first point it meets within H; when the one-step choice's own plans cannot all be tested within the budget it
stands, and first moves not reached are not tried. Moving points are thinned to one every ``THIN`` m (each
run's last point kept: :func:`_thin`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from vulturenav.planners.metaheuristic.feasibility import PENALTY, Feasibility, add_layer_costs, contact_time

HORIZON_SHARE = 1.5  # the plans' horizon, in units of the contact look-ahead (contact_lookahead: 4 s -> 6 s)
HEADINGS = 16  # headings of the first moves (each at full and half speed)
HEADINGS_2 = 8  # headings of the second moves (at full speed), besides the goal bearing
FIRST_S = (0.5, 1.0, 2.0)  # s: fixed durations of a first move (besides "up to the first static contact")
COMMIT_S = 0.5  # s: the one-step choice stands when it can be held this long and still leave a clear plan
THIN = 0.05  # m: moving points closer than this to the previous one kept (in scan order) are dropped
BUDGET = 60_000  # plan-point contact evaluations per step, at most
_ACTIONS_1 = 2 + 2 * HEADINGS  # the one-step choice, stopping, the fan at full and half speed

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


class Plans(NamedTuple):
    """The look-ahead's outcome for one step (the planner takes ``heading`` and ``fraction`` when ``switched``)."""

    heading: float  # the first move's heading (world frame)
    fraction: float  # its speed as a fraction of V (0 = stop)
    contact: float  # steps to its plan's first predicted contact (the horizon: clear)
    kept_contact: float  # the one-step choice's: held, or the horizon if one of its plans is clear
    switched: bool  # the first move differs from the one-step choice
    evaluations: int  # the contact evaluations made (a point against a piece of a plan; none begun past BUDGET)


@_jit
def _apart(x, y, dx, dy, c2, i, j, sp2):
    """Whether moving point i cannot stand for j: at least sqrt(sp2) away, another velocity or contact distance."""
    ex, ey = x[i] - x[j], y[i] - y[j]
    return ex * ex + ey * ey >= sp2 or abs(dx[i] - dx[j]) + abs(dy[i] - dy[j]) > 1e-9 or c2[i] != c2[j]


@_jit
def _thin(x, y, dx, dy, c2, spacing):
    """Indices of the moving points kept (in scan order): each at least ``spacing`` from the previously kept one,
    and the last point of every run (the next one apart from it, or none), so that each dropped point lies between
    two kept ones of its run: a disc's outermost sensed points, those a robot passing beside it comes nearest,
    are kept, and a path clear of the kept points by c is clear of every point by c - spacing^2 / (8 c) or so."""
    n = x.shape[0]
    keep = np.empty(n, np.int64)
    m = 0
    sp2 = spacing * spacing
    for i in range(n):
        last = i == n - 1 or _apart(x, y, dx, dy, c2, i + 1, i, sp2)
        if m == 0 or last or _apart(x, y, dx, dy, c2, i, keep[m - 1], sp2):
            keep[m] = i
            m += 1
    return keep[:m]


@_jit
def _bounds_time(px, py, wx, wy, x_lo, y_lo, x_hi, y_hi):
    """Steps until a point at (px, py) moving by (wx, wy) per step leaves the box (0 if outside, inf if never)."""
    if px < x_lo or px > x_hi or py < y_lo or py > y_hi:
        return 0.0
    t = np.inf
    if wx > 1e-15:
        t = min(t, (x_hi - px) / wx)
    elif wx < -1e-15:
        t = min(t, (x_lo - px) / wx)
    if wy > 1e-15:
        t = min(t, (y_hi - py) / wy)
    elif wy < -1e-15:
        t = min(t, (y_lo - py) / wy)
    return t


@_jit
def _first_contact(ox, oy, wx, wy, mx, my, mdx, mdy, mc2, sx, sy, sc2, box, t0, best):
    """The first contact (steps from now) of the robot starting at offset (ox, oy) at time ``t0`` and moving by
    (wx, wy) per step, against the shrunk bounds ``box``, the moving points (at their positions of time 0, moving on)
    and the static ones; returns early with a value <= ``best`` once one is found (the caller cannot use it)."""
    first = t0 + _bounds_time(ox, oy, wx, wy, box[0], box[1], box[2], box[3])
    if first <= best:
        return first
    for k in range(mx.shape[0]):
        t = t0 + contact_time(mx[k] + mdx[k] * t0 - ox, my[k] + mdy[k] * t0 - oy, wx - mdx[k], wy - mdy[k], mc2[k])
        if t < first:
            first = t
            if first <= best:
                return first
    for k in range(sx.shape[0]):
        t = t0 + contact_time(sx[k] - ox, sy[k] - oy, wx, wy, sc2[k])
        if t < first:
            first = t
            if first <= best:
                return first
    return first


@_jit
def _held(lo, hi, w1x, w1y, ok1, held, wall, T, firsts, mx, my, mdx, mdy, mc2, sx, sy, sc2, box, used, budget):
    """For first moves lo..hi-1: the first contact held (``held``), the first static one (``wall``) and the durations
    ``T`` (``firsts``, then one step before that static contact), in place; none begun once ``used`` contact
    evaluations reach ``budget`` (``held`` stays -inf: the move is not tried); returns the evaluations made in all."""
    nt = firsts.shape[0] + 1
    for i in range(lo, hi):
        if ok1[i] and used <= budget:
            held[i] = _first_contact(0.0, 0.0, w1x[i], w1y[i], mx, my, mdx, mdy, mc2, sx, sy, sc2, box, 0.0, -1.0)
            wall[i] = _first_contact(0.0, 0.0, w1x[i], w1y[i], mx[:0], my[:0], mdx[:0], mdy[:0], mc2[:0], sx, sy, sc2,
                                     box, 0.0, -1.0)
            used += mx.shape[0] + 2 * sx.shape[0]
        for t in range(nt):
            T[i * nt + t] = firsts[t] if t < nt - 1 else math.floor(wall[i]) - 1.0
    return used


@_jit
def _moves(heading0, fraction0, goal_bearing, s):
    """The plans' moves: first moves (heading, speed fraction, motion per step): 0 = the one-step choice, 1 = stop,
    then ``HEADINGS`` headings spread evenly from it (never its own) at full speed, then the same at half speed;
    second moves (motion per step): 0 = stop, then ``HEADINGS_2`` headings spread from the goal bearing, last the
    goal bearing, at full speed (the step ``s``)."""
    n1, n2 = _ACTIONS_1, 2 + HEADINGS_2
    h1, f1 = np.empty(n1), np.empty(n1)
    h1[0], f1[0] = heading0, fraction0
    h1[1], f1[1] = heading0, 0.0
    for i in range(HEADINGS):
        a = heading0 + 2.0 * math.pi * (i + 1) / (HEADINGS + 1)
        for j in range(2):
            k = 2 + i + j * HEADINGS
            h1[k], f1[k] = a, 1.0 if j == 0 else 0.5
    w1x, w1y = np.empty(n1), np.empty(n1)
    for i in range(n1):
        w1x[i], w1y[i] = s * f1[i] * math.cos(h1[i]), s * f1[i] * math.sin(h1[i])
    w2x, w2y = np.zeros(n2), np.zeros(n2)
    for i in range(HEADINGS_2):
        a = goal_bearing + 2.0 * math.pi * (i + 1) / (HEADINGS_2 + 1)
        w2x[1 + i], w2y[1 + i] = s * math.cos(a), s * math.sin(a)
    w2x[n2 - 1], w2y[n2 - 1] = s * math.cos(goal_bearing), s * math.sin(goal_bearing)
    return h1, f1, w1x, w1y, w2x, w2y


@_jit
def _plan_ends(w1x, w1y, w2x, w2y, ok1, held, T, nt, gx, gy, H):
    """Each plan's squared distance from its end (at the horizon ``H``) to the goal, inf for a plan not to try
    (its first move not allowed, or met before its duration ``T`` ends): plan (i, t, j) = first move i for
    T[i * nt + t] steps, then second move j, at (i * nt + t) * n2 + j; then, after all of them, each first move
    held to H (tried only if it stays clear that long: ``held`` > H)."""
    n1, n2 = w1x.shape[0], w2x.shape[0]
    n_plans = n1 * nt * n2
    end = np.empty(n_plans + n1)
    for i in range(n1):
        for t in range(nt):
            T1 = T[i * nt + t]
            for j in range(n2):
                q = (i * nt + t) * n2 + j
                if not ok1[i] or not (0.0 < T1 < min(held[i], H)):
                    end[q] = np.inf
                    continue
                ex = w1x[i] * T1 + w2x[j] * (H - T1) - gx
                ey = w1y[i] * T1 + w2y[j] * (H - T1) - gy
                end[q] = ex * ex + ey * ey
        ex, ey = w1x[i] * H - gx, w1y[i] * H - gy
        end[n_plans + i] = ex * ex + ey * ey if ok1[i] and held[i] > H else np.inf
    return end


@_jit
def search(f, heading0, fraction0, sx, sy, sc2, box, gx, gy, horizon, firsts, commit, budget):
    """The look-ahead of the module docstring over Feasibility ``f`` (its moving points, step and near static
    points), static offsets (sx, sy) with squared contact distances sc2, the bounds shrunk by r + margin as offsets
    ``box`` (x_lo, y_lo, x_hi, y_hi), the goal's offset (gx, gy), ``horizon`` steps, fixed first-move durations
    ``firsts`` (steps), ``commit`` steps and the one-step choice (heading0, fraction0): (first move's heading,
    fraction, its plan's contact, the one-step choice's best contact, whether it switched, the contact evaluations
    made: none is begun once ``budget`` are made, and a step whose own command's plans could not all be tested
    within it keeps its command)."""
    keep = _thin(f.moving_x, f.moving_y, f.moving_dx, f.moving_dy, f.moving_contact_sq, THIN)
    mx, my = f.moving_x[keep], f.moving_y[keep]
    mdx, mdy, mc2 = f.moving_dx[keep], f.moving_dy[keep], f.moving_contact_sq[keep]
    s, H = f.step, horizon
    n1, n2 = _ACTIONS_1, 2 + HEADINGS_2
    h1, f1, w1x, w1y, w2x, w2y = _moves(heading0, fraction0, math.atan2(gy, gx), s)
    ok1 = np.ones(n1, np.bool_)
    # each first move held to the horizon, and its first static contact (for "up to the wall"): the one-step
    # choice's first, the others only if it has no clear plan
    held = np.full(n1, -np.inf)
    wall = np.full(n1, np.inf)
    nt = firsts.shape[0] + 1
    n_plans = n1 * nt * n2
    T = np.empty(n1 * nt)
    used = _held(0, 1, w1x, w1y, ok1, held, wall, T, firsts, mx, my, mdx, mdy, mc2, sx, sy, sc2, box, 0, budget)
    # the one-step choice stands if a plan holding it >= commit steps stays clear (contact beyond H)
    kept = min(held[0], H)
    for t in range(nt):
        T1 = T[t]
        if kept >= H or not (commit <= T1 < min(held[0], H)):
            continue
        for j in range(n2):
            if used > budget:
                return heading0, fraction0, kept, kept, False, used  # the command's plans untested: it stands
            c = _first_contact(w1x[0] * T1, w1y[0] * T1, w2x[j], w2y[j], mx, my, mdx, mdy, mc2, sx, sy, sc2, box, T1, H)
            used += mx.shape[0] + sx.shape[0]
            if c > H:
                kept = H
                break
    if kept >= H or used > budget:
        return heading0, fraction0, kept, kept, False, used
    U = np.empty((max(n1 - 2, 0), 2))  # the fan: along headings whose full step the one-step swept test allows
    for k in range(2, n1):
        U[k - 2, 0], U[k - 2, 1] = math.cos(h1[k]), math.sin(h1[k])
    static = np.zeros(U.shape[0])
    add_layer_costs(U, f, static, False, False)  # PENALTY where statically infeasible, in one loop (review15)
    for k in range(2, n1):
        ok1[k] = static[k - 2] < PENALTY
    used = _held(1, n1, w1x, w1y, ok1, held, wall, T, firsts, mx, my, mdx, mdy, mc2, sx, sy, sc2, box, used, budget)
    # else the first move of the first clear plan in order of its end's distance to the goal (the one-step
    # choice's own plans included: then it stands); a plan is dropped at its first contact within H
    end = _plan_ends(w1x, w1y, w2x, w2y, ok1, held, T, nt, gx, gy, H)
    for q in np.argsort(end):
        if end[q] == np.inf or used > budget:
            break
        if q >= n_plans:  # a first move held, clear
            i = q - n_plans
        else:
            i = q // (nt * n2)
            T1 = T[q // n2]
            j = q % n2
            c = _first_contact(w1x[i] * T1, w1y[i] * T1, w2x[j], w2y[j], mx, my, mdx, mdy, mc2, sx, sy, sc2, box, T1, H)
            used += mx.shape[0] + sx.shape[0]
            if c <= H:
                continue
        return h1[i], f1[i], H, kept, i != 0, used
    return heading0, fraction0, kept, kept, False, used  # no clear plan: the one-step ranking (and its fallback) decides


def look_ahead(f: Feasibility, static_offsets: np.ndarray, static_dist_sq: np.ndarray, goal_offset: np.ndarray,
               heading: float, fraction: float, r_eff: float, bounds, horizon: int, firsts: np.ndarray,
               commit: int) -> Plans:
    """The look-ahead of the module docstring for one step: ``f`` the step's Feasibility (with its moving points),
    the static points within reach as offsets from the robot with their squared distances, the goal's offset, the
    one-step choice (``heading``, speed ``fraction`` of V), r + margin, the world's bounds, ``horizon``,
    ``firsts`` and ``commit`` in steps."""
    x, y = f.x, f.y
    box = np.array((bounds[0] + r_eff - x, bounds[1] + r_eff - y, bounds[2] - r_eff - x, bounds[3] - r_eff - y))
    sc2 = np.minimum(r_eff * r_eff, static_dist_sq * (1.0 - 1e-9))
    sx, sy = np.ascontiguousarray(static_offsets[:, 0]), np.ascontiguousarray(static_offsets[:, 1])
    h, k, contact, kept, switched, used = search(f, float(heading), float(fraction), sx, sy, sc2, box,
                                           float(goal_offset[0]), float(goal_offset[1]), float(horizon), firsts,
                                           float(commit), BUDGET)
    return Plans(float(h), float(k), float(contact), float(kept), bool(switched), int(used))


def durations(dt: float) -> tuple[np.ndarray, int]:
    """``FIRST_S`` and ``COMMIT_S`` in steps of ``dt`` (at least one step each)."""
    firsts = np.unique([max(1, math.ceil(t / dt - 1e-9)) for t in FIRST_S]).astype(float)
    return firsts, max(1, math.ceil(COMMIT_S / dt - 1e-9))


def warm_up() -> None:
    """Compile (or load) :func:`search` with the argument types :func:`look_ahead` passes."""
    one = np.ones(1)
    f = Feasibility(True, np.zeros((2, 1)), one, one, one * 0.0, one * 0.0, one * 0.0, one * 0.25, 10.0, 0.05, 0.0,
                    0.0, True, -5.0, -5.0, 5.0, 5.0)
    look_ahead(f, np.ones((1, 2)), one * 2.0, np.ones(2), 0.0, 1.0, 0.24, (-5.0, -5.0, 5.0, 5.0), 40, *durations(0.1))

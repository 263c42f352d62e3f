"""Layer ``feasibility`` (ours, not the seed paper's): which headings a step may take, and the fallback.

A heading is infeasible when its swept step (the segment p -> p' grown by r + safety_margin)
touches a static point within one step, when the step relative to a moving point over ``horizon``
steps comes within r + margin of it, or when p' leaves the bounds shrunk by r + margin. A point
already closer than r + margin forbids only the steps that bring it closer still. Infeasible
headings get ``PENALTY`` added to their Eq. 5 cost; when the optimizer found none feasible,
:func:`fallback` searches a dense fan; if moving points make every heading of the fan meet one
within the horizon (the planner's default: 1 s), it takes the statically feasible heading, or the
stop, whose predicted contact comes latest (:func:`escape_order`), or, when even that one meets a mover,
a heading feasible with a quarter of the margin (the squeeze); else (option ``short_steps``) it tries
the fan at half and a quarter of the step, at that speed; else it turns in place or stops.

Beyond the horizon, the look-ahead (:func:`step_cost`, option ``contact_lookahead``) adds to a
feasible heading's cost a term that grows as its predicted contact with a moving point comes sooner
than ``lookahead`` steps: among the feasible headings the robot prefers those that keep it clear
longer, before a disc closing in leaves it no way out (issue 12).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

PENALTY = 1.0e6  # added to the cost of an infeasible heading (Eq. 5 + constraint)
FAN = 144  # headings of the fallback fan
SQUEEZE_SHARE = 0.25  # share of the margin (from static and moving points) a squeeze past a mover keeps
SHORT = (0.5, 0.25)  # fractions of the step at which the fallback tries the fan again (option short_steps)

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


class Feasibility(NamedTuple):
    """One step's feasibility test, as the cost kernel reads it.

    ``near_columns[:, j] = 2·s·(q_j − p)`` for the static points within one step (the cost's first
    columns); the step comes within r + margin of q_j iff ``u · near_columns[:, j] > near_thresholds[j]``.
    """

    enabled: bool  # the layer is on
    near_columns: np.ndarray  # (2, mn)
    near_thresholds: np.ndarray  # (mn,)
    moving_x: np.ndarray  # (k,) moving points' offsets from the robot
    moving_y: np.ndarray
    moving_dx: np.ndarray  # (k,) their motion per step
    moving_dy: np.ndarray
    moving_contact_sq: np.ndarray  # (k,) squared contact distance
    horizon: float  # steps over which moving points are checked
    step: float  # m: V·dt
    x: float  # the robot's position
    y: float
    check_bounds: bool  # the bounds are within a step
    x_lo: float  # the bounds shrunk by r + margin
    y_lo: float
    x_hi: float
    y_hi: float
    lookahead: float = 0.0  # steps: feasible headings meeting a moving point sooner cost more (0 = off)
    lookahead_weight: float = 0.0  # the look-ahead term of a heading whose contact is immediate


@_jit
def swept_thresholds(d, rho2, near_sq, s, r_eff2):
    """The thresholds 2·s·κ of the static points within one step (rho2 < near_sq), in their order.

    The distance from q to the step p -> p' grows with the angle δ between heading and bearing, so
    the step comes within √thr of q iff q·u exceeds κ = the tangent length √(ρ² − thr) when the
    tangent point lies on the step, else (ρ² + s² − thr) / 2s (the end disc). thr = min(r_eff², ρ²)
    (a point already within the margin forbids only coming closer).
    """
    mn = 0
    for i in range(d.shape[0]):
        if rho2[i] < near_sq:
            mn += 1
    K = np.empty(mn)
    j = 0
    for i in range(d.shape[0]):
        if rho2[i] < near_sq:
            thr = min(r_eff2, rho2[i] * (1.0 - 1e-9))
            tangent = math.sqrt(rho2[i] - thr)
            kappa = tangent if tangent <= s else (rho2[i] + s * s - thr) / (2.0 * s)
            K[j] = (2.0 * s) * kappa
            j += 1
    return K


_jit_inline = numba.njit(cache=True, error_model="numpy", nogil=True, inline="always")


@_jit_inline
def static_infeasible(u0, u1, f):
    """Whether the step along (u0, u1) touches a near static point or leaves the shrunk bounds."""
    return _one_heading(u0, u1, f, False, False) >= PENALTY


@_jit_inline
def infeasible(u0, u1, f):
    """Whether the step along (u0, u1) is infeasible (see the module docstring)."""
    return _one_heading(u0, u1, f, True, False) >= PENALTY


@_jit
def contact_time(qx, qy, wx, wy, radius_sq):
    """The earliest time (inf if never) at which a point at (qx, qy) from the robot, the robot moving by (wx, wy)
    relative to it per time unit, comes within sqrt(radius_sq); 0 if it is already within."""
    c = qx * qx + qy * qy - radius_sq
    if c <= 0.0:
        return 0.0
    a = wx * wx + wy * wy
    b = -2.0 * (qx * wx + qy * wy)
    disc = b * b - 4.0 * a * c
    if a > 1e-18 and b < 0.0 and disc >= 0.0:
        return (-b - math.sqrt(disc)) / (2.0 * a)
    return np.inf


@_jit
def moving_contact_steps(v0, v1, f, radius_sq):
    """The earliest time (in steps, inf if never) at which a moving point comes within sqrt(radius_sq) of
    the robot driving at (v0, v1) per step, every point moving on at its estimated velocity."""
    first = np.inf
    for k in range(f.moving_x.shape[0]):
        first = min(first, contact_time(f.moving_x[k], f.moving_y[k], v0 - f.moving_dx[k], v1 - f.moving_dy[k],
                                        radius_sq))
        if first == 0.0:
            break
    return first


@_jit_inline
def step_cost(u0, u1, f):
    """What the layer adds to the Eq. 5 cost of the heading (u0, u1): ``PENALTY`` if it is infeasible, else the
    look-ahead term ``lookahead_weight · (1 − t/lookahead)²`` for a first predicted contact at t < lookahead
    steps (each moving point's contact distance as in :func:`infeasible`), else 0."""
    return _one_heading(u0, u1, f, True, True)


@_jit_inline
def _one_heading(u0, u1, f, moving, lookahead):
    """:func:`add_layer_costs` of the one heading (u0, u1)."""
    U = np.empty((1, 2))
    U[0, 0], U[0, 1] = u0, u1
    out = np.zeros(1)
    add_layer_costs(U, f, out, moving, lookahead)
    return out[0]


@_jit_inline
def add_layer_costs(U, f, out, moving, lookahead):
    """Adds to ``out[i]`` what the layer adds to the cost of the unit heading ``U[i]`` (rows (u0, u1)): ``PENALTY``
    if its step is infeasible (the moving points tested only if ``moving``), else, if ``lookahead``,
    :func:`step_cost`'s look-ahead term, else 0.

    One implementation for a population (cost.population_cost) and for one heading (:func:`step_cost`,
    :func:`infeasible`, :func:`static_infeasible`). The record's arrays are read once, not per heading: in a
    loop over the candidates every read of an array from a record, and every inlined call that passes the
    record or an array, costs its reference count, ~150 ns a candidate (docs/results/performance.md, "Twelfth
    pass")."""
    mx, my, mdx, mdy, mc = f.moving_x, f.moving_y, f.moving_dx, f.moving_dy, f.moving_contact_sq
    near, K = f.near_columns, f.near_thresholds
    h, s, L, w = f.horizon, f.step, f.lookahead, f.lookahead_weight
    bounds, x0, y0, x_lo, y_lo, x_hi, y_hi = f.check_bounds, f.x, f.y, f.x_lo, f.y_lo, f.x_hi, f.y_hi
    km = mx.shape[0] if moving else 0
    for i in range(U.shape[0]):
        u0, u1 = U[i, 0], U[i, 1]
        bad = False
        for k in range(km):  # relative motion over the horizon against each moving point
            wx = h * (s * u0 - mdx[k])
            wy = h * (s * u1 - mdy[k])
            ww = wx * wx + wy * wy + 1e-12
            t = min(max((mx[k] * wx + my[k] * wy) / ww, 0.0), 1.0)
            dx = mx[k] - t * wx
            dy = my[k] - t * wy
            if dx * dx + dy * dy < mc[k]:
                bad = True
                break
        if not bad:
            for q in range(K.shape[0]):  # swept step against the near static points
                if u0 * near[0, q] + u1 * near[1, q] > K[q]:
                    bad = True
                    break
        if not bad and bounds:  # the step's end (hence, the box being convex, the step) leaves the shrunk bounds
            x = x0 + s * u0
            y = y0 + s * u1
            bad = x < x_lo or x > x_hi or y < y_lo or y > y_hi
        if bad:
            out[i] += PENALTY
        elif lookahead:
            term = 0.0
            if L > 0.0 and mx.shape[0] != 0:
                v0, v1 = s * u0, s * u1
                first = L
                for k in range(mx.shape[0]):
                    first = min(first, contact_time(mx[k], my[k], v0 - mdx[k], v1 - mdy[k], mc[k]))
                short = 1.0 - first / L
                term = w * short * short
            out[i] += term


@_jit
def escape_order(headings, f, radius):
    """For each heading at full speed and (last row) for stopping: (statically feasible, steps until a moving
    point comes within the robot's radius, steps until it comes within r + margin), for :func:`fallback`."""
    n = headings.shape[0]
    out = np.empty((n + 1, 3))
    r_eff_sq = f.moving_contact_sq.max() if f.moving_contact_sq.shape[0] else 0.0
    U = np.empty((n, 2))
    for i in range(n):
        U[i, 0], U[i, 1] = math.cos(headings[i]), math.sin(headings[i])
    static = np.zeros(n)
    add_layer_costs(U, f, static, False, False)  # PENALTY where statically infeasible
    for i in range(n + 1):
        if i < n:
            u0, u1 = U[i, 0], U[i, 1]
            out[i, 0] = 0.0 if static[i] >= PENALTY else 1.0
            v0, v1 = f.step * u0, f.step * u1
        else:
            out[i, 0] = 1.0  # standing still touches no static point
            v0 = v1 = 0.0
        out[i, 1] = moving_contact_steps(v0, v1, f, radius * radius)
        out[i, 2] = moving_contact_steps(v0, v1, f, r_eff_sq)
    return out


@_jit
def near_points(columns, offsets, dist_sq, hits, px, py, nsq, s, r_eff2):
    """The swept-step test's (near_columns, near_thresholds): the remembered static points within one step
    (the cost's first columns, rho2 < nsq), then this scan's hits within one step (world coordinates)."""
    K1 = swept_thresholds(offsets, dist_sq, nsq, s, r_eff2)
    mn = K1.shape[0]
    nh = 0
    for i in range(hits.shape[0]):
        hx, hy = hits[i, 0] - px, hits[i, 1] - py
        if hx * hx + hy * hy < nsq:
            nh += 1
    H = np.empty((nh, 2))
    H2 = np.empty(nh)
    j = 0
    for i in range(hits.shape[0]):
        hx, hy = hits[i, 0] - px, hits[i, 1] - py
        h2 = hx * hx + hy * hy
        if h2 < nsq:
            H[j, 0], H[j, 1], H2[j] = hx, hy, h2
            j += 1
    K2 = swept_thresholds(H, H2, nsq, s, r_eff2)
    near = np.empty((2, mn + nh))
    K = np.empty(mn + nh)
    for q in range(mn):
        near[0, q], near[1, q], K[q] = columns[0, q], columns[1, q], K1[q]
    s2 = 2.0 * s
    for q in range(nh):
        near[0, mn + q], near[1, mn + q], K[mn + q] = s2 * H[q, 0], s2 * H[q, 1], K2[q]
    return near, K


_EMPTY = np.zeros(0)
_EMPTY2 = np.zeros((2, 0))


def feasibility(enabled: bool, columns: np.ndarray, offsets: np.ndarray, dist_sq: np.ndarray,
                moving: np.ndarray, moving_velocity: np.ndarray, position: np.ndarray, dt: float, step: float,
                r_eff: float, horizon: int, bounds, hits: np.ndarray = _EMPTY2.T, lookahead: int = 0,
                lookahead_weight: float = 0.0, near: tuple[np.ndarray, np.ndarray] | None = None) -> Feasibility:
    """This step's :class:`Feasibility` (``columns``: the cost's, near static points first; ``near``: the near points
    (:func:`near_points`) if already selected with them (cost.step_columns); ``lookahead``
    steps and ``lookahead_weight``: :func:`step_cost`'s look-ahead term, 0 = off).

    The swept step is tested against the near remembered points *and* against every hit point of this
    scan (``hits``, world coordinates, as sensed): a remembered point is the mean of a cell's hits over
    time and can lie up to a cell behind the surface the robot now faces (issue 12).
    """
    x, y = float(position[0]), float(position[1])
    if not enabled:
        return Feasibility(False, _EMPTY2, _EMPTY, _EMPTY, _EMPTY, _EMPTY, _EMPTY, _EMPTY, 0.0, step, x, y,
                           False, 0.0, 0.0, 0.0, 0.0)
    r_eff2 = r_eff * r_eff
    if near is None:
        near, K = near_points(columns, offsets, dist_sq, hits, x, y, near_sq(step, r_eff), step, r_eff2)
    else:  # selected with the cost's columns (cost.step_columns)
        near, K = near
    if len(moving):
        rel = moving - position
        rx, ry = np.ascontiguousarray(rel[:, 0]), np.ascontiguousarray(rel[:, 1])
        dx, dy = moving_velocity[:, 0] * dt, moving_velocity[:, 1] * dt
        contact = np.minimum(r_eff2, (rel[:, 0] * rel[:, 0] + rel[:, 1] * rel[:, 1]) * (1.0 - 1e-9))
    else:
        rx = ry = dx = dy = contact = _EMPTY
    check = bounds is not None
    xmin, ymin, xmax, ymax = bounds if check else (0.0, 0.0, 0.0, 0.0)
    return Feasibility(True, near, K, rx, ry, dx, dy, contact, float(horizon), step, x, y, check,
                       xmin + r_eff, ymin + r_eff, xmax - r_eff, ymax - r_eff, float(lookahead), float(lookahead_weight))


def near_sq(step: float, r_eff: float) -> float:
    """Squared distance within which a static point can touch this step's swept disc."""
    return (step + r_eff) ** 2


def near_bounds(position: np.ndarray, bounds, step: float, r_eff: float) -> bool:
    """True when a step could reach the world's bounds."""
    xmin, ymin, xmax, ymax = bounds
    m = step + r_eff
    x, y = float(position[0]), float(position[1])  # Python floats: cheaper than numpy scalars, the same arithmetic
    return x - xmin < m or xmax - x < m or y - ymin < m or ymax - y < m


def fallback(fun, origin: float, turn_limit: float | None, mode: str, shorter=None, nominal_speed: float = 0.0,
             tighter=None):
    """No feasible heading among the optimizer's candidates: a dense fan, else the squeeze or the latest contact,
    else the fan at shorter steps, else turn in place, else stop.

    When every heading of the fan is infeasible and moving points are near, the fan's statically
    feasible headings and stopping are ranked by how long the robot stays clear of every moving point
    predicted at its velocity: first of contact (its radius), then of its margin, both capped at the
    horizon, then by Eq. 5; the robot takes the latest contact (mode ``…+evade``, speed 0 if stopping is best).
    If even that one meets a moving point (within its radius) inside the horizon and ``tighter()`` is given (this
    step's cost keeping ``SQUEEZE_SHARE`` of the margin, from static and moving points alike), a heading feasible
    with that smaller margin is taken instead (mode ``…+squeeze``): a lane beside a disc coming head-on that is wide enough for the robot
    but not for its margin (docs/results/stress.md, "What failed, and why", item 4).
    ``shorter(k)``, if given, is this step's cost at ``k`` times the step (Eq. 5 and the feasibility test
    evaluated at k·V·dt): the fan is tried at each k of ``SHORT`` in turn and the best feasible heading taken
    at speed ``k·nominal_speed`` (mode ``…+short``), before turning in place or stopping (issue 12).
    Returns (heading, cost, speed or None, mode).
    """
    lim = math.pi if turn_limit is None else turn_limit
    fan = np.linspace(-lim, lim, FAN, endpoint=turn_limit is not None)[:, None]
    costs = fun(fan)
    i = int(costs.argmin())
    heading, best, speed = float(fan[i, 0]) + origin, float(costs[i]), None
    mode = mode + "+fan"
    f = fun.feasibility
    if best >= PENALTY and f.enabled and len(f.moving_x):
        order = escape_order(fan[:, 0] + origin, f, fun.context.robot_radius)
        h = f.horizon
        eq5 = np.append(costs - PENALTY * (costs >= PENALTY), math.inf)  # stopping: no Eq. 5 value, last in ties
        keys = np.lexsort((eq5, -np.minimum(order[:, 2], h), -np.minimum(order[:, 1], h), -order[:, 0]))
        j = int(keys[0])
        if order[j, 0] and tighter is not None and order[j, 1] < h:  # contact within the horizon all the same
            tight = tighter()
            tight_costs = tight(fan)
            k = int(tight_costs.argmin())
            if tight_costs[k] < PENALTY:
                return float(fan[k, 0]) + origin, float(tight_costs[k]), None, mode.replace("+fan", "+squeeze")
        if order[j, 0]:
            mode = mode.replace("+fan", "+evade")
            if j == FAN:
                return float(origin if turn_limit is not None else heading), best, 0.0, mode
            return float(fan[j, 0]) + origin, float(costs[j]), None, mode
    if best >= PENALTY and shorter is not None:  # a shorter step may pass where the full one cannot
        for k in SHORT:
            short_costs = shorter(k)(fan)
            i = int(short_costs.argmin())
            if short_costs[i] < PENALTY:
                return float(fan[i, 0]) + origin, float(short_costs[i]), k * nominal_speed, mode.replace("+fan", "+short")
    if best >= PENALTY and turn_limit is not None:
        # nothing feasible within this step's turn: turn in place towards the best feasible heading of the
        # whole circle (the world limits the turn rate, so it takes a few steps)
        fan = np.linspace(-math.pi, math.pi, FAN, endpoint=False)[:, None]
        costs = fun(fan)
        i = int(costs.argmin())
        if costs[i] < PENALTY:
            heading, best, speed, mode = float(fan[i, 0]) + origin, float(costs[i]), 0.0, "turn"
    if best >= PENALTY:
        speed, mode = 0.0, "stop"
    return heading, best, speed, mode


def warm_up() -> None:
    """Compile (or load) :func:`escape_order` with the argument types :func:`fallback` passes."""
    one = np.ones(1)
    f = Feasibility(True, np.zeros((2, 1)), one, one, one * 0.0, one * 0.0, one * 0.0, one * 0.25, 2.0, 0.5, 0.0,
                    0.0, True, -5.0, -5.0, 5.0, 5.0)
    escape_order(np.zeros(3), f, 0.4)

"""The seed paper's Eq. 5, for a whole population of candidate headings in one compiled call.

    cost(θ) = α1·dRG(p') + α2 / dRO(p') + α3·|wrap(θ − θ_ref)|            (Eq. 5)

at p' = p + V·dt·(cos θ, sin θ) (Eqs. 1-2): dRG (Eq. 3) the distance from p' to the goal, dRO
(Eq. 4) the clearance from the robot's surface at p' to the nearest obstacle point, clamped to
[0.001, clearance_cap]. With the layer ``feasibility`` an infeasible heading costs ``PENALTY`` more
and a feasible one the contact look-ahead term (feasibility.step_cost). Every Eq. 5 quantity of a
step is derived in :func:`eq5_setup` (and :func:`step_columns`) from the options and the percept, and evaluated in
:func:`eq5`: a change to one term of Eq. 5 is made in cost.py.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from vulturenav.optim.avoa_kernels import Archive, Box, Draws
from vulturenav.optim.avoa_kernels import folded as avoa_folded
from vulturenav.optim.avoa_kernels import step as avoa_step
from vulturenav.planners.metaheuristic.feasibility import Feasibility, add_layer_costs, near_points
from vulturenav.planners.metaheuristic.feasibility import near_sq as near_sq_of

_TWO_PI = 2.0 * math.pi
_jit = numba.njit(cache=True, error_model="numpy", nogil=True)
# inlined into their compiled callers: a call that passes a record of arrays (Eq5Context, Feasibility) costs
# ~0.2-0.4 us (measured), more than Eq. 5 of one heading
_jit_inline = numba.njit(cache=True, error_model="numpy", nogil=True, inline="always")


class Eq5Context(NamedTuple):
    """One step's Eq. 5, as the kernel reads it.

    For a candidate's unit heading u, ``columns_sq[j] − u · columns[:, j]`` is ``|q_j − p'|²`` for
    every obstacle point q_j (the static points within one step first, then the other static
    points, then the moving points predicted one step ahead) and, in the last column, dRG².
    ``contenders`` / ``contenders_sq`` are the same columns without those that can never be the
    nearest (:func:`columns`): :func:`eq5` reads these, the feasibility layer the full ``columns``.
    Built by :func:`eq5_setup` (without the columns) and :func:`with_columns`.
    """

    columns: np.ndarray  # (2, m + 1): 2·s·(q − p) per point; last 2·s·(goal − p)
    columns_sq: np.ndarray  # (m + 1,): |q − p|² + s²; last |goal − p|² + s²
    n_obstacles: int  # m
    contenders: np.ndarray  # (2, k + 1): the columns of the points that can be nearest to some p', in order; goal last
    contenders_sq: np.ndarray  # (k + 1,)
    n_contenders: int  # k (>= 1 when m >= 1)
    search_origin: float  # the optimised variable x is the heading θ = x + search_origin
    heading_ref: float  # θ_ref − π: Eq. 5's |wrap(θ − θ_ref)| = |(θ − heading_ref) mod 2π − π|
    robot_radius: float
    clearance_floor_sq: float  # (r + 0.001)²: dRO ≥ 0.001
    clearance_cap_sq: float  # (r + clearance_cap)²: dRO ≤ clearance_cap
    alpha1: float
    alpha2: float
    alpha3: float
    no_obstacle_term: float  # α2 / clearance_cap, the dRO term with no point in reach
    # with the layer feasibility: its swept test's near points (feasibility.near_points), selected in the same
    # compiled call as the columns (:func:`step_columns`) and handed to feasibility.feasibility; else empty
    swept_columns: np.ndarray = np.zeros((2, 0))
    swept_thresholds: np.ndarray = np.zeros(0)


@_jit
def step_columns(d, rho2, near_sq, mov_pts, mov_vel, p, g, dt, s, hits, r_eff2, swept):
    """:func:`columns` and, with ``swept`` (the layer feasibility), the swept test's near points of the same step
    (feasibility.near_points: the first columns and this scan's ``hits`` within one step, r_eff2 = (r + margin)²)
    in one call: (columns, columns_sq, contenders, contenders_sq, near columns, near thresholds)."""
    B, R, C, CR = columns(d, rho2, near_sq, mov_pts, mov_vel, p, g, dt, s)
    if swept:
        near, K = near_points(B, d, rho2, hits, p[0], p[1], near_sq, s, r_eff2)
    else:
        near, K = np.zeros((2, 0)), np.zeros(0)
    return B, R, C, CR, near, K


@_jit
def columns(d, rho2, near_sq, mov_pts, mov_vel, p, g, dt, s):
    """Eq5Context's (columns, columns_sq, contenders, contenders_sq): static offsets ``d`` (those with
    rho2 < near_sq first, in order), moving points predicted one step ahead, the goal offset ``g``; then
    :func:`contenders` of them."""
    B, R = _all_columns(d, rho2, near_sq, mov_pts, mov_vel, p, g, dt, s)
    C, CR = contenders(B, R)
    return B, R, C, CR


@_jit
def contenders(B, R):
    """The columns (goal last) without those that cannot be the nearest point for any unit heading u.

    Over |u| = 1, ``R_j − u·B_j`` (= |q_j − p'|²) lies in [R_j − |B_j|, R_j + |B_j|]
    = [(ρ_j − s)², (ρ_j + s)²].
    A column whose least value exceeds the smallest greatest value of any column, by a margin (1e-9 of their
    upper ends) far above the rounding of either, is never the minimum, so Eq. 5's min over the rest is the
    same float.
    The kept columns keep their order. In clutter, of a few hundred remembered points within reach, those
    within 2·V·dt of the nearest remain: Eq. 5's inner loop shrinks as much.
    """
    m = R.shape[0] - 1
    lo = np.empty(m)
    hi = np.empty(m)
    top = math.inf
    for j in range(m):
        b = math.sqrt(B[0, j] * B[0, j] + B[1, j] * B[1, j])
        lo[j], hi[j] = R[j] - b, R[j] + b
        top = min(top, hi[j])
    keep = np.empty(m, dtype=np.bool_)
    k = 0
    for j in range(m):
        keep[j] = lo[j] <= top + 1e-9 * (hi[j] + top)  # the rounding of R - u·B is ~1e-16 of R + |B|
        k += keep[j]
    C = np.empty((2, k + 1))
    CR = np.empty(k + 1)
    i = 0
    for j in range(m):
        if keep[j]:
            C[0, i], C[1, i], CR[i] = B[0, j], B[1, j], R[j]
            i += 1
    C[0, k], C[1, k], CR[k] = B[0, m], B[1, m], R[m]
    return C, CR


@_jit
def _all_columns(d, rho2, near_sq, mov_pts, mov_vel, p, g, dt, s):
    """Every column of Eq5Context (see :func:`columns`)."""
    nd = d.shape[0]
    k = mov_pts.shape[0]
    cols = nd + k + 1
    B = np.empty((2, cols))
    R = np.empty(cols)
    s2 = 2.0 * s
    ss = s * s
    mn = 0
    for i in range(nd):
        if rho2[i] < near_sq:
            mn += 1
    j_near, j_far = 0, mn
    for i in range(nd):
        if rho2[i] < near_sq:
            j = j_near
            j_near += 1
        else:
            j = j_far
            j_far += 1
        B[0, j] = s2 * d[i, 0]
        B[1, j] = s2 * d[i, 1]
        R[j] = rho2[i] + ss
    for i in range(k):
        qx = (mov_pts[i, 0] - p[0]) + mov_vel[i, 0] * dt
        qy = (mov_pts[i, 1] - p[1]) + mov_vel[i, 1] * dt
        B[0, nd + i] = s2 * qx
        B[1, nd + i] = s2 * qy
        R[nd + i] = (qx * qx + qy * qy) + ss
    B[0, cols - 1] = s2 * g[0]
    B[1, cols - 1] = s2 * g[1]
    R[cols - 1] = (g[0] * g[0] + g[1] * g[1]) + ss
    return B, R


class ColumnsInputs(NamedTuple):
    """One step's arguments of :func:`step_columns`, in its order (what Eq5Context's columns are computed from)."""

    offsets: np.ndarray  # (n, 2) static points minus the robot's position
    dist_sq: np.ndarray  # (n,) their squared distances
    near_sq: float  # feasibility's near points (rho2 < near_sq) first; 0 without the layer
    moving: np.ndarray  # (k, 2) moving points
    moving_velocity: np.ndarray  # (k, 2)
    position: np.ndarray  # (2,)
    goal_offset: np.ndarray  # (2,) goal − position
    dt: float
    step: float  # V·dt (times the fallback's fraction)
    hits: np.ndarray  # (h, 2) this scan's hit points
    r_eff2: float  # (r + margin)²
    swept: bool  # the layer feasibility: select its near points too


_NO_COLUMNS, _NO_VALUES = np.zeros((2, 0)), np.zeros(0)  # a context's columns before they are computed


def eq5_setup(options, percept, position: np.ndarray, goal_offset: np.ndarray, heading: float, search_origin: float,
              step_len: float, dt: float, robot_radius: float, escaping: bool = False, *, margin: float,
              alpha3: float, escape_alpha2: float) -> tuple[ColumnsInputs, Eq5Context]:
    """One step's :class:`Eq5Context` without its columns (empty, to be filled in by :func:`with_columns` from
    :func:`step_columns` of the returned inputs), from the planner's options and resolved weights, and the percept
    (``goal_offset``: the goal minus the position, float).

    ``margin``, ``alpha3`` and ``escape_alpha2`` are the planner's resolved values (its options may leave
    them to scale-aware defaults, docs/planner.md); α1, α2, clearance_cap and heading_term come from ``options``.
    """
    o, r = options, robot_radius
    g = goal_offset
    near_sq = near_sq_of(step_len, r + margin) if o.feasibility else 0.0  # feasibility's points first
    inputs = ColumnsInputs(percept.static_offsets, percept.static_dist_sq, near_sq, percept.moving,
                           percept.moving_velocity, position, g, dt, step_len, percept.hits,
                           (r + margin) * (r + margin), o.feasibility)
    cap_sq = (r + o.clearance_cap) ** 2
    alpha2 = escape_alpha2 if escaping else o.alpha2
    ref = heading if o.heading_term == "turn" else math.atan2(g[1], g[0])  # Eq. 5's θ_ref (Eq. 6 with "bearing")
    B, R = _NO_COLUMNS, _NO_VALUES
    return inputs, Eq5Context(  # by position, in the fields' order (by keyword costs 0.6 us more a step)
        B, R, -1, B, R, -1,  # columns, columns_sq, n_obstacles, contenders, contenders_sq, n_contenders: not yet
        search_origin, ref - math.pi, r, (r + 1e-3) ** 2, cap_sq,  # heading_ref, robot_radius, clearance floor², cap²
        o.alpha1, alpha2, alpha3, alpha2 / (cap_sq ** 0.5 - r),  # no_obstacle_term
        B, R)  # swept_columns, swept_thresholds: not yet


@_jit_inline
def with_columns(c, B, R, C, CR, near, K):
    """The context ``c`` with this step's columns (:func:`step_columns`' outputs); called from Python as
    ``with_columns.py_func``."""
    return Eq5Context(B, R, R.shape[0] - 1, C, CR, CR.shape[0] - 1, c.search_origin, c.heading_ref,
                      c.robot_radius, c.clearance_floor_sq, c.clearance_cap_sq, c.alpha1, c.alpha2, c.alpha3,
                      c.no_obstacle_term, near, K)


@_jit_inline
def with_near(f, near, K):
    """The feasibility test ``f`` with the swept test's near points (feasibility.near_points) if the layer is on;
    called from Python as ``with_near.py_func``."""
    if not f.enabled:
        return f
    return Feasibility(f.enabled, near, K, f.moving_x, f.moving_y, f.moving_dx, f.moving_dy, f.moving_contact_sq,
                       f.horizon, f.step, f.x, f.y, f.check_bounds, f.x_lo, f.y_lo, f.x_hi, f.y_hi, f.lookahead,
                       f.lookahead_weight)


@_jit_inline
def eq5(u0, u1, th, B, R, m, c):
    """Eq. 5 of one heading th with unit vector (u0, u1); ``B``, ``R``, ``m``: the context ``c``'s contenders,
    contenders_sq and n_contenders, read once by the caller for a whole population (an array read from a record
    in the candidate's loop costs ~100-200 ns a candidate, its reference count: docs/results/performance.md,
    "Eleventh pass")."""
    # the columns that can be nearest (m of them, the goal's last): their min is the min over every column
    e = R[m] - (u0 * B[0, m] + u1 * B[1, m])
    cost = c.alpha1 * math.sqrt(max(e, 0.0))  # α1·dRG (Eq. 3)
    if m > 0:
        cmin = math.inf
        for q in range(m):
            cmin = min(cmin, R[q] - (u0 * B[0, q] + u1 * B[1, q]))
        clear = min(max(cmin, c.clearance_floor_sq), c.clearance_cap_sq)
        clear = math.sqrt(clear) - c.robot_radius  # dRO (Eq. 4), saturated
        cost += c.alpha2 / clear
    else:
        cost += c.no_obstacle_term
    turn = (th - c.heading_ref) % _TWO_PI - math.pi
    cost += c.alpha3 * abs(turn)  # Eq. 5
    return cost


@_jit_inline
def population_cost(X, c, f, th_out, cost_out):
    """Costs of the candidates X[:, 0] (offsets from c.search_origin) into cost_out, their headings into th_out."""
    # with no moving point, no near point and the bounds out of reach every heading is feasible: the test is
    # skipped (a call of it costs ~0.1 us, as much as Eq. 5)
    test = f.enabled and (f.moving_x.shape[0] > 0 or f.near_thresholds.shape[0] > 0 or f.check_bounds)
    B, R, m = c.contenders, c.contenders_sq, c.n_contenders  # once, not per candidate (eq5)
    n = X.shape[0]
    U = np.empty((n if test else 0, 2))  # the unit headings, for the layer's test of the whole population
    for i in range(n):
        th = X[i, 0] + c.search_origin
        u0 = math.cos(th)  # Eqs. 1-2: p' = p + V·dt·u
        u1 = math.sin(th)
        cost_out[i] = eq5(u0, u1, th, B, R, m, c)
        th_out[i] = th
        if test:
            U[i, 0], U[i, 1] = u0, u1
    if test:  # PENALTY if infeasible, else the contact look-ahead (feasibility.step_cost), the record read once
        add_layer_costs(U, f, cost_out, True, True)


@_jit
def avoa_on_eq5(X0, archive, draws, box, p_best1, history, unit, c, f):
    """Every AVOA iteration on this cost in one call, from population X0 (with ``unit``, uniforms in [0, 1) that
    are first mapped into the box as ``optim.initial_population`` does: x · (ub − lb) + lb): the draws folded,
    then pops[t] is evaluated into costs[t] (the headings into headings[t]) and moved into pops[t+1]. The records
    (an avoa_kernels Archive, Draws and Box, the Eq5Context and the Feasibility) come as plain tuples (numba types
    a namedtuple argument in Python, ~0.3 us a field).

    Returns (the first iteration whose costs hold a NaN, else -1; logs: the headings logs[0], the costs logs[1],
    each (T·n,), iteration t's at t·n:(t+1)·n). On a NaN, X0 is overwritten with the population of that
    iteration (every array returned costs ~0.7 us warm: its box and its free; the population is read only then).
    """
    return _avoa_run(X0, Archive(*archive), Draws(*draws), Box(*box), p_best1, history, unit, Eq5Context(*c),
                     Feasibility(*f))


@_jit
def avoa_on_step(X0, archive, draws, box, p_best1, history, unit, inputs, c, f):
    """:func:`avoa_on_eq5` with the step's columns computed first in the same call (one crossing the fewer):
    ``inputs`` a ColumnsInputs, ``c`` and ``f`` the context and feasibility test without them (:func:`eq5_setup`),
    all as plain tuples."""
    B, R, C, CR, near, K = step_columns(*inputs)
    return _avoa_run(X0, Archive(*archive), Draws(*draws), Box(*box), p_best1, history, unit,
                     with_columns(Eq5Context(*c), B, R, C, CR, near, K), with_near(Feasibility(*f), near, K))


@_jit_inline
def _avoa_run(X0, archive, draws, box, p_best1, history, unit, c, f):
    """The body of :func:`avoa_on_eq5`, on records."""
    block = avoa_folded(draws, box, p_best1)
    T = history.shape[0]
    n, d = X0.shape
    pops = np.empty((T, n, d))
    pops[0] = X0
    if unit:
        for k in range(d):
            span = box.upper[k] - box.lower[k]
            for i in range(n):
                x = pops[0, i, k] * span
                pops[0, i, k] = x + box.lower[k]
    logs = np.empty((2, T * n))
    th_log, cost_log = logs[0], logs[1]
    bad = -1
    for t in range(T):
        costs = cost_log[t * n:(t + 1) * n]
        population_cost(pops[t], c, f, th_log[t * n:(t + 1) * n], costs)
        move = t != T - 1
        Y = pops[t + 1] if move else pops[t]
        if not avoa_step(pops[t], costs, archive, block, t, box, move, Y):
            bad = t
            X0[:] = pops[t]
            break
        history[t] = archive.values[0]
    return bad, logs


class PopulationCost:
    """``fun(X) -> costs`` of a population for ``vulturenav.optim.minimize``; logs (headings, costs) if asked.

    Built from :func:`eq5_setup`'s ``inputs`` and column-less ``context`` (and a Feasibility whose near points
    are still empty): the columns are computed on first use of ``fun(X)``, ``.context`` or ``.feasibility``,
    or, by the ``avoa_fused`` hook that lets AVOA run every iteration, cost included, in one compiled call,
    inside that call.
    """

    def __init__(self, inputs: ColumnsInputs, context: Eq5Context, feasible: Feasibility, log: list | None):
        self.inputs, self._context, self._feasibility, self.log = inputs, context, feasible, log
        self.search_origin = context.search_origin
        self._filled = False

    def _fill(self) -> None:
        """Compute the step's columns (once) into the context and the feasibility test."""
        if not self._filled:
            B, R, C, CR, near, K = step_columns(*self.inputs)
            self._context = with_columns.py_func(self._context, B, R, C, CR, near, K)
            self._feasibility = with_near.py_func(self._feasibility, near, K)
            self._filled = True

    @property
    def context(self) -> Eq5Context:
        """This step's Eq5Context, columns included."""
        self._fill()
        return self._context

    @property
    def feasibility(self) -> Feasibility:
        """This step's Feasibility, near points included."""
        self._fill()
        return self._feasibility

    def __call__(self, X: np.ndarray) -> np.ndarray:
        self._fill()
        n = X.shape[0]
        th, cost = np.empty(n), np.empty(n)
        population_cost(X, self._context, self._feasibility, th, cost)
        if self.log is not None:
            self.log.append((th, cost))
        return cost

    def avoa_fused(self, X0, archive, draws, box, p_best1, history, unit=False):
        """All of AVOA's iterations from population X0 (``unit``: uniforms to map into the box first) and their
        draws (records of vulturenav.optim.avoa_kernels): (the first iteration whose costs hold a NaN, else -1;
        then that iteration's population (in X0) and costs)."""
        if self._filled:
            bad, logs = avoa_on_eq5(X0, tuple(archive), tuple(draws), tuple(box), p_best1, history, unit,
                                    tuple(self._context), tuple(self._feasibility))
        else:  # the columns computed in the same compiled call
            bad, logs = avoa_on_step(X0, tuple(archive), tuple(draws), tuple(box), p_best1, history, unit,
                                     tuple(self.inputs), tuple(self._context), tuple(self._feasibility))
        if self.log is not None:
            self.log.append((logs[0], logs[1]))
        n = X0.shape[0]
        return bad, X0, (logs[1][bad * n:(bad + 1) * n] if bad >= 0 else None)

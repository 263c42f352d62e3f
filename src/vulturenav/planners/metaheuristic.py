"""The seed paper's online planner: one heading per step by minimising Eq. 5 with a metaheuristic.

Abed, M. S., Lutfy, O. F., Al-Doori, Q. F. (2022). Online path planning of mobile robots based on
African Vultures Optimization Algorithm in unknown environments. Journal Européen des Systèmes
Automatisés 55(3). https://doi.org/10.18280/jesa.550313

Two phases per step, as in the paper (Sec. 4, Fig. 5):

* sensing (tracking.py): lidar hits become obstacle points, clustered, associated with the last
  step's clusters and classified static or moving; static points go to a bounded memory
  (_memory.py) so that an obstacle seen once is avoided even when out of view;
* path calculation: with nothing sensed nearby, head straight for the target; otherwise minimise

      cost(θ) = α1·dRG(p') + α2 / dRO(p') + α3·|wrap(θ − θ_ref)|            (Eq. 5)

  at p' = p + V·dt·(cos θ, sin θ) (Eqs. 1–2) with the configured optimizer (AVOA by default).
  dRG (Eq. 3) is the distance from p' to the goal, dRO (Eq. 4) the clearance from the robot's
  surface at p' to the nearest remembered static point or predicted moving point, saturated at
  ``clearance_cap``; θ_ref is the current heading ("turn", default) or the goal bearing (Eq. 6,
  "bearing"). A heading whose swept step would touch a known obstacle (moving ones over
  ``horizon`` steps) or leave the bounds is infeasible and never chosen while a feasible one exists.

Local minima (escape.py): a progress monitor and a map-based escape mode; ``escape="none"`` is the
paper's bare method. Departures from the paper are listed in docs/planner.md.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from vulturenav.core import Command, Observation, Task
from vulturenav.planners._memory import StaticMemory, carve, sense_kernels
from vulturenav.planners.base import (
    Planner,
    PlannerOptionError,
    PlannerOptions,
    register,
)
from vulturenav.planners.escape import EscapeMode, MapGuidance, ProgressMonitor
from vulturenav.planners.tracking import Tracker

PENALTY = 1.0e6  # added to the cost of an infeasible heading (Eq. 5 + constraint)
_TWO_PI = 2.0 * math.pi
_PRESETS = {  # preset -> (pop_size, iterations, search bounds, search frame)
    "default": (10, 10, (-math.pi, math.pi), "target"),
    "paper": (10, 10, (-5.0, 5.0), "world"),  # Table 1: 10 agents, 10 iterations, dimension 1, [-5, 5]
}


class MetaheuristicOptions(PlannerOptions):
    """Options of the metaheuristic planners (avoa, apso, pso, gwo, wdo, grid)."""

    preset: Literal["default", "paper"] = Field("default", description="'paper' = Table 1: 10 agents, 10 iterations, θ in [-5, 5] rad")
    optimizer: str | None = Field(None, description="vulturenav.optim method name; None = the planner's own")
    optimizer_options: dict[str, Any] = Field(default_factory=dict, description="extra options for the optimizer")
    pop_size: int | None = Field(None, ge=2, description="search agents (None = preset)")
    iterations: int | None = Field(None, ge=1, description="optimizer iterations (None = preset)")
    search_bounds: tuple[float, float] | None = Field(None, description="bounds of the search variable (rad; None = preset)")
    search_frame: Literal["target", "world"] | None = Field(None, description="variable = offset from the goal bearing, or the world heading (None = preset)")
    alpha1: float = Field(1.0, ge=0, description="Eq. 5 weight of dRG (distance to the goal)")
    alpha2: float = Field(2.0, ge=0, description="Eq. 5 weight of 1/dRO (inverse clearance)")
    alpha3: float = Field(0.06, ge=0, description="Eq. 5 weight of the heading term")
    heading_term: Literal["turn", "bearing"] = Field("turn", description="α3 term: |θ - current heading| or |θ - goal bearing| (Eq. 6)")
    clearance_cap: float = Field(1.5, gt=0, description="dRO saturates here (m): farther points do not matter")
    safety_margin: float = Field(0.1, ge=0, description="clearance (m) kept beyond the robot's radius in the feasibility test")
    horizon: int = Field(2, ge=1, description="steps over which moving obstacles are checked for contact")
    memory: bool = Field(True, description="layer: remember static points (grid with carving); off = the current scan's points only")
    feasibility: bool = Field(True, description="layer: swept-step, bounds and moving-contact filter with the fallback fan and stop/turn")
    tracking: bool = Field(True, description="layer: associate clusters, estimate velocities, predict moving points; off = the paper's static/moving test only")
    intercept: bool = Field(False, description="layer: aim at the predicted interception point of a moving target")
    escape: Literal["map", "none"] = Field("map", description="layer: local-minimum escape: 'map' (free-space-assumption path) or 'none'")
    stall_steps: int = Field(16, ge=1, description="steps without progress that count as trapped")
    stall_gain: float = Field(0.25, ge=0, description="progress (m) that resets the stall counter")
    leave_gain: float = Field(0.5, ge=0, description="leave escape when this much closer (m) than when trapped")
    escape_alpha2: float = Field(0.1, ge=0, description="α2 while escaping: the path leads, feasibility keeps the robot safe (narrow doors)")
    lookahead: float = Field(2.0, gt=0, description="distance (m) of the escape sub-goal along the path")
    replan_every: int = Field(20, ge=1, description="while escaping, replan at least this often (steps) when the map changed")
    plan_cell: float = Field(0.4, gt=0, description="cell (m) of the escape's path grid")
    memory_cell: float = Field(0.2, gt=0, description="cell (m) of the static-point memory")
    record: bool = Field(True, description="put the evaluated candidates and costs in Command.info")
    engine: Literal["auto", "numpy", "numba"] = Field("auto", description="cost (and AVOA) evaluation: compiled by numba when installed ('auto'), or numpy")


class _Context:
    """Per-step arrays the vectorised cost needs (built once per step, read by every call)."""

    __slots__ = (
        "B",
        "K",
        "R",
        "a2",
        "a3",
        "base",
        "bounds",
        "hi2",
        "lo2",
        "log",
        "m",
        "mn",
        "horizon",
        "mov",
        "pos",
        "r",
        "r_eff",
        "r_eff2",
        "ref",
        "s",
    )


class MetaheuristicPlanner(Planner):
    """The seed paper's planner: Eq. 5 minimised over the heading by a metaheuristic, each step.

    After ``reset``, ``self.minimizer`` is the function each optimising step calls, with the
    signature of ``vulturenav.optim.minimize``; replace it to plug in another optimizer library or to
    watch every step's optimisation (``vulturenav inspect`` and ``benchmarks/planners.py`` do).
    """

    name: ClassVar[str] = "metaheuristic"
    method: ClassVar[str] = "avoa"
    description: ClassVar[str] = "Eq. 5 heading optimisation (seed paper)"
    Options = MetaheuristicOptions

    # ------------------------------------------------------------------ episode
    def reset(self, task: Task, rng: np.random.Generator | None = None) -> None:
        """Start an episode: fresh memory, tracker, escape state."""
        super().reset(task, rng)
        o = self.options
        pop, its, bounds, frame = _PRESETS[o.preset]
        self.pop_size = o.pop_size or pop
        self.iterations = o.iterations or its
        lo, hi = o.search_bounds or bounds
        if not hi > lo:
            raise PlannerOptionError(f"planner '{self.name}': option 'search_bounds': need lo < hi, got ({lo}, {hi})")
        self.search_bounds = [(float(lo), float(hi))]
        self.frame = o.search_frame or frame
        lim = None if task.max_turn_rate is None else task.max_turn_rate * task.dt
        self.turn_limit = lim if lim is not None and lim < math.pi else None  # search the reachable headings only
        self.method_name = o.optimizer or self.method
        self.minimizer = _resolve_optimizer(self.name, self.method_name)
        self.compiled = _use_compiled(self.name, o.engine)
        self.optimizer_options = dict(o.optimizer_options)
        if o.engine != "auto" and "engine" in _optimizer_options(self.method_name):
            self.optimizer_options.setdefault("engine", o.engine)  # one switch for the whole planner
        self.step_len = task.speed * task.dt
        self.r = task.robot_radius
        self.r_eff = task.robot_radius + o.safety_margin
        self.reach = self.step_len + self.r_eff + o.clearance_cap  # points beyond cannot change the cost
        self._build_sensing(task)
        self._build_escape(task)
        self._coasting = (np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, int))
        self._rel = None
        self.prev_target = np.asarray(task.target, dtype=float).copy()
        self.target_vel = np.zeros(2)
        self._U = np.empty((self.pop_size, 2))

    def _build_sensing(self, task: Task) -> None:
        """The static memory and the tracker, their thresholds scaled by the sensor's noise."""
        noise, pad = task.sensor.noise_std, 1.0
        self.memory = StaticMemory(task.bounds, self.options.memory_cell, pad=pad, compiled=self.compiled)
        self.tracker = Tracker(
            task.bounds, task.dt, gap=max(0.6, 4.0 * noise), history_cell=max(0.15, 1.5 * noise),
            gate=2.0 * task.speed * task.dt + 0.5, speed_threshold=0.25 * task.speed, pad=pad,
            compiled=self.compiled, associate=self.options.tracking)
        self.carve_margin = 0.2 + 3.0 * noise
        self.keep_memory = self.options.memory or self.options.escape == "map"  # the escape plans on it
        self.full_circle = task.sensor.fov_deg >= 360.0
        # _sense's own array work in numba kernels too, the same bits (_sense_kernels.py)
        self._kernels_sense = sense_kernels() if self.compiled else None
        self._kernels_cost = _cost_kernels() if self.compiled else None

    def _build_escape(self, task: Task) -> None:
        """The progress monitor and the map-based escape (None with escape='none')."""
        o = self.options
        self.escape = None
        if o.escape == "map":
            guidance = MapGuidance(task.bounds, self.memory.cell, (self.memory.x0, self.memory.y0),
                                   o.plan_cell, task.robot_radius)
            monitor = ProgressMonitor(o.stall_steps, o.stall_gain)
            self.escape = EscapeMode(guidance, monitor, o.leave_gain, o.lookahead, replan_every=o.replan_every)
            self.escape.reset(float(np.hypot(*(task.target - task.start))))

    # ------------------------------------------------------------------ one step
    def plan(self, observation: Observation) -> Command:
        """Sensing phase, then path calculation (straight, optimise, escape or give up)."""
        if self.task is None:
            raise RuntimeError("plan() called before reset()")
        obs, o = observation, self.options
        p = obs.position
        static_pts, mov_pts, mov_vel = self._sense(obs)
        target = obs.target
        shift = math.hypot(target[0] - self.prev_target[0], target[1] - self.prev_target[1])
        self.target_vel = 0.5 * self.target_vel + 0.5 * (target - self.prev_target) / self.task.dt
        self.prev_target = target.copy()
        goal = self._intercept(p, target) if o.intercept else target
        mode = "optimize"
        if self.escape is not None:
            self.escape.update(math.hypot(target[0] - p[0], target[1] - p[1]), shift)
            if self.escape.active:
                sub = self.escape.goal(lambda: self.memory.occupied(obs.step), self.memory.version,
                                       obs.step, p, target, self._seen)
                if sub is None:
                    return Command(heading=obs.heading, speed=0.0, give_up=True,
                                   info={"mode": "gave_up", "path": self.escape.guidance.path})
                goal, mode = sub, "escape"
        near_bounds = o.feasibility and self._near_bounds(p)
        if not len(static_pts) and not len(mov_pts) and not near_bounds:
            d = goal - p
            info = {"mode": "straight", "goal": goal, "escape": mode == "escape"} if o.record else None
            return Command(heading=math.atan2(d[1], d[0]), info=info)
        return self._optimize(obs, p, goal, static_pts, mov_pts, mov_vel, near_bounds, mode)

    # ------------------------------------------------------------------ sensing phase
    def _sense(self, obs: Observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cluster and classify the scan, update the memory; return nearby static and moving points."""
        p = obs.position
        kern = self._kernels_sense
        if kern is not None:
            beams, pts = kern.hit_points(obs.hit, obs.angles, obs.ranges, p[0], p[1])
        else:
            beams = np.flatnonzero(obs.hit)
        any_moving = False
        if len(beams):
            if kern is None:
                a, r = obs.angles[beams], obs.ranges[beams]
                pts = np.column_stack((p[0] + r * np.cos(a), p[1] + r * np.sin(a)))
            cl = self.tracker.update(pts, beams, len(obs.angles), self.full_circle)
            moving = cl.point_moving
            any_moving = moving.any()
            self._seen = pts[~moving] if any_moving else pts
            if self.keep_memory:
                self.memory.add(self._seen, obs.step)
        else:
            self._seen = np.zeros((0, 2))
            self.tracker.update(np.zeros((0, 2)), beams, len(obs.angles), self.full_circle)
        mem, cells = self.memory.query(p, self.reach, obs.step) if self.keep_memory else (self._seen, None)
        self._rel = None
        if not self.options.memory:  # the cost sees this scan's static points only (the memory serves the escape)
            mem, cells = self._seen, None
            if len(mem):
                rel = mem - p
                rho2 = rel[:, 0] * rel[:, 0] + rel[:, 1] * rel[:, 1]
                keep = rho2 < self.reach * self.reach
                mem, rel, rho2 = mem[keep], rel[keep], rho2[keep]
                self._rel = (mem, rel, rho2)
        elif len(mem) and kern is not None:  # carve and keep as below, in one compiled call
            rel = mem - p
            cut_cells, mem, rel, rho2 = kern.carve_keep(
                mem, cells, rel, np.arctan2(rel[:, 1], rel[:, 0]), obs.angles[0], obs.angles[-1], obs.ranges,
                self.task.sensor.range, self.carve_margin, self.full_circle, self.reach)
            if len(cut_cells):
                self.memory.clear(cut_cells)
            self._rel = (mem, rel, rho2)
        elif len(mem):
            cut, rel, dist = carve(mem, p, obs.angles, obs.ranges, self.task.sensor.range, self.carve_margin,
                                   self.full_circle)
            if cut.any():
                self.memory.clear(cells[cut])
            keep = dist < self.reach
            keep &= ~cut
            mem, rel, dist = mem[keep], rel[keep], dist[keep]
            self._rel = (mem, rel, dist * dist)  # reused by _context for these very points
        mpts = pts[moving] if any_moving else np.zeros((0, 2))
        mvel = cl.velocity[cl.labels[moving]] if any_moving else np.zeros((0, 2))
        if not self.full_circle and self.options.tracking:
            mpts, mvel = self._coast(obs, mpts, mvel)
        if len(mpts):
            d = mpts - p
            # a moving point matters if it can come within reach during the horizon
            span = self.reach + np.hypot(mvel[:, 0], mvel[:, 1]) * self.task.dt * self.options.horizon
            keep = np.hypot(d[:, 0], d[:, 1]) < span
            return mem, mpts[keep], mvel[keep]
        return mem, np.zeros((0, 2)), np.zeros((0, 2))

    def _coast(self, obs: Observation, mpts: np.ndarray, mvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Carry moving points that left a limited field of view forward at their velocity (8 steps)."""
        prev, vel, age = self._coasting
        if len(prev):
            prev = prev + vel * self.task.dt
            rel = np.arctan2(prev[:, 1] - obs.position[1], prev[:, 0] - obs.position[0]) - obs.heading
            unseen = np.abs((rel + math.pi) % _TWO_PI - math.pi) > math.radians(self.task.sensor.fov_deg) / 2
            keep = unseen & (age < 8)
            prev, vel, age = prev[keep], vel[keep], age[keep] + 1
        self._coasting = (np.concatenate((mpts, prev)), np.concatenate((mvel, vel)),
                          np.concatenate((np.zeros(len(mpts), int), age)))
        return self._coasting[0], self._coasting[1]

    def _near_bounds(self, p: np.ndarray) -> bool:
        """True when a step could reach the world's bounds."""
        xmin, ymin, xmax, ymax = self.task.bounds
        m = self.step_len + self.r_eff
        return p[0] - xmin < m or xmax - p[0] < m or p[1] - ymin < m or ymax - p[1] < m

    def _intercept(self, p: np.ndarray, target: np.ndarray) -> np.ndarray:
        """The predicted interception point of a target moving at its estimated velocity."""
        d = target - p
        v = self.target_vel
        V = self.task.speed
        a = float(v @ v) - V * V
        b = 2.0 * float(d @ v)
        c = float(d @ d)
        if abs(a) < 1e-9:
            tau = -c / b if b < 0 else math.inf
        else:
            disc = b * b - 4 * a * c
            if disc < 0:
                return target
            roots = np.array([(-b - math.sqrt(disc)) / (2 * a), (-b + math.sqrt(disc)) / (2 * a)])
            roots = roots[roots > 0]
            tau = float(roots.min()) if len(roots) else math.inf
        if not math.isfinite(tau):
            return target
        tau = min(tau, 2.0 * math.sqrt(c) / V)
        return target + v * tau

    # ------------------------------------------------------------------ path calculation phase
    def _context(self, obs, p, goal, static_pts, mov_pts, mov_vel, near_bounds, escaping=False) -> _Context:
        """Precompute, for this step, every array the population cost reads.

        One matrix product ``U @ B`` (U: the candidates' unit headings) gives, for every column q
        of B, ``|q - p'|²`` as ``R - U @ B``: the columns are the static points (those within one
        step first), the moving points at their predicted position, and the goal scaled by α1²
        (so that its square root is α1·dRG directly).
        """
        o, ctx = self.options, _Context()
        s = self.step_len
        if self._rel is not None and self._rel[0] is static_pts:
            _, d, rho2 = self._rel  # computed by _sense
        else:
            d = static_pts - p
            rho2 = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
        g = goal - p
        gb = math.atan2(g[1], g[0])
        a1sq = o.alpha1 * o.alpha1
        r_last = a1sq * (float(g @ g) + s * s)
        ctx.mov, ctx.horizon = None, float(o.horizon)
        near2 = (s + self.r_eff) ** 2 if o.feasibility else 0.0  # no swept-step test without the layer
        if self.compiled:  # the same arrays, bit for bit, in one compiled call (_cost_kernel.py)
            ctx.B, ctx.R, ctx.K, rows, mn = self._kernels_cost.context_arrays(
                d, rho2, mov_pts, mov_vel, p, g, self.task.dt, s, near2, a1sq,
                self.r_eff * self.r_eff, r_last)
            if len(mov_pts) and o.feasibility:
                ctx.mov = rows
        else:
            mn = self._numpy_context_arrays(ctx, d, rho2, mov_pts, mov_vel, p, g, a1sq, r_last, near2)
        ctx.m, ctx.mn, ctx.s = len(ctx.R) - 1, mn, s
        ctx.r = self.r
        ctx.lo2, ctx.hi2 = (self.r + 1e-3) ** 2, (self.r + o.clearance_cap) ** 2
        ctx.r_eff, ctx.r_eff2 = self.r_eff, self.r_eff * self.r_eff
        ctx.base = obs.heading if self.turn_limit is not None else (gb if self.frame == "target" else 0.0)
        ctx.ref = (obs.heading if o.heading_term == "turn" else gb) - math.pi
        ctx.pos = p
        ctx.bounds = self.task.bounds if near_bounds else None
        ctx.a2, ctx.a3 = (o.escape_alpha2 if escaping else o.alpha2), o.alpha3
        ctx.log = [] if o.record else None
        return ctx

    def _numpy_context_arrays(self, ctx, d, rho2, mov_pts, mov_vel, p, g, a1sq, r_last, near2) -> int:
        """ctx.B, ctx.R, ctx.K and the moving points' rows with numpy; returns mn (see _context)."""
        s = self.step_len
        near = rho2 < near2
        mn = int(np.count_nonzero(near))
        if 0 < mn < len(d):
            order = np.argsort(~near, kind="stable")
            d, rho2 = d[order], rho2[order]
        qm = mov_pts - p + mov_vel * self.task.dt  # moving points, predicted one step ahead
        cols = np.concatenate((d, qm, a1sq * g[None, :]))
        ctx.B = (2.0 * s) * cols.T
        nd, nq = len(d), len(qm)
        ctx.R = R = np.empty(nd + nq + 1)  # |q - p|² + s² per column (see the docstring)
        np.add(rho2, s * s, out=R[:nd])
        if nq:
            np.add((qm * qm).sum(axis=1), s * s, out=R[nd:-1])
        R[-1] = r_last
        # a point already closer than r + margin (noise, a moving obstacle that came close) must not
        # forbid every heading: then a step is infeasible only if it brings the point closer still
        thr = np.minimum(self.r_eff * self.r_eff, rho2[:mn] * (1.0 - 1e-9))
        # The distance from a point q to the step p→p' grows with the angle δ between the heading
        # and q's bearing, so the step comes within √thr of q iff cos δ > cos β, i.e. iff the
        # projection q·u exceeds κ = ρ·cos β: the tangent length √(ρ² − thr) when the tangent
        # point lies on the step, else (ρ² + s² − thr) / 2s (the end disc). In units of U @ B: 2s·κ.
        tangent = np.sqrt(rho2[:mn] - thr)
        kappa = np.where(tangent <= s, tangent, (rho2[:mn] + s * s - thr) / (2.0 * s))
        ctx.K = (2.0 * s) * kappa
        if len(mov_pts) and self.options.feasibility:
            rel = mov_pts - p
            rows = np.empty((5, len(rel)))  # relative x, y, per-step vx, vy, contact threshold
            rows[:2] = rel.T
            np.multiply(mov_vel.T, self.task.dt, out=rows[2:4])
            np.minimum(self.r_eff * self.r_eff, (rel * rel).sum(axis=1) * (1.0 - 1e-9), out=rows[4])
            ctx.mov = rows
        return mn

    def _cost_function(self, ctx: _Context):
        """The population cost of Eq. 5 (plus the feasibility penalty) as one vectorised function."""
        if self.compiled:
            return _compiled_cost_function(ctx, self._kernels_cost)
        U_buf = self._U
        cos, sin, sqrt, minimum, maximum, remainder, absolute = (
            np.cos, np.sin, np.sqrt, np.minimum, np.maximum, np.remainder, np.abs)
        B, R, m, mn, s, r = ctx.B, ctx.R, ctx.m, ctx.mn, ctx.s, ctx.r
        a2, a3, lo2, hi2, ref, base = ctx.a2, ctx.a3, ctx.lo2, ctx.hi2, ctx.ref, ctx.base
        no_obstacle = a2 / (hi2 ** 0.5 - r)

        def fun(X: np.ndarray) -> np.ndarray:
            th = X[:, 0] + base
            U = U_buf if len(th) == len(U_buf) else np.empty((len(th), 2))
            cos(th, out=U[:, 0])
            sin(th, out=U[:, 1])  # Eqs. 1-2: p' = p + V·dt·U
            M = U @ B
            E = R - M  # |q - p'|² for every column q
            cost = sqrt(maximum(E[:, m], 0.0))  # α1·dRG (Eq. 3)
            if m:
                c = E[:, :m].min(axis=1)
                minimum(maximum(c, lo2, out=c), hi2, out=c)
                sqrt(c, out=c)
                c -= r  # dRO (Eq. 4): clearance of the robot's surface, saturated at clearance_cap
                cost += a2 / c
            else:
                cost += no_obstacle
            turn = th - ref
            remainder(turn, _TWO_PI, out=turn)
            turn -= math.pi
            absolute(turn, out=turn)  # |wrap(θ - θ_ref)|
            turn *= a3
            cost += turn  # Eq. 5
            bad = None
            if mn:  # swept step against the static points within one step (see _context)
                bad = (M[:, :mn] > ctx.K).any(axis=1)
            if ctx.mov is not None:
                hit = _moving_contact(U, s, ctx.mov, ctx.horizon)
                bad = hit if bad is None else bad | hit
            if ctx.bounds is not None:
                out = _outside(ctx.pos, s, U, ctx.bounds, ctx.r_eff)
                bad = out if bad is None else bad | out
            if bad is not None:
                np.add(cost, PENALTY, out=cost, where=bad)
            if ctx.log is not None:
                ctx.log.append((th, cost))
            return cost

        return fun

    def _optimize(self, obs, p, goal, static_pts, mov_pts, mov_vel, near_bounds, mode) -> Command:
        """Minimise Eq. 5 over the heading; fall back to a dense fan if nothing feasible was found."""
        ctx = self._context(obs, p, goal, static_pts, mov_pts, mov_vel, near_bounds, mode == "escape")
        fun = self._cost_function(ctx)
        bounds = self.search_bounds if self.turn_limit is None else [(-self.turn_limit, self.turn_limit)]
        res = self.minimizer(fun, bounds, self.method_name, pop_size=self.pop_size,
                             iterations=self.iterations, seed=self.rng, **self.optimizer_options)
        heading, best = float(res.x[0]) + ctx.base, float(res.fun)
        speed = None
        if best >= PENALTY:  # no feasible heading among the candidates: search a dense fan once
            lim = math.pi if self.turn_limit is None else self.turn_limit
            fan = np.linspace(-lim, lim, 144, endpoint=self.turn_limit is not None)[:, None]
            costs = fun(fan)
            i = int(costs.argmin())
            heading, best = float(fan[i, 0]) + ctx.base, float(costs[i])
            mode = mode + "+fan"
            if best >= PENALTY and self.turn_limit is not None:
                # nothing feasible within this step's turn: turn in place towards the best feasible
                # heading of the whole circle (the world limits the turn rate, so it takes a few steps)
                fan = np.linspace(-math.pi, math.pi, 144, endpoint=False)[:, None]
                costs = fun(fan)
                i = int(costs.argmin())
                if costs[i] < PENALTY:
                    heading, best, speed, mode = float(fan[i, 0]) + ctx.base, float(costs[i]), 0.0, "turn"
            if best >= PENALTY:
                speed, mode = 0.0, "stop"
        heading = float((heading + math.pi) % _TWO_PI - math.pi)
        info = None
        if ctx.log is not None:  # candidates as world headings (not wrapped), their costs, the choice
            path = self.escape.guidance.path if mode.startswith("escape") else None
            info = {"mode": mode, "goal": goal, "path": path,
                    "candidates": np.concatenate([c[0] for c in ctx.log]),
                    "costs": np.concatenate([c[1] for c in ctx.log]),
                    "heading": heading, "cost": best}
        return Command(heading=heading, speed=speed, info=info)


def _moving_contact(U: np.ndarray, s: float, mov: np.ndarray, h: float) -> np.ndarray:
    """True where the step, relative to each moving point over ``h`` steps, comes within r_eff.

    ``mov`` (5, k): the points' offsets x, y from the robot, their per-step motion vx, vy, and the
    squared contact distance.
    """
    qx, qy, vx, vy, thr = mov
    wx = h * (s * U[:, 0:1] - vx)  # relative displacement (n, k)
    wy = h * (s * U[:, 1:2] - vy)
    ww = wx * wx + wy * wy + 1e-12
    t = np.clip((qx * wx + qy * wy) / ww, 0.0, 1.0)
    dx = qx - t * wx
    dy = qy - t * wy
    return ((dx * dx + dy * dy) < thr).any(axis=1)


def _outside(p: np.ndarray, s: float, U: np.ndarray, bounds, r: float) -> np.ndarray:
    """True where the step's end (hence, the box being convex, the step) leaves the bounds shrunk by r."""
    xmin, ymin, xmax, ymax = bounds
    x = p[0] + s * U[:, 0]
    y = p[1] + s * U[:, 1]
    return (x < xmin + r) | (x > xmax - r) | (y < ymin + r) | (y > ymax - r)


def _compiled_cost_function(ctx: _Context, kernels):
    """The cost of ``_cost_function`` as one numba call per population (planners/_cost_kernel.py).

    It also offers the compiled AVOA engine the hook ``_avoa_fused``, which runs every iteration of
    the optimisation, cost included, in a single compiled call (same result as the iteration loop).
    """
    avoa_eq5, eq5_cost = kernels.avoa_eq5, kernels.eq5_cost
    hasb = ctx.bounds is not None
    xmin, ymin, xmax, ymax = ctx.bounds if hasb else (0.0, 0.0, 0.0, 0.0)
    e = ctx.r_eff
    mov = _NO_MOVING if ctx.mov is None else ctx.mov
    par = np.array((ctx.base, ctx.m, ctx.mn, ctx.lo2, ctx.hi2, ctx.r, ctx.a2, ctx.a3, ctx.ref,
                    ctx.a2 / (ctx.hi2 ** 0.5 - ctx.r), ctx.s, ctx.horizon, ctx.pos[0], ctx.pos[1],
                    xmin + e, ymin + e, xmax - e, ymax - e, float(hasb), PENALTY))   # order: _cost_kernel.PAR
    B, R, K, log = ctx.B, ctx.R, ctx.K, ctx.log
    empty = np.empty

    def fun(X: np.ndarray) -> np.ndarray:
        n = X.shape[0]
        th, cost = empty(n), empty(n)
        eq5_cost(X, B, R, K, mov, par, th, cost)
        if log is not None:
            log.append((th, cost))
        return cost

    def fused(X0, Bv, state, code, CO, G, DL, bits, lb, ub, tiny, history):
        T = history.shape[0]
        n, d = X0.shape
        pops = empty((T, n, d))
        pops[0] = X0
        th, cost = empty((T, n)), empty((T, n))
        bad = avoa_eq5(pops, Bv, state, code, CO, G, DL, bits, lb, ub, tiny, history, th, cost, B, R, K, mov, par)
        if log is not None:
            log.append((th.ravel(), cost.ravel()))
        return bad, pops, cost

    fun._avoa_fused = fused
    return fun


_NO_MOVING = np.empty((5, 0))


def _cost_kernels():
    """The compiled cost kernels (planners/_cost_kernel.py), imported only when used: numba takes 0.3 s."""
    from vulturenav.planners import _cost_kernel

    return _cost_kernel


def _use_compiled(planner: str, engine: str) -> bool:
    """Whether the cost runs compiled: 'auto' when numba is installed; 'numba' insists on it."""
    from vulturenav.optim._avoa_compiled import AVAILABLE

    if engine == "numba" and not AVAILABLE:
        raise PlannerOptionError(f"planner '{planner}': option 'engine': 'numba' needs numba "
                                 "(pip install \"vulturenav[fast]\")")
    return engine == "numba" or (engine == "auto" and AVAILABLE)


def _optimizer_options(method: str) -> dict[str, Any]:
    """The options (with defaults) of the registered optimizer ``method``."""
    from vulturenav.optim import method_options

    return method_options(method)


def _resolve_optimizer(planner: str, method: str):
    """The minimize function to call for ``method``; a clear error if it is not registered."""
    from vulturenav import optim

    if method in optim.methods():
        return optim.minimize
    raise PlannerOptionError(f"planner '{planner}': option 'optimizer': unknown method '{method}'; "
                             f"known: {', '.join(optim.methods())}")


@register("avoa")
class AVOAPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by AVOA (Abdollahzadeh et al. 2021) each step, with our layers (seed paper)."""

    name = "avoa"
    method = "avoa"
    description = "seed paper's Eq. 5 heading by AVOA each step, with our layers (memory, feasibility, tracking, escape)"


@register("apso")
class APSOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by adaptive PSO (the seed paper's comparison [14])."""

    name = "apso"
    method = "apso"
    description = "Eq. 5 heading optimised by adaptive PSO (the seed paper's comparison [14])"


@register("pso")
class PSOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by particle swarm optimisation."""

    name = "pso"
    method = "pso"
    description = "Eq. 5 heading optimised by particle swarm optimisation"


@register("gwo")
class GWOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by the grey wolf optimizer."""

    name = "gwo"
    method = "gwo"
    description = "Eq. 5 heading optimised by the grey wolf optimizer"


@register("wdo")
class WDOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by wind driven optimization."""

    name = "wdo"
    method = "wdo"
    description = "Eq. 5 heading optimised by wind driven optimization"


@register("grid")
class GridPlanner(MetaheuristicPlanner):
    """Eq. 5 heading by exhaustive sampling at the same number of evaluations (reference)."""

    name = "grid"
    method = "grid"
    description = "Eq. 5 heading by exhaustive sampling at the same number of evaluations (reference)"


class PaperOptions(MetaheuristicOptions):
    """``avoa``'s options with every layer the seed paper does not describe off and Table 1's preset."""

    preset: Literal["default", "paper"] = Field("paper", description="'paper' = Table 1: 10 agents, 10 iterations, θ in [-5, 5] rad")
    memory: bool = Field(False, description="layer (not in the paper): remember static points")
    feasibility: bool = Field(False, description="layer (not in the paper): swept-step, bounds and moving-contact filter")
    tracking: bool = Field(False, description="layer (not in the paper): cluster association, velocities, prediction")
    intercept: bool = Field(False, description="layer (not in the paper): aim at a moving target's interception point")
    escape: Literal["map", "none"] = Field("none", description="layer (not in the paper): local-minimum escape")


@register("avoa-paper")
class AVOAPaperPlanner(MetaheuristicPlanner):
    """The seed paper's method as published (Sec. 4, Fig. 5, Table 1): ``avoa`` with every layer off."""

    name = "avoa-paper"
    method = "avoa"
    description = "seed paper's method as published (Sec. 4, Fig. 5, Table 1): avoa with every added layer off"
    Options = PaperOptions

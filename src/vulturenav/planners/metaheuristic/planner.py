"""The seed paper's online planner: one heading per step by minimising Eq. 5 with a metaheuristic.

Abed, M. S., Lutfy, O. F., Al-Doori, Q. F. (2022). Online path planning of mobile robots based on
African Vultures Optimization Algorithm in unknown environments. Journal Européen des Systèmes
Automatisés 55(3). https://doi.org/10.18280/jesa.550313

One step, forward through the package (paper Sec. 4, Fig. 5):

1. sense (sensing.py): lidar hits -> clusters -> static/moving; layers ``memory`` and ``tracking``;
2. decide: nothing in reach -> head straight for the goal; layer ``escape`` (escape.py) may replace
   the goal by a sub-goal or give up; layer ``intercept`` aims at a moving target's interception point;
3. optimise: Eq. 5 (cost.py) over the heading with the configured optimizer (AVOA by default),
   infeasible headings penalised by the layer ``feasibility`` (feasibility.py), which also falls back
   to a dense fan, shorter steps, a turn in place or a stop; with moving points in view, its option
   ``sequence`` (sequence.py) may replace the command by the first move of a plan that stays clear;
4. command: the heading (and speed) with what was evaluated in ``Command.info``.

``avoa-paper`` (variants.py) is this planner with every layer off and Table 1's preset.
Departures from the paper and every reading of an ambiguity are listed in docs/planner.md.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from vulturenav.angles import wrap_angle
from vulturenav.core import Command, Observation, Task
from vulturenav.planners.base import WARM_UP_SCENARIO, Planner, PlannerOptionError, PlannerOptions
from vulturenav.planners.metaheuristic import feasibility as feas
from vulturenav.planners.metaheuristic import sequence as seq
from vulturenav.planners.metaheuristic.cost import PopulationCost, eq5_setup
from vulturenav.planners.metaheuristic.escape import EscapeMode, MapGuidance, ProgressMonitor, line_blocked
from vulturenav.planners.metaheuristic.feasibility import PENALTY
from vulturenav.planners.metaheuristic.sensing import Percept, Sensing

SearchBound = Annotated[float, Field(ge=-100, le=100)]  # rad: a wider box only dilutes the search (and 1e308 overflows it)
_PRESETS = {  # preset -> (pop_size, iterations, search bounds, search frame)
    "default": (10, 10, (-math.pi, math.pi), "target"),
    "paper": (10, 10, (-5.0, 5.0), "world"),  # Table 1: 10 agents, 10 iterations, dimension 1, [-5, 5]
}
NEVER = -10**9  # a step before any episode's first: "no moving point sensed yet", "every remembered cell"
DYNAMIC_S = 10.0  # s: no give-up within this long of sensing a moving point (escape.EscapeMode.goal; docs/planner.md)
STALL_MIN_STEPS = 6  # the progress monitor's window is never shorter (a dodge of a mover takes steps; docs/planner.md)
STEPS_CAP = 10**9  # a window of steps derived from a length or a time never exceeds this (a tiny V·dt)
HORIZON_S = 1.0  # s: the default contact horizon for moving obstacles (option horizon; docs/planner.md)
LOOKAHEAD_S = 4.0  # s: the default contact look-ahead beyond it (option contact_lookahead; docs/planner.md)
FINE_PLAN_CELLS = 256 * 256  # the escape plans at the memory's own resolution up to this many cells (docs/planner.md)
LAYERS = ("memory", "feasibility", "tracking", "intercept", "escape")  # our additions, each switchable


class MetaheuristicOptions(PlannerOptions):
    """Options of the metaheuristic planners (avoa, apso, pso, gwo, wdo, grid)."""

    preset: Literal["default", "paper"] = Field("default", description="'paper' = Table 1: 10 agents, 10 iterations, θ in [-5, 5] rad")
    optimizer: str | None = Field(None, description="vulturenav.optim method name; None = the planner's own")
    optimizer_options: dict[str, Any] = Field(default_factory=dict, description="extra options for the optimizer")
    pop_size: int | None = Field(None, ge=2, le=1000, description="search agents (None = preset; at most 1000)")
    iterations: int | None = Field(None, ge=1, le=1000, description="optimizer iterations (None = preset; at most 1000)")
    search_bounds: tuple[SearchBound, SearchBound] | None = Field(None, description="bounds of the search variable (rad, each within ±100; None = preset)")
    search_frame: Literal["target", "world"] | None = Field(None, description="variable = offset from the goal bearing, or the world heading (None = preset)")
    alpha1: float = Field(1.0, ge=0, description="Eq. 5 weight of dRG (distance to the goal)")
    alpha2: float = Field(2.0, ge=0, description="Eq. 5 weight of 1/dRO (inverse clearance)")
    alpha3: float | None = Field(None, ge=0, description="Eq. 5 weight of the heading term (None = 0.12 x V·dt: 0.06 for a 0.5 m step; must stay below α1·V·dt or the robot orbits the goal)")
    straight_when: Literal["no_hit", "clear_reach"] = Field("clear_reach", description="head straight for the goal when the scan has no hit (the paper) or no point is within reach (ours)")
    heading_term: Literal["turn", "bearing"] = Field("turn", description="α3 term: |θ - current heading| or |θ - goal bearing| (Eq. 6)")
    clearance_cap: float = Field(1.5, gt=0, le=1e6, description="dRO saturates here (m): farther points do not matter")
    safety_margin: float | None = Field(None, ge=0, le=100, description="clearance (m) kept beyond the robot's radius in the feasibility test (None = 0.2 x radius; at most 100 m: the escape's inflated grids grow with it)")
    horizon: int | None = Field(None, ge=1, description="steps over which moving obstacles are checked for contact (None = 1 s: ceil(1 s / dt))")
    contact_lookahead: float = Field(LOOKAHEAD_S, ge=0, le=60, description="with feasibility: feasible headings whose predicted contact with a moving obstacle comes within this many seconds cost more (0 = off)")
    contact_weight: float = Field(4.0, ge=0, le=1000, description="the look-ahead's cost of an immediate contact, in units of α1·V·dt (the goal term's change over one step)")
    sequence: bool = Field(True, description="with feasibility and contact_lookahead: when no plan holding the one-step choice at least 0.5 s, then a second move, stays clear of the moving and static points and the bounds for 1.5 x the look-ahead, take the first move of the clear plan ending nearest the goal, if there is one (sequence.py; not under a turn-rate limit)")
    memory: bool = Field(True, description="layer: remember static points (grid with carving); off = the current scan's points only")
    feasibility: bool = Field(True, description="layer: swept-step, bounds and moving-contact filter with the fallback fan and stop/turn")
    short_steps: bool = Field(True, description="with feasibility: when no heading is feasible at full speed, the fallback tries the fan at half and a quarter of the speed before turning in place or stopping")
    tracking: bool = Field(True, description="layer: associate clusters, estimate velocities, predict moving points; off = the paper's static/moving test only")
    intercept: bool = Field(False, description="layer: aim at the predicted interception point of a moving target")
    escape: Literal["map", "none"] = Field("map", description="layer: local-minimum escape: 'map' (free-space-assumption path) or 'none'")
    enter: Literal["blocked", "stall"] = Field("blocked", description="enter escape: blocked (as soon as the remembered map blocks the straight line to the target, or on a stall) or stall (only after stall_travel without progress)")
    stall_travel: float = Field(0.8, gt=0, le=1e4, description="travel (m, at full speed: steps x V·dt) without progress that counts as trapped; the window is at least STALL_MIN_STEPS steps (at most 10 km)")
    stuck_travel: float = Field(1.6, gt=0, le=1e4, description="while escaping: travel (m, at full speed) without the length left along the path shrinking by stall_gain before the passage ahead is closed; at least twice the stall window (at most 10 km)")
    stall_gain: float = Field(0.25, ge=0, description="progress (m) that resets the stall counter")
    leave: Literal["never", "sight", "gain"] = Field("never", description="leave escape: never (follow the map path to the target), sight (gain and the target in straight sight on the map), gain (Bug-style gain alone)")
    leave_gain: float = Field(0.5, ge=0, description="with leave=sight/gain: leave escape when this much closer (m) than when trapped")
    escape_alpha2: float | None = Field(None, ge=0, description="α2 while escaping (None = 2·α1·radius·margin: 0.1 for r 0.5 m; the path leads, feasibility keeps the robot safe)")
    commit: float = Field(1.0, ge=1, le=100, description="with escape='map': a replan whose path turns the robot back is taken only if the path going on is longer by this factor (commit.py; 1 = off, the default: docs/planner.md)")
    lookahead: float = Field(2.0, gt=0, description="distance (m) of the escape sub-goal along the path")
    replan_every: int = Field(20, ge=1, description="while escaping, replan at least this often (steps) when the map changed")
    plan_cell: float | None = Field(None, gt=0, le=100, description="cell (m, at most 100) of the escape's path grid (None = the memory's cell on a memory of at most FINE_PLAN_CELLS cells, else min(0.4, radius))")
    memory_cell: float | None = Field(None, gt=0, description="cell (m) of the static-point memory (None = min(0.2, radius / 2))")
    record: bool = Field(True, description="put the evaluated candidates and costs in Command.info")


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
        self.optimizer_options = _checked_optimizer_options(self.name, self.method_name, o.optimizer_options,
                                                            self.pop_size)
        warm_up()  # compile (or load) the kernels once the options are known good, never inside a timed plan()
        self.step_len = task.speed * task.dt
        self.r = task.robot_radius
        r = task.robot_radius
        self.margin = 0.2 * r if o.safety_margin is None else o.safety_margin
        self.memory_cell = min(0.2, 0.5 * r) if o.memory_cell is None else o.memory_cell
        self.r_eff = task.robot_radius + self.margin
        self.step_margin = self.margin
        self.alpha3 = 0.12 * task.speed * task.dt if o.alpha3 is None else o.alpha3
        self.escape_alpha2 = 2.0 * o.alpha1 * r * self.margin if o.escape_alpha2 is None else o.escape_alpha2
        self.reach = self.step_len + self.r_eff + o.clearance_cap  # points beyond cannot change the cost
        self.horizon = max(1, math.ceil(HORIZON_S / task.dt - 1e-9)) if o.horizon is None else o.horizon
        self.stall_window = steps_for(o.stall_travel, self.step_len, STALL_MIN_STEPS)  # the progress monitor's
        self.stuck_window = steps_for(o.stuck_travel, self.step_len, 2 * self.stall_window)  # EscapeMode._stuck's
        self.dynamic_steps = steps_for(DYNAMIC_S, task.dt, 1)
        self.lookahead = math.ceil(o.contact_lookahead / task.dt - 1e-9) if o.feasibility else 0  # steps, 0 = off
        self.lookahead_weight = o.contact_weight * o.alpha1 * self.step_len
        self.plan_horizon = math.ceil(seq.HORIZON_SHARE * self.lookahead)  # the sequence look-ahead's, in steps
        self.plan_durations = seq.durations(task.dt)  # its first moves and its commitment, in steps
        self.sensing = Sensing(task, self.memory_cell, memory=o.memory, tracking=o.tracking,
                               keep_memory=o.memory or o.escape == "map", reach=self.reach,
                               horizon=max(self.horizon, self.lookahead),
                               contact=self.r_eff if o.feasibility else 0.0, contact_horizon=self.horizon)
        self.memory, self.tracker = self.sensing.memory, self.sensing.tracker
        if o.plan_cell is not None:
            self.plan_cell = o.plan_cell
        elif self.memory.nx * self.memory.ny <= FINE_PLAN_CELLS:
            self.plan_cell = self.memory.cell
        else:
            self.plan_cell = min(0.4, r)
        self._build_escape(task)
        self._seen = np.zeros((0, 2))
        self._moving_step = NEVER  # the last step in which a moving point was sensed
        self.prev_target = (float(task.target[0]), float(task.target[1]))  # floats: cheaper than 2-vectors per step
        self.target_vel = (0.0, 0.0)

    def _build_escape(self, task: Task) -> None:
        """The progress monitor and the map-based escape (None with escape='none')."""
        o = self.options
        self.escape = None
        if o.escape == "map":
            guidance = MapGuidance(task.bounds, self.memory.cell, (self.memory.x0, self.memory.y0),
                                   self.plan_cell, task.robot_radius, self.margin)
            monitor = ProgressMonitor(self.stall_window, o.stall_gain)
            self.escape = EscapeMode(guidance, monitor, o.leave_gain, o.lookahead, replan_every=o.replan_every,
                                     leave=o.leave, enter=o.enter, commit=o.commit,
                                     stuck_window=self.stuck_window)
            self.escape.reset(float(np.hypot(*(task.target - task.start))))

    # ------------------------------------------------------------------ one step
    def plan(self, observation: Observation) -> Command:
        """Sense, decide (straight, escape, give up), optimise Eq. 5, command."""
        if self.task is None:
            raise RuntimeError("plan() called before reset()")
        obs, o = observation, self.options
        p = obs.position
        self.step_margin = self.margin  # the margin this step keeps (less on a narrow escape path: cost_function)
        percept = self.sensing.sense(obs)  # 1. sense
        self._seen = percept.seen_static
        if len(percept.moving):
            self._moving_step = obs.step
        target = obs.target  # 2. decide
        tx, ty = float(target[0]), float(target[1])
        (qx, qy), (vx, vy), dt = self.prev_target, self.target_vel, self.task.dt
        shift = math.hypot(tx - qx, ty - qy)
        self.target_vel = (0.5 * vx + 0.5 * (tx - qx) / dt, 0.5 * vy + 0.5 * (ty - qy) / dt)  # smoothed
        self.prev_target = (tx, ty)
        goal = self._intercept(p, target) if o.intercept else target
        mode = "optimize"
        if self.escape is not None:
            # NEVER first: at dt <= 1e-8 s the window (STEPS_CAP) reaches back to NEVER itself
            dynamic = self._moving_step != NEVER and obs.step - self._moving_step <= self.dynamic_steps
            # with movers about the map holds their trails: only a stall enters the escape then
            # the distance on Python floats: the same subtractions as on numpy scalars, without their objects
            self.escape.update(math.hypot(tx - float(p[0]), ty - float(p[1])), shift, p, target,
                               (lambda radius: False) if dynamic else
                               (lambda radius: self._line_blocked(p, target, radius, NEVER)))
            if self.escape.active:
                sub = self.escape.goal(lambda: self._map(obs.step, dynamic), self.memory.version,
                                       obs.step, p, target, self._seen, dynamic=dynamic)
                if sub is None:
                    return Command(heading=obs.heading, speed=0.0, give_up=True,
                                   info={"mode": "gave_up", "path": self.escape.guidance.path})
                goal, mode = sub, "escape"
        near_bounds = o.feasibility and feas.near_bounds(p, self.task.bounds, self.step_len, self.r_eff)
        if o.straight_when == "no_hit":  # the paper (Sec. 4): the sensor detects no obstacle in this scan
            straight = not obs.hit.any()
        else:  # our rule: no point within reach, so none can change Eq. 5 or the swept step (docs/planner.md)
            straight = not len(percept.static) and not len(percept.moving) and not self._hit_near(p, percept)
        if straight and not near_bounds:
            d = goal - p
            info = {"mode": "straight", "goal": goal, "escape": mode == "escape"} if o.record else None
            return Command(heading=math.atan2(d[1], d[0]), info=info)
        return self._optimize(obs, goal, percept, near_bounds, mode)  # 3. optimise, 4. command

    def _map(self, step: int, dynamic: bool) -> np.ndarray:
        """The escape's occupancy (nx, ny): the memory's live cells while moving obstacles are about
        (``dynamic``: a cell hit once is kept for ``recent`` steps only, so a mover leaves no wall),
        otherwise every remembered (uncarved) cell: a wall seen once, at the edge of the range, stays
        on the map (dropping it sent the robot back into a U it had just left)."""
        if dynamic:
            return self.memory.occupied(step)
        return self.memory.grid.count.reshape(self.memory.nx, self.memory.ny) > 0

    def _line_blocked(self, p: np.ndarray, target: np.ndarray, radius: float, oldest: int) -> bool:
        """Whether a remembered static point (hit in >= 2 steps, or at or after ``oldest``) lies within
        ``radius`` of the segment p -> target."""
        m = self.memory
        g = m.grid
        return line_blocked(g.count, g.last, g.sum_x, g.sum_y, oldest, m.x0, m.y0, m.cell, m.ny,
                            float(p[0]), float(p[1]), float(target[0]), float(target[1]), float(radius))

    def _hit_near(self, p: np.ndarray, percept: Percept) -> bool:
        """With the feasibility layer: whether a hit of this scan could touch this step's swept disc."""
        if not self.options.feasibility or not len(percept.hits):
            return False
        d = percept.hits - p
        return bool((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]).min() < feas.near_sq(self.step_len, self.r_eff))

    def _intercept(self, p: np.ndarray, target: np.ndarray) -> np.ndarray:
        """The predicted interception point of a target moving at its estimated velocity."""
        d = target - p
        v = np.array(self.target_vel)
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
    def cost_function(self, obs: Observation, goal: np.ndarray, percept: Percept, near_bounds: bool,
                      escaping: bool = False, fraction: float = 1.0, margin_share: float = 1.0) -> PopulationCost:
        """This step's population cost: Eq. 5 (cost.py) plus the feasibility penalty (feasibility.py), for a step
        of ``fraction`` times V·dt, keeping ``margin_share`` of the margin (the fallback's squeeze past a mover)."""
        o, p, s = self.options, obs.position, self.step_len * fraction
        g = goal - p
        gb = math.atan2(g[1], g[0])
        origin = obs.heading if self.turn_limit is not None else (gb if self.frame == "target" else 0.0)
        margin, escape_alpha2 = self.margin, self.escape_alpha2
        if escaping and not len(percept.moving):  # not with a mover in sight: the margin keeps it off too
            margin = self.escape.margin(self.margin)  # less on a path through a narrow passage (escape.py) ...
            if margin < self.margin and o.escape_alpha2 is None:
                escape_alpha2 *= margin / self.margin  # ... and α2 with it: 2·α1·r·margin with the margin kept
        margin *= margin_share
        self.step_margin = margin
        # the columns (and the swept test's near points) are left to PopulationCost: with the default AVOA they are
        # computed inside its one compiled call, saving a crossing (docs/results/performance.md, "Eighth pass")
        inputs, ctx = eq5_setup(o, percept, p, g, obs.heading, origin, s, self.task.dt, self.r, escaping,
                                margin=margin, alpha3=self.alpha3, escape_alpha2=escape_alpha2)
        f = feas.feasibility(o.feasibility, ctx.columns, percept.static_offsets, percept.static_dist_sq,
                             percept.moving, percept.moving_velocity, p, self.task.dt, s, self.r + margin, self.horizon,
                             self.task.bounds if near_bounds else None, percept.hits, self.lookahead,
                             self.lookahead_weight, near=(ctx.swept_columns, ctx.swept_thresholds))
        return PopulationCost(inputs, ctx, f, [] if o.record else None)

    def _optimize(self, obs, goal, percept: Percept, near_bounds: bool, mode: str) -> Command:
        """Minimise Eq. 5 over the heading; with the feasibility layer, fall back if nothing feasible was found."""
        fun = self.cost_function(obs, goal, percept, near_bounds, mode == "escape")
        origin = fun.search_origin
        bounds = self.search_bounds if self.turn_limit is None else [(-self.turn_limit, self.turn_limit)]
        res = self.minimizer(fun, bounds, self.method_name, pop_size=self.pop_size,
                             iterations=self.iterations, seed=self.rng, **self.optimizer_options)
        heading, best, speed = float(res.x[0]) + origin, float(res.fun), None
        if best >= PENALTY:  # only the feasibility layer adds the penalty
            escaping = mode == "escape"
            shorter = (lambda k: self.cost_function(obs, goal, percept, near_bounds, escaping, k)) \
                if self.options.short_steps else None
            kept = self.step_margin

            def tighter() -> PopulationCost:
                """This step's cost keeping SQUEEZE_SHARE of the margin (the fallback's squeeze past a mover)."""
                return self.cost_function(obs, goal, percept, near_bounds, escaping, margin_share=feas.SQUEEZE_SHARE)

            heading, best, speed, mode = feas.fallback(fun, origin, self.turn_limit, mode, shorter, self.task.speed,
                                                       tighter)
            if "+squeeze" not in mode:
                self.step_margin = kept  # the squeeze's cost was asked for and not taken
        # percept.moving first: reading fun.feasibility fills the step's columns (~57 us a maze decision; speed11)
        if self.options.sequence and self.lookahead and self.turn_limit is None and len(percept.moving) \
                and (f := fun.feasibility).enabled and len(f.moving_x):
            V = self.task.speed
            plans = seq.look_ahead(f, percept.static_offsets, percept.static_dist_sq, goal - obs.position, heading,
                                   1.0 if speed is None else speed / V, self.r + self.step_margin, self.task.bounds,
                                   self.plan_horizon, *self.plan_durations)
            if plans.switched:
                heading, speed, mode = plans.heading, None if plans.fraction == 1.0 else plans.fraction * V, mode + "+seq"
        heading = wrap_angle(heading)
        info = None
        if fun.log is not None:  # candidates as world headings (not wrapped), their costs, the choice
            path = self.escape.guidance.path if mode.startswith("escape") else None
            log = fun.log  # one (headings, costs) per call of the cost; the fused AVOA's one call logs them all
            candidates, costs = log[0] if len(log) == 1 else (np.concatenate([c[0] for c in log]),
                                                              np.concatenate([c[1] for c in log]))
            info = {"mode": mode, "goal": goal, "path": path, "candidates": candidates, "costs": costs,
                    "heading": heading, "cost": best}
        return Command(heading=heading, speed=speed, info=info)


_WARM = False


def warm_up() -> None:
    """Compile the planner's numba kernels (once per install, cached on disk) or load them (once per process).

    Says so on stderr when no compiled cache exists yet (the first run after install).
    """
    global _WARM
    if _WARM:
        return
    _WARM = True
    from vulturenav.planners.metaheuristic import cost, escape, feasibility, sensing, sequence
    from vulturenav.optim import avoa_kernels

    kernels = (sensing.sense_tracked, sensing.track_and_coast, sensing.static_within_reach, cost.avoa_on_step,
               feasibility.near_points, avoa_kernels.step, escape.farthest_in_sight, escape.line_blocked, sequence.search)
    if not all(_has_numba_cache(k) for k in kernels):
        print("vulturenav: compiling the planner's numba kernels (once; cached for later runs) ...",
              file=sys.stderr, flush=True)
    from vulturenav.scenario import Scenario
    from vulturenav.sim import simulate

    from vulturenav.optim import minimize

    scenario = Scenario.model_validate(WARM_UP_SCENARIO)
    simulate(scenario, MetaheuristicPlanner(), seed=0)  # AVOA fused with Eq. 5
    simulate(scenario, MetaheuristicPlanner(optimizer="grid"), seed=0)  # the population cost called from Python
    simulate(scenario, MetaheuristicPlanner(tracking=False), seed=0)  # the paper's static/moving test (avoa-paper)
    minimize(lambda X: X[:, 0] * X[:, 0], [(-1.0, 1.0)], "avoa", pop_size=4, iterations=2, seed=0)  # AVOA's moves
    field = np.ones((2, 2))  # the escape's sight test, with the argument types its caller passes
    escape.farthest_in_sight(field, 0.5, 0.0, 0.0, 1.0, 0.5, 0.5, np.zeros((3, 2)), 0, 2)
    escape.segment_clear(field, 0.5, 0.0, 0.0, 1.0, 0.5, 0.5, 1.5, 1.5)
    feasibility.warm_up()  # the fallback's ranking against moving points, rarely reached in the episode above
    sequence.warm_up()  # the sequence look-ahead (option sequence), not reached in the episode above
    count, last, sums = np.zeros(4, np.int32), np.zeros(4, np.int32), np.zeros(4)  # the memory's dtypes
    escape.line_blocked(count, last, sums, sums, 0, 0.0, 0.0, 1.0, 2, 0.5, 0.5, 1.5, 1.5, 0.5)


def _has_numba_cache(kernel) -> bool:
    """Whether numba's on-disk cache (wherever NUMBA_CACHE_DIR puts it) holds an index for ``kernel``."""
    cache = getattr(kernel, "_cache", None)
    where = getattr(cache, "cache_path", None)
    if where is None:
        return True  # cannot tell: say nothing
    stem = Path(kernel.py_func.__code__.co_filename).stem
    return any(Path(where).glob(f"{stem}.{kernel.py_func.__name__}-*.nbi"))


def steps_for(length: float, unit: float, floor: int) -> int:
    """The steps of ``unit`` each (a step's travel V·dt, or dt) that make up ``length``: at most STEPS_CAP, at least ``floor``."""
    n = length / unit if unit > 0 else math.inf  # V·dt of two tiny floats can underflow to 0
    return floor if n <= floor else max(floor, int(math.ceil(min(n - 1e-9, STEPS_CAP))))  # the floor wins over the cap


_PLANNER_SETS = ("pop_size", "iterations", "seed", "bounds", "method", "fun")  # the planner passes these itself


def _checked_optimizer_options(planner: str, method: str, options: dict, pop_size: int) -> dict:
    """``optimizer_options`` tried once on a toy problem: a bad key or value is a PlannerOptionError, not a crash mid-episode."""
    from vulturenav import optim

    clash = sorted(set(options) & set(_PLANNER_SETS))
    if clash:
        raise PlannerOptionError(f"planner '{planner}': option 'optimizer_options': '{clash[0]}' is set by the planner "
                                 "(use the planner's own option, e.g. --set pop_size=20)")
    try:
        optim.minimize(lambda X: X[:, 0] * X[:, 0], [(-1.0, 1.0)], method, pop_size=pop_size, iterations=1, seed=0,
                       **options)
    except (TypeError, ValueError) as exc:
        raise PlannerOptionError(f"planner '{planner}': option 'optimizer_options': "
                                 f"{' '.join(str(exc).split())[:200]}") from None
    return dict(options)


def _resolve_optimizer(planner: str, method: str):
    """The minimize function to call for ``method``; a clear error if it is not registered."""
    from vulturenav import optim

    if method in optim.methods():
        return optim.minimize
    raise PlannerOptionError(f"planner '{planner}': option 'optimizer': unknown method '{method}'; "
                             f"known: {', '.join(optim.methods())}")

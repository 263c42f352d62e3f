"""The `dwa` planner: the Dynamic Window Approach on a unicycle.

After D. Fox, W. Burgard and S. Thrun, "The dynamic window approach to collision avoidance",
IEEE Robotics & Automation Magazine 4(1):23-33, 1997.

Each step: the dynamic window is the set of velocities (v, w) reachable within one step from
the current ones under the acceleration limits, intersected with the velocity limits. Each
sampled (v, w) is forward-simulated for ``horizon`` seconds with the simulator's own motion
model (turn by w*dt, then move v*dt along the new heading, Eq. 1-2 of the seed paper; in steps of
horizon / MAX_ROLLOUT_STEPS instead of dt when dt is tinier than that);
arcs that come closer than the robot's radius plus a margin to a sensed (or remembered)
obstacle point, or to the world's bounds, are rejected as inadmissible. The survivors are
scored, as in Fox et al., by G = a*heading + b*clearance + c*velocity, each term normalised
over the window. The chosen (v, w) becomes the command heading = current + w*dt, speed v.

Stuck recovery (not part of Fox et al.; documented in docs/baselines.md): when no arc is
admissible, or the chosen speed stays below ``stuck_speed`` for ``stuck_steps`` steps, the robot
rotates in place (speed 0) towards the most open direction nearest to the target for up to
``recovery_steps`` steps.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from vulturenav.core import Command, Observation, Task
from vulturenav.planners._scan import PointMemory, free_travel, kernels, obstacle_points, wrap
from vulturenav.planners.base import Planner, PlannerOptions, register, warm_up_once

ARC_STEP = 0.2  # m between the samples of an arc in dist(v, w)
MAX_ROLLOUT_STEPS = 200  # an arc is forward-simulated in at most this many steps (a tiny dt: steps of horizon / 200)
MAX_FINE_STEPS = 2000  # ... unless a step would skip a thin wall: then at most this many (a shorter horizon beyond)


class DwaOptions(PlannerOptions):
    """Options of the `dwa` planner."""

    max_speed: float | None = Field(None, gt=0, description="m/s; None = the task's nominal speed")
    max_yaw_rate: float | None = Field(None, gt=0, le=100, description="rad/s, at most 100; None = the task's max turn rate, else 1.6")
    max_accel: float = Field(2.0, gt=0, le=1000, description="m/s^2, at most 1000")
    max_yaw_accel: float = Field(6.0, gt=0, le=1000, description="rad/s^2, at most 1000")
    v_samples: int = Field(6, ge=2, le=100, description="speeds sampled in the window (2 to 100)")
    w_samples: int = Field(21, ge=3, le=1000, description="yaw rates sampled in the window (3 to 1000)")
    horizon: float = Field(2.0, gt=0, le=60, description="forward-simulation time (s), at most 60")
    margin: float = Field(0.1, ge=0, le=100, description="extra clearance (m) required beyond the robot's radius, at most 100")
    heading_weight: float = Field(1.0, ge=0, le=1e6, description="alpha: weight of the heading term (at most 1e6)")
    distance_weight: float = Field(1.0, ge=0, le=1e6, description="beta: weight of the obstacle-distance term dist(v, w) (at most 1e6)")
    velocity_weight: float = Field(0.3, ge=0, le=1e6, description="gamma: weight of the velocity term (at most 1e6)")
    distance_cap: float = Field(3.0, gt=0, le=100, description="arc length (m) beyond which an arc counts as free (Fox's dist), at most 100")
    stuck_speed: float = Field(0.05, ge=0, description="chosen speed (m/s) below which the robot counts as stuck")
    stuck_steps: int = Field(3, ge=1, description="stuck steps before the recovery rotation")
    recovery_steps: int = Field(6, ge=1, description="longest recovery rotation (steps)")
    memory: bool = Field(True, description="remember seen obstacle points out of the current view")


def rollout_steps(horizon: float, dt: float, speed: float = 0.0, clearance: float = math.inf) -> tuple[int, float]:
    """The forward simulation's (steps, step length in s): the simulator's dt, horizon / MAX_ROLLOUT_STEPS when dt is
    tinier, and finer when a step at ``speed`` would move more than 2 * ``clearance`` (ours, see docs/baselines.md)."""
    ratio = horizon / dt  # inf at a dt of 1e-308: compared before it is rounded
    if ratio <= MAX_ROLLOUT_STEPS:
        k, step = max(1, round(ratio)), dt
    else:
        k, step = MAX_ROLLOUT_STEPS, horizon / MAX_ROLLOUT_STEPS
    if speed * step > 2.0 * clearance:  # the half-step samples more than the clearance apart: thin walls slip between
        need = speed * horizon / (2.0 * clearance)  # may be inf (a speed of 1e308)
        if need <= MAX_FINE_STEPS:
            k = math.ceil(need)
            step = horizon / k
        else:  # a shorter look-ahead: MAX_FINE_STEPS steps that each move 2 * clearance
            k, step = MAX_FINE_STEPS, max(2.0 * clearance / speed, horizon / MAX_FINE_STEPS * 1e-12)  # not 0
    return k, step


@register("dwa")
class DwaPlanner(Planner):
    """Dynamic Window Approach (Fox, Burgard & Thrun 1997) with a stuck-recovery rotation."""

    name = "dwa"
    description = "dynamic window approach (Fox, Burgard & Thrun 1997)"
    Options = DwaOptions

    def reset(self, task: Task, rng: np.random.Generator | None = None) -> None:
        """Start an episode at rest."""
        super().reset(task, rng)
        warm_up_once(type(self))  # its scan kernels compiled before the first timed plan()
        o = self.options
        self.v_max = o.max_speed if o.max_speed is not None else task.speed
        self.v_max = min(self.v_max, task.speed)
        self.w_max = o.max_yaw_rate or task.max_turn_rate or 1.6
        if task.max_turn_rate:
            self.w_max = min(self.w_max, task.max_turn_rate)
        self.v, self.w = 0.0, 0.0
        self.stuck = 0
        self.recovering = 0
        self.recovery_heading = 0.0
        self.memory = PointMemory() if o.memory else None

    def window(self) -> tuple[np.ndarray, np.ndarray]:
        """The sampled dynamic window: speeds (nv,) and yaw rates (nw,)."""
        o, dt = self.options, self.task.dt
        v_lo, v_hi = max(0.0, self.v - o.max_accel * dt), min(self.v_max, self.v + o.max_accel * dt)
        w_lo, w_hi = max(-self.w_max, self.w - o.max_yaw_accel * dt), min(self.w_max, self.w + o.max_yaw_accel * dt)
        ws = np.linspace(w_lo, w_hi, o.w_samples)
        ws = np.unique(np.append(ws, np.clip(0.0, w_lo, w_hi)))  # always offer the straight arc
        return np.linspace(v_lo, v_hi, o.v_samples), ws

    def safety_radius(self) -> float:
        """Obstacle points farther than this from a sample cannot change a decision."""
        return self.task.robot_radius + self.options.margin + 0.1

    def nearest(self, position: np.ndarray, pts: np.ndarray, bound: float) -> float:
        """Distance from ``position`` to the nearest obstacle point; inf if none is nearer than ``bound``."""
        d = kernels().nearest_within(pts[:, 0].copy(), pts[:, 1].copy(), position[:1].copy(), position[1:].copy(), bound)
        return float(d[0])

    def plan(self, observation: Observation) -> Command:
        """Choose the best admissible (v, w) in the dynamic window."""
        obs, o, task = observation, self.options, self.task
        if self.memory is not None:
            self.memory.update(obs, task)
        reach = max(self.v_max * o.horizon, o.distance_cap) + task.robot_radius + o.margin + 0.2
        pts = obstacle_points(obs, task, self.memory.near(obs.position, reach) if self.memory is not None else None)
        if len(pts):  # near() may hand on farther points too (a small memory: all of them)
            pts = pts[np.hypot(*(pts - obs.position).T) < reach]
        if self.recovering:
            return self._recover(obs, pts)
        vs, ws = self.window()
        V, W = np.repeat(vs, len(ws)), np.tile(ws, len(vs))  # the (v, w) grid, v-major
        pts = pts.reshape(-1, 2)
        bound = self.safety_radius()
        here = self.nearest(obs.position, pts, bound) - task.robot_radius
        # forward simulation, admissibility and Fox's dist(v, w), compiled (_scan_kernels.dwa_arcs): an
        # arc must keep the margin; if the robot is already inside it, it must not get closer
        k, step = rollout_steps(o.horizon, task.dt, self.v_max, task.robot_radius + o.margin)
        ends, theta_end, admissible, dist = kernels().dwa_arcs(
            pts[:, 0].copy(), pts[:, 1].copy(), float(obs.position[0]), float(obs.position[1]), float(obs.heading),
            V, W, step, k, task.robot_radius, o.margin, bound, min(o.margin, here - 0.02),
            ARC_STEP, int(np.ceil(o.distance_cap / ARC_STEP)), o.distance_cap)
        if not admissible.any():
            return self._start_recovery(obs, pts, "no admissible arc")
        admissible &= V <= np.sqrt(2.0 * dist * o.max_accel) + 1e-9  # Fox's admissible velocities
        if not admissible.any():
            return self._start_recovery(obs, pts, "no admissible arc")
        G = self.score(obs, ends, theta_end, V, dist, admissible)
        best = int(np.argmax(G))
        v, w = float(V[best]), float(W[best])
        self.stuck = self.stuck + 1 if v < o.stuck_speed else 0
        if self.stuck >= o.stuck_steps:
            return self._start_recovery(obs, pts, "stuck")
        self.v, self.w = v, w
        return Command(heading=float(wrap(obs.heading + w * task.dt)), speed=v, info={"v": v, "w": w, "score": float(G[best])})

    def score(self, obs, ends, theta_end, V, dist, admissible) -> np.ndarray:
        """G(v, w) = a*heading + b*dist + c*velocity, each normalised over the window; -inf where inadmissible."""
        o = self.options
        to_goal = np.arctan2(obs.target[1] - ends[:, 1], obs.target[0] - ends[:, 0])
        heading = np.pi - np.abs(wrap(to_goal - theta_end))
        terms = [heading, dist, V]
        weights = (o.heading_weight, o.distance_weight, o.velocity_weight)
        G = np.zeros(len(V))
        for wgt, term in zip(weights, terms):
            t = term[admissible]
            span = t.max() - t.min()
            G += wgt * ((term - t.min()) / span if span > 1e-12 else np.zeros_like(term))
        return np.where(admissible, G, -np.inf)

    def _start_recovery(self, obs: Observation, pts: np.ndarray, reason: str) -> Command:
        """Begin rotating in place towards the most open direction nearest to the target."""
        task = self.task
        cand = np.linspace(-np.pi, np.pi, 72, endpoint=False)
        free = free_travel(pts, obs.position, cand, task.robot_radius + self.options.margin, 2.0)
        goal = math.atan2(*(obs.target - obs.position)[::-1])
        score = free - 0.3 * np.abs(wrap(cand - goal))
        self.recovery_heading = float(cand[np.argmax(score)])
        self.recovering = self.options.recovery_steps
        self.stuck = 0
        return self._recover(obs, pts, reason)

    def _recover(self, obs: Observation, pts: np.ndarray, reason: str = "recovering") -> Command:
        """One step of the in-place rotation towards the recovery heading."""
        dt = self.task.dt
        err = float(wrap(self.recovery_heading - obs.heading))
        turn = float(np.clip(err, -self.w_max * dt, self.w_max * dt))
        self.recovering -= 1
        if abs(err - turn) < 1e-6:
            self.recovering = 0
        self.v, self.w = 0.0, turn / dt
        return Command(heading=float(wrap(obs.heading + turn)), speed=0.0, info={"recovery": reason})

"""The `apf` planner: an artificial potential field on the sensed points.

After O. Khatib, "Real-time obstacle avoidance for manipulators and mobile robots",
The International Journal of Robotics Research 5(1):90-98, 1986, in the common form for
mobile robots: an attractive force towards the target (quadratic near it, conic far away) and
a repulsive force from every sensed obstacle point within an influence distance rho_0,
F_rep = k_rep (1/rho - 1/rho_0) / rho^2 along the point-to-robot direction, rho measured from
the robot's surface. The robot heads along the total force.

APF has local minima (a U-shaped trap, paper-map3). This planner does not hide that: a
no-progress detector ends the episode with ``gave_up`` when, over a window of steps, the robot
has moved less than ``stall_radius`` net, or has not improved its best distance to the target.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from pydantic import Field

from vulturenav.core import Command, Observation, Task
from vulturenav.planners._scan import wall_points
from vulturenav.planners.base import Planner, PlannerOptions, register

WALL_SPACING = 0.1  # m between the virtual points on the world's bounds


class ApfOptions(PlannerOptions):
    """Options of the `apf` planner."""

    k_att: float = Field(1.0, gt=0, le=1e6, description="attractive gain")
    d_att: float = Field(2.0, gt=0, le=1e6, description="distance (m) where the attraction turns from quadratic to conic (at most 1e6: a purely quadratic pull on a 427 m map needs ~1000)")
    k_rep: float = Field(0.5, ge=0, le=1e6, description="repulsive gain")
    influence: float = Field(2.0, gt=0, le=100, description="influence distance rho_0 (m) from the robot's surface")
    min_rho: float = Field(0.05, gt=0, le=100, description="floor on the surface distance in the repulsion (m)")
    stall_window: int = Field(40, ge=2, le=1_000_000, description="steps over which the net displacement is checked")
    stall_radius: float = Field(1.0, ge=0, le=10_000, description="give up when the net displacement over the window is below this (m)")
    progress_window: int = Field(200, ge=2, le=1_000_000, description="give up when the best target distance has not improved for this many steps")
    detect_trap: bool = Field(True, description="enable the no-progress detector (off = run until timeout)")


@register("apf")
class ApfPlanner(Planner):
    """Artificial potential field: attraction to the target, repulsion from sensed points."""

    description = "artificial potential field (Khatib 1986) with a no-progress detector"
    Options = ApfOptions

    def reset(self, task: Task, rng: np.random.Generator | None = None) -> None:
        """Start an episode: clear the progress history."""
        super().reset(task, rng)
        self._history: deque[np.ndarray] = deque(maxlen=self.options.stall_window + 1)
        self._best = math.inf
        self._best_step = 0

    def force(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """The attractive and the repulsive force at the robot, each shape (2,)."""
        o, task = self.options, self.task
        to_goal = obs.target - obs.position
        dist = float(np.hypot(*to_goal))
        # attraction: gradient of 0.5 k d^2 inside d_att, of k d_att d beyond (continuous at d_att)
        f_att = o.k_att * to_goal * (1.0 if dist <= o.d_att else o.d_att / max(dist, 1e-12))
        hits = obs.points
        walls = wall_points(task.bounds, obs.position, o.influence + task.robot_radius, WALL_SPACING)
        pts = np.concatenate((hits, walls))
        if len(pts) == 0:
            return f_att, np.zeros(2)
        away = obs.position - pts
        centre = np.maximum(np.hypot(away[:, 0], away[:, 1]), 1e-9)
        # each point stands for the length of surface it samples: a beam's arc, or the wall spacing,
        # so that the sum approximates an integral over the surface, not a count of beams
        beam_arc = 2 * np.pi / max(task.sensor.beams, 1) * centre[: len(hits)]
        length = np.concatenate((beam_arc, np.full(len(walls), WALL_SPACING)))
        rho = np.maximum(centre - task.robot_radius, o.min_rho)
        mag = np.where(rho < o.influence, o.k_rep * (1.0 / rho - 1.0 / o.influence) / rho**2, 0.0)
        f_rep = ((mag * length / centre)[:, None] * away).sum(axis=0)
        return f_att, f_rep

    def plan(self, observation: Observation) -> Command:
        """Head along the total force; give up when trapped (no progress)."""
        f_att, f_rep = self.force(observation)
        total = f_att + f_rep
        heading = math.atan2(total[1], total[0]) if np.any(total) else observation.heading
        info = {"f_att": f_att.tolist(), "f_rep": f_rep.tolist()}
        if self.options.detect_trap and self._trapped(observation):
            return Command(heading=heading, speed=0.0, give_up=True, info={**info, "reason": "no progress (local minimum)"})
        return Command(heading=heading, info=info)

    def _trapped(self, obs: Observation) -> bool:
        """True when the robot oscillates in place or has stopped approaching the target."""
        o = self.options
        self._history.append(obs.position.copy())
        dist = float(np.hypot(*(obs.target - obs.position)))
        if dist < self._best - 0.05:
            self._best, self._best_step = dist, obs.step
        stalled = len(self._history) > o.stall_window and np.hypot(*(self._history[-1] - self._history[0])) < o.stall_radius
        return bool(stalled or obs.step - self._best_step >= o.progress_window)

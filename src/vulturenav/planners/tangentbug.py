"""The `tangentbug` planner: TangentBug with the lidar's range.

After I. Kamon, E. Rivlin and E. Rimon, "TangentBug: a range-sensor-based navigation
algorithm", The International Journal of Robotics Research 17(9):934-953, 1998.

Two behaviours, as in the paper:

* motion to goal: if the disc-wide corridor to the target is free within the sensed range, go
  straight; otherwise go towards the endpoint O of a free arc of the scan (a discontinuity of
  the range function, pushed sideways by the robot's radius) that minimises the heuristic
  distance d(x, O) + d(O, G). When that heuristic distance starts to increase (a local minimum of
  the heuristic) switch to boundary following.
* boundary following: follow the blocking obstacle in the direction of the last chosen
  endpoint, keeping a set distance from the nearest sensed point. Keep d_followed, the least
  distance to the target of the followed boundary sensed so far; compute d_reach, the least
  distance to the target of the free space visible now. Leave when d_reach < d_followed, moving
  towards the point that achieved d_reach until closer to the target than d_followed; give up
  (``gave_up``) when the robot comes back onto its own boundary-following path, going the same
  way: the loop around the obstacle closed without a leave point, so the target is unreachable.

The world's bounds are treated as known walls (the lidar does not see them). The point robot of
the paper is replaced by a disc: corridors and endpoints account for the robot's radius.
Ours, for passages narrower than twice the following distance (docs/baselines.md): the distance
kept is brought down to half-way between r + margin and the middle of the sensed free width, and
the followed point is the nearest one on the followed side; "the same way" of the loop test is
within 45 degrees; motion to goal that comes back on its own path going the same way starts boundary
following that leaves only for a point nearer than the best of that path.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from vulturenav.core import Command, Observation, Task
from vulturenav.planners._scan import (
    PointMemory,
    free_heading,
    free_travel,
    obstacle_points,
    unit,
    virtual_scan,
    wrap,
)
from vulturenav.planners.base import Planner, PlannerOptions, register, warm_up_once

LOOP_SAME_WAY = np.pi / 4  # ours: 'going the same way' = headings within 45 deg (90 deg matched a pocket's U-turn)


class PoseTrail:
    """The (x, y, heading) poses of a path, appended in amortised O(1) and read as an (n, 3) array view (a list
    converted whole at each step made the loop tests O(steps) in Python a step)."""

    def __init__(self) -> None:
        self._buf = np.empty((64, 3))
        self._n = 0

    def append(self, x: float, y: float, heading: float) -> None:
        """Add one pose, doubling the buffer when it is full."""
        if self._n == len(self._buf):
            self._buf = np.concatenate((self._buf, np.empty_like(self._buf)))
        self._buf[self._n] = x, y, heading
        self._n += 1

    def __len__(self) -> int:
        return self._n

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        return np.asarray(self._buf[: self._n], dtype=dtype)


class TangentBugOptions(PlannerOptions):
    """Options of the `tangentbug` planner."""

    margin: float = Field(0.15, ge=0, le=100, description="clearance (m) kept beyond the robot's radius, at most 100")
    follow_gap: float = Field(0.35, ge=0, le=100, description="extra distance (m) kept from the boundary while following, at most 100")
    follow_gain: float = Field(1.5, ge=0, le=1000, description="rad per m of distance error while following, at most 1000")
    increase_tol: float = Field(0.25, ge=0, description="rise (m) of the heuristic distance that counts as an increase")
    leave_tol: float = Field(0.05, ge=0, description="leave when d_reach < d_followed - leave_tol")
    loop_radius: float = Field(0.75, gt=0, le=100, description="back within this (m) of the earlier following path = loop closed, at most 100")
    max_follow_steps: int = Field(4000, ge=1, description="give up after this many boundary-following steps")
    memory: bool = Field(True, description="remember seen obstacle points out of the current view")


@register("tangentbug")
class TangentBugPlanner(Planner):
    """TangentBug (Kamon, Rivlin & Rimon 1998): motion to goal and boundary following on the lidar."""

    name = "tangentbug"
    description = "TangentBug (Kamon, Rivlin & Rimon 1998) with the lidar range"
    Options = TangentBugOptions

    def reset(self, task: Task, rng: np.random.Generator | None = None) -> None:
        """Start an episode in motion-to-goal."""
        super().reset(task, rng)
        warm_up_once(type(self))  # its scan kernels compiled before the first timed plan()
        self._scan = None  # (observation, virtual ranges, hit, beam unit vectors) of the last scan()
        self.mode = "motion_to_goal"
        self.h_best = math.inf
        self.side = 1  # +1: boundary kept on the left, -1: on the right
        self.follow_path = PoseTrail()
        self.goal_path = PoseTrail()  # the motion-to-goal steps' poses (ours)
        self.goal_path_target = np.full(2, np.nan)  # the target's position when goal_path began
        self.follow_steps = 0
        self.d_followed = math.inf
        self.leave_point = np.zeros(2)
        self.leave_steps = 0
        self._switches = 0
        self.memory = PointMemory() if self.options.memory else None

    # ------------------------------------------------------------------ per step
    def plan(self, observation: Observation) -> Command:
        """Run the current behaviour and return its heading."""
        obs, task = observation, self.task
        if self.memory is not None:
            self.memory.update(obs, task)
        near = self.memory.near(obs.position, self.point_reach) if self.memory is not None else None
        pts = obstacle_points(obs, task, near)  # remembered points beyond point_reach cannot change free travel
        # (near() hands on all or exactly those within point_reach: the two rules below that may look farther do)
        self._switches = 0  # behaviour changes within this step (bounded, so one step never loops)
        if self.mode == "leave":
            cmd = self._leave(obs, pts)
        elif self.mode == "follow":
            cmd = self._follow(obs, pts)
        else:
            cmd = self._motion_to_goal(obs, pts)
        return cmd

    def _may_switch(self) -> bool:
        """Allow at most two behaviour changes per step."""
        self._switches += 1
        return self._switches <= 2

    def scan(self, obs: Observation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The virtual scan (ranges, hit) and the beams' unit vectors of ``obs``, computed once per observation."""
        cached = self._scan
        if cached is None or cached[0] is not obs:
            ranges, hit = virtual_scan(obs, self.task)
            cached = (obs, ranges, hit, unit(obs.angles))
            self._scan = cached
        return cached[1], cached[2], cached[3]

    @property
    def r_eff(self) -> float:
        """The robot's radius plus the safety margin."""
        return self.task.robot_radius + self.options.margin

    @property
    def step_len(self) -> float:
        """How far the robot moves in one step at nominal speed."""
        return self.task.speed * self.task.dt

    @property
    def point_reach(self) -> float:
        """Points farther than this from the robot cannot stop a free_travel here (its caps: the range, one step)."""
        return max(self.task.sensor.range, self.step_len + 0.05) + self.r_eff + 0.1  # 0.1: rounding slack

    def every_point(self, obs: Observation) -> np.ndarray:
        """The scan's, the bounds' and every remembered point: for the two rules that may look beyond point_reach."""
        return obstacle_points(obs, self.task, self.memory.points() if self.memory is not None else None)

    def _go(self, obs, pts, heading: float, mode: str, **info) -> Command:
        """Head as near to ``heading`` as is free for one step (symmetric search), or turn in place."""
        found, h = self._free_heading(obs, pts, heading, sweep=0)
        speed = None if found else 0.0
        return Command(heading=h, speed=speed, info={"mode": mode, **info})

    def _free_heading(self, obs, pts, desired: float, sweep: int) -> tuple[bool, float]:
        """Nearest heading to ``desired`` that is free for one step (see ``_scan.free_heading``)."""
        need = min(self.step_len, max(float(np.hypot(*(obs.target - obs.position))), 0.05)) + 0.05
        return free_heading(desired, pts, obs.position, self.r_eff, need, sweep)

    # ------------------------------------------------------------------ motion to goal
    def _motion_to_goal(self, obs: Observation, pts: np.ndarray) -> Command:
        """Go straight to the target if the corridor is free, else to the best free-arc endpoint."""
        goal_dir = math.atan2(*(obs.target - obs.position)[::-1])
        d_goal = float(np.hypot(*(obs.target - obs.position)))
        look = min(d_goal, self.task.sensor.range - self.r_eff)
        if free_travel(pts, obs.position, np.array([goal_dir]), self.r_eff, look)[0] >= look - 1e-9:
            self.h_best = min(self.h_best, d_goal)
            return self._go(obs, pts, goal_dir, "motion_to_goal", target="goal")
        nodes = self.endpoints(obs, pts)
        if len(nodes) == 0:
            if not self._may_switch():
                return self._go(obs, pts, goal_dir, "motion_to_goal")
            return self._start_follow(obs, pts, goal_dir, "no endpoint")
        h = np.hypot(*(nodes - obs.position).T) + np.hypot(*(obs.target - nodes).T)
        best = int(np.argmin(h))
        node, h_min = nodes[best], float(h[best])
        node_dir = math.atan2(*(node - obs.position)[::-1])
        if h_min > self.h_best + self.options.increase_tol and self._may_switch():
            return self._start_follow(obs, pts, node_dir, "heuristic distance increased")
        if self.came_round_to_goal(obs) and self._may_switch():  # ours: h within the tolerance all round
            best = float(np.min(np.hypot(*(np.asarray(self.goal_path)[:, :2] - obs.target).T)))
            return self._start_follow(obs, pts, node_dir, "motion to goal came round", d_followed=best)
        self.h_best = min(self.h_best, h_min)
        return self._go(obs, pts, node_dir, "motion_to_goal", target=node.tolist(), h=h_min)

    def endpoints(self, obs: Observation, pts: np.ndarray) -> np.ndarray:
        """The free-arc endpoints O_i (range discontinuities), pushed sideways by r_eff, that are reachable."""
        ranges, hit, _ = self.scan(obs)
        n = len(ranges)
        if n < 2 or not hit.any():
            return np.empty((0, 2))
        jump = 2.0 * self.r_eff
        cyclic = self.task.sensor.fov_deg >= 360
        nodes = []
        for shift, sign in ((1, 1.0), (-1, -1.0)):  # neighbour on the ccw side, then on the cw side
            nb_r, nb_hit = np.roll(ranges, -shift), np.roll(hit, -shift)
            edge = hit & (~nb_hit | (nb_r - ranges > jump))
            if not cyclic:
                edge[-1 if shift == 1 else 0] = False
            idx = np.flatnonzero(edge)
            r = ranges[idx]
            delta = np.arcsin(np.clip(self.r_eff / np.maximum(r, 1e-9), 0.0, 1.0)) * 1.2
            a = obs.angles[idx] + sign * delta
            nodes.append(obs.position + r[:, None] * unit(a))
        nodes = np.concatenate(nodes)
        dist = np.hypot(*(nodes - obs.position).T)
        dirs = np.arctan2(nodes[:, 1] - obs.position[1], nodes[:, 0] - obs.position[0])
        free = free_travel(pts, obs.position, dirs, self.r_eff, self.task.sensor.range)
        keep = (free >= np.minimum(dist, self.step_len + 0.05)) & (dist > 0.5 * self.r_eff)
        return nodes[keep]

    # ------------------------------------------------------------------ boundary following
    def _start_follow(
        self, obs: Observation, pts: np.ndarray, toward: float, reason: str, d_followed: float = math.inf
    ) -> Command:
        """Enter boundary following, on the side that ``toward`` passes the blocking obstacle."""
        goal_dir = math.atan2(*(obs.target - obs.position)[::-1])
        turn = float(wrap(toward - goal_dir))
        self.side = -1 if turn > 0 else 1  # passing on the left keeps the boundary on the right
        self.mode = "follow"
        self.follow_path = PoseTrail()
        self.follow_steps = 0
        self.d_followed = min(float(np.hypot(*(obs.target - obs.position))), d_followed)
        cmd = self._follow(obs, pts)
        return Command(heading=cmd.heading, speed=cmd.speed, give_up=cmd.give_up, info={**(cmd.info or {}), "reason": reason})

    def _follow(self, obs: Observation, pts: np.ndarray) -> Command:
        """One step along the boundary; leave on d_reach < d_followed, give up when the loop closes."""
        o = self.options
        self.follow_steps += 1
        here = obs.position
        if self.loop_closed(obs) or self.follow_steps > o.max_follow_steps:
            return Command(heading=obs.heading, speed=0.0, give_up=True, info={"mode": "follow", "reason": self.why_stop()})
        if len(pts) == 0 and self.memory is not None and len(self.memory):
            pts = self.every_point(obs)  # the point followed is the nearest, which may be a remembered one beyond reach
        dist = np.hypot(*(pts - here).T) if len(pts) else np.empty(0)
        d_wall = self.r_eff + o.follow_gap
        self.d_followed = min(self.d_followed, self.followed_distance(obs))
        d_reach, reach_point = self.reach(obs, pts)
        if d_reach < self.d_followed - o.leave_tol and self._may_switch():
            self.mode = "leave"
            self.leave_point = reach_point
            self.leave_steps = 0
            return self._leave(obs, pts)
        if len(pts) == 0:
            return self._go(obs, pts, math.atan2(*(obs.target - here)[::-1]), "follow")
        i = int(np.argmin(dist))
        normal = math.atan2(*(here - pts[i])[::-1])  # from the boundary to the robot
        half = self.half_width(obs, pts, dist[i], normal)
        if half < d_wall:  # ours: a passage narrower than twice the following distance
            j = self.followed_point(obs, pts, dist)
            if j is None and self.memory is not None and len(self.memory):  # it may lie beyond reach
                pts = self.every_point(obs)
                dist = np.hypot(*(pts - here).T)
                i = int(np.argmin(dist))  # the same point as before, at its index in the longer list
                j = self.followed_point(obs, pts, dist)
            if j is not None and j != i:
                i, normal = j, math.atan2(*(here - pts[j])[::-1])
                half = self.half_width(obs, pts, dist[i], normal)
            d_wall = min(d_wall, self.r_eff + 0.5 * max(half - self.r_eff, 0.0))
        tangent = normal + self.side * np.pi / 2
        correction = float(np.clip(o.follow_gain * (dist[i] - d_wall), -np.pi / 3, np.pi / 3))
        desired = tangent + self.side * correction
        found, h = self._free_heading(obs, pts, desired, sweep=-self.side)
        return Command(
            heading=h,
            speed=None if found else 0.0,
            info={"mode": "follow", "d_followed": self.d_followed, "d_reach": d_reach},
        )

    def followed_point(self, obs: Observation, pts: np.ndarray, dist: np.ndarray) -> int | None:
        """Index of the nearest point on the followed side (ahead or abeam), None if there is none (ours)."""
        rel = wrap(np.arctan2(pts[:, 1] - obs.position[1], pts[:, 0] - obs.position[0]) - obs.heading)
        on_side = self.side * rel > -np.pi / 6
        if not on_side.any():
            return None
        return int(np.argmin(np.where(on_side, dist, np.inf)))

    def half_width(self, obs: Observation, pts: np.ndarray, d_near: float, normal: float) -> float:
        """Half the sensed free width across the followed wall: from it to the facing obstacle along the normal."""
        travel = free_travel(pts, obs.position, np.array([normal]), self.r_eff, self.task.sensor.range)[0]
        return 0.5 * (d_near + travel + self.r_eff)

    def why_stop(self) -> str:
        """Why boundary following ends: the robot never left the spot, the step limit, or the loop closed."""
        if self.follow_steps > self.options.max_follow_steps:
            return "follow step limit"
        path = np.asarray(self.follow_path)
        # travelled less than loop_radius in all: e.g. a corridor no wider than 2(r + margin), the loop test met the
        # same spot; not the points' spread (a loop round a pillar narrower than loop_radius is a loop; review15)
        if len(path) < 2 or np.hypot(*np.diff(path[:, :2], axis=0).T).sum() < self.options.loop_radius:
            return "no way to move"
        return "loop closed"

    def loop_closed(self, obs: Observation) -> bool:
        """True when the robot is back on its own boundary-following path, going the same way."""
        return self.came_round(self.follow_path, obs)

    def came_round_to_goal(self, obs: Observation) -> bool:
        """True when motion to goal is back on its own path, going the same way, the target not having moved (ours)."""
        if not np.hypot(*(obs.target - self.goal_path_target)) < self.options.loop_radius:  # also NaN: a new path
            self.goal_path, self.goal_path_target = PoseTrail(), np.array(obs.target, dtype=float)
        return self.came_round(self.goal_path, obs)

    def came_round(self, path: PoseTrail, obs: Observation) -> bool:
        """Append the robot's pose to ``path``; True when it is back on an older part of it, going the same way."""
        o = self.options
        path.append(obs.position[0], obs.position[1], obs.heading)
        old = len(path) - max(10, int(4 * o.loop_radius / self.step_len))
        if old <= 0:
            return False
        past = np.asarray(path)[:old]
        near = np.hypot(past[:, 0] - obs.position[0], past[:, 1] - obs.position[1]) < o.loop_radius
        same_way = np.abs(wrap(past[:, 2] - obs.heading)) < LOOP_SAME_WAY
        return bool(np.any(near & same_way))

    def followed_distance(self, obs: Observation) -> float:
        """Least distance to the target of the sensed boundary being followed (the scan blob nearest the robot)."""
        ranges, hit, u = self.scan(obs)
        if not hit.any():
            return math.inf
        pts = obs.position + ranges[:, None] * u
        gap = np.hypot(*(np.roll(pts, -1, axis=0) - pts).T)
        linked = hit & np.roll(hit, -1) & (gap < 2.0 * self.r_eff)  # beam i and i+1 see one boundary
        if self.task.sensor.fov_deg < 360:
            linked[-1] = False
        label = np.concatenate(([0], np.cumsum(~linked[:-1])))
        if linked[-1]:
            label[label == label[-1]] = label[0]  # the blob crossing the scan's wrap-around
        nearest = int(np.argmin(np.where(hit, ranges, np.inf)))
        blob = hit & (label == label[nearest])
        return float(np.min(np.hypot(*(obs.target - pts[blob]).T)))

    def reach(self, obs: Observation, pts: np.ndarray) -> tuple[float, np.ndarray]:
        """d_reach: the least distance to the target over the visible free space (disc-wide), and where it is."""
        ranges, _, u = self.scan(obs)
        free = free_travel(pts, obs.position, obs.angles, self.r_eff, self.task.sensor.range)
        free = np.minimum(free, ranges)
        s = np.clip((obs.target - obs.position) @ u.T, 0.0, free)
        p = obs.position + s[:, None] * u
        d = np.hypot(*(obs.target - p).T)
        i = int(np.argmin(d))
        return float(d[i]), p[i]

    def _leave(self, obs: Observation, pts: np.ndarray) -> Command:
        """Head for the leave point until closer to the target than d_followed, then motion to goal."""
        d_goal = float(np.hypot(*(obs.target - obs.position)))
        self.leave_steps += 1
        arrived = np.hypot(*(self.leave_point - obs.position)) < 0.5 * self.step_len
        too_long = self.leave_steps > 2 * self.task.sensor.range / self.step_len
        if (d_goal < self.d_followed or arrived or too_long) and self._may_switch():
            self.mode = "motion_to_goal"
            self.h_best = math.inf
            return self._motion_to_goal(obs, pts)
        heading = math.atan2(*(self.leave_point - obs.position)[::-1])
        return self._go(obs, pts, heading, "leave", target=self.leave_point.tolist())

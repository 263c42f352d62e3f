"""The plain records that flow through an episode: Task, Observation, Command, Collision, Episode.

The planner sees a :class:`Task` once (what a robot may know before it starts: its own
body, its sensor, the world's bounds) and then one :class:`Observation` per step. It never
sees the world's obstacle list: the environment is unknown to it, as in the seed paper.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping

import numpy as np

from vulturenav.metrics import episode_metrics

OUTCOMES = ("reached", "collision", "timeout", "gave_up")


@dataclass(frozen=True)
class SensorSpec:
    """The lidar's geometry: beam angles relative to the robot's heading, range and noise."""

    range: float
    fov_deg: float
    beams: int
    noise_std: float = 0.0

    @property
    def relative_angles(self) -> np.ndarray:
        """Beam angles (rad) relative to the heading, evenly spread over the field of view."""
        fov = np.deg2rad(self.fov_deg)
        if self.fov_deg >= 360.0:
            return -np.pi + fov * np.arange(self.beams) / self.beams
        if self.beams == 1:
            return np.zeros(1)
        return np.linspace(-fov / 2, fov / 2, self.beams)


@dataclass(frozen=True)
class Task:
    """What the planner is told at reset: everything a robot may know before it starts."""

    start: np.ndarray  # (2,)
    heading: float  # initial heading (rad)
    target: np.ndarray  # (2,) initial target position
    target_tolerance: float
    robot_radius: float
    speed: float  # nominal (= maximum) speed, m/s
    dt: float
    max_turn_rate: float | None  # rad/s, None = unlimited
    bounds: tuple[float, float, float, float]  # xmin, ymin, xmax, ymax; leaving them is a collision
    sensor: SensorSpec
    max_steps: int
    seed: int = 0


@dataclass(frozen=True)
class Observation:
    """What the robot perceives at one step: its pose, the scan, the target, the time."""

    step: int
    t: float
    position: np.ndarray  # (2,)
    heading: float
    angles: np.ndarray  # (beams,) world-frame beam angles
    ranges: np.ndarray  # (beams,) measured range, = sensor range where nothing was hit
    hit: np.ndarray  # (beams,) bool, True where the beam hit an obstacle within range
    target: np.ndarray  # (2,) the target's current position

    @property
    def points(self) -> np.ndarray:
        """World coordinates of the hit points, shape (n_hits, 2)."""
        a, r = self.angles[self.hit], self.ranges[self.hit]
        return self.position + np.column_stack((r * np.cos(a), r * np.sin(a)))


@dataclass(frozen=True)
class Command:
    """A planner's decision: the heading to take (rad), optionally a speed, or giving up."""

    heading: float
    speed: float | None = None  # None = the robot's nominal speed
    give_up: bool = False
    info: Mapping[str, Any] | None = field(default=None, compare=False)  # diagnostics, e.g. candidates


COLLISION_KINDS = ("static", "moving", "bounds")


@dataclass(frozen=True)
class Collision:
    """What the robot touched, and whether a command of its control set avoided it (the world's verdict).

    ``avoidable`` (at fault): from the pose at the start of the step in which contact happened, some
    heading of a fan (within the turn-rate limit) at full speed, or stopping, would have had no
    contact over that step given the obstacles' true motion. See docs/simulation.md.
    """

    step: int  # the step during which contact happened (1 = the first step), as in the event text
    t: float  # time of contact (s)
    kind: str  # one of COLLISION_KINDS
    obstacle: int | None  # index in scenario.obstacles (None for the bounds)
    type: str  # the obstacle's type ('circle', 'polygon', 'wall', 'random_circles'); for the bounds the side
    speed: float  # the obstacle's speed over the step (m/s; 0 for static obstacles and the bounds)
    avoidable: bool  # True = at fault: some command of the control set had no contact over that step

    def describe(self) -> str:
        """One line, e.g. 'moving obstacle 2 (circle, 1.50 m/s), not avoidable'."""
        what = "world bounds" if self.kind == "bounds" else f"{self.kind} obstacle"
        what += f" {self.obstacle}" if self.obstacle is not None else ""
        speed = f", {self.speed:.2f} m/s" if self.kind == "moving" else ""
        fault = "avoidable (at fault)" if self.avoidable else "not avoidable"
        return f"{what} ({self.type}{speed}), {fault}"


@dataclass(frozen=True)
class Episode:
    """The record of one run: per-step arrays and the outcome.

    ``poses`` has one row per time instant (steps + 1 rows: x, y, heading); ``commands`` one per
    step. ``clearance`` is the true distance from the robot's surface to the nearest obstacle
    surface at each instant (inf in an empty world).
    """

    scenario: str
    planner: str
    seed: int
    outcome: str
    dt: float
    times: np.ndarray  # (n+1,)
    poses: np.ndarray  # (n+1, 3)
    targets: np.ndarray  # (n+1, 2)
    commands: np.ndarray  # (n, 2) heading, speed
    obstacles: np.ndarray  # (n+1, k, 2) centres of the moving obstacles (k may be 0)
    obstacle_radii: np.ndarray  # (k,) radii of the moving obstacles
    clearance: np.ndarray  # (n+1,)
    planner_ms: np.ndarray  # (n,)
    wall_time_s: float
    events: tuple[str, ...] = ()
    collisions: tuple[Collision, ...] = ()  # one per collision event (an episode ends at its first)
    infos: tuple[Mapping[str, Any] | None, ...] = field(default=(), compare=False, repr=False)

    @property
    def steps(self) -> int:
        """Number of control steps taken."""
        return len(self.commands)

    @property
    def trajectory(self) -> np.ndarray:
        """Robot positions, shape (n+1, 2)."""
        return self.poses[:, :2]

    @property
    def success(self) -> bool:
        """True when the robot reached the target."""
        return self.outcome == "reached"

    def to_dict(self, timings: bool = True) -> dict[str, Any]:
        """A JSON-ready dict of the metrics and the trajectory; ``timings=False`` drops wall times."""
        out: dict[str, Any] = {"scenario": self.scenario, "planner": self.planner, "seed": self.seed}
        out.update(episode_metrics(self))
        if not timings:
            for key in ("planner_ms_mean", "planner_ms_p95", "wall_time_s"):
                out.pop(key, None)
        out["events"] = list(self.events)
        out["collisions"] = [asdict(c) for c in self.collisions]
        out["trajectory"] = self.trajectory.tolist()
        return out

    def to_json(self, timings: bool = True, **kwargs: Any) -> str:
        """The episode as JSON (see :meth:`to_dict`)."""
        return json.dumps(self.to_dict(timings=timings), **kwargs)

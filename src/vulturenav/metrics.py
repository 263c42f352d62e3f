"""Metrics of an Episode: outcome, what was hit and whether avoidably, path length, clearance, turning, timing."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from vulturenav.angles import wrap_angle

if TYPE_CHECKING:  # annotations only: core imports this module
    from vulturenav.core import Episode

METRIC_NAMES = (
    "outcome", "success", "collision_kind", "collisions_at_fault", "steps", "sim_time", "path_length",
    "min_clearance", "mean_clearance",
    "total_turning", "max_turn", "planner_ms_mean", "planner_ms_p95", "wall_time_s",
)


def path_length(trajectory: np.ndarray) -> float:
    """Sum of the straight segments between consecutive positions."""
    return float(np.hypot(*np.diff(trajectory, axis=0).T).sum()) if len(trajectory) > 1 else 0.0


def turning(headings: np.ndarray) -> np.ndarray:
    """Absolute heading changes |Δθ| between consecutive headings, wrapped to [0, π]."""
    return np.abs(wrap_angle(np.diff(headings)))


CIRCLING_WINDOW_S = 10.0  # the window of the circling measure (s) ...
CIRCLING_FRACTION = 0.05  # ... and the share of the window's nominal travel below which it is circling


def circling_windows(trajectory: np.ndarray, dt: float, speed: float, window_s: float = CIRCLING_WINDOW_S,
                     fraction: float = CIRCLING_FRACTION) -> int:
    """How many windows of ``window_s`` have a net displacement below ``fraction`` x speed x window_s (0 = none).

    "Circling in place": over 10 s the robot ends up less than 5 % of what it could have driven
    (0.25 m at 0.5 m/s) from where it was, whether it turned on the spot, looped or waited.
    Windows are taken at every step (they overlap); an episode shorter than one window has none.
    """
    p = np.asarray(trajectory, float)[:, :2]
    k = int(round(window_s / dt))
    if k < 1 or len(p) <= k:
        return 0
    return int((np.hypot(*(p[k:] - p[:-k]).T) < fraction * speed * window_s).sum())


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def episode_metrics(ep: Episode) -> dict[str, Any]:
    """The metrics of one episode as a JSON-ready dict (None where undefined, e.g. no obstacles)."""
    turns = turning(ep.poses[:, 2])
    ms = ep.planner_ms
    return {
        "outcome": ep.outcome,
        "success": ep.success,
        "collision_kind": ep.collisions[-1].kind if ep.collisions else None,  # static, moving, bounds
        "collisions_at_fault": sum(c.avoidable for c in ep.collisions),  # avoidable ones (docs/simulation.md)
        "steps": ep.steps,
        "sim_time": float(ep.times[-1]),
        "path_length": path_length(ep.trajectory),
        "min_clearance": _finite_or_none(ep.clearance.min()),
        "mean_clearance": _finite_or_none(ep.clearance.mean()),
        "total_turning": float(turns.sum()),
        "max_turn": float(turns.max()) if len(turns) else 0.0,
        "planner_ms_mean": float(ms.mean()) if len(ms) else 0.0,
        "planner_ms_p95": float(np.percentile(ms, 95)) if len(ms) else 0.0,
        "wall_time_s": float(ep.wall_time_s),
    }

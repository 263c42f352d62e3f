"""Scan helpers shared by the baseline planners: obstacle points, sector distances, free travel.

Everything here works on what a planner may know: the Observation (pose, beams, hit points)
and the Task (bounds, robot radius, sensor). The world's bounds are not seen by the lidar, so
they are turned into virtual wall points here and treated as known walls.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from vulturenav.angles import TWO_PI, wrap_angle
from vulturenav.angles import wrap_angle as wrap  # noqa: F401  (the old name, re-exported)
from vulturenav.core import Observation, Task



@lru_cache(maxsize=1)
def kernels():
    """The compiled scan kernels (planners/_scan_kernels.py), imported on first use (numba is slow to import)."""
    from vulturenav.planners import _scan_kernels

    return _scan_kernels


def unit(angle) -> np.ndarray:
    """Unit vectors of the angles, shape (..., 2)."""
    angle = np.asarray(angle, dtype=float)
    return np.stack((np.cos(angle), np.sin(angle)), axis=-1)


def wall_points(bounds, position: np.ndarray, reach: float, spacing: float = 0.1) -> np.ndarray:
    """Points every ``spacing`` on the world's bounds within ``reach`` of ``position``, shape (n, 2)."""
    xmin, ymin, xmax, ymax = bounds
    x, y = float(position[0]), float(position[1])
    parts = []
    for fixed, lo, hi, centre, is_x in (
        (xmin, ymin, ymax, y, True),
        (xmax, ymin, ymax, y, True),
        (ymin, xmin, xmax, x, False),
        (ymax, xmin, xmax, x, False),
    ):
        off = abs((x if is_x else y) - fixed)
        if off > reach:
            continue
        half = np.sqrt(reach**2 - off**2)
        a, b = max(lo, centre - half), min(hi, centre + half)
        if b < a:
            continue
        s = np.arange(np.floor(a / spacing), np.ceil(b / spacing) + 1) * spacing
        s = s[(s >= lo) & (s <= hi)]
        f = np.full_like(s, fixed)
        parts.append(np.column_stack((f, s)) if is_x else np.column_stack((s, f)))
    return np.concatenate(parts) if parts else np.empty((0, 2))


def obstacle_points(obs: Observation, task: Task, extra: np.ndarray | None = None) -> np.ndarray:
    """The scan's hit points, the nearby bound walls and any ``extra`` (remembered) points."""
    parts = [obs.points, wall_points(task.bounds, obs.position, task.sensor.range)]
    if extra is not None and len(extra):
        parts.append(extra)
    return np.concatenate(parts)


def virtual_scan(obs: Observation, task: Task) -> tuple[np.ndarray, np.ndarray]:
    """The scan with the world's bounds added as walls: (ranges, hit), one entry per beam."""
    u = unit(obs.angles)
    xmin, ymin, xmax, ymax = task.bounds
    lo = np.array([xmin, ymin]) - obs.position
    hi = np.array([xmax, ymax]) - obs.position
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(u > 0, hi / u, np.where(u < 0, lo / u, np.inf))
    wall = np.clip(t.min(axis=1), 0.0, None)
    ranges = np.minimum(obs.ranges, wall)
    hit = obs.hit | (wall <= obs.ranges)
    return ranges, hit & (ranges < task.sensor.range + 1e-9)


def sector_distances(
    points: np.ndarray, position: np.ndarray, heading: float, edges: np.ndarray, far: float
) -> np.ndarray:
    """Nearest point distance in each sector of robot-relative bearing [edges[i], edges[i+1]); ``far`` if empty."""
    out = np.full(len(edges) - 1, float(far))
    if len(points) == 0:
        return out
    d = points - position
    dist = np.hypot(d[:, 0], d[:, 1])
    rel = wrap_angle(np.arctan2(d[:, 1], d[:, 0]) - heading)
    idx = np.searchsorted(edges, rel, side="right") - 1
    ok = (idx >= 0) & (idx < len(out)) & (dist < far)
    np.minimum.at(out, idx[ok], dist[ok])
    return out


def free_travel(points: np.ndarray, position: np.ndarray, headings: np.ndarray, radius: float, cap: float) -> np.ndarray:
    """How far a disc of ``radius`` can move straight along each heading before touching a point (capped).

    A point blocks a heading when the disc moving along it would touch the point; a point the
    disc already overlaps blocks only the headings that approach it. Compiled
    (``_scan_kernels.free_travel``: only the headings a point can block are tested against it).
    """
    headings = np.atleast_1d(np.asarray(headings, dtype=float))
    if len(points) == 0:
        return np.full(headings.shape, float(cap))
    d = points - position
    wrapped = wrap(headings)
    order = np.argsort(wrapped, kind="stable")
    return kernels().free_travel(np.ascontiguousarray(d[:, 0]), np.ascontiguousarray(d[:, 1]), np.cos(headings),
                                 np.sin(headings), wrapped[order], order, float(radius), float(cap))


def free_heading(
    desired: float, points: np.ndarray, position: np.ndarray, radius: float, need: float, sweep: int = 0, n: int = 120
) -> tuple[bool, float]:
    """The heading nearest to ``desired`` along which a disc can travel ``need``: (found, heading).

    ``sweep`` = 0 searches both ways alternately; +1 / -1 searches counter-clockwise / clockwise only.
    """
    if sweep == 0:
        offsets = np.concatenate(([0.0], np.repeat(np.arange(1, n // 2 + 1), 2) * np.tile([1, -1], n // 2)))
    else:
        offsets = sweep * np.arange(n)
    cand = desired + offsets * (TWO_PI / n)
    ok = free_travel(points, position, cand, radius, need) >= need - 1e-9
    if not ok.any():
        return False, float(wrap_angle(desired))
    return True, float(wrap_angle(cand[np.argmax(ok)]))


class PointMemory:
    """Obstacle points seen before, on a grid; points the current scan sees through are forgotten."""

    # decoding a key: column 0 is the high half (an arithmetic shift, all bits kept), column 1 the low 32 bits
    _SHIFT = np.array([32, 0], dtype=np.int64)
    _MASK = np.array([-1, 0xFFFFFFFF], dtype=np.int64)

    def __init__(self, cell: float = 0.1, max_points: int = 20000) -> None:
        self.cell = cell
        self.max_points = max_points
        self.keys = np.empty(0, dtype=np.int64)
        self._decoded = (None, None)  # (keys array, its points): update and the planner both ask for them
        self._beams = (None, None, 0.0)  # (sensor, its relative beam angles, the beam step)

    def update(self, obs: Observation, task: Task) -> None:
        """Forget points the beams passed through, then add the current hit points."""
        kept = self.keys
        if len(kept):
            # the keys of the remembered points are the stored keys themselves (decoding and re-encoding a key
            # gives it back), so only the seen-through ones are dropped; sort + dedupe is what np.unique does
            kept = kept[~self._seen_through(self._points(), obs, task)]
        keys = np.concatenate((kept, self._key(obs.points)))
        keys.sort()
        if len(keys) > 1:
            first = np.empty(len(keys), dtype=bool)
            first[0] = True
            np.not_equal(keys[1:], keys[:-1], out=first[1:])
            keys = keys[first]
        if len(keys) > self.max_points:  # keep the points nearest to the robot
            self.keys = keys
            d = np.hypot(*(self.points() - obs.position).T)
            keys = keys[np.argsort(d, kind="stable")[: self.max_points]]
        self.keys = keys

    def points(self) -> np.ndarray:
        """The remembered points (cell centres), shape (n, 2)."""
        return self._points().copy()

    def _points(self) -> np.ndarray:
        """The remembered points, decoded once per ``keys`` array (replaced by update, never edited); read-only."""
        keys, pts = self._decoded
        if keys is not self.keys:
            keys = self.keys
            # int64 * float converts exactly as .astype(float) does
            pts = (((keys[:, None] >> self._SHIFT) & self._MASK) - (1 << 30)) * float(self.cell)
            self._decoded = (keys, pts)
        return pts

    def _key(self, pts: np.ndarray) -> np.ndarray:
        """Integer keys of the grid cells containing ``pts``."""
        ij = np.round(pts / self.cell).astype(np.int64) + (1 << 30)
        return (ij[:, 0] << 32) | ij[:, 1]

    def _seen_through(self, pts: np.ndarray, obs: Observation, task: Task) -> np.ndarray:
        """Mask of points lying in front of where a current beam ended (so no longer there)."""
        sensor = task.sensor
        cached, beams, step = self._beams
        if cached is not sensor:  # SensorSpec is frozen: its beams are computed once
            beams = sensor.relative_angles
            step = beams[1] - beams[0] if len(beams) >= 2 else 0.0
            self._beams = (sensor, beams, step)
        n = len(beams)
        if n < 2:
            return np.zeros(len(pts), bool)
        d = pts - obs.position
        dist = np.hypot(d[:, 0], d[:, 1])
        rel = np.arctan2(d[:, 1], d[:, 0])
        rel -= obs.heading
        wrap_angle(rel, out=rel)
        if sensor.fov_deg >= 360:
            off = rel - beams[0]
            idx = np.rint(wrap_angle(off, out=off) / step).astype(int)
            idx %= n  # in [0, n): no range check, no clipping
            gap = beams[idx] - rel
            valid = np.abs(wrap_angle(gap, out=gap)) < step
        else:
            idx = np.rint((rel - beams[0]) / step).astype(int)
            inside = (idx >= 0) & (idx < n)
            np.clip(idx, 0, n - 1, out=idx)
            gap = beams[idx] - rel
            valid = inside & (np.abs(wrap_angle(gap, out=gap)) < step)
        # dist < r - 2 cell and dist < range  <=>  dist < min(r - 2 cell, range), taken per beam
        limit = np.minimum(obs.ranges - 2 * self.cell, sensor.range, dtype=np.float64)
        return valid & (dist < limit[idx])


"""The sensing phase: scan clustering, association, velocity estimates, static/moving classification.

The seed paper (Abed, Lutfy & Al-Doori 2022, Sec. 3.2): the robot "estimates the direction of
the moving obstacle ... If the position of the obstacle does not change, the obstacle is static.
Otherwise, the obstacle is dynamic." Here that test is made per cluster of lidar hits:

* clusters are runs of consecutive hit beams whose hit points lie within ``gap`` of each other;
* a cluster is *persistent* when most of its points fall where something was hit in an earlier
  step (a coarse, dilated grid of past hits) — a static surface stays where it was, whatever the
  viewpoint; a moving body's surface does not;
* clusters are associated with the previous step's by nearest centroid inside a gate, and their
  velocity is the smoothed centroid displacement per step;
* a cluster is *moving* when it was associated, is not persistent and its speed exceeds a threshold.

Everything works on arrays; the only loop-free association is a nearest-centroid match.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vulturenav.planners._memory import sense_kernels


def cluster_scan(points: np.ndarray, beam_index: np.ndarray, n_beams: int, gap: float,
                 full_circle: bool) -> tuple[np.ndarray, int]:
    """Label hit points (in beam order) into clusters: (labels (n,), number of clusters)."""
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=np.intp), 0
    d = points[1:] - points[:-1]
    brk = np.hypot(d[:, 0], d[:, 1]) > gap
    brk |= (beam_index[1:] - beam_index[:-1]) != 1
    labels = np.empty(n, dtype=np.intp)
    labels[0] = 0
    np.add.accumulate(brk, dtype=np.intp, out=labels[1:])  # cumsum, without a buffered bool -> int cast
    k = int(labels[-1]) + 1
    seam = full_circle and k > 1 and beam_index[0] == 0 and beam_index[-1] == n_beams - 1
    if seam and math.dist(points[0], points[-1]) <= gap:  # the run crosses the scan's seam
        labels[labels == k - 1] = 0
        k -= 1
    return labels, k


def cluster_stats(points: np.ndarray, labels: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Centroids (k, 2) and point counts (k,) of the clusters."""
    cnt = np.bincount(labels, minlength=k).astype(float)
    cx = np.bincount(labels, weights=points[:, 0], minlength=k) / cnt
    cy = np.bincount(labels, weights=points[:, 1], minlength=k) / cnt
    return np.column_stack((cx, cy)), cnt


class HitHistory:
    """Coarse grid of where anything was hit in earlier steps, dilated by one cell."""

    def __init__(self, bounds, cell: float, pad: float):
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        span = max(xmax - xmin, ymax - ymin) + 2 * pad
        self.cell = max(float(cell), span / 2000.0)
        self.inv = 1.0 / self.cell
        self.x0, self.y0 = xmin - pad, ymin - pad
        self.nx = int(np.ceil((xmax - xmin + 2 * pad) * self.inv)) + 3
        self.ny = int(np.ceil((ymax - ymin + 2 * pad) * self.inv)) + 3
        self.grid = np.zeros(self.nx * self.ny, dtype=bool)  # flat, row-major (ix * ny + iy)
        self.hit = np.zeros(self.nx * self.ny, dtype=bool)  # the cells hit themselves (not dilated)
        self._ring = (np.arange(-1, 2)[:, None] * self.ny + np.arange(-1, 2)[None, :]).ravel()
        self.origin = np.array([self.x0, self.y0])
        self.hi = np.array([self.nx - 2, self.ny - 2])
        self._stride = np.array([self.ny, 1], dtype=np.intp)  # (ix, iy) @ stride = flat index

    def _flat(self, points: np.ndarray) -> np.ndarray:
        """Flat cell index of each point (kept one cell away from the grid's edge)."""
        a = ((points - self.origin) * self.inv).astype(np.intp)
        np.maximum(a, 1, out=a)
        np.minimum(a, self.hi, out=a)
        return a @ self._stride

    def seen_then_mark(self, points: np.ndarray) -> np.ndarray:
        """True for points within about one cell of an earlier hit; then remember these hits (dilated)."""
        flat = self._flat(points)
        seen = self.grid[flat]
        # a cell hit before had its neighbourhood marked then: only the newly hit cells need marking
        new = flat[~self.hit[flat]]
        if len(new):
            self.hit[new] = True
            self.grid[new[:, None] + self._ring] = True
        return seen


@dataclass
class Clusters:
    """One scan's clusters: labels per hit point, centroids, velocities and the moving flag."""

    labels: np.ndarray  # (n,)
    centroids: np.ndarray  # (k, 2)
    velocity: np.ndarray  # (k, 2)
    moving: np.ndarray  # (k,) bool
    point_moving: np.ndarray  # (n,) bool


class Tracker:
    """Clusters each scan, associates clusters over time and classifies them static or moving."""

    def __init__(self, bounds, dt: float, gap: float, history_cell: float, gate: float,
                 speed_threshold: float, persistence: float = 0.5, smoothing: float = 0.5, pad: float = 6.0,
                 compiled: bool = False, associate: bool = True):
        self.dt, self.gap, self.gate = float(dt), float(gap), float(gate)
        self.speed_threshold, self.persistence, self.smoothing = speed_threshold, persistence, smoothing
        self.history = HitHistory(bounds, history_cell, pad)
        self.prev_c = np.zeros((0, 2))
        self.prev_v = np.zeros((0, 2))
        # associate=False: the paper's test alone, a cluster not where hits were is moving, velocity unknown (0)
        self.associate = bool(associate)
        # update() runs as one numba kernel when compiled, with the same results (_sense_kernels.py)
        self._kernels = sense_kernels() if compiled else None

    def update(self, points: np.ndarray, beam_index: np.ndarray, n_beams: int, full_circle: bool) -> Clusters:
        """Process one scan's hit points (in beam order)."""
        n = len(points)
        if n and self._kernels is not None:
            return self._update_compiled(points, beam_index, n_beams, full_circle)
        seen = self.history.seen_then_mark(points) if n else np.zeros(0, bool)
        if n == 0 or seen.all():  # every hit is where hits were before: nothing can be moving
            self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))
            z = np.zeros((0, 2))
            return Clusters(np.zeros(n, np.intp), z, z, np.zeros(0, bool), np.zeros(n, bool))
        labels, k = cluster_scan(points, beam_index, n_beams, self.gap, full_circle)
        cnt = np.bincount(labels, minlength=k)
        persistent = np.bincount(labels, weights=seen, minlength=k) / cnt
        candidate = persistent < self.persistence  # only a cluster that is not where hits were can move
        if not candidate.any():  # nothing can move: keep no tracks (a track needs an unexplained cluster to start)
            self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))
            return Clusters(labels, np.zeros((0, 2)), np.zeros((k, 2)), np.zeros(k, dtype=bool), np.zeros(n, bool))
        cent, _ = cluster_stats(points, labels, k)
        vel = np.zeros((k, 2))
        moving = np.zeros(k, dtype=bool)
        if not self.associate:
            return Clusters(labels, cent, vel, candidate, candidate[labels])
        if len(self.prev_c):
            d = np.hypot(cent[:, None, 0] - self.prev_c[None, :, 0], cent[:, None, 1] - self.prev_c[None, :, 1])
            j = d.argmin(axis=1)
            matched = d[np.arange(k), j] <= self.gate
            raw = (cent - self.prev_c[j]) / self.dt
            pv = self.prev_v[j]
            fresh = (pv[:, 0] == 0.0) & (pv[:, 1] == 0.0)  # a new track starts from its first estimate
            ema = np.where(fresh[:, None], raw, self.smoothing * raw + (1 - self.smoothing) * pv)
            vel = np.where(matched[:, None], ema, 0.0)
            moving = candidate & matched & (np.hypot(vel[:, 0], vel[:, 1]) > self.speed_threshold)
            vel[~candidate] = 0.0
        self.prev_c, self.prev_v = cent, vel
        return Clusters(labels, cent, vel, moving, moving[labels])

    def _update_compiled(self, points: np.ndarray, beam_index: np.ndarray, n_beams: int,
                         full_circle: bool) -> Clusters:
        """update() for n > 0 points through the numba kernel."""
        h, K = self.history, self._kernels
        # cluster_scan's seam test, here: math.dist is not numpy's hypot to the last bit
        seam_close = bool(full_circle and beam_index[0] == 0 and beam_index[-1] == n_beams - 1
                          and math.dist(points[0], points[-1]) <= self.gap)
        outcome, labels, cent, vel, moving, point_moving = K.track(
            points, beam_index, seam_close, self.gap, h.grid, h.hit, h.x0, h.y0, h.inv, h.nx - 2, h.ny - 2, h.ny,
            self.prev_c, self.prev_v, self.dt, self.gate, self.smoothing, self.speed_threshold, self.persistence,
            self.associate)
        if outcome == K.TRACKED and self.associate:
            self.prev_c, self.prev_v = cent, vel
        else:
            self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))
        return Clusters(labels, cent, vel, moving, point_moving)

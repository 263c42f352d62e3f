"""Readable numpy oracles of the seed-paper planner's compiled kernels (clarity, not speed).

Each is written from the definition (docs/planner.md), array by array: the tracker (clusters,
persistence, association, velocities), the static memory (add, query, clear), carving, and Eq. 5
with the feasibility test for one heading. AVOA's moves have theirs in tests/test_optim_avoa.py
(``reference_moves``: the authors' formulas vulture by vulture).
"""

from __future__ import annotations

import math

import numpy as np


# ----------------------------------------------------------------------------- tracker
def cluster_scan(points, beam_index, n_beams, gap, full_circle):
    """Runs of consecutive hit beams whose points are within ``gap``; a run across the seam is one."""
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=np.intp), 0
    brk = np.hypot(*(points[1:] - points[:-1]).T) > gap
    brk |= np.diff(beam_index) != 1
    labels = np.concatenate(([0], np.cumsum(brk))).astype(np.intp)
    k = int(labels[-1]) + 1
    seam = full_circle and k > 1 and beam_index[0] == 0 and beam_index[-1] == n_beams - 1
    if seam and math.dist(points[0], points[-1]) <= gap:
        labels[labels == k - 1] = 0
        k -= 1
    return labels, k


class TrackerOracle:
    """The tracker of docs/planner.md with numpy arrays: persistence grid, association, smoothed velocity."""

    def __init__(self, bounds, dt, gap, history_cell, gate, speed_threshold, persistence=0.5, smoothing=0.5,
                 pad=6.0, associate=True):
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        span = max(xmax - xmin, ymax - ymin) + 2 * pad
        self.cell = max(float(history_cell), span / 2000.0)
        self.x0, self.y0 = xmin - pad, ymin - pad
        self.nx = int(np.ceil((xmax - xmin + 2 * pad) / self.cell)) + 3
        self.ny = int(np.ceil((ymax - ymin + 2 * pad) / self.cell)) + 3
        self.dilated = np.zeros((self.nx, self.ny), bool)
        self.hit = np.zeros((self.nx, self.ny), bool)
        self.dt, self.gap, self.gate, self.threshold = dt, gap, gate, speed_threshold
        self.persistence, self.smoothing, self.associate = persistence, smoothing, associate
        self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))

    def _cells(self, points):
        inv = 1.0 / self.cell
        i = np.clip(((points[:, 0] - self.x0) * inv).astype(np.intp), 1, self.nx - 2)
        j = np.clip(((points[:, 1] - self.y0) * inv).astype(np.intp), 1, self.ny - 2)
        return i, j

    def update(self, points, beams, n_beams, full_circle):
        """(labels, centroids, velocity, moving per cluster, moving per point) of one scan."""
        n = len(points)
        none = (np.zeros(n, np.intp), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, bool), np.zeros(n, bool))
        if n == 0:
            self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))
            return none
        i, j = self._cells(points)
        seen = self.dilated[i, j].copy()  # within a cell of an earlier hit
        for a, b in zip(i, j):
            if not self.hit[a, b]:
                self.hit[a, b] = True
                self.dilated[a - 1:a + 2, b - 1:b + 2] = True
        if seen.all():
            self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))
            return none
        labels, k = cluster_scan(points, beams, n_beams, self.gap, full_circle)
        candidate = np.array([seen[labels == c].mean() < self.persistence for c in range(k)])
        if not candidate.any():
            self.prev_c, self.prev_v = np.zeros((0, 2)), np.zeros((0, 2))
            return labels, np.zeros((0, 2)), np.zeros((k, 2)), np.zeros(k, bool), np.zeros(n, bool)
        cent = np.array([points[labels == c].mean(axis=0) for c in range(k)])
        vel, moving = np.zeros((k, 2)), np.zeros(k, bool)
        if not self.associate:
            moving = candidate.copy()
        elif len(self.prev_c):
            for c in range(k):
                d = np.hypot(*(cent[c] - self.prev_c).T)
                q = int(np.argmin(d))
                if d[q] <= self.gate:
                    raw = (cent[c] - self.prev_c[q]) / self.dt
                    pv = self.prev_v[q]
                    vel[c] = raw if not pv.any() else self.smoothing * raw + (1 - self.smoothing) * pv
                    moving[c] = candidate[c] and np.hypot(*vel[c]) > self.threshold
                if not candidate[c]:
                    vel[c] = 0.0
        if self.associate:
            self.prev_c, self.prev_v = cent, vel
        return labels, cent, vel, moving, moving[labels]


# ----------------------------------------------------------------------------- memory
class MemoryOracle:
    """The static memory of docs/planner.md as dictionaries: per cell count, last step, sums."""

    def __init__(self, bounds, cell, pad, recent=3):
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        span = max(xmax - xmin, ymax - ymin) + 2 * pad
        self.cell = max(float(cell), span / 2000.0)
        self.x0, self.y0 = xmin - pad, ymin - pad
        self.nx = int(np.ceil((xmax - xmin + 2 * pad) / self.cell)) + 1
        self.ny = int(np.ceil((ymax - ymin + 2 * pad) / self.cell)) + 1
        self.recent = recent
        self.inv = 1.0 / self.cell  # the cell of x is int((x - x0) * inv), as a grid index is computed
        self.cells: dict[int, list] = {}  # flat index -> [count, last, sum_x, sum_y]

    def flat(self, p):
        i = min(max(int((p[0] - self.x0) * self.inv), 0), self.nx - 1)
        j = min(max(int((p[1] - self.y0) * self.inv), 0), self.ny - 1)
        return i * self.ny + j

    def add(self, points, step):
        """One count per cell and step; a cell hit by several points adds the last of them."""
        last_point = {self.flat(p): p for p in points}
        for f, p in last_point.items():
            c = self.cells.setdefault(f, [0, -(10**6), 0.0, 0.0])
            c[0] += 1
            c[1] = step
            c[2] += p[0]
            c[3] += p[1]

    def query(self, center, radius, step):
        """Mean points of the live cells (confirmed, or hit within ``recent`` steps) in the square, row-major."""
        x, y = float(center[0]), float(center[1])
        i0, j0 = divmod(self.flat((x - radius, y - radius)), self.ny)
        i1, j1 = divmod(self.flat((x + radius, y + radius)), self.ny)
        out, cells = [], []
        for f in sorted(self.cells):
            i, j = divmod(f, self.ny)
            n, last, sx, sy = self.cells[f]
            if i0 <= i <= i1 and j0 <= j <= j1 and n > 0 and (n >= 2 or last >= step - self.recent):
                out.append((sx / n, sy / n))
                cells.append(f)
        return np.array(out).reshape(-1, 2), np.array(cells, dtype=np.intp)

    def clear(self, cells):
        for f in cells:
            self.cells.pop(int(f), None)


def carve_oracle(points, position, angles, ranges, max_range, margin, full_circle):
    """True where both beams on either side of a point reach beyond it by ``margin`` (and it is in range)."""
    out = []
    nb = len(angles)
    for q in points:
        d = q - position
        r = math.hypot(d[0], d[1])
        bearing = math.atan2(d[1], d[0])
        if full_circle:
            k0 = min(int(((bearing - angles[0]) * nb / (2 * math.pi)) % nb), nb - 1)
            k1 = (k0 + 1) % nb
        else:
            step = (angles[-1] - angles[0]) / (nb - 1)
            k = int(((bearing - angles[0]) % (2 * math.pi)) / step)
            if k >= nb - 1:
                out.append(False)
                continue
            k0, k1 = k, k + 1
        out.append(bool(ranges[k0] > r + margin and ranges[k1] > r + margin and r < max_range - margin))
    return np.array(out, dtype=bool)


# ----------------------------------------------------------------------------- Eq. 5
def eq5_oracle(theta, p, goal, heading_ref, static, moving, moving_velocity, *, dt, step, r, margin,
               alpha, cap, horizon, bounds=None, feasibility=True):
    """Eq. 5 of one heading and whether it is feasible, from the definitions (no matrix tricks).

    cost = α1·|p' − goal| + α2 / clamp(dist(p', obstacles) − r, 0.001, cap) + α3·|wrap(θ − θ_ref)|,
    obstacles = the static points and the moving points one step ahead.
    """
    u = np.array([math.cos(theta), math.sin(theta)])
    p1 = p + step * u
    obstacles = np.concatenate((static, moving + moving_velocity * dt)) if len(moving) else static
    if len(obstacles):
        clear = min(max(np.hypot(*(obstacles - p1).T).min() - r, 1e-3), cap)
    else:
        clear = cap
    turn = abs((theta - heading_ref + math.pi) % (2 * math.pi) - math.pi)
    cost = alpha[0] * math.dist(p1, goal) + alpha[1] / clear + alpha[2] * turn
    if not feasibility:
        return cost, True
    r_eff = r + margin
    for q in static:  # the swept step p -> p' against each static point (closer still, if already inside)
        rho = math.dist(q, p)
        if rho >= step + r_eff:
            continue
        t = min(max(float((q - p) @ u) / step, 0.0), 1.0)
        if math.dist(q, p + t * step * u) < min(r_eff, rho * (1 - 1e-9) ** 0.5):
            return cost, False
    for q, v in zip(moving, moving_velocity):  # relative motion over the horizon
        rel, w = q - p, horizon * (step * u - v * dt)
        t = min(max(float(rel @ w) / (float(w @ w) + 1e-12), 0.0), 1.0)
        if math.dist(rel, t * w) < min(r_eff, math.hypot(*rel) * (1 - 1e-9) ** 0.5):
            return cost, False
    if bounds is not None:
        xmin, ymin, xmax, ymax = bounds
        if not (xmin + r_eff <= p1[0] <= xmax - r_eff and ymin + r_eff <= p1[1] <= ymax - r_eff):
            return cost, False
    return cost, True

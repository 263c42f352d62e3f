"""A bounded memory of static obstacle points: a coarse occupancy grid over the world's bounds.

Each cell keeps how many steps hit it, when it was last hit and the mean of the hit points
that fell into it, so a query returns one accurate point per occupied cell. A cell hit in at
least two steps is *confirmed*; a cell hit once is kept for ``recent`` steps only (a moving
obstacle seen once must not leave a wall behind). Cells that the current scan sees through
are *carved* (cleared): the beams passed where the memory thought an obstacle was.
The memory's size is fixed by the bounds and the cell size, never by the episode's length.
"""

from __future__ import annotations

import numpy as np

MAX_CELLS = 4_000_000


class StaticMemory:
    """Occupancy grid of remembered static obstacle points (see the module docstring).

    The per-cell arrays are flat (index ``ix * ny + iy``) so that one index array addresses them;
    ``count2``, ``last2`` and ``occ2`` are 2-D views of the same memory for window queries.
    ``occ`` mirrors ``count > 0`` (kept by :meth:`add` and :meth:`clear`): the bool grid is cheaper
    to scan.
    """

    def __init__(self, bounds, cell: float, pad: float, recent: int = 3, compiled: bool = False):
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        span = max(xmax - xmin, ymax - ymin) + 2 * pad
        cell = max(float(cell), span / np.sqrt(MAX_CELLS))
        self.cell, self.inv = cell, 1.0 / cell
        self.x0, self.y0 = xmin - pad, ymin - pad
        self.origin = np.array([self.x0, self.y0])
        self.nx = int(np.ceil((xmax - xmin + 2 * pad) / cell)) + 1
        self.ny = int(np.ceil((ymax - ymin + 2 * pad) / cell)) + 1
        self.hi = np.array([self.nx - 1, self.ny - 1])
        self._stride = np.array([self.ny, 1], dtype=np.intp)  # (ix, iy) @ stride = flat index
        n = self.nx * self.ny
        self.count = np.zeros(n, dtype=np.int32)
        self.last = np.full(n, -(10**6), dtype=np.int32)
        self.sx = np.zeros(n)
        self.sy = np.zeros(n)
        self.occ = np.zeros(n, dtype=bool)
        self.count2 = self.count.reshape(self.nx, self.ny)
        self.occ2 = self.occ.reshape(self.nx, self.ny)
        self.last2 = self.last.reshape(self.nx, self.ny)
        self.recent = int(recent)
        self.version = 0  # bumped whenever a cell becomes occupied or is cleared
        self._kernels = sense_kernels() if compiled else None  # add and query compiled, same results
        self._visited = np.zeros(n, dtype=bool) if compiled else None  # add's scratch, all False between calls

    def flat(self, points: np.ndarray) -> np.ndarray:
        """Flat cell index (clipped to the grid) of each point (n, 2)."""
        a = ((points - self.origin) * self.inv).astype(np.intp)
        np.maximum(a, 0, out=a)
        np.minimum(a, self.hi, out=a)
        return a @ self._stride

    def add(self, points: np.ndarray, step: int) -> None:
        """Record static hit points (n, 2) seen at ``step``: one count per cell and step.

        With several points in one cell, fancy-index assignment keeps one of them, consistently for
        the count and the sums (call at most once per step).
        """
        if not len(points):
            return
        if self._kernels is not None:
            if self._kernels.memory_add(points, step, self.count, self.last, self.sx, self.sy, self.occ,
                                        self._visited, self.x0, self.y0, self.inv, self.nx - 1, self.ny - 1,
                                        self.ny):
                self.version += 1
            return
        k = self.flat(points)
        if not self.occ[k].all():
            self.version += 1
            self.occ[k] = True
        self.count[k] += 1
        self.last[k] = step
        self.sx[k] += points[:, 0]
        self.sy[k] += points[:, 1]

    def window(self, center: np.ndarray, radius: float) -> tuple[slice, slice]:
        """The grid slices covering the square of half-side ``radius`` around ``center``."""
        x, y = float(center[0]), float(center[1])
        i0 = min(max(int((x - radius - self.x0) * self.inv), 0), self.nx - 1)
        i1 = min(max(int((x + radius - self.x0) * self.inv), 0), self.nx - 1)
        j0 = min(max(int((y - radius - self.y0) * self.inv), 0), self.ny - 1)
        j1 = min(max(int((y + radius - self.y0) * self.inv), 0), self.ny - 1)
        return slice(i0, i1 + 1), slice(j0, j1 + 1)

    def live(self, count: np.ndarray, last: np.ndarray, step: int) -> np.ndarray:
        """Mask of cells that count as occupied at ``step``: confirmed, or hit recently."""
        return (count >= 2) | ((count == 1) & (last >= step - self.recent))

    def query(self, center: np.ndarray, radius: float, step: int) -> tuple[np.ndarray, np.ndarray]:
        """Remembered points within the square around ``center``: (points (m, 2), flat cell indices)."""
        if self._kernels is not None:
            return self._kernels.memory_query(float(center[0]), float(center[1]), radius, step, self.recent,
                                              self.count, self.last, self.sx, self.sy, self.occ, self.x0,
                                              self.y0, self.inv, self.nx, self.ny)
        wx, wy = self.window(center, radius)
        k, jj = np.nonzero(self.occ2[wx, wy])
        k *= self.ny
        k += jj
        k += wx.start * self.ny + wy.start
        n = self.count[k]
        if n.min(initial=2) < 2:  # drop the cells hit once, long ago
            keep = (n >= 2) | (self.last[k] >= step - self.recent)
            k, n = k[keep], n[keep]
        pts = np.empty((len(n), 2))
        np.divide(self.sx[k], n, out=pts[:, 0])
        np.divide(self.sy[k], n, out=pts[:, 1])
        return pts, k

    def clear(self, k: np.ndarray) -> None:
        """Forget the given cells (flat indices)."""
        if len(k):
            self.count[k] = 0
            self.occ[k] = False
            self.sx[k] = 0.0
            self.sy[k] = 0.0
            self.version += 1

    def occupied(self, step: int) -> np.ndarray:
        """The whole grid's live-occupancy mask (nx, ny), for the map-based escape."""
        return self.live(self.count2, self.last2, step)


def carve(points: np.ndarray, position: np.ndarray, angles: np.ndarray, ranges: np.ndarray,
          max_range: float, margin: float, full_circle: bool, compiled: bool = False):
    """Which remembered points the scan sees through (both neighbouring beams pass beyond them).

    Returns (mask, offsets from the robot (m, 2), distances (m,)) so that callers reuse the geometry.
    With ``compiled``, the same through a numba kernel (the bearings still from numpy's arctan2).
    """
    d = points - position
    if compiled:
        cut, dist = sense_kernels().carve(d, np.arctan2(d[:, 1], d[:, 0]), angles[0], angles[-1], ranges,
                                           max_range, margin, full_circle)
        return cut, d, dist
    dist = np.hypot(d[:, 0], d[:, 1])
    nb = len(angles)
    if full_circle:
        k = np.arctan2(d[:, 1], d[:, 0])
        k -= angles[0]
        k *= nb / (2 * np.pi)
        k0 = np.mod(k, nb).astype(np.intp)  # the beam just before the point; k0 + 1 the one after
        np.minimum(k0, nb - 1, out=k0)
        # the beam after the last one is the first: wrap instead of appending ranges[0]
        beyond = np.minimum(ranges[k0], ranges.take(k0 + 1, mode="wrap")) > dist + margin
        beyond &= dist < max_range - margin
        return beyond, d, dist
    step = (angles[-1] - angles[0]) / (nb - 1)
    k = np.mod(np.arctan2(d[:, 1], d[:, 0]) - angles[0], 2 * np.pi) / step
    k0 = k.astype(np.intp)
    ok = k0 < nb - 1  # outside the field of view: nothing to say
    np.minimum(k0, nb - 2, out=k0)
    beyond = np.minimum(ranges[k0], ranges[k0 + 1]) > dist + margin
    return ok & beyond & (dist < max_range - margin), d, dist


def sense_kernels():
    """The compiled sensing kernels (planners/_sense_kernels.py), imported only when used (numba is slow to import)."""
    from vulturenav.planners import _sense_kernels

    return _sense_kernels

"""Compiled grid kernels of the map-based escape (escape.MapGuidance): clearance field and shortest path.

Both work on the grid directly, with no graph built and no pass over the whole grid that the
answer does not need:

* :class:`ClearanceField` is the Euclidean distance transform truncated at the largest clearance
  the escape ever asks about: every occupied cell stamps the distances of its disc of that radius
  (cost: occupied cells x disc, not the grid's area). Below the truncation it equals
  ``scipy.ndimage.distance_transform_edt(~occupied) * cell`` exactly (the same
  ``sqrt(di² + dj²) * cell``); at or beyond it, ``inf``. Its pooled blocked grid (a plan cell is
  blocked when a memory cell in it is closer than the inflation) is stamped the same way.
* :func:`grid_path` is A* (octile or Manhattan distance as the heuristic: consistent, so the path
  is a shortest one) interleaved step for step with a breadth-first flood from the goal. When the
  goal's component is exhausted without reaching the start, the two are disconnected, so a
  disconnected plan costs about twice the smaller of the two components, not the larger one.
  Its work arrays (:func:`work_buffers`, 8 int32 + 2 float64, 48 bytes per cell) are kept between calls.

tests/test_gridsearch.py checks both against the readable references of tests/oracles.py (scipy's
distance transform, scipy.sparse.csgraph.dijkstra on the grid's graph).
"""

from __future__ import annotations

import math
import threading
from typing import NamedTuple

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True)
_inline = numba.njit(cache=True, nogil=True, inline="always")
_SQRT2 = math.sqrt(2.0)


class ClearanceField:
    """The clearance field of an occupancy grid: the distance (m) between each cell's centre and the
    nearest occupied cell's centre where it is below ``reach``, inf elsewhere.

    Refilled by :meth:`update` from the occupied cells' discs of radius ``reach`` (the previous
    occupied cells' discs are reset first), so a refill costs occupied cells x disc, not the grid's
    area. Equal to ``scipy.ndimage.distance_transform_edt(~occupied) * cell`` below ``reach``.
    """

    def __init__(self, cell: float, reach: float):
        n = int(reach / cell) + 1  # every offset closer than reach has |a|, |b| <= n
        a, b = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
        d = np.sqrt((a * a + b * b).astype(float)) * cell  # as the distance transform computes it
        keep = d < reach
        self.offsets = np.column_stack((a[keep], b[keep])).astype(np.int64)
        self.distances = d[keep]
        self.reach, self.cell = float(reach), float(cell)
        self.field = np.empty((0, 0))
        self.cells = np.empty(0, np.int64)  # flat indices of the occupied cells the field was filled from

    def update(self, occupied: np.ndarray) -> np.ndarray:
        """Refill the field for ``occupied`` (a boolean grid) and return it (the same array between calls of one shape)."""
        if self.field.shape != occupied.shape:
            self.field = np.full(occupied.shape, np.inf)
            self.cells = np.empty(0, np.int64)
        cells = np.flatnonzero(occupied)
        _refill(self.field, self.cells, cells, self.offsets, self.distances)
        self.cells = cells
        return self.field

    def blocked(self, factor: int, inflation: float, outside: np.ndarray) -> np.ndarray:
        """The grid pooled by ``factor`` (block-max) of the cells closer than ``inflation`` to an occupied cell, or ``outside``."""
        out = outside.copy()
        nx, ny = self.field.shape
        _stamp_pooled(out, self.cells, nx, ny, self.offsets, self.distances, inflation, factor)
        return out


@_jit
def _refill(field, previous, cells, offsets, distances):
    """Reset the discs of the ``previous`` occupied cells (flat indices) to inf, then stamp those of ``cells``."""
    nx, ny = field.shape
    for c in previous:
        i, j = c // ny, c % ny
        for k in range(offsets.shape[0]):
            a, b = i + offsets[k, 0], j + offsets[k, 1]
            if 0 <= a < nx and 0 <= b < ny:
                field[a, b] = np.inf
    for c in cells:
        i, j = c // ny, c % ny
        for k in range(offsets.shape[0]):
            a, b = i + offsets[k, 0], j + offsets[k, 1]
            if 0 <= a < nx and 0 <= b < ny and distances[k] < field[a, b]:
                field[a, b] = distances[k]


@_jit
def _stamp_pooled(out, cells, nx, ny, offsets, distances, inflation, factor):
    """Mark in ``out`` (the (nx, ny) grid pooled by ``factor``) every block holding a cell closer than
    ``inflation`` to one of ``cells`` (flat indices)."""
    for c in cells:
        i, j = c // ny, c % ny
        for k in range(offsets.shape[0]):
            if distances[k] < inflation:
                a, b = i + offsets[k, 0], j + offsets[k, 1]
                if 0 <= a < nx and 0 <= b < ny:
                    out[a // factor, b // factor] = True


# columns of SearchBuffers.cells: one row per grid cell, so one cache line holds all a step touches
_STATE, _GS, _GD, _PARENT, _POS, _FLOOD = range(6)


@_inline
def _length(s, d):
    """s + d sqrt 2, from integer step counts. Equal counts give the same float; different counts (below
    the grid's 4·10^6 cells) differ by |Δs + Δd sqrt 2| >= 1 / (|Δs| + |Δd| sqrt 2) > 10^-7 (as
    |Δs² − 2 Δd²| >= 1), far above the rounding (~10^-9), so the floats order lengths exactly."""
    return s + d * _SQRT2


@_inline
def _less(heap_f, heap_g, a, b):
    """Heap order of entries a, b: shorter f first; among equal f, the deeper one (longer g) first."""
    return heap_f[a] < heap_f[b] or (heap_f[a] == heap_f[b] and heap_g[a] > heap_g[b])


@_inline
def _swap(heap, heap_f, heap_g, cells, a, b):
    """Swap heap entries a and b, and their cells' heap indices."""
    heap[a], heap[b] = heap[b], heap[a]
    heap_f[a], heap_f[b] = heap_f[b], heap_f[a]
    heap_g[a], heap_g[b] = heap_g[b], heap_g[a]
    cells[heap[a], _POS] = a
    cells[heap[b], _POS] = b


@_inline
def _sift_up(heap, heap_f, heap_g, cells, k):
    """Move heap entry k up to its place (after a push or a shorter g)."""
    while k > 0:
        parent = (k - 1) >> 1
        if not _less(heap_f, heap_g, k, parent):
            break
        _swap(heap, heap_f, heap_g, cells, k, parent)
        k = parent


@_inline
def _sift_down(heap, heap_f, heap_g, cells, size):
    """Move the heap's first entry down to its place (after a pop moved the last entry there)."""
    k = 0
    while True:
        c = 2 * k + 1
        if c >= size:
            break
        if c + 1 < size and _less(heap_f, heap_g, c + 1, c):
            c += 1
        if not _less(heap_f, heap_g, c, k):
            break
        _swap(heap, heap_f, heap_g, cells, k, c)
        k = c


@_inline
def _heuristic(i, j, gi, gj, diagonal):
    """Octile (Manhattan) distance to the goal as (straight, diagonal) step counts."""
    dx, dy = abs(i - gi), abs(j - gj)
    if diagonal:
        return max(dx, dy) - min(dx, dy), min(dx, dy)
    return dx + dy, 0


class SearchBuffers(NamedTuple):
    """Work arrays of :func:`grid_path` for grids of up to ``len(cells)`` cells, kept between calls
    (fresh arrays of this size cost a page fault per 4 KiB on every call). Per-cell states carry the
    call's stamp, so nothing is cleared between calls."""

    cells: np.ndarray  # (n, 6) int32, per cell: state (2 stamp open, 2 stamp + 1 closed, less: not reached
    #                    in this call), straight and diagonal steps from the start, parent cell, heap index,
    #                    flood (== stamp: the flood from the goal has been here)
    heap: np.ndarray  # (n,) int32: A*'s open cells, a binary heap ...
    heap_f: np.ndarray  # (n,) float64: ... their f = g + heuristic ...
    heap_g: np.ndarray  # (n,) float64: ... and g
    queue: np.ndarray  # (n,) int32: the flood's queue
    stamp: np.ndarray  # (1,) int64: the number of calls so far


def search_buffers(n: int) -> SearchBuffers:
    """Fresh work arrays for grids of up to ``n`` cells."""
    return SearchBuffers(np.zeros((n, 6), np.int32), np.empty(n, np.int32), np.empty(n), np.empty(n),
                         np.empty(n, np.int32), np.zeros(1, np.int64))


_THREAD = threading.local()
_KEEP_CELLS = 1 << 20  # larger grids (48 MiB of work arrays and more: 48 bytes a cell) get fresh arrays, not kept


def work_buffers(n: int) -> SearchBuffers:
    """This thread's work arrays for grids of up to ``n`` cells, grown when needed.

    Shared by every planner of the thread (a grid_path call uses them only while it runs, and
    nogil threads each have their own), so an episode's first plan does not pay for fresh arrays.
    Above ``_KEEP_CELLS`` cells they are made for the call and dropped after it.
    """
    if n > _KEEP_CELLS:
        return search_buffers(n)
    work = getattr(_THREAD, "work", None)
    if work is None or len(work.queue) < n:
        work = _THREAD.work = search_buffers(min(max(n, 2 * len(work.queue) if work is not None else n), _KEEP_CELLS))
    return work


@_jit
def grid_path(blocked, si, sj, gi, gj, diagonal, work):
    """Cells (k, 2) of a shortest path (steps 1, and sqrt 2 with ``diagonal``) from (si, sj) to (gi, gj)
    over the cells not ``blocked`` (start and goal count as free); an empty (0, 2) array when disconnected.

    Lengths are kept as integer counts of straight and diagonal steps (:func:`_length`), so equal
    lengths compare equal and A*'s ties are broken towards the deeper cell. ``work``:
    :func:`search_buffers` of at least the grid's size.
    """
    nx, ny = blocked.shape
    cells, heap, heap_f, heap_g, queue = work.cells, work.heap, work.heap_f, work.heap_g, work.queue
    work.stamp[0] += 1
    stamp = work.stamp[0]
    if 2 * stamp + 1 >= 2**31:  # int32 states: start the stamps again
        cells[:, _STATE] = 0
        cells[:, _FLOOD] = 0
        stamp = work.stamp[0] = 1
    is_open, closed = 2 * stamp, 2 * stamp + 1
    nk = 8 if diagonal else 4
    di = np.array([0, 1, 0, -1, 1, 1, -1, -1])  # the first four: straight steps
    dj = np.array([1, 0, -1, 0, 1, -1, 1, -1])
    flat = blocked.ravel()
    start, goal = si * ny + sj, gi * ny + gj
    hs, hd = _heuristic(si, sj, gi, gj, diagonal)
    cells[start, _GS], cells[start, _GD], cells[start, _PARENT] = 0, 0, -1
    cells[start, _STATE], cells[start, _POS] = is_open, 0
    heap[0], heap_f[0], heap_g[0], size = start, _length(hs, hd), 0.0, 1
    cells[goal, _FLOOD], queue[0], head, tail = stamp, goal, 0, 1
    flooding = start != goal
    found = start == goal
    while size > 0 and not found:
        u = heap[0]  # one A* expansion ...
        size -= 1
        if size > 0:
            heap[0], heap_f[0], heap_g[0] = heap[size], heap_f[size], heap_g[size]
            cells[heap[0], _POS] = 0
            _sift_down(heap, heap_f, heap_g, cells, size)
        cells[u, _STATE] = closed
        if u == goal:
            found = True
            break
        ui, uj = u // ny, u % ny
        us, ud = cells[u, _GS], cells[u, _GD]
        for k in range(nk):
            vi, vj = ui + di[k], uj + dj[k]
            if vi < 0 or vi >= nx or vj < 0 or vj >= ny:
                continue
            v = vi * ny + vj
            state = cells[v, _STATE]
            if state == closed or (flat[v] and v != goal):
                continue
            diag = 1 if k >= 4 else 0
            s, d = us + 1 - diag, ud + diag
            g = _length(s, d)
            if state != is_open or g < _length(cells[v, _GS], cells[v, _GD]):
                cells[v, _GS], cells[v, _GD], cells[v, _PARENT] = s, d, u
                hs, hd = _heuristic(vi, vj, gi, gj, diagonal)
                if state != is_open:
                    cells[v, _STATE], cells[v, _POS] = is_open, size
                    heap[size] = v
                    size += 1
                at = cells[v, _POS]
                heap_f[at], heap_g[at] = _length(s + hs, d + hd), g
                _sift_up(heap, heap_f, heap_g, cells, at)
        if flooding:  # ... and one step of the flood from the goal
            if head == tail:
                return np.empty((0, 2), dtype=np.int64)  # the goal's component is closed without the start
            u = queue[head]
            head += 1
            ui, uj = u // ny, u % ny
            for k in range(nk):
                vi, vj = ui + di[k], uj + dj[k]
                if vi < 0 or vi >= nx or vj < 0 or vj >= ny:
                    continue
                v = vi * ny + vj
                if cells[v, _FLOOD] == stamp or (flat[v] and v != start):
                    continue
                if v == start:
                    flooding = False  # connected: A* alone from here
                    break
                cells[v, _FLOOD] = stamp
                queue[tail] = v
                tail += 1
    if not found:
        return np.empty((0, 2), dtype=np.int64)
    m, v = 1, goal
    while v != start:
        v = cells[v, _PARENT]
        m += 1
    out = np.empty((m, 2), dtype=np.int64)
    v = goal
    for k in range(m - 1, -1, -1):
        out[k, 0], out[k, 1] = v // ny, v % ny
        if k:
            v = cells[v, _PARENT]
    return out


_WARM = False


def warm_up() -> None:
    """Compile (or load from numba's cache) the kernels once per process, with the argument types MapGuidance passes."""
    global _WARM
    if _WARM:
        return
    _WARM = True
    occupied = np.zeros((4, 4), dtype=bool)
    occupied[1, 1] = True
    field = ClearanceField(0.5, 0.6)
    field.update(occupied)
    field.blocked(2, 0.6, np.zeros((2, 2), dtype=bool))
    for diagonal in (True, False):
        grid_path(occupied, 0, 0, 3, 3, diagonal, work_buffers(occupied.size))

"""numba kernels of the scan helpers (_scan.py) used by `dwa` and `tangentbug`.

Each kernel computes, pair by pair, what the array code it replaced computed (the floating-point
formulas are the same, so the results agree to the last bit or within an ulp where BLAS summed a
dot product with a fused multiply-add; tests/test_peers_equivalence.py replays recorded
episodes). The speed comes from not looking at pairs that cannot matter: a uniform grid for the
nearest point within a bound, the interval of headings a point can block for free travel.
Trigonometry that enters results is done by numpy in the callers (numba's libm is not numpy's
to the last bit). Imported lazily by _scan.kernels() (numba takes 0.3 s to import).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["dwa_arcs", "free_travel", "nearest_within"]

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)

#: added to the half-width of the heading interval a point can block (rad): covers rounding in atan2/asin
_ANGLE_SLACK = 1e-6


@_jit
def free_travel(dx, dy, c, s, sorted_angles, order, radius, cap):
    """Free travel of a disc along each heading: the reach to the first point it would touch, clipped to [0, cap].

    ``dx, dy``: the points relative to the disc's centre; ``c, s``: cos and sin of each heading;
    ``sorted_angles``: the headings wrapped to [-pi, pi) and sorted, ``order`` their indices.
    A point blocks a heading when |across| < radius and along > 0, reach = along - sqrt(r^2 - across^2);
    only headings within asin(radius / distance) (90 degrees for a point inside the disc) of the
    point's bearing can pass that test, so only those are tested.
    """
    k = c.shape[0]
    best = np.full(k, np.inf)
    r2 = radius * radius
    limit = (cap + radius) ** 2  # farther points cannot stop the disc in time
    for j in range(dx.shape[0]):
        x, y = dx[j], dy[j]
        d2 = x * x + y * y
        if d2 >= limit:
            continue
        dist = math.sqrt(d2)
        half = (math.asin(radius / dist) if dist > radius else 0.5 * math.pi) + _ANGLE_SLACK
        phi = math.atan2(y, x)
        lo, hi = phi - half, phi + half
        # the interval, split where it crosses the wrap at +-pi
        for a, b in ((lo, hi), (lo + 2.0 * math.pi, hi + 2.0 * math.pi), (lo - 2.0 * math.pi, hi - 2.0 * math.pi)):
            if b < -math.pi or a >= math.pi:
                continue
            i0 = np.searchsorted(sorted_angles, a, side="left")
            i1 = np.searchsorted(sorted_angles, b, side="right")
            for i in range(i0, i1):
                h = order[i]
                along = c[h] * x + s[h] * y
                if along <= 0.0:
                    continue
                across = c[h] * y - s[h] * x
                if abs(across) >= radius:
                    continue
                reach = max(along - math.sqrt(max(r2 - across * across, 0.0)), 0.0)
                if reach < best[h]:
                    best[h] = reach
    out = np.empty(k)
    for h in range(k):
        out[h] = min(max(best[h], 0.0), cap)
    return out


@_jit
def _grid(px, py, cell):
    """The points binned on a grid of square cells ``cell`` wide: (x0, y0, 1/cell, nx, ny, start, members).

    The points of cell q = i * ny + j are members[start[q]:start[q + 1]].
    """
    m = px.shape[0]
    x0, y0 = px.min(), py.min()
    inv = 1.0 / cell
    nx = int((px.max() - x0) * inv) + 1
    ny = int((py.max() - y0) * inv) + 1
    cells = np.empty(m, dtype=np.intp)
    start = np.zeros(nx * ny + 1, dtype=np.intp)
    for j in range(m):
        cells[j] = int((px[j] - x0) * inv) * ny + int((py[j] - y0) * inv)
        start[cells[j] + 1] += 1
    for q in range(nx * ny):
        start[q + 1] += start[q]
    fill = start[:-1].copy()
    members = np.empty(m, dtype=np.intp)
    for j in range(m):
        members[fill[cells[j]]] = j
        fill[cells[j]] += 1
    return x0, y0, inv, nx, ny, start, members


@_jit
def _neighbourhood(grid, x, y):
    """The ranges of grid columns and rows of the 3 x 3 cells around (x, y), clipped to the grid (empty: 0, 0, 0, 0)."""
    x0, y0, inv, nx, ny, _, _ = grid
    ci = int(math.floor((x - x0) * inv))
    cj = int(math.floor((y - y0) * inv))
    a0, a1, b0, b1 = max(ci - 1, 0), min(ci + 2, nx), max(cj - 1, 0), min(cj + 2, ny)
    if a1 <= a0 or b1 <= b0:
        return 0, 0, 0, 0
    return a0, a1, b0, b1


@_jit
def _nearest_sq(px, py, grid, x, y):
    """Least squared distance from (x, y) to the points in its 3 x 3 grid cells (inf if none)."""
    ny, start, members = grid[4], grid[5], grid[6]
    a0, a1, b0, b1 = _neighbourhood(grid, x, y)
    d2 = np.inf
    for q in range(a0 * ny, a1 * ny, ny):
        for t in range(start[q + b0], start[q + b1]):  # the cells q + b0 .. q + b1 - 1 are contiguous
            ex, ey = x - px[members[t]], y - py[members[t]]
            d2 = min(d2, ex * ex + ey * ey)
    return d2


@_jit
def _any_within(px, py, grid, x, y, radius, limit, inclusive):
    """Whether a point in the 3 x 3 cells of (x, y) has sqrt(d^2) - radius <= limit (< if not ``inclusive``)."""
    ny, start, members = grid[4], grid[5], grid[6]
    a0, a1, b0, b1 = _neighbourhood(grid, x, y)
    for q in range(a0 * ny, a1 * ny, ny):
        for t in range(start[q + b0], start[q + b1]):
            ex, ey = x - px[members[t]], y - py[members[t]]
            gap = math.sqrt(ex * ex + ey * ey) - radius
            if gap <= limit if inclusive else gap < limit:
                return True
    return False


@_jit
def nearest_within(px, py, sx, sy, bound):
    """Distance from each sample (sx, sy) to the nearest point (px, py), inf where none is nearer than ``bound``.

    The points are binned on a grid of cells ``bound`` wide, so a sample looks only at its 3 x 3
    cells. The distance is sqrt(dx^2 + dy^2), as scipy's cKDTree computes it.
    """
    n = sx.shape[0]
    out = np.full(n, np.inf)
    if px.shape[0] == 0:
        return out
    grid = _grid(px, py, bound)
    for i in range(n):
        d = math.sqrt(_nearest_sq(px, py, grid, sx[i], sy[i]))
        if d < bound:
            out[i] = d
    return out


@_jit
def dwa_arcs(px, py, x, y, heading, V, W, dt, k, radius, margin, bound, floor, arc_step, arc_samples, cap):
    """DWA's forward simulation and admissibility of the (v, w) arcs: (ends (n, 2), end headings, admissible, dist).

    Rollout (dwa.DwaPlanner.rollout): k steps of turn by w*dt, then move v*dt (Eqs. 1-2), sampled
    at half and whole steps; an arc is admissible when every sample keeps its distance to the
    nearest point minus ``radius`` above ``floor`` (an arc at v = 0 stays where the robot is and is
    judged by the caller). dist (dwa.DwaPlanner.arc_distance): for the admissible moving arcs, the
    length along the circular arc of curvature w/v, sampled every ``arc_step``, to its first sample
    closer than radius + margin to a point (0 if the first, ``cap`` if none). Sums and products are
    taken in the numpy code's order; a grid of cells ``bound`` wide finds the points near a sample.
    """
    n = V.shape[0]
    ends = np.empty((n, 2))
    theta_end = np.empty(n)
    admissible = np.ones(n, dtype=np.bool_)
    dist = np.zeros(n)
    empty = px.shape[0] == 0
    grid = _grid(px, py, bound) if not empty else _grid(np.zeros(1), np.zeros(1), bound)
    block = radius + margin
    ch, sh = math.cos(heading), math.sin(heading)
    for i in range(n):
        vdt = V[i] * dt
        wdt = W[i] * dt
        ax, ay = 0.0, 0.0  # the cumulative sums of the moves
        px_prev, py_prev = x, y
        ok = True
        theta = heading
        for j in range(1, k + 1):
            theta = heading + wdt * float(j)
            ax += vdt * math.cos(theta)
            ay += vdt * math.sin(theta)
            ex, ey = x + ax, y + ay
            if ok and V[i] != 0.0 and not empty:
                mx, my = 0.5 * (px_prev + ex), 0.5 * (py_prev + ey)
                if (_any_within(px, py, grid, mx, my, radius, floor, True)
                        or _any_within(px, py, grid, ex, ey, radius, floor, True)):
                    ok = False
            px_prev, py_prev = ex, ey
        ends[i, 0], ends[i, 1] = px_prev, py_prev
        theta_end[i] = theta
        admissible[i] = ok
        if not ok or V[i] <= 1e-9:
            continue
        if empty:
            dist[i] = cap
            continue
        kappa = W[i] / V[i]
        small = abs(kappa) < 1e-6
        d = cap
        for q in range(arc_samples):
            s = float(q + 1) * arc_step
            if small:
                dx, dy = s * ch, s * sh
            else:
                th = heading + kappa * s
                dx, dy = (math.sin(th) - sh) / kappa, (ch - math.cos(th)) / kappa
            if _any_within(px, py, grid, x + dx, y + dy, 0.0, block, False):  # sqrt(d^2) - 0.0 is sqrt(d^2)
                d = 0.0 if q == 0 else float(q) * arc_step
                break
        dist[i] = d
    return ends, theta_end, admissible, dist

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

__all__ = ["free_travel", "nearest_within"]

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
def nearest_within(px, py, sx, sy, bound):
    """Distance from each sample (sx, sy) to the nearest point (px, py), inf where none is nearer than ``bound``.

    The points are binned on a grid of cells ``bound`` wide, so a sample looks only at its 3 x 3
    cells. The distance is sqrt(dx^2 + dy^2), as scipy's cKDTree computes it.
    """
    n, m = sx.shape[0], px.shape[0]
    out = np.full(n, np.inf)
    if m == 0:
        return out
    x0, y0 = px.min(), py.min()
    inv = 1.0 / bound
    nx = int((px.max() - x0) * inv) + 1
    ny = int((py.max() - y0) * inv) + 1
    cell = np.empty(m, dtype=np.intp)
    start = np.zeros(nx * ny + 1, dtype=np.intp)
    for j in range(m):
        cell[j] = int((px[j] - x0) * inv) * ny + int((py[j] - y0) * inv)
        start[cell[j] + 1] += 1
    for q in range(nx * ny):
        start[q + 1] += start[q]
    fill = start[:-1].copy()
    members = np.empty(m, dtype=np.intp)
    for j in range(m):
        members[fill[cell[j]]] = j
        fill[cell[j]] += 1
    for i in range(n):
        ci = int(math.floor((sx[i] - x0) * inv))
        cj = int(math.floor((sy[i] - y0) * inv))
        d2 = np.inf
        for a in range(max(ci - 1, 0), min(ci + 2, nx)):
            for b in range(max(cj - 1, 0), min(cj + 2, ny)):
                q = a * ny + b
                for t in range(start[q], start[q + 1]):
                    j = members[t]
                    ex, ey = sx[i] - px[j], sy[i] - py[j]
                    e2 = ex * ex + ey * ey
                    if e2 < d2:
                        d2 = e2
        d = math.sqrt(d2)
        if d < bound:
            out[i] = d
    return out

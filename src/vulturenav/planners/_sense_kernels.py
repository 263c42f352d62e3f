"""numba kernels of the planner's sensing phase: hit points, the tracker, the static memory, carving.

Each kernel does, element by element, what the numpy code in tracking.py / _memory.py /
MetaheuristicPlanner._sense does with array operations, in the same order of floating-point
operations, so the results are the same bits (tests/test_sense_engines.py). numpy's arctan2 is not
the C library's to the last bit: the bearings carve needs are computed with numpy and passed in.
Imported only when the planner runs compiled (numba takes 0.3 s to import).
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["carve", "carve_keep", "hit_points", "memory_add", "memory_query", "track"]

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)

# Tracker.update's outcomes (which of its returns the numpy code takes)
ALL_SEEN, NO_CANDIDATE, TRACKED = 0, 1, 2


@_jit
def hit_points(hit, angles, ranges, px, py):
    """The hit beams' indices and world points: flatnonzero(hit) and p + r (cos a, sin a)."""
    n = 0
    for i in range(hit.shape[0]):
        if hit[i]:
            n += 1
    beams = np.empty(n, dtype=np.intp)
    pts = np.empty((n, 2))
    j = 0
    for i in range(hit.shape[0]):
        if hit[i]:
            beams[j] = i
            pts[j, 0] = px + ranges[i] * np.cos(angles[i])
            pts[j, 1] = py + ranges[i] * np.sin(angles[i])
            j += 1
    return beams, pts


@_jit
def _cell(x, x0, inv, lo, hi):
    """One grid coordinate: int((x - x0) * inv) clipped to [lo, hi] (as astype(intp), maximum, minimum)."""
    return min(max(np.intp((x - x0) * inv), lo), hi)


@_jit
def track(points, beams, seam_close, gap, grid, hit, x0, y0, inv, hix, hiy, ny,
          prev_c, prev_v, dt, gate, smoothing, speed_threshold, persistence, associate):
    """Tracker.update for n > 0 points: (outcome, labels, centroids, velocity, moving, point_moving).

    ``seam_close``: the scan is a full circle, its first and last hits are on its first and last
    beams and lie within ``gap`` of each other (math.dist, computed by the caller). Marks the
    history grid (``grid``, ``hit``) in place as HitHistory.seen_then_mark does.
    """
    n = points.shape[0]
    seen = np.empty(n, dtype=np.bool_)
    flat = np.empty(n, dtype=np.intp)
    all_seen = True
    for i in range(n):
        f = _cell(points[i, 0], x0, inv, 1, hix) * ny + _cell(points[i, 1], y0, inv, 1, hiy)
        flat[i] = f
        seen[i] = grid[f]
        all_seen &= grid[f]
    for i in range(n):  # after every point has been looked up, as the numpy code does
        f = flat[i]
        if not hit[f]:
            hit[f] = True
            for di in range(-1, 2):
                for dj in range(-1, 2):
                    grid[f + di * ny + dj] = True
    if all_seen:
        return (ALL_SEEN, np.zeros(n, dtype=np.intp), np.zeros((0, 2)), np.zeros((0, 2)),
                np.zeros(0, dtype=np.bool_), np.zeros(n, dtype=np.bool_))
    # cluster_scan
    labels = np.empty(n, dtype=np.intp)
    labels[0] = 0
    for i in range(1, n):
        brk = np.hypot(points[i, 0] - points[i - 1, 0], points[i, 1] - points[i - 1, 1]) > gap
        brk |= (beams[i] - beams[i - 1]) != 1
        labels[i] = labels[i - 1] + (1 if brk else 0)
    k = labels[n - 1] + 1
    if seam_close and k > 1:
        for i in range(n):
            if labels[i] == k - 1:
                labels[i] = 0
        k -= 1
    cnt = np.zeros(k, dtype=np.intp)
    nseen = np.zeros(k)
    for i in range(n):
        cnt[labels[i]] += 1
        nseen[labels[i]] += 1.0 if seen[i] else 0.0
    candidate = np.empty(k, dtype=np.bool_)
    any_candidate = False
    for c in range(k):
        candidate[c] = nseen[c] / cnt[c] < persistence
        any_candidate |= candidate[c]
    if not any_candidate:
        return (NO_CANDIDATE, labels, np.zeros((0, 2)), np.zeros((k, 2)), np.zeros(k, dtype=np.bool_),
                np.zeros(n, dtype=np.bool_))
    # cluster_stats
    cent = np.zeros((k, 2))
    for i in range(n):
        cent[labels[i], 0] += points[i, 0]
        cent[labels[i], 1] += points[i, 1]
    for c in range(k):
        fc = float(cnt[c])
        cent[c, 0] = cent[c, 0] / fc
        cent[c, 1] = cent[c, 1] / fc
    vel = np.zeros((k, 2))
    moving = np.zeros(k, dtype=np.bool_)
    m = prev_c.shape[0] if associate else 0
    if not associate:  # the paper's test alone: not where hits were = moving
        for c in range(k):
            moving[c] = candidate[c]
    if m:
        for c in range(k):
            j = 0
            best = np.hypot(cent[c, 0] - prev_c[0, 0], cent[c, 1] - prev_c[0, 1])
            if not np.isnan(best):  # argmin: the first minimum, or the first nan
                for q in range(1, m):
                    d = np.hypot(cent[c, 0] - prev_c[q, 0], cent[c, 1] - prev_c[q, 1])
                    if np.isnan(d):
                        j, best = q, d
                        break
                    if d < best:
                        j, best = q, d
            if best <= gate:
                rx = (cent[c, 0] - prev_c[j, 0]) / dt
                ry = (cent[c, 1] - prev_c[j, 1]) / dt
                pvx, pvy = prev_v[j, 0], prev_v[j, 1]
                if pvx == 0.0 and pvy == 0.0:
                    vel[c, 0], vel[c, 1] = rx, ry
                else:
                    vel[c, 0] = smoothing * rx + (1 - smoothing) * pvx
                    vel[c, 1] = smoothing * ry + (1 - smoothing) * pvy
                moving[c] = candidate[c] and np.hypot(vel[c, 0], vel[c, 1]) > speed_threshold
            if not candidate[c]:
                vel[c, 0] = 0.0
                vel[c, 1] = 0.0
    point_moving = np.empty(n, dtype=np.bool_)
    for i in range(n):
        point_moving[i] = moving[labels[i]]
    return TRACKED, labels, cent, vel, moving, point_moving


@_jit
def memory_add(points, step, count, last, sx, sy, occ, visited, x0, y0, inv, hix, hiy, ny):
    """StaticMemory.add: whether a cell became occupied; updates the grids in place.

    Like numpy's fancy-index ``a[k] += v``, a cell hit by several points counts once and adds
    the last of them: the points are walked backwards and ``visited`` (all False between calls)
    skips a cell's earlier points.
    """
    n = points.shape[0]
    flat = np.empty(n, dtype=np.intp)
    new = False
    for i in range(n):
        f = _cell(points[i, 0], x0, inv, 0, hix) * ny + _cell(points[i, 1], y0, inv, 0, hiy)
        flat[i] = f
        new |= not occ[f]
    for i in range(n - 1, -1, -1):
        f = flat[i]
        if not visited[f]:
            visited[f] = True
            occ[f] = True
            count[f] += 1
            last[f] = step
            sx[f] = sx[f] + points[i, 0]
            sy[f] = sy[f] + points[i, 1]
    for i in range(n):
        visited[flat[i]] = False
    return new


@_jit
def memory_query(x, y, radius, step, recent, count, last, sx, sy, occ, x0, y0, inv, nx, ny):
    """StaticMemory.query: the live cells' mean points in the window around (x, y), row-major order."""
    i0 = min(max(np.intp((x - radius - x0) * inv), 0), nx - 1)
    i1 = min(max(np.intp((x + radius - x0) * inv), 0), nx - 1)
    j0 = min(max(np.intp((y - radius - y0) * inv), 0), ny - 1)
    j1 = min(max(np.intp((y + radius - y0) * inv), 0), ny - 1)
    k = np.empty((i1 - i0 + 1) * (j1 - j0 + 1), dtype=np.intp)
    m = 0
    oldest = step - recent
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            f = i * ny + j
            # occupied and live: confirmed, or hit recently (query drops the cells hit once, long ago)
            if occ[f] and (count[f] >= 2 or last[f] >= oldest):
                k[m] = f
                m += 1
    pts = np.empty((m, 2))
    for q in range(m):
        pts[q, 0] = sx[k[q]] / count[k[q]]
        pts[q, 1] = sy[k[q]] / count[k[q]]
    return pts, k[:m].copy()


@_jit
def carve(d, bearing, a0, a_last, ranges, max_range, margin, full_circle):
    """carve's (mask, distances) from the offsets ``d`` (m, 2) and their bearings arctan2(dy, dx)."""
    m = d.shape[0]
    nb = ranges.shape[0]
    dist = np.empty(m)
    mask = np.empty(m, dtype=np.bool_)
    scale = nb / (2 * np.pi)
    step = (a_last - a0) / (nb - 1)
    two_pi = 2 * np.pi
    for i in range(m):
        r = np.hypot(d[i, 0], d[i, 1])
        dist[i] = r
        t = r + margin
        # min(a, b) > t as a > t and b > t: the same answer, nan included
        if full_circle:
            k = bearing[i] - a0
            k = k * scale
            k0 = min(np.intp(k % nb), nb - 1)
            k1 = k0 + 1 if k0 + 1 < nb else 0
            mask[i] = ranges[k0] > t and ranges[k1] > t and r < max_range - margin
        else:
            k = ((bearing[i] - a0) % two_pi) / step
            k0 = np.intp(k)
            ok = k0 < nb - 1
            k0 = min(k0, nb - 2)
            mask[i] = ok and ranges[k0] > t and ranges[k0 + 1] > t and r < max_range - margin
    return mask, dist


@_jit
def carve_keep(points, cells, d, bearing, a0, a_last, ranges, max_range, margin, full_circle, reach):
    """carve, then what _sense keeps: (carved cells, kept points, their offsets, squared distances).

    The kept points are those not carved and nearer than ``reach``, in their order.
    """
    cut, dist = carve(d, bearing, a0, a_last, ranges, max_range, margin, full_circle)
    m = points.shape[0]
    n_cut = 0
    n_keep = 0
    for i in range(m):
        if cut[i]:
            n_cut += 1
        elif dist[i] < reach:
            n_keep += 1
    cut_cells = np.empty(n_cut, dtype=cells.dtype)
    kept = np.empty((n_keep, 2))
    rel = np.empty((n_keep, 2))
    rho2 = np.empty(n_keep)
    a = b = 0
    for i in range(m):
        if cut[i]:
            cut_cells[a] = cells[i]
            a += 1
        elif dist[i] < reach:
            kept[b, 0], kept[b, 1] = points[i, 0], points[i, 1]
            rel[b, 0], rel[b, 1] = d[i, 0], d[i, 1]
            rho2[b] = dist[i] * dist[i]
            b += 1
    return cut_cells, kept, rel, rho2

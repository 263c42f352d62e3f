"""The sensing phase: scan -> clusters -> static/moving -> static memory (with carving) -> tracker.

The seed paper (Abed, Lutfy & Al-Doori 2022, Sec. 3.2): the robot "estimates the direction of
the moving obstacle ... If the position of the obstacle does not change, the obstacle is static.
Otherwise, the obstacle is dynamic." Here that test is made per cluster of lidar hits:

* clusters are runs of consecutive hit beams whose hit points lie within ``gap`` of each other;
* a cluster is *persistent* when most of its points fall where something was hit in an earlier
  step (a coarse, dilated grid of past hits): a static surface stays where it was, whatever the
  viewpoint. That is the paper's test, and all ``avoa-paper`` uses: a cluster that is not
  persistent is moving.
* layer ``tracking`` (ours) replaces that test: the persistence grid cannot see a body that moves
  less than a cell per step (a crowd disc at 0.3 m/s moves 3 cm a step), so instead each cluster
  (consecutive hits within ``LINK_BEAMS`` beam spacings at their range, at most ``gap``) is associated
  with the nearest track's centroid inside a gate, and its shift is *fitted*: the translation that
  lays the track's previous surface onto its points (point-to-line Gauss-Newton, :func:`fit_shift`).
  A centroid would not do: the visible part of a wall slides with the robot. Motion along a straight
  surface is not observable (the aperture problem) and is dropped, and so is a shift within three
  standard deviations of the fit's residuals, their variance at least twice the sensor's noise variance
  (:func:`normal_shift`). The velocity is the shift per step, smoothed; a cluster is moving when it is
  faster than a threshold (under sensor noise a track measured slower before: after CONFIRM consecutive
  measurements faster than it). Tracks no cluster takes
  (occluded) coast for ``TRACK_COAST_S``. Moving points are predicted at their velocity (and coasted
  when they leave a limited view).
* layer ``memory`` (ours): static points go into :class:`StaticMemory`, a bounded grid; cells the
  current scan sees through are carved (forgotten).

Every hot loop is one numba kernel in this module (compiled once, cached on disk); with the layer
``tracking`` the whole phase, hit points to memory, is one compiled call (:func:`sense_tracked`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from vulturenav.angles import wrap_angle

MAX_CELLS = 4_000_000
COAST_STEPS = 8  # steps a moving point that left a limited view is carried forward
TRACK_SMOOTHING = 0.8  # weight of a new velocity measurement (a noise-free fit is exact; lag costs more)
TRACK_COAST_S = 1.0  # s: a track that no cluster takes (an occluded body) is carried forward this long
LINK_BEAMS = 5.0  # with tracking, consecutive hits farther apart than this many beam spacings (at their range) split

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)
_jit_inline = numba.njit(cache=True, error_model="numpy", nogil=True, inline="always")  # per point: inlined


# ----------------------------------------------------------------------------- scan -> points
@_jit
def hit_points(hit, angles, ranges, px, py, heading, rel, cos_rel, sin_rel):
    """The hit beams' indices and world points p + r (cos a, sin a).

    A beam whose angle is exactly ``heading + rel[i]`` (as the lidar spreads them) takes cos a and sin a by
    the angle-sum formula from the cached ``cos_rel``, ``sin_rel`` (two cos/sin per scan instead of one per
    hit; within an ulp or two of cos a); any other beam (or empty ``rel``) calls cos and sin.
    """
    n = 0
    for i in range(hit.shape[0]):
        if hit[i]:
            n += 1
    beams = np.empty(n, dtype=np.intp)
    pts = np.empty((n, 2))
    cached = rel.shape[0] == hit.shape[0]
    ch, sh = math.cos(heading), math.sin(heading)
    j = 0
    for i in range(hit.shape[0]):
        if hit[i]:
            beams[j] = i
            if cached and angles[i] == rel[i] + heading:
                c = ch * cos_rel[i] - sh * sin_rel[i]  # cos(h + a_i)
                s = sh * cos_rel[i] + ch * sin_rel[i]  # sin(h + a_i)
            else:
                c, s = math.cos(angles[i]), math.sin(angles[i])
            pts[j, 0] = px + ranges[i] * c
            pts[j, 1] = py + ranges[i] * s
            j += 1
    return beams, pts


@_jit
def linked_hit_points(hit, angles, ranges, px, py, heading, rel, cos_rel, sin_rel, link_scale, link_floor):
    """:func:`hit_points` and each hit's link distance max(link_floor, link_scale · range) (layer ``tracking``)."""
    beams, pts = hit_points(hit, angles, ranges, px, py, heading, rel, cos_rel, sin_rel)
    link = np.empty(beams.shape[0])
    for j in range(beams.shape[0]):
        link[j] = max(link_floor, link_scale * ranges[beams[j]])
    return beams, pts, link


@_jit
def _cell(x, x0, inv, lo, hi):
    """One grid coordinate: int((x - x0) * inv) clipped to [lo, hi]."""
    return min(max(np.intp((x - x0) * inv), lo), hi)


# ----------------------------------------------------------------------------- clusters
@_jit
def _cluster_labels(points, beams, seam_close, gap):
    """Labels of hit points (in beam order) into clusters, and their number (see cluster_scan)."""
    return _linked_labels(points, beams, seam_close, np.full(points.shape[0], gap))


@_jit
def _linked_labels(points, beams, seam_close, link):
    """Labels of hit points (in beam order) into clusters: consecutive beams' points are linked when closer
    than the smaller of their ``link`` distances."""
    n = points.shape[0]
    labels = np.empty(n, dtype=np.intp)
    if n == 0:
        return labels, 0
    labels[0] = 0
    for i in range(1, n):
        brk = (beams[i] - beams[i - 1]) != 1
        if not brk:
            dx, dy = points[i, 0] - points[i - 1, 0], points[i, 1] - points[i - 1, 1]
            lim = min(link[i], link[i - 1])
            dd, ll = dx * dx + dy * dy, lim * lim
            if dd > ll * (1.0 + 1e-9):  # hypot is within an ulp of the root: only near the limit is it asked
                brk = True
            elif dd >= ll * (1.0 - 1e-9):
                brk = np.hypot(dx, dy) > lim
        labels[i] = labels[i - 1] + (1 if brk else 0)
    k = labels[n - 1] + 1
    if seam_close and k > 1:  # the run crosses the scan's seam: its two ends are one cluster
        for i in range(n):
            if labels[i] == k - 1:
                labels[i] = 0
        k -= 1
    return labels, k


@_jit
def _seam_close(points, beams, n_beams, gap, full_circle):
    """Whether a full-circle scan's first and last hits (on its first and last beams) are one run."""
    n = points.shape[0]
    if not (full_circle and n > 0 and beams[0] == 0 and beams[n - 1] == n_beams - 1):
        return False
    return math.hypot(points[0, 0] - points[n - 1, 0], points[0, 1] - points[n - 1, 1]) <= gap


def cluster_scan(points: np.ndarray, beam_index: np.ndarray, n_beams: int, gap: float,
                 full_circle: bool) -> tuple[np.ndarray, int]:
    """Label hit points (in beam order) into clusters: (labels (n,), number of clusters)."""
    labels, k = _cluster_labels(points, beam_index, _seam_close(points, beam_index, n_beams, gap, full_circle), gap)
    return labels, int(k)


class TrackerParams(NamedTuple):
    """The tracker's thresholds, as the kernel reads them."""

    gap: float  # m: consecutive hits farther apart start a new cluster
    dt: float  # s: one step
    gate: float  # m: a cluster is associated with a previous one whose centroid is this close
    smoothing: float  # exponential smoothing factor of the velocity
    speed_threshold: float  # m/s: an associated cluster whose smoothed speed exceeds this is moving
    persistence: float  # fraction of a cluster's points where hits were before that makes it static (no tracking)
    associate: bool  # layer 'tracking'; False = the paper's test alone (not persistent = moving)
    fit_tolerance: float = 0.05  # m: residual beyond which a point's weight in the shift fit falls (Huber)
    noise: float = 0.0  # m: the sensor's range noise (standard deviation)


class HitGrid(NamedTuple):
    """Coarse grid of where anything was hit in earlier steps (flat, row-major ix * ny + iy)."""

    dilated: np.ndarray  # bool: within one cell of an earlier hit
    hit: np.ndarray  # bool: the cells hit themselves
    x0: float
    y0: float
    inv_cell: float
    ix_max: int  # cells are kept one away from the grid's edge
    iy_max: int
    ny: int


class TrackState(NamedTuple):
    """The previous scan's clusters, as the kernel reads them (layer ``tracking``)."""

    points: np.ndarray  # (n, 2) its hit points grouped by cluster, each cluster's in beam order
    start: np.ndarray  # (k + 1,) cluster c's points are points[start[c]:start[c + 1]]
    centroids: np.ndarray  # (k, 2)
    velocity: np.ndarray  # (k, 2) smoothed velocity estimate (m/s)
    age: np.ndarray  # (k,) the track's velocity measurements so far (0 = none yet)
    missed: np.ndarray  # (k,) scans since the track was last seen (0 = in the previous scan; coasted otherwise)
    streak: np.ndarray  # (k,) consecutive measurements faster than the threshold (held at CONFIRM once moving)


def empty_track_state() -> TrackState:
    """No previous clusters."""
    return TrackState(np.zeros((0, 2)), np.zeros(1, dtype=np.intp), np.zeros((0, 2)), np.zeros((0, 2)),
                      np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp))


# A TrackState as one float64 array, as sense_tracked takes it and returns it: every array numba returns to Python
# is boxed (and later freed) at ~0.7 us warm, every one it takes unboxed at ~0.15; the state only passes from one
# step's call to the next (docs/results/performance.md, "Eleventh pass"). Layout: [n, k, points (2n),
# centroids (2k), velocity (2k), start (k + 1), age (k), missed (k), streak (k)]; the integers are small counts
# and indices (each below 2^53), so every value is exact.
@_jit
def pack_state(points, start, centroids, velocity, age, missed, streak):
    """The seven arrays of a TrackState as one float64 array (:func:`unpack_state` reads it back)."""
    n, k = points.shape[0], centroids.shape[0]
    if (start.shape[0] != k + 1 or velocity.shape[0] != k or age.shape[0] != k or missed.shape[0] != k
            or streak.shape[0] != k):  # compiled code does not check bounds: a short array was read past its end
        raise ValueError("pack_state: start needs k + 1 entries, velocity, age, missed and streak k (k centroids)")
    out = np.empty(2 + 2 * n + 4 * k + (k + 1) + 3 * k)
    out[0], out[1] = n, k
    o = 2
    for i in range(n):
        out[o + 2 * i], out[o + 2 * i + 1] = points[i, 0], points[i, 1]
    o += 2 * n
    for c in range(k):
        out[o + 2 * c], out[o + 2 * c + 1] = centroids[c, 0], centroids[c, 1]
        out[o + 2 * k + 2 * c], out[o + 2 * k + 2 * c + 1] = velocity[c, 0], velocity[c, 1]
    o += 4 * k
    for c in range(k + 1):
        out[o + c] = start[c]
    o += k + 1
    for c in range(k):
        out[o + c], out[o + k + c], out[o + 2 * k + c] = age[c], missed[c], streak[c]
    return out


@_jit_inline
def _counts(packed, o, m):
    """``m`` integers of a packed TrackState from offset ``o``."""
    out = np.empty(m, dtype=np.intp)
    for i in range(m):
        out[i] = np.intp(packed[o + i])
    return out


@_jit_inline
def unpack_state(packed):
    """The TrackState of :func:`pack_state`'s array (its float arrays are views of it)."""
    n, k = np.intp(packed[0]), np.intp(packed[1])
    o = 2
    points = packed[o:o + 2 * n].reshape((n, 2))
    o += 2 * n
    centroids = packed[o:o + 2 * k].reshape((k, 2))
    velocity = packed[o + 2 * k:o + 4 * k].reshape((k, 2))
    o += 4 * k
    start = _counts(packed, o, k + 1)
    o += k + 1
    return TrackState(points, start, centroids, velocity, _counts(packed, o, k), _counts(packed, o + k, k),
                      _counts(packed, o + 2 * k, k))


ALL_SEEN, NO_CANDIDATE, TRACKED = 0, 1, 2  # track()'s outcomes
FIT_POINTS = 24  # at most this many points of a cluster enter its shift fit (evenly spread)
FIT_ITERATIONS = 4  # Gauss-Newton steps at most
FIT_CONVERGED = 1e-4  # m: a smaller step ends the fit (1 mm/s at dt = 0.1)
APERTURE = 0.1  # a shift direction constrained less than this fraction of the other is not observed
SIGNIFICANCE = 3.0  # a fitted shift within this many of its standard deviations of zero is no motion
ELONGATION = 2.0  # points count as a line only if they spread this many times more along it than across
MIN_FIT_POINTS = 4  # a cluster (or its previous surface) with fewer points keeps the track's velocity
CONFIRM = 2  # under sensor noise, a track measured slower before is moving after this many consecutive faster measurements


@_jit_inline
def _scan_run(qx, qy, P, lo, hi, a, b, gap_sq, best, cx, cy, end, at):
    """Points lo..hi-1 of the polyline P[a:b] and the segments after them, in order, against the nearest so far
    (best, cx, cy, end, at; the first nearest is kept)."""
    for i in range(lo, hi):
        dx, dy = qx - P[i, 0], qy - P[i, 1]
        d = dx * dx + dy * dy
        if d < best:
            best, cx, cy, end, at = d, P[i, 0], P[i, 1], i == a or i == b - 1, i
        if i + 1 >= b:
            break
        ex, ey = P[i + 1, 0] - P[i, 0], P[i + 1, 1] - P[i, 1]
        ll = ex * ex + ey * ey
        if 0.0 < ll <= gap_sq:
            t = (dx * ex + dy * ey) / ll
            if 0.0 < t < 1.0:
                fx, fy = dx - t * ex, dy - t * ey
                d = fx * fx + fy * fy
                if d < best:
                    best, cx, cy, end, at = d, P[i, 0] + t * ex, P[i, 1] + t * ey, False, i
    return best, cx, cy, end, at


BOX_POINTS = 8  # points per bounding box of a polyline (:func:`_polyline_boxes`)
BOX_GROUP = 4  # boxes per group box: a query passes over a group whose box lies farther than the bound at once


@_jit
def _polyline_boxes(P, a, b):
    """Bounding boxes (x_lo, x_hi, y_lo, y_hi) of the runs of BOX_POINTS points of P[a:b], each with the next
    run's first point (the segment into it), then (beyond BOX_GROUP boxes) those of each BOX_GROUP consecutive
    boxes (their union), for :func:`_nearest_in_boxes`."""
    w = BOX_POINTS
    nb = (b - a + w - 1) // w
    ng = (nb + BOX_GROUP - 1) // BOX_GROUP if nb > BOX_GROUP else 0  # one group would only add its test
    boxes = np.empty((nb + ng, 4))
    for k in range(nb):
        lo, hi = a + k * w, min(b, a + k * w + w + 1)
        x0 = x1 = P[lo, 0]
        y0 = y1 = P[lo, 1]
        for i in range(lo + 1, hi):
            x0, x1 = min(x0, P[i, 0]), max(x1, P[i, 0])
            y0, y1 = min(y0, P[i, 1]), max(y1, P[i, 1])
        boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3] = x0, x1, y0, y1
    for g in range(ng):
        k0, k1 = g * BOX_GROUP, min(nb, g * BOX_GROUP + BOX_GROUP)
        x0, x1, y0, y1 = boxes[k0, 0], boxes[k0, 1], boxes[k0, 2], boxes[k0, 3]
        for k in range(k0 + 1, k1):
            x0, x1 = min(x0, boxes[k, 0]), max(x1, boxes[k, 1])
            y0, y1 = min(y0, boxes[k, 2]), max(y1, boxes[k, 3])
        boxes[nb + g, 0], boxes[nb + g, 1], boxes[nb + g, 2], boxes[nb + g, 3] = x0, x1, y0, y1
    return boxes


@_jit_inline
def _nearest_in_boxes(qx, qy, P, a, b, gap_sq, boxes, hint):
    """The nearest point to q on the polyline P[a:b] (its points, and its segments no longer than sqrt(gap_sq)):
    (squared distance, the point's x, y, whether it is one of P[a:b]'s two ends (no correspondence: q may lie
    on a part of the surface not seen before), the index of its point or segment). The full scan's answer in
    order, first nearest kept (tests/oracles.nearest_on_polyline_scan), bit for bit, searched run by run: a run whose
    bounding box (:func:`_polyline_boxes`) lies farther from q than q's distance to P[hint] or than the best
    so far (with 1e-9 relative beyond the rounding) holds nothing nearer and is passed over; the others are
    scanned in order. A group of BOX_GROUP runs whose box lies farther is passed over at once (its runs' boxes lie
    inside it, so, rounding being monotone, each would be). A shift fit asks ~100 times about one polyline, so its
    boxes are made once."""
    best, cx, cy, end, at = np.inf, 0.0, 0.0, False, a
    hx, hy = qx - P[hint, 0], qy - P[hint, 1]
    bound = (hx * hx + hy * hy) * (1.0 + 1e-9) + 1e-300
    w = BOX_POINTS
    nb = (b - a + w - 1) // w
    ng = boxes.shape[0] - nb  # 0: the boxes are one group, without a box of its own
    for g in range(max(ng, 1)):
        if ng:
            ex = max(boxes[nb + g, 0] - qx, 0.0, qx - boxes[nb + g, 1])
            ey = max(boxes[nb + g, 2] - qy, 0.0, qy - boxes[nb + g, 3])
            if ex * ex + ey * ey > bound:
                continue
        for k in range(g * BOX_GROUP, min(nb, g * BOX_GROUP + BOX_GROUP)):
            ex = max(boxes[k, 0] - qx, 0.0, qx - boxes[k, 1])
            ey = max(boxes[k, 2] - qy, 0.0, qy - boxes[k, 3])
            if ex * ex + ey * ey > bound:
                continue
            best, cx, cy, end, at = _scan_run(qx, qy, P, a + k * w, min(b, a + k * w + w), a, b, gap_sq, best, cx,
                                              cy, end, at)
            bound = min(bound, best * (1.0 + 1e-9) + 1e-300)
    return best, cx, cy, end, at


@_jit
def fit_shift(Q, P, a, b, gap_sq, tx, ty, tol):
    """The translation t that moves the previous surface P[a:b] onto the points Q (point-to-line fit, Huber).

    Gauss-Newton from (tx, ty), at most FIT_ITERATIONS steps, ending after a step below FIT_CONVERGED: each point q - t is matched to its nearest point c on the previous
    polyline, with normal n = (q - t - c)/|q - t - c|; the step δ solves (Σ w n nᵀ + λI) δ = Σ w |q - t - c| n,
    so a direction the surface does not constrain (along a straight wall) keeps its starting value. A
    point matched to an end of the polyline has no correspondence (a part of the surface not seen
    before, e.g. a wall's end coming out from behind a corner): it costs tol² and does not pull.
    Returns (tx, ty, mean cost of the points at t, Σ w n nᵀ at t as h00, h01, h11, and the residuals'
    sum of squares with their number, ends excluded).
    """
    m = Q.shape[0]
    cost = 0.0
    sse, n_in = 0.0, 0
    converged = False
    boxes = _polyline_boxes(P, a, b)
    # each point's nearest in the previous iteration, in the first its predecessor's (the points follow the
    # scan, so do their nearest): a speed-up only (from the first point alone, the first pass walked the chain)
    hints = np.full(m, a)
    for it in range(FIT_ITERATIONS + 1):
        h00 = h01 = h11 = b0 = b1 = 0.0
        cost = 0.0
        sse, n_in = 0.0, 0
        for i in range(m):
            x, y = Q[i, 0] - tx, Q[i, 1] - ty
            hint = hints[i - 1] if it == 0 and i > 0 else hints[i]
            d2, cx, cy, end, hints[i] = _nearest_in_boxes(x, y, P, a, b, gap_sq, boxes, hint)
            if end:
                cost += tol * tol
                continue
            d = math.sqrt(d2)
            sse += d2
            n_in += 1
            if d <= tol:
                w = 1.0
                cost += d2
            else:
                w = tol / d
                cost += tol * (2.0 * d - tol)
            if d < 1e-12:
                continue
            nx, ny = (x - cx) / d, (y - cy) / d
            h00 += w * nx * nx
            h01 += w * nx * ny
            h11 += w * ny * ny
            b0 += w * d * nx
            b1 += w * d * ny
        cost /= max(m, 1)
        if it == FIT_ITERATIONS or converged:
            break
        lam = 1e-3 * m
        h00 += lam
        h11 += lam
        det = h00 * h11 - h01 * h01
        if det <= 0.0:
            break
        dx = (h11 * b0 - h01 * b1) / det
        dy = (h00 * b1 - h01 * b0) / det
        tx += dx
        ty += dy
        converged = dx * dx + dy * dy < FIT_CONVERGED ** 2  # one more pass for the cost at t, then stop
    return tx, ty, cost, h00, h01, h11, sse, n_in


@_jit
def _minor_eigen(a00, a01, a11):
    """(smaller, larger eigenvalue, unit eigenvector of the smaller) of the symmetric [[a00, a01], [a01, a11]]."""
    half_tr = 0.5 * (a00 + a11)
    root = math.sqrt(max(0.25 * (a00 - a11) ** 2 + a01 * a01, 0.0))
    lo, hi = half_tr - root, half_tr + root
    if abs(a01) > 1e-12 * max(abs(hi), 1e-300):
        ex, ey = a01, lo - a00
        norm = math.hypot(ex, ey)
        return lo, hi, ex / norm, ey / norm
    return (lo, hi, 1.0, 0.0) if a00 <= a11 else (lo, hi, 0.0, 1.0)


@_jit
def line_direction(Q, noise):
    """Whether the points Q lie along a line (their spread across it within APERTURE of the spread along it
    plus twice the sensor noise, and at most 1/ELONGATION of it), and its unit direction."""
    m = Q.shape[0]
    mx = my = 0.0
    for i in range(m):
        mx += Q[i, 0]
        my += Q[i, 1]
    mx, my = mx / m, my / m
    c00 = c01 = c11 = 0.0
    for i in range(m):
        dx, dy = Q[i, 0] - mx, Q[i, 1] - my
        c00 += dx * dx
        c01 += dx * dy
        c11 += dy * dy
    lo, hi, ex, ey = _minor_eigen(c00 / m, c01 / m, c11 / m)
    across, along = math.sqrt(max(lo, 0.0)), math.sqrt(max(hi, 0.0))
    # a round cluster has no direction, however large the noise term
    return across <= APERTURE * along + 2.0 * noise and along >= ELONGATION * across, -ey, ex


@_jit
def normal_shift(tx, ty, h00, h01, h11, sse, n_in, is_line, lx, ly, noise=0.0, keep=False):
    """The shift without its component along a direction the surface hardly constrains (the aperture problem).

    The eigenvector of Σ n nᵀ with the smaller eigenvalue, when that is below APERTURE of the larger, is a
    direction along which the surface looks the same (a straight wall, a narrow arc): motion along it is
    not observed, and a sliding visible part (occlusions, range) would pass for it, so it is dropped.
    What is left is zero unless it exceeds SIGNIFICANCE standard deviations of the fit (residual variance
    sse / (n - 2) over the kept eigenvalues): sensor noise alone does not make a surface move. The residual
    variance is taken at least 2·noise² (``noise``: the sensor's range noise, its spec): each residual is the
    difference of two scans' noisy ranges, and the fit's own residuals understate it (each point is matched
    to the nearest of a zigzag through the previous scan's noisy points, and the shift is fitted to make
    them small; docs/results/noise.md). Under noise
    the normals of a straight surface scatter and Σ n nᵀ no longer shows it straight, so ``is_line`` (the
    points' own spread, :func:`line_direction`) drops the component along (lx, ly) as well. With ``keep`` (a
    track confirmed moving: its hypothesis is motion, not rest) an insignificant shift is kept, not zeroed.
    """
    lo, hi, ex, ey = _minor_eigen(h00, h01, h11)
    if hi <= 0.0:
        return 0.0, 0.0
    var = max(sse / max(n_in - 2, 1), 2.0 * noise * noise)
    if is_line:
        ex, ey = lx, ly
    elif lo >= APERTURE * hi:
        if not keep and tx * tx + ty * ty <= SIGNIFICANCE ** 2 * var * (1.0 / lo + 1.0 / hi):
            return 0.0, 0.0
        return tx, ty
    along = tx * ex + ty * ey
    tx, ty = tx - along * ex, ty - along * ey
    if not keep and tx * tx + ty * ty <= SIGNIFICANCE ** 2 * var / hi:
        return 0.0, 0.0
    return tx, ty


@_jit
def _group_by_cluster(points, labels, k):
    """The points grouped by cluster (stable: each cluster's in beam order), the clusters' start offsets and their
    mean points.

    Labels come in runs (a cluster is consecutive beams; only the seam's cluster 0 has two runs), so the points
    are counted and copied run by run, and each mean summed over the cluster's grouped points: the same points
    in the same order as :func:`_centroids`, so the same floats.
    """
    n = points.shape[0]
    start = np.zeros(k + 1, dtype=np.intp)
    i = 0
    while i < n:
        e = i + 1
        while e < n and labels[e] == labels[i]:
            e += 1
        start[labels[i] + 1] += e - i
        i = e
    for c in range(k):
        start[c + 1] += start[c]
    fill = start[:k].copy()
    grouped = np.empty((n, 2))
    i = 0
    while i < n:
        e = i + 1
        while e < n and labels[e] == labels[i]:
            e += 1
        q = fill[labels[i]]
        grouped[q:q + e - i] = points[i:e]
        fill[labels[i]] = q + e - i
        i = e
    cent = np.empty((k, 2))
    for c in range(k):
        sx = sy = 0.0
        for q in range(start[c], start[c + 1]):
            sx += grouped[q, 0]
            sy += grouped[q, 1]
        cnt = float(start[c + 1] - start[c])
        cent[c, 0], cent[c, 1] = sx / cnt, sy / cnt
    return grouped, start, cent


@_jit
def _persistence(points, grid):
    """Which points lie within a cell of an earlier hit; whether all do. Marks the grid with these hits."""
    n = points.shape[0]
    seen = np.empty(n, dtype=np.bool_)
    flat = np.empty(n, dtype=np.intp)
    all_seen = True
    for i in range(n):
        f = (_cell(points[i, 0], grid.x0, grid.inv_cell, 1, grid.ix_max) * grid.ny
             + _cell(points[i, 1], grid.y0, grid.inv_cell, 1, grid.iy_max))
        flat[i] = f
        seen[i] = grid.dilated[f]
        all_seen &= grid.dilated[f]
    for i in range(n):
        f = flat[i]
        if not grid.hit[f]:
            grid.hit[f] = True
            for di in range(-1, 2):
                for dj in range(-1, 2):
                    grid.dilated[f + di * grid.ny + dj] = True
    return seen, all_seen


@_jit
def _paper_test(points, beams, seam_close, grid, par):
    """The paper's static/moving test alone (no tracking): a cluster that is not persistent is moving."""
    n = points.shape[0]
    seen, all_seen = _persistence(points, grid)
    if all_seen:  # every hit is where hits were before: nothing can be moving
        return (ALL_SEEN, np.zeros(n, dtype=np.intp), np.zeros((0, 2)), np.zeros(0, dtype=np.bool_),
                np.zeros(n, dtype=np.bool_))
    labels, k = _cluster_labels(points, beams, seam_close, par.gap)
    cnt = np.zeros(k)
    nseen = np.zeros(k)
    for i in range(n):
        cnt[labels[i]] += 1.0
        nseen[labels[i]] += 1.0 if seen[i] else 0.0
    moving = np.empty(k, dtype=np.bool_)
    for c in range(k):
        moving[c] = nseen[c] / cnt[c] < par.persistence
    cent = _centroids(points, labels, k)
    point_moving = np.empty(n, dtype=np.bool_)
    for i in range(n):
        point_moving[i] = moving[labels[i]]
    return TRACKED, labels, cent, moving, point_moving


@_jit
def _centroids(points, labels, k):
    """Mean point of each cluster."""
    cent = np.zeros((k, 2))
    cnt = np.zeros(k)
    for i in range(points.shape[0]):
        cent[labels[i], 0] += points[i, 0]
        cent[labels[i], 1] += points[i, 1]
        cnt[labels[i]] += 1.0
    for c in range(k):
        cent[c, 0] /= cnt[c]
        cent[c, 1] /= cnt[c]
    return cent


@_jit
def track(points, beams, seam_close, link, par, prev):
    """One scan through the tracker (layer ``tracking``): (labels, centroids, velocity, moving, point_moving,
    the next TrackState's points, start, age and streak, which previous tracks were associated).

    A cluster is associated with the previous cluster whose centroid is nearest, within the gate. Its
    displacement is not its centroid's (the visible part of a wall slides with the robot) but the
    translation that lays the previous cluster's surface onto its points (:func:`fit_shift`), fitted
    from the track's predicted shift and from the centroid's; the smaller fit cost wins, ties going to
    the smaller shift. Velocity = shift / dt, smoothed exponentially; moving = faster than the threshold,
    and, under sensor noise (``par.noise`` > 0), confirmed: by the track's first measurement (nothing to
    contradict), or by CONFIRM consecutive measurements faster than the threshold (a track measured slower
    before that reads fast once is an outlying fit among the scan's many, not a mover); once confirmed it
    holds while the track stays faster, and its shifts are kept even when insignificant (its hypothesis
    is motion: a zeroed shift would stop it); a slower measurement ends an unconfirmed streak. A cluster or
    previous surface of fewer than MIN_FIT_POINTS points, or a fit whose mean cost exceeds
    tol² (the surfaces do not agree: a partial view, a merge), gives no measurement: the track keeps its
    velocity.
    """
    n = points.shape[0]
    labels, k = _linked_labels(points, beams, seam_close, link)
    grouped, start, cent = _group_by_cluster(points, labels, k)
    vel = np.zeros((k, 2))
    age = np.zeros(k, dtype=np.intp)
    streak = np.zeros(k, dtype=np.intp)
    moving = np.zeros(k, dtype=np.bool_)
    m = prev.centroids.shape[0]
    used = np.zeros(m, dtype=np.bool_)
    gap_sq = par.gap * par.gap
    tol = par.fit_tolerance
    tie = 0.01 * tol * tol
    for c in range(k):
        if m == 0:
            break
        j, best = -1, par.gate
        for q in range(m):
            dx, dy = cent[c, 0] - prev.centroids[q, 0], cent[c, 1] - prev.centroids[q, 1]
            if dx * dx + dy * dy > best * best * (1.0 + 1e-9):  # farther than best, whatever hypot's last bit
                continue
            d = math.hypot(dx, dy)
            if d <= best:
                j, best = q, d
        if j < 0:
            continue
        used[j] = True
        a, b = start[c], start[c + 1]
        cnt = b - a
        pa, pb = prev.start[j], prev.start[j + 1]
        px, py = prev.velocity[j, 0] * par.dt, prev.velocity[j, 1] * par.dt
        vel[c, 0], vel[c, 1] = prev.velocity[j, 0], prev.velocity[j, 1]  # no measurement: the track's velocity
        age[c] = prev.age[j]
        streak[c] = prev.streak[j]
        if cnt >= MIN_FIT_POINTS and pb - pa >= MIN_FIT_POINTS:
            nfit = min(cnt, FIT_POINTS)
            Q = np.empty((nfit, 2))
            for i in range(nfit):  # evenly spread over the cluster
                src = a + (i * (cnt - 1)) // (nfit - 1)
                Q[i, 0], Q[i, 1] = grouped[src, 0], grouped[src, 1]
            tx, ty, cost, h00, h01, h11, sse, n_in = fit_shift(Q, prev.points, pa, pb, gap_sq, px, py, tol)
            ox, oy = cent[c, 0] - prev.centroids[j, 0], cent[c, 1] - prev.centroids[j, 1]
            if age[c] == 0 and math.hypot(ox - px, oy - py) > 0.5 * tol:  # a new track may be fast: try the centroid's
                ux, uy, cost_o, g00, g01, g11, sse_o, n_o = fit_shift(Q, prev.points, pa, pb, gap_sq, ox, oy, tol)
                better = cost_o + tie < cost or (abs(cost_o - cost) <= tie and math.hypot(ux, uy) < math.hypot(tx, ty))
                if better:
                    tx, ty, cost, h00, h01, h11, sse, n_in = ux, uy, cost_o, g00, g01, g11, sse_o, n_o
            if cost <= tol * tol and math.hypot(tx, ty) <= par.gate:  # the surfaces agree: a measurement
                is_line, lx, ly = line_direction(Q, par.noise)
                keep = par.noise > 0.0 and streak[c] >= CONFIRM  # under noise a confirmed mover's shift is kept
                tx, ty = normal_shift(tx, ty, h00, h01, h11, sse, n_in, is_line, lx, ly, par.noise, keep)
                rx, ry = tx / par.dt, ty / par.dt
                if age[c] == 0:  # a track's first measurement is its velocity
                    vel[c, 0], vel[c, 1] = rx, ry
                else:
                    vel[c, 0] = par.smoothing * rx + (1 - par.smoothing) * prev.velocity[j, 0]
                    vel[c, 1] = par.smoothing * ry + (1 - par.smoothing) * prev.velocity[j, 1]
                age[c] += 1
                if math.hypot(rx, ry) > par.speed_threshold:  # a track's first measurement has nothing to contradict
                    streak[c] = CONFIRM if age[c] == 1 else min(streak[c] + 1, CONFIRM)
                elif streak[c] < CONFIRM:
                    streak[c] = 0
        moving[c] = math.hypot(vel[c, 0], vel[c, 1]) > par.speed_threshold
        if not moving[c]:
            streak[c] = 0
        elif par.noise > 0.0 and streak[c] < CONFIRM:
            moving[c] = False
    point_moving = np.empty(n, dtype=np.bool_)
    for i in range(n):
        point_moving[i] = moving[labels[i]]
    return labels, cent, vel, moving, point_moving, grouped, start, age, streak, used


@dataclass
class Clusters:
    """One scan's clusters: labels per hit point, centroids, velocities and the moving flag."""

    labels: np.ndarray  # (n,)
    centroids: np.ndarray  # (k, 2)
    velocity: np.ndarray  # (k, 2)
    moving: np.ndarray  # (k,) bool
    point_moving: np.ndarray  # (n,) bool


def _hit_grid(bounds, cell: float, pad: float) -> HitGrid:
    """An empty grid of past hits over the bounds (at most 2000 cells a side)."""
    xmin, ymin, xmax, ymax = (float(b) for b in bounds)
    span = max(xmax - xmin, ymax - ymin) + 2 * pad
    cell = max(float(cell), span / 2000.0)
    inv = 1.0 / cell
    nx = int(np.ceil((xmax - xmin + 2 * pad) * inv)) + 3
    ny = int(np.ceil((ymax - ymin + 2 * pad) * inv)) + 3
    return HitGrid(np.zeros(nx * ny, dtype=bool), np.zeros(nx * ny, dtype=bool), xmin - pad, ymin - pad, inv,
                   nx - 2, ny - 2, ny)


class Tracker:
    """Clusters each scan and classifies clusters static or moving: the paper's persistence test alone, or
    (layer ``tracking``) by tracking each cluster's motion."""

    def __init__(self, bounds, dt: float, gap: float, history_cell: float, gate: float,
                 speed_threshold: float, persistence: float = 0.5, smoothing: float = 0.5, pad: float = 6.0,
                 associate: bool = True, fit_tolerance: float = 0.05, coast_steps: int = 0, noise: float = 0.0):
        self.params = TrackerParams(float(gap), float(dt), float(gate), float(smoothing), float(speed_threshold),
                                    float(persistence), bool(associate), float(fit_tolerance), float(noise))
        self._params = tuple(self.params)  # as track_and_coast takes it
        self.associate = bool(associate)
        self.grid = None if associate else _hit_grid(bounds, history_cell, pad)  # the paper's test only
        self.packed = pack_state(*empty_track_state())  # the state as sense_tracked takes it (pack_state)
        self.coast_steps = int(coast_steps)  # a track not seen is carried at its velocity this many scans

    @property
    def state(self) -> TrackState:
        """The previous scan's clusters (a TrackState read from ``packed``)."""
        return TrackState(*unpack_state(self.packed))

    @state.setter
    def state(self, state: TrackState) -> None:
        self.packed = pack_state(*state)

    @property
    def prev_c(self) -> np.ndarray:
        """The previous scan's cluster centroids (empty without tracking)."""
        return self.state.centroids

    def update(self, points: np.ndarray, beam_index: np.ndarray, n_beams: int, full_circle: bool,
               link: np.ndarray | None = None) -> Clusters:
        """Process one scan's hit points (in beam order).

        ``link`` (layer ``tracking``): per point, the distance within which its neighbours along the scan
        belong to its cluster (default: the gap); :class:`Sensing` scales it with the range.
        """
        n = len(points)
        if n == 0:
            self.state = empty_track_state()
            z = np.zeros((0, 2))
            return Clusters(np.zeros(0, np.intp), z, z, np.zeros(0, bool), np.zeros(0, bool))
        if not self.associate:
            seam = _seam_close(points, beam_index, n_beams, self.params.gap, full_circle)
            _, labels, cent, moving, point_moving = _paper_test(points, beam_index, seam, self.grid, self.params)
            return Clusters(labels, cent, np.zeros((len(cent), 2)), moving, point_moving)
        link = np.full(n, self.params.gap) if link is None else link
        # records as plain tuples: numba types a namedtuple argument in Python (~0.3 us a field), a tuple in C
        labels, cent, vel, moving, point_moving, *state = track_and_coast(
            points, beam_index, n_beams, full_circle, link, self._params, tuple(self.state), self.coast_steps)
        self.state = TrackState(*state)
        return Clusters(labels, cent, vel, moving, point_moving)


@_jit
def track_and_coast(points, beams, n_beams, full_circle, link, par, prev, coast_steps):
    """:meth:`Tracker.update`'s compiled part in one call: ``link`` clipped to the gap, whether the scan's seam
    joins its two ends (:func:`_seam_close`), :func:`track`, then the next TrackState: this scan's tracks, and
    the previous tracks no cluster took (occluded, say), moved on one step at their velocity for up to
    ``coast_steps`` scans, so a body that reappears keeps its velocity (:func:`_coasted`). ``par`` and ``prev``
    are a TrackerParams and a TrackState as plain tuples. Returns (labels, centroids, velocity, moving,
    point_moving, the TrackState's seven arrays)."""
    par, prev = TrackerParams(*par), TrackState(*prev)
    link = np.minimum(link, par.gap)
    seam_close = _seam_close(points, beams, n_beams, min(link[0], link[-1]), full_circle)
    labels, cent, vel, moving, point_moving, grouped, start, age, streak, used = track(points, beams, seam_close,
                                                                                        link, par, prev)
    missed = np.zeros(cent.shape[0], dtype=np.intp)
    if prev.missed.shape[0] == 0:
        return labels, cent, vel, moving, point_moving, grouped, start, cent, vel, age, missed, streak
    P, S, C, V, A, M, K = _coasted(grouped, start, cent, vel, age, missed, streak, prev.points, prev.start,
                                   prev.centroids, prev.velocity, prev.age, prev.missed, prev.streak, used,
                                   coast_steps, par.dt)
    return labels, cent, vel, moving, point_moving, P, S, C, V, A, M, K


@_jit
def _coasted(points, start, centroids, velocity, age, missed, streak, o_points, o_start, o_centroids, o_velocity,
             o_age, o_missed, o_streak, used, coast_steps, dt):
    """The coasting of :func:`track_and_coast`: this scan's tracks (the first seven arrays), then the previous
    tracks (``o_*``) not ``used`` and missed fewer than ``coast_steps`` times, shifted by velocity · dt."""
    m = o_missed.shape[0]
    nk = 0
    npts = 0
    for j in range(m):
        if not used[j] and o_missed[j] < coast_steps:
            nk += 1
            npts += o_start[j + 1] - o_start[j]
    k = centroids.shape[0]
    n = points.shape[0]
    P = np.empty((n + npts, 2))
    P[:n] = points
    S = np.empty(k + nk + 1, dtype=start.dtype)
    S[:k + 1] = start
    C = np.empty((k + nk, 2))
    C[:k] = centroids
    V = np.empty((k + nk, 2))
    V[:k] = velocity
    A = np.empty(k + nk, dtype=age.dtype)
    A[:k] = age
    M = np.empty(k + nk, dtype=missed.dtype)
    M[:k] = missed
    K = np.empty(k + nk, dtype=streak.dtype)
    K[:k] = streak
    q, c = n, k
    for j in range(m):
        if used[j] or o_missed[j] >= coast_steps:
            continue
        sx = o_velocity[j, 0] * dt
        sy = o_velocity[j, 1] * dt
        for i in range(o_start[j], o_start[j + 1]):
            P[q, 0] = o_points[i, 0] + sx
            P[q, 1] = o_points[i, 1] + sy
            q += 1
        S[c + 1] = S[c] + (o_start[j + 1] - o_start[j])
        C[c, 0] = o_centroids[j, 0] + sx
        C[c, 1] = o_centroids[j, 1] + sy
        V[c, 0], V[c, 1] = o_velocity[j, 0], o_velocity[j, 1]
        A[c] = o_age[j]
        M[c] = o_missed[j] + 1
        K[c] = o_streak[j]
        c += 1
    return P, S, C, V, A, M, K


# ----------------------------------------------------------------------------- static memory
class MemoryGrid(NamedTuple):
    """The memory's per-cell arrays (flat, index ix * ny + iy) and its geometry, as kernels read them."""

    count: np.ndarray  # int32: steps in which the cell was hit
    last: np.ndarray  # int32: the last such step
    sum_x: np.ndarray  # sums of the hits' coordinates (mean = sum / count)
    sum_y: np.ndarray
    occupied: np.ndarray  # bool: count > 0
    visited: np.ndarray  # bool scratch of memory_add, all False between calls
    x0: float
    y0: float
    inv_cell: float
    nx: int
    ny: int


@_jit
def memory_add(g, points, step):
    """Record static hit points at ``step`` (one count per cell and step); whether a cell became occupied.

    A cell hit by several points adds one of them (the last).
    """
    n = points.shape[0]
    flat = np.empty(n, dtype=np.intp)
    new = False
    for i in range(n):
        f = _cell(points[i, 0], g.x0, g.inv_cell, 0, g.nx - 1) * g.ny + _cell(points[i, 1], g.y0, g.inv_cell, 0, g.ny - 1)
        flat[i] = f
        new |= not g.occupied[f]
    for i in range(n - 1, -1, -1):
        f = flat[i]
        if not g.visited[f]:
            g.visited[f] = True
            g.occupied[f] = True
            g.count[f] += 1
            g.last[f] = step
            g.sum_x[f] = g.sum_x[f] + points[i, 0]
            g.sum_y[f] = g.sum_y[f] + points[i, 1]
    for i in range(n):
        g.visited[flat[i]] = False
    return new


@_jit
def memory_query(g, x, y, radius, step, recent, every):
    """The cells' mean points in the square of half-side ``radius`` around (x, y), row-major order, and which
    are live (confirmed or hit recently): the live cells only, or with ``every`` every remembered cell."""
    i0 = min(max(np.intp((x - radius - g.x0) * g.inv_cell), 0), g.nx - 1)
    i1 = min(max(np.intp((x + radius - g.x0) * g.inv_cell), 0), g.nx - 1)
    j0 = min(max(np.intp((y - radius - g.y0) * g.inv_cell), 0), g.ny - 1)
    j1 = min(max(np.intp((y + radius - g.y0) * g.inv_cell), 0), g.ny - 1)
    k = np.empty((i1 - i0 + 1) * (j1 - j0 + 1), dtype=np.intp)
    live = np.empty(k.shape[0], dtype=np.bool_)
    m = 0
    oldest = step - recent
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            f = i * g.ny + j
            if g.occupied[f]:
                is_live = g.count[f] >= 2 or g.last[f] >= oldest
                if every or is_live:
                    k[m], live[m] = f, is_live
                    m += 1
    pts = np.empty((m, 2))
    for q in range(m):
        pts[q, 0] = g.sum_x[k[q]] / g.count[k[q]]
        pts[q, 1] = g.sum_y[k[q]] / g.count[k[q]]
    return pts, k[:m].copy(), live[:m].copy()


@_jit
def memory_clear(g, cells):
    """Forget the given cells (flat indices); whether there were any."""
    for f in cells:
        g.count[f] = 0
        g.occupied[f] = False
        g.sum_x[f] = 0.0
        g.sum_y[f] = 0.0
    return cells.shape[0] > 0


class StaticMemory:
    """Bounded memory of static obstacle points: a coarse occupancy grid over the world's bounds.

    Each cell keeps how many steps hit it, when it was last hit and the mean of its hits, so a
    query returns one accurate point per occupied cell. A cell hit in at least two steps is
    *confirmed*; a cell hit once is kept for ``recent`` steps only (a moving obstacle seen once must
    not leave a wall behind). The size is fixed by the bounds and the cell, never by time.
    """

    def __init__(self, bounds, cell: float, pad: float, recent: int = 3):
        xmin, ymin, xmax, ymax = (float(b) for b in bounds)
        span = max(xmax - xmin, ymax - ymin) + 2 * pad
        cell = max(float(cell), span / np.sqrt(MAX_CELLS))
        self.cell = cell
        self.x0, self.y0 = xmin - pad, ymin - pad
        self.nx = int(np.ceil((xmax - xmin + 2 * pad) / cell)) + 1
        self.ny = int(np.ceil((ymax - ymin + 2 * pad) / cell)) + 1
        n = self.nx * self.ny
        self.grid = MemoryGrid(np.zeros(n, dtype=np.int32), np.full(n, -(10**6), dtype=np.int32), np.zeros(n),
                               np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), self.x0, self.y0,
                               1.0 / cell, self.nx, self.ny)
        self.grid_tuple = tuple(self.grid)  # the same arrays, as the kernels take them (a plain tuple: track_and_coast)
        self.recent = int(recent)
        self.version = 0  # bumped whenever a cell becomes occupied or is cleared

    def add(self, points: np.ndarray, step: int) -> None:
        """Record static hit points (n, 2) seen at ``step`` (call at most once per step)."""
        if len(points) and memory_add(self.grid, points, step):
            self.version += 1

    def query(self, center: np.ndarray, radius: float, step: int) -> tuple[np.ndarray, np.ndarray]:
        """Live remembered points within the square around ``center``: (points (m, 2), flat cell indices)."""
        pts, cells, _ = memory_query(self.grid, float(center[0]), float(center[1]), float(radius), step, self.recent,
                                     False)
        return pts, cells

    def clear(self, k: np.ndarray) -> None:
        """Forget the given cells (flat indices)."""
        if len(k) and memory_clear(self.grid, np.asarray(k, dtype=np.intp)):
            self.version += 1

    def occupied(self, step: int) -> np.ndarray:
        """The whole grid's live-occupancy mask (nx, ny), for the map-based escape."""
        count = self.grid.count.reshape(self.nx, self.ny)
        last = self.grid.last.reshape(self.nx, self.ny)
        return (count >= 2) | ((count == 1) & (last >= step - self.recent))


@_jit
def carve_mask(d, bearing, a0, a_last, ranges, max_range, margin, full_circle):
    """Which points (offsets ``d`` from the robot, bearings arctan2) the scan sees through; their distances.

    A point is seen through when both neighbouring beams reach beyond it by ``margin``.
    """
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
        if full_circle:
            k = bearing[i] - a0
            k = k * scale
            k0 = min(np.intp(k % nb), nb - 1)
            k1 = k0 + 1 if k0 + 1 < nb else 0  # the beam after the last one is the first
            mask[i] = ranges[k0] > t and ranges[k1] > t and r < max_range - margin
        else:
            k = ((bearing[i] - a0) % two_pi) / step
            k0 = np.intp(k)
            ok = k0 < nb - 1  # outside the field of view: nothing to say
            k0 = min(k0, nb - 2)
            mask[i] = ok and ranges[k0] > t and ranges[k0 + 1] > t and r < max_range - margin
    return mask, dist


def carve(points: np.ndarray, position: np.ndarray, angles: np.ndarray, ranges: np.ndarray,
          max_range: float, margin: float, full_circle: bool):
    """Which remembered points the scan sees through: (mask, offsets from the robot (m, 2), distances (m,))."""
    d = points - position
    mask, dist = carve_mask(d, np.arctan2(d[:, 1], d[:, 0]), angles[0], angles[-1], ranges, max_range, margin,
                            full_circle)
    return mask, d, dist


@_jit
def _carve_keep(g, points, cells, live, d, bearing, a0, a_last, ranges, max_range, margin, full_circle, reach):
    """carve, clear the carved cells from the memory ``g``, then (whether any was, kept points, their offsets,
    squared distances): kept = live, not carved, < reach."""
    cut, dist = carve_mask(d, bearing, a0, a_last, ranges, max_range, margin, full_circle)
    m = points.shape[0]
    n_cut = 0
    n_keep = 0
    for i in range(m):
        if cut[i]:
            n_cut += 1
        elif live[i] and dist[i] < reach:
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
        elif live[i] and dist[i] < reach:
            kept[b, 0], kept[b, 1] = points[i, 0], points[i, 1]
            rel[b, 0], rel[b, 1] = d[i, 0], d[i, 1]
            rho2[b] = dist[i] * dist[i]
            b += 1
    return memory_clear(g, cut_cells), kept, rel, rho2


@_jit
def remember_query_carve(g, points, step, px, py, radius, recent, a0, a_last, ranges, max_range, margin, full_circle,
                         reach):
    """:func:`memory_add` of static points (if any), :func:`memory_query` of every remembered cell around
    (px, py), then :func:`_carve_keep` of them (bearings by atan2): (whether a cell became occupied, whether
    any was carved, kept points, their offsets, squared distances). ``g``: a MemoryGrid as a plain tuple."""
    g = MemoryGrid(*g)
    new = memory_add(g, points, step) if points.shape[0] else False
    pts, cells, live = memory_query(g, px, py, radius, step, recent, True)
    m = pts.shape[0]
    d = np.empty((m, 2))
    bearing = np.empty(m)
    for i in range(m):
        d[i, 0], d[i, 1] = pts[i, 0] - px, pts[i, 1] - py
        bearing[i] = math.atan2(d[i, 1], d[i, 0])
    cut, kept, rel, rho2 = _carve_keep(g, pts, cells, live, d, bearing, a0, a_last, ranges, max_range, margin,
                                       full_circle, reach)
    return new, cut, kept, rel, rho2


@_jit
def static_within_reach(g, seen, step, px, py, reach, recent, a0, a_last, ranges, max_range, margin, full_circle,
                        use_memory, keep_memory):
    """The static points that can change the cost: with the layer ``memory`` this scan's static points ``seen``
    into the memory, then the remembered points within reach, carved (:func:`remember_query_carve`); without it
    (the memory kept for the escape if ``keep_memory``) the points of ``seen`` within reach. ``g``: a MemoryGrid as
    a plain tuple. Returns (the memory's version bump, points, their offsets, squared distances)."""
    if use_memory:
        new, cut, kept, rel, rho2 = remember_query_carve(g, seen, step, px, py, reach, recent, a0, a_last, ranges,
                                                         max_range, margin, full_circle, reach)
        return int(new) + int(cut), kept, rel, rho2
    bump = 0
    if keep_memory and seen.shape[0] and memory_add(MemoryGrid(*g), seen, step):
        bump = 1
    m = seen.shape[0]
    d = np.empty((m, 2))
    d2 = np.empty(m)
    n_keep = 0
    for i in range(m):
        d[i, 0], d[i, 1] = seen[i, 0] - px, seen[i, 1] - py
        d2[i] = d[i, 0] * d[i, 0] + d[i, 1] * d[i, 1]
        n_keep += d2[i] < reach * reach
    kept, rel, rho2 = np.empty((n_keep, 2)), np.empty((n_keep, 2)), np.empty(n_keep)
    j = 0
    for i in range(m):
        if d2[i] < reach * reach:
            kept[j, 0], kept[j, 1] = seen[i, 0], seen[i, 1]
            rel[j, 0], rel[j, 1], rho2[j] = d[i, 0], d[i, 1], d2[i]
            j += 1
    return bump, kept, rel, rho2


class SenseConstants(NamedTuple):
    """What :func:`sense_tracked` reads that stays the same for an episode, built once by :class:`Sensing` (one
    argument instead of fifteen: each crossing's argument costs the call, and more so on a cold cache)."""

    rel: np.ndarray  # (beams,) the beams' angles to the heading (hit_points' cache)
    cos_rel: np.ndarray
    sin_rel: np.ndarray
    link_scale: float  # m per m of range: LINK_BEAMS beam spacings
    link_floor: float  # m: the least link distance
    full_circle: bool
    par: tuple  # the TrackerParams, as a plain tuple
    coast_steps: int
    g: tuple  # the MemoryGrid, as a plain tuple (its arrays are the memory's: written in place)
    reach: float
    recent: int
    max_range: float
    margin: float  # the carve's
    use_memory: bool
    keep_memory: bool


@_jit
def sense_tracked(hit, angles, ranges, px, py, heading, step, prev, const):
    """:meth:`Sensing.sense`'s compiled part with the layer ``tracking``, in one call: the hit points and their
    link distances (:func:`linked_hit_points`), the tracker (:func:`track_and_coast`; ``prev``: the previous
    TrackState, packed by :func:`pack_state`), then :func:`static_within_reach` of the static hits; ``const``: a
    SenseConstants as a plain tuple. Returns (the hit points, the static points within reach, their offsets, squared
    distances, this scan's static points, its moving points, their velocities, the memory's version bump, the next
    TrackState, packed)."""
    (rel, cos_rel, sin_rel, link_scale, link_floor, full_circle, par, coast_steps, g, reach, recent, max_range, margin,
     use_memory, keep_memory) = const
    beams, pts, link = linked_hit_points(hit, angles, ranges, px, py, heading, rel, cos_rel, sin_rel, link_scale,
                                         link_floor)
    n = pts.shape[0]
    if n == 0:  # no hit: no track is kept
        labels, vel, point_moving = np.zeros(0, dtype=np.intp), np.zeros((0, 2)), np.zeros(0, dtype=np.bool_)
        P, S, C, V = np.zeros((0, 2)), np.zeros(1, dtype=np.intp), np.zeros((0, 2)), np.zeros((0, 2))
        A, M, K = np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    else:
        labels, _, vel, _, point_moving, P, S, C, V, A, M, K = track_and_coast(
            pts, beams, angles.shape[0], full_circle, link, par, unpack_state(prev), coast_steps)
    k = 0
    for i in range(n):
        k += point_moving[i]
    seen = np.empty((n - k, 2))
    mpts = np.empty((k, 2))
    mvel = np.empty((k, 2))
    a = b = 0
    for i in range(n):
        if point_moving[i]:
            mpts[a, 0], mpts[a, 1] = pts[i, 0], pts[i, 1]
            mvel[a, 0], mvel[a, 1] = vel[labels[i], 0], vel[labels[i], 1]
            a += 1
        else:
            seen[b, 0], seen[b, 1] = pts[i, 0], pts[i, 1]
            b += 1
    bump, static, offsets, rho2 = static_within_reach(g, seen, step, px, py, reach, recent, angles[0], angles[-1],
                                                      ranges, max_range, margin, full_circle, use_memory, keep_memory)
    return pts, static, offsets, rho2, seen, mpts, mvel, bump, pack_state(P, S, C, V, A, M, K)


# ----------------------------------------------------------------------------- one step's percept
class Percept(NamedTuple):
    """What the sensing phase hands the cost: the obstacle points near enough to matter."""

    static: np.ndarray  # (m, 2) static points within reach (remembered, or this scan's without memory)
    static_offsets: np.ndarray  # (m, 2) static - position
    static_dist_sq: np.ndarray  # (m,) |static - position|²
    moving: np.ndarray  # (k, 2) moving points (sensed, or coasted out of view)
    moving_velocity: np.ndarray  # (k, 2) their estimated velocity (zero without tracking)
    seen_static: np.ndarray  # (j, 2) this scan's static points (the escape's blocking test)
    hits: np.ndarray = np.zeros((0, 2))  # (n, 2) every hit point of this scan, as sensed (the swept-step test)


_NONE = np.zeros((0, 2))


class Sensing:
    """The planner's sensing phase with its layers ``memory`` and ``tracking`` (see the module docstring)."""

    def __init__(self, task, memory_cell: float, memory: bool, tracking: bool, keep_memory: bool,
                 reach: float, horizon: int, contact: float = 0.0, contact_horizon: int = 0):
        noise, pad = task.sensor.noise_std, 1.0
        self.task, self.reach, self.horizon = task, float(reach), int(horizon)
        self.contact, self.contact_horizon = float(contact), int(contact_horizon)  # the hard contact test's
        self.use_memory, self.tracking, self.keep_memory = memory, tracking, keep_memory
        self.memory = StaticMemory(task.bounds, memory_cell, pad=pad)
        self.tracker = Tracker(task.bounds, task.dt, gap=max(0.6, 4.0 * noise), history_cell=max(0.15, 1.5 * noise),
                               gate=2.0 * task.speed * task.dt + 0.5, speed_threshold=0.25 * task.speed, pad=pad,
                               associate=tracking, fit_tolerance=max(0.05, 3.0 * noise),
                               coast_steps=math.ceil(TRACK_COAST_S / task.dt - 1e-9), noise=noise,
                               smoothing=TRACK_SMOOTHING)
        self.carve_margin = 0.2 + 3.0 * noise
        self.full_circle = task.sensor.fov_deg >= 360.0
        fov = math.radians(min(task.sensor.fov_deg, 360.0))
        self.beam_spacing = fov / (task.sensor.beams if self.full_circle else max(task.sensor.beams - 1, 1))
        self.link_floor = 4.0 * noise
        rel = np.asarray(task.sensor.relative_angles, dtype=float)
        self._trig = (rel, np.cos(rel), np.sin(rel))  # the beams' angles to the heading (hit_points' cache)
        m, tr = self.memory, self.tracker
        self._constants = tuple(SenseConstants(  # sense_tracked's, as a plain tuple (numba types a namedtuple in Python)
            *self._trig, LINK_BEAMS * self.beam_spacing, self.link_floor, self.full_circle, tr._params, tr.coast_steps,
            m.grid_tuple, self.reach, m.recent, float(task.sensor.range), self.carve_margin, memory, keep_memory))
        self._coasting = (_NONE, _NONE, np.zeros(0, int))

    def sense(self, obs) -> Percept:
        """Cluster and classify the scan, update the memory; return the points that can change the cost."""
        p, m = obs.position, self.memory
        if self.tracking:  # neighbours along the scan are one surface when closer than LINK_BEAMS beam spacings
            tr = self.tracker
            pts, static, rel, rho2, seen, mpts, mvel, bump, tr.packed = sense_tracked(
                obs.hit, obs.angles, obs.ranges, p[0], p[1], obs.heading, obs.step, tr.packed, self._constants)
            if not self.full_circle:
                mpts, mvel = self._coast(obs, mpts, mvel)
        else:  # the paper's static/moving test (Tracker.update)
            beams, pts = hit_points(obs.hit, obs.angles, obs.ranges, p[0], p[1], obs.heading, *self._trig)
            cl = self.tracker.update(pts, beams, len(obs.angles), self.full_circle)
            moving = cl.point_moving
            any_moving = bool(moving.any())
            seen = pts[~moving] if any_moving else pts
            bump, static, rel, rho2 = static_within_reach(
                m.grid_tuple, seen, obs.step, float(p[0]), float(p[1]), self.reach, m.recent, obs.angles[0], obs.angles[-1], obs.ranges, self.task.sensor.range,
                self.carve_margin, self.full_circle, self.use_memory, self.keep_memory)
            mpts = pts[moving] if any_moving else _NONE
            mvel = cl.velocity[cl.labels[moving]] if any_moving else _NONE
        m.version += bump
        if len(mpts):
            keep = self.moving_kept(mpts - p, mvel)
            mpts, mvel = mpts[keep], mvel[keep]
        return Percept(static, rel, rho2, mpts, mvel, seen, pts)

    def moving_kept(self, d: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Which moving points (offsets ``d`` from the robot) matter: those that can come within reach of the
        robot's position over ``horizon`` steps, and every one that can come within ``contact`` of the robot
        driving at full speed over ``contact_horizon`` steps (the hard contact test must see it, whatever reach)."""
        speed = np.hypot(velocity[:, 0], velocity[:, 1])
        dist = np.hypot(d[:, 0], d[:, 1])
        dt = self.task.dt
        hard = (self.contact + (self.task.speed + speed) * dt * self.contact_horizon) * (1.0 + 1e-9)
        return (dist < self.reach + speed * dt * self.horizon) | (dist < hard)

    def _remembered_points(self, obs, seen: np.ndarray):
        """This scan's static points into the memory, then the remembered points within reach, carved, with
        their offsets and squared distances (:func:`static_within_reach` with the layer ``memory``).

        Every remembered cell is carved when seen through, a cell hit once and expired too (the escape's
        map keeps those); only the live ones enter Eq. 5.
        """
        p, m = obs.position, self.memory
        bump, mem, rel, rho2 = static_within_reach(
            m.grid_tuple, seen, obs.step, float(p[0]), float(p[1]), self.reach, m.recent, obs.angles[0],
            obs.angles[-1], obs.ranges, self.task.sensor.range, self.carve_margin, self.full_circle, True, True)
        m.version += bump
        return mem, rel, rho2

    def _coast(self, obs, mpts: np.ndarray, mvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Carry moving points that left a limited field of view forward at their velocity."""
        prev, vel, age = self._coasting
        if len(prev):
            prev = prev + vel * self.task.dt
            rel = np.arctan2(prev[:, 1] - obs.position[1], prev[:, 0] - obs.position[0]) - obs.heading
            unseen = np.abs(wrap_angle(rel)) > math.radians(self.task.sensor.fov_deg) / 2
            keep = unseen & (age < COAST_STEPS)
            prev, vel, age = prev[keep], vel[keep], age[keep] + 1
        self._coasting = (np.concatenate((mpts, prev)), np.concatenate((mvel, vel)),
                          np.concatenate((np.zeros(len(mpts), int), age)))
        return self._coasting[0], self._coasting[1]

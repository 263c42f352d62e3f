"""Occupancy-grid obstacles: ROS map_server (YAML + PGM/PNG) and MovingAI .map files, compiled kernels.

An :class:`OccupancyGrid` is a boolean array ``occupied[row, col]`` with row 0 at the *lowest* y
(images are stored top row first, so they are flipped on loading), a cell size ``resolution`` (m)
and the world position ``origin`` of the lower-left corner of cell (0, 0). Each occupied cell is
an axis-aligned square obstacle; cells outside the grid are free (the world bounds limit the robot).

Kernels (numba, compiled on first use and cached on disk):
  * ray casts: the Amanatides & Woo (1987) voxel traversal, cell by cell, exact for squares;
  * signed distance of a point to the occupied squares: rings of cells around the point, stopped
    once the ring is farther than the best distance so far (exact);
  * swept-disc contact: the first time a disc moving along a segment touches an occupied square
    (the square grown by r is two rectangles and four corner discs);
  * the reference path: a visibility graph over the convex corners of the cells blocked for the
    robot's disc (lines of sight by the same cell walk), Lazy Theta* when there are very many
    corners (docs/scenarios.md, "The reference path on a grid", says how far from the optimum).

Images are read with Pillow (a matplotlib dependency). Loaded grids are cached per file version.
"""

from __future__ import annotations

import contextlib
import functools
import heapq
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
import yaml

from vulturenav import safe_yaml

MAX_CELLS = 100_000_000  # a larger grid is refused (a 10^8-cell map already needs 100 MB)
MAX_YAML_BYTES = 1_000_000  # a map_server YAML is a few lines
IMAGE_BLOCK_ROWS = 256  # rows of an image classified at once: the float grey copy stays small (10^8 RGB pixels: peak 2.2 -> 1.1 GB)
MAX_MAP_BYTES = 2 * MAX_CELLS + 10_000  # a .map at MAX_CELLS: a character and at most a line end per cell, the header
MAP_SERVER_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
MODES = ("trinary", "scale", "raw")
MOVINGAI_FREE = b".GS"  # passable terrain; '@' 'O' (out of bounds), 'T' (trees), 'W' (water) are occupied
MOVINGAI_CHARS = b".G@OTSW"


class GridFileError(ValueError):
    """A problem in a grid file: ``str()`` is ``<file>: <field>: <problem>`` on one line."""

    def __init__(self, file, field: str, problem: str):
        self.file, self.field, self.problem = str(file), field, " ".join(str(problem).split())
        super().__init__(": ".join(p for p in (self.file, self.field, self.problem) if p))


# ---------------------------------------------------------------------------------------------- the grid
@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """Occupied cells ``occupied[row, col]`` (row 0 at the bottom), cell size and lower-left origin."""

    occupied: np.ndarray  # (rows, cols) bool, read-only
    resolution: float
    origin: tuple[float, float]
    source: str = ""

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols)."""
        return self.occupied.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the whole grid."""
        rows, cols = self.occupied.shape
        x0, y0 = self.origin
        return (x0, y0, x0 + cols * self.resolution, y0 + rows * self.resolution)

    def _args(self):
        return self.occupied, float(self.resolution), float(self.origin[0]), float(self.origin[1])

    def ray_cast(self, origin, angles, max_range: float) -> np.ndarray:
        """Range (m,) from ``origin`` along each angle to the first occupied square, ``max_range`` if none."""
        angles = np.ascontiguousarray(angles, dtype=float).reshape(-1)
        out = np.empty(len(angles))
        _cast_rays(*self._args(), float(origin[0]), float(origin[1]), angles, float(max_range), out)
        return out

    def signed_distance(self, points) -> np.ndarray:
        """Distance (n,) from each point to the nearest occupied square; negative inside one (to the free space)."""
        p = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        out = np.empty(len(p))
        _signed_distances(*self._args(), p, out)
        return out

    def clearance(self, point) -> float:
        """Distance from a point outside every occupied square to the nearest one (inf if none)."""
        return float(_distance_to(*self._args(), float(point[0]), float(point[1]), True))

    def swept_contact(self, p0, p1, radius: float) -> float:
        """Fraction s in [0, 1] of p0→p1 at which a disc of ``radius`` first touches an occupied square, inf if never."""
        return float(_swept_contact(*self._args(), float(p0[0]), float(p0[1]),
                                    float(p1[0] - p0[0]), float(p1[1] - p0[1]), float(radius)))

    def cell_of(self, point) -> tuple[int, int]:
        """(row, col) of the cell holding ``point`` (may lie outside the grid)."""
        return (int(math.floor((point[1] - self.origin[1]) / self.resolution)),
                int(math.floor((point[0] - self.origin[0]) / self.resolution)))

    def cell_centres(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """World positions (n, 2) of the centres of cells (rows, cols)."""
        return np.column_stack((self.origin[0] + (np.asarray(cols) + 0.5) * self.resolution,
                                self.origin[1] + (np.asarray(rows) + 0.5) * self.resolution))

    def blocked_for(self, radius: float) -> np.ndarray:
        """Cells some point of which lies closer than ``radius`` to an occupied square (a dilation, exact)."""
        from scipy.ndimage import binary_dilation

        k = int(math.ceil(radius / self.resolution + 1.0))
        d = np.arange(-k, k + 1)
        gap = np.maximum(np.abs(d) - 1.0, 0.0) * self.resolution  # between the squares of two cells, per axis
        footprint = np.hypot(gap[:, None], gap[None, :]) < radius
        return binary_dilation(self.occupied, structure=footprint)


# ---------------------------------------------------------------------------------------------- kernels
@numba.njit(cache=True, nogil=True)
def _dda_axis(g, d, cell):  # pragma: no cover - compiled
    """One axis of the cell walk from coordinate ``g`` (in cell ``cell``) along ``d``: step, t per cell, t to the next line."""
    if d > 0.0:
        return 1, 1.0 / d, (cell + 1 - g) / d
    if d < 0.0:
        return -1, -1.0 / d, (cell - g) / d
    return 0, math.inf, math.inf


@numba.njit(cache=True, nogil=True)
def _cast_rays(occ, res, ox, oy, px, py, angles, max_range, out):  # pragma: no cover - compiled
    """Amanatides-Woo traversal of each ray over the grid; writes the range of each ray to ``out``."""
    rows, cols = occ.shape
    gx, gy = (px - ox) / res, (py - oy) / res  # in cells
    reach = max_range / res
    for k in range(angles.shape[0]):
        out[k] = max_range
        dx, dy = math.cos(angles[k]), math.sin(angles[k])
        t0, t1 = 0.0, reach  # clip the ray to the grid's box [0, cols] x [0, rows]
        if dx != 0.0:
            ta, tb = (0.0 - gx) / dx, (cols - gx) / dx
            t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
        elif gx < 0.0 or gx > cols:
            continue
        if dy != 0.0:
            ta, tb = (0.0 - gy) / dy, (rows - gy) / dy
            t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
        elif gy < 0.0 or gy > rows:
            continue
        if t0 > t1:
            continue
        x, y = gx + t0 * dx, gy + t0 * dy
        j = min(max(int(math.floor(x)), 0), cols - 1)
        i = min(max(int(math.floor(y)), 0), rows - 1)
        sj, tdx, tmx = _dda_axis(x, dx, j)
        si, tdy, tmy = _dda_axis(y, dy, i)
        tmx, tmy = tmx + t0, tmy + t0
        t = t0
        while t < t1:
            if occ[i, j]:
                out[k] = t * res
                break
            if tmx < tmy:
                t, tmx, j = tmx, tmx + tdx, j + sj
                if j < 0 or j >= cols:
                    break
            else:
                t, tmy, i = tmy, tmy + tdy, i + si
                if i < 0 or i >= rows:
                    break


@numba.njit(cache=True, nogil=True)
def _box_distance(px, py, x0, y0, x1, y1):  # pragma: no cover - compiled
    """Distance from a point to an axis-aligned box (0 inside)."""
    ddx = max(x0 - px, 0.0, px - x1)
    ddy = max(y0 - py, 0.0, py - y1)
    return math.sqrt(ddx * ddx + ddy * ddy)


@numba.njit(cache=True, nogil=True)
def _distance_to(occ, res, ox, oy, px, py, want):  # pragma: no cover - compiled
    """Distance from a point to the nearest square whose cell equals ``want`` (outside the grid is free).

    Rings of cells at Chebyshev distance k around the point's (clamped) cell are at least
    (k - 1) cells away, so the search stops once that exceeds the best distance found.
    """
    rows, cols = occ.shape
    best = math.inf
    if not want:  # the free space includes everything outside the grid
        x1, y1 = ox + cols * res, oy + rows * res
        if ox <= px <= x1 and oy <= py <= y1:
            best = min(px - ox, x1 - px, py - oy, y1 - py)
        else:
            return 0.0
    ci = min(max(int(math.floor((py - oy) / res)), 0), rows - 1)
    cj = min(max(int(math.floor((px - ox) / res)), 0), cols - 1)
    kmax = max(rows, cols)
    for k in range(kmax + 1):
        if (k - 1) * res >= best:
            break
        i0, i1, j0, j1 = ci - k, ci + k, cj - k, cj + k
        for i in range(max(i0, 0), min(i1, rows - 1) + 1):
            edge_row = i == i0 or i == i1
            step = 1 if edge_row else (j1 - j0 if k > 0 else 1)
            j = j0
            while j <= j1:
                if 0 <= j < cols and occ[i, j] == want:
                    d = _box_distance(px, py, ox + j * res, oy + i * res, ox + (j + 1) * res, oy + (i + 1) * res)
                    if d < best:
                        best = d
                j += step
    return best


@numba.njit(cache=True, nogil=True)
def _signed_distances(occ, res, ox, oy, points, out):  # pragma: no cover - compiled
    """Signed distance of each point: to the occupied squares outside them, minus the way out inside."""
    rows, cols = occ.shape
    for n in range(points.shape[0]):
        px, py = points[n, 0], points[n, 1]
        i = int(math.floor((py - oy) / res))
        j = int(math.floor((px - ox) / res))
        if 0 <= i < rows and 0 <= j < cols and occ[i, j]:
            out[n] = -_distance_to(occ, res, ox, oy, px, py, False)
        else:
            out[n] = _distance_to(occ, res, ox, oy, px, py, True)


@numba.njit(cache=True, nogil=True)
def _slab_entry(px, py, dx, dy, x0, y0, x1, y1):  # pragma: no cover - compiled
    """First s >= 0 at which p + s·d is inside the box, inf if never (the slab test)."""
    t0, t1 = 0.0, math.inf
    if dx != 0.0:
        ta, tb = (x0 - px) / dx, (x1 - px) / dx
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    elif px < x0 or px > x1:
        return math.inf
    if dy != 0.0:
        ta, tb = (y0 - py) / dy, (y1 - py) / dy
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    elif py < y0 or py > y1:
        return math.inf
    return t0 if t0 <= t1 else math.inf


@numba.njit(cache=True, nogil=True)
def _disc_box_contact(px, py, dx, dy, r, x0, y0, x1, y1):  # pragma: no cover - compiled
    """First s in [0, 1] at which the disc (centre p + s·d, radius r) touches the box, inf if not in [0, 1]."""
    if _box_distance(px, py, x0, y0, x1, y1) <= r:
        return 0.0
    best = min(_slab_entry(px, py, dx, dy, x0 - r, y0, x1 + r, y1),
               _slab_entry(px, py, dx, dy, x0, y0 - r, x1, y1 + r))
    a = dx * dx + dy * dy
    if a > 1e-300:
        for cx, cy in ((x0, y0), (x1, y0), (x0, y1), (x1, y1)):  # |p + s·d − c| = r  (a quadratic)
            qx, qy = px - cx, py - cy
            b = 2.0 * (qx * dx + qy * dy)
            c = qx * qx + qy * qy - r * r
            disc = b * b - 4.0 * a * c
            if disc >= 0.0:
                s = (-b - math.sqrt(disc)) / (2.0 * a)
                if 0.0 <= s < best:
                    best = s
    return best if best <= 1.0 else math.inf


@numba.njit(cache=True, nogil=True)
def _swept_contact(occ, res, ox, oy, px, py, dx, dy, r):  # pragma: no cover - compiled
    """First contact fraction of a disc moving p → p + d with any occupied square of the grid."""
    rows, cols = occ.shape
    j0 = max(int(math.floor((min(px, px + dx) - r - ox) / res)), 0)
    j1 = min(int(math.floor((max(px, px + dx) + r - ox) / res)), cols - 1)
    i0 = max(int(math.floor((min(py, py + dy) - r - oy) / res)), 0)
    i1 = min(int(math.floor((max(py, py + dy) + r - oy) / res)), rows - 1)
    best = math.inf
    length = math.sqrt(dx * dx + dy * dy)
    reach = r + 0.7072 * res  # a square can be touched only if its centre is this close to the path
    for i in range(i0, i1 + 1):
        cy = oy + (i + 0.5) * res
        for j in range(j0, j1 + 1):
            if not occ[i, j]:
                continue
            cx = ox + (j + 0.5) * res
            wx, wy = cx - px, cy - py  # distance of the centre to the segment: a cheap rejection
            lam = 0.0 if length == 0.0 else min(max((wx * dx + wy * dy) / (length * length), 0.0), 1.0)
            ex, ey = wx - lam * dx, wy - lam * dy
            if ex * ex + ey * ey > reach * reach:
                continue
            s = _disc_box_contact(px, py, dx, dy, r, ox + j * res, oy + i * res, ox + (j + 1) * res, oy + (i + 1) * res)
            if s < best:
                best = s
                if best == 0.0:
                    return 0.0
    return best


@numba.njit(cache=True, nogil=True)
def _line_of_sight(blocked, ax, ay, bx, by):  # pragma: no cover - compiled
    """Whether the segment a→b (in cell units) crosses only unblocked cells of the grid (a DDA walk)."""
    rows, cols = blocked.shape
    i, j = int(math.floor(ay)), int(math.floor(ax))
    gi, gj = int(math.floor(by)), int(math.floor(bx))
    sj, tdx, tmx = _dda_axis(ax, bx - ax, j)
    si, tdy, tmy = _dda_axis(ay, by - ay, i)
    while True:
        if i < 0 or i >= rows or j < 0 or j >= cols or blocked[i, j]:
            return False
        if (i == gi and j == gj) or min(tmx, tmy) > 1.0:
            return True
        if tmx < tmy:
            tmx, j = tmx + tdx, j + sj
        else:
            tmy, i = tmy + tdy, i + si


@numba.njit(cache=True, nogil=True)
def _theta_star(blocked, si, sj, gi, gj):  # pragma: no cover - compiled
    """Lazy Theta* (Nash, Koenig & Tovey 2010) over cell centres, 8-connected, no corner cutting.

    Like A* with exact step lengths, but a cell may take its parent's parent when that one is in
    line of sight, so paths run at any angle. Returns the parent of each cell (-1 = not reached).
    """
    rows, cols = blocked.shape
    n = rows * cols
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    start, goal = si * cols + sj, gi * cols + gj
    g[start], parent[start] = 0.0, start
    heap = [(math.hypot(gi - si, gj - sj), start)]
    while len(heap):
        _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        ui, uj = u // cols, u % cols
        p = parent[u]
        if p != u and not _line_of_sight(blocked, p % cols + 0.5, p // cols + 0.5, uj + 0.5, ui + 0.5):
            g[u] = math.inf  # no sight of the parent's parent: the best expanded neighbour instead
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    vi, vj = ui + di, uj + dj
                    if (di == 0 and dj == 0) or vi < 0 or vi >= rows or vj < 0 or vj >= cols:
                        continue
                    if not closed[vi * cols + vj] or (di != 0 and dj != 0 and (blocked[ui, vj] or blocked[vi, uj])):
                        continue
                    cand = g[vi * cols + vj] + math.hypot(di, dj)
                    if cand < g[u]:
                        g[u], parent[u] = cand, vi * cols + vj
        closed[u] = True
        if u == goal:
            break
        p = parent[u]
        pi, pj = p // cols, p % cols
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                vi, vj = ui + di, uj + dj
                if (di == 0 and dj == 0) or vi < 0 or vi >= rows or vj < 0 or vj >= cols or blocked[vi, vj]:
                    continue
                if di != 0 and dj != 0 and (blocked[ui, vj] or blocked[vi, uj]):
                    continue  # no corner cutting
                v = vi * cols + vj
                if closed[v]:
                    continue
                nd = g[p] + math.hypot(vi - pi, vj - pj)  # through the parent, checked when v is expanded
                if nd < g[v]:
                    g[v], parent[v] = nd, p
                    heapq.heappush(heap, (nd + math.hypot(gi - vi, gj - vj), v))
    return parent


# ---------------------------------------------------------------------------------------------- loading
def _number(value, file, field: str, low: float | None = None, high: float | None = None, strict=False) -> float:
    """A finite number from a YAML value, in [low, high] (``strict``: low excluded).

    A string that spells a number is one: YAML 1.1 reads ``5e-2`` (no dot) as a string, and scenario
    files accept it, so a map's ``resolution: 5e-2`` does too."""
    if isinstance(value, str) and len(value) <= 100:
        with contextlib.suppress(ValueError):
            value = float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise GridFileError(file, field, f"must be a finite number (got {value!r})")
    if low is not None and (value <= low if strict else value < low):
        raise GridFileError(file, field, f"must be {'>' if strict else '>='} {low:g} (got {value!r})")
    if high is not None and value > high:
        raise GridFileError(file, field, f"must be <= {high:g} (got {value!r})")
    return float(value)


def _read_yaml(path: Path) -> dict:
    """The mapping of a map_server YAML file."""
    try:  # a regular file (a FIFO would block), at most MAX_YAML_BYTES, with the YAML limits of scenario files
        data = safe_yaml.load(safe_yaml.read_text(path, MAX_YAML_BYTES))
    except safe_yaml.UnreadableFile as e:
        raise GridFileError(path, "", e.problem) from None
    except yaml.YAMLError as e:
        raise GridFileError(path, "", f"not valid YAML: {str(e).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise GridFileError(path, "", "must be a map_server mapping (image, resolution, origin, ...)")
    return data


def map_server_fields(path) -> dict:
    """The validated fields of a map_server YAML file (``image`` resolved beside it)."""
    from vulturenav.scenario import did_you_mean

    path = Path(path)
    data = _read_yaml(path)
    for key in data:
        if key not in MAP_SERVER_KEYS:
            raise GridFileError(path, str(key), "unknown key" + did_you_mean(key, MAP_SERVER_KEYS))
    for key in ("image", "resolution", "origin"):
        if key not in data:
            raise GridFileError(path, key, "required field is missing")
    if not isinstance(data["image"], str) or not data["image"]:
        raise GridFileError(path, "image", f"must be the image's file name (got {data['image']!r})")
    origin = data["origin"]
    if not isinstance(origin, list) or len(origin) not in (2, 3):
        raise GridFileError(path, "origin", f"must be [x, y, yaw] (got {origin!r})")
    x, y = (_number(v, path, f"origin[{i}]") for i, v in enumerate(origin[:2]))
    yaw = _number(origin[2], path, "origin[2]") if len(origin) == 3 else 0.0
    if yaw != 0.0:
        raise GridFileError(path, "origin[2]", f"a rotated map (yaw {yaw:g}) is not supported: rotate the image")
    negate = data.get("negate", 0)
    if negate not in (0, 1) or isinstance(negate, float):
        raise GridFileError(path, "negate", f"must be 0 or 1 (got {negate!r})")
    occ = _number(data.get("occupied_thresh", 0.65), path, "occupied_thresh", 0.0, 1.0)
    free = _number(data.get("free_thresh", 0.196), path, "free_thresh", 0.0, 1.0)
    if free > occ:
        raise GridFileError(path, "free_thresh", f"must be <= occupied_thresh {occ:g} (got {free:g})")
    mode = data.get("mode", "trinary")
    if mode not in MODES:
        raise GridFileError(path, "mode", f"unknown mode {mode!r}" + did_you_mean(mode, MODES))
    return {"image": path.parent / data["image"], "resolution": _number(data["resolution"], path, "resolution", 0.0,
                                                                        strict=True),
            "origin": (x, y), "negate": bool(negate), "occupied_thresh": occ, "free_thresh": free, "mode": mode}


def _read_image(path: Path, yaml_file) -> np.ndarray:
    """An image's pixels as decoded by Pillow, (rows, cols) or (rows, cols, channels), top row first."""
    from PIL import Image, UnidentifiedImageError

    if not path.is_file():  # a device or a pipe was "not found" too (probe10)
        what = "is not a regular file (a device, a pipe or a folder): refused unread" if path.exists() else "not found"
        raise GridFileError(yaml_file, "image", f"image file {what}: {path}")
    try:
        with warnings.catch_warnings():  # Pillow's decompression-bomb warning: MAX_CELLS below is the limit
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                if im.width * im.height > MAX_CELLS:
                    raise GridFileError(yaml_file, "image", f"{im.width}x{im.height} pixels is more than {MAX_CELLS:,}")
                if im.mode in ("1", "P", "PA", "CMYK", "YCbCr", "HSV", "LAB"):
                    im = im.convert("RGBA" if "transparency" in im.info or im.mode == "PA" else "RGB")
                a = np.asarray(im)
    except Image.DecompressionBombError:  # above twice Pillow's own limit, which is above MAX_CELLS
        raise GridFileError(yaml_file, "image", f"{path.name} has more than {MAX_CELLS:,} pixels") from None
    except (UnidentifiedImageError, OSError, ValueError) as e:
        raise GridFileError(yaml_file, "image", f"cannot read {path.name} as an image ({e})") from None
    return a


def _image_occupancy(f: dict, a: np.ndarray, unknown_occupied: bool) -> np.ndarray:
    """map_server's classification of an image's pixels, a block of rows at a time (bounded memory)."""
    scale = 1.0 if a.dtype == np.uint8 else 255.0 / (65535.0 if a.max(initial=0) > 255 else 255.0)  # 16/32-bit grey
    out = np.empty(a.shape[:2], dtype=bool)
    for r0 in range(0, a.shape[0], IMAGE_BLOCK_ROWS):
        block = a[r0:r0 + IMAGE_BLOCK_ROWS]
        if block.ndim == 2:
            grey, alpha = block.astype(np.float64), None
        else:  # the mean of the colour channels, as map_server does; alpha (RGBA, LA) marks unknown in scale mode
            grey = block[..., :3 if block.shape[2] >= 3 else 1].mean(axis=2, dtype=np.float64)
            alpha = block[..., 3] if block.shape[2] == 4 else (block[..., 1] if block.shape[2] == 2 else None)
        out[r0:r0 + IMAGE_BLOCK_ROWS] = _classify_map_server(f, grey * scale, alpha, unknown_occupied)
    return out


def _classify_map_server(f: dict, grey: np.ndarray, alpha, unknown_occupied: bool) -> np.ndarray:
    """map_server's rule per pixel: occupied, free, or unknown (then as ``unknown_occupied``)."""
    if f["mode"] == "raw":  # the value is the occupancy 0..100 itself; anything above 100 is unknown
        value = grey
        occ = (value > 100.0 * f["occupied_thresh"]) & (value <= 100.0)
        free = value < 100.0 * f["free_thresh"]
        unknown = ~(occ | free)
    else:  # trinary and scale: p = (255 - shade) / 255, or shade / 255 when negate
        p = grey / 255.0 if f["negate"] else (255.0 - grey) / 255.0
        occ, free = p > f["occupied_thresh"], p < f["free_thresh"]
        unknown = ~(occ | free)
        if f["mode"] == "scale" and alpha is not None:
            unknown |= alpha < 255
    occupied = occ & ~unknown
    return occupied | unknown if unknown_occupied else occupied


def _read_movingai(path: Path, file_label) -> np.ndarray:
    """Occupied cells (top row first) of a MovingAI ``.map`` file."""
    try:  # a regular file of at most MAX_MAP_BYTES (a FIFO would block the read, /dev/zero never end)
        raw = safe_yaml.read_bytes(path, MAX_MAP_BYTES)
    except safe_yaml.UnreadableFile as e:
        raise GridFileError(file_label, "", e.problem) from None
    lines = raw.replace(b"\r\n", b"\n").split(b"\n")
    header = {}
    for n, want in enumerate((b"type", b"height", b"width", b"map")):
        words = lines[n].split() if n < len(lines) else []
        if not words or words[0] != want:
            raise GridFileError(file_label, f"line {n + 1}", f"expected '{want.decode()}' (the .map header is "
                                "type, height, width, map)")
        header[want] = words[1:]
    if header[b"type"] != [b"octile"]:
        raise GridFileError(file_label, "line 1", f"type must be octile (got {b' '.join(header[b'type']).decode()!r})")
    dims = []
    for n, key in ((2, b"height"), (3, b"width")):
        vals = header[key]
        if len(vals) != 1 or not vals[0].isdigit() or int(vals[0]) < 1:
            raise GridFileError(file_label, f"line {n}", f"{key.decode()} must be a positive integer")
        dims.append(int(vals[0]))
    rows, cols = dims
    if rows * cols > MAX_CELLS:
        raise GridFileError(file_label, "line 2", f"{rows}x{cols} cells is more than {MAX_CELLS}")
    body = [ln.rstrip(b" \t") for ln in lines[4:]]
    while body and not body[-1]:
        body.pop()
    if len(body) != rows:
        raise GridFileError(file_label, "map", f"{len(body)} rows, but height is {rows}")
    for n, ln in enumerate(body):
        if len(ln) != cols:
            raise GridFileError(file_label, f"line {n + 5}", f"a row of {len(ln)} characters, but width is {cols}")
    cells = np.frombuffer(b"".join(body), dtype=np.uint8).reshape(rows, cols)
    known = np.isin(cells, np.frombuffer(MOVINGAI_CHARS, dtype=np.uint8))
    if not known.all():
        r, c = np.argwhere(~known)[0]
        raise GridFileError(file_label, f"line {r + 5}", f"unknown terrain {chr(cells[r, c])!r} at column {c + 1} "
                            "(expected one of . G @ O T S W)")
    return ~np.isin(cells, np.frombuffer(MOVINGAI_FREE, dtype=np.uint8))


def is_movingai(path) -> bool:
    """Whether a file name is a MovingAI map (``.map``); anything else is read as a map_server YAML."""
    return str(path).lower().endswith(".map")


def load_grid(path, resolution: float | None = None, origin=None, unknown: str = "occupied") -> OccupancyGrid:
    """The grid of a map_server YAML or a MovingAI .map (``resolution``/``origin`` for .map only); cached."""
    path = Path(path)
    try:
        st = os.stat(path)
        version = (st.st_mtime_ns, st.st_size)
    except OSError:
        version = None
    return _load_cached(str(path.resolve()), version, resolution, None if origin is None else tuple(origin), unknown)


@functools.lru_cache(maxsize=8)
def _load_cached(path: str, version, resolution, origin, unknown: str) -> OccupancyGrid:
    """Load a grid once per file version (the world is built for every episode)."""
    p = Path(path)
    if version is None:
        raise GridFileError(path, "", "file not found")
    if is_movingai(p):
        occupied = _read_movingai(p, path)
        res = 1.0 if resolution is None else float(resolution)
        org = (0.0, 0.0) if origin is None else origin
    else:
        f = map_server_fields(p)
        occupied = _image_occupancy(f, _read_image(f["image"], path), unknown == "occupied")
        res, org = f["resolution"], f["origin"]
    occupied = np.ascontiguousarray(occupied[::-1])  # images and .map rows run top to bottom
    occupied.setflags(write=False)
    return OccupancyGrid(occupied, res, (float(org[0]), float(org[1])), path)


def load_obstacle(ob) -> OccupancyGrid:
    """The grid of a scenario's ``occupancy_grid`` entry."""
    return load_grid(ob.file, ob.resolution, ob.origin, ob.unknown)


# ---------------------------------------------------------------------------------------------- reference path
CORNER_OFFSET = 1e-6  # visibility nodes sit this far (in cells) off a blocked corner, inside the free cell
MAX_CORNERS = 4000  # beyond this many corners the O(n²) visibility graph gives way to Lazy Theta*


@numba.njit(cache=True, nogil=True)
def _visible_pairs(blocked, nodes, kind):  # pragma: no cover - compiled
    """The pairs (i < j) of nodes (n, 2) (cell units) in line of sight, tangent at both corners.

    ``kind`` is +1 at a corner whose blocked cell lies south-west or north-east of it, -1 for
    south-east or north-west, 0 for the start and the goal: a shortest path through a corner
    leaves it along a line that keeps the corner's blocked cell on one side (ux·uy·kind <= 0).
    """
    ii, jj = [], []
    for a in range(nodes.shape[0]):
        for b in range(a + 1, nodes.shape[0]):
            uxy = (nodes[b, 0] - nodes[a, 0]) * (nodes[b, 1] - nodes[a, 1])
            if uxy * kind[a] > 1e-9 or uxy * kind[b] > 1e-9:
                continue
            if _line_of_sight(blocked, nodes[a, 0], nodes[a, 1], nodes[b, 0], nodes[b, 1]):
                ii.append(a)
                jj.append(b)
    return np.array(ii, dtype=np.int64), np.array(jj, dtype=np.int64)


def _corners(blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex corners of the blocked cells (x, y in cell units) nudged into the free cell facing them, and their kind.

    A grid vertex is a convex corner when exactly one of its four cells is blocked; a shortest path
    through the free cells bends only there. The kind is +1 when the blocked cell lies south-west
    or north-east of the vertex, -1 otherwise (see ``_visible_pairs``).
    """
    pad = np.pad(blocked, 1, constant_values=True)  # outside the grid counts as blocked
    q = (pad[:-1, :-1], pad[:-1, 1:], pad[1:, :-1], pad[1:, 1:])  # quadrants around vertex (i, j): SW SE NW NE
    out, kinds = [], []
    for k, (dx, dy) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1))):  # a free quadrant facing a blocked one
        i, j = np.nonzero(~q[k] & q[3 - k] & ~q[k ^ 1] & ~q[k ^ 2])
        out.append(np.column_stack((j + dx * CORNER_OFFSET, i + dy * CORNER_OFFSET)))
        kinds.append(np.full(len(i), dx * dy, dtype=np.int64))
    return np.concatenate(out), np.concatenate(kinds)


def grid_shortest_path(grid: OccupancyGrid, blocked: np.ndarray, start, goal) -> np.ndarray | None:
    """Shortest path (m, 2) from start to goal through the unblocked cells, None if none.

    A visibility graph of the start, the goal and the blocked region's convex corners, searched by
    Dijkstra: exact within the union of unblocked cells (up to CORNER_OFFSET). Above MAX_CORNERS
    corners, Lazy Theta* (any-angle A*) instead, which is not always the shortest.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    si, sj = grid.cell_of(start)
    gi, gj = grid.cell_of(goal)
    rows, cols = blocked.shape
    if not (0 <= si < rows and 0 <= sj < cols and 0 <= gi < rows and 0 <= gj < cols):
        return None
    blocked = blocked.copy()
    blocked[si, sj] = blocked[gi, gj] = False  # the start and the target are validated clear of obstacles
    x0, y0 = grid.origin
    ends = (np.array([start, goal], dtype=float) - (x0, y0)) / grid.resolution  # in cell units
    corners, kinds = _corners(blocked)
    if _line_of_sight(blocked, *ends[0], *ends[1]):
        nodes, route = ends, [0, 1]
    elif len(corners) <= MAX_CORNERS:
        nodes = np.vstack((ends, corners))
        i, j = _visible_pairs(blocked, nodes, np.concatenate(([0, 0], kinds)))
        w = np.hypot(*(nodes[i] - nodes[j]).T)
        graph = coo_matrix((w, (i, j)), shape=(len(nodes), len(nodes))).tocsr()
        dist, pred = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
        if not np.isfinite(dist[1]):
            return None
        route = [1]
        while route[-1] != 0:
            route.append(int(pred[route[-1]]))
        route = route[::-1]
    else:
        return _theta_star_path(blocked, si, sj, gi, gj, ends, grid)
    return nodes[route] * grid.resolution + np.array([x0, y0])


def _theta_star_path(blocked, si, sj, gi, gj, ends, grid) -> np.ndarray | None:
    """The Lazy Theta* path between two cells, its ends moved to the true start and goal."""
    cols = blocked.shape[1]
    parent = _theta_star(blocked, si, sj, gi, gj)
    ids = [gi * cols + gj]
    if parent[ids[0]] < 0:
        return None
    while ids[-1] != si * cols + sj:
        ids.append(int(parent[ids[-1]]))
    ids = np.array(ids[::-1])
    pts = np.vstack((ends[:1], np.column_stack(((ids % cols) + 0.5, (ids // cols) + 0.5))[1:-1], ends[1:]))
    return pts * grid.resolution + np.array(grid.origin)


def grid_reference(scenario, seed: int = 0) -> np.ndarray | None:
    """The reference path's corners (m, 2) on a scenario's grid, None when the target cannot be reached.

    A cell is free for the robot's centre when all of it is at least the robot's radius from every
    occupied square (other static obstacles: its centre at least radius + half its diagonal) and
    inside the bounds shrunk by the radius; the path runs through free cells only, so it is feasible.
    """
    from vulturenav import geometry as geo
    from vulturenav.world import World

    world = World(scenario, seed)
    grid, r = world.static.grid, world.radius
    blocked = grid.blocked_for(r)
    rows, cols = grid.shape
    xs = grid.origin[0] + (np.arange(cols) + 0.5) * grid.resolution
    ys = grid.origin[1] + (np.arange(rows) + 0.5) * grid.resolution
    bx0, by0, bx1, by1 = world.bounds
    h = grid.resolution / 2  # whole cells: the robot's centre may be anywhere in a free cell
    blocked |= ((xs - h < bx0 + r) | (xs + h > bx1 - r))[None, :] | ((ys - h < by0 + r) | (ys + h > by1 - r))[:, None]
    others = geo.Shapes.from_parts(world.static.circles, world.polygons)
    if len(others.circles) or others.n_polygons:
        free = np.flatnonzero(~blocked.ravel())
        for chunk in np.array_split(free, max(1, len(free) // 20000)):
            d = geo.distance_to_shapes(grid.cell_centres(chunk // cols, chunk % cols), others)
            blocked.flat[chunk[d < r + h * math.sqrt(2.0)]] = True
    return grid_shortest_path(grid, blocked, scenario.robot.start, scenario.target.position)


def grid_issues(scenario) -> list[tuple[tuple, str]]:
    """Whole-scenario problems of occupancy grids: at most one, and the start and target on it."""
    idx = [i for i, ob in enumerate(scenario.obstacles) if ob.type == "occupancy_grid"]
    out = [(("obstacles", i, "type"), f"a scenario holds at most one occupancy_grid (obstacles[{idx[0]}] is one)")
           for i in idx[1:]]
    x0, y0, x1, y1 = load_obstacle(scenario.obstacles[idx[0]]).extent
    for path, p, what in ((("robot", "start"), scenario.robot.start, "the start"),
                          (("target", "position"), scenario.target.position, "the target")):
        if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
            out.append((path, f"{what} ({p[0]:g}, {p[1]:g}) is off the grid of obstacles[{idx[0]}] "
                              f"(it covers [{x0:g}, {y0:g}, {x1:g}, {y1:g}])"))
    return out


def scenario_dict_from_map(path, start, goal, *, resolution=None, origin=None, unknown="occupied", **fields) -> dict:
    """Scenario data on a grid file: bounds = the grid, defaults elsewhere; mappings in ``fields`` are merged."""
    grid = load_grid(path, resolution, origin, unknown)
    entry = {"type": "occupancy_grid", "file": str(Path(path).resolve()), "unknown": unknown}
    if is_movingai(path):
        entry.update(resolution=grid.resolution, origin=list(grid.origin))
    data = {"name": _name_of(Path(path).stem), "description": f"occupancy grid {_name_of(Path(path).name)}",
            "world": {"bounds": list(grid.extent)}, "robot": {"start": list(start)},
            "target": {"position": list(goal)}, "obstacles": [entry]}
    for key, value in fields.items():
        data[key] = {**data[key], **value} if isinstance(value, dict) and isinstance(data.get(key), dict) else value
    return data


def _name_of(file_name: str) -> str:
    """A scenario name from a map's file name: what a name may hold (control characters escaped, at most
    200 characters, 'map' when blank), so no file name the user did not choose as a name is refused as one."""
    from vulturenav.scenario import MAX_NAME_CHARS

    text = safe_yaml.printable(file_name)
    return text[:MAX_NAME_CHARS] if text.strip() else "map"


def grid_png(grid: OccupancyGrid, grey: int = 140) -> bytes:
    """The grid as a PNG, top row first: occupied cells grey and opaque, free cells transparent."""
    import io

    from PIL import Image

    rgba = np.zeros(grid.shape + (4,), dtype=np.uint8)
    rgba[grid.occupied[::-1]] = (grey, grey, grey, 255)
    buf = io.BytesIO()
    Image.fromarray(rgba, "RGBA").save(buf, format="PNG", optimize=False)
    return buf.getvalue()

"""``clutter``: dense fields of small cylinders, blue-noise spaced and clumped by a cellular automaton.

Centres come from Poisson-disc sampling (Bridson's algorithm, ``scipy.stats.qmc.PoissonDisk``) with
the minimum centre distance ``2 cylinder_radius + gap x 2 robot_radius``, so no two cylinders leave a
gap narrower than ``gap`` robot diameters (and none leaves a narrower gap to the world's edge).
A cave-building cellular automaton on a coarse grid (cells of ``ca_cell`` m, initial fill
``ca_fill``, ``ca_steps`` rounds of "a cell is solid when >= 5 of its 9 cells are") then decides
where the field is dense: cylinders in solid cells are kept with probability ``density``, those in
open cells with ``open_density``. The result is clumps with pockets and clearings between them.
"""

from __future__ import annotations

import inspect
from typing import Annotated

import numpy as np
from pydantic import Field, model_validator

from vulturenav.generate.base import Fraction, NonNegative, Params, Positive, circle, sections


MAX_AREA = 150.0  # m²: about 6 s and 300 MB to validate one scene (its reference path)


class ClutterParams(Params):
    """Parameters of the ``clutter`` family."""

    width: Annotated[float, Field(ge=4)] = 10.0
    height: Annotated[float, Field(ge=3)] = 6.0
    cylinder_radius: Positive = 0.075
    gap: Annotated[float, Field(ge=1.0)] = 1.1  # narrowest gap between cylinders, in robot diameters
    density: Fraction = 0.7
    open_density: Fraction = 0.15
    ca_cell: Positive = 1.0
    ca_fill: Fraction = 0.55
    ca_steps: Annotated[int, Field(ge=0)] = 3
    clear: NonNegative = 0.8  # free margin around the robot's disc at the start and the goal (m)

    @model_validator(mode="after")
    def _area_limit(self):
        """At most MAX_AREA m² of clutter: the reference path's visibility graph grows with the square of it."""
        if self.width * self.height > MAX_AREA:
            raise ValueError(f"width x height: at most {MAX_AREA:g} m² of clutter (got {self.width * self.height:g})")
        return self


def _poisson(rng: np.random.Generator, size: float, radius: float) -> np.ndarray:
    """Poisson-disc points in [0, size]^2 at least ``radius`` apart (scipy's Bridson sampler)."""
    from scipy.stats import qmc

    key = "rng" if "rng" in inspect.signature(qmc.PoissonDisk).parameters else "seed"  # scipy >= 1.15 says rng
    engine = qmc.PoissonDisk(2, radius=radius / size, **{key: int(rng.integers(2**63))})
    return engine.fill_space() * size


def _cave(rng: np.random.Generator, shape: tuple[int, int], fill: float, steps: int) -> np.ndarray:
    """A boolean grid grown by the cave automaton: solid where >= 5 of the 3x3 neighbourhood is solid."""
    from scipy.ndimage import uniform_filter

    grid = rng.random(shape) < fill
    for _ in range(steps):
        grid = uniform_filter(grid.astype(float), size=3, mode="constant", cval=1.0) * 9 >= 4.5
    return grid


def build(rng: np.random.Generator, p: ClutterParams) -> dict:
    """One clutter scene as scenario data (without name, description and tags)."""
    w, h, rc = p.width, p.height, p.cylinder_radius
    spacing = 2 * rc + p.gap * 2 * p.robot_radius  # centre distance that leaves the promised gap
    edge = rc + p.gap * 2 * p.robot_radius  # the same gap between a cylinder and the world's edge
    margin = 1.0
    start = (margin, rng.uniform(1.5, h - 1.5))
    goal = (w - margin, rng.uniform(1.5, h - 1.5))
    pts = _poisson(rng, max(w, h), spacing)
    inside = (pts[:, 0] >= edge) & (pts[:, 0] <= w - edge) & (pts[:, 1] >= edge) & (pts[:, 1] <= h - edge)
    pts = pts[inside]
    for q in (start, goal):  # a clear disc around the start and the goal
        pts = pts[np.hypot(*(pts - q).T) > rc + p.robot_radius + p.clear]
    cells = (max(1, int(np.ceil(h / p.ca_cell))), max(1, int(np.ceil(w / p.ca_cell))))
    solid = _cave(rng, cells, p.ca_fill, p.ca_steps)
    row = np.minimum((pts[:, 1] / p.ca_cell).astype(int), cells[0] - 1)
    col = np.minimum((pts[:, 0] / p.ca_cell).astype(int), cells[1] - 1)
    keep_p = np.where(solid[row, col], p.density, p.open_density)
    pts = pts[rng.random(len(pts)) < keep_p]
    data = sections(p, (0.0, 0.0, w, h), start, goal)
    data["obstacles"] = [circle(x, y, rc) for x, y in pts]
    return data

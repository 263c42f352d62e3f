"""What every generated family shares: the robot and sensor parameters, rounding, and scenario sections."""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]
Fraction = Annotated[float, Field(ge=0, le=1)]  # a share, from 0 to 1
DECIMALS = 4  # coordinates are written to 0.1 mm, so a file is exactly what was validated
MAX_SCENES = 1000  # scenes of one generate call
# Bounds that keep one scene's generation time and size proportionate (docs/generate.md, "Limits"):
# (lowest, highest) for every family parameter of that name; a range parameter is checked end by end.
LIMITS = {
    "width": (None, 30.0), "height": (None, 30.0), "lateral": (None, 50.0), "length_range": (None, 100.0),
    "depth_range": (None, 10.0), "width_range": (None, 50.0), "approach_range": (None, 50.0),
    "beyond_range": (None, 50.0), "lane": (None, 50.0), "sensor_range": (None, 50.0), "beams": (None, 10_000),
    "min_steps": (None, 1_000_000), "steps_factor": (None, 100.0), "ca_steps": (None, 50),
    "count_range": (None, 500), "waypoint_range": (None, 1000), "speed": (None, 100.0),
    "robot_radius": (0.02, 10.0), "cylinder_radius": (0.01, 10.0), "ca_cell": (0.1, None),
    "thickness": (0.01, None), "start_offset_range": (None, 50.0), "goal_offset_range": (None, 50.0),
    "turn_range": (None, 180.0), "cylinders_range": (None, 200), "cell_sizes": (0.5, 30.0), "dt": (0.001, 10.0), "margin": (None, 50.0),
    # 1e308 here was an IndexError, OverflowError or ZeroDivisionError traceback while drawing (probe9):
    "gap": (None, 50.0), "jitter": (None, 1000.0), "tolerance": (None, 10.0), "radius_range": (None, 10.0), "speed_range": (0.01, 100.0),
}


class Params(BaseModel):
    """Robot, sensor and step budget of every family (the set-up of issue 12)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)  # inf or NaN: a draw fails or hangs

    robot_radius: Positive = 0.2
    speed: Positive = 0.5
    dt: Positive = 0.1
    sensor_range: Positive = 5.0
    beams: Annotated[int, Field(ge=1)] = 720
    fov_deg: Annotated[float, Field(gt=0, le=360)] = 360.0  # the lidar's field of view, centred on the heading
    noise_std: NonNegative = 0.0
    tolerance: Positive = 0.25  # target reached within this distance of the robot's centre
    steps_factor: Annotated[float, Field(ge=1)] = 8.0  # max_steps = steps_factor x reference length / (speed dt)
    min_steps: Annotated[int, Field(ge=1)] = 1000

    @model_validator(mode="before")
    @classmethod
    def _no_booleans_for_numbers(cls, data):
        """A boolean where a number belongs is refused (pydantic reads ``beams: true`` as 1 beam)."""
        if isinstance(data, dict):
            for name, value in data.items():
                field = cls.model_fields.get(name)
                if field is None or field.annotation is bool:
                    continue
                if isinstance(value, bool) or (isinstance(value, (list, tuple)) and any(isinstance(v, bool) for v in value)):
                    raise ValueError(f"{name}: must be a number, not a boolean (got {value!r})")
        return data

    @model_validator(mode="after")
    def _within_limits(self):
        """Every parameter named in LIMITS within its bounds (a range or tuple: each of its values)."""
        for name, (lo, hi) in LIMITS.items():
            value = getattr(self, name, None)
            for v in (value if isinstance(value, tuple) else (value,)):
                if v is None or isinstance(v, bool):
                    continue
                if (lo is not None and v < lo) or (hi is not None and v > hi):
                    bound = f">= {lo:g}" if lo is not None and v < lo else f"<= {hi:g}"
                    raise ValueError(f"{name}: must be {bound} (got {value!r})")
        return self


def rnd(x: float) -> float:
    """A coordinate rounded to DECIMALS places, as a plain float."""
    return round(float(x), DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0


def pt(x: float, y: float) -> list[float]:
    """A point as a rounded [x, y] list."""
    return [rnd(x), rnd(y)]


def box(xmin: float, ymin: float, xmax: float, ymax: float) -> list[float]:
    """World bounds as a rounded list."""
    return [rnd(xmin), rnd(ymin), rnd(xmax), rnd(ymax)]


def steps_for(p: Params, length: float) -> int:
    """The step budget for a route of ``length`` metres."""
    return max(p.min_steps, math.ceil(p.steps_factor * length / (p.speed * p.dt)))


def sections(p: Params, bounds, start, goal, length: float | None = None) -> dict:
    """The world, robot, sensor and target sections of a scenario (heading None = face the target)."""
    length = math.dist(start, goal) if length is None else length
    return {
        "world": {"bounds": box(*bounds), "dt": p.dt, "max_steps": steps_for(p, length)},
        "robot": {"start": pt(*start), "radius": p.robot_radius, "speed": p.speed},
        "sensor": {"range": p.sensor_range, "fov_deg": p.fov_deg, "beams": p.beams, "noise_std": p.noise_std},
        "target": {"position": pt(*goal), "tolerance": p.tolerance},
    }


def circle(x: float, y: float, r: float, motion: dict | None = None) -> dict:
    """A circle obstacle entry."""
    out = {"type": "circle", "center": pt(x, y), "radius": rnd(r)}
    if motion is not None:
        out["motion"] = motion
    return out


def wall(a, b, thickness: float) -> dict:
    """A wall obstacle entry from ``a`` to ``b``."""
    return {"type": "wall", "from": pt(*a), "to": pt(*b), "thickness": rnd(thickness)}


class Rejected(Exception):
    """A draw that misses its family's own constraints: the generator moves on to the next sub-seed."""


Range = tuple[float, float]


def check_range(v: Range) -> Range:
    """A (lo, hi) pair with 0 <= lo <= hi."""
    lo, hi = v
    if not 0 <= lo <= hi:
        raise ValueError(f"must be [lo, hi] with 0 <= lo <= hi (got [{lo}, {hi}])")
    return v


def uniform_int(rng: np.random.Generator, pair) -> int:
    """An integer uniform in [lo, hi] (both included)."""
    return int(rng.integers(int(pair[0]), int(pair[1]) + 1))

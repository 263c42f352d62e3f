"""Scenario files: the schema (pydantic v2), loading from YAML/JSON, and the built-in scenarios.

A Scenario is pure, frozen data. ``World.build(scenario, seed)`` (world.py) turns it into
moving things; random parts (``random_circles``, ``random_walk``) are drawn from the seed there.

CONTRACT (other modules rely on these names; see docs/scenarios.md):
  Scenario.name, .description, .tags, .world, .robot, .sensor, .target, .obstacles
  WorldSpec.bounds (xmin, ymin, xmax, ymax), .dt, .max_steps
  RobotSpec.start (x, y), .heading (rad | None = face the target), .radius, .speed, .max_turn_rate (rad/s | None)
  SensorConfig.range, .fov_deg, .beams, .noise_std
  TargetSpec.position, .tolerance, .motion
  obstacles: list of CircleObstacle | PolygonObstacle | WallObstacle | RandomCircles | OccupancyGridObstacle (``type``)
  motions (field ``type``): StaticMotion | LinearMotion | WaypointsMotion | CircleMotion | RandomWalkMotion
  load_scenario(path_or_name) -> Scenario, raising ScenarioError (one line: file, field path, problem)
  builtin_scenarios() -> list[(name, description)]
  also: scenario_from_dict, dump_scenario / scenario_to_dict (round trip, ``from``/``to`` on walls),
  Scenario.static_obstacles / .moving_obstacles / .random_obstacles, obstacle_moves(entry),
  initial_position(position, motion), scenario_issues(scenario), builtin_names(),
  scenario_from_map(path, start, goal, **fields) (a Scenario on a map_server YAML or MovingAI .map)
  random_circles_room(entry, scenario), random_circles_keep_out(scenario)
  limits: MAX_FILE_BYTES, MAX_BEAMS, MAX_STEPS, ... (below; YAML's own in safe_yaml.py)

Validation happens in the models themselves (field constraints, then whole-scenario checks in
``Scenario``'s after-validator), so ``Scenario.model_validate(d)`` checks as much as a file load;
``load_scenario`` only adds the file handling and turns pydantic's errors into one line.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import re
import typing
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import yaml
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, field_validator, model_validator

from vulturenav import safe_yaml
from vulturenav.safe_yaml import short_repr

def _not_a_boolean(value: Any) -> Any:
    """Refuse a boolean where a number belongs (pydantic would read true as 1, and YAML reads yes/on as true)."""
    numpy_bool = type(value).__module__ == "numpy" and type(value).__name__ in ("bool", "bool_")  # np.bool_(True) was 1
    if isinstance(value, bool) or numpy_bool:
        raise ValueError(f"must be a number, not the boolean {str(value).lower()} (YAML reads yes, no, on, off as booleans)")
    return value


NotBool = BeforeValidator(_not_a_boolean)


def _not_a_set(value: Any) -> Any:
    """Refuse a set where a sequence belongs (pydantic would take it in hash order: {18, 17} became (17, 18))."""
    if isinstance(value, (set, frozenset)):
        raise ValueError("must be a list, not a set (a set does not keep its order)")
    return value


Ordered = BeforeValidator(_not_a_set)
MAX_MAGNITUDE = 1e9  # every number of a scenario: |x| <= 1e9 (docs/scenarios.md, "Limits")
Number = Annotated[float, NotBool, Field(ge=-MAX_MAGNITUDE, le=MAX_MAGNITUDE)]
Point = Annotated[tuple[Number, Number], Ordered]
PositiveFloat = Annotated[float, NotBool, Field(gt=0, le=MAX_MAGNITUDE)]
NonNegativeFloat = Annotated[float, NotBool, Field(ge=0, le=MAX_MAGNITUDE)]
Box = Annotated[tuple[Number, Number, Number, Number], Ordered]
Pair = Annotated[tuple[Number, Number], Ordered]  # a (lo, hi) range
#: A scenario tag (a family, a folder): letters, digits, '_', '.', '-', at most 40 characters; at most 16 tags.
Tag = Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,39}$")]

_SUFFIXES = (".yaml", ".yml", ".json")

# ---------------------------------------------------------------------------------------- limits
# Upper limits on what one file may ask for, generous for real use (docs/scenarios.md, "Limits",
# says why each is where it is). Beyond them a file is refused in one line instead of running for
# minutes or exhausting memory. The YAML limits (nesting, values, aliases, integer digits) are in safe_yaml.py.
MAX_FILE_BYTES = 1_000_000
MAX_NAME_CHARS = 200
MAX_DESCRIPTION_CHARS = 10_000
MAX_STEPS = 1_000_000
MAX_BEAMS = 10_000
MAX_OBSTACLES = 10_000  # entries of ``obstacles``
MAX_POLYGON_POINTS = 10_000  # vertices of one polygon
MAX_EDGES = 100_000  # polygon edges (4 per wall) of the whole scenario
MAX_WAYPOINTS = 10_000  # points of one waypoints motion
MAX_RANDOM_CIRCLES = 10_000  # discs of all random_circles entries together
# an episode records every moving obstacle's position every step (16 bytes each, twice while it is assembled):
# 10,000 moving discs for 1,000,000 steps asked for 160 GB; at the limit the record is 320 MB
MAX_MOVER_STEPS = 20_000_000
# the shortest control period (s): a time span of up to MAX_MAGNITUDE s is then at most 1e18 steps, an int64
# (planners count their windows in steps; a dt of 1e-300 s made those counts overflow: OverflowError)
MIN_DT = 1e-9
_VALUE_LIMITS = {MAX_STEPS, MAX_BEAMS, MAX_RANDOM_CIRCLES, MAX_MAGNITUDE}
_LOWER_LIMITS = {MIN_DT}
_LENGTH_LIMITS = {MAX_NAME_CHARS, MAX_DESCRIPTION_CHARS, MAX_OBSTACLES, MAX_POLYGON_POINTS, MAX_WAYPOINTS}
RANDOM_CIRCLE_GAP = 1.0  # m: a random disc keeps this much more than the robot's radius + tolerance from start and target


# ---------------------------------------------------------------------------------------- errors
class ScenarioError(ValueError):
    """A user's mistake in a scenario: ``str()`` is one line ``<file>: <field.path>: <problem>``."""

    def __init__(self, file: str, path: str, problem: str):
        self.file, self.path = str(file), path
        self.problem = " ".join(str(problem).split())  # always one line
        super().__init__(": ".join(part for part in (self.file, self.path, self.problem) if part))


class _FieldError(ValueError):
    """Raised inside validators to name a sub-path (relative to the model being validated)."""

    def __init__(self, path: tuple, problem: str):
        self.path, self.problem = tuple(path), problem
        super().__init__(problem)


def _check_pair(pair: tuple[float, float], low_strict: bool) -> tuple[float, float]:
    """A (lo, hi) range: lo > 0 (or lo >= 0) and lo <= hi."""
    lo, hi = pair
    if (lo <= 0) if low_strict else (lo < 0):
        raise ValueError(f"lo must be {'>' if low_strict else '>='} 0 (got [{lo}, {hi}])")
    if lo > hi:
        raise ValueError(f"must be (lo, hi) with lo <= hi (got [{lo}, {hi}])")
    return pair


def _check_box(box: Box) -> Box:
    """A [xmin, ymin, xmax, ymax] box with xmin < xmax and ymin < ymax."""
    xmin, ymin, xmax, ymax = box
    if xmin >= xmax:
        raise ValueError(f"must be (xmin, ymin, xmax, ymax) with xmin < xmax (got xmin={xmin}, xmax={xmax})")
    if ymin >= ymax:
        raise ValueError(f"must be (xmin, ymin, xmax, ymax) with ymin < ymax (got ymin={ymin}, ymax={ymax})")
    return box


# ---------------------------------------------------------------------------------------- motions
class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, allow_inf_nan=False)


class StaticMotion(_Model):
    """Does not move (the default)."""

    type: Literal["static"] = "static"


class LinearMotion(_Model):
    """Constant velocity (m/s); reflects at the world bounds when ``bounce``."""

    type: Literal["linear"]
    velocity: Point
    bounce: bool = True


class WaypointsMotion(_Model):
    """Moves along ``points`` at ``speed``; back to the first point when ``loop``, else stops at the last."""

    type: Literal["waypoints"]
    points: Annotated[list[Point], Field(min_length=1, max_length=MAX_WAYPOINTS), Ordered]
    speed: PositiveFloat
    loop: bool = True


class CircleMotion(_Model):
    """Moves on a circle around ``center`` at ``angular_speed`` (rad/s), starting at ``phase`` (rad)."""

    type: Literal["circle"]
    center: Point
    radius: PositiveFloat
    angular_speed: Number
    phase: Number | None = None  # None = the angle of the object's initial position about center


class RandomWalkMotion(_Model):
    """Constant speed, heading perturbed by N(0, turn_std) rad each step; reflects at bounds."""

    type: Literal["random_walk"]
    speed: NonNegativeFloat
    turn_std: NonNegativeFloat = 0.3


Motion = Annotated[
    Union[StaticMotion, LinearMotion, WaypointsMotion, CircleMotion, RandomWalkMotion],
    Field(discriminator="type"),
]


def initial_position(position: Point, motion: Any) -> Point:
    """Where an object that is declared at ``position`` with ``motion`` is at t = 0."""
    if motion.type == "circle" and motion.phase is not None:
        cx, cy = motion.center
        return (cx + motion.radius * math.cos(motion.phase), cy + motion.radius * math.sin(motion.phase))
    return tuple(position)


def _check_on_circle(position: Point, motion: Any, what: str) -> None:
    """A circle motion without a phase starts at ``position``: it must lie on the motion's circle."""
    if motion.type != "circle" or motion.phase is not None:
        return
    d = math.dist(position, motion.center)
    if abs(d - motion.radius) > 1e-3 * max(1.0, motion.radius):
        raise _FieldError(
            ("motion", "radius"),
            f"the {what} starts {d:.4g} from motion.center but motion.radius is {motion.radius}: "
            "put it on the circle or set motion.phase",
        )


# ---------------------------------------------------------------------------------------- obstacles
class CircleObstacle(_Model):
    """A disc, optionally moving."""

    type: Literal["circle"]
    center: Point
    radius: PositiveFloat
    motion: Motion = StaticMotion()

    @model_validator(mode="after")
    def _starts_on_its_circle(self):
        _check_on_circle(self.center, self.motion, "obstacle")
        return self


class PolygonObstacle(_Model):
    """A static simple polygon (convex or not), vertices in order."""

    type: Literal["polygon"]
    points: Annotated[list[Point], Field(min_length=3, max_length=MAX_POLYGON_POINTS), Ordered]

    @field_validator("points")
    @classmethod
    def _simple(cls, points):
        problem = polygon_problem(points)
        if problem:
            raise ValueError(problem)
        return points


class WallObstacle(_Model):
    """A static straight wall from ``from`` to ``to`` with a thickness (a rectangle; 0 = a segment)."""

    type: Literal["wall"]
    start: Point = Field(alias="from")
    end: Point = Field(alias="to")
    thickness: NonNegativeFloat = 0.2

    @model_validator(mode="after")
    def _has_length(self):
        if math.dist(self.start, self.end) <= 0:
            raise _FieldError(("to",), f"the wall has zero length (from = to = {list(self.start)})")
        return self


class RandomCircles(_Model):
    """``count`` discs with radii drawn in ``radius`` inside ``region``, moving at a speed drawn in ``speed``."""

    type: Literal["random_circles"]
    count: Annotated[int, NotBool, Field(ge=0, le=MAX_RANDOM_CIRCLES)]
    radius: Pair
    region: Box
    speed: Pair = (0.0, 0.0)

    @field_validator("radius")
    @classmethod
    def _radius_range(cls, v):
        return _check_pair(v, low_strict=True)

    @field_validator("speed")
    @classmethod
    def _speed_range(cls, v):
        return _check_pair(v, low_strict=False)

    @field_validator("region")
    @classmethod
    def _region_box(cls, v):
        return _check_box(v)


class OccupancyGridObstacle(_Model):
    """Static occupied cells (squares) of a ROS map_server YAML (+ PGM/PNG) or a MovingAI .map (gridmap.py)."""

    type: Literal["occupancy_grid"]
    file: str  # relative to the scenario file
    resolution: PositiveFloat | None = None  # .map only: the cell size (default 1 m)
    origin: Point | None = None  # .map only: the lower-left corner of the grid (default (0, 0))
    unknown: Literal["occupied", "free"] = "occupied"  # how cells of unknown occupancy count

    @model_validator(mode="after")
    def _readable(self):
        from vulturenav import gridmap

        for key in ("resolution", "origin"):
            if getattr(self, key) is not None and not gridmap.is_movingai(self.file):
                raise _FieldError((key,), "only for a MovingAI .map file (a map_server YAML gives its own)")
        try:
            gridmap.load_obstacle(self)
        except gridmap.GridFileError as e:
            raise _FieldError(("file",), str(e)) from None
        return self


Obstacle = Annotated[
    Union[CircleObstacle, PolygonObstacle, WallObstacle, RandomCircles, OccupancyGridObstacle],
    Field(discriminator="type"),
]


def obstacle_moves(obstacle: Any) -> bool:
    """Whether an obstacle entry moves (a random_circles entry moves when its top speed is > 0)."""
    if obstacle.type == "circle":
        return obstacle.motion.type != "static"
    if obstacle.type == "random_circles":
        return obstacle.speed[1] > 0
    return False


def polygon_problem(points) -> str | None:
    """Why ``points`` is not a simple polygon with an area (None when it is one)."""
    import numpy as np

    from vulturenav import geometry as geo

    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) < 3:
        return f"a polygon needs at least 3 points (got {len(p)})"
    if len(np.unique(p, axis=0)) < len(p):
        return "the polygon repeats a vertex"
    if geo.polygon_is_simple(p):
        return None
    crossing = geo.self_crossing(p)
    if crossing is not None:
        return f"the polygon crosses itself (edge {crossing[0]} meets edge {crossing[1]})"
    return "the polygon has zero area (its points are collinear)"


# ---------------------------------------------------------------------------------------- sections
class WorldSpec(_Model):
    """The world's extent, time step and step budget."""

    bounds: Box
    dt: Annotated[float, NotBool, Field(ge=MIN_DT, le=MAX_MAGNITUDE)] = 1.0
    max_steps: Annotated[int, NotBool, Field(ge=1, le=MAX_STEPS)] = 2000

    @field_validator("bounds")
    @classmethod
    def _bounds_box(cls, v):
        return _check_box(v)


class RobotSpec(_Model):
    """The robot's disc and kinematics."""

    start: Point
    heading: Number | None = None
    radius: PositiveFloat = 0.5
    speed: PositiveFloat = 1.0
    max_turn_rate: PositiveFloat | None = None


class SensorConfig(_Model):
    """The 2-D lidar."""

    range: PositiveFloat = 5.0
    fov_deg: Annotated[float, NotBool, Field(gt=0, le=360)] = 360.0
    beams: Annotated[int, NotBool, Field(ge=1, le=MAX_BEAMS)] = 180
    noise_std: NonNegativeFloat = 0.0


class TargetSpec(_Model):
    """The target point, its tolerance and its motion."""

    position: Point
    tolerance: PositiveFloat = 0.5
    motion: Motion = StaticMotion()

    @model_validator(mode="after")
    def _starts_on_its_circle(self):
        _check_on_circle(self.position, self.motion, "target")
        return self


# ---------------------------------------------------------------------------------------- scenario
class Scenario(_Model):
    """A whole scenario file."""

    name: Annotated[str, Field(max_length=MAX_NAME_CHARS)]
    description: Annotated[str, Field(max_length=MAX_DESCRIPTION_CHARS)] = ""
    tags: Annotated[tuple[Tag, ...], Field(max_length=16)] = ()  # labels for grouping in reports
    world: WorldSpec
    robot: RobotSpec
    sensor: SensorConfig = SensorConfig()
    target: TargetSpec
    obstacles: Annotated[list[Obstacle], Field(max_length=MAX_OBSTACLES)] = []

    @field_validator("name")
    @classmethod
    def _printable_name(cls, v):
        if not v.strip():
            raise ValueError("must not be empty or blank (it names output files, tables and figures)")
        return printable(v, "")

    @field_validator("description")
    @classmethod
    def _printable_description(cls, v):
        return printable(v, "\n\t")

    @model_validator(mode="after")
    def _consistent(self):
        issues = scenario_issues(self)
        if issues:
            path, problem = issues[0]
            more = f" (and {len(issues) - 1} more)" if len(issues) > 1 else ""
            raise _FieldError(path, problem + more)
        return self

    @property
    def is_static(self) -> bool:
        """True when neither the obstacles nor the target move."""
        return not any(obstacle_moves(o) for o in self.obstacles) and self.target.motion.type == "static"

    @property
    def static_obstacles(self) -> list:
        """The obstacles that never move: polygons, walls and circles with a static motion."""
        return [o for o in self.obstacles if o.type != "random_circles" and not obstacle_moves(o)]

    @property
    def moving_obstacles(self) -> list:
        """The circles with a (non-static) motion; random_circles entries are not included."""
        return [o for o in self.obstacles if o.type == "circle" and obstacle_moves(o)]

    @property
    def random_obstacles(self) -> list:
        """The random_circles entries (drawn by the world from the episode seed)."""
        return [o for o in self.obstacles if o.type == "random_circles"]


def printable(text: str, allowed: str) -> str:
    """``text`` unless it holds a control, line-separator or invisible format character (other than ``allowed``).

    A name or description is printed on terminals and put into HTML and file names: an escape
    sequence (ESC), a carriage return or a right-to-left override there would rewrite what is shown.
    """
    for i, c in enumerate(text):
        if c not in allowed and safe_yaml.unsafe_to_print(c):
            raise ValueError(f"must not contain control or invisible format characters (got {c!r} at character {i + 1})")
    return text


# ---------------------------------------------------------------------------------------- whole-scenario checks
def _fmt(p) -> str:
    """A point as ``(x, y)``."""
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


def _disc_in_box(p: Point, r: float, box: Box) -> str | None:
    """Why a disc at ``p`` of radius ``r`` is not inside ``box`` (None when it is)."""
    xmin, ymin, xmax, ymax = box
    x, y = p
    if not (xmin <= x <= xmax and ymin <= y <= ymax):
        return f"{_fmt(p)} is outside world.bounds {list(box)}"
    if x - r < xmin or x + r > xmax or y - r < ymin or y + r > ymax:
        return f"the robot's disc (radius {r:g}) at {_fmt(p)} crosses world.bounds {list(box)}"
    return None


def _box_near(p: Point, r: float, obstacle: Any) -> bool:
    """Whether ``p`` is within ``r`` of the obstacle's bounding box at t = 0 (a cheap test before the exact one)."""
    if obstacle.type == "circle":
        (cx, cy), pad = initial_position(obstacle.center, obstacle.motion), obstacle.radius
        xmin, xmax, ymin, ymax = cx, cx, cy, cy
    elif obstacle.type in ("polygon", "wall"):
        points = obstacle.points if obstacle.type == "polygon" else (obstacle.start, obstacle.end)
        pad = 0.0 if obstacle.type == "polygon" else obstacle.thickness / 2
        xs, ys = [q[0] for q in points], [q[1] for q in points]
        xmin, xmax, ymin, ymax = min(xs), max(xs), min(ys), max(ys)
    else:
        return True  # no cheap test for this kind: the exact one decides
    pad += r + 1e-9 * (1 + abs(p[0]) + abs(p[1]))
    return xmin - pad <= p[0] <= xmax + pad and ymin - pad <= p[1] <= ymax + pad


def _clearances(points: list[Point], r: float, scenario: Scenario) -> list[dict[int, float]]:
    """For each point: {obstacle index: distance to its surface at t = 0 (negative inside)} of the obstacles
    within ``r`` of it; random_circles entries are drawn later and not included.

    One vectorised distance query for all polygons and walls near either point (a bounding-box test
    first), so 10,000 walls around the start cost milliseconds, not seconds.
    """
    import numpy as np

    from vulturenav import geometry as geo

    found: list[dict[int, float]] = [{} for _ in points]
    polygons, walls = [], []  # the polygons and walls near a point, as (obstacle index, entry)
    for i, ob in enumerate(scenario.obstacles):
        if ob.type == "random_circles" or not any(_box_near(p, r, ob) for p in points):
            continue
        if ob.type in ("polygon", "wall"):
            (polygons if ob.type == "polygon" else walls).append((i, ob))
        else:
            for k, p in enumerate(points):
                if ob.type == "circle":
                    found[k][i] = math.dist(p, initial_position(ob.center, ob.motion)) - ob.radius
                else:  # occupancy_grid: the nearest occupied square (gridmap.py)
                    from vulturenav.gridmap import load_obstacle

                    found[k][i] = float(load_obstacle(ob).signed_distance([p])[0])
    owners = [i for i, _ in polygons + walls]
    outlines = [ob.points for _, ob in polygons]
    if walls:
        outlines += list(geo.wall_polygons([ob.start for _, ob in walls], [ob.end for _, ob in walls],
                                           [ob.thickness for _, ob in walls]))
    if outlines:
        shapes = geo.Shapes.from_parts([], outlines)
        starts = np.flatnonzero(np.r_[True, shapes.owner[1:] != shapes.owner[:-1]])
        xy = np.asarray(points, dtype=float).reshape(-1, 2)
        dist = np.minimum.reduceat(geo.point_segment_distance(xy, shapes.segments), starts, axis=1)  # per outline
        inside = geo.points_in_polygons(xy, shapes.segments, shapes.owner, shapes.n_polygons)
        signed = np.where(inside, -dist, dist)
        for k in range(len(points)):
            found[k].update((owners[j], float(signed[k, j])) for j in np.flatnonzero(signed[k] <= r))
    return [{i: c for i, c in sorted(f.items()) if c <= r} for f in found]


def _disc_issues(p: Point, r: float, scenario: Scenario, what: str, touching: dict[int, float]) -> list[str]:
    """Problems of a robot disc at ``p``: crossing the bounds, overlapping an obstacle at t = 0 (``touching``)."""
    out = []
    bad = _disc_in_box(p, r, scenario.world.bounds)
    if bad:
        out.append(bad)
    for i, c in touching.items():
        where = "inside" if c < 0 else f"{c:.3g} from"
        out.append(
            f"{what} {_fmt(p)} is {where} obstacles[{i}] ({scenario.obstacles[i].type}): "
            f"the robot's disc (radius {r:g}) would overlap it at t=0"
        )
    return out


def _target_path_issues(scenario: Scenario) -> list[tuple[tuple, str]]:
    """A moving target's waypoints or circle must stay where the robot can go (inside the bounds)."""
    m, r, box = scenario.target.motion, scenario.robot.radius, scenario.world.bounds
    out = []
    if m.type == "waypoints":
        for i, q in enumerate(m.points):
            bad = _disc_in_box(q, r, box)
            if bad:
                out.append((("target", "motion", "points", i), bad + "; the robot could not reach the target there"))
    if m.type == "circle":
        (cx, cy), rr = m.center, m.radius + r
        if not _box_inside((cx - rr, cy - rr, cx + rr, cy + rr), box):
            out.append((("target", "motion", "radius"), "the target's circle (widened by the robot's radius) leaves world.bounds"))
    return out


def _box_inside(inner: Box, outer: Box) -> bool:
    """Whether box ``inner`` lies within box ``outer``."""
    return outer[0] <= inner[0] and outer[1] <= inner[1] and inner[2] <= outer[2] and inner[3] <= outer[3]


def scenario_issues(scenario: Scenario) -> list[tuple[tuple, str]]:
    """All whole-scenario problems as (field path, problem): start, target, regions against the world."""
    issues: list[tuple[tuple, str]] = []
    r, bounds = scenario.robot.radius, scenario.world.bounds
    target0 = initial_position(scenario.target.position, scenario.target.motion)
    at_start, at_target = _clearances([scenario.robot.start, target0], r, scenario)
    issues += [(("robot", "start"), s) for s in _disc_issues(scenario.robot.start, r, scenario, "the start", at_start)]
    issues += [(("target", "position"), s) for s in _disc_issues(target0, r, scenario, "the target", at_target)]
    issues += _target_path_issues(scenario)
    issues += _size_issues(scenario)
    if any(ob.type == "occupancy_grid" for ob in scenario.obstacles):
        from vulturenav.gridmap import grid_issues

        issues += grid_issues(scenario)
    for i, ob in enumerate(scenario.obstacles):
        if ob.type != "random_circles":
            continue
        if not _box_inside(ob.region, bounds):
            issues.append((("obstacles", i, "region"), f"{list(ob.region)} is not inside world.bounds {list(bounds)}"))
        elif ob.count and random_circles_room(ob, scenario).is_empty:
            issues.append((("obstacles", i, "region"), (
                f"no room for a disc of radius {ob.radius[0]:g} in {list(ob.region)}: every centre there is within "
                f"{ob.radius[0] + random_circles_keep_out(scenario):g} of the start or the target "
                "(radius + robot.radius + 1 m + target.tolerance)"
            )))
    return issues


def _size_issues(scenario: Scenario) -> list[tuple[tuple, str]]:
    """Limits on the whole scenario: random discs and polygon edges in all (docs/scenarios.md, "Limits")."""
    discs = sum(ob.count for ob in scenario.obstacles if ob.type == "random_circles")
    edges = sum(len(ob.points) if ob.type == "polygon" else 4 for ob in scenario.obstacles if ob.type in ("polygon", "wall"))
    out = []
    if discs > MAX_RANDOM_CIRCLES:
        out.append((("obstacles",), f"the random_circles entries ask for {discs:,} discs in all; the limit is {MAX_RANDOM_CIRCLES:,}"))
    if edges > MAX_EDGES:
        out.append((("obstacles",), f"the polygons and walls have {edges:,} edges in all; the limit is {MAX_EDGES:,}"))
    problem = mover_steps_problem(scenario, scenario.world.max_steps)
    if problem:
        out.append((("world", "max_steps"), problem))
    return out


def moving_count(scenario: Scenario) -> int:
    """How many moving obstacles an episode of ``scenario`` may record: moving circles, and the discs of every
    random_circles entry whose speeds are not all 0."""
    return len(scenario.moving_obstacles) + sum(ob.count for ob in scenario.random_obstacles if ob.speed[1] > 0)


def mover_steps_problem(scenario: Scenario, steps: int) -> str | None:
    """Why ``steps`` steps of ``scenario`` would record too many obstacle positions (None when they would not)."""
    movers = moving_count(scenario)
    if movers * steps <= MAX_MOVER_STEPS:
        return None
    return (f"{steps:,} steps x {movers:,} moving obstacles is {movers * steps:,} recorded positions; at most "
            f"{MAX_MOVER_STEPS:,} (an episode records each one every step); see Limits in docs/scenarios.md")


def random_circles_keep_out(scenario: Scenario) -> float:
    """How much farther than its own radius a random disc's centre stays from the start and the target."""
    return scenario.robot.radius + RANDOM_CIRCLE_GAP + scenario.target.tolerance


def random_circles_room(entry: RandomCircles, scenario: Scenario, radius: float | None = None):
    """Where a random disc of ``radius`` (default: the entry's smallest) may have its centre (a shapely geometry).

    The region minus the discs around the start and the target's initial position that the world keeps
    clear. The discs are polygons drawn *around* the true circles (edges tangent to them, plus a margin),
    so every point of the result is strictly farther than required: a subset of the true room.
    """
    import shapely

    keep = (entry.radius[0] if radius is None else radius) + random_circles_keep_out(scenario)
    quad_segs = 16
    outer = keep / math.cos(math.pi / (4 * quad_segs)) * (1 + 1e-9) + 1e-9  # circumscribes the circle of radius keep
    target0 = initial_position(scenario.target.position, scenario.target.motion)
    keep_out = shapely.buffer(shapely.points([scenario.robot.start, target0]), outer, quad_segs=quad_segs)
    return shapely.box(*entry.region).difference(shapely.union_all(keep_out))


# ---------------------------------------------------------------------------------------- pydantic errors → one line
def _loc_to_path(loc: tuple, data: Any) -> str:
    """Turn pydantic's loc into ``obstacles[2].radius``, dropping the union tags it inserts."""
    parts, node = [], data
    for el in loc:
        if isinstance(el, int):
            parts.append(f"[{el}]")
            node = node[el] if isinstance(node, list) and -len(node) <= el < len(node) else None
            continue
        if isinstance(node, dict) and el not in node and node.get("type") == el:
            continue  # the discriminator tag of a union member, not a key of the input
        parts.append(("." if parts else "") + (str(el) if len(str(el)) <= 40 else short_repr(el)))
        node = node.get(el) if isinstance(node, dict) else None
    return "".join(parts)


def _model_classes(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic model classes mentioned in a field annotation (through Optional, list, Annotated, Union)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in _model_classes(arg)]


def _model_at(loc: tuple) -> type[BaseModel] | None:
    """The model class whose input holds the last key of ``loc`` (for did-you-mean on unknown keys)."""
    cls: Any = Scenario
    for el in loc[:-1]:
        if isinstance(el, int) or cls is None:
            continue
        if isinstance(cls, dict):  # a union: the next key is its tag
            cls = cls.get(el)
            continue
        field = next((f for n, f in cls.model_fields.items() if el in (n, f.alias)), None)
        if field is None:
            return None
        models = _model_classes(field.annotation)
        cls = models[0] if len(models) == 1 else {_tag(m): m for m in models} or None
    return cls if isinstance(cls, type) else None


def _tag(cls: type[BaseModel]) -> str:
    """The ``type`` literal of a union member."""
    return typing.get_args(cls.model_fields["type"].annotation)[0]


def _keys_of(cls: type[BaseModel]) -> list[str]:
    """The keys a file may use for a model: aliases where they exist, else the field names."""
    return [f.alias or n for n, f in cls.model_fields.items()]


def did_you_mean(word: str, choices) -> str:
    """`` (did you mean 'x'?)`` for the closest choice, or a list of the choices when none is close."""
    choices = [str(c) for c in choices]
    close = difflib.get_close_matches(str(word), choices, n=1, cutoff=0.6)
    if close:
        return f" (did you mean {close[0]!r}?)"
    return " (expected one of: " + ", ".join(choices) + ")"


def _problem(err: dict) -> tuple[tuple, str]:
    """(extra sub-path, problem) for one pydantic error dict."""
    kind, ctx, got = err["type"], err.get("ctx") or {}, err.get("input")
    if kind == "extra_forbidden":
        cls = _model_at(err["loc"])
        return (), "unknown key" + (did_you_mean(err["loc"][-1], _keys_of(cls)) if cls else "")
    if kind == "missing":
        return (), "missing (the list is too short)" if isinstance(err["loc"][-1], int) else "required field is missing"
    if kind == "union_tag_invalid":
        tags = [t.strip(" '") for t in ctx.get("expected_tags", "").split(",")]
        return ("type",), f"unknown type {ctx.get('tag')!r}" + did_you_mean(ctx.get("tag"), tags)
    if kind == "union_tag_not_found":
        return ("type",), "required field is missing (it says which kind of entry this is)"
    if kind in ("too_long", "string_too_long") and ctx.get("max_length") in _LENGTH_LIMITS:
        unit = "characters" if isinstance(got, str) else "items"
        return (), (
            f"too long: at most {ctx['max_length']:,} {unit} (got {ctx.get('actual_length') or len(got):,}); "
            "see Limits in docs/scenarios.md"
        )
    if kind == "finite_number":
        return (), f"must be a finite number (got {short_repr(got)})"
    for key, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if key in ctx and kind.startswith(("greater", "less")):
            bound = ctx[key]
            tiny = key == "ge" and bound in _LOWER_LIMITS and isinstance(got, (int, float)) and got > 0
            limit = "; see Limits in docs/scenarios.md" if (key == "le" and bound in _VALUE_LIMITS) or tiny else ""
            return (), f"must be {op} {bound if isinstance(bound, int) else format(bound, 'g')} (got {short_repr(got)}){limit}"
    if kind == "value_error":
        exc = ctx.get("error")
        if isinstance(exc, _FieldError):
            return exc.path, exc.problem
        return (), re.sub(r"^Value error, ", "", err["msg"])
    msg = re.sub(r"^(Input|Tuple|List) should", "must", err["msg"])
    msg = re.sub(r" or instance of \w+", "", msg).replace(" after validation", "").replace("a valid tuple", "a list")
    return (), f"{msg} (got {short_repr(got)})"


def _sort_key(err: dict) -> int:
    """Unknown keys first: a misspelt key also makes the intended one 'missing'."""
    return 0 if err["type"] == "extra_forbidden" else 1


def _explained_missing(errors: list[dict]) -> set[tuple]:
    """Locations of 'missing' errors explained by a misspelt key next to them (robot.strat → start)."""
    out = set()
    for err in errors:
        cls = _model_at(err["loc"]) if err["type"] == "extra_forbidden" else None
        if cls is not None:
            close = difflib.get_close_matches(str(err["loc"][-1]), _keys_of(cls), n=1, cutoff=0.6)
            out.update((tuple(err["loc"][:-1]) + (c,)) for c in close)
    return out


def _translate(exc: ValidationError, data: Any, file: str) -> ScenarioError:
    """The first of pydantic's errors as a one-line ScenarioError."""
    errors = sorted(exc.errors(), key=_sort_key)
    explained = _explained_missing(errors)
    errors = [e for e in errors if not (e["type"] == "missing" and tuple(e["loc"]) in explained)]
    sub, problem = _problem(errors[0])
    path = _loc_to_path(tuple(errors[0]["loc"]) + tuple(sub), data)
    if len(errors) > 1:
        problem += f" (and {len(errors) - 1} more)"
    return ScenarioError(file, path or "(top level)", problem)


# ---------------------------------------------------------------------------------------- loading
def _parse_text(text: str, file: str, as_json: bool) -> Any:
    """The data of a YAML or JSON text; a syntax error or a refused construct becomes a ScenarioError with its line."""
    if as_json:
        return _parse_json(text, file)
    try:
        return safe_yaml.load(text)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = str(e.problem or e.context)
        if e.context and e.problem and e.context_mark:
            what += f" ({e.context} that starts on line {e.context_mark.line + 1})"
        raise ScenarioError(file, where, f"not valid YAML: {what}") from None
    except yaml.YAMLError as e:
        raise ScenarioError(file, "", f"not valid YAML: {e}") from None


def _unique_pairs(pairs: list) -> dict:
    """A JSON object that names each key once."""
    out = dict(pairs)
    if len(out) < len(pairs):
        seen = set()
        key = next(k for k, _ in pairs if k in seen or seen.add(k))
        raise ValueError(f"key {short_repr(key)} is given twice")
    return out


def _parse_json(text: str, file: str) -> Any:
    """The data of a JSON text, with the YAML loader's limits on nesting (safe_yaml.MAX_DEPTH) and keys."""
    try:
        data = json.loads(text, object_pairs_hook=_unique_pairs)
    except json.JSONDecodeError as e:
        raise ScenarioError(file, f"line {e.lineno}, column {e.colno}", f"not valid JSON: {e.msg}") from None
    except RecursionError:
        raise ScenarioError(file, "", f"not valid JSON: nested more than {safe_yaml.MAX_DEPTH} levels deep") from None
    except ValueError as e:  # a repeated key, an integer of more than 4300 digits
        problem = str(e).splitlines()[0][:120]
        if "integer string conversion" in problem:
            problem = f"an integer with more than {safe_yaml.MAX_INT_DIGITS} digits"
        raise ScenarioError(file, "", f"not valid JSON: {problem}") from None
    stack = [(data, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > safe_yaml.MAX_DEPTH:
            raise ScenarioError(file, "", f"not valid JSON: nested more than {safe_yaml.MAX_DEPTH} levels deep")
        if isinstance(node, dict):
            stack.extend((v, depth + 1) for v in node.values())
        elif isinstance(node, list):
            stack.extend((v, depth + 1) for v in node)
    return data


def scenario_from_dict(data: Any, file: str = "<dict>") -> Scenario:
    """Validate plain data (as read from a file) into a Scenario, raising a one-line ScenarioError."""
    if data is None:
        raise ScenarioError(file, "", "the file is empty")
    if not isinstance(data, dict):
        raise ScenarioError(file, "(top level)", f"must be a mapping of scenario fields (got {type(data).__name__})")
    try:
        return Scenario.model_validate(data)
    except ValidationError as e:
        raise _translate(e, data, file) from None


def _builtin_dir():
    """The package folder that holds the built-in scenario files."""
    return resources.files("vulturenav").joinpath("scenarios")


def builtin_names() -> list[str]:
    """Names of the built-in scenarios, sorted."""
    return sorted(p.name[: -len(".yaml")] for p in _builtin_dir().iterdir() if p.name.endswith(".yaml"))


def builtin_scenarios() -> list[tuple[str, str]]:
    """(name, one-line description) of each built-in scenario, sorted by name."""
    out = []
    for name in builtin_names():
        data = yaml.safe_load(_builtin_dir().joinpath(f"{name}.yaml").read_text(encoding="utf-8"))
        out.append((name, str(data.get("description", ""))))
    return out


def _looks_like_path(source: str) -> bool:
    """Whether a string names a file rather than a built-in scenario."""
    if source.lower().endswith(_SUFFIXES) or "/" in source or os.sep in source:
        return True
    try:
        return Path(source).is_file()
    except (OSError, ValueError):  # a name the system refuses (too long, NUL): reported when it is opened
        return True


def _load_file(path: Path, label: str) -> Scenario:
    """Read, parse and validate one file; a missing ``name`` defaults to the file's stem."""
    try:  # a regular file only (a FIFO would block the read), read to at most the limit (/dev/zero is refused)
        text = safe_yaml.read_text(path, MAX_FILE_BYTES)
    except safe_yaml.UnreadableFile as e:
        problem = {"folder": "is a folder, not a scenario file",
                   "not_utf8": "not a text file (not UTF-8), so not YAML or JSON",
                   "too_large": f"{e.problem} (see Limits in docs/scenarios.md)"}.get(e.kind, e.problem)
        raise ScenarioError(label, "", problem) from None
    is_map = path.suffix.lower() == ".map"  # a MovingAI grid, or (below) a map_server YAML: not scenarios
    data = None if is_map else _parse_text(text, label, as_json=path.suffix.lower() == ".json")
    if is_map or (isinstance(data, dict) and "image" in data and "world" not in data):
        raise ScenarioError(label, "", "an occupancy-grid map, not a scenario: run it with --start X,Y --goal X,Y "
                            "(scenario_from_map), or name it in an occupancy_grid obstacle")
    data = _grid_files_beside(data, path.parent)
    if isinstance(data, dict) and "name" not in data:
        data = {"name": path.stem, **data}
    return scenario_from_dict(data, label)


def _grid_files_beside(data: Any, folder: Path) -> Any:
    """Make each occupancy_grid entry's relative ``file`` relative to the scenario file's folder."""
    obstacles = data.get("obstacles") if isinstance(data, dict) else None
    if not isinstance(obstacles, list):
        return data
    fixed = [{**ob, "file": str(folder / ob["file"])}
             if isinstance(ob, dict) and ob.get("type") == "occupancy_grid" and isinstance(ob.get("file"), str)
             and not Path(ob["file"]).is_absolute() else ob for ob in obstacles]
    return {**data, "obstacles": fixed}


def scenario_from_map(path: str | os.PathLike, start: Point, goal: Point, **fields: Any) -> Scenario:
    """A Scenario on a map_server YAML or MovingAI .map: bounds = the grid, scenario defaults, ``fields`` merged in."""
    from vulturenav.gridmap import GridFileError, scenario_dict_from_map

    if not isinstance(path, (str, os.PathLike)):  # 5 was a TypeError from pathlib
        raise ScenarioError("map", "", f"expected the path of a map_server YAML or a MovingAI .map (got "
                            f"{type(path).__name__})")
    try:
        data = scenario_dict_from_map(path, start, goal, **fields)
    except GridFileError as e:
        raise ScenarioError(e.file, e.field, e.problem) from None
    return scenario_from_dict(data, str(path))


def load_scenario(source: str | os.PathLike | dict | Scenario) -> Scenario:
    """A Scenario from a built-in name, a .yaml/.yml/.json path, a dict, or a Scenario (returned as is)."""
    if isinstance(source, Scenario):
        return source
    if isinstance(source, dict):
        return scenario_from_dict(source)
    if not isinstance(source, (str, os.PathLike)):
        raise ScenarioError("scenario", "", "expected a built-in name, a file path, a dict or a Scenario "
                            f"(got {type(source).__name__})")
    if isinstance(source, os.PathLike) or _looks_like_path(str(source)):
        return _load_file(Path(source), str(source))
    name = str(source)
    if name not in builtin_names():
        raise ScenarioError(
            name, "", "no such built-in scenario or file" + did_you_mean(name, builtin_names())
        )
    return _load_file(Path(str(_builtin_dir().joinpath(f"{name}.yaml"))), name)


# ---------------------------------------------------------------------------------------- dumping
class _FlowDumper(yaml.SafeDumper):
    """Writes lists of numbers ([x, y], bounds) on one line, everything else in block style."""


def _represent_list(dumper: yaml.SafeDumper, data: list):
    """Flow style for flat lists of scalars, block style otherwise."""
    flat = all(isinstance(v, (int, float, bool)) or v is None for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flat or None)


_FlowDumper.add_representer(list, _represent_list)


def scenario_to_dict(scenario: Scenario) -> dict:
    """Plain data of a Scenario, with the file's key names (``from``/``to`` for walls)."""
    if not isinstance(scenario, Scenario):  # a name was an AttributeError
        raise TypeError(f"scenario: expected a Scenario (e.g. load_scenario('paper-map3')), got {type(scenario).__name__}")
    return scenario.model_dump(mode="json", by_alias=True)


def dump_scenario(scenario: Scenario) -> str:
    """The Scenario as YAML text that ``load_scenario`` reads back to an equal Scenario."""
    return yaml.dump(scenario_to_dict(scenario), Dumper=_FlowDumper, sort_keys=False, allow_unicode=True)

"""The `fuzzy-wdo` planner: a Mamdani fuzzy steering controller tuned offline by WDO.

After A. Pandey and D. R. Parhi, "Optimum path planning of mobile robot in unknown static and
dynamic environments using Fuzzy-Wind Driven Optimization algorithm", Defence Technology
13(1):47-58, 2017 (reference [21] of the seed paper, its Fuzzy-WDO comparison).

As in that paper: the inputs are the front, left and right obstacle distances (here: the nearest
lidar hit, or known bound, in each sector, minus the robot's radius) and the heading error to the
target; the output is the steering angle; the membership functions' parameters are tuned
offline by Wind Driven Optimization (Bayraktar et al. 2010, ``vulturenav.optim``) on training
scenes. Added, as fuzzy navigators for dynamic scenes do (e.g. Pandey & Parhi's own dynamic
experiments, which slow or stop for an approaching obstacle): the approach rate of obstacles
and the drift of their bearing from two successive scans, and a second rule base that sets the
speed from them and from the front distance. Added against limit cycles (circling in clutter): local target switching after
W. L. Xu and S. K. Tso, "Sensor-based fuzzy reactive navigation of a mobile robot through local
target switching", IEEE Trans. SMC-C 29(3):451-459, 1999 -- the rules steer for a local target
while the distance to the target has stopped shrinking -- and, when the robot is stuck or loops back
to where it was 5-10 s ago (the online form of ``vulturenav.metrics.circling_windows``), a committed
boundary following after the Bug algorithms (V. J. Lumelsky and A. A. Stepanov, Algorithmica 2:403-430,
1987) that overrides the rules until DistBug's leave rule holds (I. Kamon and E. Rivlin, IEEE Trans.
Robotics and Automation 13(6):814-822, 1997), with a loop test that switches the side and then gives
up. The rule bases, the membership shapes,
the switching trigger and the tuning objective are our choices where the papers' text is not
available to us (docs/baselines.md lists them).

Inference is vectorised: the 135 steering rules' firing strengths are one numpy min over gathered
membership degrees, the Mamdani max-min aggregation and the centroid are array reductions over
the sampled output universe; the 18 speed rules have singleton consequents (their centroid is the
firing-weighted mean).
"""

from __future__ import annotations

import difflib
import errno
import json
import math
import numbers
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache, partial
from importlib import resources
from pathlib import Path

import numpy as np
from pydantic import Field

from vulturenav import safe_yaml
from vulturenav.core import Command, Observation, Task
from vulturenav.metrics import CIRCLING_FRACTION, CIRCLING_WINDOW_S
from vulturenav.outputs import write_text
from vulturenav.planners._scan import (
    free_heading,
    free_travel,
    obstacle_points,
    sector_distances,
    wrap,
)
from vulturenav.planners.base import (
    Planner,
    PlannerOptionError,
    PlannerOptions,
    register,
    warm_up_once,
)

# ---------------------------------------------------------------------------------------------- the rule base
DIST_TERMS = ("near", "medium", "far")
HEAD_TERMS = ("NB", "NS", "Z", "PS", "PB")  # heading error: target to the right (N) or left (P)
STEER_TERMS = ("NB", "NM", "NS", "Z", "PS", "PM", "PB")  # steering: right (N) or left (P)
APPROACH_TERMS = ("none", "slow", "fast")  # approach rate of the obstacles (fraction of the robot's speed)
DRIFT_TERMS = ("forward", "steady")  # the approaching obstacle's bearing moves towards the robot's front, or not
DRIFT_RAD_S = (0.05, 0.2)  # |bearing| shrinking (rad/s): "steady" is 1 below the first, "forward" 1 above the second
SPEED_TERMS = ("crawl", "slow", "medium", "full")  # speed, as a fraction of the nominal one

#: names and search boxes of the tuned parameters (increments keep every partition ordered)
PARAM_NAMES = (
    "front_c1", "front_d2", "front_d3",  # front distance breakpoints c1, c1+d2, c1+d2+d3 (s at nominal speed)
    "side_c1", "side_d2", "side_d3",  # left/right distance breakpoints (s at nominal speed)
    "head_h1", "head_d2",  # heading-error breakpoints h1, h1+d2 (rad)
    "steer_f1", "steer_f2",  # steering centres as fractions of the steering range
    "appr_c1", "appr_d2", "appr_d3",  # approach-rate breakpoints (x robot speed): none below c1, fast above c1+d2+d3
    "speed_slow", "speed_medium",  # the slow and medium speed singletons (fractions of the nominal speed)
)
PARAM_BOUNDS = (
    (0.1, 1.5), (0.2, 2.0), (0.2, 2.5),
    (0.05, 1.0), (0.1, 1.5), (0.1, 2.0),
    (0.05, 0.8), (0.1, 1.5),
    (0.05, 0.45), (0.1, 0.8),
    (0.05, 0.6), (0.1, 1.0), (0.1, 1.5),
    (0.05, 0.5), (0.3, 0.9),
)
HYSTERESIS = 2.0  # how much stronger the other turn must be to leave the current turning side (while avoiding)
STUCK_FRACTION = 0.1  # net displacement over stuck_s below this share of speed x stuck_s: stuck (circling, dithering)
GUARD_MARGIN = 0.05  # the step guard stops this fraction of the robot's radius short of a sensed point
REVISIT = 2.0  # back within this many circling distances (CIRCLING_FRACTION x speed x CIRCLING_WINDOW_S) of a place left
# stuck_s to CIRCLING_WINDOW_S ago: looping (the online form of vulturenav.metrics.circling_windows, before a window is full)
FOLLOW_CLEARANCE = 1.25  # the boundary is followed as by a disc this many robot radii wide (a scan samples a wall
# sparsely at a grazing angle: a robot in contact along it dips between the samples), if such a heading is free
SNUG_CLEARANCE = 1.0 + GUARD_MARGIN  # else (and on a leave where the follow disc does not fit) a disc this many radii
# wide: the guard's margin as a clearance across the step too (along the step only, it let the robot's own disc
# creep at a grazing angle into an edge sampled every 0.1 m)
LEAVE_STEP = 1.0  # DistBug's Step (robot radii): a leave must promise this much progress past the record distance
LOOP_RADIUS = 2.0  # the following loop is closed back within max(one robot radius, this many steps) of its own path,
LOOP_ARC = 4.0  # ... at a point passed at least this many loop radii of path ago, heading the same way (within 90 deg)
PATH_SPACING = 0.1  # a step shorter than this many steps at nominal speed adds no point to the lap's path (a stop or a
# crawl: the path stays bounded by the arc length driven, not by the steps); its distance goes into the last point
DEFAULT_PARAMS = dict(zip(PARAM_NAMES, (0.6, 0.9, 1.2, 0.3, 0.5, 0.8, 0.25, 0.6, 0.2, 0.4, 0.15, 0.4, 0.5, 0.2, 0.6)))


def _consequent(f: int, l: int, r: int, e: int) -> int:
    """The steering term (-3..3) of the rule IF front=f AND left=l AND right=r AND heading=e (e in -2..2)."""
    goal = {-2: -3, -1: -1, 0: 0, 1: 1, 2: 3}[e]  # turn towards the target
    freer = 1 if l > r else -1 if r > l else (1 if e >= 0 else -1)  # the more open side
    if f == 0:  # obstacle ahead, near: turn hard to the open side
        return 3 * freer
    if f == 1:  # obstacle ahead at medium range: turn to the open side, harder if the target is there too
        return freer * (3 if goal * freer >= 2 else 2)
    if goal > 0 and l == 0:  # target to the left but the left is blocked: lean away (harder if the right is open)
        return -2 if r == 2 else -1 if r == 1 else 0
    if goal < 0 and r == 0:
        return 2 if l == 2 else 1 if l == 1 else 0
    if goal == 0 and (l == 0) != (r == 0):  # a side obstacle near, the other side not: lean away by a medium turn
        return -2 if l == 0 else 2
    if goal > 0 and l == 1:  # towards a side at medium range: gently
        return min(goal, 1)
    if goal < 0 and r == 1:
        return max(goal, -1)
    return goal


@lru_cache(maxsize=1)
def rule_table() -> tuple[np.ndarray, np.ndarray]:
    """The full rule base: antecedent term indices (135, 4) and consequent term indices (135,)."""
    grid = np.array(np.meshgrid(range(3), range(3), range(3), range(5), indexing="ij")).reshape(4, -1).T
    cons = np.array([_consequent(f, l, r, e - 2) + 3 for f, l, r, e in grid])
    return grid, cons


def speed_consequent(f: int, a: int, b: int) -> int:
    """The speed term (0 crawl .. 3 full) of the rule IF front=f AND approach=a AND drift=b: the more cautious.

    An approaching obstacle whose bearing drifts towards the robot's front (b = 0) will cross ahead
    of it: it is let pass (slow, or crawl if fast). One at a steady bearing (b = 1) comes at the
    robot or passes behind it: slowing down would not help, so only the front distance sets the speed.
    """
    by_front = (0, 2, 3)[f]  # near: crawl, medium: medium, far: full
    by_approach = (3, 1, 0)[a] if b == 0 else 3  # crossing ahead: none full, slow slow, fast crawl; steady: full
    return min(by_front, by_approach)


@lru_cache(maxsize=1)
def speed_table() -> tuple[np.ndarray, np.ndarray]:
    """The speed rule base: antecedent term indices (18, 3) of front distance, approach and drift, consequents (18,)."""
    grid = np.array(np.meshgrid(range(3), range(3), range(2), indexing="ij")).reshape(3, -1).T
    return grid, np.array([speed_consequent(f, a, b) for f, a, b in grid])


# ---------------------------------------------------------------------------------------------- membership functions
def ruspini3(x: float, c1: float, c2: float, c3: float) -> np.ndarray:
    """Degrees of near/medium/far: near 1 below c1, medium peaks at c2, far 1 above c3; they sum to 1."""
    xp = np.array([c1, c2, c3])
    return np.array([np.interp(x, xp, [1.0, 0.0, 0.0]), np.interp(x, xp, [0.0, 1.0, 0.0]), np.interp(x, xp, [0.0, 0.0, 1.0])])


def heading_degrees(e: float, h1: float, h2: float) -> np.ndarray:
    """Degrees of NB, NS, Z, PS, PB for the heading error e (rad): triangles at 0, +-h1, shoulders beyond +-h2."""
    xp = np.array([-h2, -h1, 0.0, h1, h2])
    return np.array([np.interp(e, xp, row) for row in np.eye(5)])


def steering_sets(universe: np.ndarray, s_max: float, f1: float, f2: float) -> np.ndarray:
    """Membership of the 7 steering terms over the sampled universe, shape (7, n): triangles, shoulders at the ends."""
    s1 = f1 * s_max
    s2 = s1 + f2 * (s_max - s1)
    centres = np.array([-s_max, -s2, -s1, 0.0, s1, s2, s_max])
    return np.array([np.interp(universe, centres, row) for row in np.eye(7)])


def unpack(params: dict) -> dict:
    """Turn the tuned increments into ordered breakpoints."""
    p = {k: float(params[k]) for k in PARAM_NAMES}
    fc = np.cumsum([p["front_c1"], p["front_d2"], p["front_d3"]])
    sc = np.cumsum([p["side_c1"], p["side_d2"], p["side_d3"]])
    ac = np.cumsum([p["appr_c1"], p["appr_d2"], p["appr_d3"]])
    return {"front": fc, "side": sc, "h1": p["head_h1"], "h2": p["head_h1"] + p["head_d2"],
            "f1": p["steer_f1"], "f2": p["steer_f2"], "approach": ac,
            "speeds": np.array([0.0, p["speed_slow"], max(p["speed_slow"], p["speed_medium"]), 1.0])}


def drift_degrees(forward: float) -> np.ndarray:
    """Degrees of "forward" and "steady" of the rate (rad/s) at which the approaching obstacle's |bearing| shrinks."""
    degree = float(np.interp(forward, DRIFT_RAD_S, (0.0, 1.0)))
    return np.array([degree, 1.0 - degree])


def speed_fraction(front: float, approach: float, bp: dict, floor: float, drift: float = 1.0) -> float:
    """The speed (fraction of nominal) from the speed rules: min for AND, firing-weighted mean of the singletons.

    ``drift`` (rad/s) is how fast the approaching obstacle's bearing moves towards the front (default: crossing).
    """
    ante, cons = speed_table()
    firing = np.minimum.reduce((ruspini3(front, *bp["front"])[ante[:, 0]], ruspini3(approach, *bp["approach"])[ante[:, 1]],
                                drift_degrees(drift)[ante[:, 2]]))
    speeds = np.maximum(bp["speeds"], floor)
    return float(firing @ speeds[cons] / firing.sum())


def aggregate(front: float, left: float, right: float, err: float, bp: dict, out_sets: np.ndarray) -> np.ndarray:
    """Mamdani max-min inference: the aggregated output set over the sampled universe, shape (n,)."""
    ante, cons = rule_table()
    degrees = (ruspini3(front, *bp["front"]), ruspini3(left, *bp["side"]), ruspini3(right, *bp["side"]),
               heading_degrees(err, bp["h1"], bp["h2"]))
    firing = np.min(np.stack([d[ante[:, i]] for i, d in enumerate(degrees)]), axis=0)  # AND = min, (135,)
    clipped = np.minimum(firing[:, None], out_sets[cons])  # implication = min, (135, n)
    return clipped.max(axis=0)  # aggregation = max


def defuzzify(agg: np.ndarray, universe: np.ndarray, dead: float, prefer: int, hysteresis: float = HYSTERESIS) -> float:
    """Centroid of the aggregated set; if it asks for turns both ways beyond ``dead``, of the stronger side only.

    Two opposite avoidance turns (an obstacle straight ahead, equally open left and right) would
    otherwise cancel in the centroid and steer the robot into the obstacle. The side ``prefer``
    (the one last turned to, +1 / -1) is kept unless the other is ``hysteresis`` times stronger, so
    that the robot does not swing left-right in a corner (``math.inf``: never switch); ``prefer`` = 0
    (no obstacle ahead) keeps the stronger side.
    """
    pos, neg = agg * (universe > dead), agg * (universe < -dead)
    mp, mn = pos.sum(), neg.sum()
    if mp > 1e-9 and mn > 1e-9:  # hysteresis: the other side must be clearly stronger to switch
        k = hysteresis if prefer else 1.0
        agg = pos if (mp > k * mn if prefer < 0 else k * mp >= mn) else neg
    total = agg.sum()
    return float((agg * universe).sum() / total) if total > 1e-12 else 0.0


def infer(front: float, left: float, right: float, err: float, bp: dict, out_sets: np.ndarray,
          universe: np.ndarray, prefer: int = 1, hysteresis: float = HYSTERESIS) -> float:
    """The steering angle (rad): Mamdani inference, then the sign-consistent centroid."""
    agg = aggregate(front, left, right, err, bp, out_sets)
    dead = bp["f1"] * float(universe[-1])
    return defuzzify(agg, universe, dead, prefer, hysteresis)


def nearest_bearing(points: np.ndarray, position: np.ndarray, heading: float, lo: float, hi: float) -> float | None:
    """Relative bearing (rad) of the nearest point at a relative bearing in [lo, hi); None if there is none."""
    d = points - position
    rel = wrap(np.arctan2(d[:, 1], d[:, 0]) - heading)
    inside = (rel >= lo) & (rel < hi)
    if not inside.any():
        return None
    return float(rel[inside][np.argmin(np.hypot(d[inside, 0], d[inside, 1]))])


# ---------------------------------------------------------------------------------------------- the tuned parameters
def default_params_path() -> Path:
    """Where the shipped tuned parameters live (package data)."""
    return Path(str(resources.files("vulturenav") / "data" / "fuzzy_wdo.json"))


MAX_PARAMS_BYTES = 1_000_000  # a parameter file is about 1 kB; a larger one (or a device, a FIFO) is refused unread
PARAM_MAX = 100.0  # the largest breakpoint increment (s at nominal speed, rad, x robot speed): 1e308 summed to inf
FRACTIONS = ("steer_f1", "steer_f2", "speed_slow", "speed_medium")  # fractions: at most 1


def _number(value) -> float | None:
    """``value`` as a float if it is a real number or a text of one (YAML reads ``1e-1`` as text), else None."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, str)) or (isinstance(value, str) and len(value) > 100):
        return None
    try:
        return float(value)
    except (ValueError, OverflowError):  # not a number; an integer beyond a float's range
        return None


def checked_params(params, where: str) -> dict:
    """The parameters of ``params`` as floats, or PlannerOptionError (``where``: the option): known names, finite numbers > 0."""
    if not isinstance(params, Mapping):
        raise PlannerOptionError(f"{where}: expected a mapping of parameter names to numbers (got {type(params).__name__})")
    out = {}
    for key, value in params.items():
        if key not in PARAM_NAMES:
            hint = difflib.get_close_matches(str(key), PARAM_NAMES, n=1)
            extra = f" (did you mean '{hint[0]}'?)" if hint else f"; known: {', '.join(PARAM_NAMES)}"
            raise PlannerOptionError(f"{where}: unknown parameter {str(key)!r}{extra}")
        number = _number(value)
        if number is None or not math.isfinite(number):
            raise PlannerOptionError(f"{where}: {key}: must be a finite number, got {safe_yaml.short_repr(value)}")
        top = 1.0 if key in FRACTIONS else PARAM_MAX
        if not 0 < number <= top:
            bound = f"at most {top:g}" if number > 0 else "greater than 0"
            raise PlannerOptionError(f"{where}: {key}: must be {bound} (got {safe_yaml.short_repr(value)})")
        out[key] = number
    return out


def load_params(path: str | Path | None = None) -> dict:
    """The tuned parameters from ``path`` (default: the shipped file), falling back to hand-set defaults.

    The file is JSON (``{"params": {...}}`` as ``tune`` writes it, or the mapping itself), a regular
    file of at most MAX_PARAMS_BYTES, with every parameter (``checked_params``).
    """
    if not path and not default_params_path().exists():
        return dict(DEFAULT_PARAMS)
    p = Path(path) if path else default_params_path()
    where = f"planner 'fuzzy-wdo': option 'params_file': {p}"
    try:
        text = safe_yaml.read_text(p, MAX_PARAMS_BYTES)
    except safe_yaml.UnreadableFile as exc:
        raise PlannerOptionError(f"{where}: {'no such file' if exc.kind == 'missing' else exc.problem}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlannerOptionError(f"{where}: not JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    except (ValueError, RecursionError) as exc:  # an integer of more than 4300 digits, nesting Python cannot follow
        raise PlannerOptionError(f"{where}: not JSON ({str(exc).splitlines()[0] if str(exc) else 'nested too deeply'})") from None
    params = data.get("params", data) if isinstance(data, dict) else data
    if not isinstance(params, dict):
        raise PlannerOptionError(f"{where}: expected a JSON object of the parameters (or one with them under 'params')")
    params = checked_params(params, where)
    missing = [k for k in PARAM_NAMES if k not in params]
    if missing:
        raise PlannerOptionError(f"{where}: lacks {', '.join(missing)}")
    return {k: params[k] for k in PARAM_NAMES}


@dataclass
class FollowState:
    """A boundary following under way: its side, the least distance to the target met on it, its path, its laps."""

    side: int  # +1: sweep counter-clockwise from the nearest point (the obstacle on the robot's right), -1: clockwise
    d_min: float  # least distance to the target since the following began, or over its last lap (DistBug's d_min),
    # widened by the target's travel since (FuzzyWdoPlanner.widen)
    local: bool = False  # the leave rule's reference is d_min (after a lap without a leave), not the episode's record
    switched: bool = False  # the side has been switched (after a lap with d_min as the reference)
    strict: bool = False  # a leave was blocked: the free way to the target is judged for the follow disc, not the robot's
    travel: float = 0.0  # the target's travel (FuzzyWdoPlanner.target_travel) when the laps that may give up began
    buffer: np.ndarray = field(default_factory=lambda: np.empty((256, 5)))  # the path's rows, grown by doubling
    size: int = 0  # how many rows of the buffer are the path

    @property
    def path(self) -> np.ndarray:
        """(x, y, heading, arc length, distance to the target - the target's travel so far) of the lap's steps (n, 5).

        One row per step, except that a step shorter than PATH_SPACING adds none (``lap_closed``).
        """
        return self.buffer[:self.size]

    def add(self, row: tuple) -> None:
        """Append a row to the path."""
        if self.size == len(self.buffer):
            self.buffer = np.concatenate((self.buffer, np.empty_like(self.buffer)))
        self.buffer[self.size] = row
        self.size += 1


class FuzzyWdoOptions(PlannerOptions):
    """Options of the `fuzzy-wdo` planner."""

    params_file: str | None = Field(None, description="JSON of tuned parameters; None = the shipped data/fuzzy_wdo.json")
    side_deg: float = Field(100.0, gt=0, le=180, description="outer edge of the left/right sectors (deg; they meet at 0)")
    max_steer_deg: float = Field(90.0, gt=0, le=180, description="steering range per step (deg); capped by the turn rates")
    turn_rate_deg: float = Field(180.0, gt=0, description="most turning per second (deg/s) when the task sets no turn rate")
    speed_rules: bool = Field(True, description="set the speed by the speed rules (front distance, approach, bearing drift); else nominal")
    min_speed_frac: float = Field(0.1, gt=0, le=1, description="least speed, as a fraction of the nominal one")
    guard: bool = Field(True, description="cut the rules' step short of the sensed points along the commanded heading (boundary following and leaving always guard)")
    universe_points: int = Field(181, ge=11, le=10001, description="samples of the output universe")
    local_target: bool = Field(True, description="switch to a local target when the distance to the target stops shrinking")
    stall_s: float = Field(10.0, gt=0, le=3600, description="seconds without progress (of one robot radius) before switching")
    stuck_s: float = Field(5.0, gt=0, le=3600, description="switch at once when the robot moved less than STUCK_FRACTION of its reach in this many seconds")
    escape_s: float = Field(10.0, gt=0, le=3600, description="how long a local target is kept at most (s); it lies this far ahead at nominal speed")
    follow: bool = Field(True, description="when stuck, follow the nearest obstacle's boundary until DistBug's leave rule holds")


@register("fuzzy-wdo")
class FuzzyWdoPlanner(Planner):
    """Mamdani fuzzy steering (front/left/right distance, heading error) and speed (approach rate), WDO-tuned (Pandey & Parhi 2017)."""

    name = "fuzzy-wdo"
    description = "Mamdani fuzzy controller tuned by WDO (Pandey & Parhi 2017)"
    Options = FuzzyWdoOptions

    def __init__(self, params: dict | None = None, **options) -> None:
        super().__init__(**options)
        if params is None:
            self.params = load_params(self.options.params_file)
        else:  # those given replace those of the file (the shipped one by default)
            given = checked_params(params, f"planner '{self.name}': option 'params'")
            rest = {} if len(given) == len(PARAM_NAMES) else load_params(self.options.params_file)
            self.params = {k: given.get(k, rest.get(k)) for k in PARAM_NAMES}
        self.breakpoints = unpack(self.params)

    def config(self) -> dict:
        """The options plus the membership parameters actually used."""
        return {**super().config(), "params": dict(self.params)}

    def reset(self, task: Task, rng: np.random.Generator | None = None) -> None:
        """Sample the output universe for this task's steering range."""
        super().reset(task, rng)
        warm_up_once(type(self))  # its scan kernels compiled before the first timed plan()
        o = self.options
        rate = task.max_turn_rate if task.max_turn_rate is not None else math.radians(o.turn_rate_deg)
        s_max = min(math.radians(o.max_steer_deg), rate * task.dt)
        self.s_max = s_max
        self.universe = np.linspace(-s_max, s_max, o.universe_points)
        self.out_sets = steering_sets(self.universe, s_max, self.breakpoints["f1"], self.breakpoints["f2"])
        s = math.radians(o.side_deg)
        self.edges = np.array([-s, 0.0, s])  # right, left sectors (relative bearing)
        self.prefer = 1
        self.previous_hits = None  # the last scan's hit points (world frame)
        self.previous_rates = np.zeros(2)  # the last step's approach rate per sector
        self.previous_drift = 0.0  # the last step's forward drift of the approaching obstacle's bearing (rad/s)
        self.best, self.best_t = math.inf, 0.0  # least distance to the target so far, and when it was reached
        self.local = None  # the local target (world frame) while one is in use
        self.local_until, self.local_side, self.switch_best = 0.0, 0, math.inf
        self.record = math.inf  # least distance to the target of the episode (the leave rule's reference)
        self.follow = None  # the boundary following under way (a FollowState), or None
        self.leave_to = None  # while leaving a boundary: the distance to the target that ends the leave, else None
        self.target_at, self.target_travel = None, 0.0  # the target's last position and how far it has moved in all
        self.recent = deque(maxlen=max(int(round(self.options.stuck_s / task.dt)), 1) + 1)  # the last stuck_s of positions
        self.history = deque(maxlen=max(round(CIRCLING_WINDOW_S / task.dt), 1) + 1)  # the last circling window of them

    def widen(self, target: np.ndarray) -> None:
        """Widen the following's lap distances (``FollowState.d_min``, the path's) by how far the target has just moved.

        They are distances to where the target was; from the same place, the distance to where it
        is now is at most that plus its displacement (the triangle inequality). A static target
        changes nothing (DistBug's guarantee); against a moving one, a lap's least distance stays a
        bound of the distance from the boundary to where the target is now, so that a following
        round a trap the target walks away from finds its leave on the next lap instead of giving
        up. The episode's record is not widened: it is what bounds the number of leaves.
        """
        moved = 0.0 if self.target_at is None else float(np.hypot(*(target - self.target_at)))
        self.target_at, self.target_travel = np.array(target, dtype=float), self.target_travel + moved
        if self.follow is not None:
            self.follow.d_min += moved

    def remember(self, position: np.ndarray) -> None:
        """Add the position to the stuck and loop tests' windows (every step, following or not)."""
        self.recent.append(position)
        self.history.append(position)

    def steering_target(self, obs: Observation, pts: np.ndarray) -> np.ndarray:
        """The point to steer for: the target, or a local target while the robot makes no progress towards it.

        Local target switching (after Xu & Tso 1999): when the least distance to the target has not
        shrunk by one robot radius for ``stall_s`` seconds, the rules steer for a local target
        instead, ``escape_s`` seconds ahead at nominal speed, square to the bearing of the target
        on the side with the longer free travel (the other side than last time if the previous
        switch brought no progress), clipped to the bounds. It switches at once, also from one
        local target to one on the other side, when the robot is stuck: its net displacement over
        the last ``stuck_s`` is below STUCK_FRACTION of what it could have driven (dithering or
        circling on the spot), or loops (back within REVISIT circling distances of a place it was
        at stuck_s to 10 s ago); then, with ``follow``, the boundary following begins too
        (``follow_command``), on the local target's side. The target is taken back when the robot
        is nearer to it than before the switch, reaches the local target, or after ``escape_s``.
        """
        task, o = self.task, self.options
        d = float(np.hypot(*(obs.target - obs.position)))
        stuck = (len(self.recent) == self.recent.maxlen
                 and np.hypot(*(self.recent[-1] - self.recent[0])) < STUCK_FRACTION * task.speed * o.stuck_s)
        if not stuck and len(self.history) > len(self.recent):  # looping: back near where it was stuck_s..10 s ago
            old = np.array(list(self.history)[:len(self.history) - len(self.recent) + 1])
            stuck = bool(np.hypot(*(old - obs.position).T).min() < REVISIT * CIRCLING_FRACTION * task.speed * CIRCLING_WINDOW_S)
        if self.local is not None:
            done = (d < self.switch_best - task.robot_radius or obs.t >= self.local_until
                    or np.hypot(*(self.local - obs.position)) < task.robot_radius)
            if not done and not stuck:
                return self.local
            self.local, self.best, self.best_t = None, d, obs.t
        if d < self.best - task.robot_radius:
            self.best, self.best_t, self.local_side = d, obs.t, 0
        if not o.local_target or (obs.t - self.best_t < o.stall_s and not stuck):
            return obs.target
        if stuck:  # the windows restart (a stall switch keeps them: the loop test must still see a loop under way)
            self.recent.clear()
            self.history.clear()
        start_following = stuck and o.follow
        bearing = math.atan2(*(obs.target - obs.position)[::-1])
        reach = task.speed * o.escape_s
        if self.local_side:  # the last switch brought no progress: the other side
            side = -self.local_side
        else:
            free = free_travel(pts, obs.position, np.array([bearing + math.pi / 2, bearing - math.pi / 2]),
                               task.robot_radius, reach)
            side = 1 if free[0] > free[1] or (free[0] == free[1] and self.prefer > 0) else -1
        x0, y0, x1, y1 = task.bounds
        r = task.robot_radius
        goal = obs.position + reach * np.array([math.cos(bearing + side * math.pi / 2), math.sin(bearing + side * math.pi / 2)])
        self.local = np.clip(goal, (x0 + r, y0 + r), (x1 - r, y1 - r))
        self.local_side, self.switch_best, self.local_until = side, self.best, obs.t + o.escape_s
        if start_following:  # on the side of the escape: +1 counter-clockwise, the obstacle on the robot's right
            self.follow = FollowState(side=side, d_min=d)
        return self.local

    def approach(self, obs: Observation) -> tuple[float, float]:
        """How fast obstacles come nearer (fraction of the robot's speed) and how fast their bearing drifts forward (rad/s).

        Both from two successive scans, own motion removed. Per sector (right, left), the nearest
        current hit is compared with the nearest hit of the previous scan, both measured from the
        robot's current pose, so a static obstacle gives about 0 whatever the robot does. A rate
        must persist over two steps (the smaller of the two is kept), so that a surface just
        coming out of occlusion is not taken for motion. The rate is the largest over the sectors
        (0 on the first step). The drift: in the sector of that rate, (|bearing| of the previous
        scan's nearest hit - |bearing| of the current one) / dt, both seen from the current pose
        and heading; > 0 when the obstacle moves towards the robot's front (it will cross ahead),
        persistent over the same two steps as the rate (measured on every step that something
        comes nearer), 0 when nothing approaches.
        """
        task = self.task
        pos, far = obs.position, task.sensor.range
        now = sector_distances(obs.points, pos, obs.heading, self.edges, far)
        rates = np.zeros(2)
        if self.previous_hits is not None:
            before = sector_distances(self.previous_hits, pos, obs.heading, self.edges, far)
            seen = (now < far) & (before < far)
            rates[seen] = (before[seen] - now[seen]) / (task.dt * task.speed)
        persistent = np.minimum(rates, self.previous_rates)
        drift = 0.0  # of the sector that comes nearest fastest, every step, so that it persists with the rate
        if self.previous_hits is not None and rates.max() > 0.0:
            side = int(np.argmax(rates))
            lo, hi = self.edges[side], self.edges[side + 1]
            now_b = nearest_bearing(obs.points, pos, obs.heading, lo, hi)
            before_b = nearest_bearing(self.previous_hits, pos, obs.heading, lo, hi)
            if now_b is not None and before_b is not None:
                drift = (abs(before_b) - abs(now_b)) / task.dt
        rate = float(max(persistent.max(), 0.0))
        persistent_drift = min(drift, self.previous_drift) if rate > 0.0 and drift > 0.0 else 0.0
        self.previous_hits, self.previous_rates, self.previous_drift = obs.points, rates, drift
        return rate, max(persistent_drift, 0.0)

    def inputs(self, obs: Observation, pts: np.ndarray | None = None,
               goal: np.ndarray | None = None) -> tuple[float, float, float, float]:
        """Front, left, right obstacle distances in seconds at nominal speed, and the heading error (rad).

        Front: how far the robot (a disc) can drive straight on before touching an obstacle point;
        left and right: the nearest point at a relative bearing in (0, side_deg] and [-side_deg, 0),
        minus the robot's radius (a front sector of fixed width would report, in clutter, the
        cylinders the robot passes anyway).

        Dividing by the speed makes one rule base serve robots of different speeds (the time to
        contact, not the distance, is what a reactive controller has to act on). Obstacle points
        farther from the robot than the target (``goal``; default: the observed target) are left out.
        """
        task = self.task
        pts = obstacle_points(obs, task) if pts is None else pts
        d = (obs.target if goal is None else goal) - obs.position
        # obstacles beyond the target do not stand in the way (a target near a wall must stay reachable)
        pts = pts[np.hypot(*(pts - obs.position).T) <= math.hypot(d[0], d[1])]
        right, left = sector_distances(pts, obs.position, obs.heading, self.edges, task.sensor.range)
        front = free_travel(pts, obs.position, obs.heading, task.robot_radius, task.sensor.range)[0]
        surf = np.array([front, max(left - task.robot_radius, 0.0), max(right - task.robot_radius, 0.0)]) / task.speed
        err = float(wrap(math.atan2(d[1], d[0]) - obs.heading))
        return float(surf[0]), float(surf[1]), float(surf[2]), err

    def guarded(self, frac: float, pts: np.ndarray, position: np.ndarray, heading: float, radius: float | None = None) -> float:
        """The speed fraction cut so that the step along ``heading`` ends GUARD_MARGIN radii short of the sensed points.

        ``radius``: of the disc that must not touch them (default: the robot's).
        """
        task = self.task
        step, margin = task.speed * task.dt, GUARD_MARGIN * task.robot_radius
        free = float(free_travel(pts, position, heading, task.robot_radius if radius is None else radius, step + margin)[0])
        return min(frac, max(free - margin, 0.0) / step)

    def reach_to_target(self, obs: Observation, pts: np.ndarray) -> tuple[float, float]:
        """The distance to the target and F, how far towards it the robot is free (capped by the target and the range).

        Free for the robot's disc, or for the follow disc (FOLLOW_CLEARANCE) once a leave of this
        following was blocked on its way (``FollowState.strict``): the leave drives with the wider
        disc where it can, and a leave it cannot keep must not be taken again and again.
        """
        task = self.task
        d = float(np.hypot(*(obs.target - obs.position)))
        bearing = math.atan2(*(obs.target - obs.position)[::-1])
        radius = task.robot_radius * (FOLLOW_CLEARANCE if self.follow.strict else 1.0)
        cap = min(d, task.sensor.range - radius)
        return d, float(free_travel(pts, obs.position, bearing, radius, cap)[0])

    def leave_distance(self, obs: Observation, pts: np.ndarray) -> float | None:
        """DistBug's leave rule: the distance to the target a leave along the free way towards it reaches, or None (stay).

        Leave (Kamon & Rivlin 1997, DistBug; the reach test of TangentBug) when the free way towards
        the target, F, reaches the target (d - F = 0) or one LEAVE_STEP robot radii nearer to it than
        the reference distance: d - F <= reference - LEAVE_STEP x r. The reference is the episode's
        record (the least distance to the target met so far; it never grows, so each leave against
        it lowers it by at least one step and there are finitely many of them), or, after a lap of
        the boundary without a leave, the least distance met on that lap and since (DistBug's d_min
        on the boundary the robot cycles round; the record may come from another obstacle; widened
        by the target's travel, ``widen``; a leave against it does not lower the record).
        """
        d, free = self.reach_to_target(obs, pts)
        f = self.follow
        reference = f.d_min if f.local else self.record
        if free >= d - 1e-9:
            return 0.0
        if d - free <= reference - LEAVE_STEP * self.task.robot_radius:
            return d - free
        return None

    def lap_closed(self, obs: Observation, d: float) -> float | None:
        """The least distance to the target over the lap if the following has just closed one, else None.

        Closed: back within max(one robot radius, LOOP_RADIUS steps) of a point of its path since
        the last lap, passed at least LOOP_ARC of those radii of path ago, its heading within 90
        degrees of the heading then (TangentBug's loop test, with the arc length instead of the
        step count, so that a robot slowed or stopped on the boundary does not close a loop on
        itself). The lap is the path from that point on: the boundary the robot cycles round.
        """
        task, f = self.task, self.follow
        radius = max(task.robot_radius, LOOP_RADIUS * task.speed * task.dt)
        x, y, h = float(obs.position[0]), float(obs.position[1]), float(obs.heading)
        rel = d - self.target_travel  # the distances of the path, as of one place of the target (``widen``)
        last = f.buffer[f.size - 1] if f.size else None
        hop = math.hypot(x - last[0], y - last[1]) if f.size else math.inf
        arc = float(last[3]) + hop if f.size else 0.0
        if hop >= PATH_SPACING * task.speed * task.dt:
            f.add((x, y, h, arc, rel))
        else:  # a stop or a crawl: no new point, its distance kept in the last one
            last[4] = min(last[4], rel)
        past = f.path
        closing = ((arc - past[:, 3] >= LOOP_ARC * radius) & (np.hypot(past[:, 0] - x, past[:, 1] - y) < radius)
                   & (np.abs(wrap(past[:, 2] - h)) < math.pi / 2))
        if not closing.any():
            return None
        return float(past[int(np.argmax(closing)):, 4].min()) + self.target_travel

    def follow_heading(self, obs: Observation, pts: np.ndarray) -> tuple[float, float]:
        """The boundary-following heading and the disc radius it is free for: swept away from the nearest obstacle point.

        Bug-style boundary following (Lumelsky & Stepanov 1987): from the bearing of the nearest
        sensed point, rotate towards the following's side (+1 counter-clockwise, the obstacle on
        the robot's right) until a disc can travel two steps or one radius, whichever is longer;
        the robot keeps the obstacle at its side. The disc is FOLLOW_CLEARANCE robot radii wide
        where such a heading exists, else SNUG_CLEARANCE radii wide. No point within the sensor
        range: the heading to the target.
        """
        task = self.task
        if len(pts) == 0:
            return float(math.atan2(*(obs.target - obs.position)[::-1])), task.robot_radius
        d = pts - obs.position
        near = d[np.argmin(np.hypot(d[:, 0], d[:, 1]))]
        need = max(2.0 * task.speed * task.dt, task.robot_radius)
        start, r, side = math.atan2(near[1], near[0]), task.robot_radius, self.follow.side
        found, heading = free_heading(start, pts, obs.position, FOLLOW_CLEARANCE * r, need, sweep=side)
        if found:
            return heading, FOLLOW_CLEARANCE * r
        return free_heading(start, pts, obs.position, SNUG_CLEARANCE * r, need, sweep=side)[1], SNUG_CLEARANCE * r

    def steer_command(self, obs: Observation, pts: np.ndarray, want: float, radius: float, info: dict) -> Command:
        """The command towards ``want`` within the step's turn, at the speed of the approach rules, guarded for a disc of ``radius``."""
        task, o = self.task, self.options
        steer = float(np.clip(wrap(want - obs.heading), -self.s_max, self.s_max))
        frac = speed_fraction(task.sensor.range / task.speed, info["approach"], self.breakpoints, o.min_speed_frac,
                              info["drift"]) \
            if o.speed_rules else 1.0  # only an approaching obstacle slows a following or a leave
        heading = obs.heading + steer
        snug = SNUG_CLEARANCE * task.robot_radius
        guarded = self.guarded(frac, pts, obs.position, heading, radius)  # the step guard, always on, with that disc ...
        if guarded <= 0.0 and radius > snug and len(pts):  # ... or the snug one, where the wider one
            grazing = float(np.hypot(*(pts - obs.position).T).min()) <= radius + GUARD_MARGIN * task.robot_radius
            if grazing:  # already grazes a point (it would stop the robot for good there)
                guarded = self.guarded(frac, pts, obs.position, heading, snug)
        frac = guarded
        return Command(heading=float(wrap(heading)), speed=None if frac >= 1.0 else frac * task.speed,
                       info={**info, "steer": steer, "speed_fraction": frac, "local_target": False})

    def follow_command(self, obs: Observation, pts: np.ndarray, info: dict) -> Command | None:
        """One step of the boundary following or of the leave that ends it; None when the steering rules take over.

        Following: until the leave rule (``leave_distance``) holds; then the leave: towards the
        target, along the free heading nearest to its bearing (for the follow disc, else the
        snug disc), until the robot is as near as the leave promised; if no heading within 90
        degrees of the bearing is free, back to the same following, whose leaves are then judged
        for the follow disc (``FollowState.strict``). A lap closed without a leave (``lap_closed``):
        first the reference becomes the lap's least distance (DistBug's d_min), then the side is
        switched; a third lap gives up (``gave_up``: DistBug's rule finds no leave point on this
        boundary either way round) if the target stood still over the last two, else they are
        counted afresh (they prove nothing about where a moving target is now).
        """
        task, f, r = self.task, self.follow, self.task.robot_radius
        d = float(np.hypot(*(obs.target - obs.position)))
        if self.leave_to is not None:
            if d <= self.leave_to + 1e-9:
                self.follow = self.leave_to = None
                self.best, self.best_t, self.local_side = d, obs.t, 0
                return None
            bearing = math.atan2(*(obs.target - obs.position)[::-1])
            need = min(d, task.speed * task.dt)
            radius = FOLLOW_CLEARANCE * r  # the heading nearest to the target's bearing that is free for one step
            found, heading = free_heading(bearing, pts, obs.position, radius, need)
            if not found:
                radius = SNUG_CLEARANCE * r
                found, heading = free_heading(bearing, pts, obs.position, radius, need)
            if found and abs(wrap(heading - bearing)) < math.pi / 2:
                return self.steer_command(obs, pts, heading, radius, {**info, "following": False, "leaving": True})
            self.leave_to, f.strict = None, True  # blocked on the way: the following goes on, its leaves judged strictly
        else:
            f.d_min = min(f.d_min, d)
            leave = self.leave_distance(obs, pts)
            if leave is not None:
                self.leave_to = leave
                return self.follow_command(obs, pts, info)
        lap = self.lap_closed(obs, d)
        if lap is not None:
            if f.switched and self.target_travel == f.travel:  # round both ways, the target standing still meanwhile
                return Command(heading=obs.heading, speed=0.0, give_up=True,
                               info={**info, "following": True, "leaving": False, "local_target": False, "side": f.side,
                                     "reason": "boundary followed round both ways without a leave point"})
            if f.switched:  # the target moved on those two laps: they prove nothing, the laps are counted afresh
                f.switched = False
            elif f.local:
                f.side, f.switched = -f.side, True
            if not f.switched:
                f.travel = self.target_travel
            f.local, f.d_min, f.size = True, lap, 0
        want, radius = self.follow_heading(obs, pts)
        return self.steer_command(obs, pts, want, radius, {**info, "following": True, "leaving": False, "side": f.side})

    def plan(self, observation: Observation) -> Command:
        """Steer by the steering rules, set the speed by the speed rules (or follow a boundary when stuck)."""
        task, o = self.task, self.options
        pts = obstacle_points(observation, task)
        approach, drift = self.approach(observation)  # every step: the rate compares successive scans
        self.widen(observation.target)
        self.record = min(self.record, float(np.hypot(*(observation.target - observation.position))))
        self.remember(observation.position)
        if self.follow is not None:  # committed: the boundary following overrides the steering rules until it leaves
            front, left, right, err = self.inputs(observation, pts)
            cmd = self.follow_command(observation, pts, {"front": front, "left": left, "right": right, "heading_error": err,
                                                         "approach": approach, "drift": drift})
            if cmd is not None:
                return cmd
        goal = self.steering_target(observation, pts)
        front, left, right, err = self.inputs(observation, pts, goal)
        fc = self.breakpoints["front"]
        if self.follow is not None:  # stuck or looping just now: boundary following begins
            cmd = self.follow_command(observation, pts, {"front": front, "left": left, "right": right, "heading_error": err,
                                                         "approach": approach, "drift": drift})
            if cmd is not None:
                return cmd
        ahead = front < fc[2]  # an obstacle ahead: keep the side of the avoidance turn (switch if 2x stronger) ...
        blocked = front <= fc[0]  # ... and never switch while it is near ahead: turn on until the front opens
        steer = infer(front, left, right, err, self.breakpoints, self.out_sets, self.universe,
                      self.prefer if ahead else 0, math.inf if blocked else HYSTERESIS)
        if abs(steer) > self.breakpoints["f1"] * self.s_max:
            self.prefer = 1 if steer > 0 else -1  # keep turning the same way while avoiding
        frac = speed_fraction(front, approach, self.breakpoints, o.min_speed_frac, drift) if o.speed_rules else 1.0
        heading = observation.heading + steer
        if o.guard:  # departure: never step into a sensed point along the new heading (front looked along the old one)
            frac = self.guarded(frac, pts, observation.position, heading)
        return Command(
            heading=float(wrap(heading)),
            speed=None if frac >= 1.0 else frac * self.task.speed,
            info={"front": front, "left": left, "right": right, "heading_error": err, "approach": approach, "drift": drift,
                  "steer": steer, "speed_fraction": frac, "local_target": self.local is not None, "following": False,
                  "leaving": False},
        )



# ---------------------------------------------------------------------------------------------- offline tuning
#: cost terms of the tuning objective (per training scene)
COLLISION_PENALTY = 200.0
TIMEOUT_PENALTY = 100.0
REMAINING_WEIGHT = 2.0  # per metre still to go when the episode failed
CIRCLING_WEIGHT = 5.0  # per second of 10 s windows of circling in place (vulturenav.metrics.circling_windows)


def training_scenes() -> list:
    """The shipped training scenes (data/fuzzy_wdo_training/*.yaml): not the built-in scenarios."""
    from vulturenav.scenario import load_scenario

    folder = resources.files("vulturenav") / "data" / "fuzzy_wdo_training"
    return [load_scenario(str(p)) for p in sorted(Path(str(folder)).glob("*.yaml"))]


def episode_cost(ep, speed: float) -> float:
    """Path length and circling in place, plus a large penalty and the distance still to go if the target was not reached."""
    from vulturenav.metrics import circling_windows, path_length

    length = path_length(ep.trajectory) + CIRCLING_WEIGHT * ep.dt * circling_windows(ep.trajectory, ep.dt, speed)
    if ep.outcome == "reached":
        return length
    remaining = float(np.hypot(*(ep.trajectory[-1] - ep.targets[-1])))
    penalty = COLLISION_PENALTY if ep.outcome == "collision" else TIMEOUT_PENALTY
    return length + penalty + REMAINING_WEIGHT * remaining


def parameter_cost(x, scenes: list, sim_seed: int = 0) -> float:
    """The tuning objective of one parameter vector (15,): summed episode costs over the scenes."""
    from vulturenav.sim import simulate

    params = dict(zip(PARAM_NAMES, map(float, x)))
    return float(sum(episode_cost(simulate(s, FuzzyWdoPlanner(params=params), seed=sim_seed, record_infos=False),
                                  s.robot.speed) for s in scenes))


def objective(X: np.ndarray, scenes: list, sim_seed: int = 0, pool=None) -> np.ndarray:
    """The tuning objective of each parameter row of X (n, 15); rows in parallel on ``pool`` (an executor) if given."""
    rows = [np.asarray(x, float) for x in np.atleast_2d(X)]
    if pool is None:
        return np.array([parameter_cost(x, scenes, sim_seed) for x in rows])
    return np.array(list(pool.map(partial(parameter_cost, scenes=scenes, sim_seed=sim_seed), rows)))


def tune(seed: int = 0, *, pop_size: int = 12, iterations: int = 20, method: str = "wdo",
         scenes: list | None = None, out: str | Path | None = None, write: bool = True, workers: int = 1) -> dict:
    """Tune the membership functions offline by WDO on the training scenes; write and return the result.

    The result (``params`` plus how it was obtained) is written to ``out`` (default: the shipped
    data/fuzzy_wdo.json) when ``write``, whole or not at all (``vulturenav.outputs``); a missing folder
    is refused before tuning. About 13 CPU minutes with the defaults (252 evaluations of
    17 episodes); ``workers`` > 1 evaluates a population's rows in that many processes (same result).
    """
    from concurrent.futures import ProcessPoolExecutor

    from vulturenav.optim import minimize

    target = Path(out) if out else default_params_path()
    if write and not target.parent.is_dir():  # before the minutes of tuning, not after them
        raise FileNotFoundError(errno.ENOENT, "the folder to write the parameters in does not exist", str(target.parent))
    scenes = training_scenes() if scenes is None else scenes
    x0 = np.array([[DEFAULT_PARAMS[k] for k in PARAM_NAMES]])
    workers = min(int(workers), pop_size)  # a population has pop_size rows to evaluate at once
    pool = ProcessPoolExecutor(workers) if workers > 1 else None
    try:
        res = minimize(lambda X: objective(X, scenes, pool=pool), list(PARAM_BOUNDS), method=method,
                       pop_size=pop_size, iterations=iterations, seed=seed, x0=x0)
    finally:
        if pool is not None:
            pool.shutdown()
    params = dict(zip(PARAM_NAMES, (round(float(v), 6) for v in res.x)))
    result = {
        "params": params,
        "objective": float(res.fun),
        "default_objective": float(objective(x0, scenes)[0]),
        "tuning": {"method": method, "seed": seed, "pop_size": pop_size, "iterations": iterations,
                   "scenes": [s.name for s in scenes],
                   "cost": f"path length + {CIRCLING_WEIGHT:g} per second of circling windows + "
                           f"{COLLISION_PENALTY:g} per collision + {TIMEOUT_PENALTY:g} per "
                           f"timeout/give-up + {REMAINING_WEIGHT:g} x distance still to go"},
    }
    if write:
        write_params(target, result)
    return result


def write_params(path: str | Path, result: dict) -> None:
    """Write a tuning result as the parameter file, whole or not at all (a failed write keeps the file there)."""
    write_text(path, json.dumps(result, indent=2) + "\n")

"""Unit tests of the metaheuristic planner: options, the Eq. 5 cost, feasibility, memory, tracking.

Geometry is checked against shapely, an independent oracle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import LineString, MultiPoint, Point, Polygon

from vulturenav.core import Observation, SensorSpec, Task
from vulturenav.planners import PlannerOptionError, available, make_planner
from vulturenav.planners.metaheuristic import PENALTY, MetaheuristicPlanner
from vulturenav.planners.metaheuristic.sensing import Percept, Tracker, cluster_scan

VARIANTS = ("avoa", "apso", "pso", "gwo", "wdo", "grid")


def make_task(**kw) -> Task:
    """A plain task: 60 m square world, robot radius 0.5, speed 1, dt 0.5, 360° lidar of 5 m."""
    base = {
        "start": np.zeros(2), "heading": 0.0, "target": np.array([20.0, 0.0]), "target_tolerance": 0.5,
        "robot_radius": 0.5, "speed": 1.0, "dt": 0.5, "max_turn_rate": None,
        "bounds": (-30.0, -30.0, 30.0, 30.0), "sensor": SensorSpec(5.0, 360.0, 180), "max_steps": 500, "seed": 0,
    }
    base.update(kw)
    return Task(**base)


def scan_of(polygons: list[Polygon], position, heading: float, task: Task, blind: bool = False) -> Observation:
    """An observation with the ranges to the given polygons, computed by shapely (or no hits if blind)."""
    spec = task.sensor
    angles = spec.relative_angles + heading
    ranges = np.full(len(angles), spec.range)
    if not blind:
        origin = Point(position)
        for k, a in enumerate(angles):
            ray = LineString([position, (position[0] + spec.range * math.cos(a), position[1] + spec.range * math.sin(a))])
            for poly in polygons:
                inter = ray.intersection(poly.exterior)
                if not inter.is_empty:
                    ranges[k] = min(ranges[k], origin.distance(inter))
    hit = ranges < spec.range
    return Observation(step=0, t=0.0, position=np.asarray(position, float), heading=heading,
                       angles=angles, ranges=ranges, hit=hit, target=np.asarray(task.target, float))


def with_step(obs: Observation, step: int, position=None, heading=None) -> Observation:
    """The same scan content at another step (and pose)."""
    return Observation(step=step, t=step * 0.5, position=obs.position if position is None else np.asarray(position, float),
                       heading=obs.heading if heading is None else heading, angles=obs.angles,
                       ranges=obs.ranges, hit=obs.hit, target=obs.target)


def percept(p, static, moving=None, velocity=None) -> Percept:
    """A sensing result holding the given static (and moving) points."""
    static = np.asarray(static, float).reshape(-1, 2)
    rel = static - p
    none = np.zeros((0, 2))
    return Percept(static, rel, (rel * rel).sum(axis=1), none if moving is None else moving,
                   none if velocity is None else velocity, static)


# ----------------------------------------------------------------------------- registry and options
def test_every_variant_is_registered_with_a_description():
    names = dict(available())
    for v in VARIANTS:
        assert names.get(v)


def test_unknown_and_ill_typed_options_are_one_line_errors():
    with pytest.raises(PlannerOptionError, match="unknown option 'alpha4'.*alpha"):
        make_planner("avoa", {"alpha4": 1})
    with pytest.raises(PlannerOptionError, match="option 'escape'"):
        make_planner("avoa", {"escape": "teleport"})
    with pytest.raises(PlannerOptionError, match="option 'pop_size'"):
        make_planner("avoa", {"pop_size": "many"})
    pl = make_planner("avoa", {"optimizer": "no-such-method"})
    with pytest.raises(PlannerOptionError, match="optimizer"):
        pl.reset(make_task())


def test_config_lists_every_option_and_the_paper_preset_applies_table_1():
    pl = make_planner("avoa", {"preset": "paper", "alpha2": 5})
    cfg = pl.config()
    assert cfg["planner"] == "avoa" and cfg["alpha2"] == 5.0
    assert set(MetaheuristicPlanner.Options.model_fields) <= set(cfg)
    pl.reset(make_task())
    assert (pl.pop_size, pl.iterations, pl.search_bounds, pl.frame) == (10, 10, [(-5.0, 5.0)], "world")
    pl = make_planner("avoa", {"iterations": 20})
    pl.reset(make_task())
    assert (pl.pop_size, pl.iterations, pl.frame) == (10, 20, "target")


# ----------------------------------------------------------------------------- Eq. 5 against shapely
def _eq5_oracle(theta, p, goal, heading, points, r, margin, a, cap, step):
    """Eq. 5 and feasibility of one heading, computed independently with shapely."""
    p1 = (p[0] + step * math.cos(theta), p[1] + step * math.sin(theta))
    cloud = MultiPoint([tuple(q) for q in points])
    clear = min(max(Point(p1).distance(cloud) - r, 1e-3), cap)
    turn = abs((theta - heading + math.pi) % (2 * math.pi) - math.pi)
    cost = a[0] * math.dist(p1, goal) + a[1] / clear + a[2] * turn
    feasible = LineString([tuple(p), p1]).distance(cloud) >= r + margin
    return cost, feasible


@pytest.mark.parametrize("seed", range(4))
def test_population_cost_matches_eq5_and_the_swept_feasibility_oracle(seed):
    rng = np.random.default_rng(seed)
    task = make_task()
    pl = make_planner("avoa", {"alpha1": 1.3, "alpha2": 0.7, "alpha3": 0.4})
    pl.reset(task, rng)
    p = np.array([1.0, -2.0])
    pts = p + rng.uniform(-2.5, 2.5, (60, 2))
    pts = pts[np.hypot(*(pts - p).T) > 0.7]  # the robot stands clear
    obs = Observation(0, 0.0, p, 0.4, np.zeros(1), np.zeros(1), np.zeros(1, bool), task.target)
    fun = pl.cost_function(obs, task.target, percept(p, pts), False)
    offsets = np.concatenate((np.linspace(-math.pi, math.pi, 73), rng.uniform(-math.pi, math.pi, 60)))[:, None]
    costs = fun(offsets)
    o = pl.options
    for x, c in zip(offsets[:, 0], costs):
        theta = x + fun.context.search_origin
        ref, ok = _eq5_oracle(theta, p, task.target, 0.4, pts, 0.5, pl.margin,
                              (o.alpha1, o.alpha2, pl.alpha3), o.clearance_cap, 0.5)
        assert (c >= PENALTY) == (not ok)
        assert c - (0 if ok else PENALTY) == pytest.approx(ref, rel=1e-9, abs=1e-9)


def test_bounds_make_a_heading_infeasible():
    task = make_task(bounds=(-1.0, -1.0, 30.0, 30.0))
    pl = make_planner("avoa")
    pl.reset(task)
    p = np.array([-0.3, 5.0])  # 0.7 m from the left bound
    obs = Observation(0, 0.0, p, 0.0, np.zeros(1), np.zeros(1), np.zeros(1, bool), task.target)
    fun = pl.cost_function(obs, task.target, percept(p, np.zeros((0, 2))), True)
    theta = np.array([[math.pi - fun.context.search_origin], [0.0 - fun.context.search_origin]])
    c = fun(theta)
    assert c[0] >= PENALTY and c[1] < PENALTY


# ----------------------------------------------------------------------------- decisions
CORRIDOR = [  # a dead-end corridor: walls above and below, a wall across at x = 3
    Polygon([(-5, 1.0), (3.5, 1.0), (3.5, 1.4), (-5, 1.4)]),
    Polygon([(-5, -1.4), (3.5, -1.4), (3.5, -1.0), (-5, -1.0)]),
    Polygon([(3.0, -1.4), (3.5, -1.4), (3.5, 1.4), (3.0, 1.4)]),
]


@pytest.mark.parametrize("name", VARIANTS)
def test_chosen_step_is_collision_free_when_few_headings_are(name):
    task = make_task()
    pl = make_planner(name)
    pl.reset(task, np.random.default_rng(0))
    p = np.array([2.0, 0.0])  # 1 m before the dead end, 0.5 m free on either side
    obs = scan_of(CORRIDOR, p, 0.0, task)
    cmd = pl.plan(obs)
    speed = task.speed if cmd.speed is None else cmd.speed
    end = p + speed * task.dt * np.array([math.cos(cmd.heading), math.sin(cmd.heading)])
    swept = LineString([tuple(p), tuple(end)]).buffer(task.robot_radius)
    assert not any(swept.intersects(w) for w in CORRIDOR)
    info = cmd.info
    # optimised (towards the target, or an escape sub-goal: the dead end blocks the line to the target)
    assert info["mode"].startswith(("optimize", "escape")) and len(info["candidates"]) == len(info["costs"]) >= 100


def test_a_wall_seen_once_is_remembered_when_out_of_view():
    """A 120° lidar sees the whole wall twice, then looks away from it: the robot must not drive into it."""
    wall = Polygon([(3.0, -3.0), (3.4, -3.0), (3.4, 3.0), (3.0, 3.0)])
    task = make_task(sensor=SensorSpec(5.0, 120.0, 60))
    pl = make_planner("avoa")
    pl.reset(task, np.random.default_rng(1))
    p = np.zeros(2)
    first = scan_of([wall], p, 0.0, task)
    assert first.hit.any()
    pl.plan(first)
    pl.plan(with_step(first, 1))
    for k in range(2, 80):  # (the flat wall is a local minimum: the escape takes the robot round)
        away = scan_of([wall], p, math.pi, task)  # the sensor looks back: the wall is out of view
        assert k > 5 or not away.hit.any()
        cmd = pl.plan(with_step(away, k))
        speed = task.speed if cmd.speed is None else cmd.speed
        end = p + speed * task.dt * np.array([math.cos(cmd.heading), math.sin(cmd.heading)])
        assert not LineString([tuple(p), tuple(end)]).buffer(task.robot_radius).intersects(wall)
        p = end
    assert p[0] > 3.4  # and it did get round it, towards the target


def test_straight_to_the_target_when_nothing_is_sensed():
    task = make_task()
    pl = make_planner("avoa")
    pl.reset(task)
    obs = scan_of([], np.zeros(2), 1.0, task, blind=True)
    obs = Observation(0, 0.0, np.zeros(2), 1.0, obs.angles, obs.ranges, obs.hit, np.array([3.0, 4.0]))
    cmd = pl.plan(obs)
    assert cmd.heading == pytest.approx(math.atan2(4, 3)) and cmd.info["mode"] == "straight"


def test_turn_rate_limit_restricts_the_search():
    task = make_task(max_turn_rate=0.5)  # 0.25 rad per step
    pl = make_planner("avoa")
    pl.reset(task, np.random.default_rng(0))
    obs = scan_of(CORRIDOR, np.array([0.0, 0.0]), 0.0, task)
    obs = Observation(0, 0.0, obs.position, 0.0, obs.angles, obs.ranges, obs.hit, np.array([0.0, -20.0]))
    cmd = pl.plan(obs)
    assert np.all(np.abs(cmd.info["candidates"]) <= 0.25 + 1e-9)


# ----------------------------------------------------------------------------- tracking
def test_clusters_split_at_gaps_and_join_across_the_seam():
    pts = np.array([[1.0, 0.0], [1.0, 0.1], [5.0, 5.0], [5.0, 5.1], [1.0, -0.1]])
    beams = np.array([0, 1, 50, 51, 179])
    labels, k = cluster_scan(pts, beams, 180, gap=0.6, full_circle=True)
    assert k == 2 and labels[0] == labels[1] == labels[4] != labels[2] == labels[3]


def test_tracker_tells_a_moving_disc_from_a_static_wall():
    tr = Tracker((-30, -30, 30, 30), dt=0.5, gap=0.6, history_cell=0.15, gate=1.5, speed_threshold=0.25)
    wall = np.column_stack((np.full(30, 4.0), np.linspace(-3, 3, 30)))
    rng = np.random.default_rng(0)
    for k in range(6):
        ang = rng.uniform(-0.3, 0.3) + np.linspace(2.2, 4.0, 12)  # a disc's visible arc, centre moving +x
        centre = np.array([-4.0 + 0.5 * k, 0.0])
        disc = centre + 0.8 * np.column_stack((np.cos(ang), np.sin(ang)))
        pts = np.concatenate((wall[rng.permutation(30)[:25]], disc))
        pts = np.concatenate((np.sort(pts[:25], axis=0), disc))
        beams = np.concatenate((np.arange(25), 100 + np.arange(12)))
        cl = tr.update(pts, beams, 180, full_circle=True)
    assert not cl.point_moving[:25].any() and cl.point_moving[25:].all()
    v = cl.velocity[cl.labels[30]]
    assert v == pytest.approx([1.0, 0.0], abs=0.35)


# ----------------------------------------------------------------------------- sensor / kinematics variants
def test_turn_rate_limited_robot_turns_in_place_out_of_a_corner_and_reaches():
    """With 0.75 rad per step at most, the robot meets map3's corner where no reachable heading is free."""
    from vulturenav.scenario import load_scenario
    from vulturenav.sim import simulate

    sc = load_scenario("paper-map3")
    sc = sc.model_copy(update={"robot": sc.robot.model_copy(update={"max_turn_rate": 1.5})})
    ep = simulate(sc, make_planner("avoa"), seed=0)
    assert ep.outcome == "reached"
    assert any(i and i["mode"] == "turn" for i in ep.infos)


def test_a_moving_obstacle_that_left_a_180_degree_view_is_still_avoided():
    from vulturenav.scenario import load_scenario
    from vulturenav.sim import simulate

    sc = load_scenario("paper-dynamic-obstacles")
    sc = sc.model_copy(update={"sensor": sc.sensor.model_copy(update={"fov_deg": 180.0, "beams": 90})})
    for seed in (0, 1):
        assert simulate(sc, make_planner("avoa"), seed=seed).outcome == "reached"


def test_same_seed_same_episode_and_info_records_the_candidates():
    from vulturenav.sim import simulate

    a = simulate("paper-dynamic-obstacles", make_planner("avoa"), seed=3)
    b = simulate("paper-dynamic-obstacles", make_planner("avoa"), seed=3)
    assert a.to_json(timings=False) == b.to_json(timings=False)
    opt = [i for i in a.infos if i and i["mode"] == "optimize"]
    assert opt and all(len(i["candidates"]) == 100 and i["cost"] == pytest.approx(i["costs"].min()) for i in opt)


def test_a_point_already_within_the_margin_allows_moving_away_but_not_closer():
    task = make_task()
    pl = make_planner("avoa")
    pl.reset(task)
    p = np.zeros(2)
    pts = np.array([[0.55, 0.0]])  # inside r + margin (0.6), e.g. a noisy hit: the robot has not touched it
    obs = Observation(0, 0.0, p, 0.0, np.zeros(1), np.zeros(1), np.zeros(1, bool), task.target)
    fun = pl.cost_function(obs, task.target, percept(p, pts), False)
    headings = np.array([[math.pi], [math.pi / 2], [0.0], [0.3]]) - fun.context.search_origin  # away, sideways, into, towards
    c = fun(headings)
    assert c[0] < PENALTY and c[1] < PENALTY and c[2] >= PENALTY and c[3] >= PENALTY


def test_warm_up_loads_the_paper_paths_kernels_too():
    """avoa-paper's sensing (the paper's static/moving test, then static_within_reach) is compiled or loaded by
    warm_up (the session's first act, tests/conftest.py), not in its first timed plan() (12 ms measured)."""
    from vulturenav.planners.metaheuristic import planner, sensing

    planner.warm_up()
    for kernel in (sensing.static_within_reach, sensing._seam_close, sensing._paper_test):
        assert kernel.signatures, kernel.__name__

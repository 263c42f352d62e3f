"""Crowds (issue 12): slow discs are tracked as moving with their true velocity, walls stay static, the contact
horizon's fallback takes the latest predicted contact, the look-ahead beyond the horizon keeps the robot out of
spots with no way out, and generated crowds that once ended in an at-fault collision are crossed. The world's
truth (positions, velocities, the collision verdict) and shapely (tests/oracles.py) are the oracles.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from oracles import step_is_contact_free
from vulturenav.generate import generate
from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic import feasibility as feas
from vulturenav.planners.metaheuristic.sensing import LINK_BEAMS, Clusters, linked_hit_points
from vulturenav.scenario import Scenario, load_scenario
from vulturenav.sim import simulate
from vulturenav.world import World


def slow_crossing() -> Scenario:
    """A small robot's route crossed by a slow disc (0.3 m/s: 3 cm a step, less than a 0.1 m memory cell),
    beside a wall."""
    return Scenario.model_validate({
        "name": "slow-crossing", "world": {"bounds": [-2, -4, 10, 4], "dt": 0.1, "max_steps": 60},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [8, 0], "tolerance": 0.25},
        "obstacles": [{"type": "wall", "from": [-1, 1.5], "to": [9, 1.5], "thickness": 0.1},
                      {"type": "circle", "center": [3.0, -2.0], "radius": 0.3,
                       "motion": {"type": "linear", "velocity": [0.1, 0.28], "bounce": True}}]})


def test_a_slow_disc_is_tracked_as_moving_with_its_true_velocity_and_a_wall_stays_static():
    world = World(slow_crossing(), seed=0)
    planner = make_planner("avoa")
    planner.reset(world.task(), rng=world.planner_rng)
    clusters = []
    sensing, sense = planner.sensing, planner.sensing.sense

    def watched(obs):  # the tracker runs inside the compiled sense_tracked: Tracker.update on a copy shows its clusters
        tracker, p = copy.deepcopy(sensing.tracker), obs.position
        beams, pts, link = linked_hit_points(obs.hit, obs.angles, obs.ranges, p[0], p[1], obs.heading, *sensing._trig,
                                             LINK_BEAMS * sensing.beam_spacing, sensing.link_floor)
        clusters.append(tracker.update(pts, beams, len(obs.angles), sensing.full_circle, link))
        percept = sense(obs)
        for mine, theirs in zip(tracker.state, sensing.tracker.state):  # the same tracker, the same next state
            np.testing.assert_array_equal(mine, theirs)
        return percept

    sensing.sense = watched
    disc_rows, wall_speeds = [], []
    for _ in range(45):
        obs = world.observe(world.shapes())
        cmd = planner.plan(obs)
        cl = clusters[-1]
        pts = obs.position + obs.ranges[obs.hit, None] * np.column_stack((np.cos(obs.angles[obs.hit]),
                                                                         np.sin(obs.angles[obs.hit])))
        disc, truth = world.moving_circles()[0], world.movers.velocities()[0]
        for c in range(len(cl.centroids)):
            surface = pts[cl.labels == c]
            if np.abs(np.hypot(*(surface - disc[:2]).T) - disc[2]).max() < 1e-6:  # the disc's visible surface
                disc_rows.append((bool(cl.moving[c]), float(math.hypot(*(cl.velocity[c] - truth)))))
            elif np.abs(surface[:, 1] - 1.45).max() < 1e-6:  # the wall's near face
                wall_speeds.append(float(math.hypot(*cl.velocity[c])))
        if world.advance(cmd) is not None:
            break
    late = disc_rows[5:]
    assert len(late) >= 20 and len(wall_speeds) >= 20
    assert all(moving for moving, _ in late)
    assert max(err for _, err in late) < 0.03  # m/s, against the world's velocity
    assert max(wall_speeds) < 1e-9  # the wall's visible part slides with the robot; the wall does not move


def contact_steps_oracle(rel, rel_step, radius, horizon=200.0):
    """First time (steps) at which a point at ``rel`` moving by ``rel_step`` per step comes within ``radius``
    of the origin, by dense sampling."""
    tau = np.linspace(0.0, horizon, 200_001)
    d = np.hypot(rel[0] + tau * rel_step[0], rel[1] + tau * rel_step[1])
    inside = np.flatnonzero(d < radius)
    return tau[inside[0]] if len(inside) else math.inf


@pytest.mark.parametrize("seed", range(5))
def test_moving_contact_time_matches_a_sampled_oracle(seed):
    rng = np.random.default_rng(seed)
    k = 6
    rel = rng.uniform(-2, 2, (k, 2))
    rel[np.hypot(*rel.T) < 0.5] *= 3.0  # every point outside the contact radius at the start
    vel = rng.uniform(-0.1, 0.1, (k, 2))
    f = feas.Feasibility(True, np.zeros((2, 0)), np.zeros(0), rel[:, 0].copy(), rel[:, 1].copy(), vel[:, 0].copy(),
                         vel[:, 1].copy(), np.full(k, 0.24 ** 2), 10.0, 0.05, 0.0, 0.0, False, 0.0, 0.0, 0.0, 0.0)
    for heading in np.linspace(-math.pi, math.pi, 7):
        u = 0.05 * np.array([math.cos(heading), math.sin(heading)])
        got = feas.moving_contact_steps(u[0], u[1], f, 0.2 ** 2)
        want = min(contact_steps_oracle(q, v - u, 0.2) for q, v in zip(rel, vel))
        assert got == pytest.approx(want, abs=2e-3) if math.isfinite(want) else got == math.inf


def test_when_every_heading_meets_a_disc_within_the_horizon_the_latest_contact_is_taken_not_a_stop():
    """A disc 0.5 m ahead coming head-on at 1.5x the robot's speed: stopping meets it soonest."""
    f = feas.Feasibility(True, np.zeros((2, 0)), np.zeros(0), np.array([0.7, 0.7]), np.array([0.0, 0.05]),
                         np.array([-0.075, -0.075]), np.zeros(2), np.full(2, 0.24 ** 2), 10.0, 0.05, 0.0, 0.0,
                         False, 0.0, 0.0, 0.0, 0.0)

    class Fun:
        feasibility = f
        context = type("C", (), {"robot_radius": 0.2})()

        def __call__(self, X):
            return feas.PENALTY + np.abs(X[:, 0])  # every heading infeasible; Eq. 5 prefers straight ahead

    heading, _, speed, mode = feas.fallback(Fun(), 0.0, None, "optimize")
    assert mode == "optimize+evade" and speed is None
    order = feas.escape_order(np.array([heading, 0.0]), f, 0.2)
    assert order[0, 1] > order[1, 1] and order[0, 1] > order[2, 1]  # later than straight on, later than stopping
    assert abs(math.sin(heading)) > 0.7  # a swerve to the side


# generated crowds where avoa had an at-fault collision before issue 12's tracking (generation seed, scene)
ONCE_AT_FAULT = [(7, 5), (1, 19), (11, 11)]


@pytest.mark.parametrize("gen_seed,scene", ONCE_AT_FAULT)
def test_generated_crowds_once_hit_at_fault_are_crossed(gen_seed, scene):
    ep = simulate(load_scenario(generate("crowd", scene + 1, gen_seed)[scene]), make_planner("avoa"), 0,
                  record_infos=False)
    assert not any(c.avoidable for c in ep.collisions), ep.events
    assert ep.outcome == "reached", ep.events


@pytest.mark.parametrize("seed", range(3))
def test_the_look_ahead_term_follows_the_sampled_contact_time_and_infeasible_headings_keep_the_penalty(seed):
    rng = np.random.default_rng(seed)
    k, step, horizon, lookahead, weight = 5, 0.05, 10.0, 40.0, 0.2
    rel = rng.uniform(-2.5, 2.5, (k, 2))
    rel[np.hypot(*rel.T) < 0.5] *= 3.0
    vel = rng.uniform(-0.075, 0.075, (k, 2))
    f = feas.Feasibility(True, np.zeros((2, 0)), np.zeros(0), rel[:, 0].copy(), rel[:, 1].copy(), vel[:, 0].copy(),
                         vel[:, 1].copy(), np.full(k, 0.24 ** 2), horizon, step, 0.0, 0.0, False, 0.0, 0.0, 0.0, 0.0,
                         lookahead, weight)
    for heading in np.linspace(-math.pi, math.pi, 8, endpoint=False):
        u = np.array([math.cos(heading), math.sin(heading)])
        got = feas.step_cost(u[0], u[1], f)
        first = min(contact_steps_oracle(q, v - step * u, 0.24) for q, v in zip(rel, vel))
        if feas.infeasible(u[0], u[1], f):
            assert got == feas.PENALTY and first <= horizon + 1e-3
        else:
            want = weight * (1.0 - min(first, lookahead) / lookahead) ** 2
            assert got == pytest.approx(want, abs=2e-4)
    off = f._replace(lookahead=0.0)
    assert all(feas.step_cost(math.cos(h), math.sin(h), off) in (0.0, feas.PENALTY) for h in np.linspace(-3, 3, 7))


def two_discs_closing() -> Scenario:
    """Two discs at 1.3-1.5x the robot's speed converging on its route from either side (found by a random
    search over small crowds, searched again after the 256 x 256 plan grid came in, which changed the
    escape's moves in the first scene found: with the 1 s horizon alone the robot waits until both are close, then has no way out)."""
    return Scenario.model_validate({
        "name": "two-discs-closing", "world": {"bounds": [-2, -5, 10, 5], "dt": 0.1, "max_steps": 400},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [8, 0], "tolerance": 0.25},
        "obstacles": [{"type": "circle", "center": [4.68, 2.94], "radius": 0.3,
                       "motion": {"type": "linear", "velocity": [-0.392, -0.558], "bounce": True}},
                      {"type": "circle", "center": [3.82, -3.44], "radius": 0.33,
                       "motion": {"type": "linear", "velocity": [0.182, 0.704], "bounce": True}}]})


def contact_free_steps(ep) -> list[bool]:
    """Per step, whether the robot's swept disc keeps clear of every disc (shapely oracle, true positions)."""
    r, radii = 0.2, ep.obstacle_radii
    return [step_is_contact_free(ep.poses[i, :2], ep.poses[i + 1, :2], r,
                                 movers=[(ep.obstacles[i, j], ep.obstacles[i + 1, j], radii[j]) for j in range(len(radii))])
            for i in range(ep.steps)]


def test_discs_closing_beyond_the_contact_horizon_are_avoided_before_the_robot_is_boxed_in():
    scene = two_discs_closing()
    before = simulate(scene, make_planner("avoa", {"contact_lookahead": 0.0}), 0, record_infos=False)
    assert before.outcome == "collision" and before.collisions[-1].avoidable is False
    p0 = before.poses[-2, :2]  # boxed in: from the last step's start no command is safe
    shift = before.obstacles[-2] - before.obstacles[-3]  # each disc's true motion over a step (after its bounces)
    movers = [(c, c + d, ob.radius) for c, d, ob in zip(before.obstacles[-2], shift, scene.obstacles)]
    ends = [p0] + [p0 + 0.05 * np.array([math.cos(h), math.sin(h)]) for h in np.linspace(-math.pi, math.pi, 73)]
    assert not any(step_is_contact_free(p0, p1, 0.2, movers=movers) for p1 in ends)
    after = simulate(scene, make_planner("avoa"), 0, record_infos=False)
    assert after.outcome == "reached" and not after.collisions, after.events
    assert all(contact_free_steps(after))


@pytest.mark.parametrize(("speed", "distance", "options"), [
    (0.5, 1.0, {"clearance_cap": 0.05, "contact_lookahead": 0.0}),  # a small cap: reach is ~one robot radius
    (3.0, 3.0, {"contact_lookahead": 0.0}),  # a fast robot: it covers more than the cap within the horizon
    (0.5, 1.0, {}),
])
def test_sensing_keeps_every_moving_point_the_hard_contact_test_must_see(speed, distance, options):
    """A point ``distance`` ahead, moving at 0.5 m/s towards a robot driving at it, comes within r + margin
    within the 1 s horizon; sensing's window of moving points keeps it (whatever reach is: it was cut at
    reach + |v| · horizon, which misses what the robot's own motion brings within contact), so the
    straight-ahead heading is infeasible."""
    scen = Scenario.model_validate({
        "name": "head-on", "world": {"bounds": [-5, -5, 15, 5], "dt": 0.1, "max_steps": 10},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": speed},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [10, 0], "tolerance": 0.25}, "obstacles": []})
    # the tracker's verdict is injected through Tracker.update, which sense() calls on the paper's path (tracking
    # off); with tracking on, the tracker runs inside the compiled sensing.sense_tracked
    planner = make_planner("avoa", {**options, "tracking": False})
    planner.reset(World(scen, seed=0).task())
    beams = 720
    angles = np.linspace(-math.pi, math.pi, beams, endpoint=False)
    ranges = np.full(beams, 5.0)
    hit = np.zeros(beams, bool)
    ahead = int(np.argmin(np.abs(angles)))
    hit[ahead], ranges[ahead] = True, distance / math.cos(angles[ahead])  # a point on the x axis
    obs = type("Obs", (), {"position": np.zeros(2), "heading": 0.0, "step": 0, "angles": angles,
                           "ranges": ranges, "hit": hit, "target": np.array([10.0, 0.0])})()
    vel = np.array([[-0.5, 0.0]])

    # the tracker's verdict: one cluster, every point moving at 0.5 m/s towards the robot
    planner.sensing.tracker.update = lambda points, *a, **k: Clusters(
        np.zeros(len(points), np.intp), points.mean(axis=0)[None], vel, np.ones(1, bool), np.ones(len(points), bool))
    percept = planner.sensing.sense(obs)
    assert len(percept.moving) == 1
    f = planner.cost_function(obs, np.array([10.0, 0.0]), percept, near_bounds=False).feasibility
    assert feas.infeasible(1.0, 0.0, f)  # the relative motion over the horizon comes within r + margin


def test_a_lane_beside_a_faster_disc_wide_enough_for_the_robot_but_not_its_margin_is_squeezed_through():
    """A corridor whose only lane beside two head-on discs (0.62 m/s, faster than the robot) is 0.425 m: wide enough
    for the 0.4 m robot, not with its 0.04 m margin from the wall. Fleeing cannot outrun the disc (an at-fault
    collision before the squeeze); the fallback keeps a quarter of the margin and passes, clear of the walls."""
    import shapely
    from shapely.geometry import LineString
    from shapely.ops import unary_union

    from oracles import static_shapes
    from test_planner_safety import MarginRecorder

    scen = load_scenario({
        "name": "squeeze", "world": {"bounds": [-2, -1.5, 12, 1.5], "dt": 0.1, "max_steps": 600},
        "robot": {"start": [0, 0.9], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [10, 0.9], "tolerance": 0.25},
        "obstacles": [{"type": "wall", "from": [-2, 1.2], "to": [12, 1.2], "thickness": 0.1},
                      {"type": "wall", "from": [-2, -1.2], "to": [12, -1.2], "thickness": 0.1},
                      {"type": "circle", "center": [6, 0.48], "radius": 0.245,
                       "motion": {"type": "linear", "velocity": [-0.62, 0], "bounce": False}},
                      {"type": "circle", "center": [6, -0.31], "radius": 0.5,
                       "motion": {"type": "linear", "velocity": [-0.62, 0], "bounce": False}}]})
    walls = unary_union(static_shapes(scen))
    margin = 0.2 * 0.2  # the default safety margin for r = 0.2 m
    for seed in range(2):
        rec = MarginRecorder(make_planner("avoa"))
        ep = simulate(scen, rec, seed)
        assert ep.outcome == "reached", (seed, ep.outcome, ep.collisions)
        squeezed = [k for k, i in enumerate(ep.infos) if i and "+squeeze" in i["mode"]]  # "+squeeze+seq" too
        assert squeezed and all(rec.margins[k] == feas.SQUEEZE_SHARE * margin for k in squeezed)
        path = ep.trajectory[:, :2]
        clearance = min(walls.distance(LineString(path[k:k + 2])) for k in range(len(path) - 1))  # whole steps
        assert clearance >= 0.2 + feas.SQUEEZE_SHARE * margin - 1e-6  # a quarter of the margin kept along every step
        checked = 0
        for k in squeezed:  # the static guarantee against the sensed wall points, at the margin the step kept
            hits = np.asarray(rec.scans[k]).reshape(-1, 2)
            hits = hits[shapely.distance(walls, shapely.points(hits)) < 1e-6]
            need = np.minimum(0.2 + rec.margins[k], np.hypot(*(hits - path[k]).T))
            assert np.all(shapely.distance(LineString(path[k:k + 2]), shapely.points(hits)) >= need - 1e-9), k
            checked += len(hits)
        assert checked

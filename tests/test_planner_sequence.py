"""The sequence look-ahead (option ``sequence``, planners/metaheuristic/sequence.py; issue 12, crowd part): a corridor
whose two head-on discs leave one lane is crossed by stepping into that lane before they arrive, where the one-step
ranking flees and is caught (at fault); the plan search agrees with a sampled oracle; no moving point, no change.
The world's truth (its collision verdict) and shapely (tests/oracles.py) are the oracles.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString
from shapely.ops import unary_union

from oracles import static_shapes
from test_planner_safety import RADIUS, MarginRecorder, _scene, clutter
from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic import feasibility as feas
from vulturenav.planners.metaheuristic import sequence as seq
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate


def disc(x: float, y: float, r: float, vx: float) -> dict:
    """A disc driving along the corridor at ``vx``."""
    return {"type": "circle", "center": [x, y], "radius": r,
            "motion": {"type": "linear", "velocity": [vx, 0.0], "bounce": False}}


def abreast():
    """A 2.4 m corridor (walls' surfaces at ±1.15 m); two discs abreast come head-on, faster than the robot
    (0.57 and 0.68 m/s against 0.5): between them 0.31 m, above the upper one 0.39 m (the robot is 0.4 m wide), below
    the lower one 0.56 m: the only lane, which the robot must reach before they do and stay in while they pass."""
    return load_scenario({
        "name": "corridor-abreast", "world": {"bounds": [-2, -1.5, 12, 1.5], "dt": 0.1, "max_steps": 400},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [9, 0], "tolerance": 0.25},
        "obstacles": [{"type": "wall", "from": [-2, 1.2], "to": [12, 1.2], "thickness": 0.1},
                      {"type": "wall", "from": [-2, -1.2], "to": [12, -1.2], "thickness": 0.1},
                      disc(4.75, -0.37, 0.22, -0.57), disc(5.47, 0.46, 0.30, -0.68)]})


@pytest.mark.parametrize("seed", [2, 3])
def test_two_discs_abreast_in_a_corridor_are_let_pass_from_the_one_free_lane(seed):
    scen = abreast()
    before = simulate(scen, make_planner("avoa", {"sequence": False}), seed)
    assert before.outcome == "collision" and before.collisions[-1].avoidable  # the one-step ranking: at fault
    rec = MarginRecorder(make_planner("avoa", {"sequence": True}))
    ep = simulate(scen, rec, seed)
    assert ep.outcome == "reached", (ep.outcome, ep.collisions)
    switched = [k for k, i in enumerate(ep.infos) if "+seq" in i["mode"]]
    assert switched
    path = ep.trajectory[:, :2]
    passing = int(np.argmin(np.abs(ep.obstacles[:, 0, 0] - path[:, 0])))  # the lower disc beside the robot
    assert path[passing, 1] < -0.37 - 0.22 - 0.2  # in the lane below it
    walls = unary_union(static_shapes(scen))
    for k in switched:  # the static guarantee: no switched step comes nearer a sensed wall point than r + margin
        hits = np.asarray(rec.scans[k]).reshape(-1, 2)
        hits = hits[shapely.distance(walls, shapely.points(hits)) < 1e-6]
        need = np.minimum(0.2 + rec.margins[k], np.hypot(*(hits - path[k]).T))
        assert np.all(shapely.distance(LineString(path[k:k + 2]), shapely.points(hits)) >= need - 1e-9), k


def test_without_moving_points_the_sequence_option_changes_no_decision():
    scen = load_scenario("paper-map3")
    a = simulate(scen, make_planner("avoa", {"sequence": False}), 0, max_steps=150, record_infos=False)
    b = simulate(scen, make_planner("avoa", {"sequence": True}), 0, max_steps=150, record_infos=False)
    np.testing.assert_array_equal(a.commands, b.commands)
    np.testing.assert_array_equal(a.poses, b.poses)


def _sampled_first_contact(points, velocities, contact_sq, statics, static_sq, box, moves, horizon):
    """The first sampled time (steps, 1/20 of a step apart; ``horizon`` if none) at which the robot following
    ``moves`` ((velocity per step, duration) pieces, the last held) comes within contact of a point or leaves
    ``box`` (x_lo, y_lo, x_hi, y_hi, offsets)."""
    t = np.arange(0.0, horizon, 0.05)
    pos = np.zeros((len(t), 2))
    start, at = 0.0, np.zeros(2)
    for (w, dur) in moves:
        inside = t >= start
        pos[inside] = at + np.outer(t[inside] - start, w)
        at, start = at + np.asarray(w) * dur, start + dur
    out = (pos[:, 0] < box[0]) | (pos[:, 0] > box[2]) | (pos[:, 1] < box[1]) | (pos[:, 1] > box[3])
    for q, v, c in zip(points, velocities, contact_sq):
        d = q + np.outer(t, v) - pos
        out |= (d * d).sum(axis=1) < c
    for q, c in zip(statics, static_sq):
        d = q - pos
        out |= (d * d).sum(axis=1) < c
    return float(t[np.argmax(out)]) if out.any() else horizon


@pytest.mark.parametrize("case", range(6))
def test_a_switched_first_move_has_a_plan_the_sampled_oracle_finds_clear_and_the_kept_choice_has_none(case):
    """Discs coming head-on (cases 0-3) or driving away faster than the robot (4, 5: the goal heading held is clear,
    and kept)."""
    g = np.random.default_rng(case)
    sign = -1.0 if case < 4 else 1.0
    s, r_eff, H = 0.05, 0.24, 60
    # a corridor's walls as static points 0.1 m apart, discs' fronts as moving points coming head-on
    xs = np.arange(-1.5, 1.55, 0.1)
    statics = np.concatenate([np.c_[xs, np.full_like(xs, 1.15)], np.c_[xs, np.full_like(xs, -1.15)]])
    pts, vel = [], []
    for _ in range(2):
        cx, cy, rad, v = g.uniform(1.5, 2.5), g.uniform(-0.6, 0.6), g.uniform(0.2, 0.3), sign * g.uniform(0.055, 0.075)
        for a in np.linspace(math.pi - 1.2, math.pi + 1.2, 9):
            pts.append((cx + rad * math.cos(a), cy + rad * math.sin(a)))
            vel.append((v, 0.0))
    pts, vel = np.array(pts), np.array(vel)
    contact = np.minimum(r_eff ** 2, (pts ** 2).sum(axis=1) * (1 - 1e-9))
    f = feas.feasibility(True, np.zeros((2, 1)), np.zeros((0, 2)), np.zeros(0), pts, vel / 0.1, np.zeros(2), 0.1, s,
                         r_eff, 10, None, statics)  # every wall point also as a hit: the swept step's test
    bounds = (-2.0, -1.5, 12.0, 1.5)
    box = (bounds[0] + r_eff, bounds[1] + r_eff, bounds[2] - r_eff, bounds[3] - r_eff)
    static_sq = np.minimum(r_eff ** 2, (statics ** 2).sum(axis=1) * (1 - 1e-9))
    firsts, commit = seq.durations(0.1)
    plans = seq.look_ahead(f, statics, (statics ** 2).sum(axis=1), np.array([9.0, 0.0]), 0.0, 1.0, r_eff, bounds, H,
                           firsts, commit)

    held = _sampled_first_contact(pts, vel, contact, statics, static_sq, box, [(s * np.array([1.0, 0.0]), H)], H)
    assert plans.kept_contact >= min(held, H) - 0.05  # the one-step choice held is one of its plans
    if plans.switched:
        assert plans.contact >= H and plans.kept_contact < H
        assert not feas.static_infeasible(math.cos(plans.heading), math.sin(plans.heading), f) or plans.fraction == 0
        seconds = [np.zeros(2)] + [s * np.array([math.cos(a), math.sin(a)]) for a in np.linspace(0, 2 * math.pi, 25)]
        w = s * plans.fraction * np.array([math.cos(plans.heading), math.sin(plans.heading)])
        clear = any(_sampled_first_contact(pts, vel, contact, statics, static_sq, box, [(w, T1), (b, H)], H) >= H - 0.05
                    for T1 in list(firsts) + sorted(set(range(1, H, 2)) - set(firsts)) for b in seconds)
        assert clear  # a plan of the chosen first move the oracle finds clear
    else:
        assert plans.heading == 0.0 and plans.fraction == 1.0 and plans.kept_contact >= H
    assert plans.switched == (case < 4)


# ---------------------------------------------------------------- review13: properties of the search itself

R_EFF = 0.24


@st.composite
def search_inputs(draw):
    """A step's look-ahead inputs: the robot somewhere in a box, dense static points around it (some nearer than
    r + margin), discs' fronts as moving points at random velocities, a one-step choice at any heading and speed
    fraction, any dt."""
    g = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    dt = draw(st.sampled_from([0.02, 0.1, 0.5]))
    s = 0.5 * dt
    p = g.uniform(-1.0, 1.0, 2)
    bounds = (-1.6, -1.6, 1.6, 1.6)
    n = draw(st.integers(0, 40))  # points of a short wall or a post, some nearer than r + margin
    ang, rad = g.uniform(0, 2 * math.pi, n), g.uniform(0.1, 0.6, n)
    statics = p + np.c_[rad * np.cos(ang), rad * np.sin(ang)]
    movers, vel = [], []
    for _ in range(draw(st.integers(1, 4))):  # discs coming at the robot from 1-2.5 m, 0.3-1 m/s, or anyhow
        c = p + g.uniform(1.0, 2.5) * np.array([math.cos(a := g.uniform(0, 2 * math.pi)), math.sin(a)])
        v = (p - c) / np.hypot(*(p - c)) * g.uniform(0.3, 1.0) if g.random() < 0.7 else g.uniform(-1.0, 1.0, 2)
        for a in np.linspace(0, 2 * math.pi, 12, endpoint=False):
            movers.append(c + 0.25 * np.array([math.cos(a), math.sin(a)]))
            vel.append(v)
    heading = draw(st.floats(-math.pi, math.pi))
    fraction = draw(st.sampled_from([1.0, 0.5, 0.25, 0.0]))
    return dt, s, p, bounds, statics, np.array(movers), np.array(vel), heading, fraction


@settings(max_examples=150, deadline=None, derandomize=True)
@given(search_inputs())
def test_a_switched_move_keeps_the_swept_step_test_against_every_static_point_and_the_bounds(inputs):
    """Guarantee 1 through the look-ahead, for any one-step choice (shapely the oracle): a switched first move at
    speed keeps min(r + margin, its distance) from every static point, this scan's hits (all of them) as well as
    the remembered points (half of them: the plans see only these), and ends inside the bounds shrunk by r + margin."""
    dt, s, p, bounds, statics, movers, vel, heading, fraction = inputs
    f = feas.feasibility(True, np.zeros((2, 0)), np.zeros((0, 2)), np.zeros(0), movers, vel, p, dt, s, R_EFF, 10,
                         bounds if feas.near_bounds(p, bounds, s, R_EFF) else None, statics)
    offsets = (statics - p)[np.random.default_rng(n := len(statics)).random(n) < 0.5]  # the remembered ones: not all
    firsts, commit = seq.durations(dt)
    H = math.ceil(seq.HORIZON_SHARE * math.ceil(4.0 / dt - 1e-9))
    plans = seq.look_ahead(f, offsets, (offsets ** 2).sum(axis=1), np.array([3.0, 0.0]) - p, heading, fraction, R_EFF,
                           bounds, H, firsts, commit)
    assert plans.evaluations <= seq.BUDGET + len(movers) + 2 * len(offsets)
    event("switched" if plans.switched else "kept")
    if not plans.switched or plans.fraction == 0.0:
        return
    end = p + s * plans.fraction * np.array([math.cos(plans.heading), math.sin(plans.heading)])
    path = LineString([p, end])
    need = np.minimum(R_EFF, np.hypot(*(statics - p).T))
    assert np.all(shapely.distance(path, shapely.points(statics)) >= need - 1e-9)
    lo, hi = np.array(bounds[:2]) + R_EFF, np.array(bounds[2:]) - R_EFF
    assert not f.check_bounds or (np.all(end >= lo - 1e-12) and np.all(end <= hi + 1e-12))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(cx=st.floats(-3, 3), cy=st.floats(0.5, 3), radius=st.floats(0.1, 0.5), beams=st.sampled_from([360, 720, 2000]),
       zx=st.floats(-4, 4), zy=st.floats(-4, 4))
def test_thinning_keeps_a_discs_outermost_points_so_a_path_clear_of_the_kept_ones_is_clear_of_all(cx, cy, radius, beams,
                                                                                                 zx, zy):
    """A disc's sensed front (the points a 360-degree lidar at the origin sees, in beam order), thinned: from any
    robot position at least 0.2 m from every point, the nearest kept point is at most 1 cm farther than the nearest
    point (it was up to THIN farther beside the disc, where its outermost points had been dropped)."""
    a = np.linspace(-math.pi, math.pi, beams, endpoint=False)
    disc_ = shapely.Point(cx, cy).buffer(radius, 256)
    rays = [LineString([(0, 0), (10 * math.cos(t), 10 * math.sin(t))]).intersection(disc_) for t in a]
    front = [min(r.coords, key=lambda q: q[0] ** 2 + q[1] ** 2) for r in rays if not r.is_empty]
    pts = np.array(front)
    if len(pts) < 2:
        return
    zero, c2 = np.zeros(len(pts)), np.full(len(pts), R_EFF ** 2)
    keep = seq._thin(pts[:, 0], pts[:, 1], zero, zero, c2, seq.THIN)
    z = np.array([zx, zy])
    nearest = np.hypot(*(pts - z).T).min()
    if nearest < 0.2:
        return
    assert np.hypot(*(pts[keep] - z).T).min() <= nearest + 0.01


@pytest.mark.parametrize("case", ["10000 movers", "10000 movers and statics", "tiny dt", "huge dt", "60 s", "huge speeds"])
def test_the_work_is_bounded_by_the_budget_whatever_the_input(case):
    """Thousands of points (spread so that thinning keeps them), dt from 1 ms to 5 s, the look-ahead at its 60 s
    bound, discs at 1e6 m/s: no evaluation begun past BUDGET, and a finite answer."""
    g = np.random.default_rng(1)
    nm, ns = (10_000, 0) if case == "10000 movers" else (10_000, 10_000) if case == "10000 movers and statics" else (500, 500)
    dt = {"tiny dt": 0.001, "huge dt": 5.0}.get(case, 0.1)
    speed = 1e6 if case == "huge speeds" else 1.0
    s = 0.5 * dt
    a, rr = g.uniform(0, 2 * math.pi, nm), g.uniform(1.0, 5.0, nm)
    movers = np.c_[rr * np.cos(a), rr * np.sin(a)]
    vel = -movers / rr[:, None] * speed
    statics = g.uniform(-5, 5, (ns, 2))
    statics = statics[np.hypot(*statics.T) > 0.5]
    f = feas.feasibility(True, np.zeros((2, 0)), np.zeros((0, 2)), np.zeros(0), movers, vel, np.zeros(2), dt, s, R_EFF,
                         10, None, statics)
    lookahead = math.ceil((60.0 if case == "60 s" else 4.0) / dt - 1e-9)
    H = math.ceil(seq.HORIZON_SHARE * lookahead)
    plans = seq.look_ahead(f, statics, (statics ** 2).sum(axis=1), np.array([9.0, 0.0]), 0.0, 1.0, R_EFF,
                           (-50, -50, 50, 50), H, *seq.durations(dt))
    assert plans.evaluations <= seq.BUDGET + nm + 2 * len(statics)
    assert math.isfinite(plans.heading) and 0.0 <= plans.fraction <= 1.0


@st.composite
def clutter_with_movers(draw):
    """test_planner_safety's random dense clutter (any noise) with 2-4 discs crossing it at 0.3-0.8 m/s."""
    d = draw(clutter())
    w, h = d["world"]["bounds"][2:]
    for _ in range(draw(st.integers(2, 4))):
        c = [draw(st.floats(1.0, w - 1.0)), draw(st.floats(0.3, h - 0.3))]
        a, v = draw(st.floats(-math.pi, math.pi)), draw(st.floats(0.3, 0.8))
        d["obstacles"].append({"type": "circle", "center": c, "radius": draw(st.floats(0.1, 0.25)),
                               "motion": {"type": "linear", "velocity": [v * math.cos(a), v * math.sin(a)],
                                          "bounce": True}})
    return d


@settings(max_examples=15, deadline=None, derandomize=True, phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(scene=clutter_with_movers(), seed=st.integers(0, 2**16))
def test_with_movers_in_dense_clutter_no_step_comes_nearer_a_sensed_static_point(scene, seed):
    """Guarantee 1 on executed trajectories with the look-ahead on (the default): every step's segment keeps
    min(r + margin, distance) from each hit of its scan on a static obstacle (shapely: hits on a mover excluded).
    The small worlds' discs make the look-ahead switch often: with episode seed 0 the first 8 drawn switched 187 of their 708 steps."""
    sc = _scene(scene)
    if sc is None:
        return
    rec = MarginRecorder(make_planner("avoa"))
    ep = simulate(sc, rec, seed)
    statics = unary_union(static_shapes(sc))
    tol = 1e-6 + 5.0 * sc.sensor.noise_std
    path = ep.trajectory[:, :2]
    for k in range(min(len(rec.scans), len(path) - 1)):
        hits = np.asarray(rec.scans[k]).reshape(-1, 2)
        hits = hits[shapely.distance(statics, shapely.points(hits)) <= tol]
        need = np.minimum(RADIUS + rec.margins[k], np.hypot(*(hits - path[k]).T))
        assert np.all(shapely.distance(LineString(path[k:k + 2]), shapely.points(hits)) >= need - 1e-9), k



def test_the_papers_method_has_no_sequence_look_ahead_whatever_the_option():
    """avoa-paper (every layer of ours off, feasibility with it) decides alike with the option on or off, among movers."""
    a = simulate("paper-dynamic-obstacles", make_planner("avoa-paper", {"sequence": True}), 1, max_steps=150)
    b = simulate("paper-dynamic-obstacles", make_planner("avoa-paper", {"sequence": False}), 1, max_steps=150)
    np.testing.assert_array_equal(a.commands, b.commands)
    assert not any("+seq" in (i or {}).get("mode", "") for i in a.infos)


@pytest.mark.parametrize("q, w, want", [
    ((1.0, 0.0), (0.0, 0.0), math.inf),  # no relative motion, outside: never
    ((0.1, 0.0), (0.0, 0.0), 0.0),  # already within: now, whatever the motion
    ((0.1, 0.0), (-1.0, 0.0), 0.0),
    ((1.0, 0.24), (1.0, 0.0), 1.0),  # tangent: the closest approach is exactly the radius, at t = 1
    ((1.0, 0.24 + 1e-9), (1.0, 0.0), math.inf),  # grazing outside
    ((1.0, 0.0), (-1.0, 0.0), math.inf),  # moving apart
    ((1.0, 0.0), (2.0, 0.0), (1.0 - 0.24) / 2.0),  # head-on
    ((1.0, 0.0), (1e-12, 0.0), math.inf),  # relative motion below 1e-9 per unit: none
])
def test_the_closed_form_contact_time_at_its_edge_cases(q, w, want):
    """feasibility.contact_time (the plans' kernel) where the quadratic degenerates; the plans' box exit time too."""
    got = feas.contact_time(q[0], q[1], w[0], w[1], 0.24 ** 2)
    assert got == pytest.approx(want, abs=1e-9) if math.isfinite(want) else got == math.inf
    box = (-1.0, -1.0, 1.0, 1.0)
    assert seq._bounds_time(0.0, 0.0, 0.0, 0.0, *box) == math.inf  # at rest inside: never leaves
    assert seq._bounds_time(1.5, 0.0, -1.0, 0.0, *box) == 0.0  # outside already: now
    assert seq._bounds_time(0.5, 0.5, 0.25, -1.0, *box) == pytest.approx(1.5)  # the first wall it crosses (y_lo)

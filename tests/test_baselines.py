"""The literature baselines: fuzzy-wdo, dwa, apf, tangentbug (issue 5).

Acceptance runs over seeds 0-29 on the built-in scenarios, reproducibility, option errors, and
unit checks of the scan helpers and the vectorised fuzzy inference.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from vulturenav.core import Command, Observation, SensorSpec, Task
from vulturenav.planners import PlannerOptionError, _scan, dwa, fuzzy_wdo, make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

SEEDS = range(30)
BASELINES = ("fuzzy-wdo", "dwa", "apf", "tangentbug")
STATIC_MAPS = ("paper-map1", "paper-map2", "paper-map3", "paper-map4", "paper-map5")
DOCS = Path(__file__).resolve().parents[1] / "docs" / "baselines.md"


@pytest.fixture(scope="module")
def scenarios():
    """The built-in scenarios, loaded once."""
    return {name: load_scenario(name) for name in (*STATIC_MAPS, "paper-dynamic-obstacles", "paper-dynamic-target")}


def outcomes(scenario, planner: str, seeds=SEEDS, **options) -> list[str]:
    """The outcome of each seed's episode."""
    return [simulate(scenario, make_planner(planner, options), seed=s, record_infos=False).outcome for s in seeds]


# ---------------------------------------------------------------------------------------------- acceptance
@pytest.mark.slow
@pytest.mark.parametrize("name", STATIC_MAPS)
def test_tangentbug_reaches_every_static_builtin(scenarios, name):
    got = outcomes(scenarios[name], "tangentbug")
    assert got == ["reached"] * len(SEEDS), f"{name}: {got}"


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["dwa", "fuzzy-wdo"])
@pytest.mark.parametrize("name", ["paper-map1", "paper-map2"])
def test_no_collision_on_map1_map2(scenarios, planner, name):
    got = outcomes(scenarios[name], planner)
    assert "collision" not in got, f"{planner} on {name}: {got}"


def documented_apf_map3_outcome() -> str:
    """The outcome docs/baselines.md states for apf on paper-map3 (the line 'APF on paper-map3: `...`')."""
    m = re.search(r"APF on paper-map3:\s*`(\w+)`", DOCS.read_text())
    assert m, "docs/baselines.md must state the apf outcome on paper-map3"
    return m.group(1)


@pytest.mark.slow
def test_apf_on_map3_ends_as_documented(scenarios):
    expected = documented_apf_map3_outcome()
    got = outcomes(scenarios["paper-map3"], "apf")
    assert got == [expected] * len(SEEDS)


def test_apf_without_trap_detector_times_out_on_map3(scenarios):
    ep = simulate(scenarios["paper-map3"], make_planner("apf", {"detect_trap": False}), seed=0, record_infos=False)
    assert ep.outcome == "timeout"


# ---------------------------------------------------------------------------------------------- reproducibility, options
@pytest.mark.parametrize("planner", BASELINES)
def test_reproducible_with_a_seed(scenarios, planner):
    sc = scenarios["paper-dynamic-target"]
    a = simulate(sc, make_planner(planner), seed=3).to_json(timings=False)
    b = simulate(sc, make_planner(planner), seed=3).to_json(timings=False)
    assert a == b


@pytest.mark.parametrize("planner", BASELINES)
def test_reproducible_on_a_random_dynamic_scene(planner):
    sc = load_scenario({
        "name": "random-movers", "world": {"bounds": [0, 0, 20, 20], "dt": 0.5, "max_steps": 60},
        "robot": {"start": [1, 1]}, "target": {"position": [18, 18]},
        "obstacles": [{"type": "random_circles", "count": 5, "radius": [0.5, 1.0], "region": [5, 5, 15, 15],
                       "speed": [0.2, 0.6]}],
    })
    runs = [simulate(sc, make_planner(planner), seed=s).to_json(timings=False) for s in (7, 7, 8)]
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]  # the seed does change the random scene


@pytest.mark.parametrize("planner", BASELINES)
def test_unknown_option_is_one_clear_line(planner):
    with pytest.raises(PlannerOptionError) as err:
        make_planner(planner, {"no_such_option": 1})
    msg = str(err.value)
    assert planner in msg and "no_such_option" in msg and "\n" not in msg


@pytest.mark.parametrize(
    "planner, options, field",
    [("dwa", {"v_samples": 1}, "v_samples"), ("apf", {"influence": -1}, "influence"),
     ("tangentbug", {"margin": "wide"}, "margin"), ("fuzzy-wdo", {"side_deg": 200}, "side_deg")],
)
def test_bad_option_value_names_the_field(planner, options, field):
    with pytest.raises(PlannerOptionError, match=field):
        make_planner(planner, options)


def test_close_option_name_gets_a_hint():
    with pytest.raises(PlannerOptionError, match="did you mean 'horizon'"):
        make_planner("dwa", {"horizn": 1.0})


def test_missing_params_file_is_an_option_error(tmp_path):
    with pytest.raises(PlannerOptionError, match="params_file"):
        make_planner("fuzzy-wdo", {"params_file": str(tmp_path / "none.json")})


def test_options_change_behaviour(scenarios):
    sc = scenarios["paper-map2"]
    a = simulate(sc, make_planner("dwa"), seed=0, max_steps=40)
    b = simulate(sc, make_planner("dwa", {"max_speed": 0.5}), seed=0, max_steps=40)
    assert not np.allclose(a.trajectory, b.trajectory)


# ---------------------------------------------------------------------------------------------- behaviours
def test_tangentbug_gives_up_when_the_target_is_enclosed():
    sc = load_scenario({
        "name": "enclosed", "world": {"bounds": [0, 0, 30, 30], "dt": 0.5, "max_steps": 600},
        "robot": {"start": [3, 15]}, "target": {"position": [20, 15]},
        "obstacles": [  # a closed box of walls around the target
            {"type": "wall", "from": [16, 11], "to": [24, 11]}, {"type": "wall", "from": [24, 11], "to": [24, 19]},
            {"type": "wall", "from": [24, 19], "to": [16, 19]}, {"type": "wall", "from": [16, 19], "to": [16, 11]},
        ],
    })
    ep = simulate(sc, make_planner("tangentbug"), seed=0)
    assert ep.outcome == "gave_up"
    assert any(i and i.get("mode") == "follow" for i in ep.infos)  # it went round the box first


def test_dwa_speed_stays_within_limits(scenarios):
    ep = simulate(scenarios["paper-map2"], make_planner("dwa"), seed=0, max_steps=80)
    assert np.all(ep.commands[:, 1] >= 0) and np.all(ep.commands[:, 1] <= 1.0 + 1e-12)


class _StraightDwa(dwa.DwaPlanner):
    """The DWA step evaluated the straightforward way: every arc rolled out, queried and scored."""

    def rollout(self, obs, v, w):
        dt = self.task.dt
        k = max(1, round(self.options.horizon / dt))
        theta = obs.heading + w[:, None] * dt * np.arange(1, k + 1)
        ends = obs.position + np.cumsum((v[:, None, None] * dt) * _scan.unit(theta), axis=1)
        starts = np.concatenate((np.broadcast_to(obs.position, (len(v), 1, 2)), ends[:, :-1]), axis=1)
        mids = 0.5 * (starts + ends)
        return np.concatenate((starts[:, :1], np.stack((mids, ends), axis=2).reshape(len(v), 2 * k, 2)), axis=1), theta[:, -1]

    def nearest(self, samples, tree):
        """The nearest-point distances by scipy's kd-tree (the planner's own grid kernel is checked against it)."""
        if tree is None:
            return np.full(samples.shape[:-1], np.inf)
        d, _ = tree.query(samples.reshape(-1, 2), k=1, distance_upper_bound=self.safety_radius())
        return d.reshape(samples.shape[:-1])

    def arc_distance(self, obs, v, w, tree):
        cap = self.options.distance_cap
        s = np.arange(1, int(np.ceil(cap / dwa.ARC_STEP)) + 1) * dwa.ARC_STEP
        kappa = np.where(v > 1e-9, w / np.maximum(v, 1e-9), 0.0)[:, None]
        th = obs.heading + kappa * s
        small = np.abs(kappa) < 1e-6
        safe_k = np.where(small, 1.0, kappa)
        dx = np.where(small, s * np.cos(obs.heading), (np.sin(th) - np.sin(obs.heading)) / safe_k)
        dy = np.where(small, s * np.sin(obs.heading), (np.cos(obs.heading) - np.cos(th)) / safe_k)
        blocked = self.nearest(obs.position + np.stack((dx, dy), axis=-1), tree) < self.task.robot_radius + self.options.margin
        first = np.where(blocked.any(axis=1), np.argmax(blocked, axis=1), len(s))
        return np.where(v > 1e-9, np.where(first < len(s), np.concatenate(([0.0], s))[first], cap), 0.0)

    def plan(self, observation):
        obs, o, task = observation, self.options, self.task
        self.memory.update(obs, task)
        pts = _scan.obstacle_points(obs, task, self.memory.points())
        reach = max(self.v_max * o.horizon, o.distance_cap) + task.robot_radius + o.margin + 0.2
        if len(pts):
            pts = pts[np.hypot(*(pts - obs.position).T) < reach]
        if self.recovering:
            return self._recover(obs, pts)
        V, W = (a.ravel() for a in np.meshgrid(*self.window(), indexing="ij"))
        path, theta_end = self.rollout(obs, V, W)
        tree = cKDTree(pts) if len(pts) else None
        clear = self.nearest(path[:, 1:], tree).min(axis=1) - task.robot_radius
        here = float(self.nearest(obs.position[None], tree)[0]) - task.robot_radius
        admissible = clear > min(o.margin, here - 0.02)
        if not admissible.any():
            return self._start_recovery(obs, pts, "no admissible arc")
        dist = self.arc_distance(obs, V, W, tree)  # every arc
        admissible &= V <= np.sqrt(2.0 * dist * o.max_accel) + 1e-9
        if not admissible.any():
            return self._start_recovery(obs, pts, "no admissible arc")
        G = self.score(obs, path[:, -1], theta_end, V, dist, admissible)
        best = int(np.argmax(G))
        v, w = float(V[best]), float(W[best])
        self.stuck = self.stuck + 1 if v < o.stuck_speed else 0
        if self.stuck >= o.stuck_steps:
            return self._start_recovery(obs, pts, "stuck")
        self.v, self.w = v, w
        return Command(heading=float(_scan.wrap(obs.heading + w * task.dt)), speed=v, info={"v": v, "w": w, "score": float(G[best])})


@pytest.mark.parametrize("name", ["paper-map3", "paper-dynamic-target"])
def test_dwa_matches_the_straightforward_evaluation(scenarios, name):
    # the planner skips the arcs and samples that cannot change the choice; the episode must not change
    a = simulate(scenarios[name], make_planner("dwa"), seed=0, max_steps=150)
    b = simulate(scenarios[name], _StraightDwa(), seed=0, max_steps=150)
    np.testing.assert_array_equal(a.commands, b.commands)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert a.outcome == b.outcome


def test_dwa_rolls_out_in_bounded_steps_at_a_tiny_dt(scenarios):
    """A dt of 1e-6 s asked for 2e6 rollout steps an arc (over 100 s for 30 steps; probe9): at most 200 now."""
    assert dwa.rollout_steps(2.0, 0.1) == (20, 0.1)  # the simulator's own step where it is fine enough
    assert dwa.rollout_steps(2.0, 1e-9) == (dwa.MAX_ROLLOUT_STEPS, 2.0 / dwa.MAX_ROLLOUT_STEPS)
    spec = scenarios["paper-map3"].model_dump(mode="json")
    spec["world"].update(dt=1e-6, max_steps=5)
    ep = simulate(load_scenario(spec), make_planner("dwa"), seed=0)
    assert len(ep.trajectory) == 6 and ep.outcome == "timeout"


@pytest.mark.parametrize("dt, horizon", [(1e-4, 60.0), (1.0, 2.0)])
def test_dwa_rollout_does_not_step_over_a_thin_wall(dt, horizon):
    """At 4 m/s, steps of horizon / 200 = 0.3 s (or dt = 1 s) put the half-step samples 0.6 m (2 m) apart: a wall of
    points 3.3 m ahead (shapely: the straight path crosses it) slipped between them and the arc was admissible."""
    from shapely.geometry import LineString, MultiPoint

    r, margin, v = 0.1, 0.0, 4.0
    wall = np.column_stack([np.full(41, 3.3), np.linspace(-1.0, 1.0, 41)])
    k, step = dwa.rollout_steps(horizon, dt, v, r + margin)
    assert v * step <= 2 * (r + margin) and k <= dwa.MAX_FINE_STEPS
    ends, _, admissible, _ = _scan.kernels().dwa_arcs(
        wall[:, 0].copy(), wall[:, 1].copy(), 0.0, 0.0, 0.0, np.array([v]), np.array([0.0]), step, k, r, margin,
        r + margin + 0.1, margin, dwa.ARC_STEP, 15, 3.0)
    assert LineString([(0.0, 0.0), tuple(ends[0])]).distance(MultiPoint(wall)) < r  # the oracle: it crosses
    assert not admissible[0]
    assert dwa.rollout_steps(2.0, 0.5, 1.0, 0.6) == (4, 0.5)  # the built-ins (0.5 m per step): unchanged
    assert dwa.rollout_steps(60.0, 1e-308) == (dwa.MAX_ROLLOUT_STEPS, 0.3)  # horizon / dt = inf: no OverflowError
    assert dwa.rollout_steps(60.0, 1e-9, 1e308, 1e-300)[1] > 0  # a speed of 1e308: a positive step, at most 2000


def test_fuzzy_wdo_ships_tuned_parameters():
    data = json.loads(fuzzy_wdo.default_params_path().read_text())
    assert set(fuzzy_wdo.PARAM_NAMES) <= set(data["params"])
    assert data["tuning"]["method"] == "wdo"
    builtin = {"paper-map1", "paper-map2", "paper-map3", "paper-map4", "paper-map5"}
    assert not builtin & set(data["tuning"]["scenes"])
    for (lo, hi), name in zip(fuzzy_wdo.PARAM_BOUNDS, fuzzy_wdo.PARAM_NAMES):
        assert lo <= data["params"][name] <= hi


def test_fuzzy_rule_base_is_complete_and_symmetric():
    ante, cons = fuzzy_wdo.rule_table()
    assert ante.shape == (135, 4) and cons.shape == (135,)
    assert len({tuple(a) for a in ante}) == 135
    # mirror: swap left/right and negate the heading error -> negated steering
    lookup = {tuple(a): c - 3 for a, c in zip(ante, cons)}
    for (f, l, r, e), c in lookup.items():
        if l != r:
            assert lookup[(f, r, l, 4 - e)] == -c


def test_fuzzy_inference_steers_towards_target_and_away_from_obstacles():
    bp = fuzzy_wdo.unpack(fuzzy_wdo.DEFAULT_PARAMS)
    u = np.linspace(-math.pi / 2, math.pi / 2, 181)
    sets = fuzzy_wdo.steering_sets(u, math.pi / 2, bp["f1"], bp["f2"])
    free = 5.0
    assert fuzzy_wdo.infer(free, free, free, 0.0, bp, sets, u) == pytest.approx(0.0, abs=1e-9)
    assert fuzzy_wdo.infer(free, free, free, 1.0, bp, sets, u) > 0.1  # target to the left: turn left
    assert fuzzy_wdo.infer(free, free, free, -1.0, bp, sets, u) < -0.1
    assert fuzzy_wdo.infer(0.2, 0.5, 4.0, 0.0, bp, sets, u) < -0.5  # blocked ahead, left closer: turn right hard
    assert fuzzy_wdo.infer(0.2, 4.0, 0.5, 0.0, bp, sets, u) > 0.5


def test_fuzzy_inference_never_cancels_to_straight_into_an_obstacle():
    bp = fuzzy_wdo.unpack(fuzzy_wdo.DEFAULT_PARAMS)
    u = np.linspace(-math.pi / 2, math.pi / 2, 181)
    sets = fuzzy_wdo.steering_sets(u, math.pi / 2, bp["f1"], bp["f2"])
    for side in np.linspace(0.1, 4.0, 9):
        assert abs(fuzzy_wdo.infer(0.1, side, side, 0.0, bp, sets, u)) > 0.5


# ---------------------------------------------------------------------------------------------- scan helpers
def _task(**kw) -> Task:
    base = {
        "start": np.zeros(2), "heading": 0.0, "target": np.array([10.0, 0.0]), "target_tolerance": 0.5,
        "robot_radius": 0.5, "speed": 1.0, "dt": 0.5, "max_turn_rate": None, "bounds": (-10.0, -10.0, 10.0, 10.0),
        "sensor": SensorSpec(range=5.0, fov_deg=360.0, beams=8), "max_steps": 10,
    }
    base.update(kw)
    return Task(**base)


def test_free_travel_of_a_disc():
    pts = np.array([[3.0, 0.0], [0.0, -0.6]])
    free = _scan.free_travel(pts, np.zeros(2), np.array([0.0, np.pi / 2, -np.pi / 2]), 0.5, 10.0)
    assert free[0] == pytest.approx(2.5)
    assert free[1] == pytest.approx(10.0)  # moving away from a point already inside the disc
    assert free[2] == pytest.approx(0.1)


def test_wall_points_and_virtual_scan_see_the_bounds():
    task = _task()
    pts = _scan.wall_points(task.bounds, np.array([8.0, 0.0]), 5.0)
    assert len(pts) and np.all(np.isclose(pts[:, 0], 10.0))
    angles = task.sensor.relative_angles
    obs = Observation(step=0, t=0.0, position=np.array([8.0, 0.0]), heading=0.0, angles=angles,
                      ranges=np.full(8, 5.0), hit=np.zeros(8, bool), target=np.array([9.0, 0.0]))
    ranges, hit = _scan.virtual_scan(obs, task)
    east = int(np.argmin(np.abs(angles)))
    assert hit[east] and ranges[east] == pytest.approx(2.0)
    north = int(np.argmin(np.abs(angles - np.pi / 2)))
    assert not hit[north] and ranges[north] == pytest.approx(5.0)  # the top bound is 10 m away


def test_point_memory_forgets_what_the_scan_sees_through():
    task = _task()
    angles = task.sensor.relative_angles
    mem = _scan.PointMemory()
    hit = np.zeros(8, bool)
    hit[4] = True  # angle 0
    ranges = np.full(8, 5.0)
    ranges[4] = 2.0
    obs = Observation(step=0, t=0.0, position=np.zeros(2), heading=0.0, angles=angles, ranges=ranges, hit=hit,
                      target=np.array([9.0, 0.0]))
    mem.update(obs, task)
    assert np.allclose(mem.points(), [[2.0, 0.0]])
    clear = Observation(step=1, t=0.5, position=np.zeros(2), heading=0.0, angles=angles, ranges=np.full(8, 5.0),
                        hit=np.zeros(8, bool), target=np.array([9.0, 0.0]))
    mem.update(clear, task)
    assert len(mem.points()) == 0


@pytest.mark.parametrize("planner, good, bad", [
    ("fuzzy-wdo", "min_speed_frac=0.2", "side_dg=30"), ("dwa", "horizon=1.5", "horizn=1"),
    ("apf", "k_rep=0.8", "k_repulse=1"), ("tangentbug", "margin=0.2", "margn=0.2"),
])
def test_cli_set_options(planner, good, bad):
    from typer.testing import CliRunner

    from vulturenav.cli import app

    runner = CliRunner()
    ok = runner.invoke(app, ["run", "paper-map2", "-p", planner, "--set", good, "--max-steps", "5"])
    assert ok.exit_code == 0, ok.output
    fail = runner.invoke(app, ["run", "paper-map2", "-p", planner, "--set", bad, "--max-steps", "5"])
    assert fail.exit_code == 2
    assert f"planner '{planner}': unknown option '{bad.split('=')[0]}'" in fail.output.replace("\n", " ")


def test_tune_is_reproducible_and_writes_a_loadable_file(tmp_path):
    scenes = [s for s in fuzzy_wdo.training_scenes() if s.name == "train-wall-gap"]
    out = tmp_path / "fw.json"
    a = fuzzy_wdo.tune(seed=1, pop_size=3, iterations=1, scenes=scenes, out=out)
    b = fuzzy_wdo.tune(seed=1, pop_size=3, iterations=1, scenes=scenes, write=False)
    assert a["params"] == b["params"] and a["tuning"]["method"] == "wdo"
    assert a["objective"] <= a["default_objective"] + 1e-9  # the hand-set point is in the initial population
    planner = make_planner("fuzzy-wdo", {"params_file": str(out)})
    assert planner.params == a["params"]


def test_wall_points_stay_bounded_for_a_huge_reach():
    """A lidar range of 1e9 m asked for 8e9 points a side (82 GB a step, probe10); beyond MAX_WALL_POINTS a side
    the spacing grows, and the points still lie on the bounds within reach."""
    bounds = (-1e6, -1e6, 1e6, 1e6)
    pts = _scan.wall_points(bounds, np.array([0.0, 0.0]), 1e9)
    assert len(pts) <= 4 * (_scan.MAX_WALL_POINTS + 2)
    on_x = np.isin(pts[:, 0], [-1e6, 1e6])
    on_y = np.isin(pts[:, 1], [-1e6, 1e6])
    assert np.all(on_x | on_y)
    assert np.all((np.abs(pts) <= 1e6).all(axis=1))
    small = _scan.wall_points((0.0, 0.0, 20.0, 10.0), np.array([8.0, 1.0]), 5.0)
    assert np.allclose(np.diff(np.sort(small[small[:, 1] == 0.0, 0])), 0.1)  # the usual spacing where it fits


def test_wall_points_keep_the_usual_spacing_near_the_robot_for_a_long_reach():
    """With more than MAX_WALL_POINTS x spacing of bound in reach the spacing grew along the whole wall, next to the
    robot too (a 10 km wall and a 10 km lidar: 0.5 m, wider than a 0.2 m robot's disc, so dwa/tangentbug saw gaps
    in the wall beside them; review15): within MAX_WALL_POINTS x spacing / 4 of the robot it stays ``spacing``."""
    spacing = 0.1
    for bounds, p in (((0.0, 0.0, 10_000.0, 10_000.0), (5_000.0, 0.5)), ((0.0, 0.0, 10_000.0, 10_000.0), (3.0, 0.5)),
                      ((-1e6, -1e6, 1e6, 1e6), (0.0, -1e6 + 0.4))):
        pts = _scan.wall_points(bounds, np.array(p), 1e4 if bounds[2] == 1e4 else 1e9, spacing)
        assert len(pts) <= 4 * (_scan.MAX_WALL_POINTS + 4)
        s = np.unique(pts[pts[:, 1] == bounds[1], 0])  # the wall the robot stands beside (corners twice: unique)
        near = s[np.abs(s - p[0]) <= 100.0]
        assert len(near) > 100 and np.diff(near).max() <= spacing * (1 + 1e-9)
        assert bounds[0] <= s[0] and s[-1] <= bounds[2] and np.diff(s).max() <= (bounds[2] - bounds[0]) / 5000

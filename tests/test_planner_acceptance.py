"""Acceptance of the seed paper's planner (issue 4) on the built-in scenarios, seeds 0-29.

* ``avoa`` with its defaults succeeds on >= 29 of 30 seeds in every built-in scenario and never
  collides in the static ones;
* with sensor noise_std = 0.05 * range the same holds on paper-map2 and paper-map3;
* ``escape=none`` on paper-map3 (our planner without its escape layer) is recorded as it is: trapped in the U;
* no metaheuristic planner collides with a static obstacle its sensor had seen a step earlier
  (checked with shapely against the scenario's true obstacles and the recorded scans).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from shapely.geometry import MultiPoint, Point, Polygon

from oracles import static_shapes
from vulturenav.planners import make_planner
from vulturenav.planners.base import Planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

pytestmark = pytest.mark.slow

SEEDS = range(30)
STATIC = ("paper-map1", "paper-map2", "paper-map3", "paper-map4", "paper-map5")
DYNAMIC = ("paper-dynamic-obstacles", "paper-dynamic-target")


class Recorder(Planner):
    """Wraps a planner and keeps the hit points of every scan it was given."""

    name = "recorder"

    def __init__(self, inner: Planner):
        self.inner, self.scans = inner, []
        self.name = inner.name

    def reset(self, task, rng=None):
        self.scans = []
        self.inner.reset(task, rng)

    def plan(self, observation):
        self.scans.append(observation.points)
        return self.inner.plan(observation)


def with_noise(scenario, fraction: float):
    """The scenario with sensor noise_std = fraction * range."""
    sensor = scenario.sensor.model_copy(update={"noise_std": fraction * scenario.sensor.range})
    return scenario.model_copy(update={"sensor": sensor})


@functools.cache
def run(name: str, planner: str = "avoa", noise: float = 0.0, seeds: tuple = tuple(SEEDS), **options):
    """Outcomes, and the check of collisions with seen static obstacles, of one batch of episodes."""
    scenario = load_scenario(name)
    if noise:
        scenario = with_noise(scenario, noise)
    shapes = static_shapes(scenario)
    tol = 1e-6 + 4.0 * scenario.sensor.noise_std
    episodes, seen_hits = [], []
    for seed in seeds:
        rec = Recorder(make_planner(planner, options))
        ep = simulate(scenario, rec, seed=seed, record_infos=False)
        episodes.append(ep)
        if ep.outcome == "collision" and "static obstacle" in ep.events[-1]:
            disc = Point(ep.trajectory[-1]).buffer(scenario.robot.radius + 1e-6)
            touched = [s for s in shapes if s.intersects(disc)]
            earlier = [p for p in rec.scans[:-1] if len(p)]
            cloud = MultiPoint(np.concatenate(earlier)) if earlier else None
            seen = cloud is not None and any(s.distance(cloud) <= tol for s in touched)
            seen_hits.append((seed, seen))
    return episodes, seen_hits


def outcomes(episodes) -> dict:
    """Seeds per outcome."""
    out: dict = {}
    for ep in episodes:
        out.setdefault(ep.outcome, []).append(ep.seed)
    return out


@pytest.mark.parametrize("name", STATIC + DYNAMIC)
def test_avoa_defaults_succeed_on_29_of_30_seeds(name):
    episodes, _ = run(name)
    res = outcomes(episodes)
    assert len(res.get("reached", [])) >= 29, res
    if name in STATIC:
        assert "collision" not in res, res
    for ep in episodes:  # the robot never overlapped an obstacle (the true clearance, from the world)
        if ep.success and name in STATIC:
            assert ep.clearance.min() >= 0.0


@pytest.mark.parametrize("name", ("paper-map2", "paper-map3"))
def test_success_criteria_hold_with_sensor_noise(name):
    episodes, seen_hits = run(name, noise=0.05)
    res = outcomes(episodes)
    assert len(res.get("reached", [])) >= 29 and "collision" not in res, res
    assert not any(seen for _, seen in seen_hits)


def test_escape_none_on_map3_is_trapped_in_the_u():
    """avoa without its escape layer (greedy Eq. 5 with memory and feasibility) on the U trap: recorded as it is."""
    scenario = load_scenario("paper-map3")
    episodes, _ = run("paper-map3", seeds=tuple(range(10)), escape="none")
    u_region = Polygon([(17, 27), (27, 37), (37, 27), (27, 17)])  # the U's square
    for ep in episodes:
        assert ep.outcome == "timeout"  # never reached, never collided: it oscillates in the U
        end = Point(ep.trajectory[-1])
        assert u_region.contains(end)
        target = np.array(scenario.target.position)
        assert np.hypot(*(ep.trajectory[-1] - target)) > 15.0


@pytest.mark.parametrize("planner", ("avoa", "apso", "pso", "gwo", "wdo", "grid"))
def test_no_planner_hits_a_static_obstacle_it_has_seen(planner):
    for name in STATIC[1:] + ("paper-dynamic-target",):
        seeds = tuple(SEEDS) if planner == "avoa" else (0, 1)  # avoa: the batches already run above
        episodes, seen_hits = run(name, planner=planner, seeds=seeds)
        assert not any(seen for _, seen in seen_hits), (name, seen_hits)
        assert all(ep.outcome != "collision" for ep in episodes), (name, [ep.events[-1:] for ep in episodes])

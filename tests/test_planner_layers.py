"""The seed paper's method as published (``avoa-paper``) and our additions as layers of ``avoa``."""

from __future__ import annotations

import numpy as np
import pytest

from vulturenav.planners import available, make_planner
from vulturenav.sim import simulate

PAPER_LAYERS_OFF = {"memory": False, "feasibility": False, "tracking": False, "intercept": False,
                    "escape": "none", "straight_when": "no_hit", "preset": "paper"}


def test_avoa_paper_is_registered_and_its_options_are_avoas_with_every_layer_off():
    assert "avoa-paper" in dict(available())
    paper = make_planner("avoa-paper").config()
    avoa = make_planner("avoa", PAPER_LAYERS_OFF).config()
    assert {**paper, "planner": "avoa"} == avoa


@pytest.mark.parametrize("scene", ("paper-map2", "paper-dynamic-obstacles"))
def test_avoa_paper_and_avoa_with_every_layer_off_give_identical_episodes(scene):
    a = simulate(scene, make_planner("avoa-paper"), seed=3, max_steps=150)
    b = simulate(scene, make_planner("avoa", PAPER_LAYERS_OFF), seed=3, max_steps=150)
    assert a.outcome == b.outcome
    np.testing.assert_array_equal(a.trajectory, b.trajectory)
    np.testing.assert_array_equal(a.poses, b.poses)
    np.testing.assert_array_equal(a.commands, b.commands)


def test_avoa_paper_reaches_the_target_on_map1():
    assert simulate("paper-map1", make_planner("avoa-paper"), seed=0).outcome == "reached"


@pytest.mark.parametrize("layer", ("memory", "feasibility", "tracking", "escape"))
def test_each_layer_switches_off_on_its_own(layer):
    off = {layer: "none" if layer == "escape" else False}
    pl = make_planner("avoa", off)
    cfg = pl.config()
    for other in ("memory", "feasibility", "tracking"):
        assert cfg[other] is (other != layer)
    assert cfg["escape"] == ("none" if layer == "escape" else "map")
    ep = simulate("paper-map2", pl, seed=0, max_steps=60)
    assert len(ep.trajectory) > 1


def test_without_feasibility_no_heading_is_penalised_and_no_fallback_runs():
    ep = simulate("paper-map3", make_planner("avoa", {"feasibility": False}), seed=0, max_steps=120)
    modes = {i["mode"] for i in ep.infos if i}
    assert not any("fan" in m or m in ("stop", "turn") for m in modes), modes
    for info in ep.infos:
        if info and "costs" in info:
            assert info["costs"].max() < 1e5


def test_without_tracking_moving_points_are_not_predicted():
    pl = make_planner("avoa", {"tracking": False})
    simulate("paper-dynamic-obstacles", pl, seed=0, max_steps=80)
    assert not pl.tracker.associate and len(pl.tracker.prev_c) == 0


def test_ablation_claims_follow_from_the_numbers():
    from vulturenav.bench.ablation import LABELS, claims, escape_dependence
    from vulturenav.bench.suite import PAPER_SCENARIOS

    def rec(success, collision=0.0):
        return {"success_rate": success, "collision_rate": collision, "timeout_rate": 1 - success - collision,
                "path_ratio_mean": 1.0 if success else None}

    by = {(s, label): rec(1.0) for s in PAPER_SCENARIOS for label in LABELS}
    by[("paper-map3", "avoa-paper")] = rec(0.0)  # trapped
    by[("paper-map3", "avoa-no-escape")] = rec(0.0)
    for label in LABELS[1:6]:
        by[("paper-map3", label)] = rec(1.0 if label == "paper+escape" else 0.0)
    by[("paper-map5", "avoa-paper")] = rec(0.5, collision=0.5)
    by[("paper-map5", "paper+escape")] = rec(0.5, collision=0.5)
    by[("paper-map3", "paper+layers")] = rec(0.0)  # the layers at Table 1's preset do not suffice on map3
    text = claims(by)
    assert "(`paper+layers`) still fails on map3; the full planner (`avoa`) makes it hold (the default preset" in text[0]
    assert "every layer at Table 1's preset (`paper+layers`) makes it hold, so the layers do" in text[1]
    assert "does not hold for the method as published** (fails on map3, map5)" in text[0]
    assert "`paper+escape`" not in text[0] and "only with the escape layer (without it: fails on map3)" in text[0]
    assert "fails on map5); one layer suffices: `paper+memory`, `paper+feasibility`" in text[1]
    assert "(fails on map3, map5); no single layer suffices" in text[2]  # paper+escape still collides on map5
    assert all("holds for the method as published" in t for t in text[3:])
    assert escape_dependence(by) == ["map3"]


def test_straight_when_no_hit_optimises_on_any_hit_and_clear_reach_only_on_points_in_reach():
    """A single post 4.7 m away: in the scan, but beyond reach (V·dt + r + margin + cap = 2.6 m)."""
    from vulturenav.scenario import load_scenario
    from vulturenav.world import World

    scen = load_scenario({
        "name": "far-post", "world": {"bounds": [-20, -20, 20, 20], "dt": 0.5, "max_steps": 5},
        "robot": {"start": [0, 0], "radius": 0.5, "speed": 1.0},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 90}, "target": {"position": [15, 0], "tolerance": 0.5},
        "obstacles": [{"type": "circle", "center": [4.0, 2.5], "radius": 0.2}]})
    modes = {}
    for name in ("avoa-paper", "avoa"):
        world = World(scen, seed=0)
        pl = make_planner(name)
        pl.reset(world.task(), np.random.default_rng(0))
        obs = world.observe()
        assert obs.hit.any()
        modes[name] = pl.plan(obs).info["mode"]
    assert modes == {"avoa-paper": "optimize", "avoa": "straight"}

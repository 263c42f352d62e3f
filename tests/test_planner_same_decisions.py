"""The ``avoa`` planner makes the same decisions as before its step overhead was cut (issue 12).

tests/data/avoa_episodes.json holds short episodes (poses and commands) recorded at commit 5d3d4a5,
before the speed-up: generated clutter, maze, utrap and crowd scenes, paper-map3 and the paper's
dynamic map, with ``record`` on and off, ``avoa-paper`` and the grid optimizer. Re-recorded on purpose
twice since: for the contact look-ahead (option ``contact_lookahead``; with ``contact_lookahead=0`` all ten
came out as before) and for the 256 x 256 fine plan grid (``FINE_PLAN_CELLS``: the crowd cases). Every
episode must come out the same again, to 1e-9. Regenerate the file only on purpose:
``PYTHONPATH=src:tests python tests/test_planner_same_decisions.py --record``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from vulturenav.generate import generate
from vulturenav.planners import make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

FIXTURE = Path(__file__).parent / "data" / "avoa_episodes.json"
STEPS = 120  # per episode: enough for memory, tracking, escape and the fallback to act, cheap to run


def scenes() -> dict:
    """The recorded cases by key: (scene, planner, options, seed)."""
    gen = {fam: generate(fam, 1, 0)[0] for fam in ("clutter", "maze", "utrap", "crowd")}
    return {
        "clutter/avoa": (gen["clutter"], "avoa", {}, 0),
        "clutter/avoa-norecord": (gen["clutter"], "avoa", {"record": False}, 1),
        "maze/avoa": (gen["maze"], "avoa", {}, 0),
        "utrap/avoa": (gen["utrap"], "avoa", {"record": False}, 0),
        "crowd/avoa": (gen["crowd"], "avoa", {}, 0),
        "crowd/avoa-norecord": (gen["crowd"], "avoa", {"record": False}, 2),
        "map3/avoa": ("paper-map3", "avoa", {"record": False}, 0),
        "dynamic/avoa": ("paper-dynamic-obstacles", "avoa", {}, 0),
        "map3/avoa-paper": ("paper-map3", "avoa-paper", {}, 0),
        "clutter/grid": (gen["clutter"], "avoa", {"optimizer": "grid", "record": False}, 0),
    }


def episode(scene, planner: str, options: dict, seed: int) -> dict:
    """The decisions of one episode (at most STEPS steps): outcome, poses, commands (heading, speed)."""
    ep = simulate(load_scenario(scene), make_planner(planner, options), seed=seed, max_steps=STEPS,
                  record_infos=False)
    return {"outcome": ep.outcome, "poses": ep.poses.tolist(), "commands": ep.commands.tolist()}


def record() -> None:
    """Write the fixture from the current code."""
    out = {key: episode(*case) for key, case in scenes().items()}
    FIXTURE.write_text(json.dumps(out, separators=(",", ":")) + "\n")


@pytest.fixture(scope="module")
def recorded():
    return json.loads(FIXTURE.read_text())


@pytest.fixture(scope="module")
def cases():
    return scenes()


@pytest.mark.parametrize("key", list(scenes()))
def test_same_episode_as_before_the_speed_up(recorded, cases, key):
    want = recorded[key]
    got = episode(*cases[key])
    assert got["outcome"] == want["outcome"]
    assert len(got["commands"]) == len(want["commands"])
    np.testing.assert_allclose(got["commands"], want["commands"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got["poses"], want["poses"], rtol=0, atol=1e-9)


@pytest.mark.parametrize(("pop_size", "iterations"), [(10, 10), (700, 120)])
def test_fused_avoa_is_the_general_path(pop_size, iterations):
    """AVOA fused with Eq. 5 finds what the general path (fun called per iteration) finds, also when the run
    spans several blocks of random draws (700 x 120: 93 iterations a block)."""
    from vulturenav.optim import minimize

    planner = make_planner("avoa", {"record": False})
    captured, reset = [], planner.reset

    def watched_reset(task, rng=None):  # reset() sets the minimizer: watch it after
        reset(task, rng)
        planner.minimizer = lambda fun, *args, **kwargs: captured.append(fun) or minimize(fun, *args, **kwargs)

    planner.reset = watched_reset
    simulate(load_scenario(generate("clutter", 1, 0)[0]), planner, seed=0, max_steps=40, record_infos=False)
    fun = captured[-1]
    assert hasattr(fun, "avoa_fused")
    for seed in range(3):
        fused = minimize(fun, [(-np.pi, np.pi)], "avoa", pop_size=pop_size, iterations=iterations, seed=seed)
        plain = minimize(lambda X: fun(X), [(-np.pi, np.pi)], "avoa", pop_size=pop_size, iterations=iterations,
                         seed=seed)
        assert fused.fun == plain.fun
        np.testing.assert_array_equal(fused.x, plain.x)
        np.testing.assert_array_equal(fused.history, plain.history)


def test_columns_in_the_fused_call_are_the_columns_computed_first():
    """A step's Eq. 5 columns computed inside the fused AVOA call (cost.avoa_on_step) give what the columns
    computed by their own call first give, fused or called per iteration, bit for bit, in the log too; the
    context filled afterwards holds cost.step_columns' arrays."""
    from vulturenav.optim import minimize
    from vulturenav.planners.metaheuristic.cost import PopulationCost, step_columns

    planner = make_planner("avoa", {})
    parts, reset = [], planner.reset

    def watched_reset(task, rng=None):
        reset(task, rng)
        planner.minimizer = lambda fun, *args, **kwargs: (
            parts.append((fun.inputs, fun._context, fun._feasibility)) or minimize(fun, *args, **kwargs))

    planner.reset = watched_reset
    simulate(load_scenario(generate("crowd", 1, 0)[0]), planner, seed=0, max_steps=40, record_infos=False)
    assert len(parts) > 10
    for inputs, context, feasible in parts[::4]:
        inside, first = PopulationCost(inputs, context, feasible, []), PopulationCost(inputs, context, feasible, [])
        first._fill()
        runs = [minimize(fun, [(-np.pi, np.pi)], "avoa", pop_size=10, iterations=10, seed=3)
                for fun in (inside, first, first.__call__)]
        for res in runs[1:]:
            assert res.fun == runs[0].fun
            np.testing.assert_array_equal(res.x, runs[0].x)
            np.testing.assert_array_equal(res.history, runs[0].history)
        np.testing.assert_array_equal(inside.log[0][1], first.log[0][1])
        np.testing.assert_array_equal(inside.log[0][0], np.concatenate([h for h, _ in first.log[1:]]))
        B, R, C, CR, near, K = step_columns(*inputs)
        for got, want in zip((inside.context.columns, inside.context.contenders, inside.context.contenders_sq,
                              inside.feasibility.near_columns, inside.feasibility.near_thresholds),
                             (B, C, CR, near, K)):
            np.testing.assert_array_equal(got, want)
        assert inside.context.n_obstacles == len(R) - 1 and inside.context.n_contenders == len(CR) - 1


@pytest.mark.parametrize("seed", range(4))
def test_nearest_on_polyline_box_search_changes_nothing(seed):
    """The tracker's nearest-point search with its bounding-box skips is the full scan, bit for bit, on random
    chains far from the origin, some with a jump (seam-closed clusters)."""
    from oracles import nearest_on_polyline_scan
    from vulturenav.planners.metaheuristic.sensing import _nearest_in_boxes, _polyline_boxes

    rng = np.random.default_rng(seed)
    for _ in range(40):
        n = int(rng.integers(2, 120))
        walk = rng.normal(0.0, float(rng.choice([0.01, 0.05, 0.3])), (n, 2))
        if rng.random() < 0.3:  # the seam-closed clusters: a jump in the middle of the chain
            walk[n // 2] += rng.normal(0.0, 3.0, 2)
        P = np.cumsum(walk, axis=0) + rng.uniform(-50.0, 50.0, 2)
        a, b = int(rng.integers(0, n - 1)), n
        boxes = _polyline_boxes(P, a, b)
        for _ in range(15):
            q = P[int(rng.integers(a, b))] + rng.normal(0.0, float(rng.choice([0.0, 0.02, 0.5, 5.0])), 2)
            hint = int(rng.integers(a, b))
            got = _nearest_in_boxes(float(q[0]), float(q[1]), P, a, b, 0.36, boxes, hint)
            assert got == nearest_on_polyline_scan(float(q[0]), float(q[1]), P, a, b, 0.36)


if __name__ == "__main__":
    if "--record" in sys.argv:
        record()

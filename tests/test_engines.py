"""The numba engine (the ``fast`` extra) against the numpy one: AVOA bit for bit, the planner's cost to
rounding, whole episodes identical, and the errors a user can cause by asking for it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vulturenav.optim import _avoa_compiled, minimize
from vulturenav.planners import PlannerOptionError, make_planner
from vulturenav.planners.metaheuristic import MetaheuristicPlanner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate
from vulturenav.world import World

pytest.importorskip("numba")


def wavy(X):
    """A multimodal test objective with its optimum inside the box."""
    return ((X - 0.3) ** 2).sum(axis=1) + np.sin(3 * X).sum(axis=1)


def run_both(fun, bounds, **kw):
    a = minimize(fun, bounds, "avoa", engine="numpy", record=True, **kw)
    b = minimize(fun, bounds, "avoa", engine="numba", record=True, **kw)
    return a, b


def assert_same_run(a, b):
    assert a.fun == b.fun
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.history, b.history)
    assert len(a.population_history) == len(b.population_history)
    for t, (p, q) in enumerate(zip(a.population_history, b.population_history)):
        np.testing.assert_array_equal(p, q, err_msg=f"iteration {t}")


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(2, 16), d=st.integers(1, 6), T=st.integers(1, 40),
       warm=st.booleans())
def test_avoa_engines_identical(seed, n, d, T, warm):
    bounds = [(-3.0 + 0.5 * k, 2.0 + k) for k in range(d)]
    x0 = np.full(d, 0.1) if warm else None
    assert_same_run(*run_both(wavy, bounds, pop_size=n, iterations=T, seed=seed, x0=x0))


@pytest.mark.parametrize("options", [{"p1": 0.2, "p2": 0.9, "p3": 0.1}, {"alpha": 0.3, "beta": 0.7},
                                     {"gamma": 1.5, "levy_beta": 1.2}])
def test_avoa_engines_identical_with_options(options):
    # d=30 over 500 iterations spans several coefficient blocks; a bound at 0 exercises the Eq. 20 guard
    assert_same_run(*run_both(wavy, [(0.0, 4.0)] * 30, pop_size=30, iterations=500, seed=3, **options))


def test_avoa_engines_identical_on_flat_and_infinite_values():
    flat = lambda X: np.ones(len(X))
    assert_same_run(*run_both(flat, [(2.0, 3.0)] * 2, pop_size=5, iterations=20, seed=0))
    walls = lambda X: np.where(X[:, 0] > 0.5, np.inf, X[:, 0] ** 2)
    assert_same_run(*run_both(walls, [(-1.0, 1.0)], pop_size=10, iterations=10, seed=1))


def test_engine_errors(monkeypatch):
    with pytest.raises(ValueError, match="engine must be 'auto', 'numpy' or 'numba'; got 'gpu'"):
        minimize(wavy, [(0, 1)], "avoa", engine="gpu")
    with pytest.raises(ValueError, match="variant 'authors' only"):
        minimize(wavy, [(0, 1)], "avoa", engine="numba", variant="mealpy")
    res = minimize(wavy, [(0, 1)], "avoa", variant="mealpy", seed=0)   # auto falls back to numpy
    assert np.isfinite(res.fun)
    monkeypatch.setattr(_avoa_compiled, "AVAILABLE", False)
    with pytest.raises(ValueError, match=r"engine 'numba' needs numba \(pip install"):
        minimize(wavy, [(0, 1)], "avoa", engine="numba")
    with pytest.raises(PlannerOptionError, match="option 'engine': 'numba' needs numba"):
        make_planner("avoa", {"engine": "numba"}).reset(World(load_scenario("paper-map2"), seed=0).task())
    # auto without numba is the numpy engine, same result
    a = minimize(wavy, [(0, 1)], "avoa", seed=4)
    monkeypatch.setattr(_avoa_compiled, "AVAILABLE", True)
    b = minimize(wavy, [(0, 1)], "avoa", seed=4)
    assert a.fun == b.fun


def test_nan_is_reported_by_the_compiled_engine():
    bad = lambda X: np.where(X[:, 0] > 0.9, np.nan, X[:, 0])
    with pytest.raises(ValueError, match="fun returned NaN at point"):
        minimize(bad, [(0.0, 1.0)], "avoa", engine="numba", pop_size=50, iterations=5, seed=0)


PROBE_RNG = np.random.default_rng(0)   # not the planner's: the probe must not change the episode


class CostProbe(MetaheuristicPlanner):
    """The avoa planner, checking at every optimising step that both cost engines agree."""

    name = "avoa-probe"
    method = "avoa"
    seen = {"steps": 0, "moving": 0, "bounds": 0, "penalised": 0}

    def _cost_function(self, ctx):
        self.compiled = False
        ctx.log = None
        slow = super()._cost_function(ctx)
        self.compiled = True
        fast = super()._cost_function(ctx)
        H = np.concatenate([np.linspace(-np.pi, np.pi, 181), PROBE_RNG.uniform(-4, 4, 60)])[:, None]
        np.testing.assert_allclose(fast(H), slow(H), rtol=1e-12, atol=1e-9)
        # the fused run (all iterations in one compiled call) equals the iteration loop
        a = minimize(fast, self.search_bounds, pop_size=10, iterations=10, seed=7)
        b = minimize(lambda X: fast(X), self.search_bounds, pop_size=10, iterations=10, seed=7)
        assert a.fun == b.fun and np.array_equal(a.history, b.history) and np.array_equal(a.x, b.x)
        s = CostProbe.seen
        s["steps"] += 1
        s["moving"] += ctx.mov is not None
        s["bounds"] += ctx.bounds is not None
        s["penalised"] += bool((slow(H) >= 1e6).any())
        return fast


@pytest.mark.parametrize("scene", ["paper-dynamic-obstacles", "paper-map5"])
def test_planner_cost_engines_agree_along_episodes(scene):
    CostProbe.seen = {k: 0 for k in CostProbe.seen}
    simulate(load_scenario(scene), CostProbe(), seed=0)
    s = CostProbe.seen
    assert s["steps"] > 10 and s["penalised"] > 0 and s["moving"] > 0, s


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), n_static=st.integers(0, 40), n_moving=st.integers(0, 4),
       near_bounds=st.booleans(), escaping=st.booleans(), preset=st.sampled_from(["default", "paper"]))
def test_planner_cost_engines_agree_on_random_contexts(seed, n_static, n_moving, near_bounds, escaping, preset):
    """The compiled context arrays equal numpy's exactly; the compiled cost equals numpy's to rounding."""
    rng = np.random.default_rng(seed)
    sc = load_scenario("paper-dynamic-obstacles")
    planner = make_planner("avoa", {"preset": preset})
    planner.reset(World(sc, seed=0).task())
    xmin, ymin, xmax, ymax = planner.task.bounds
    p = np.array([xmin + 0.8, rng.uniform(ymin + 1, ymax - 1)]) if near_bounds else np.array([
        rng.uniform(xmin + 5, xmax - 5), rng.uniform(ymin + 5, ymax - 5)])
    static = p + rng.uniform(-2.5, 2.5, (n_static, 2))  # some within one step, some farther
    moving = p + rng.uniform(-3, 3, (n_moving, 2))
    velocity = rng.uniform(-1, 1, (n_moving, 2))
    goal = p + rng.uniform(-20, 20, 2)
    obs = type("Obs", (), {"heading": float(rng.uniform(-np.pi, np.pi))})()
    funs, ctxs = [], []
    for compiled in (False, True):
        planner.compiled = compiled
        ctx = planner._context(obs, p, goal, static, moving, velocity, near_bounds, escaping)
        funs.append(planner._cost_function(ctx))
        ctxs.append(ctx)
    slow, fast = ctxs  # the per-step arrays are the same bits with either engine
    assert (slow.m, slow.mn) == (fast.m, fast.mn)
    for name in ("B", "R", "K", "mov"):
        a, b = getattr(slow, name), getattr(fast, name)
        assert (a is None) == (b is None), name
        if a is not None:
            np.testing.assert_array_equal(a, b, err_msg=name)
    H = rng.uniform(-6, 6, (200, 1))
    np.testing.assert_allclose(funs[1](H), funs[0](H), rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("scene", ["paper-map3", "paper-map5", "paper-dynamic-obstacles", "paper-dynamic-target"])
def test_planner_engines_give_the_same_episode(scene):
    sc = load_scenario(scene)
    a = simulate(sc, make_planner("avoa", {"engine": "numpy"}), seed=1)
    b = simulate(sc, make_planner("avoa", {"engine": "numba"}), seed=1)
    assert a.outcome == b.outcome
    np.testing.assert_array_equal(a.poses, b.poses)

"""The optimizer interface: minimize(), the registry, validation, reproducibility, nfev, recording."""

import math

import numpy as np
import pytest

from vulturenav.optim import (
    OptimizeResult,
    _base,
    method_options,
    methods,
    minimize,
    register_method,
    scalar_objective,
)
from vulturenav.optim.benchfuncs import ackley, rastrigin, rosenbrock, sphere

ALL = ["apso", "avoa", "grid", "gwo", "pso", "random", "wdo"]
POP = ["apso", "avoa", "gwo", "pso", "random", "wdo"]


def quad(X):
    return ((X - 0.5) ** 2).sum(axis=1)


def test_methods_listed():
    assert methods() == ALL


@pytest.mark.parametrize("method", ALL)
def test_result_fields(method):
    res = minimize(quad, [(-2, 2), (-1, 3)], method, pop_size=8, iterations=12, seed=1)
    assert isinstance(res, OptimizeResult)
    assert res.x.shape == (2,) and isinstance(res.fun, float)
    assert res.method == method
    assert res.history.shape == (res.nit,)
    assert np.all(np.diff(res.history) <= 0)                  # best so far never gets worse
    assert res.history[-1] == res.fun
    assert quad(res.x[None])[0] == pytest.approx(res.fun)
    assert np.all(res.x >= [-2, -1]) and np.all(res.x <= [2, 3])
    assert res["x"] is res.x and "nfev" in res.keys()  # noqa: SIM118 (tests keys())
    assert method in repr(res)


@pytest.mark.parametrize("method", POP)
def test_nfev_convention(method):
    res = minimize(quad, [(-2, 2)] * 3, method, pop_size=7, iterations=11, seed=0)
    assert res.nit == 11
    if method == "apso":                                      # + one per elitist-learning step
        assert res.nfev == 7 * 11 + res.message.count("3")
    else:
        assert res.nfev == 7 * 11


def test_nfev_counts_real_calls():
    calls = []

    def f(X):
        calls.append(len(X))
        return quad(X)

    for m in ALL:
        calls.clear()
        res = minimize(f, [(-2, 2)] * 2, m, pop_size=6, iterations=9, seed=3)
        assert res.nfev == sum(calls), m


def test_grid_budget_and_exactness():
    res = minimize(lambda X: (X[:, 0] - 0.3) ** 2, [(-5, 5)], "grid", pop_size=10, iterations=10)
    assert res.nfev == 100 and res.nit == 10
    h = 10 / 99
    assert res.fun <= (h / 2) ** 2 + 1e-15                    # within half a grid step of the optimum
    res2 = minimize(quad, [(-1, 1)] * 2, "grid", pop_size=10, iterations=10)
    assert res2.nfev == 100                                   # 10 x 10 lattice
    res3 = minimize(quad, [(-1, 1)] * 2, "grid", pop_size=10, iterations=10, x0=[[0.5, 0.5]])
    assert res3.nfev == 101 and res3.fun == 0.0


@pytest.mark.parametrize("method", ALL)
def test_reproducible_with_seed(method):
    a = minimize(rastrigin, [(-5.12, 5.12)] * 4, method, pop_size=10, iterations=30, seed=42)
    b = minimize(rastrigin, [(-5.12, 5.12)] * 4, method, pop_size=10, iterations=30, seed=42)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.history, b.history)
    g1 = minimize(rastrigin, [(-5.12, 5.12)] * 4, method, pop_size=10, iterations=30,
                  seed=np.random.default_rng(42))
    np.testing.assert_array_equal(a.x, g1.x)                  # a Generator works like its seed
    if method != "grid":
        c = minimize(rastrigin, [(-5.12, 5.12)] * 4, method, pop_size=10, iterations=30, seed=43)
        assert not np.array_equal(a.x, c.x)


def test_generator_is_advanced_not_copied():
    rng = np.random.default_rng(5)
    a = minimize(quad, [(-2, 2)], pop_size=10, iterations=10, seed=rng)
    b = minimize(quad, [(-2, 2)], pop_size=10, iterations=10, seed=rng)
    assert not np.array_equal(a.history, b.history) or not np.array_equal(a.x, b.x)


@pytest.mark.parametrize("method", POP)
def test_x0_seeds_initial_population(method):
    x0 = np.array([[0.25, -0.75], [1.0, 1.0]])
    res = minimize(quad, [(-2, 2)] * 2, method, pop_size=5, iterations=3, seed=0, x0=x0, record=True)
    np.testing.assert_allclose(res.population_history[0][:2], x0)
    one = minimize(quad, [(-2, 2)] * 2, method, pop_size=5, iterations=3, seed=0, x0=[0.5, 0.5])
    assert one.fun == 0.0                                     # the optimum given as x0 is kept


def test_x0_one_variable_forms_and_clipping():
    for x0 in (0.7, [0.7], [[0.7]], np.array([0.7, -0.2])):
        res = minimize(quad, [(-1, 1)], pop_size=4, iterations=2, seed=0, x0=x0, record=True)
        assert res.population_history[0][0, 0] == pytest.approx(0.7)
    res = minimize(quad, [(-1, 1)], pop_size=4, iterations=2, seed=0, x0=5.0, record=True)
    assert res.population_history[0][0, 0] == 1.0             # clipped into the box


@pytest.mark.parametrize("method", ALL)
def test_record(method):
    res = minimize(quad, [(-2, 2)] * 2, method, pop_size=6, iterations=5, seed=2, record=True)
    assert len(res.population_history) == len(res.values_history) == res.nit
    for X, v in zip(res.population_history, res.values_history):
        assert X.ndim == 2 and X.shape[1] == 2 and v.shape == (X.shape[0],)
        np.testing.assert_allclose(quad(X), v)
    best = min(float(v.min()) for v in res.values_history)
    assert best == pytest.approx(res.fun) or method == "apso"   # APSO's elitist points are extra
    plain = minimize(quad, [(-2, 2)] * 2, method, pop_size=6, iterations=5, seed=2)
    assert plain.population_history is None
    np.testing.assert_array_equal(plain.x, res.x)             # recording does not change the run


def test_scalar_objective():
    f = scalar_objective(lambda x: float(np.sum((x - 1.0) ** 2)))
    np.testing.assert_allclose(f(np.array([[1.0, 1.0], [0.0, 0.0]])), [0.0, 2.0])
    res = minimize(f, [(-3, 3)] * 2, pop_size=10, iterations=60, seed=0)
    assert res.fun < 1e-6


def test_objective_returning_list_or_column():
    res = minimize(lambda X: list(quad(X)), [(-1, 1)], pop_size=4, iterations=3, seed=0)
    assert np.isfinite(res.fun)
    res = minimize(lambda X: quad(X)[:, None], [(-1, 1)], pop_size=4, iterations=3, seed=0)
    assert np.isfinite(res.fun)


def test_infinite_values_are_allowed():
    f = lambda X: np.where(X[:, 0] > 0, np.inf, quad(X))
    for m in ALL:
        res = minimize(f, [(-1, 1)], m, pop_size=6, iterations=10, seed=0)
        assert res.x[0] <= 0 or math.isinf(res.fun)


@pytest.mark.parametrize("kwargs, match", [
    ({"bounds": [(1, 1)]}, r"bounds\[0\].*lo < hi"),
    ({"bounds": [(0, 1), (2, -2)]}, r"bounds\[1\]"),
    ({"bounds": [(0, math.inf)]}, r"finite"),
    ({"bounds": [(0, math.nan)]}, r"bounds\[0\]"),
    ({"bounds": [-5, 5]}, r"shape \(d, 2\).*\[\(lo, hi\)\]"),
    ({"bounds": []}, r"shape"),
    ({"bounds": [("a", 1)]}, r"pairs of numbers"),
    ({"pop_size": 1}, r"pop_size must be >= 2"),
    ({"pop_size": 2.5}, r"integers"),
    ({"iterations": 0}, r"iterations must be >= 1"),
    # a MemoryError only after numpy tried (pop_size 10**9 reserved 15 GB: the machine swapped or killed it)
    ({"pop_size": 10 ** 9}, r"pop_size x dimensions must be at most 100,000,000 .*got 1,000,000,000 x 1 and 3"),
    ({"bounds": [(-1, 1)] * 1000, "pop_size": 10 ** 6}, r"got 1,000,000 x 1,000"),
    ({"iterations": 10 ** 12}, r"iterations at most 10,000,000"),
    ({"x0": [[0.0, 0.0]]}, r"x0 must have shape \(1,\)"),
    ({"x0": np.zeros((5, 1))}, r"x0 has 5 points but pop_size is 4"),
    ({"x0": [math.nan]}, r"NaN"),
    ({"method": "nope"}, r"unknown method 'nope'.*avoa"),
    ({"p9": 1}, r"unknown option\(s\) p9 for method 'avoa'; its options: alpha, beta"),
    ({"seed": "abc"}, r"seed"),
])
def test_bad_arguments(kwargs, match):
    args = {"fun": quad, "bounds": [(-1, 1)], "method": "avoa", "pop_size": 4, "iterations": 3}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        minimize(**args)


def test_unknown_option_names_the_methods_options():
    with pytest.raises(ValueError, match=r"method 'pso'; its options: c1, c2, vmax_frac, w_end, w_start"):
        minimize(quad, [(-1, 1)], "pso", inertia=0.5)
    with pytest.raises(ValueError, match=r"its options: none"):
        minimize(quad, [(-1, 1)], "random", foo=1)


@pytest.mark.parametrize("method", ALL)
def test_nan_from_fun(method):
    with pytest.raises(ValueError, match=r"fun returned NaN at point"):
        minimize(lambda X: np.full(len(X), np.nan), [(-1, 1)] * 2, method, pop_size=4, iterations=3)


@pytest.mark.parametrize("method", ALL)
def test_wrong_shape_from_fun(method):
    with pytest.raises(ValueError, match=r"fun returned shape \(3,\) for input shape"):
        minimize(lambda X: np.zeros(3), [(-1, 1)] * 2, method, pop_size=4, iterations=3)


def test_not_callable():
    with pytest.raises(ValueError, match="callable"):
        minimize(3, [(-1, 1)])


def test_method_options_and_variant():
    assert method_options("avoa")["p1"] == 0.6
    with pytest.raises(ValueError, match="variant"):
        minimize(quad, [(-1, 1)], "avoa", pop_size=4, iterations=3, variant="other")
    res = minimize(sphere, [(-10, 10)] * 5, "avoa", pop_size=20, iterations=100, seed=0, variant="mealpy")
    assert res.fun < 1e-6


def test_register_method():
    def my_search(fun, lb, ub, n, T, rng, x0, record, *, scale=1.0):
        X = _base.initial_population(rng, lb, ub, n, x0) * scale
        v = _base.evaluate(fun, X)
        k = int(v.argmin())
        return OptimizeResult(X[k], float(v[k]), n, 1, np.array([v[k]]), "mine")

    register_method("mine", my_search, options={"scale": 1.0}, description="test")
    try:
        assert "mine" in methods()
        res = minimize(quad, [(-1, 1)], "mine", pop_size=5, seed=0, scale=0.5)
        assert res.nfev == 5 and abs(res.x[0]) <= 0.5
        with pytest.raises(ValueError, match="already registered"):
            register_method("mine", my_search)
        register_method("mine", my_search, overwrite=True)

        @register_method("mine2")
        def other(fun, lb, ub, n, T, rng, x0, record):
            return my_search(fun, lb, ub, n, T, rng, x0, record)

        assert "mine2" in methods() and callable(other)
    finally:
        _base._REGISTRY.pop("mine", None)
        _base._REGISTRY.pop("mine2", None)
    assert methods() == ALL


def test_benchfuncs_values():
    z = np.zeros((1, 5))
    assert sphere(z)[0] == 0 and rastrigin(z)[0] == 0 and abs(ackley(z)[0]) < 1e-15
    assert rosenbrock(np.ones((1, 5)))[0] == 0
    X = np.random.default_rng(0).uniform(-2, 2, (4, 3))
    for f, ref in [(sphere, lambda x: np.sum(x ** 2)),
                   (rastrigin, lambda x: 10 * len(x) + np.sum(x ** 2 - 10 * np.cos(2 * np.pi * x))),
                   (rosenbrock, lambda x: np.sum(100 * (x[1:] - x[:-1] ** 2) ** 2 + (x[:-1] - 1) ** 2)),
                   (ackley, lambda x: -20 * np.exp(-0.2 * np.sqrt(np.mean(x ** 2)))
                    - np.exp(np.mean(np.cos(2 * np.pi * x))) + 20 + np.e)]:
        np.testing.assert_allclose(f(X), [ref(x) for x in X])


@pytest.mark.parametrize("method", ALL)
def test_every_evaluated_point_is_inside_the_box(method):
    lo, hi = np.array([2.0, -7.0, 0.0]), np.array([3.0, -6.5, 1e-3])    # the origin is outside in x
    seen = []

    def f(X):
        seen.append(X.copy())
        return rastrigin(X)

    minimize(f, np.stack([lo, hi], axis=1), method, pop_size=7, iterations=25, seed=4)
    P = np.concatenate(seen)
    assert np.all(P >= lo) and np.all(P <= hi)

"""AVOA: faithfulness to the authors' MATLAB code, step by step and on the benchmark functions."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vulturenav.optim import minimize
from vulturenav.optim.avoa import levy_sigma
from vulturenav.optim.benchfuncs import ackley, rastrigin, rosenbrock, sphere

P1, P2, P3, ALPHA, BETA, GAMMA = 0.6, 0.4, 0.6, 0.8, 0.2, 2.5


def sequential_archive(values_seq, X_seq, f1, f2, B1, B2):
    """The authors' per-vulture loop, literally."""
    for v, X in zip(values_seq, X_seq):
        for k in range(len(v)):
            if v[k] < f1:
                f1, B1 = v[k], X[k].copy()
            if v[k] > f1 and v[k] < f2:
                f2, B2 = v[k], X[k].copy()
    return f1, f2, B1, B2


@settings(max_examples=100, deadline=None)
@given(st.lists(st.lists(st.integers(0, 6), min_size=2, max_size=7), min_size=1, max_size=4))
def test_archive_matches_sequential_rule(batches):
    n = max(len(b) for b in batches)
    values = iter([np.array(b + [6] * (n - len(b)), dtype=float) for b in batches])   # many ties on purpose
    res = minimize(lambda X: next(values), [(-1.0, 1.0)], "avoa", pop_size=n, iterations=len(batches), seed=0,
                   record=True)
    ref = (math.inf, math.inf, np.zeros(1), np.zeros(1))
    for t, (v, X) in enumerate(zip(res.values_history, res.population_history)):
        ref = sequential_archive([v], [X], *ref)
        assert res.history[t] == ref[0]
    assert res.fun == ref[0] and (ref[0] == math.inf or res.x[0] == ref[2][0])


def test_mealpy_variant_guides_are_the_two_best_of_each_population_and_it_returns_the_best_ever():
    f = lambda X: ((X - 0.3) ** 2).sum(axis=1) + np.sin(3 * X).sum(axis=1)
    res = minimize(f, [(-2.0, 2.0)] * 2, "avoa", pop_size=8, iterations=15, seed=2, record=True, variant="mealpy")
    best = min(v.min() for v in res.values_history)
    assert res.fun == best and f(res.x[None])[0] == best
    np.testing.assert_array_equal(res.history, np.minimum.accumulate([v.min() for v in res.values_history]))


def test_nan_is_reported_with_the_point():
    bad = lambda X: np.where(X[:, 0] > 0.9, np.nan, X[:, 0])
    with pytest.raises(ValueError, match="fun returned NaN at point"):
        minimize(bad, [(0.0, 1.0)], "avoa", pop_size=50, iterations=5, seed=0)


def test_levy_sigma():
    assert levy_sigma(1.5) == pytest.approx(0.6966, abs=1e-4)


def reference_moves(seed, n, d, T, lb, ub, pops, vals):
    """Replay the recorded run with the authors' formulas, one vulture at a time, from the same draws.

    Returns the position each vulture should move to at each iteration, given the recorded positions.
    The random numbers are drawn in the order avoa() draws them: the initial population, then for the
    block of iterations the (6, T, n) uniforms, then the Levy normals of the P2b vultures in (t, i) order.
    """
    rng = np.random.default_rng(seed)
    X0 = lb + (ub - lb) * rng.random((n, d))
    np.testing.assert_array_equal(X0, pops[0])
    U = rng.random((6, T, n, 1))[..., 0]
    frac = np.arange(T) / T
    a = (4 * U[5, :, 0] - 2) * (np.sin(np.pi / 2 * frac) ** GAMMA + np.cos(np.pi / 2 * frac) - 1)
    P1t = (2 * U[5, :, 1] + 1) * (1 - frac) + a
    F = P1t[:, None] * (2 * U[0] - 1)
    p2b = (np.abs(F) < 0.5) & (U[2] >= P2)
    z = rng.standard_normal((2, int(p2b.sum()), d))
    levy = iter(levy_sigma(1.5) * z[0] / np.abs(z[1]) ** (1 / 1.5))
    f1 = f2 = math.inf
    B1 = np.clip(np.zeros(d), lb, ub)
    B2 = B1.copy()
    moves = []
    for t in range(T):
        X = pops[t]
        f1, f2, B1, B2 = sequential_archive([vals[t]], [X], f1, f2, B1, B2)
        new = np.empty_like(X)
        for i in range(n):
            x = X[i]
            Fi = F[t, i]
            R = B1 if U[1, t, i] < ALPHA / (ALPHA + BETA) else B2
            r0, r1, r2 = U[2, t, i], U[3, t, i], U[4, t, i]
            if abs(Fi) >= 1:
                if r0 < P1:
                    x = R - np.abs(2 * r1 * R - x) * Fi
                else:
                    x = R - Fi + r1 * ((ub - lb) * r2 + lb)
            elif abs(Fi) < 0.5:
                if r0 < P2:
                    A = B1 - (B1 * x) / (B1 - x ** 2) * Fi
                    B = B2 - (B2 * x) / (B2 - x ** 2) * Fi
                    x = (A + B) / 2
                else:
                    x = R - np.abs(R - x) * Fi * next(levy)
            else:
                if r0 < P3:
                    x = np.abs(2 * r1 * R - x) * (Fi + r2) - (R - x)
                else:
                    s1 = R * (r1 * x / (2 * np.pi)) * np.cos(x)
                    s2 = R * (r2 * x / (2 * np.pi)) * np.sin(x)
                    x = R - (s1 + s2)
            new[i] = x
        moves.append(np.clip(new, lb, ub))
    return moves


@pytest.mark.parametrize("seed, n, d, T", [(0, 6, 3, 40), (1, 10, 1, 10), (2, 2, 4, 25), (3, 15, 2, 60)])
def test_each_move_follows_the_authors_formulas(seed, n, d, T):
    lb = np.linspace(-3.0, -1.0, d)
    ub = np.linspace(2.0, 6.0, d)
    f = lambda X: ((X - 0.3) ** 2).sum(axis=1) + np.sin(3 * X).sum(axis=1)
    res = minimize(f, np.stack([lb, ub], axis=1), "avoa", pop_size=n, iterations=T, seed=seed,
                   record=True)
    moves = reference_moves(seed, n, d, T, lb, ub, res.population_history, res.values_history)
    for t in range(T - 1):
        np.testing.assert_allclose(res.population_history[t + 1], moves[t], rtol=1e-9, atol=1e-12,
                                   err_msg=f"iteration {t}")


def test_branches_all_exercised():
    """The step test above only proves something if every branch occurs in it."""
    T, n = 40, 6
    rng = np.random.default_rng(0)
    rng.random((n, 3))
    U = rng.random((6, T, n, 1))[..., 0]
    frac = np.arange(T) / T
    a = (4 * U[5, :, 0] - 2) * (np.sin(np.pi / 2 * frac) ** GAMMA + np.cos(np.pi / 2 * frac) - 1)
    F = ((2 * U[5, :, 1] + 1) * (1 - frac) + a)[:, None] * (2 * U[0] - 1)
    aF = np.abs(F)
    counts = [np.sum((aF >= 1) & (U[2] < P1)), np.sum((aF >= 1) & (U[2] >= P1)),
              np.sum((aF < 1) & (aF >= 0.5) & (U[2] < P3)), np.sum((aF < 1) & (aF >= 0.5) & (U[2] >= P3)),
              np.sum((aF < 0.5) & (U[2] < P2)), np.sum((aF < 0.5) & (U[2] >= P2))]
    assert min(counts) > 0, counts


@pytest.mark.slow
@pytest.mark.parametrize("fun, half, limit", [
    (sphere, 100.0, 1e-100), (rastrigin, 5.12, 1e-8), (ackley, 32.0, 1e-12), (rosenbrock, 30.0, 1e-2)])
def test_acceptance_d30(fun, half, limit):
    vals = [minimize(fun, [(-half, half)] * 30, "avoa", pop_size=30, iterations=500, seed=s).fun
            for s in range(10)]
    assert np.mean(vals) < limit, vals


def test_zero_denominator_is_guarded():
    # optimum on the bound 0 (and 1): vultures clipped to it give B = X^2 exactly in Eq. 20
    for lo, hi, target in [(0.0, 1.0, 0.0), (0.0, 1.0, 1.0), (-1.0, 0.0, 0.0)]:
        f = lambda X, c=target: np.abs(X - c).sum(axis=1)
        with np.errstate(all="raise"):
            res = minimize(f, [(lo, hi)] * 2, "avoa", pop_size=10, iterations=200, seed=0)
        assert res.fun == 0.0


def test_constant_objective():
    res = minimize(lambda X: np.ones(len(X)), [(2.0, 3.0)] * 2, "avoa", pop_size=5, iterations=20, seed=0)
    assert res.fun == 1.0 and np.all((res.x >= 2.0) & (res.x <= 3.0))


def test_planner_sized_problem():
    # the seed paper's setting: 10 agents x 10 iterations over one variable in [-5, 5]
    rng = np.random.default_rng(0)
    errs = [minimize(lambda X: (X[:, 0] - 1.234) ** 2, [(-5, 5)], pop_size=10, iterations=10, seed=rng).fun
            for _ in range(50)]
    assert np.median(errs) < 1e-3


def test_a_block_without_levy_steps_has_the_array_types_of_one_with_them():
    """A block where no vulture takes Eq. 22's branch (common with 2 agents and 1 iteration) hands the kernels the
    same array types (numba compiles per type: a read-only empty array was a second compile inside a timed step)."""
    import numba

    from vulturenav.optim import avoa as A

    lb, ub = np.array([-math.pi]), np.array([math.pi])
    setup = A._setup(lb, ub, 2, 1, P1, P2, P3, ALPHA, BETA, 1.5, "authors")
    rng = np.random.default_rng(0)
    blocks = [A._draw_block(rng, 0, 1, 1, 2, 1, GAMMA, 1.5, setup) for _ in range(50)]
    without = [b for b in blocks if b.levy_num.shape[0] == 0]
    with_steps = [b for b in blocks if b.levy_num.shape[0] > 0]
    assert without and with_steps
    for field in ("levy_num", "levy_den"):
        assert numba.typeof(getattr(without[0], field)) == numba.typeof(getattr(with_steps[0], field))

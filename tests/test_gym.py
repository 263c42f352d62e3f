"""The Gymnasium environment: API conformance, seeding, rewards, rendering, and the AVOA planner through it."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the gym tests need the optional extra: pip install 'vulturenav[gym]'")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import vulturenav.gym  # noqa: E402,F401  (registers vulturenav/UnknownNav-v0)
from vulturenav.gym import ENV_ID, UnknownNavEnv  # noqa: E402
from vulturenav.planners import make_planner  # noqa: E402
from vulturenav.scenario import load_scenario  # noqa: E402
from vulturenav.sim import simulate  # noqa: E402


def _make(**kwargs):
    return gymnasium.make(ENV_ID, **kwargs)


@pytest.mark.parametrize("speed_control", [False, True])
def test_passes_the_gymnasium_env_checker(speed_control):
    """check_env (spaces, seeding determinism, step/reset types, rendering) passes."""
    env = _make(scenario="paper-dynamic-obstacles", render_mode="rgb_array", speed_control=speed_control)
    with warnings.catch_warnings():
        # the one advisory it gives: the action is in radians, not normalised to [-1, 1]
        warnings.filterwarnings("ignore", message=".*symmetric and normalized space.*")
        check_env(env.unwrapped)
    env.close()


def test_make_by_module_path_without_importing_first():
    """The 'module:id' form imports vulturenav.gym itself."""
    env = gymnasium.make("vulturenav.gym:vulturenav/UnknownNav-v0", scenario="paper-map3")
    obs, info = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape == (180 + 4,)
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    env.close()


def test_observation_layout_matches_the_world():
    """Ranges first, then the target ahead/left in the robot frame, then the previous command."""
    env = UnknownNavEnv("paper-map3")
    obs, info = env.reset(seed=0)
    w = env.unwrapped.world
    assert np.allclose(obs[:180], env.observation.ranges, atol=1e-5)
    dist = np.hypot(*(w.target_position - w.position))
    # the robot starts facing the target: all of it is ahead, none to the left
    assert obs[180] == pytest.approx(dist, rel=1e-6) and abs(obs[181]) < 1e-4
    assert tuple(obs[182:]) == (0.0, 1.0)
    obs, *_ = env.step(np.array([0.3]))
    assert obs[182] == pytest.approx(0.3, abs=1e-6)


def test_seeded_resets_are_reproducible_and_differ_across_seeds():
    """The same seed gives the same random world; another seed another one."""
    scen = {"name": "rnd", "world": {"bounds": [0, 0, 20, 20], "dt": 0.5, "max_steps": 50},
            "robot": {"start": [1, 1], "radius": 0.4, "speed": 1.0},
            "sensor": {"range": 4.0, "fov_deg": 360, "beams": 36},
            "target": {"position": [18, 18], "tolerance": 0.5},
            "obstacles": [{"type": "random_circles", "count": 6, "region": [4, 4, 16, 16],
                           "radius": [0.5, 1.5], "speed": [0.0, 0.5]}]}
    env = UnknownNavEnv(load_scenario(scen))
    a, _ = env.reset(seed=3)
    mov_a = env.world.movers.positions().copy()
    b, _ = env.reset(seed=3)
    assert np.array_equal(a, b) and np.array_equal(mov_a, env.world.movers.positions())
    env.reset(seed=4)
    assert not np.array_equal(mov_a, env.world.movers.positions())
    # unseeded resets follow the env's own generator: reproducible after a seeded one
    env.reset(seed=10)
    s1 = [env.reset()[1]["seed"] for _ in range(3)]
    env.reset(seed=10)
    assert [env.reset()[1]["seed"] for _ in range(3)] == s1


def test_rewards_progress_time_and_collision():
    """Driving straight at the target earns its progress minus the time penalty; a crash is penalised."""
    env = UnknownNavEnv("paper-dynamic-obstacles", time_penalty=0.01, collision_penalty=10.0)
    env.reset(seed=0)
    _, r, term, trunc, info = env.step(np.array([0.0]))
    assert r == pytest.approx(1.0 * 0.5 - 0.01) and not term and not trunc
    total, steps = r, 1
    while not (term or trunc):  # straight on: the fast obstacle crosses the line and hits the robot
        _, r, term, trunc, info = env.step(np.array([0.0]))
        total, steps = total + r, steps + 1
    assert term and info["outcome"] == "collision" and "moving obstacle" in info["detail"]
    assert info["collision"].kind == "moving" and info["collision"].avoidable in (True, False)
    assert r < -9.0
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.array([0.0]))


def test_truncates_at_the_step_budget():
    """Turning in circles ends truncated after max_steps with outcome 'timeout'."""
    env = UnknownNavEnv("paper-map3", max_steps=5)
    env.reset(seed=0)
    for k in range(5):
        _, _, term, trunc, info = env.step(np.array([0.5]))
    assert trunc and not term and info["outcome"] == "timeout" and info["step"] == 5


def test_render_rgb_array():
    """render() returns an RGB image with the scene drawn on it."""
    env = _make(scenario="paper-map3", render_mode="rgb_array", render_width=320)
    env.reset(seed=0)
    env.step(np.array([0.0]))
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3 and img.shape[1] == 320
    assert (img.reshape(-1, 3) != 255).any(axis=1).mean() > 0.02
    plain = _make(scenario="paper-map3")
    plain.reset(seed=0)
    assert plain.render() is None
    env.close()


@pytest.mark.parametrize("name", ["paper-map3", "paper-dynamic-obstacles"])
def test_avoa_through_the_env_matches_simulate(name):
    """AVOA driving the env (heading -> heading-change action) repeats simulate(): same outcome and path."""
    seed = 0
    env = _make(scenario=name, speed_control=True)
    u = env.unwrapped
    _, info = env.reset(seed=seed)
    planner = make_planner("avoa")
    planner.reset(u.world.task(), rng=u.world.planner_rng)
    positions, outcome = [info["position"]], None
    while outcome is None:
        cmd = planner.plan(u.observation)
        if cmd.give_up:
            outcome = "gave_up"
            break
        speed = 1.0 if cmd.speed is None else cmd.speed / u.world.speed
        _, _, term, trunc, info = env.step(np.array([u.heading_change(cmd.heading), speed]))
        positions.append(info["position"])
        if term or trunc:
            outcome = info["outcome"]
    ep = simulate(load_scenario(name), make_planner("avoa"), seed=seed)
    assert outcome == ep.outcome
    assert len(positions) == len(ep.trajectory)
    np.testing.assert_allclose(np.array(positions), ep.trajectory, atol=1e-9)
    env.close()


def test_bad_render_mode_is_one_clear_error():
    with pytest.raises(ValueError, match="render_mode"):
        UnknownNavEnv("paper-map3", render_mode="human")


def test_turn_rate_limit_bounds_the_action():
    """With max_turn_rate the action's bounds are ± rate·dt, and a larger request is clipped to it."""
    spec = load_scenario("paper-map3").model_dump()
    spec["robot"]["max_turn_rate"] = 1.0
    spec.pop("description", None)
    env = UnknownNavEnv(load_scenario(spec))
    assert env.action_space.high[0] == pytest.approx(0.5)
    env.reset(seed=0)
    h0 = env.world.heading
    obs, *_ = env.step(np.array([2.0]))
    assert env.world.heading == pytest.approx(h0 + 0.5) and obs[182] == pytest.approx(0.5)


BAD_ACTIONS = [  # (speed_control, action, what the message must name)
    (False, None, "None"), (False, [None], "real numbers"), (False, np.array([np.nan]), "finite"),
    (False, [np.inf], "finite"), (False, [], r"shape \(1,\)"), (False, [0.1, 0.2, 0.3], r"shape \(1,\)"),
    (False, [[0.1]], r"shape \(1,\)"), (False, 0.1, r"shape \(1,\)"), (False, "left", "numbers"),
    (False, [1 + 2j], "numbers"), (False, np.array([1 + 2j]), "real numbers"), (True, np.array([0.1, np.nan]), "finite"), (True, [0.1, None], "real numbers"),
    # a boolean was 1 rad and a date its day count (numpy casts both to float64 silently):
    (False, np.array([True]), "real numbers"), (False, np.array(["2020-01-01"], dtype="datetime64[D]"), "real numbers"),
    (False, [[0.1], [0.1, 0.2]], "numbers"),
    (True, [0.1], r"shape \(2,\)"), (True, [[0.1, 1.0]], r"shape \(2,\)"),
    (False, [0.1] * 100_000, r"shape \(1,\)"),  # the message quoted all 100,000 values
]


@pytest.mark.parametrize("speed_control, action, message", BAD_ACTIONS)
def test_a_bad_action_is_one_value_error_and_leaves_the_episode_as_it_was(speed_control, action, message):
    """NaN, None, wrong shapes are refused at step() (issue 13), before the world moves."""
    env = UnknownNavEnv("paper-dynamic-obstacles", speed_control=speed_control)
    env.reset(seed=0)
    before = (env.world.step_count, env.world.position.copy(), env.world.heading)
    with pytest.raises(ValueError, match=message) as err:
        env.step(action)
    assert "action" in str(err.value) and "\n" not in str(err.value) and len(str(err.value)) < 300
    assert before[0] == env.world.step_count and np.array_equal(before[1], env.world.position)
    assert before[2] == env.world.heading
    obs, *_ = env.step(np.array([0.0, 1.0]) if speed_control else np.array([0.0]))  # the episode goes on
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("field, value", [("max_steps", -1), ("max_steps", 0), ("max_steps", 2.5),
                                          ("max_steps", True), ("render_width", 0), ("time_penalty", float("nan")),
                                          ("reach_bonus", "10"), ("render_width", 10**6),
                                          ("speed_control", "false"), ("speed_control", 1)])
def test_bad_constructor_arguments_are_one_value_error_naming_them(field, value):
    with pytest.raises(ValueError, match=f"^{field} must be"):
        UnknownNavEnv("paper-map3", **{field: value})


def test_observations_stay_inside_the_observation_space_under_random_actions():
    """Random (in-space and clipped out-of-space) actions over whole episodes: every observation is in the space."""
    for speed_control in (False, True):
        env = _make(scenario="paper-dynamic-obstacles", speed_control=speed_control)  # with the passive checker
        rng = np.random.default_rng(1)
        env.action_space.seed(1)
        for episode in range(3):
            obs, _ = env.reset(seed=episode)
            done = False
            while not done:
                assert env.observation_space.contains(obs)
                action = env.action_space.sample() * rng.choice([1.0, 3.0])  # x3: beyond the bounds, clipped
                obs, reward, term, trunc, info = env.step(action)
                assert np.isfinite(reward)
                done = term or trunc
            assert env.observation_space.contains(obs)
        env.close()


@pytest.mark.parametrize("options", [{"start": [1, 1]}, ["x"]])
def test_reset_options_are_refused_not_ignored(options):
    """None is defined: an option meant for another environment would otherwise pass unnoticed."""
    env = UnknownNavEnv("paper-map3")
    with pytest.raises(ValueError, match="reset\\(\\) takes no options"):
        env.reset(seed=0, options=options)
    env.reset(seed=0, options={})  # an empty mapping, as wrappers pass, is fine

"""The progress monitor's window is a length of travel (option ``stall_travel``), not a count of steps.

The same scene at two time steps stalls after the same motion, and a fast robot with long steps that
rocks at a thicket's edge (Eq. 5's own choice) hands over to the escape after that motion, not after
16 of its long steps.
"""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from vulturenav.cli import app
from vulturenav.generate import generate
from vulturenav.metrics import path_length
from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic.planner import STALL_MIN_STEPS, steps_for
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate


def u_scene(dt: float):
    """A U deeper than the lidar reaches across the line to the target, a 0.2 m robot at 0.5 m/s."""
    walls = [([8, -3], [8, 3]), ([0, 3], [8, 3]), ([0, -3], [8, -3])]
    return load_scenario({
        "name": f"u-dt{dt}", "world": {"bounds": [-4, -10, 20, 10], "dt": dt, "max_steps": round(60 / dt)},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 360},
        "target": {"position": [14, 0], "tolerance": 0.2},
        "obstacles": [{"type": "wall", "from": a, "to": b, "thickness": 0.2} for a, b in walls]})


def travel_before_the_stall(dt: float, options: dict) -> tuple[float, float]:
    """(metres driven over the steps without progress that ended in the stall's escape, the robot's step V·dt)."""
    planner = make_planner("avoa", {"enter": "stall", "record": False, **options})  # only a stall enters
    log, plan = [], planner.plan

    def watched(obs):
        command = plan(obs)
        log.append((obs.position.copy(), planner.escape.active, planner.escape.monitor.since))
        return command

    planner.plan = watched
    scene = u_scene(dt)
    simulate(scene, planner, 0, record_infos=False, max_steps=round(20 / dt))  # the stall comes after ~14 s
    k = next(i for i, (_, active, _) in enumerate(log) if active)
    since = log[k][2]  # the steps without progress that made the stall
    P = np.array([p for p, _, _ in log[k - since:k + 1]])
    return float(np.hypot(*np.diff(P, axis=0).T).sum()), scene.robot.speed * dt


def test_the_same_scene_at_two_time_steps_stalls_after_the_same_travel():
    short, step_short = travel_before_the_stall(0.05, {})
    long, step_long = travel_before_the_stall(0.2, {})
    assert abs(short - 0.8) <= step_short and abs(long - 0.8) <= step_long  # stall_travel's 0.8 m at both
    assert abs(short - long) <= max(step_short, step_long)
    # counted in steps (16, the former default) the same U stalled after 4 x the motion at dt 0.2
    counted = {dt: travel_before_the_stall(dt, {"stall_travel": 16 * 0.5 * dt})[0] for dt in (0.05, 0.2)}
    assert counted[0.2] > 3.5 * counted[0.05]


def test_a_fast_robot_rocking_at_a_thicket_edge_hands_over_to_the_escape_sooner():
    # clutter-leap (benchmarks/variants.py): 1.5 m/s, dt 0.2 s, 0.3 m steps through gaps of 0.44 m; this scene
    # rocked at a thicket's edge for 16 steps (4.8 m) before the stall under the former count; now 6 (1.8 m)
    scene = load_scenario(generate("clutter", 4, 100, {"speed": 1.5, "dt": 0.2, "density": 1.0})[3])
    now = simulate(scene, make_planner("avoa", {"record": False}), 0, record_infos=False)
    before = simulate(scene, make_planner("avoa", {"record": False, "stall_travel": 4.8, "stuck_travel": 9.6}), 0,
                      record_infos=False)
    assert now.outcome == before.outcome == "reached"
    assert now.steps <= 0.75 * before.steps
    assert path_length(now.trajectory) <= 0.75 * path_length(before.trajectory)


@pytest.mark.parametrize(("length", "unit", "floor", "steps"), [
    (0.8, 0.05, STALL_MIN_STEPS, 16), (0.8, 0.5, STALL_MIN_STEPS, STALL_MIN_STEPS),  # the families', the built-ins'
    (0.8, 0.1, STALL_MIN_STEPS, 8), (10.0, 0.1, 1, 100),  # exact multiples are not rounded up by the float division
    (10.0, 0.3, 1, 34), (10.0, 20.0, 1, 1),  # DYNAMIC_S at a dt that does not divide it: rounded up, at least 1
    (1e4, 1e-300, 1, 10**9), (1e4, 5e-324, 1, 10**9), (1e4, 1e-200 * 1e-200, 1, 10**9),  # a tiny V·dt: capped
    (1e4, 1e-300, 2 * 10**9, 2 * 10**9),  # a floor above the cap (twice a capped stall window) wins
])
def test_a_length_becomes_whole_steps(length, unit, floor, steps):
    assert steps_for(length, unit, floor) == steps


@pytest.mark.parametrize("item", ["stall_travel=0", "stall_travel=-1", "stall_travel=1e300", "stuck_travel=0",
                                  "stuck_travel=1e5", "stall_travel=nan", "stall_steps=16"])
def test_bad_stall_lengths_are_one_line_and_status_2(item):
    result = CliRunner().invoke(app, ["run", "paper-map3", "--planner", "avoa", "--set", item, "--max-steps", "5"])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and item.split("=")[0] in lines[0], result.output


@pytest.mark.parametrize("dt", [0.1, 1e-8, 1e-9])
def test_no_mover_sensed_is_never_dynamic_even_at_a_tiny_time_step(dt):
    """DYNAMIC_S in steps reaches STEPS_CAP at dt <= 1e-8 s; "no moving point sensed yet" must still not count as one
    sensed within DYNAMIC_S, so a wall across the line to the target enters the escape at once (enter=blocked)."""
    from vulturenav.world import World

    scene = load_scenario({
        "name": "wall", "world": {"bounds": [-4, -6, 12, 6], "dt": dt, "max_steps": 10},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 180},
        "target": {"position": [8, 0], "tolerance": 0.2},
        "obstacles": [{"type": "wall", "from": [2, -3], "to": [2, 3], "thickness": 0.2}]})
    world = World(scene, 0)
    planner = make_planner("avoa", {"record": False})
    planner.reset(world.task(), np.random.default_rng(0))
    planner.plan(world.observe())
    assert planner.escape.active and planner.escape.cause == "blocked"

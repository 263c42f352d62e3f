"""Range noise and the tracker's static/moving test (issue 12, docs/results/noise.md, "Static or moving
under range noise"): a field of small static cylinders seen through a noisy lidar is sensed static (before the fix, 70-97 %
of the steps at σ = 0.02-0.05 m held a moving point), and a disc crossing the robot's way is still sensed moving
within a step of being seen. The world's truth (the movers' positions) is the oracle.
"""

from __future__ import annotations

import numpy as np
import pytest

from vulturenav.planners import make_planner
from vulturenav.scenario import Scenario
from vulturenav.world import World


def _scene(noise: float, movers: list[dict], rows=(-1.2, -0.6, 0.6, 1.2)) -> Scenario:
    """A robot driving through a field of 0.075 m cylinders (0.6 m apart, in ``rows`` off its line), with ``movers``."""
    cylinders = [{"type": "circle", "center": [x, y], "radius": 0.075} for x in np.arange(0.6, 7.0, 0.6) for y in rows]
    return Scenario.model_validate({
        "name": "noisy-field", "world": {"bounds": [-2, -4, 10, 4], "dt": 0.1, "max_steps": 200},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720, "noise_std": noise},
        "target": {"position": [8, 0], "tolerance": 0.25},
        "obstacles": [{"type": "circle", "center": [float(x), float(y)], "radius": 0.075} for x, y in
                      ((c["center"][0], c["center"][1]) for c in cylinders)] + movers})


def _run(scenario: Scenario, steps: int):
    """Each step's percept (moving points) and the movers' (x, y, r) when it was sensed."""
    world = World(scenario, seed=0)
    planner = make_planner("avoa")
    planner.reset(world.task(), rng=world.planner_rng)
    sense, rows = planner.sensing.sense, []

    def watched(obs):
        percept = sense(obs)
        rows.append((percept.moving.copy(), world.moving_circles().copy(), percept.hits.copy()))
        return percept

    planner.sensing.sense = watched
    for _ in range(steps):
        if world.advance(planner.plan(world.observe(world.shapes()))) is not None:
            break
    return rows


@pytest.mark.parametrize("noise", [0.02, 0.05])
def test_static_cylinders_under_range_noise_are_sensed_static(noise):
    rows = _run(_scene(noise, []), 60)
    assert len(rows) == 60
    moving_steps = sum(len(moving) > 0 for moving, _, _ in rows)
    assert moving_steps <= 1, moving_steps  # before: 40 and more of the 60


@pytest.mark.parametrize("noise, within", [(0.0, 1), (0.02, 1)])  # steps: its first measurement decides
def test_a_crossing_disc_is_sensed_moving_soon_after_it_is_seen(noise, within):
    disc = {"type": "circle", "center": [3.3, -3.0], "radius": 0.3,
            "motion": {"type": "linear", "velocity": [0.0, 0.6], "bounce": True}}  # 1.2 x the robot's speed
    rows = _run(_scene(noise, [disc], rows=(0.6, 1.2)), 40)  # the disc comes from the open side
    seen = detected = None
    for k, (moving, movers, hits) in enumerate(rows):
        x, y, r = movers[0]
        on = np.abs(np.hypot(hits[:, 0] - x, hits[:, 1] - y) - r) < 3 * noise + 1e-6
        if seen is None and on.sum() >= 4:
            seen = k
        if seen is not None and len(moving) and (np.hypot(moving[:, 0] - x, moving[:, 1] - y) < r + 0.1).any():
            detected = k
            break
    assert seen is not None and detected is not None
    assert detected - seen <= within, (seen, detected)

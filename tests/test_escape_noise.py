"""The escape under range noise, a known limitation (issue 12, docs/planner.md "Known limitations", "Noisy packed
clutter"): a wall of cylinders with a 0.66 m gap on the line start -> target, which the plan at r + margin
(0.24 m) lets through but the local test, keeping r + margin from every raw hit, mostly refuses under
σ = 0.05 m (9 cm of slack per side, 1.8 σ), and a 1.0 m gap 1.6 m off the line. avoa tries the narrow gap
first: 13.1 and 15.4 m (episode seeds 0, 1) where the way through the wide gap is 7.8 m. A first plan
inflation r + margin + 2σ (tried, not kept: worse on generated noisy clutter) gave 7.7-7.8 m here. Strict
xfail: it reports when a change fixes it.
"""

from __future__ import annotations

import numpy as np
import pytest

from vulturenav.metrics import path_length
from vulturenav.planners import make_planner
from vulturenav.scenario import Scenario
from vulturenav.sim import simulate

R = 0.1  # the cylinders' radius


def _row(y0: float, y1: float, pitch: float = 0.35) -> list[dict]:
    """Cylinders at x = 3 from y0 to y1 (both ends), about ``pitch`` apart (no gap the robot fits through)."""
    n = max(1, round(abs(y1 - y0) / pitch))
    return [{"type": "circle", "center": [3.0, float(y)], "radius": R} for y in np.linspace(y0, y1, n + 1)]


def _scene(noise: float, narrow: float = 0.66) -> Scenario:
    """The wall: a gap of ``narrow`` m (surface to surface) on the line start -> target, one of 1.0 m at y = 1.6."""
    h = narrow / 2 + R
    obstacles = _row(h, 1.1 - R) + _row(-h, -3.5) + _row(2.1 + R, 3.5)
    return Scenario.model_validate({
        "name": "noisy-gap", "world": {"bounds": [-1, -3.5, 7, 3.5], "dt": 0.1, "max_steps": 400},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720, "noise_std": noise},
        "target": {"position": [6, 0], "tolerance": 0.25}, "obstacles": obstacles})


@pytest.mark.xfail(strict=True, reason="known limitation: noisy gaps (docs/planner.md, Known limitations)")
@pytest.mark.parametrize("seed", [0, 1])
def test_noisy_narrow_gap_is_left_for_the_wide_one(seed):
    """Under σ = 0.05 m the robot reaches the target through the wide gap without trying the narrow one first."""
    sc = _scene(0.05)
    ep = simulate(sc, make_planner("avoa"), seed, record_infos=False)
    assert ep.outcome == "reached", ep.events[-1:]
    traj = np.asarray(ep.trajectory)
    assert path_length(ep.trajectory) < 9.0  # 7.8 m through the wide gap; 13-15 m now
    k = int(np.argmax(traj[:, 0] >= 3.0))  # where the robot crossed the wall
    assert traj[k, 1] > 1.1, traj[k]  # through the wide gap (seed 0 goes through the narrow one now)

"""Issue 12's safety guarantee for static obstacles, as a hypothesis property over random dense clutter.

With the layer ``feasibility`` on, whatever the other options:

* **against the sensed points (any noise)**: every step's segment p_k -> p_k+1 keeps at least
  min(r + margin, |p_k - h|) from every hit point h of the scan the step was planned from (a point
  farther than r + margin is not approached within r + margin; a nearer one is not approached at all);
* **against the true obstacles (noise-free)**: the robot's swept disc never intersects a static obstacle
  whose surface any scan at or before that step has hit (shapely, on the scenario's true geometry);
* **with noise σ ≤ margin / 4**: the same against the true obstacles, since a hit lies within a
  few σ of the surface and the robot keeps the margin from it (a smaller margin is checked against
  the sensed points only).

"margin" is the margin the step kept (``planner.step_margin``): the option's, or a quarter of it on an
escape path through a passage narrower than 2 (r + margin) (escape.EscapeMode.margin), or in the fallback's
squeeze past a mover (feasibility.SQUEEZE_SHARE; here only where noise makes static hits look moving: the scenes
have no movers, tests/test_planner_crowd.py checks the squeeze beside a mover).

The true-obstacle part needs a margin > 0: with ``safety_margin=0`` the robot keeps r from every hit
point but may touch the surface between two beams' hits (hypothesis found that case), so margins of
0.02 m, 0.1 m and the default (0.2·r) are drawn. Shrinking is skipped to keep the run bounded: a
failure prints the drawn example as it is.

Scenes: 3-5 m worlds with 12-40 cylinders of radius 0.05-0.15 m and a few short walls at random,
robot r 0.2 m, v 0.5 m/s, dt 0.1 s, a 360° lidar; episodes are cut at 120 steps to keep the test
bounded (~30-60 s). A scene is kept as drawn when start and target are free (others are rejected).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point

from oracles import static_shapes
from test_planner_acceptance import Recorder
from vulturenav.planners import make_planner
from vulturenav.scenario import scenario_from_dict
from vulturenav.scenario import ScenarioError
from vulturenav.sim import simulate

RADIUS, STEPS = 0.2, 120


@st.composite
def clutter(draw):
    """A random dense clutter scene (dict) with sensor noise."""
    w = draw(st.floats(3.0, 5.0))
    h = draw(st.floats(3.0, 4.0))
    start = [0.5, draw(st.floats(0.6, h - 0.6))]
    target = [w - 0.5, draw(st.floats(0.6, h - 0.6))]
    obstacles = []
    for _ in range(draw(st.integers(12, 40))):
        c = [draw(st.floats(0.9, w - 0.9)), draw(st.floats(0.1, h - 0.1))]
        obstacles.append({"type": "circle", "center": c, "radius": draw(st.floats(0.05, 0.15))})
    for _ in range(draw(st.integers(0, 2))):
        a = [draw(st.floats(1.0, w - 1.0)), draw(st.floats(0.3, h - 0.3))]
        ang = draw(st.floats(0, math.pi))
        b = [a[0] + 0.8 * math.cos(ang), a[1] + 0.8 * math.sin(ang)]
        obstacles.append({"type": "wall", "from": a, "to": b, "thickness": 0.05})
    return {
        "name": "safety-clutter", "world": {"bounds": [0, 0, w, h], "dt": 0.1, "max_steps": STEPS},
        "robot": {"start": start, "radius": RADIUS, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": draw(st.sampled_from([360, 720])),
                   "noise_std": draw(st.sampled_from([0.0, 0.0, 0.005, 0.02]))},
        "target": {"position": target, "tolerance": 0.25},
        "obstacles": obstacles,
    }


OPTIONS = st.fixed_dictionaries({}, optional={
    "memory": st.booleans(), "tracking": st.booleans(), "intercept": st.booleans(),
    "escape": st.sampled_from(["map", "none"]), "preset": st.sampled_from(["default", "paper"]),
    "heading_term": st.sampled_from(["turn", "bearing"]), "alpha2": st.sampled_from([0.0, 0.1, 2.0, 10.0]),
    "alpha3": st.sampled_from([0.0, 0.06, 1.0]), "memory_cell": st.sampled_from([0.1, 0.2, 0.5]),
    "stall_travel": st.sampled_from([0.2, 0.8]), "escape_alpha2": st.sampled_from([0.0, 0.1]),
    "safety_margin": st.sampled_from([0.02, 0.1]),  # 0: only the sensed points are kept clear (see the docstring)
    "optimizer": st.sampled_from(["avoa", "grid", "pso"]),
})


class MarginRecorder(Recorder):
    """The Recorder, also keeping the margin each step kept (less on an escape path through a narrow passage)."""

    def reset(self, task, rng=None):
        self.margins = []
        super().reset(task, rng)

    def plan(self, observation):
        command = super().plan(observation)
        self.margins.append(self.inner.step_margin)
        return command


def _scene(d):
    """The scenario of a drawn dict, or None when start or target is blocked (rejected)."""
    try:
        return scenario_from_dict(d)
    except (ScenarioError, ValueError):
        return None


@pytest.mark.slow
@settings(max_examples=25, deadline=None, derandomize=True, phases=[Phase.explicit, Phase.reuse, Phase.generate], suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(scene=clutter(), options=OPTIONS, seed=st.integers(0, 2**16))
def test_no_step_into_a_sensed_static_obstacle(scene, options, seed):
    """The feasibility layer's guarantee, checked on the executed trajectory (see the module docstring)."""
    sc = _scene(scene)
    if sc is None:
        return
    options = dict(options, feasibility=True, record=False)
    rec = MarginRecorder(make_planner("avoa", options))
    ep = simulate(sc, rec, seed, record_infos=False)
    traj = np.asarray(ep.trajectory)
    shapes = static_shapes(sc)
    sigma = sc.sensor.noise_std
    seen = set()  # obstacles whose surface a scan has hit so far
    for k, hits in enumerate(rec.scans):  # the scan of step k, planned from trajectory[k]
        step, p = k, traj[k]
        p1 = traj[k + 1] if k + 1 < len(traj) else p
        path = LineString([p, p1]) if not np.allclose(p, p1) else Point(p)
        for h in hits:  # against the sensed points, exactly
            need = min(RADIUS + rec.margins[k], math.dist(p, h))
            assert path.distance(Point(h)) >= need - 1e-9, (step, p, p1, h)
        if len(hits):
            pts = [Point(h) for h in hits]
            tol = 1e-6 + 5.0 * sigma
            for i, shape in enumerate(shapes):
                if i not in seen and any(shape.distance(q) <= tol for q in pts):
                    seen.add(i)
        if sigma == 0.0 or rec.margins[k] >= 4.0 * sigma:  # against the true obstacles shown so far
            for i in seen:
                assert path.distance(shapes[i]) > RADIUS, (step, i, p, p1, ep.outcome)
    if sigma == 0.0 or min(rec.margins, default=rec.inner.margin) >= 4.0 * sigma:
        assert not (ep.outcome == "collision" and "static obstacle" in ep.events[-1]), ep.events[-1]

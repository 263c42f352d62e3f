"""Crowds (issue 12): slow discs are tracked as moving with their true velocity, walls stay static, the contact
horizon's fallback takes the latest predicted contact, and generated crowds that once ended in an at-fault
collision are crossed. The world's truth (positions, velocities, the collision verdict) is the oracle.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vulturenav.generate import generate
from vulturenav.planners import make_planner
from vulturenav.planners.metaheuristic import feasibility as feas
from vulturenav.scenario import Scenario, load_scenario
from vulturenav.sim import simulate
from vulturenav.world import World


def slow_crossing() -> Scenario:
    """A small robot's route crossed by a slow disc (0.3 m/s: 3 cm a step, less than a 0.1 m memory cell),
    beside a wall."""
    return Scenario.model_validate({
        "name": "slow-crossing", "world": {"bounds": [-2, -4, 10, 4], "dt": 0.1, "max_steps": 60},
        "robot": {"start": [0, 0], "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": 720},
        "target": {"position": [8, 0], "tolerance": 0.25},
        "obstacles": [{"type": "wall", "from": [-1, 1.5], "to": [9, 1.5], "thickness": 0.1},
                      {"type": "circle", "center": [3.0, -2.0], "radius": 0.3,
                       "motion": {"type": "linear", "velocity": [0.1, 0.28], "bounce": True}}]})


def test_a_slow_disc_is_tracked_as_moving_with_its_true_velocity_and_a_wall_stays_static():
    world = World(slow_crossing(), seed=0)
    planner = make_planner("avoa")
    planner.reset(world.task(), rng=world.planner_rng)
    clusters = []
    update = planner.tracker.update
    planner.tracker.update = lambda *a, **k: clusters.append(update(*a, **k)) or clusters[-1]
    disc_rows, wall_speeds = [], []
    for _ in range(45):
        obs = world.observe(world.shapes())
        cmd = planner.plan(obs)
        cl = clusters[-1]
        pts = obs.position + obs.ranges[obs.hit, None] * np.column_stack((np.cos(obs.angles[obs.hit]),
                                                                         np.sin(obs.angles[obs.hit])))
        disc, truth = world.moving_circles()[0], world.movers.velocities()[0]
        for c in range(len(cl.centroids)):
            surface = pts[cl.labels == c]
            if np.abs(np.hypot(*(surface - disc[:2]).T) - disc[2]).max() < 1e-6:  # the disc's visible surface
                disc_rows.append((bool(cl.moving[c]), float(math.hypot(*(cl.velocity[c] - truth)))))
            elif np.abs(surface[:, 1] - 1.45).max() < 1e-6:  # the wall's near face
                wall_speeds.append(float(math.hypot(*cl.velocity[c])))
        if world.advance(cmd) is not None:
            break
    late = disc_rows[5:]
    assert len(late) >= 20 and len(wall_speeds) >= 20
    assert all(moving for moving, _ in late)
    assert max(err for _, err in late) < 0.03  # m/s, against the world's velocity
    assert max(wall_speeds) < 1e-9  # the wall's visible part slides with the robot; the wall does not move


def contact_steps_oracle(rel, rel_step, radius, horizon=200.0):
    """First time (steps) at which a point at ``rel`` moving by ``rel_step`` per step comes within ``radius``
    of the origin, by dense sampling."""
    tau = np.linspace(0.0, horizon, 200_001)
    d = np.hypot(rel[0] + tau * rel_step[0], rel[1] + tau * rel_step[1])
    inside = np.flatnonzero(d < radius)
    return tau[inside[0]] if len(inside) else math.inf


@pytest.mark.parametrize("seed", range(5))
def test_moving_contact_time_matches_a_sampled_oracle(seed):
    rng = np.random.default_rng(seed)
    k = 6
    rel = rng.uniform(-2, 2, (k, 2))
    rel[np.hypot(*rel.T) < 0.5] *= 3.0  # every point outside the contact radius at the start
    vel = rng.uniform(-0.1, 0.1, (k, 2))
    f = feas.Feasibility(True, np.zeros((2, 0)), np.zeros(0), rel[:, 0].copy(), rel[:, 1].copy(), vel[:, 0].copy(),
                         vel[:, 1].copy(), np.full(k, 0.24 ** 2), 10.0, 0.05, 0.0, 0.0, False, 0.0, 0.0, 0.0, 0.0)
    for heading in np.linspace(-math.pi, math.pi, 7):
        u = 0.05 * np.array([math.cos(heading), math.sin(heading)])
        got = feas.moving_contact_steps(u[0], u[1], f, 0.2 ** 2)
        want = min(contact_steps_oracle(q, v - u, 0.2) for q, v in zip(rel, vel))
        assert got == pytest.approx(want, abs=2e-3) if math.isfinite(want) else got == math.inf


def test_when_every_heading_meets_a_disc_within_the_horizon_the_latest_contact_is_taken_not_a_stop():
    """A disc 0.5 m ahead coming head-on at 1.5x the robot's speed: stopping meets it soonest."""
    f = feas.Feasibility(True, np.zeros((2, 0)), np.zeros(0), np.array([0.7, 0.7]), np.array([0.0, 0.05]),
                         np.array([-0.075, -0.075]), np.zeros(2), np.full(2, 0.24 ** 2), 10.0, 0.05, 0.0, 0.0,
                         False, 0.0, 0.0, 0.0, 0.0)

    class Fun:
        feasibility = f
        context = type("C", (), {"robot_radius": 0.2})()

        def __call__(self, X):
            return feas.PENALTY + np.abs(X[:, 0])  # every heading infeasible; Eq. 5 prefers straight ahead

    heading, _, speed, mode = feas.fallback(Fun(), 0.0, None, "optimize")
    assert mode == "optimize+evade" and speed is None
    order = feas.escape_order(np.array([heading, 0.0]), f, 0.2)
    assert order[0, 1] > order[1, 1] and order[0, 1] > order[2, 1]  # later than straight on, later than stopping
    assert abs(math.sin(heading)) > 0.7  # a swerve to the side


# generated crowds where avoa had an at-fault collision before issue 12's tracking (generation seed, scene)
ONCE_AT_FAULT = [(7, 5), (1, 19), (11, 11)]


@pytest.mark.parametrize("gen_seed,scene", ONCE_AT_FAULT)
def test_generated_crowds_once_hit_at_fault_are_crossed(gen_seed, scene):
    ep = simulate(load_scenario(generate("crowd", scene + 1, gen_seed)[scene]), make_planner("avoa"), 0,
                  record_infos=False)
    assert not any(c.avoidable for c in ep.collisions), ep.events
    assert ep.outcome == "reached", ep.events

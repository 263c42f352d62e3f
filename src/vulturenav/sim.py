"""The simulation loop: sense, plan, move, until the target is reached or something ends the episode."""

from __future__ import annotations

import time

import numpy as np

from vulturenav.core import Episode
from vulturenav.planners.base import Planner
from vulturenav import scenario as sc
from vulturenav.world import World


def simulate(
    scenario: "sc.Scenario | str | dict",
    planner: Planner,
    seed: int = 0,
    *,
    max_steps: int | None = None,
    record_infos: bool = True,
    world: World | None = None,
) -> Episode:
    """Run one episode of ``planner`` in ``scenario`` with ``seed`` and return its record."""
    if not isinstance(planner, Planner):
        raise TypeError(f"planner: expected a Planner (e.g. make_planner('avoa')), got {type(planner).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: must be an integer >= 0 (got {seed!r})")
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer))
                                  or max_steps < 1):
        raise ValueError(f"max_steps: must be an integer >= 1 or None (got {max_steps!r})")
    if max_steps is not None and max_steps > sc.MAX_STEPS:  # the scenario files' own limit
        raise ValueError(f"max_steps: must be at most {sc.MAX_STEPS:,} (got {max_steps!r})")
    if not isinstance(scenario, sc.Scenario):  # a name, a path or a dict (a dict was an AttributeError)
        scenario = sc.load_scenario(scenario)
    if world is not None and not (isinstance(world, World) and world.scenario == scenario and world.seed == seed
                                  and world.step_count == 0):  # an episode of another map was labelled this one
        raise ValueError("world: must be a fresh World(scenario, seed) of this scenario and seed, or None")
    world = world if world is not None else World(scenario, seed)
    limit = world.max_steps if max_steps is None else int(max_steps)
    too_many = sc.mover_steps_problem(scenario, limit)  # a file is checked at its own max_steps on load
    if too_many:
        raise sc.ScenarioError(scenario.name, "max_steps", too_many)
    planner.reset(world.task(), rng=world.planner_rng)

    times = [world.t]
    poses = [(world.position[0], world.position[1], world.heading)]
    targets = [world.target_position.copy()]
    movers = [world.moving_positions()]
    shapes = world.shapes()
    clearance = [world.clearance(shapes)]
    commands, planner_ms, infos, events, collisions = [], [], [], [], []
    outcome = "timeout"
    wall0 = time.perf_counter()
    if np.hypot(*(world.position - world.target_position)) <= world.tolerance:
        outcome = "reached"
    while outcome == "timeout" and world.step_count < limit:
        obs = world.observe(shapes)
        t0 = time.perf_counter()
        cmd = planner.plan(obs)
        planner_ms.append((time.perf_counter() - t0) * 1e3)
        if cmd.give_up:
            outcome = "gave_up"
            events.append(f"step {world.step_count}: planner gave up")
            planner_ms.pop()
            break
        event = world.advance(cmd)
        shapes = world.shapes()
        commands.append((world.heading, world.speed if cmd.speed is None else float(cmd.speed)))
        infos.append(cmd.info if record_infos else None)
        times.append(world.t)
        poses.append((world.position[0], world.position[1], world.heading))
        targets.append(world.target_position.copy())
        movers.append(world.moving_positions())  # at the event's instant if the step ended early
        clearance.append(world.clearance(shapes))
        if event is not None:
            outcome = event.kind
            what = f" with the {event.detail}" if event.detail else ""
            events.append(f"step {world.step_count}: {event.kind}{what}")
            if event.collision is not None:
                collisions.append(event.collision)
    if outcome == "timeout" and np.hypot(*(world.position - world.target_position)) <= world.tolerance:
        outcome = "reached"  # ended within tolerance, its closest approach still ahead
    wall = time.perf_counter() - wall0
    return Episode(
        scenario=scenario.name, planner=getattr(planner, "name", type(planner).__name__), seed=int(seed),
        outcome=outcome, dt=world.dt,
        times=np.array(times, dtype=float),
        poses=np.array(poses, dtype=float),
        targets=np.array(targets, dtype=float),
        commands=np.array(commands, dtype=float).reshape(-1, 2),
        obstacles=np.array(movers, dtype=float).reshape(len(poses), -1, 2),
        obstacle_radii=world.movers.radius.copy(),
        clearance=np.array(clearance, dtype=float),
        planner_ms=np.array(planner_ms, dtype=float),
        wall_time_s=wall,
        events=tuple(events),
        collisions=tuple(collisions),
        infos=tuple(infos),
    )

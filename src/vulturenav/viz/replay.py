"""Replay a recorded episode in a fresh World to recover what the Episode does not store: the scans.

The world's random draws do not depend on the planner, so feeding the recorded commands back into
``World(scenario, seed)`` reproduces the run exactly, lidar noise included (the sensor generator is
drawn once per step in the same order as in :func:`vulturenav.sim.simulate`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import numpy as np

from vulturenav import scenario as sc
from vulturenav.core import Command, Episode, Observation
from vulturenav.world import World


@dataclass(frozen=True)
class Frame:
    """Everything drawn at one instant ``i`` of an episode (pose i, and the decision taken there)."""

    index: int
    t: float
    pose: np.ndarray  # (3,) x, y, heading
    path: np.ndarray  # (i+1, 2) positions so far
    target: np.ndarray  # (2,)
    target_trail: np.ndarray  # (m, 2) recent target positions
    obstacles: np.ndarray  # (k, 2) moving obstacle centres
    obstacle_trails: np.ndarray  # (k, m, 2) their recent centres
    hits: np.ndarray  # (h, 2) lidar hit points of the scan taken at this pose
    candidates: np.ndarray | None  # (c,) world headings the optimizer evaluated at this step
    costs: np.ndarray | None  # (c,) their costs
    chosen: float | None  # the heading commanded at this step (None at the last instant)
    mode: str  # the planner's mode at this step ('straight', 'optimize', 'escape', ...) or ''


def load(scenario) -> sc.Scenario:
    """A Scenario from a name, path or Scenario."""
    return scenario if isinstance(scenario, sc.Scenario) else sc.load_scenario(scenario)


def check_episode(episode: Episode, scenario: sc.Scenario) -> None:
    """ValueError unless ``episode`` can have been run in ``scenario`` (its name, start and time step):
    replayed in another scenario, the recorded commands would draw a wrong picture silently."""
    if not isinstance(episode, Episode):
        raise TypeError(f"episode: expected an Episode (from simulate), got {type(episode).__name__}")
    start = tuple(round(float(v), 3) for v in episode.trajectory[0])
    if episode.scenario != scenario.name:
        raise ValueError(f"the episode was run in scenario {episode.scenario!r} (start {start}), not in "
                         f"{scenario.name!r}")
    if episode.dt != scenario.world.dt:  # the same name, another file: say which field differs
        raise ValueError(f"the episode was run with world.dt {episode.dt} s; scenario {scenario.name!r} has "
                         f"{scenario.world.dt} s")
    if not np.allclose(episode.trajectory[0], scenario.robot.start):
        raise ValueError(f"the episode starts at {start}; scenario {scenario.name!r} has robot.start "
                         f"{tuple(scenario.robot.start)}")


def replay_observations(episode: Episode, scenario) -> Iterator[Observation]:
    """The observation the planner saw at each instant 0..n (the last one is taken after the end)."""
    scenario = load(scenario)
    check_episode(episode, scenario)
    world = World(scenario, episode.seed)
    for i in range(episode.steps + 1):
        yield world.observe()
        if i < episode.steps:
            heading, speed = episode.commands[i]
            world.advance(Command(heading=float(heading), speed=float(speed)))


def frames(episode: Episode, scenario, stride: int = 1, trail: int = 20) -> Iterator[Frame]:
    """The frames of ``episode`` every ``stride`` instants (the last instant always included)."""
    stride = max(1, int(stride))
    n = episode.steps
    keep = set(range(0, n + 1, stride)) | {n}
    for i, obs in enumerate(replay_observations(episode, scenario)):
        if i not in keep:
            continue
        yield make_frame(episode, i, obs, trail)


def make_frame(episode: Episode, i: int, obs: Observation | None, trail: int = 20) -> Frame:
    """The frame at instant ``i``; ``obs`` (the scan there) may be None when no scan is wanted."""
    lo = max(0, i - trail)
    info = episode.infos[i] if i < len(episode.infos) else None
    cands = costs = None
    chosen = float(episode.commands[i, 0]) if i < episode.steps else None
    mode = ""
    if info:
        mode = str(info.get("mode", ""))
        if "heading" in info:
            chosen = float(info["heading"])  # the planner's choice (before any turn-rate limit)
        if "candidates" in info:
            cands = np.asarray(info["candidates"], dtype=float)
            costs = np.asarray(info["costs"], dtype=float)
    return Frame(
        index=i, t=float(episode.times[i]), pose=episode.poses[i], path=episode.trajectory[: i + 1],
        target=episode.targets[i], target_trail=episode.targets[lo: i + 1],
        obstacles=episode.obstacles[i], obstacle_trails=episode.obstacles[lo: i + 1].transpose(1, 0, 2),
        hits=obs.points if obs is not None else np.zeros((0, 2)),
        candidates=cands, costs=costs, chosen=chosen, mode=mode,
    )

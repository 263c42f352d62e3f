"""Small scene families for the peer-planner tests (a stand-in until the scene generator exists).

``clutter()``: random small cylinders (r 0.075 m) between start and target, robot r 0.2 m at
0.5 m/s, dt 0.1 s, lidar 5 m / 720 beams; the cylinders are drawn from the episode's seed
(``simulate(clutter(), planner, seed=k)`` is the k-th scene of the family). ``crowd()``: the same
with moving discs.
``with_beams(name, n)``: a built-in scenario with its lidar set to ``n`` beams.
"""

from __future__ import annotations

from vulturenav.scenario import Scenario, load_scenario


def clutter(count: int = 60, speed: float = 0.0, beams: int = 720, max_steps: int = 300) -> Scenario:
    """A 10 m x 6 m room with ``count`` random cylinders (r 0.075 m) in its middle, moving at up to ``speed``."""
    kind = "crowd" if speed > 0 else "clutter"
    return load_scenario({
        "name": f"test-{kind}-{count}",
        "description": "peer-planner test scene",
        "world": {"bounds": [0, 0, 10, 6], "dt": 0.1, "max_steps": max_steps},
        "robot": {"start": [0.6, 3.0], "heading": 0.0, "radius": 0.2, "speed": 0.5},
        "sensor": {"range": 5.0, "fov_deg": 360, "beams": beams},
        "target": {"position": [9.4, 3.0], "tolerance": 0.2},
        "obstacles": [{"type": "random_circles", "count": count, "radius": [0.075, 0.075],
                       "region": [2.0, 0.3, 8.0, 5.7], "speed": [0.0, speed]}],
    })


def crowd(count: int = 12, speed: float = 0.4, beams: int = 720, max_steps: int = 300) -> Scenario:
    """A room crossed by ``count`` discs (r 0.075 m) moving at up to ``speed`` m/s."""
    return clutter(count=count, speed=speed, beams=beams, max_steps=max_steps)


def with_beams(name: str, beams: int, max_steps: int | None = None) -> Scenario:
    """The built-in scenario ``name`` with an ``beams``-beam lidar (and, optionally, fewer steps)."""
    data = load_scenario(name).model_dump(mode="json")
    data["sensor"]["beams"] = beams
    if max_steps is not None:
        data["world"]["max_steps"] = max_steps
    return load_scenario(data)

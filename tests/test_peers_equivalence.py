"""DWA and TangentBug make the same decisions as before their speed-up (issue 14).

tests/data/peer_episodes.json holds episodes (poses and commands) recorded with the planners as
they were before the compiled kernels (commit f6bfb56); every episode must come out the same
again, to 1e-9 (the kernels may sum in another order). One entry, clutter-0/tangentbug, was
re-recorded on 2026-12-15 when TangentBug's narrow-passage rule and 45-degree loop test changed
that episode's decisions (docs/baselines.md); every other episode is still the f6bfb56 one, and
the new rule changes none of them. Regenerate the file only on purpose:
``PYTHONPATH=src:tests python tests/test_peers_equivalence.py --record``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from peer_scenes import clutter, crowd, with_beams
from vulturenav.planners import make_planner
from vulturenav.sim import simulate

FIXTURE = Path(__file__).parent / "data" / "peer_episodes.json"
PLANNERS = ("dwa", "tangentbug")


def scenes() -> dict:
    """The recorded (scene, seed) pairs by key: clutter, crowds, built-ins at 720 beams (and one at 360)."""
    return {
        "clutter-0": (clutter(40), 0),
        "clutter-1": (clutter(40), 1),
        "crowd-2": (crowd(), 2),
        "crowd-3": (crowd(), 3),
        "map3-720": (with_beams("paper-map3", 720, max_steps=200), 0),
        "map5-720": (with_beams("paper-map5", 720, max_steps=250), 0),
        "dynamic-720": (with_beams("paper-dynamic-obstacles", 720), 0),
        "map4-360": (with_beams("paper-map4", 360, max_steps=200), 0),
    }


def episode(scene, planner: str, seed: int = 0) -> dict:
    """The decisions of one episode: outcome, poses, commands (heading, speed)."""
    ep = simulate(scene, make_planner(planner), seed=seed, record_infos=False)
    return {"outcome": ep.outcome, "poses": ep.poses.tolist(), "commands": ep.commands.tolist()}


def record() -> None:
    """Write the fixture from the current code."""
    out = {f"{key}/{p}": episode(sc, p, seed) for key, (sc, seed) in scenes().items() for p in PLANNERS}
    FIXTURE.write_text(json.dumps(out, separators=(",", ":")) + "\n")


@pytest.fixture(scope="module")
def recorded():
    return json.loads(FIXTURE.read_text())


@pytest.fixture(scope="module")
def scene_map():
    return scenes()


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("key", list(scenes()))
def test_same_episode_as_before_the_speed_up(recorded, scene_map, key, planner):
    want = recorded[f"{key}/{planner}"]
    scene, seed = scene_map[key]
    got = episode(scene, planner, seed)
    assert got["outcome"] == want["outcome"]
    assert len(got["commands"]) == len(want["commands"])
    np.testing.assert_allclose(got["commands"], want["commands"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got["poses"], want["poses"], rtol=0, atol=1e-9)



@pytest.mark.parametrize("seed", range(3))
def test_nearest_within_matches_a_kd_tree(seed):
    from scipy.spatial import cKDTree

    from vulturenav.planners._scan import kernels

    rng = np.random.default_rng(seed)
    pts = rng.uniform(-3, 3, (int(rng.integers(1, 400)), 2))
    samples = np.concatenate((rng.uniform(-4, 4, (500, 2)), rng.uniform(-40, 40, (50, 2))))  # some far off the grid
    bound = float(rng.uniform(0.2, 1.0))
    got = kernels().nearest_within(pts[:, 0].copy(), pts[:, 1].copy(), samples[:, 0].copy(), samples[:, 1].copy(), bound)
    want, _ = cKDTree(pts).query(samples, k=1, distance_upper_bound=bound)
    finite = np.isfinite(want)
    np.testing.assert_array_equal(np.isfinite(got), finite)
    np.testing.assert_array_equal(got[finite], want[finite])


if __name__ == "__main__" and "--record" in sys.argv:
    record()

"""TangentBug in passages narrower than twice its following distance, and out of a comb's pockets.

Before the narrow-passage rule (docs/baselines.md, `tangentbug`) it gave up in these scenes: in
1 m maze cells it jittered between the two walls of its first corridor until its loop test closed,
and in the comb its loop test matched the U-turn at a pocket's bottom on the way out.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from oracles import static_shapes, step_is_contact_free

from vulturenav.generate import generate
from vulturenav.planners import make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import stress


def _contact_free(ep, scene) -> bool:
    """Every step keeps the robot's disc clear of the static obstacles (shapely, tests/oracles.py)."""
    shapes, t = static_shapes(scene), ep.trajectory
    return all(step_is_contact_free(t[k], t[k + 1], scene.robot.radius, shapes) for k in range(len(t) - 1))


@pytest.mark.parametrize("gen_seed", [305, 316])
def test_reaches_through_corridors_of_one_metre_cells(gen_seed):
    data = generate("maze", 1, gen_seed, {"cell_sizes": [1.0], "width": 5.0, "height": 4.0})[0]
    scene = load_scenario(data)
    ep = simulate(scene, make_planner("tangentbug"), seed=0, record_infos=False)
    assert ep.outcome == "reached"  # gave up after 90 / 66 steps before
    assert _contact_free(ep, scene)


def test_does_not_give_up_on_the_way_out_of_a_comb_pocket():
    scene = load_scenario(stress.shape_scene("trap-comb", 300, 1))
    ep = simulate(scene, make_planner("tangentbug"), seed=0, record_infos=False)
    assert ep.outcome == "reached"  # gave up at step 228 before
    assert _contact_free(ep, scene)


def test_tangentbug_gives_up_in_a_ring_corridor_round_an_enclosed_target():
    """A 0.9 m ring corridor round a walled-in target, 180-deg lidar: motion to goal went round and round (the
    heuristic stays within its tolerance, each follow left at once) until the timeout; now it sees that it came
    round, follows without leaving for no gain, and gives up (review12)."""
    def box(x0, y0, x1, y1):
        c = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        return [{"type": "wall", "from": list(c[k]), "to": list(c[(k + 1) % 4])} for k in range(4)]

    scene = load_scenario({
        "name": "ring-corridor", "world": {"bounds": [0, 0, 30, 30], "dt": 0.5, "max_steps": 300},
        "robot": {"start": [17.45, 15], "radius": 0.2}, "target": {"position": [20, 15]},
        "sensor": {"fov_deg": 180, "beams": 90},
        "obstacles": box(18, 13, 22, 17) + box(16.9, 11.9, 23.1, 18.1),
    })
    ep = simulate(scene, make_planner("tangentbug"), seed=0)
    assert ep.outcome == "gave_up"
    assert any(i and i.get("reason") == "motion to goal came round" for i in ep.infos)
    assert _contact_free(ep, scene)


def test_the_reason_for_giving_up_while_following_names_its_cause():
    """A robot that never left the spot, the step limit and a closed loop each give up with their own reason (the
    first was labelled "loop closed" too)."""
    planner = make_planner("tangentbug", {"max_follow_steps": 50})
    planner.follow_steps = 20
    planner.follow_path = [(3.0, 1.0, 0.5)] * 12
    assert planner.why_stop() == "no way to move"
    planner.follow_path = [(3.0 + 0.1 * k, 1.0, 0.0) for k in range(30)] + [(3.0, 1.0, 0.0)]
    assert planner.why_stop() == "loop closed"
    a = np.linspace(0, 4 * np.pi, 80)  # twice round a 0.3 m pillar: every point within loop_radius, a loop all the same
    planner.follow_path = [(3.0 + 0.3 * np.cos(t), 1.0 + 0.3 * np.sin(t), t + np.pi / 2) for t in a]
    assert planner.why_stop() == "loop closed"
    planner.follow_path = [(3.0 + 0.01 * (k % 2), 1.0, 0.0) for k in range(40)]  # jiggling on the spot
    assert planner.why_stop() == "no way to move"
    planner.follow_steps = 51
    assert planner.why_stop() == "follow step limit"

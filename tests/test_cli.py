"""The command line: listings, a run with its outputs, and users' errors as one line with status 2."""

import json
import math
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from vulturenav.cli import app

runner = CliRunner()


def run(*args):
    """Invoke the CLI in-process."""
    return runner.invoke(app, list(args))


def test_help_lists_the_commands():
    res = run("--help")
    assert res.exit_code == 0
    for cmd in ("scenarios", "planners", "run"):
        assert cmd in res.output


def test_scenarios_lists_every_builtin():
    res = run("scenarios")
    assert res.exit_code == 0
    for name in ("paper-map1", "paper-map2", "paper-map3", "paper-map4", "paper-map5",
                 "paper-dynamic-obstacles", "paper-dynamic-target"):
        assert name in res.output


def test_planners_lists_straight():
    res = run("planners")
    assert res.exit_code == 0 and "straight" in res.output


def test_run_map1_straight_writes_json_and_plot(tmp_path):
    out, fig = tmp_path / "m1.json", tmp_path / "m1.png"
    res = run("run", "paper-map1", "--planner", "straight", "--json", str(out), "--plot", str(fig))
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["outcome"] == "reached" and data["success"] is True
    assert data["path_length"] == pytest.approx(math.hypot(400, 150), rel=1e-6)
    for key in ("scenario", "planner", "seed", "steps", "sim_time", "min_clearance", "mean_clearance",
                "total_turning", "planner_ms_mean", "planner_ms_p95", "wall_time_s", "trajectory"):
        assert key in data
    assert fig.stat().st_size > 10_000 and fig.read_bytes()[:4] == b"\x89PNG"


BAD_RUNS = [
    (["run", "no-such-map", "--planner", "straight"], "no-such-map"),
    (["run", "paper-map2", "--planner", "no-such-planner"], "unknown planner"),
    (["run", "paper-map2", "--planner", "straight", "--set", "speed=3"], "unknown option 'speed'"),
    (["run", "paper-map2", "--planner", "straight", "--set", "novalue"], "KEY=VALUE"),
    (["run", "paper-map2", "--planner", "straight", "--config", "/no/such/config.yaml"], "no such file"),
]


@pytest.mark.parametrize("args, needle", BAD_RUNS)
def test_users_errors_are_one_line_and_exit_2(args, needle):
    res = run(*args)
    assert res.exit_code == 2
    assert needle in res.output
    assert "Traceback" not in res.output


def test_bad_scenario_file_through_the_real_command(tmp_path):
    bad = tmp_path / "trap.yaml"
    bad.write_text("name: t\nworld: {bounds: [0, 0, 10, 10]}\nrobot: {start: [1, 1], radius: -1}\ntarget: {position: [5, 5]}\n")
    proc = subprocess.run([sys.executable, "-m", "vulturenav", "run", str(bad), "--planner", "straight"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "robot.radius" in lines[0] and "trap.yaml" in lines[0]
    assert "Traceback" not in proc.stderr


def test_config_file_sets_the_planner(tmp_path):
    cfg = tmp_path / "p.yaml"
    cfg.write_text("planner: straight\n")
    res = run("run", "paper-map1", "--config", str(cfg))
    assert res.exit_code == 0 and "straight" in res.output
    cfg.write_text("planner: straight\nbogus: 1\n")
    res = run("run", "paper-map1", "--config", str(cfg))
    assert res.exit_code == 2 and "bogus" in res.output

"""The command line: listings, a run with its outputs, and users' errors as one line with status 2."""

import json
import math
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from vulturenav.cli import app
from vulturenav.planners import Planner, PlannerOptionError, register
from vulturenav.planners.straight import StraightPlanner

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


# ------------------------------------------------------------------ hostile input (issue 13, the command line)
def assert_one_line_error(res, *needles) -> str:
    """Exit status 2, one line on the terminal naming the problem, no traceback, nothing run; the line."""
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), res.output
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert res.exception is None or isinstance(res.exception, SystemExit)
    return lines[0]


@pytest.mark.parametrize("args, needles", [
    (["--seed", "-1"], ["--seed", "greater than or equal to 0"]),
    (["--seed", "abc"], ["--seed", "integer"]),
    (["--max-steps", "0"], ["--max-steps", "greater than or equal to 1"]),
    (["--max-steps", "-5"], ["--max-steps", "greater than or equal to 1"]),
    (["--max-steps", "1000000001"], ["--max-steps", "less than or equal to"]),
    (["--planner", ""], ["unknown planner ''", "known: ", "straight"]),
    (["--planner", "straight", "--bogus"], ["--bogus"]),
    (["--set", "alpha2=.inf"], ["alpha2", "finite"]),
    (["--planner", "dwa", "--set", "v_samples=.nan"], ["v_samples"]),
])
def test_bad_command_line_values_are_one_line(args, needles):
    assert_one_line_error(run("run", "paper-map1", *args), *needles)


def test_a_missing_argument_and_an_unknown_command_are_one_line():
    assert_one_line_error(run("run"), "Missing argument")
    assert_one_line_error(run("no-such-command"), "no-such-command")


class _ResetRejects(Planner):
    """Rejects its options only at reset, when it sees the task (as a planner may)."""

    def reset(self, task, rng=None):
        raise PlannerOptionError(f"planner '{self.name}': option 'reach': larger than the world")


class _RunsOutOfMemory(StraightPlanner):
    """Asks for more memory than there is on its first step."""

    def plan(self, observation):
        raise MemoryError


register("test-reset-rejects")(_ResetRejects)
register("test-out-of-memory")(_RunsOutOfMemory)


def test_an_option_rejected_at_reset_is_a_users_error():
    assert_one_line_error(run("run", "paper-map1", "--planner", "test-reset-rejects"), "option 'reach'")


def test_an_unknown_optimizer_is_one_line():
    res = run("run", "paper-map1", "--set", "optimizer=bogus", "--max-steps", "1")
    assert_one_line_error(res, "optimizer", "bogus")


def test_running_out_of_memory_is_one_line():
    assert_one_line_error(run("run", "paper-map1", "--planner", "test-out-of-memory"), "out of memory")


def test_dwa_yaw_samples_are_bounded():
    res = run("run", "paper-map1", "--planner", "dwa", "--set", "w_samples=100000000")
    assert_one_line_error(res, "w_samples", "less than or equal to 1000")


@pytest.mark.parametrize("option", ["pop_size", "iterations"])
def test_optimizer_budget_is_bounded(option):
    assert_one_line_error(run("run", "paper-map1", "--set", f"{option}=1000000000"), option, "1000")


OUTPUTS = ["--json", "--plot", "--html", "--animate"]
SUFFIX = {"--json": ".json", "--plot": ".png", "--html": ".html", "--animate": ".gif"}


@pytest.mark.parametrize("option", OUTPUTS)
def test_outputs_into_a_missing_folder_or_onto_a_folder_fail_before_the_run(tmp_path, monkeypatch, option):
    import vulturenav.sim

    def no_run(*args, **kwargs):
        raise AssertionError("the episode ran before its outputs were checked")

    monkeypatch.setattr(vulturenav.sim, "simulate", no_run)
    missing = tmp_path / "no-such-folder" / f"out{SUFFIX[option]}"
    assert_one_line_error(run("run", "paper-map1", "-p", "straight", option, str(missing)), option, "does not exist")
    folder = tmp_path / f"a-folder{SUFFIX[option]}"
    folder.mkdir()
    assert_one_line_error(run("run", "paper-map1", "-p", "straight", option, str(folder)), option, "is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == [folder.name]


def test_a_figure_of_an_unsupported_format_fails_before_the_run(tmp_path):
    res = run("run", "paper-map1", "-p", "straight", "--plot", str(tmp_path / "out.xyz"), "--json", str(tmp_path / "o.json"))
    assert_one_line_error(res, "--plot", ".xyz", ".png")
    assert list(tmp_path.iterdir()) == []


def test_inspect_checks_its_figure_before_inspecting(tmp_path):
    assert_one_line_error(run("inspect", "paper-map1", "--out", str(tmp_path / "nope" / "a.png")), "--out", "does not exist")
    assert_one_line_error(run("inspect", "paper-map1", "--out", str(tmp_path)), "--out", "is a folder")
    assert_one_line_error(run("inspect", "paper-map1", "--out", str(tmp_path / "a.txt")), "--out", ".txt")


@pytest.mark.parametrize("content, needle", [
    (b"alpha2: 5\nname: \xff\xfe\n", "not UTF-8"),
    (b"a: " + b"[" * 1000 + b"]" * 1000 + b"\n", "nested"),
    (b"alpha2: " + b"1" * 5000 + b"\n", "digits"),
])
def test_unreadable_config_files_are_one_line(tmp_path, content, needle):
    cfg = tmp_path / "p.yaml"
    cfg.write_bytes(content)
    assert_one_line_error(run("run", "paper-map1", "--config", str(cfg)), "p.yaml", needle)


def test_a_config_that_is_a_folder_is_one_line(tmp_path):
    assert_one_line_error(run("run", "paper-map1", "--config", str(tmp_path)), "is a folder")


def test_an_empty_planner_name_in_a_config_is_not_avoa(tmp_path):
    cfg = tmp_path / "p.yaml"
    cfg.write_text("planner: ''\n")
    assert_one_line_error(run("run", "paper-map1", "--config", str(cfg)), "unknown planner ''")


def test_deeply_nested_set_value_is_one_line():
    assert_one_line_error(run("run", "paper-map1", "--set", "x=" + "[" * 1000 + "]" * 1000), "--set x", "nested")


def test_the_real_entry_point_reports_a_bad_option_in_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "vulturenav", "run", "paper-map1", "--seed", "-1",
                           "--json", str(tmp_path / "x.json")], capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "--seed" in lines[0], proc.stderr
    assert not (tmp_path / "x.json").exists()


@pytest.mark.parametrize("args, needles", [
    (["bench", "--seeds", "0"], ["--seeds", "greater than or equal to 1"]),
    (["bench", "--workers", "0"], ["--workers", "greater than or equal to 1"]),
    (["bench", "--max-steps", "0"], ["--max-steps"]),
    (["reproduce", "--seeds", "-1"], ["--seeds"]),
])
def test_bad_sweep_sizes_are_one_line(args, needles):
    assert_one_line_error(run(*args), *needles)


def test_sweep_outputs_are_checked_before_anything_runs(tmp_path):
    a_file = tmp_path / "a-file"
    a_file.write_text("")
    assert_one_line_error(run("bench", "--db", str(tmp_path)), "--db", "is a folder")
    assert_one_line_error(run("bench", "--db", str(a_file / "r.sqlite")), "--db", "not a folder")
    assert_one_line_error(run("reproduce", "--out", str(a_file)), "--out", "not a folder")
    assert_one_line_error(run("report", str(tmp_path / "r.sqlite"), "--out", str(a_file / "sub")), "--out", "not a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


def test_run_takes_an_occupancy_grid_map_with_start_and_goal(tmp_path):
    rows = ["." * 40] * 20
    rows[10] = "." * 18 + "@" * 4 + "." * 18  # a block between start and goal
    (tmp_path / "room.map").write_text("type octile\nheight 20\nwidth 40\nmap\n" + "\n".join(rows) + "\n")
    res = run("run", str(tmp_path / "room.map"), "--start", "1,5", "--goal", "3,5", "--planner", "straight",
              "--max-steps", "50")
    assert res.exit_code == 0, res.output
    assert "reached" in res.output


@pytest.mark.parametrize("args, needle", [
    (["--start", "1,5"], "--start and --goal go together"),
    (["--start", "1;5", "--goal", "3,5"], "--start '1;5'"),
    (["--start", "inf,5", "--goal", "3,5"], "--start 'inf,5'"),
])
def test_bad_start_or_goal_of_a_map_is_one_line(tmp_path, args, needle):
    (tmp_path / "room.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    assert_one_line_error(run("run", str(tmp_path / "room.map"), *args), needle)


@pytest.mark.parametrize("args", [
    ["run", "a" * 5000],
    ["run", "paper-map1", "--json", "/tmp/" + "b" * 300 + ".json"],
    ["run", "paper-map1", "--config", "/tmp/" + "c" * 300 + ".yaml"],
    ["report", "/tmp/" + "d" * 300],
    ["bench", "--db", "/tmp/" + "e" * 300 + ".sqlite"],
])
def test_a_file_name_too_long_for_the_system_is_one_line(args):
    res = run(*args)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and len(res.output.strip().splitlines()) == 1, res.output


def test_an_output_under_proc_is_refused_before_running(tmp_path):
    assert_one_line_error(run("run", "paper-map1", "--json", "/proc/x.json"), "--json", "cannot write")


@pytest.mark.parametrize("args, needle", [
    (["--animate", "a.gif", "--fps", "0.001"], "--fps must be from 0.1 to 100"),
    (["--animate", "a.gif", "--stride", "100000000000"], "--stride must be an integer from 1"),
])
def test_animation_timing_is_bounded(tmp_path, args, needle):
    args = [str(tmp_path / a) if a.endswith(".gif") else a for a in args]
    assert_one_line_error(run("run", "paper-map1", "--max-steps", "3", *args), needle)


@pytest.mark.parametrize("args", [["bench", "--seeds", "1000000000"], ["bench", "-j", "100000"],
                                  ["reproduce", "--seeds", "1000000000"]])
def test_sweep_sizes_are_bounded(args):
    res = run(*args)
    assert res.exit_code == 2 and len(res.output.strip().splitlines()) == 1, res.output


@pytest.mark.parametrize("value, needle", [
    ("{pop_size: 5}", "'pop_size' is set by the planner"),
    ("{variant: bogus}", "variant must be"),
    ("{alpha: .nan}", "alpha and beta must be"),
    ("{bogus: 1}", "unknown option(s) bogus"),
])
def test_bad_optimizer_options_are_one_line_before_the_episode(value, needle):
    res = run("run", "paper-map3", "--max-steps", "20", "--set", f"optimizer_options={value}")
    assert_one_line_error(res, "optimizer_options", needle)

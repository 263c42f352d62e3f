"""A hostile user: named pipes, devices and odd paths, bad values on every command, the Python API.

Each test is a reproduction of something that once hung, printed a traceback or said too little; the
answer must be one line naming the file, option or field, and (through the CLI) exit status 2.
"""

import os
import sys

import pytest
from typer.testing import CliRunner

from vulturenav import safe_yaml
from vulturenav.cli import app

runner = CliRunner()
needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes on this system")


def run(*args):
    """Invoke the CLI in-process."""
    return runner.invoke(app, [str(a) for a in args])


def one_line_error(res, *needles) -> str:
    """Exit status 2, one line starting 'error:' holding every needle, no traceback; the line."""
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), res.output
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert res.exception is None or isinstance(res.exception, SystemExit)
    return lines[0]


@pytest.fixture
def fifo(tmp_path):
    """A named pipe that no one writes to (opening it for reading the usual way blocks forever)."""
    def make(name):
        path = tmp_path / name
        os.mkfifo(path)
        return path
    return make


# ---------------------------------------------------------------------------------------- files that are not files
@needs_fifo
@pytest.mark.parametrize("name", ["scene.yaml", "scene.json"])
def test_a_named_pipe_as_a_scenario_is_refused_unread(fifo, name):
    from vulturenav.scenario import ScenarioError, load_scenario

    path = fifo(name)
    with pytest.raises(ScenarioError, match=r": is a named pipe \(FIFO\), not a regular file"):
        load_scenario(str(path))
    one_line_error(run("run", path), str(path), "named pipe")


@needs_fifo
def test_a_named_pipe_as_a_config_suite_or_map_is_refused_unread(fifo, tmp_path):
    one_line_error(run("run", "paper-map1", "--config", fifo("opts.yaml")), "opts.yaml", "named pipe")
    one_line_error(run("bench", "--suite", fifo("suite.yaml"), "--db", tmp_path / "r.sqlite"),
                   "suite.yaml", "named pipe")
    one_line_error(run("run", fifo("grid.map"), "--start", "1,1", "--goal", "2,2"), "grid.map", "named pipe")
    one_line_error(run("run", fifo("grid.yaml"), "--start", "1,1", "--goal", "2,2"), "grid.yaml", "named pipe")


@needs_fifo
def test_a_scenario_naming_a_named_pipe_as_its_grid_is_refused(fifo):
    from vulturenav.scenario import ScenarioError, scenario_from_dict

    grid = fifo("g.map")
    data = {"name": "g", "world": {"bounds": [0, 0, 10, 10]}, "robot": {"start": [1, 1]},
            "target": {"position": [8, 8]}, "obstacles": [{"type": "occupancy_grid", "file": str(grid)}]}
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.file: .*named pipe"):
        scenario_from_dict(data)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_a_device_is_refused_without_reading_it():
    with pytest.raises(safe_yaml.UnreadableFile, match="^is a device, not a regular file"):
        safe_yaml.read_text("/dev/zero", 10)
    one_line_error(run("run", "paper-map1", "--config", "/dev/zero"), "/dev/zero", "device")


def test_read_text_bounds_the_read_and_names_the_problem(tmp_path):
    path = tmp_path / "f.txt"
    path.write_bytes(b"x" * 11)
    with pytest.raises(safe_yaml.UnreadableFile, match="larger than the limit of 10 bytes"):
        safe_yaml.read_text(path, 10)
    assert safe_yaml.read_text(path, 11) == "x" * 11
    path.write_bytes(b"ok \xff")
    with pytest.raises(safe_yaml.UnreadableFile, match=r"not UTF-8 text \(byte 3\)"):
        safe_yaml.read_text(path, 100)
    with pytest.raises(safe_yaml.UnreadableFile, match="is a folder"):
        safe_yaml.read_text(tmp_path, 100)
    with pytest.raises(safe_yaml.UnreadableFile, match="file not found"):
        safe_yaml.read_text(tmp_path / "nowhere", 100)
    loop = tmp_path / "loop.yaml"
    loop.symlink_to(loop)
    with pytest.raises(safe_yaml.UnreadableFile, match="cannot read the file"):
        safe_yaml.read_text(loop, 100)

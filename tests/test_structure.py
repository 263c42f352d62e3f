"""The package's shape: one angle wrap, imports that go one way, a planner's name given once."""

import math
import subprocess
import sys

import numpy as np
import pytest

from vulturenav.angles import wrap_angle
from vulturenav.planners import Planner, register


def test_wrap_angle_of_a_number_is_a_float_in_range():
    for a in (0.0, math.pi, -math.pi, 3 * math.pi, -7.5, 1e6, 2):
        w = wrap_angle(a)
        assert type(w) is float and -math.pi <= w < math.pi
        assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9) and math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)


def test_wrap_angle_of_an_array_agrees_with_the_number_and_works_in_place():
    a = np.random.default_rng(0).uniform(-50, 50, 1000)
    w = wrap_angle(a)
    assert w.shape == a.shape and np.all((w >= -np.pi) & (w < np.pi))
    assert np.array_equal(w, [wrap_angle(float(x)) for x in a])  # bit for bit: same episodes either way
    b = a.copy()
    assert wrap_angle(b, out=b) is b and np.array_equal(b, w)


def test_the_old_names_of_the_wrap_still_work():
    from vulturenav.planners._scan import wrap
    from vulturenav.world import wrap_angle as world_wrap

    assert wrap is wrap_angle and world_wrap is wrap_angle


def test_library_packages_do_not_import_the_command_line_nor_metrics_the_records():
    code = ("import sys, vulturenav.metrics; assert 'vulturenav.core' not in sys.modules, 'metrics imports core'; "
            "import vulturenav.bench.runner, vulturenav.bench.report, vulturenav.viz.inspect, vulturenav.viz.html; "
            "assert not [m for m in sys.modules if m.startswith('vulturenav.cli')], 'a library package imports the CLI'")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def test_register_gives_a_planner_class_its_name_once():
    @register("test-named-once")
    class Named(Planner):
        """A planner whose name is given only by the decorator."""

    assert Named.name == "test-named-once" and Named().name == "test-named-once"
    with pytest.raises(ValueError, match="registered as 'test-other-name'"):
        @register("test-other-name")
        class Mismatch(Planner):
            """Declares a name that is not the one it is registered under."""

            name = "test-mismatch"

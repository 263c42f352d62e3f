"""Session set-up: the planner's numba kernels compiled (or loaded from numba's cache) once, first.

A fresh clone compiles them on first use and says so on stderr; doing it here keeps that one-time
notice out of the tests that read a command's output line by line.
"""

import pytest


@pytest.fixture(scope="session", autouse=True)
def compiled_planner_kernels():
    """Compile or load the planner's kernels before the first test."""
    from vulturenav.planners.metaheuristic.planner import warm_up

    warm_up()

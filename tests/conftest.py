"""Session set-up: the planner's numba kernels compiled (or loaded from numba's cache) once, first.

A fresh clone compiles them on first use and says so on stderr; doing it here keeps that one-time
notice out of the tests that read a command's output line by line. Also the hypothesis profiles.
"""

import pytest
from hypothesis import settings

# The suite draws the same examples on every run, so a green CI run is reproducible; to search
# for new counterexamples run `pytest --hypothesis-profile=explore` (new random examples each run).
settings.register_profile("default", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("default")


@pytest.fixture(scope="session", autouse=True)
def compiled_planner_kernels():
    """Compile or load the planner's kernels before the first test."""
    from vulturenav.planners.metaheuristic.planner import warm_up

    warm_up()

"""Fuzzing the scenario loader and `vulturenav run` with the seeded mutator of tests/fuzzing.py.

Every mutant must load to a Scenario or raise a one-line ScenarioError (never another exception),
and through the CLI exit 0, or 2 with one line. benchmarks/fuzz.py runs the same mutator over
10,000 files and also counts hangs and peak memory.
"""

import fuzzing
import pytest

N_MUTANTS = 200  # about 20-40 s on 2 busy cores
N_CLI = 25


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    """Each mutant's file and what loading it gave: (path, loaded, problem or None)."""
    from vulturenav.scenario import ScenarioError, load_scenario

    folder = tmp_path_factory.mktemp("mutants")
    out = []
    for name, text in fuzzing.mutants(N_MUTANTS, seed=13):
        path = folder / name
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        problem = fuzzing.check_load(path)
        loaded = False
        if problem is None:
            try:
                load_scenario(str(path))
                loaded = True
            except ScenarioError:
                pass
        out.append((path, loaded, problem))
    return out


def test_the_mutator_is_seeded_and_varied():
    a, b = list(fuzzing.mutants(40, seed=5)), list(fuzzing.mutants(40, seed=5))
    assert a == b
    kinds = {name.split("-")[1] for name, _ in a}
    assert kinds == {"byte", "token", "structure", "splice"}


def test_every_mutant_loads_or_is_one_line(outcomes):
    bad = {path.name: why for path, _, why in outcomes if why}
    assert not bad, f"{len(bad)} of {len(outcomes)} mutants: " + "\n\n".join(f"{n}:\n{w}" for n, w in list(bad.items())[:3])
    assert sum(loaded for _, loaded, _ in outcomes) >= 5  # the mutator also makes files that load


def test_a_sample_through_the_cli_exits_0_or_2_with_one_line(outcomes):
    typer_testing = pytest.importorskip("typer.testing")

    loaded = [p for p, ok, why in outcomes if ok][: N_CLI // 2]
    refused = [p for p, ok, why in outcomes if not ok and why is None]
    sample = loaded + refused[:: max(1, len(refused) // (N_CLI - len(loaded)))][: N_CLI - len(loaded)]
    runner = typer_testing.CliRunner()
    bad = {p.name: why for p in sample if (why := fuzzing.check_cli(runner, p))}
    assert not bad, "\n\n".join(f"{n}:\n{w}" for n, w in list(bad.items())[:3])

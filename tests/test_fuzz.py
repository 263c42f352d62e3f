"""Fuzzing the scenario loader and `vulturenav run` with the seeded mutator of tests/fuzzing.py.

Every mutant must load to a Scenario or raise a one-line ScenarioError (never another exception),
and through the CLI exit 0, or 2 with one line. benchmarks/fuzz.py runs the same mutator over
10,000 files and also counts hangs and peak memory.
"""

import pytest

import fuzzing

N_MUTANTS = 250  # about 30 s on 2 busy cores
N_CLI = 25


@pytest.fixture(scope="module")
def mutant_files(tmp_path_factory):
    """The mutants written to files, in order."""
    folder = tmp_path_factory.mktemp("mutants")
    paths = []
    for name, text in fuzzing.mutants(N_MUTANTS, seed=13):
        path = folder / name
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        paths.append(path)
    return paths


def test_the_mutator_is_seeded_and_varied():
    a, b = list(fuzzing.mutants(40, seed=5)), list(fuzzing.mutants(40, seed=5))
    assert a == b
    kinds = {name.split("-")[1] for name, _ in a}
    assert kinds == {"byte", "token", "structure", "splice"}


def test_every_mutant_loads_or_is_one_line(mutant_files):
    problems = {p.name: fuzzing.check_load(p) for p in mutant_files}
    bad = {name: why for name, why in problems.items() if why}
    assert not bad, f"{len(bad)} of {len(problems)} mutants: " + "\n\n".join(f"{n}:\n{w}" for n, w in list(bad.items())[:3])


def test_a_sample_through_the_cli_exits_0_or_2_with_one_line(mutant_files):
    typer_testing = pytest.importorskip("typer.testing")
    from vulturenav.scenario import ScenarioError, load_scenario

    loaded, refused = [], []
    for p in mutant_files:
        try:
            load_scenario(str(p))
            loaded.append(p)
        except ScenarioError:
            refused.append(p)
    sample = loaded[: N_CLI // 2] + refused[:: max(1, len(refused) // (N_CLI - len(loaded[: N_CLI // 2])))]
    runner = typer_testing.CliRunner()
    bad = {p.name: why for p in sample[:N_CLI] if (why := fuzzing.check_cli(runner, p))}
    assert loaded and refused
    assert not bad, "\n\n".join(f"{n}:\n{w}" for n, w in list(bad.items())[:3])

"""benchmarks/variants.py's command line: hostile --add, --variants and --gen-seeds values are one line naming
the field and exit status 2, before anything is generated or run (never a traceback)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import variants


@pytest.mark.parametrize(("argv", "field"), [
    (["--add", "x"], "--add"),  # no '=FAMILY'
    (["--add", "=clutter:density=1"], "--add"),  # no name
    (["--add", "x=nofamily:"], "--add"),
    (["--add", "x=clutter:density=["], "--add"),  # not YAML
    (["--add", "x=clutter:bogus=1"], "--add"),
    (["--add", "x=clutter:density=-5"], "--add"),
    (["--add", "x=clutter:=1"], "--add"),  # no key
    (["--variants", "nosuch"], "--variants"),
    (["--gen-seeds", "a"], "--gen-seeds"),
    (["--gen-seeds", "7"], "--gen-seeds"),
    (["--gen-seeds", "-1"], "--gen-seeds"),
    (["--scenes", "0"], "--scenes"),
    (["--seeds", "-2"], "--seeds"),
    (["--workers", "0"], "--workers"),
    (["--planners", "avoa,nosuch"], "--planners"),
])
def test_hostile_arguments_are_one_line_and_exit_2(argv, field, capsys):
    """Each is refused with 'error: FIELD ...' on one line and exit status 2."""
    with pytest.raises(SystemExit) as exc:
        variants.main(["--variants", ""] + argv if argv[0] != "--variants" else argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {field}") and "\n" not in err and "Traceback" not in err, err


def test_add_reads_values_as_yaml():
    """A valid --add: the name, the family and the parameters read as YAML."""
    assert variants.parse_add("v=clutter:density=1.0;gap=1.2") == ("v", ("clutter", {"density": 1.0, "gap": 1.2}))

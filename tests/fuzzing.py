"""A seeded mutator of scenario files, shared by tests/test_fuzz.py and benchmarks/fuzz.py.

``mutants(n, seed)`` yields ``n`` (file name, text) pairs made from the built-in scenarios and the
bad fixtures in tests/data/bad: byte, token and structure mutations, type swaps, huge numbers,
NaN/inf, deep nesting, aliases, long values and many copies. ``check_load(path)`` and
``check_cli(runner, path)`` say what went wrong, or None when the outcome is acceptable: a Scenario
or a one-line ScenarioError, and through the CLI exit status 0, or 2 with one line on stderr.
"""

from __future__ import annotations

import json
import random
import re
import traceback
from pathlib import Path

import yaml

from vulturenav import safe_yaml

ROOT = Path(__file__).resolve().parents[1]
SEED_FILES = sorted((ROOT / "src" / "vulturenav" / "scenarios").glob("*.yaml")) + sorted(
    (ROOT / "tests" / "data" / "bad").glob("*.yaml")
)

KEYS = [
    "name", "description", "world", "bounds", "dt", "max_steps", "robot", "start", "heading", "radius",
    "speed", "max_turn_rate", "sensor", "range", "fov_deg", "beams", "noise_std", "target", "position",
    "tolerance", "motion", "obstacles", "type", "center", "points", "from", "to", "thickness", "count",
    "region", "velocity", "bounce", "loop", "angular_speed", "phase", "turn_std", "<<",
]
TYPES = ["circle", "polygon", "wall", "random_circles", "static", "linear", "waypoints", "random_walk", "bogus"]
NUMBERS = [
    "0", "-0", "1", "-1", "2", "0.5", "-0.5", "1e-308", "5e-324", "1e308", "-1e308", "1e309", ".nan", ".inf",
    "-.inf", "NaN", "Infinity", "9" * 30, "9" * 5000, "0x" + "f" * 4000, "0b1", "0o17", "1_000", "1:30",
    "10000000", "1000000000", "2147483648", "-2147483649", "3.14159", "1e6", "1e5", "100000",
]
SCALARS = [
    "null", "~", "true", "false", "yes", "''", "'x'", "[]", "{}", "[1]", "[1, 2]", "[1, 2, 3]", "[[1, 2]]",
    "{a: 1}", "!!binary '@@'", "!!timestamp 2021-13-45", "2021-13-45", "!!float abc", "!!int abc",
    "!!python/object:os.system {}", "!!set {a, b}", "*undefined", "&a 1", "'\\u2028'", '"\\x00"', "|\n  x",
]
PUNCT = list("[]{}:,-&*!|>'\"#%@`?\n \t\\") + ["\r", "\x00", "\ufeff", "\u2028", "é"]


def alias_bomb(levels: int = 9, width: int = 9) -> str:
    """The 'billion laughs' YAML: each anchor lists ``width`` aliases of the previous one."""
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + f"\nname: *a{levels - 1}\n"


def deep(depth: int, kind: str = "list") -> str:
    """A value nested ``depth`` levels deep (flow style, so the text stays small)."""
    if kind == "map":
        return "{a: " * depth + "1" + "}" * depth
    return "[" * depth + "]" * depth


def _text_payloads(rng: random.Random) -> list[str]:
    """Values that attack the loader rather than the schema."""
    return [
        alias_bomb(), deep(rng.choice([65, 200, 1000, 5000])), deep(rng.choice([65, 1000]), "map"),
        "9" * rng.choice([4301, 5000, 20000]), "? [a, b]\n: c", "? {a: 1}\n: c", "&r [1, *r]",
        "x" * rng.choice([201, 10_001, 100_000]), "'" + "y" * 300 + "'", "'" + "z" * 1_100_000 + "'",
    ]


# ---------------------------------------------------------------------------------------- mutations of text
def _byte_mutation(rng: random.Random, text: str) -> str:
    """Flip, insert, delete, duplicate or truncate characters."""
    chars = list(text)
    for _ in range(rng.randint(1, 8)):
        op = rng.randrange(5)
        i = rng.randrange(len(chars) + 1)
        if op == 0 and chars and i < len(chars):
            chars[i] = chr(rng.randrange(1, 0x2FF)) if rng.random() < 0.3 else rng.choice(PUNCT)
        elif op == 1:
            chars.insert(i, rng.choice(PUNCT))
        elif op == 2 and chars and i < len(chars):
            del chars[i : i + rng.randint(1, 12)]
        elif op == 3 and chars:
            j = min(len(chars), i + rng.randint(1, 40))
            chars[i:i] = chars[i:j] * rng.randint(1, 3)
        elif op == 4:
            chars = chars[: max(1, i)]
    return "".join(chars)


_TOKEN = re.compile(r"-?\d+(?:\.\d+)?(?:e-?\d+)?|[A-Za-z_]+|[\[\]{}:,\-]")


def _token_mutation(rng: random.Random, text: str) -> str:
    """Replace, delete or duplicate tokens (numbers, words, punctuation) with hostile ones."""
    tokens = list(_TOKEN.finditer(text))
    if not tokens:
        return _byte_mutation(rng, text)
    out = text
    for m in sorted(rng.sample(tokens, min(len(tokens), rng.randint(1, 4))), key=lambda m: -m.start()):
        tok = m.group()
        if tok[0].isdigit() or tok[0] == "-" and len(tok) > 1:
            new = rng.choice(NUMBERS + SCALARS[:6])
        elif tok[0].isalpha() or tok[0] == "_":
            new = rng.choice(KEYS + TYPES + SCALARS + NUMBERS[:3])
        else:
            new = rng.choice(PUNCT[:12] + [""])
        out = out[: m.start()] + new + out[m.end():]
    return out


# ---------------------------------------------------------------------------------------- mutations of data
def _nodes(data, path=()):
    """Every (path, value) in a tree of dicts and lists."""
    yield path, data
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _nodes(v, path + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _nodes(v, path + (i,))


def _set(data, path, value):
    """``data`` with the node at ``path`` replaced (the root when path is empty)."""
    if not path:
        return value
    node = data
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return data


def _hostile_value(rng: random.Random, old):
    """A type swap, a boundary number or a big value in place of ``old``."""
    choice = rng.randrange(12)
    if choice == 0:
        return rng.choice([None, True, False, "", "abc", [], {}, [1], {"a": 1}, [[1, 2]]])
    if choice == 1:
        return rng.choice([0, -1, 1, 0.0, -0.0, 1e-300, 1e300, -1e300, 2**63, 2**64 + 1, 10**30, -(10**20)])
    if choice == 2:
        return rng.choice([float("nan"), float("inf"), float("-inf")])
    if choice == 3:  # many items
        item = old[0] if isinstance(old, list) and old else rng.choice([[1.0, 2.0], 1.0, {"type": "circle"}])
        return [item] * rng.choice([3, 1000, 10_001, 20_000, 200_000])
    if choice == 4:
        return rng.choice([10**7, 10**9, 10**12, 10_001, 1_000_001, 2**31])
    if choice == 5 and isinstance(old, (int, float)) and not isinstance(old, bool):
        return old * rng.choice([-1, 1e6, 1e-6, 1e12, 1e100]) + rng.choice([0, 1e-9])
    if choice == 6 and isinstance(old, list):
        return old[: rng.randrange(len(old) + 1)] + old[: rng.randrange(3)]
    if choice == 7:
        return rng.choice(TYPES)
    if choice == 8 and isinstance(old, dict):
        old = dict(old)
        if old and rng.random() < 0.5:
            old.pop(rng.choice(list(old)))
        else:
            old[rng.choice(KEYS + ["bogus"])] = _hostile_value(rng, None)
        return old
    if choice == 9:
        return "x" * rng.choice([201, 10_001, 1000])
    if choice == 10 and isinstance(old, (int, float)) and not isinstance(old, bool):
        return [old, old]
    return rng.choice([[0, 0, 0], [1e9, 1e9], [-1e9, 1e9, 1e9, -1e9], [0.5, 0.6], [[0, 0], [1, 1], [1, 0], [0, 1]]])


def _random_circles_entry(rng: random.Random, data) -> dict:
    """A random_circles entry around the start, often one that cannot fit."""
    try:
        x, y = data["robot"]["start"]
        x, y = float(x), float(y)
    except Exception:  # noqa: BLE001 - the seed may already be broken
        x, y = 0.0, 0.0
    half = rng.choice([0.5, 1.0, 2.0, 5.0, 20.0])
    lo = rng.choice([0.01, 0.5, 2.0])
    return {
        "type": "random_circles", "count": rng.choice([0, 1, 5, 10_000, 10_001, 10**7]),
        "radius": [lo, lo + rng.choice([0.0, 0.1, 3.0])], "region": [x - half, y - half, x + half, y + half],
        "speed": rng.choice([[0, 0], [0, 1], [1, 0]]),
    }


def _big_polygon(rng: random.Random, data) -> dict:
    """A polygon of many vertices: a circle or a self-crossing star."""
    import math

    n = rng.choice([50, 2000, 10_000, 10_001, 20_000])
    k = rng.choice([1, 1, 7])
    cx, cy, r = 1000.0, 1000.0, 5.0
    pts = [[round(cx + r * math.cos(2 * math.pi * k * i / n), 9), round(cy + r * math.sin(2 * math.pi * k * i / n), 9)]
           for i in range(n)]
    return {"type": "polygon", "points": pts}


def _structure_mutation(rng: random.Random, data) -> object:
    """Change the parsed data of a seed: a node replaced, an obstacle added or copied many times."""
    op = rng.randrange(10)
    if isinstance(data, dict) and op == 0:
        data.setdefault("obstacles", [])
        if isinstance(data["obstacles"], list):
            data["obstacles"].append(_random_circles_entry(rng, data))
            return data
    if isinstance(data, dict) and op == 1 and isinstance(data.get("obstacles"), list):
        data["obstacles"].append(_big_polygon(rng, data))
        return data
    if isinstance(data, dict) and op == 2 and isinstance(data.get("obstacles"), list) and data["obstacles"]:
        data["obstacles"] = data["obstacles"] * rng.choice([10, 3000, 20_000])
        return data
    leaves = [(p, v) for p, v in _nodes(data) if isinstance(v, (int, float)) and not isinstance(v, bool)]
    if op in (3, 4) and leaves:  # a plausible change: one number scaled, shifted or negated
        path, old = rng.choice(leaves)
        return _set(data, path, old * rng.choice([-1, 0, 0.5, 2, 10, 1000]) + rng.choice([0, 0.3, -3]))
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        path, old = rng.choice(list(_nodes(data)))
        data = _set(data, path, _hostile_value(rng, old))
    return data


MAX_TEXT = 1_200_000  # a little above the 1 MB file limit, so that the limit itself is tried


def _dump(rng: random.Random, data) -> tuple[str, str] | None:
    """YAML (usually) or JSON text of the data, with its suffix; None when it would exceed MAX_TEXT."""
    text = json.dumps(data)  # NaN and Infinity as JavaScript spells them
    if len(text) > MAX_TEXT:
        return None
    if rng.random() < 0.15:
        return ".json", text
    if len(text) > 50_000:  # big data: JSON is YAML too (and quicker to write than block YAML)
        return ".yaml", text
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    return ".yaml", yaml.dump(data, Dumper=dumper, sort_keys=False, default_flow_style=rng.random() < 0.5)


def _splice(rng: random.Random, text: str) -> str:
    """A loader attack put in place of a value, or appended as a new key."""
    payload = rng.choice(_text_payloads(rng))
    lines = text.splitlines() or [""]
    i = rng.randrange(len(lines))
    if "\n" in payload or payload.startswith("a0:"):
        lines.insert(i if rng.random() < 0.5 else len(lines), payload)
    elif ":" in lines[i]:
        key = lines[i].split(":", 1)[0]
        lines[i] = f"{key}: {payload}"
    else:
        lines.append(f"{rng.choice(KEYS)}: {payload}")
    return "\n".join(lines) + "\n"


def mutants(n: int, seed: int = 0):
    """``n`` mutated scenario files as (file name, text), the same for the same seed."""
    rng = random.Random(seed)
    seeds = [(p.stem, p.read_text(encoding="utf-8")) for p in SEED_FILES]
    builtins = [(stem, text) for stem, text in seeds if stem.startswith("paper-")]
    parsed = {}
    for stem, text in seeds:  # the seeds' data (the library's loader: it refuses the alias bomb among them)
        try:
            parsed[stem] = safe_yaml.load(text)
        except yaml.YAMLError:
            parsed[stem] = None
    for k in range(n):
        stem, text = rng.choice(builtins if rng.random() < 0.5 else seeds)
        kind = rng.choice(["byte", "token", "token", "structure", "structure", "structure", "splice"])
        suffix = ".yaml"
        if kind == "byte":
            text = _byte_mutation(rng, text)
        elif kind == "token":
            text = _token_mutation(rng, text)
        elif kind == "splice":
            text = _splice(rng, text)
        elif parsed[stem] is not None:
            dumped = None
            while dumped is None:
                data = json.loads(json.dumps(parsed[stem]))  # a deep copy
                dumped = _dump(rng, _structure_mutation(rng, data))
            suffix, text = dumped
        else:
            text = _byte_mutation(rng, text)
        yield f"{k:05d}-{kind}-{stem}{suffix}", text


# ---------------------------------------------------------------------------------------- checks
def check_load(path) -> str | None:
    """None when ``load_scenario(path)`` returns a Scenario or raises a one-line ScenarioError, else what happened."""
    from vulturenav.scenario import Scenario, ScenarioError, load_scenario

    try:
        result = load_scenario(str(path))
    except ScenarioError as exc:
        text = str(exc)
        return None if "\n" not in text and "\r" not in text and text.startswith(str(path)) else f"not one line: {text!r}"
    except BaseException:  # noqa: BLE001 - what we look for
        return traceback.format_exc(limit=-6)
    return None if isinstance(result, Scenario) else f"returned {type(result).__name__}"


def check_cli(runner, path, max_steps: int = 5) -> str | None:
    """None when ``vulturenav run PATH --max-steps N`` exits 0, or 2 with exactly one line on stderr."""
    from vulturenav.cli import app

    result = runner.invoke(app, ["run", str(path), "--max-steps", str(max_steps)])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        return "".join(traceback.format_exception(result.exception, limit=-6))
    if result.exit_code == 0:
        return None
    lines = result.stderr.strip("\n").split("\n")
    if result.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error: "):
        return None
    return f"exit status {result.exit_code}, stderr {result.stderr[:500]!r}"

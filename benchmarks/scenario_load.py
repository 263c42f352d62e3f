"""Loading large scenario files: 10,000 walls as block YAML, flow YAML and JSON, and 10,000 walls around the start.

Prints the median wall time of ``load_scenario`` for each file, and beside it the YAML parse alone by
the plain-document path (``safe_yaml.load``) and by the full composer (``safe_yaml._load_full``, what
every YAML file went through before). CPU time too, since the machine is usually shared.

Usage: python benchmarks/scenario_load.py [--repeat 5]   (PYTHONPATH=<an older checkout>/src for "before")
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_hostile import _walls_around  # noqa: E402

from vulturenav import safe_yaml  # noqa: E402
from vulturenav.scenario import load_scenario  # noqa: E402


def scattered_walls(n: int = 10_000) -> dict:
    """n short walls scattered over a 100 m square, away from the start and the target."""
    walls = []
    for i in range(n):
        x, y = 5 + (i * 7919 % 9000) / 100, 5 + (i * 104729 % 9000) / 100
        walls.append({"type": "wall", "from": [round(x, 2), round(y, 2)], "to": [round(x + 1.1, 2), round(y, 2)]})
    return {"name": "walls", "world": {"bounds": [0, 0, 100, 100]}, "robot": {"start": [1, 1]},
            "target": {"position": [99, 99]}, "obstacles": walls}


def ring() -> dict:
    """10,000 walls whose bounding boxes all hold the start: every one needs the exact distance test."""
    return {"name": "ring", "world": {"bounds": [0, 0, 100, 100]}, "robot": {"start": [50, 50]},
            "target": {"position": [50, 50.2], "tolerance": 0.1},
            "obstacles": [{**w, "from": [round(v, 3) for v in w["from"]], "to": [round(v, 3) for v in w["to"]]}
                          for w in _walls_around((50, 50), 10_000)]}


def _median(f, repeat: int) -> tuple[float, float]:
    """Median wall and CPU seconds of ``f()``."""
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        f()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    load_scenario("paper-map1")  # imports
    folder = Path(tempfile.mkdtemp(prefix="vulturenav-load-"))
    files = {}
    data = scattered_walls()
    files["10k walls, block YAML"] = ("walls.yaml", yaml.safe_dump(data, sort_keys=False))
    files["10k walls, flow YAML"] = ("walls-flow.yaml", yaml.safe_dump(data, sort_keys=False, default_flow_style=True,
                                                                        width=math.inf))
    files["10k walls, JSON"] = ("walls.json", json.dumps(data))
    files["10k walls around the start, JSON"] = ("ring.json", json.dumps(ring()))
    print(f"{'file':36} {'bytes':>9} {'load (wall/cpu s)':>19} {'YAML plain':>11} {'YAML full':>10}")
    for label, (name, text) in files.items():
        path = folder / name
        path.write_text(text)
        wall, cpu = _median(lambda: load_scenario(str(path)), args.repeat)
        plain = full = ""
        if name.endswith(".yaml"):
            plain = f"{_median(lambda: safe_yaml.load(text), args.repeat)[0]:.3f}"
            full_path = getattr(safe_yaml, "_load_full", safe_yaml.load)  # before the plain path: load itself
            full = f"{_median(lambda: full_path(text), args.repeat)[0]:.3f}"
        print(f"{label:36} {len(text.encode()):>9,} {wall:>9.3f} / {cpu:<7.3f} {plain:>11} {full:>10}")


if __name__ == "__main__":
    main()

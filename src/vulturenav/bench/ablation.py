"""The ablation of ``vulturenav reproduce``: the seed paper's method, then one of our layers at a time, then ours.

Rows (planner labels of the suite ``ablation``):

* ``avoa-paper``: the method as published (Sec. 4, Fig. 5, Table 1), every layer off;
* ``paper+<layer>``: the same with one layer (memory, feasibility, tracking, intercept, escape) on;
* ``paper+layers``: the same with every layer ``avoa`` has on (memory, feasibility, tracking, escape,
  ``straight_when="clear_reach"``; intercept off as in ``avoa``), still Table 1's preset: ``avoa``
  with ``preset="paper"``;
* ``avoa-no-escape``: the full planner with the escape layer off;
* ``avoa``: the full planner (every layer on but ``intercept``, the default preset).

``avoa-paper`` -> ``paper+layers`` is the effect of the layers, ``paper+layers`` -> ``avoa`` the
effect of the search preset alone. Fewer seeds than the paper suite (``ABLATION_SEEDS``) keep
``vulturenav reproduce`` fast; the statements of :func:`claims` are computed from the table's numbers.
"""

from __future__ import annotations

from vulturenav.bench.report import fmt
from vulturenav.bench.suite import PAPER_SCENARIOS, Suite, make_suite
from vulturenav.planners.metaheuristic import LAYERS

ABLATION_SEEDS = 4
LAYER_OPTIONS = {layer: {layer: "map" if layer == "escape" else True} for layer in LAYERS}  # each layer on
ROWS = (("avoa-paper", "avoa-paper", {}),
        *((f"paper+{layer}", "avoa-paper", opts) for layer, opts in LAYER_OPTIONS.items()),
        ("paper+layers", "avoa", {"preset": "paper"}),
        ("avoa-no-escape", "avoa", {"escape": "none"}),
        ("avoa", "avoa", {}))
LABELS = tuple(label for label, _, _ in ROWS)
SINGLE_LAYERS = tuple(f"paper+{layer}" for layer in LAYER_OPTIONS)
STATIC_MAPS = PAPER_SCENARIOS[:5]


def ablation_suite(seeds: int | list[int] = ABLATION_SEEDS) -> Suite:
    """The suite ``ablation``: the seven built-in scenarios × the rows above."""
    planners = [{"name": name, "label": label, "options": options} for label, name, options in ROWS]
    return make_suite("ablation", PAPER_SCENARIOS, planners, seeds)


def ablation_table(by: dict) -> str:
    """One line per row and scenario: reached, collisions, timeouts, path ratio (of the reached episodes)."""
    head = "| planner | " + " | ".join(s.removeprefix("paper-") for s in PAPER_SCENARIOS) + " |"
    lines = [head, "|---|" + "---|" * len(PAPER_SCENARIOS)]
    for label in LABELS:
        cells = []
        for scen in PAPER_SCENARIOS:
            rec = by.get((scen, label))
            if not rec:
                cells.append("–")
                continue
            ratio = "–" if rec["path_ratio_mean"] is None else f"{rec['path_ratio_mean']:.2f}"
            cells.append(f"{fmt(rec['success_rate'], pct=True)} / {fmt(rec['collision_rate'], pct=True)} / "
                         f"{fmt(rec['timeout_rate'], pct=True)} / {ratio}")
        lines.append(f"| `{label}` | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _rate(by: dict, scen: str, label: str, key: str):
    rec = by.get((scen, label))
    return None if not rec else rec[key]


def _holds(by: dict, label: str, scenarios, key: str, want: float) -> list[str] | None:
    """The scenarios where ``label``'s rate ``key`` is not ``want`` (None when a row is missing)."""
    rates = [_rate(by, s, label, key) for s in scenarios]
    if any(r is None for r in rates):
        return None
    return [s.removeprefix("paper-") for s, r in zip(scenarios, rates) if abs(r - want) > 1e-12]


def _claim(by: dict, text: str, scenarios, key: str, want: float) -> str:
    """'holds for the method as published', or which single layers, all layers at Table 1's preset, and the full
    planner make it hold: the layers' effect (``paper+layers``) apart from the preset's (``avoa``)."""
    paper = _holds(by, "avoa-paper", scenarios, key, want)
    if paper is None:
        return f"- {text}: not run."
    if not paper:
        return f"- {text}: **holds for the method as published** (`avoa-paper`)."
    layers = [f"`{label}`" for label in SINGLE_LAYERS if _holds(by, label, scenarios, key, want) == []]
    all_layers = _holds(by, "paper+layers", scenarios, key, want)
    full = _holds(by, "avoa", scenarios, key, want)
    no_escape = _holds(by, "avoa-no-escape", scenarios, key, want)
    out = f"- {text}: **does not hold for the method as published** (fails on {', '.join(paper)}); "
    out += (f"one layer suffices: {', '.join(layers)}; " if layers else "no single layer suffices; ")
    if all_layers is not None:
        out += ("every layer at Table 1's preset (`paper+layers`) makes it hold, so the layers do; " if all_layers == []
                else f"every layer at Table 1's preset (`paper+layers`) still fails on {', '.join(all_layers)}; ")
    out += ("the full planner (`avoa`) makes it hold" if full == [] else
            f"even the full planner fails on {', '.join(full or ['?'])}")
    if full == [] and all_layers:
        out += " (the default preset is what makes the difference)"
    if full == [] and no_escape:
        out += f", but only with the escape layer (without it: fails on {', '.join(no_escape)})"
    return out + "."


def claims(by: dict) -> list[str]:
    """Which of the paper's claims hold for the method as published and which only with our additions."""
    dyn_obs, dyn_target = PAPER_SCENARIOS[5], PAPER_SCENARIOS[6]
    return [
        _claim(by, "AVOA reaches the goal on every static map (Figs. 6–10)", STATIC_MAPS, "success_rate", 1.0),
        _claim(by, "AVOA avoids the static obstacles (no collision on Maps 1–5)", STATIC_MAPS, "collision_rate", 0.0),
        _claim(by, "AVOA \"can solve a local minima problem\" (Maps 3–5, the traps)", STATIC_MAPS[2:], "success_rate",
               1.0),
        _claim(by, "AVOA avoids the two moving obstacles (Fig. 11)", (dyn_obs,), "collision_rate", 0.0),
        _claim(by, "AVOA reaches the target among moving obstacles (Fig. 11)", (dyn_obs,), "success_rate", 1.0),
        _claim(by, "AVOA follows and reaches the moving target (Fig. 12)", (dyn_target,), "success_rate", 1.0),
    ]


def escape_dependence(by: dict) -> list[str]:
    """The static maps the full planner reaches on every seed but not without its escape layer."""
    return [s.removeprefix("paper-") for s in STATIC_MAPS
            if _rate(by, s, "avoa", "success_rate") == 1.0 and (_rate(by, s, "avoa-no-escape", "success_rate") or 0) < 1]

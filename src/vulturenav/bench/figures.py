"""Figures of a result store: bar charts with 95 % CIs, and path overlays per scenario (paper Figs. 6–12).

File names are derived from scenario names by :func:`safe_stem` (a slug, plus a short hash when
the slug differs from the name), so no name can write outside the report folder.
"""

from __future__ import annotations

import hashlib
import math
import re
from pathlib import Path

import numpy as np

from vulturenav.outputs import replacing

OVERLAY_PLANNERS = ("avoa", "apso", "fuzzy-wdo")
BAR_METRICS = (("success_rate", None, "success rate"), ("path_length_mean", "path_length_ci95", "path length"),
               ("path_ratio_mean", "path_ratio_ci95", "path length / shortest path"),
               ("planner_ms_mean", None, "planner ms per step"))


def safe_stem(name: str) -> str:
    """A file-name stem for any text: the name itself when it is a plain slug, else slug + 8 hex of its hash."""
    slug = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.")[:48] or "unnamed"
    return slug if slug == name else f"{slug}-{hashlib.sha256(name.encode()).hexdigest()[:8]}"


def _inside(out: Path, file_name: str) -> Path:
    """``out / file_name``, refusing a result outside ``out`` (a bug guard: names come from safe_stem)."""
    path = out / file_name
    if path.resolve().parent != out.resolve():
        raise ValueError(f"{file_name!r}: would be written outside {out}")
    return path


def _label(text: str) -> str:
    """Text for a matplotlib label: '$' escaped, so a name is never parsed as mathtext."""
    from vulturenav.viz.plot import mpl_text

    return mpl_text(text)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


MAX_BAR_SCENARIOS = 100  # scenarios on a bar chart's axis (the first by name): 1,000 took 40 s and were unreadable


def bar_charts(summary: list[dict], out: Path) -> list[Path]:
    """One grouped bar chart per metric: scenarios (the first MAX_BAR_SCENARIOS by name) on the x axis, one bar
    per planner, CI whiskers."""
    plt = _plt()
    planners = sorted({r["planner"] for r in summary})
    by = {(r["scenario"], r["planner"]): r for r in summary}
    files = []
    width = 0.8 / max(1, len(planners))
    for key, ci_key, label in BAR_METRICS:
        scenarios = sorted({s for (s, _), r in by.items() if r[key] is not None})[:MAX_BAR_SCENARIOS]
        if not scenarios:
            continue
        fig, ax = plt.subplots(figsize=(min(14.0, 3.0 + 1.6 * len(scenarios)), 4.5))
        for j, p in enumerate(planners):
            vals = [by.get((s, p), {}).get(key) for s in scenarios]
            errs = [by.get((s, p), {}).get(ci_key) if ci_key else None for s in scenarios]
            x = np.arange(len(scenarios)) + (j - (len(planners) - 1) / 2) * width
            y = [np.nan if v is None else v for v in vals]
            e = [0 if v is None else v for v in errs]
            ax.bar(x, y, width, yerr=e if ci_key else None, capsize=2, label=_label(p))
        ax.set_xticks(np.arange(len(scenarios)))
        ax.set_xticklabels([_label(s.replace("paper-", "")) for s in scenarios], rotation=20, fontsize=8)
        ax.set_ylabel(label)
        ax.set_title(f"{label} per scenario" + (" (95 % CI)" if ci_key else ""))
        ax.legend(fontsize=7, ncol=min(5, len(planners)))
        fig.tight_layout()
        path = _inside(out, f"bars_{key.replace('_mean', '')}.png")
        with replacing(path) as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
        files.append(path)
    return files


def replay(row: dict, spec: dict):
    """Re-run a stored episode from its scenario spec, planner config and seed (episodes are deterministic)."""
    from vulturenav.planners import make_planner
    from vulturenav.scenario import load_scenario
    from vulturenav.sim import simulate

    options = {k: v for k, v in (row["config"] or {}).items() if k != "planner"}
    scenario = load_scenario(spec)
    # never more steps than the row says the episode ran (the same episode, as episodes are deterministic): a
    # store is a file someone gave us, and 100 scenes at 1,000,000 steps each could keep a report busy for days
    steps = row.get("steps")
    budget = row["max_steps"] if steps is None else max(1, steps)  # Store.rows checked it: an int or None
    if row["max_steps"] is not None:
        budget = min(budget, row["max_steps"])
    return scenario, simulate(scenario, make_planner(row["planner_name"], options), row["seed"],
                              max_steps=budget, record_infos=False)


def overlay_choice(rows: list[dict], scenario: str, planners=OVERLAY_PLANNERS) -> tuple[int | None, list[dict]]:
    """The lowest seed on which every available overlay planner ran in ``scenario``, and those rows."""
    ok = [r for r in rows if r["scenario"] == scenario and r["status"] == "ok"]
    names = [p for p in planners if any(r["planner"] == p for r in ok)]
    if not names:
        names = sorted({r["planner"] for r in ok})[:3]
    seeds = sorted(set.intersection(*[{r["seed"] for r in ok if r["planner"] == p} for p in names])) if names else []
    if not seeds:
        return None, []
    seed = seeds[0]
    return seed, [next(r for r in ok if r["planner"] == p and r["seed"] == seed) for p in names]


MAX_OVERLAYS = 100  # scenarios drawn (each re-runs up to three episodes): a 10,000-scene store took hours


def path_overlays(rows: list[dict], specs: dict, out: Path, planners=OVERLAY_PLANNERS) -> list[Path]:
    """Per scenario (the first MAX_OVERLAYS by name), the paths of avoa, apso and fuzzy-wdo on one seed drawn on
    the map, with the shortest path."""
    from vulturenav.reference import reference_path
    from vulturenav.viz.plot import plot_episodes

    plt = _plt()
    files = []
    for scen_name in sorted({r["scenario"] for r in rows})[:MAX_OVERLAYS]:
        seed, chosen = overlay_choice(rows, scen_name, planners)
        if not chosen or chosen[0]["scenario_hash"] not in specs:
            continue
        spec = specs[chosen[0]["scenario_hash"]]["spec"]
        episodes, scenario = [], None
        for row in chosen:
            try:
                scenario, ep = replay(row, spec)
            except Exception:  # a custom planner not importable here: draw the others
                continue
            episodes.append(ep)
        if not episodes:
            continue
        fig = plot_episodes(episodes, scenario, None, title=_label(f"{scen_name}, seed {seed}"))
        ax = fig.axes[0]
        if scenario.is_static:
            ref = reference_path(scenario, seed)
            if math.isfinite(ref.length):
                ax.plot(ref.points[:, 0], ref.points[:, 1], "--", color="0.35", lw=1.0,
                        label=f"shortest path ({ref.length:.1f})")
                ax.legend(loc="best", fontsize=8)
        path = _inside(out, f"paths_{safe_stem(scen_name)}.png")
        with replacing(path) as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
        files.append(path)
    return files

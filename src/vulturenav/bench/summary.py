"""Summaries of a result store: per scenario × planner statistics, pooled groups, paired Wilcoxon tests.

Path length, path_ratio, sim time and turning are averaged over the episodes that *reached* the
target (the length of a path that ended in a collision says little); rates, clearance, planner
timings and the navigation score over every episode that ran (status ok). Episodes with status
error are counted apart. Group rows pool the scenarios of a group (a tag, a folder, or all) with
confidence intervals over *scenes*: a suite's seeds on one scene are not independent draws of
the group's difficulty, its scenes are.
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np

OUTCOME_RATES = (("success_rate", "reached"), ("collision_rate", "collision"), ("timeout_rate", "timeout"),
                 ("gave_up_rate", "gave_up"))
AT_FAULT = "collisions_at_fault"  # the episode metric that says a collision was the robot's fault (when known)
ALL_GROUP = "all"  # the group of every scenario
BOOTSTRAP = 2000  # resamples of scenes for a group's confidence intervals
Z95 = 1.959963984540054


def navigation_score(success, reference_length, speed, travel_time) -> float | None:
    """BARN challenge score ``success · OT / clip(AT, 2·OT, 8·OT)``, OT = reference / speed (None without OT)."""
    if not reference_length or not speed or reference_length <= 0:
        return None
    if not success:
        return 0.0
    ot = reference_length / speed
    return float(ot / min(max(travel_time, 2 * ot), 8 * ot))


def wilson(successes: float, n: int, z: float = Z95) -> tuple[float | None, float | None]:
    """Wilson score interval of a proportion ``successes / n`` (None, None when n = 0)."""
    if n <= 0:
        return None, None
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def scene_bootstrap(per_scene: list[list[float]], resamples: int = BOOTSTRAP, seed: int = 0):
    """Pooled mean of per-scene value lists and its 95 % percentile CI from resampling scenes.

    No interval (None, None) with fewer than two scenes or when every scene has the same mean:
    the bootstrap would show a width of 0, which is no evidence of precision.
    """
    scenes = [np.asarray(v, dtype=float) for v in per_scene if len(v)]
    if not scenes:
        return None, None, None
    sums = np.array([v.sum() for v in scenes])
    counts = np.array([len(v) for v in scenes], dtype=float)
    mean = float(sums.sum() / counts.sum())
    if len(scenes) < 2 or np.ptp(sums / counts) == 0:  # one scene, or all alike: resampling shows no spread
        return mean, None, None
    pick = np.random.default_rng(seed).integers(0, len(scenes), size=(resamples, len(scenes)))
    stats = sums[pick].sum(axis=1) / counts[pick].sum(axis=1)
    lo, hi = np.percentile(stats, [2.5, 97.5])
    return mean, float(lo), float(hi)


def mean_std_ci(values) -> dict:
    """Mean, sample std and the half-width of the 95 % t confidence interval (std and CI None below 2 values)."""
    from scipy import stats

    x = np.asarray([v for v in values if v is not None], dtype=float)
    if len(x) == 0:
        return {"mean": None, "std": None, "ci95": None, "n": 0}
    std = float(x.std(ddof=1)) if len(x) > 1 else None
    half = float(stats.t.ppf(0.975, len(x) - 1) * std / math.sqrt(len(x))) if len(x) > 1 else None
    return {"mean": float(x.mean()), "std": std, "ci95": half, "n": int(len(x))}


def _mean(values) -> float | None:
    x = [v for v in values if v is not None]
    return float(np.mean(x)) if x else None


def group_rows(rows: list[dict]) -> dict[tuple[str, str], list[dict]]:
    """Rows grouped by (scenario, planner label), in a stable order."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        groups[(r["scenario"], r["planner"])].append(r)
    return dict(sorted(groups.items()))


def summarize(rows: list[dict]) -> list[dict]:
    """One record per scenario × planner with rates, means, spreads and confidence intervals."""
    out = []
    for (scenario, planner), group in group_rows(rows).items():
        ok = [r for r in group if r["status"] == "ok"]
        reached = [r for r in ok if r["outcome"] == "reached"]
        rec = {"scenario": scenario, "planner": planner, "episodes": len(group), "errors": len(group) - len(ok)}
        for key, outcome in OUTCOME_RATES:
            rec[key] = sum(r["outcome"] == outcome for r in ok) / len(ok) if ok else None
        length = mean_std_ci(r["path_length"] for r in reached)
        rec.update(path_length_mean=length["mean"], path_length_std=length["std"], path_length_ci95=length["ci95"])
        ratio = mean_std_ci(r["path_ratio"] for r in reached)
        rec.update(path_ratio_mean=ratio["mean"], path_ratio_ci95=ratio["ci95"])
        rec["reference_length"] = next((r["reference_length"] for r in group if r["reference_length"]), None)
        rec["sim_time_mean"] = _mean(r["sim_time"] for r in reached)
        rec["wall_time_mean"] = _mean(r["wall_time_s"] for r in ok)
        rec["planner_ms_mean"] = _mean(r["planner_ms_mean"] for r in ok)
        rec["planner_ms_p95"] = _mean(r["planner_ms_p95"] for r in ok)
        rec["min_clearance_mean"] = _mean(r["min_clearance"] for r in ok)
        rec["mean_clearance_mean"] = _mean(r["mean_clearance"] for r in ok)
        rec["total_turning_mean"] = _mean(r["total_turning"] for r in reached)
        rec["score_mean"] = _mean(r.get("score") for r in ok)
        rec["first_error"] = next((r["error"] for r in group if r["status"] == "error"), None)
        out.append(rec)
    return out


def _collision_split(ok: list[dict]) -> tuple[int, int, int]:
    """Collisions at the robot's fault, not at its fault, and of unknown fault (no such metric)."""
    hits = [r for r in ok if r["outcome"] == "collision"]
    known = [r for r in hits if r.get(AT_FAULT) is not None]
    fault = sum(bool(r[AT_FAULT]) for r in known)
    return fault, len(known) - fault, len(hits) - len(known)


def group_names(row: dict) -> list[str]:
    """The groups a row belongs to: its recorded groups, and always ``all``."""
    return [ALL_GROUP, *[g for g in (row.get("groups") or []) if g != ALL_GROUP]]


def summarize_groups(rows: list[dict]) -> list[dict]:
    """One record per group × planner, pooled over the group's scenes, with CIs over scenes.

    Rates get a Wilson interval with the scenes as trials (a scene's value is its rate over
    seeds); path ratio, sim time and score a percentile bootstrap resampling scenes (none with
    fewer than two scenes or identical scenes: no interval rather than a false ± 0).
    """
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        for g in group_names(r):
            groups[(g, r["planner"])].append(r)
    out = []
    for (group, planner), members in sorted(groups.items(), key=lambda kv: (kv[0][0] != ALL_GROUP, kv[0])):
        ok = [r for r in members if r["status"] == "ok"]
        scenes: dict[str, list[dict]] = defaultdict(list)
        for r in ok:
            scenes[r["scenario"]].append(r)
        fault, not_fault, unknown = _collision_split(ok)
        rec = {"group": group, "planner": planner, "scenes": len({r["scenario"] for r in members}),
               "episodes": len(members), "errors": len(members) - len(ok),
               "collisions_at_fault": fault, "collisions_not_at_fault": not_fault,
               "collisions_fault_unknown": unknown}
        for key, outcome in OUTCOME_RATES:
            rates = [sum(r["outcome"] == outcome for r in sc) / len(sc) for sc in scenes.values()]
            rec[key] = float(np.mean(rates)) if rates else None
            rec[f"{key}_lo"], rec[f"{key}_hi"] = wilson(sum(rates), len(rates))
        for key, field, subset in (("path_ratio", "path_ratio", "reached"), ("sim_time", "sim_time", "reached"),
                                   ("score", "score", "ok")):
            per = [[r[field] for r in sc if r.get(field) is not None
                    and (subset == "ok" or r["outcome"] == "reached")] for sc in scenes.values()]
            rec[f"{key}_mean"], rec[f"{key}_lo"], rec[f"{key}_hi"] = scene_bootstrap(per)
        out.append(rec)
    return out


def rank_biserial(d: np.ndarray) -> float:
    """Matched-pairs rank-biserial correlation of differences ``d`` (zeros dropped), in [-1, 1]."""
    from scipy.stats import rankdata

    d = d[d != 0]
    if len(d) == 0:
        return 0.0
    ranks = rankdata(np.abs(d))
    return float((ranks[d > 0].sum() - ranks[d < 0].sum()) / ranks.sum())


def paired_tests(rows: list[dict], baseline: str = "avoa", metric: str = "path_length") -> list[dict]:
    """Wilcoxon signed-rank of ``baseline`` against every other planner, per scenario, over common seeds.

    A pair counts when both episodes reached the target on the same seed; the difference is
    other − baseline, so a positive median and effect size mean the baseline's paths are shorter.
    The effect size is the matched-pairs rank-biserial correlation.
    """
    from scipy.stats import wilcoxon

    by = {(r["scenario"], r["planner"], r["seed"]): r for r in rows if r["status"] == "ok"}
    scenarios = sorted({r["scenario"] for r in rows})
    planners = sorted({r["planner"] for r in rows} - {baseline})
    out = []
    for scen in scenarios:
        base = {seed: r for (s, p, seed), r in by.items() if s == scen and p == baseline}
        if not base:
            continue
        for other in planners:
            pairs = [(base[seed][metric], r[metric]) for (s, p, seed), r in by.items()
                     if s == scen and p == other and seed in base
                     and r["outcome"] == "reached" and base[seed]["outcome"] == "reached"]
            rec = {"scenario": scen, "baseline": baseline, "other": other, "metric": metric, "pairs": len(pairs),
                   "median_diff": None, "statistic": None, "p_value": None, "effect_size": None,
                   "baseline_better": None}
            if pairs:
                a, b = np.asarray(pairs, dtype=float).T
                d = b - a
                rec.update(median_diff=float(np.median(d)), effect_size=rank_biserial(d),
                           baseline_better=int((d > 0).sum()))
                if np.any(d != 0):
                    res = wilcoxon(b, a, zero_method="wilcox")
                    rec.update(statistic=float(res.statistic), p_value=float(res.pvalue))
            out.append(rec)
    return out

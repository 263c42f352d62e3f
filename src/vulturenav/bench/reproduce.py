"""``vulturenav reproduce``: run the paper suite and write REPRODUCTION.md beside the seed paper's numbers."""

from __future__ import annotations

import time
from pathlib import Path

from vulturenav.bench import ablation
from vulturenav.bench import paper_data as paper
from vulturenav.bench.report import fmt, length_cell, write_report
from vulturenav.bench.runner import run_suite
from vulturenav.bench.store import Store
from vulturenav.bench.summary import paired_tests, summarize
from vulturenav.bench.suite import paper_suite
from vulturenav.outputs import write_text

DEFAULT_SEEDS = 12  # the paper suite, 840 episodes: 2-6 min on 2 cores (docs/reproduction.md)
MAPS = ("paper-map1", "paper-map2", "paper-map3", "paper-map4", "paper-map5")


def reproduce(out: str | Path = "reproduction", seeds: int | None = None, executor=None, console=None) -> Path:
    """Run (or resume) the paper suite into ``out/results.sqlite``, write the report and REPRODUCTION.md."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    suite = paper_suite(seeds or DEFAULT_SEEDS)
    abl = ablation.ablation_suite(min(ablation.ABLATION_SEEDS, seeds or DEFAULT_SEEDS))
    db = out / "results.sqlite"
    t0 = time.perf_counter()
    results = []
    for s in (suite, abl):
        result = run_suite(s, db, executor, resume=True, same_code=True, progress=console is not None,
                           console=console)
        if result.interrupted:
            raise KeyboardInterrupt
        results.append(result)
    sweep_s = time.perf_counter() - t0
    wanted = {c["cell_id"] for c in suite.cells()}
    wanted_ablation = {c["cell_id"] for c in abl.cells()}
    ran = sum(r.ran for r in results)
    distinct = len(wanted | wanted_ablation)
    concurrent = min(sum(r.shared for r in results), distinct - ran)
    with Store.open(db) as store:
        stored = store.rows()
    rows = [r for r in stored if r["cell_id"] in wanted]
    ablation_rows = [r for r in stored if r["cell_id"] in wanted_ablation]
    write_report(db, out, baseline="avoa", cell_ids=wanted)
    text = reproduction_markdown(rows, seeds=len(suite.seeds), sweep_s=sweep_s, ran=ran,
                                 workers=getattr(executor, "workers", 1), executor=getattr(executor, "name", "serial"),
                                 ablation_rows=ablation_rows, ablation_seeds=len(abl.seeds),
                                 shared=len(wanted & wanted_ablation), concurrent=concurrent)
    path = out / "REPRODUCTION.md"
    write_text(path, text)
    return path


def _stats(summary: list[dict]) -> dict[tuple[str, str], dict]:
    return {(r["scenario"], r["planner"]): r for r in summary}


def _len(rec: dict | None) -> str:
    if not rec:
        return "–"
    return "– (never reached)" if rec["path_length_mean"] is None else length_cell(rec)


def _reached(rec: dict | None) -> str:
    return fmt(rec and rec["success_rate"], pct=True)


def seed_range(n: int) -> str:
    """'seed 0' or 'seeds 0–{n-1}'."""
    return "seed 0" if n == 1 else f"seeds 0–{n - 1}"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def run_sentence(paper_episodes: int, ablation_episodes: int, shared: int, ran: int, concurrent: int,
                 sweep_s: float, executor: str, workers: int) -> str:
    """What this run of ``reproduce`` executed and where the other episodes came from (counted once each)."""
    distinct = paper_episodes + ablation_episodes - shared
    out = (f"suite `ablation`: {_plural(ablation_episodes, 'episode')}, {shared} of them the paper suite's own "
           f"(its `avoa` row), so {_plural(distinct, 'distinct episode')}; ")
    out += f"this run executed {'all' if ran == distinct else ran} of them in {sweep_s:.0f} s ({executor}, {_plural(workers, 'worker')})"
    before = max(0, distinct - ran - concurrent)
    rest = ([f"{before} were already in `results.sqlite`"] if before else []) + (
        [f"{concurrent} were run by a concurrent sweep on the same store"] if concurrent else [])
    return out + ("; " + " and ".join(rest) if rest else "") + "."


def our_enhancement(by: dict, scenario: str, other: str) -> float | None:
    """AVOA's enhancement rate over ``other`` from the mean path lengths of reached episodes (percent)."""
    a, b = by.get((scenario, "avoa")), by.get((scenario, other))
    if not a or not b or a["path_length_mean"] is None or b["path_length_mean"] is None:
        return None
    return paper.enhancement(b["path_length_mean"], a["path_length_mean"])


def table2(by: dict) -> str:
    """Our Table 2 beside the paper's."""
    lines = ["| map | shortest path (m) | algorithm | ours: path length (m), mean ± std | ours: reached "
             "| ours: path ratio | paper: pixel | paper: CM |", "|---|---|---|---|---|---|---|---|"]
    for m in MAPS:
        ref = next((r["reference_length"] for (s, _), r in by.items() if s == m and r["reference_length"]), None)
        for alg in ("fuzzy-wdo", "apso", "avoa"):
            rec = by.get((m, alg))
            px, cm = paper.TABLE2[m].get(alg, (None, None))
            lines.append(f"| {m.removeprefix('paper-')} | {fmt(ref, 2)} | {alg} | {_len(rec)} | {_reached(rec)} "
                         f"| {fmt(rec and rec['path_ratio_mean'])} | {fmt(px, 2)} | {fmt(cm, 4)} |")
    return "\n".join(lines) + "\n"


def table3(by: dict, tests: list[dict]) -> str:
    """Our Table 3 (enhancement rates) beside the paper's Table 3 and what its Table 2 implies."""
    implied_px, implied_cm = paper.implied_table3(0), paper.implied_table3(1)
    p_of = {(t["scenario"], t["other"]): t for t in tests}
    lines = ["| map | paper Table 3 | paper Table 2 implies (pixel / CM) | paper's competitor | ours vs APSO "
             "| ours vs Fuzzy-WDO | Wilcoxon avoa vs apso: pairs, p, r |", "|---|---|---|---|---|---|---|"]
    for m in MAPS:
        t = p_of.get((m, "apso"))
        test = "–" if not t or not t["pairs"] else (
            f"{t['pairs']}, {'–' if t['p_value'] is None else format(t['p_value'], '.3g')}, {fmt(t['effect_size'], 2)}")
        lines.append(
            f"| {m.removeprefix('paper-')} | {paper.TABLE3[m]:.6g} % | {implied_px[m]:.3f} % / {implied_cm[m]:.3f} % "
            f"| {paper.COMPETITOR[m]} | {_pct(our_enhancement(by, m, 'apso'))} "
            f"| {_pct(our_enhancement(by, m, 'fuzzy-wdo'))} | {test} |")
    return "\n".join(lines) + "\n"


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{x:+.2f} %"


def dynamic_table(by: dict) -> str:
    """The dynamic-obstacle and dynamic-target runs beside the paper's time and path length."""
    lines = ["| scenario | planner | reached | ours: sim time s | ours: wall-clock s per episode "
             "| ours: path length | paper: time | paper: path length |", "|---|---|---|---|---|---|---|---|"]
    for scen, ref in paper.DYNAMIC.items():
        for alg in ("avoa", "apso", "fuzzy-wdo"):
            rec = by.get((scen, alg))
            paper_cells = f"{ref['time']} | {ref['path_length']}" if alg == "avoa" else "– | –"
            lines.append(f"| {scen.removeprefix('paper-')} | {alg} | {_reached(rec)} "
                         f"| {fmt(rec and rec['sim_time_mean'], 2)} | {fmt(rec and rec['wall_time_mean'], 3)} "
                         f"| {_len(rec)} | {paper_cells} |")
    return "\n".join(lines) + "\n"


def _map_verdict(by: dict, tests: dict, m: str) -> str:
    """One map: the paper's claim against our mean difference and paired test."""
    other = paper.COMPETITOR[m]
    a, b = by.get((m, "avoa")), by.get((m, other))
    name = m.removeprefix("paper-")
    if not a or not b or a["path_length_mean"] is None or b["path_length_mean"] is None:
        who = "AVOA" if not a or a["path_length_mean"] is None else other
        return f"- **{name}** (vs {other}): cannot compare, {who} never reached the target."
    enh = paper.enhancement(b["path_length_mean"], a["path_length_mean"])
    claim = f"paper: AVOA {paper.implied_table3(0)[m]:.2f} % shorter (Table 2), {paper.TABLE3[m]:.3g} % (Table 3)"
    t = tests.get((m, other))
    if abs(enh) < 0.005 and a["path_ratio_mean"] and a["path_ratio_mean"] < 1.0005:
        return (f"- **{name}** (vs {other}): both drive the shortest path (ratio {a['path_ratio_mean']:.4f}); "
                f"no difference to find ({claim}). **Disagrees** in that the paper reports one.")
    if not t or t["p_value"] is None:
        sig = "no paired test"
    elif t["p_value"] < 0.05:
        sig = f"significant (Wilcoxon p = {t['p_value']:.2g}, r = {t['effect_size']:+.2f}, {t['pairs']} seeds)"
    else:
        sig = f"not significant (Wilcoxon p = {t['p_value']:.2g}, r = {t['effect_size']:+.2f}, {t['pairs']} seeds)"
    significant = bool(t and t["p_value"] is not None and t["p_value"] < 0.05)
    paper_size = paper.implied_table3(0)[m]
    if abs(enh) < 0.01:
        agree = "**Does not reproduce**: no difference"
    elif enh > 0:
        size = "of similar size" if 0.5 < enh / paper_size < 2 else "of another size"
        agree = (f"**Agrees in direction**, {size} ({enh:.2f} % against {paper_size:.2f} %)" if significant
                 else "**Same direction, not significant**")
    else:
        agree = "**Disagrees** (significantly)" if significant else "**Does not reproduce** (opposite sign, not significant)"
    ours = (f"AVOA's and {other}'s mean paths equal within 0.01 %" if abs(enh) < 0.01 else
            f"AVOA's mean path {abs(enh):.2f} % {'shorter' if enh > 0 else 'longer'} than {other}'s")
    return f"- **{name}** (vs {other}): ours {ours}, {sig}; {claim}. {agree}."


def verdict(by: dict, tests: list[dict], by_ablation: dict | None = None) -> list[str]:
    """Plain statements of what agrees with the paper and what does not, computed from our numbers."""
    t = {(x["scenario"], x["other"]): x for x in tests}
    out = [_map_verdict(by, t, m) for m in MAPS]
    vs = [our_enhancement(by, m, "apso") for m in MAPS[1:]]
    vs = [v for v in vs if v is not None]
    if vs:
        out.append(f"- **Average over APSO, maps 2–5**: ours {_pct(sum(vs) / len(vs))} (abstract: "
                   f"{paper.ABSTRACT['vs_apso']} %, Table 3's mean: 0.48 %).")
    rates = {m: by.get((m, "avoa"), {}).get("success_rate") for m in MAPS}
    failed = [m.removeprefix("paper-") for m, r in rates.items() if r is not None and r < 1]
    reach = ("- **Reaching the goal.** The paper shows AVOA reaching the goal on every map: "
             + (f"here AVOA failed on some seeds of {', '.join(failed)} (**disagrees**)." if failed
                else "so does our full planner, on every seed (**agrees**)."))
    needs_escape = ablation.escape_dependence(by_ablation or {})
    if needs_escape:
        rates = [f"{fmt(by_ablation[('paper-' + m, 'avoa-no-escape')]['success_rate'], pct=True)} on {m}"
                 for m in needs_escape]
        rates = rates[0] if len(rates) == 1 else ", ".join(rates[:-1]) + " and " + rates[-1]
        reach += (f" On {', '.join(needs_escape)} that depends on our escape layer: without it (`avoa-no-escape`, "
                  f"ablation below) the planner's success rate is {rates}.")
    out.append(reach)
    fw = [m.removeprefix("paper-") for m in MAPS if (by.get((m, "fuzzy-wdo")) or {}).get("success_rate") == 0]
    if fw:
        out.append(f"- **Fuzzy-WDO** never reaches the target on {', '.join(fw)}; the paper compares it on map 1 "
                   "only, so this neither agrees nor disagrees with it.")
    for scen, ref in paper.DYNAMIC.items():
        rec = by.get((scen, "avoa"))
        if rec and rec["path_length_mean"] is not None:
            rel = 100 * (rec["path_length_mean"] / ref["path_length"] - 1)
            out.append(f"- **{scen.removeprefix('paper-')}**: AVOA reaches the target on "
                       f"{fmt(rec['success_rate'], pct=True)} of the seeds (the paper: it does); path "
                       f"{rec['path_length_mean']:.2f} m against the paper's {ref['path_length']} ({rel:+.0f} %, "
                       "on a reconstructed map, so only the order of magnitude can agree); simulated time "
                       f"{rec['sim_time_mean']:.1f} s, wall-clock {rec['wall_time_mean']:.2f} s per episode, "
                       f"against the paper's {ref['time']} (no unit; see below).")
    return out


PAPER_ISSUES = """\
- **Repeated values in Table 2.** 59.19549375 CM is printed for Map 1 (Fuzzy-WDO), Map 3 (APSO) and Map 4
  (APSO); 33.005484958 CM for Map 2 (AVOA) and Map 4 (AVOA); the pixel value 2237.31 for Map 1 (Fuzzy-WDO)
  and Map 4 (APSO). Copy-paste slips are the likeliest cause, so Map 3's and Map 4's rows cannot be trusted.
- **"Pixel" and "CM" columns.** Wherever an entry is not a repeat, pixel / CM = 37.795 = 96 / 2.54, a screen's
  pixels per centimetre at 96 dpi: the CM column is the pixel length of the figure converted at 96 dpi, not a
  distance in the robot's world. The two entries that break the ratio (Map 3 APSO: 30.15; Map 4 AVOA: 67.45)
  carry repeated CM values; Map 4 APSO keeps the ratio only because both its values repeat Map 1's Fuzzy-WDO.
- **Table 3 does not follow from Table 2.** With the paper's own enhancement rate (L_other − L_AVOA) / L_other,
  Table 2's pixel column gives 1.022, 2.964, 4.517, 0.492 and 0.860 % for Maps 1–5; Table 3 prints 0.365, 0.284,
  0.239, 0.294 and 1.107 %. No simple rescaling maps one onto the other.
- **The abstract follows Table 2, not Table 3.** The abstract's 1.02207 % over Fuzzy-WDO is Map 1's pixel
  enhancement (1.02207 %), and its 2.21 % over APSO is the mean of Maps 2–5's pixel enhancements (2.208 %);
  Table 3's values average 0.48 % over Maps 2–5.
- **The dynamic runs' "time".** 8.3775 and 3.6448 have no unit. A robot covering 30.4 and 38.3 length units
  in 8.4 and 3.6 s would need 3.6 and 10.5 units/s, and the target in Fig. 12 moves; these read like MATLAB
  tic/toc wall-clock seconds of the whole run. We report both our simulated time (at 1 m/s) and our
  wall-clock time per episode, and compare neither with the paper's number as if it were the same quantity.
- **The maps themselves.** The paper gives no obstacle coordinates and its figures are not in the text we have,
  so our maps are reconstructed from the captions' start and goal and the map types the paper names
  (docs/scenarios.md): absolute path lengths cannot match; the comparison is of rankings and ratios.
"""


def ablation_section(ablation_rows: list[dict], seeds: int) -> tuple[str, dict]:
    """The ablation's table and the claims computed from it (and its summary by (scenario, label))."""
    by = _stats(summarize(ablation_rows))
    text = "\n".join([
        "\n## Ablation: the paper's method, then one of our layers at a time, then ours\n",
        f"Suite `ablation` (bench/ablation.py), {seed_range(seeds)} (fewer than above, to keep `reproduce` fast). "
        "`avoa-paper` is the method as published: Sec. 4, Fig. 5 and Table 1 (10 agents × 10 iterations, "
        "θ in [−5, 5]) and nothing else; `paper+<layer>` adds one of our layers (docs/planner.md); "
        "`paper+layers` has every layer `avoa` has, still at Table 1's preset (so `avoa-paper` → `paper+layers` "
        "is the layers' effect, `paper+layers` → `avoa` the preset's); "
        "`avoa-no-escape` is the full planner without its escape; `avoa` the full planner (default preset). "
        "Each cell: reached / collision / timeout (share of the seeds) / path ratio (mean over the reached).\n",
        ablation.ablation_table(by),
        "\n### Which of the paper's claims hold for the method as published\n",
        "\n".join(ablation.claims(by)) + "\n",
    ])
    return text, by


def reproduction_markdown(rows: list[dict], seeds: int, sweep_s: float, ran: int, workers: int, executor: str,
                          ablation_rows: list[dict] | None = None, ablation_seeds: int = 0, shared: int = 0,
                          concurrent: int = 0) -> str:
    """The whole REPRODUCTION.md."""
    summary = summarize(rows)
    by = _stats(summary)
    abl_text, by_ablation = ablation_section(ablation_rows, ablation_seeds) if ablation_rows else ("", {})
    tests = paired_tests(rows, "avoa")
    errors = sorted({r["planner"] for r in rows if r["status"] == "error"})
    parts = [
        "# Reproduction of the seed paper's results\n",
        f"Paper: {paper.CITATION}.\n",
        f"Suite `paper`: {len({r['scenario'] for r in rows})} scenarios × {len({r['planner'] for r in rows})} "
        f"planners × {_plural(seeds, 'seed')} = {len(rows)} episodes, and "
        + run_sentence(len(rows), len(ablation_rows or []), shared, ran, concurrent, sweep_s, executor, workers)
        + " Regenerate with `vulturenav reproduce --seeds N --out DIR`; the full per-planner tables are in "
        "[summary.md](summary.md).\n",
        "Our lengths are in metres of the reconstructed maps (robot speed 1 m/s, radius 0.5 m); *path ratio* is the "
        "path length over the shortest collision-free path in the known map (visibility graph, "
        "`vulturenav.reference`). Means are over the episodes that reached the target.\n",
    ]
    if errors:
        parts.append(f"Planners with episodes recorded as errors: {', '.join(errors)} (see summary.md).\n")
    parts += ["## Table 2: average path length per map and algorithm\n",
              "The rows `avoa` and `apso` here and in Table 3 are our full planner, every layer of docs/planner.md "
              "on, with that optimizer, beside the paper's AVOA and APSO; the method as published is `avoa-paper`, "
              "in the ablation below.\n",
              table2(by),
              "\n## Table 3: AVOA's enhancement rate in path length\n",
              "Enhancement rate = (L_other − L_AVOA) / L_other, the paper's definition; positive means AVOA's "
              "path is shorter. Wilcoxon: signed-rank test over the seeds where both reached the target, "
              "r = matched-pairs rank-biserial correlation (> 0: AVOA shorter).\n",
              table3(by, tests),
              "\n## Dynamic obstacles (Fig. 11) and dynamic target (Fig. 12)\n", dynamic_table(by),
              "\n## What agrees and what does not\n", "\n".join(verdict(by, tests, by_ablation)) + "\n",
              abl_text,
              "\n## The paper's own inconsistencies\n", PAPER_ISSUES,
              "\n## Figures\n",
              "Paths of AVOA, APSO and Fuzzy-WDO on one seed per map (cf. the paper's Figs. 6–12), with the "
              "shortest path dashed:\n"]
    for scen in sorted({r["scenario"] for r in rows}):
        parts.append(f"![{scen}](paths_{scen}.png)\n")
    parts.append("\nSuccess rate and path length per planner (95 % CI):\n\n![success](bars_success_rate.png)\n"
                 "![path length](bars_path_length.png)\n")
    return "\n".join(parts)

"""``vulturenav report``: a result store's summary as Markdown, CSV and JSON, with figures."""

from __future__ import annotations

import csv
import json
import re
import unicodedata
from pathlib import Path

from vulturenav.bench.figures import MAX_BAR_SCENARIOS, MAX_OVERLAYS
from vulturenav.bench.store import Store
from vulturenav.bench.summary import paired_tests, summarize, summarize_groups
from vulturenav.outputs import replacing, write_text


class ReportError(ValueError):
    """Nothing to report (an empty store) or a bad request (a baseline not in it): one line."""


def fmt(x, digits: int = 3, pct: bool = False) -> str:
    """A number for a Markdown cell ('–' for None)."""
    if x is None:
        return "–"
    return f"{100 * x:.0f} %" if pct else f"{x:.{digits}f}"


def md_text(text) -> str:
    """Text for Markdown: '|', '<', '>', '&', brackets and newlines cannot break a table or add markup or links,
    and control or bidi characters (from a folder's name, say) are shown escaped."""
    import html

    from vulturenav.safe_yaml import printable

    return (html.escape(printable(text)).replace("|", "&#124;")
            .replace("[", "&#91;").replace("]", "&#93;"))  # no Markdown links or images from a name


def _interval(mean, lo, hi, digits: int = 2, pct: bool = False) -> str:
    """'mean [lo, hi]' (no interval when there is none, never a false '± 0')."""
    if mean is None:
        return "–"
    if lo is None or hi is None:
        return fmt(mean, digits, pct)
    if pct:
        return f"{100 * mean:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"
    return f"{mean:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def groups_markdown(groups: list[dict]) -> str:
    """The pooled per group × planner table in Markdown (95 % intervals over scenes)."""
    head = ("| group | planner | scenes | n | reached [95 % CI] | collisions: at fault / not / unknown | timeout "
            "| gave up | path ratio [95 % CI] | sim time s [95 % CI] | score [95 % CI] | errors |")
    return _md_table(head, (
        f"| {md_text(g['group'])} | {md_text(g['planner'])} | {g['scenes']} | {g['episodes']} "
        f"| {_interval(g['success_rate'], g['success_rate_lo'], g['success_rate_hi'], pct=True)} "
        f"| {g['collisions_at_fault']} / {g['collisions_not_at_fault']} / {g['collisions_fault_unknown']} "
        f"| {fmt(g['timeout_rate'], pct=True)} | {fmt(g['gave_up_rate'], pct=True)} "
        f"| {_interval(g['path_ratio_mean'], g['path_ratio_lo'], g['path_ratio_hi'], 3)} "
        f"| {_interval(g['sim_time_mean'], g['sim_time_lo'], g['sim_time_hi'], 1)} "
        f"| {_interval(g['score_mean'], g['score_lo'], g['score_hi'], 3)} | {g['errors']} |"
        for g in groups))


def _md_table(head: str, rows) -> str:
    """A Markdown table: the header line, its rule, then the row lines."""
    return "\n".join([head, "|" + "---|" * (head.count("|") - 1), *rows]) + "\n"


def length_cell(rec: dict) -> str:
    """Mean ± std (95 % CI) of the path length over the reached episodes, for a Markdown cell."""
    if rec["path_length_mean"] is None:
        return "–"
    if rec["path_length_std"] is None:  # one episode: no spread to show (not a false ± 0)
        return f"{rec['path_length_mean']:.2f}"
    ci = "" if rec["path_length_ci95"] is None else f" (±{rec['path_length_ci95']:.2f})"
    return f"{rec['path_length_mean']:.2f} ± {rec['path_length_std']:.2f}{ci}"


def summary_markdown(summary: list[dict]) -> str:
    """The per scenario × planner table in Markdown."""
    head = ("| scenario | planner | n | reached | collision | timeout | gave up | path length mean ± std (95 % CI) "
            "| path ratio | score | sim time s | planner ms mean / p95 | min clearance | turning rad | errors |")
    return _md_table(head, (
        f"| {md_text(r['scenario'])} | {md_text(r['planner'])} | {r['episodes']} | {fmt(r['success_rate'], pct=True)} "
        f"| {fmt(r['collision_rate'], pct=True)} | {fmt(r['timeout_rate'], pct=True)} "
        f"| {fmt(r['gave_up_rate'], pct=True)} | {length_cell(r)} | {fmt(r['path_ratio_mean'])} "
        f"| {fmt(r['score_mean'])} "
        f"| {fmt(r['sim_time_mean'], 1)} | {fmt(r['planner_ms_mean'], 2)} / {fmt(r['planner_ms_p95'], 2)} "
        f"| {fmt(r['min_clearance_mean'], 2)} | {fmt(r['total_turning_mean'], 2)} | {r['errors']} |"
        for r in summary))


def paired_markdown(tests: list[dict]) -> str:
    """The paired tests in Markdown."""
    if not tests:
        return "No paired comparison: the baseline planner is not in the results.\n"
    head = "| scenario | baseline vs | pairs | median Δ (other − baseline) | W | p | effect size r | baseline shorter |"
    lines = []
    for t in tests:
        better = "–" if t["baseline_better"] is None else f"{t['baseline_better']}/{t['pairs']}"
        p = "–" if t["p_value"] is None else f"{t['p_value']:.3g}"
        lines.append(f"| {md_text(t['scenario'])} | {md_text(t['other'])} | {t['pairs']} | {fmt(t['median_diff'])} "
                     f"| {fmt(t['statistic'], 1)} | {p} | {fmt(t['effect_size'], 2)} | {better} |")
    return _md_table(head, lines)


FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")  # a cell starting so is a formula to a spreadsheet (OWASP)
_PLAIN_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")  # '-1', '+5', '-2.5e3': a number, no formula


def csv_cell(value):
    """``value`` for a CSV cell: a text a spreadsheet would run as a formula ('=HYPERLINK(...)', '@SUM(..)',
    '-2+3', also after leading spaces or in full-width forms such as '＝') gets a leading single quote, which
    shows it as text; numbers, a text that is just a number (a label '-1') and other text are unchanged."""
    if not isinstance(value, str) or _PLAIN_NUMBER.fullmatch(value):
        return value
    stripped = value.lstrip(" \n\v\f\u00a0\u3000")  # a spreadsheet may trim spaces before it parses
    first = unicodedata.normalize("NFKC", stripped[:1])  # '＝', '﹦', '＋', '－', '＠' read as '=', '+', '-', '@'
    return "'" + value if first.startswith(FORMULA_STARTS) else value  # lstrip keeps every formula start


def _write_csv(path: Path, records: list[dict]) -> None:
    """Write ``records`` as a CSV file (whole or not at all), text cells neutralised by ``csv_cell``."""
    with replacing(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as fh:
        if records:
            w = csv.DictWriter(fh, fieldnames=list(records[0]))
            w.writeheader()
            w.writerows({k: csv_cell(v) for k, v in r.items()} for r in records)


def _html_page(out: Path, db, rows: list[dict], summary: list[dict], groups: list[dict], tests: list[dict],
               figures) -> Path:
    """report.html: the same tables, sortable, with the figures inlined (one self-contained file)."""
    from vulturenav.viz.html import write_html_report

    intro = (f"{len(rows)} episodes from {db}. Path length, path ratio, sim time and turning over the episodes "
             "that reached the target; rates, clearance and timings over all episodes that ran.")
    return write_html_report(out / "report.html", f"vulturenav report: {Path(db).name}", intro,
                             [("Per group and planner (pooled; 95 % intervals over scenes)", groups),
                              ("Per scenario and planner", summary), ("Paired tests (Wilcoxon signed-rank)", tests)],
                             figures)


REPORT_FILES = ("summary.md", "summary.csv", "summary.json", "paired.csv", "groups.csv", "report.html")


def _is_report_file(db: Path, out: Path) -> bool:
    """Whether ``db`` is a file the report writes into ``out`` (a table, the page, or a bars_/paths_ figure),
    directly or through a symbolic link there (the writer follows links)."""
    try:
        store = db.resolve()
        if any((out / n).resolve() == store for n in REPORT_FILES):
            return True
        if store.parent != out.resolve():
            return False
    except OSError:
        return False
    return store.name.endswith(".png") and store.name.startswith(("bars_", "paths_"))


def load_results(db: str | Path, cell_ids=None) -> tuple[Store, list[dict]]:
    """Open a store and read its rows (only ``cell_ids`` when given); ReportError when there is none."""
    store = Store.open(db)
    rows = [r for r in store.rows() if cell_ids is None or r["cell_id"] in cell_ids]
    if not rows:
        store.close()
        raise ReportError(f"{db}: no episodes recorded yet (run `vulturenav bench` first)")
    return store, rows


def write_report(db: str | Path, out: str | Path, baseline: str | None = None, figures: bool = True,
                 cell_ids=None) -> list[Path]:
    """Write summary.{md,csv,json}, groups.csv, paired.csv and (optionally) figures into ``out``; return the files.

    ``baseline`` names the planner compared with every other; None means ``avoa``, and no paired
    comparison when the results have none. A named baseline missing from the results is a ReportError.
    """
    store, rows = load_results(db, cell_ids)
    planners = sorted({r["planner"] for r in rows})
    if baseline is not None and baseline not in planners:
        store.close()
        raise ReportError(f"--baseline {baseline!r}: no such planner in {db} (its planners: {', '.join(planners)})")
    baseline = "avoa" if baseline is None else baseline
    out = Path(out)
    if _is_report_file(Path(db), out):
        store.close()
        raise ReportError(f"--out {out}: writing the report there would overwrite the result store {db} "
                          "(it has the name of a report file); give another --out or rename the store")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        store.close()
        raise ReportError(f"--out {out}: cannot make the folder ({exc.strerror or exc})") from None
    try:
        summary, tests, groups = summarize(rows), paired_tests(rows, baseline), summarize_groups(rows)
        n_err = sum(r["status"] == "error" for r in rows)
        codes = len({r["code_hash"] for r in rows})
        mixed = f" **Mixed results: {codes} versions of the code produced these rows.**" if codes > 1 else ""
        errors = sorted({(r["planner"], r["error"]) for r in rows if r["status"] == "error"})
        md = [f"# Results of {md_text(db)}\n",
              f"{len(rows)} episodes ({n_err} errors), vulturenav {md_text(rows[0]['version'])}, "
              f"{len({r['seed'] for r in rows})} seeds.{mixed}\n",
              "Path length, path ratio (path length / shortest path in the known static map), sim time and "
              "turning are over the episodes that reached the target; rates, clearance and planner time over "
              "all episodes that ran. The 95 % CI is the t interval's half-width.\n",
              "\n## Groups: pooled over scenes\n",
              "Each group (`all`, and every tag or folder the suite grouped by) pools its scenes. Rates are "
              "means over scenes with a Wilson 95 % interval counting scenes as trials; path ratio, sim time "
              "(over episodes that reached the target) and the navigation score (over all episodes) are pooled "
              "means with a 95 % bootstrap interval resampling scenes, so one-seed suites get honest intervals; "
              "a group of one scene has none. Score: success · OT / clip(AT, 2·OT, 8·OT) (BARN challenge), "
              "OT = reference length / robot speed, AT = travel time; static scenarios only.\n",
              groups_markdown(groups),
              "\n## Per scenario and planner\n",
              summary_markdown(summary),
              f"\n## Paired comparison: {md_text(baseline)} against the others (Wilcoxon signed-rank, path length)\n",
              "Over the seeds on which both reached the target. Effect size: matched-pairs rank-biserial "
              "correlation r (> 0: the baseline's paths are shorter).\n",
              paired_markdown(tests)]
        if figures and len(summary_scenarios := {r["scenario"] for r in rows}) > min(MAX_OVERLAYS, MAX_BAR_SCENARIOS):
            md.append(f"\nPath overlays are drawn for the first {MAX_OVERLAYS} of the {len(summary_scenarios)} "
                      f"scenarios (by name), each re-running its episodes, and bar charts show the first "
                      f"{MAX_BAR_SCENARIOS}.\n")
        if errors:
            md.append("\n## Errors\n")
            md.extend(f"- {md_text(p)}: {md_text(e)}\n" for p, e in errors[:20])
        files = [out / name for name in REPORT_FILES[:5]]
        write_text(files[0], "\n".join(md))
        _write_csv(files[1], summary)
        write_text(files[2], json.dumps({"summary": summary, "groups": groups, "paired": tests}, indent=2))
        _write_csv(files[3], tests)
        _write_csv(files[4], groups)
        if figures:
            from vulturenav.bench.figures import bar_charts, path_overlays

            files += bar_charts(summary, out)
            files += path_overlays(rows, store.scenario_specs(), out)
        files.append(_html_page(out, db, rows, summary, groups, tests, [f for f in files if f.suffix == ".png"]))
    finally:
        store.close()
    return files

"""A self-contained HTML replay of an episode: one file, inline JS and data, no network needed."""

from __future__ import annotations

import html as _html
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from vulturenav.core import Episode
from vulturenav.metrics import episode_metrics
from vulturenav.outputs import write_text
from vulturenav.safe_yaml import printable
from vulturenav.viz.animate import PENALTY_FLOOR
from vulturenav.viz.replay import load, replay_observations
from vulturenav.viz.templates import REPLAY_TEMPLATE
from vulturenav.world import World


# One page holds at most this much (a browser parses it whole): ~20 bytes of JSON a value, so ~100 MB.
MAX_REPLAY_STEPS = 20_000
MAX_REPLAY_VALUES = 5_000_000  # moving obstacles' coordinates, lidar hit coordinates, candidate headings and their
# costs, over all steps


class ReplayError(ValueError):
    """An episode too long, or with too many scans, for one HTML replay page: one line."""


def _r(a, nd: int = 3) -> list:
    """A float array as a nested list rounded to ``nd`` decimals (compact JSON)."""
    return np.round(np.asarray(a, dtype=float), nd).tolist()


def replay_data(episode: Episode, scenario) -> dict[str, Any]:
    """The JSON-ready data the replay page draws: map, per-step state, scans, candidates, metrics.

    Raises ReplayError beyond MAX_REPLAY_STEPS steps or MAX_REPLAY_VALUES values of scans and candidates."""
    if episode.steps > MAX_REPLAY_STEPS:
        raise ReplayError(f"the episode has {episode.steps:,} steps; an HTML replay holds at most "
                          f"{MAX_REPLAY_STEPS:,} (use --max-steps, or --animate, which draws every N-th step)")
    scen = load(scenario)
    world = World(scen, episode.seed)
    hits, cands, costs, chosen, modes = [], [], [], [], []
    values = episode.obstacles.size  # the moving obstacles' positions, every step (10,000 discs: 20,000 a step)
    if values > MAX_REPLAY_VALUES:
        raise ReplayError(f"the episode's moving obstacles have {values:,} coordinates over its steps; an HTML "
                          f"replay holds at most {MAX_REPLAY_VALUES:,} values (use --max-steps, or --animate)")
    for i, obs in enumerate(replay_observations(episode, scen)):
        hits.append(np.round(obs.points, 2).ravel().tolist())  # flat x0, y0, x1, y1, ...
        values += len(hits[-1])
        info = episode.infos[i] if i < len(episode.infos) else None
        c = k = None
        ch = float(episode.commands[i, 0]) if i < episode.steps else None
        if info:
            if "heading" in info:
                ch = float(info["heading"])
            if "candidates" in info:
                c = _r(info["candidates"], 3)
                k = _normalised_costs(np.asarray(info["costs"], dtype=float))
                values += len(c) + len(k)
        if values > MAX_REPLAY_VALUES:
            raise ReplayError(f"the episode's scans and candidates exceed {MAX_REPLAY_VALUES:,} values by step {i} "
                              "(too much for one HTML page: use --max-steps, fewer beams, or --animate)")
        cands.append(c)
        costs.append(k)
        chosen.append(None if ch is None else round(ch, 4))
        modes.append(str(info.get("mode", "")) if info else "")
    metrics = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in episode_metrics(episode).items()}
    return {
        "meta": {"scenario": scen.name, "description": scen.description or "", "planner": episode.planner,
                 "seed": episode.seed, "outcome": episode.outcome, "dt": episode.dt, "steps": episode.steps},
        "bounds": list(world.bounds),
        "polygons": [_r(p) for p in world.polygons],
        "circles": _r(np.asarray(world.static.circles).reshape(-1, 3)),
        "grid": _grid_image(world),
        "radius": world.radius, "tolerance": world.tolerance,
        "sensor": {"range": world.sensor_spec.range, "fov_deg": world.sensor_spec.fov_deg},
        "t": _r(episode.times), "pose": _r(episode.poses, 4), "target": _r(episode.targets),
        "obstacles": _r(episode.obstacles), "radii": _r(episode.obstacle_radii),
        "hits": hits, "cand": cands, "cost": costs, "chosen": chosen, "mode": modes,
        "metrics": metrics, "events": list(episode.events),
    }


def _grid_image(world: World) -> dict | None:
    """An occupancy grid as a PNG data URI and its extent (xmin, ymin, xmax, ymax), None without one."""
    import base64

    from vulturenav.gridmap import grid_png

    grid = world.static.grid
    if grid is None:
        return None
    return {"png": "data:image/png;base64," + base64.b64encode(grid_png(grid)).decode("ascii"),
            "extent": list(grid.extent)}


def _normalised_costs(costs: np.ndarray) -> list:
    """Costs mapped to [0, 1] over the feasible candidates (0 = best); -1 marks an infeasible one."""
    ok = costs < PENALTY_FLOOR
    out = np.full(len(costs), -1.0)
    if ok.any():
        lo, hi = costs[ok].min(), costs[ok].max()
        out[ok] = (costs[ok] - lo) / (hi - lo) if hi > lo else 0.0
    return np.round(out, 3).tolist()


# Characters that may end, or change the parsing of, a <script> element's text, written as JSON \u
# escapes: '<' (``</script>``, ``<!--``), '>' and '&' (``-->``, entities in XHTML), and U+2028/U+2029
# (line terminators in older JavaScript). JSON.parse reads the escapes back as the same characters.
_SCRIPT_UNSAFE = {ord(c): f"\\u{ord(c):04x}" for c in "<>&\u2028\u2029"}


def json_for_script(data: Any) -> str:
    """``data`` as JSON text that is inert inside ``<script type="application/json">`` (no ``<``, ``>``, ``&``)."""
    return json.dumps(data, separators=(",", ":"), ensure_ascii=False, allow_nan=False).translate(_SCRIPT_UNSAFE)


def render_html_replay(episode: Episode, scenario) -> str:
    """The replay page as one HTML string: the title escaped for HTML, the data as inert JSON."""
    data = replay_data(episode, scenario)
    title = f"{data['meta']['scenario']} · {episode.planner} · seed {episode.seed}"
    # one pass (string.Template): a value is never searched for placeholders again
    return REPLAY_TEMPLATE.substitute(title=_html.escape(title), data=json_for_script(data))


def write_html_replay(episode: Episode, scenario, path) -> Path:
    """Write the self-contained replay page of ``episode`` to ``path`` and return the path."""
    path = Path(path)
    write_text(path, render_html_replay(episode, scenario))
    return path


# ---------------------------------------------------------------------------------------------- report
def write_html_report(path, title: str, intro: str = "", tables=(), figures=()) -> Path:
    """Write one self-contained report page: sortable tables and inline figures; return its path.

    ``tables`` is a sequence of ``(heading, rows)`` with ``rows`` a list of dicts (columns in
    first-seen key order); ``figures`` a sequence of image files (PNG/JPEG/GIF/SVG inlined as
    ``<img>`` data URIs), each captioned by its file name. Text is HTML-escaped.
    """
    from vulturenav.viz.templates import REPORT_TEMPLATE

    parts = [f'<p class="intro">{_html.escape(intro)}</p>'] if intro else []
    for heading, rows in tables:
        parts.append(f"<h2>{_html.escape(heading)}</h2>")
        parts.append(_table_html(list(rows)))
    figures = [Path(f) for f in figures]
    if figures:
        parts.append("<h2>Figures</h2>")
        parts.extend(_figure_html(f) for f in figures)
    page = REPORT_TEMPLATE.substitute(title=_html.escape(title), body="\n".join(parts))
    path = Path(path)
    write_text(path, page)
    return path


def _table_html(rows: list[dict]) -> str:
    """A sortable HTML table of ``rows`` (None shown as 'n/a')."""
    if not rows:
        return "<p>(no rows)</p>"
    cols: list[str] = []
    for r in rows:
        cols.extend(k for k in r if k not in cols)
    head = "".join(f"<th>{_html.escape(str(c))}</th>" for c in cols)
    body = []
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c)
            if isinstance(v, np.generic):
                v = v.item()
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                text = "n/a" if v is None else printable(str(v))  # no ESC or right-to-left override in a cell
                cells.append(f'<td data-v="{"" if v is None else _html.escape(text)}">{_html.escape(text)}</td>')
            elif isinstance(v, float) and not math.isfinite(v):
                cells.append(f'<td class="num" data-v="">{v}</td>')
            else:
                text = f"{v:.4g}" if isinstance(v, float) else str(v)
                cells.append(f'<td class="num" data-v="{v!r}">{text}</td>')
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f'<div class="scroll"><table class="sortable"><thead><tr>{head}</tr></thead>'
            f'<tbody>{"".join(body)}</tbody></table></div>')


def _figure_html(path: Path) -> str:
    """An inline figure as an ``<img>`` with a data URI (an SVG's scripts never run inside an image)."""
    import base64

    cap = f"<figcaption>{_html.escape(path.name)}</figcaption>"
    suffix = path.suffix.lower()
    mime = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".gif": "image/gif",
            ".svg": "image/svg+xml"}.get(suffix)
    if mime is None:
        raise ValueError(f"{path}: cannot inline a figure of type '{path.suffix}' (PNG, JPEG, GIF or SVG)")
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<figure><img alt="{_html.escape(path.name)}" src="data:{mime};base64,{data}">{cap}</figure>'

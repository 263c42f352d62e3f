"""The optimizer inspector: one planning step of a metaheuristic planner, looked at closely.

The episode is replayed (same seed, same planner) up to step K; at step K the planner's optimizer
call is intercepted to capture the Eq. 5 cost function and a recorded run of the optimizer
(``minimize(..., record=True)``). The figure shows the scene there, the cost over the whole search
range with every agent's samples, the samples per iteration, and the best value per iteration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from vulturenav.core import Observation  # noqa: E402
from vulturenav.outputs import replacing  # noqa: E402
from vulturenav.viz.animate import COST_CMAP, PENALTY_FLOOR  # noqa: E402
from vulturenav.viz.plot import draw_static_map, mpl_text  # noqa: E402
from vulturenav.viz.replay import load  # noqa: E402
from vulturenav.world import World  # noqa: E402


class InspectError(ValueError):
    """A user asked to inspect something that cannot be inspected (a step without optimisation, ...)."""


@dataclass
class Inspection:
    """What the inspector captured at one planning step."""

    scenario: str
    planner: str
    seed: int
    step: int
    mode: str
    frame: str  # 'target': the variable is the offset from the goal bearing; 'world': the heading itself
    base: float  # world heading = variable + base
    observation: Observation
    path: np.ndarray  # (K+1, 2) positions up to this step
    goal: np.ndarray  # the goal the cost used (the target, or an escape sub-goal)
    grid: np.ndarray  # (g,) search variable over the whole range
    grid_costs: np.ndarray  # (g,) cost there (penalty included)
    samples: list[np.ndarray]  # per iteration, the (n,) variables the agents evaluated
    values: list[np.ndarray]  # per iteration, their (n,) costs
    history: np.ndarray  # best value so far after each iteration
    best: float  # the variable the optimizer returned
    best_cost: float
    chosen_heading: float  # the world heading the planner commanded
    optimising_steps: list[int] = field(default_factory=list)
    world: Any = None

    @property
    def feasible(self) -> np.ndarray:
        """Mask of grid points whose heading is feasible (no penalty)."""
        return self.grid_costs < PENALTY_FLOOR


def optimising_steps(episode) -> list[int]:
    """The steps of an episode at which the planner ran its optimizer."""
    return [i for i, info in enumerate(episode.infos) if info and "candidates" in info]


def inspect_step(scenario, planner, step: int | None = None, seed: int = 0, resolution: int = 721) -> Inspection:
    """Replay ``planner`` in ``scenario`` (seed ``seed``) to ``step`` and capture its optimisation there.

    ``planner`` is a planner instance (e.g. ``make_planner("avoa")``); ``step=None`` takes the first
    step at which the optimizer ran.
    """
    from vulturenav.planners import make_planner
    from vulturenav.sim import simulate

    scen = load(scenario)
    from vulturenav.planners.base import Planner
    from vulturenav.planners.metaheuristic import MetaheuristicPlanner

    if not isinstance(planner, Planner):
        raise InspectError(f"planner: expected a planner instance (e.g. make_planner('avoa')), got {planner!r}")
    if step is not None and (isinstance(step, bool) or not isinstance(step, (int, np.integer)) or step < 0):
        raise InspectError(f"--step {step!r}: must be an integer >= 0")  # before the episode is run
    if not isinstance(planner, MetaheuristicPlanner):
        raise InspectError(f"planner '{planner.name}' has no optimizer to inspect; "
                           "inspect works with the metaheuristic planners (avoa, apso, pso, gwo, wdo, grid)")
    config = planner.config()
    name = config.pop("planner")
    config["record"] = True
    episode = simulate(scen, make_planner(name, config), seed=seed)
    opt = optimising_steps(episode)
    if not opt:
        raise InspectError(f"{scen.name}: planner '{name}' never ran its optimizer in this episode "
                           f"(seed {seed}, {episode.steps} steps, {episode.outcome})")
    if step is None:
        step = opt[0]
    if not 0 <= step < episode.steps:
        raise InspectError(f"--step {step}: the episode has steps 0..{episode.steps - 1} ({episode.outcome})")
    if step not in opt:
        mode = (episode.infos[step] or {}).get("mode", "?")
        raise InspectError(f"--step {step}: the planner did not optimise at this step (mode '{mode}'); "
                           f"optimising steps: {_ranges(opt)}")
    planner = make_planner(name, config)
    world = World(scen, seed)
    planner.reset(world.task(), rng=world.planner_rng)
    path = [world.position.copy()]
    for _ in range(step):
        world.advance(planner.plan(world.observe()))
        path.append(world.position.copy())
    obs = world.observe()
    calls = _spy(planner)
    cmd = planner.plan(obs)
    if not calls:  # pragma: no cover - the replay is deterministic, so this means a bug
        raise RuntimeError(f"step {step}: the replayed planner did not optimise although the episode did")
    fun, bounds, res = calls[0]
    info = dict(cmd.info or {})
    goal = np.asarray(info.get("goal", obs.target), dtype=float)
    base = math.atan2(*(goal - obs.position)[::-1]) if getattr(planner, "frame", "target") == "target" else 0.0
    (lo, hi), = bounds
    grid = np.linspace(lo, hi, resolution)
    grid_costs = np.asarray(fun(grid[:, None]), dtype=float).copy()
    samples, values = _samples(res, info, base)
    history = np.asarray(getattr(res, "history", None) if getattr(res, "history", None) is not None
                         else [min(v.min() for v in values)], dtype=float)
    return Inspection(
        scenario=scen.name, planner=name, seed=seed, step=step, mode=str(info.get("mode", "")),
        frame=getattr(planner, "frame", "target"), base=base, observation=obs, path=np.array(path), goal=goal,
        grid=grid, grid_costs=grid_costs, samples=samples, values=values, history=history,
        best=float(res.x[0]), best_cost=float(res.fun), chosen_heading=float(cmd.heading),
        optimising_steps=opt, world=world,
    )


def _spy(planner) -> list:
    """Wrap the planner's optimizer call so that it records its run; return the list of captured calls."""
    calls: list = []
    original = planner.minimizer

    def spy(fun, bounds, method, **kwargs):
        from vulturenav import optim

        if method in optim.methods():
            kwargs["record"] = True
        res = original(fun, bounds, method, **kwargs)
        calls.append((fun, bounds, res))
        return res

    planner.minimizer = spy
    return calls


def _samples(res, info, base) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Per-iteration samples and values of the recorded run (one 'iteration' for exhaustive search)."""
    pops = getattr(res, "population_history", None)
    if pops:
        return [np.asarray(p, dtype=float)[:, 0] for p in pops], [np.asarray(v, dtype=float) for v in res.values_history]
    th = np.asarray(info.get("candidates", []), dtype=float) - base
    return [th], [np.asarray(info.get("costs", []), dtype=float)]


def _ranges(steps: list[int]) -> str:
    """'13-23, 37-45' for [13, ..., 23, 37, ..., 45]."""
    out, start = [], steps[0]
    for a, b in zip(steps, steps[1:] + [None]):
        if b != a + 1:
            out.append(f"{start}" if start == a else f"{start}-{a}")
            start = b
    return ", ".join(out)


# ---------------------------------------------------------------------------------------------- figure
def plot_inspection(ins: Inspection, path=None):
    """Draw the four panels of an inspection; save to ``path`` when given."""
    fig, axes = plt.subplots(2, 2, figsize=(12, 9.5))
    _scene(axes[0, 0], ins)
    _landscape(axes[0, 1], ins)
    _iterations(axes[1, 0], ins)
    _convergence(axes[1, 1], ins)
    fig.suptitle(f"{mpl_text(ins.scenario)} · {mpl_text(ins.planner)} · seed {ins.seed} · step {ins.step} ({ins.mode}): "
                 f"best cost {_fmt(ins.best_cost)}, heading {math.degrees(ins.chosen_heading):.1f}°", fontsize=11)
    fig.tight_layout()
    if path:
        with replacing(path) as tmp:
            fig.savefig(tmp, dpi=110)
        plt.close(fig)
    return fig


def _fmt(c: float) -> str:
    return f"{c:.4g}" if c < PENALTY_FLOOR else f"{c:.4g} (infeasible)"


def _var_label(ins: Inspection) -> str:
    if ins.frame == "target":
        return "search variable θ − goal bearing (rad)"
    return "search variable: world heading θ (rad)"


def _scene(ax, ins: Inspection) -> None:
    """The robot at this step: map, path so far, scan hits, the candidates of the run, the choice."""
    w, obs = ins.world, ins.observation
    draw_static_map(ax, w)
    for c, r in zip(w.movers.positions(), w.movers.radius):
        ax.add_patch(Circle(c, r, fc="tab:orange", ec="k", lw=0.5, alpha=0.9))
    p = obs.position
    R = w.sensor_spec.range
    ax.plot(ins.path[:, 0], ins.path[:, 1], "-", color="tab:blue", lw=1.4)
    ax.add_patch(Circle(p, R, fc="tab:blue", alpha=0.06, ec="tab:blue", lw=0.6))
    pts = obs.points
    if len(pts):
        ax.plot(pts[:, 0], pts[:, 1], ".", color="tab:red", ms=3, label="lidar hits")
    th = np.concatenate(ins.samples) + ins.base
    cost = np.concatenate(ins.values)
    L = 0.6 * R
    seg = np.stack([np.tile(p, (len(th), 1)), np.column_stack((p[0] + L * np.cos(th), p[1] + L * np.sin(th)))], axis=1)
    ok = cost < PENALTY_FLOOR
    lc = LineCollection(seg, cmap=COST_CMAP, lw=0.8, alpha=0.9)
    lc.set_array(np.where(ok, cost, np.nan))
    ax.add_collection(lc)
    h = ins.chosen_heading
    ax.annotate("", xy=(p[0] + 1.25 * L * math.cos(h), p[1] + 1.25 * L * math.sin(h)), xytext=tuple(p),
                arrowprops=dict(arrowstyle="-|>", lw=2.2, color="crimson"))
    ax.add_patch(Circle(p, w.radius, fc="tab:blue", ec="k", lw=0.6, zorder=5))
    ax.plot(*obs.target, "*", color="tab:green", ms=14, mec="k", label="target")
    if not np.allclose(ins.goal, obs.target):
        ax.plot(*ins.goal, "D", color="tab:purple", ms=6, label="escape sub-goal")
    span = 1.6 * R
    ax.set_xlim(p[0] - span, p[0] + span)
    ax.set_ylim(p[1] - span, p[1] + span)
    ax.set_aspect("equal")
    ax.set_title("scene at this step (grey rays: infeasible candidates)", fontsize=10)
    ax.legend(loc="upper left", fontsize=7)


def _landscape(ax, ins: Inspection) -> None:
    """The cost over the whole search range, infeasible headings shaded, all agents' samples on top."""
    g, c, ok = ins.grid, ins.grid_costs, ins.feasible
    raw = np.where(ok, c, c - 1.0e6)  # the Eq. 5 value without the feasibility penalty
    ax.plot(g, np.where(ok, c, np.nan), "-", color="k", lw=1.2, label="Eq. 5 cost (feasible)")
    ax.plot(g, np.where(ok, np.nan, raw), ":", color="0.5", lw=1.0, label="Eq. 5 without penalty (infeasible)")
    _shade(ax, g, ~ok)
    T = len(ins.samples)
    cmap = plt.get_cmap("plasma")
    for t, (x, v) in enumerate(zip(ins.samples, ins.values)):
        good = v < PENALTY_FLOOR
        y = np.where(good, v, v - 1.0e6)
        ax.scatter(x, y, s=12, color=cmap(t / max(1, T - 1)), edgecolor="none", alpha=0.8,
                   label="samples (colour = iteration)" if t == 0 else None)
    best_y = ins.best_cost if ins.best_cost < PENALTY_FLOOR else ins.best_cost - 1.0e6
    ax.plot([ins.best], [best_y], "*", color="crimson", ms=14, mec="k", label="optimizer's best")
    ref = c[ok] if ok.any() else raw  # zoom on the feasible costs: that is where the choice is made
    lo, hi = float(ref.min()), float(ref.max())
    pad = 0.1 * (hi - lo) if hi > lo else 0.05 * max(1.0, abs(lo))
    ax.set_ylim(lo - pad, hi + 2 * pad)
    ax.set_xlim(g[0], g[-1])
    ax.set_xlabel(_var_label(ins))
    ax.set_ylabel("cost")
    ax.set_title("cost over the whole heading range (red band: infeasible)", fontsize=10)
    ax.legend(loc="upper right", fontsize=7)


def _shade(ax, g, bad) -> None:
    """Shade the runs of ``bad`` grid points."""
    if not bad.any():
        return
    edges = np.flatnonzero(np.diff(np.concatenate(([0], bad.astype(int), [0]))))
    step = (g[-1] - g[0]) / max(1, len(g) - 1)
    for a, b in zip(edges[::2], edges[1::2]):
        ax.axvspan(g[a] - step / 2, g[b - 1] + step / 2, color="tab:red", alpha=0.12, lw=0)


def _iterations(ax, ins: Inspection) -> None:
    """Every agent's sample per iteration, coloured by cost (infeasible grey), with the best so far."""
    allv = np.concatenate(ins.values)
    ok_all = allv < PENALTY_FLOOR
    vmin, vmax = (allv[ok_all].min(), allv[ok_all].max()) if ok_all.any() else (0.0, 1.0)
    sc = None
    best_x, best_v, track = None, math.inf, []
    for t, (x, v) in enumerate(zip(ins.samples, ins.values)):
        ok = v < PENALTY_FLOOR
        ax.scatter(np.full((~ok).sum(), t), x[~ok], s=14, color="0.7", marker="x", lw=0.8)
        sc = ax.scatter(np.full(ok.sum(), t), x[ok], s=18, c=v[ok], cmap="viridis", vmin=vmin, vmax=vmax)
        i = int(v.argmin())
        if v[i] < best_v:
            best_v, best_x = float(v[i]), float(x[i])
        track.append(best_x)
    ax.plot(range(len(track)), track, "-", color="crimson", lw=1.5, label="best so far")
    if sc is not None and ok_all.any():
        plt.colorbar(sc, ax=ax, label="cost")
    ax.set_xlabel("iteration")
    ax.set_ylabel(_var_label(ins))
    ax.set_ylim(ins.grid[0], ins.grid[-1])
    ax.set_title("agents' samples per iteration (x: infeasible)", fontsize=10)
    ax.legend(loc="upper right", fontsize=7)


def _convergence(ax, ins: Inspection) -> None:
    """Best value so far per iteration and the population's median, against the grid's optimum."""
    h = ins.history
    ax.plot(np.arange(len(h)), h, "o-", color="crimson", ms=4, label="best so far")
    its = [float(v.min()) for v in ins.values]
    its_ok = [(t, m) for t, m in enumerate(its) if m < PENALTY_FLOOR]
    if its_ok:
        ax.plot(*zip(*its_ok), "s", color="0.5", ms=4, mfc="none", label="best of the iteration")
    med = [float(np.median(v)) for v in ins.values]
    med_ok = [(t, m) for t, m in enumerate(med) if m < PENALTY_FLOOR]
    if med_ok:
        ax.plot(*zip(*med_ok), "^:", color="0.6", ms=3, label="population median")
    ok = ins.feasible
    if ok.any():
        ax.axhline(ins.grid_costs[ok].min(), color="k", ls=":", lw=1, label="dense-grid minimum")
    finite = np.concatenate((h[h < PENALTY_FLOOR], [m for _, m in its_ok]))
    if len(finite):
        lo, hi = finite.min(), finite.max()
        ax.set_ylim(lo - 0.1 * (hi - lo + 1e-9), hi + 0.1 * (hi - lo + 1e-9))
    ax.set_xlabel("iteration")
    ax.set_ylabel("cost")
    ax.set_title("convergence: best value per iteration", fontsize=10)
    ax.legend(loc="upper right", fontsize=7)

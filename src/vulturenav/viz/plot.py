"""Static figures of episodes: the map, obstacles (moving ones with trails), sensor range, path."""

from __future__ import annotations

from typing import Sequence

import matplotlib

matplotlib.use("Agg")  # figures are written to files; no screen needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.collections import EllipseCollection, LineCollection, PolyCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from vulturenav.core import Episode  # noqa: E402
from vulturenav.outputs import replacing  # noqa: E402
from vulturenav.world import World  # noqa: E402

_GRID_CMAP = ListedColormap([(0, 0, 0, 0), (0.55, 0.55, 0.55, 1)])  # free cells transparent, occupied grey
_COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink")


def draw_static_map(ax, world: World) -> None:
    """Draw the bounds, an occupancy grid (one image), the polygons and walls, and the static circles of ``world``."""
    x0, y0, x1, y1 = world.bounds
    ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.0, ec="0.3"))
    grid = world.static.grid
    if grid is not None:
        gx0, gy0, gx1, gy1 = grid.extent
        ax.imshow(grid.occupied, origin="lower", extent=(gx0, gx1, gy0, gy1), cmap=_GRID_CMAP, vmin=0, vmax=1,
                  interpolation="nearest", zorder=1)
    # one collection each, not an artist per obstacle: an animation draws the map again every frame, and
    # 10,000 static discs or walls as patches made every frame slow (probe10)
    if len(world.polygons):
        ax.add_collection(PolyCollection(world.polygons, closed=True, facecolors="0.55", edgecolors="0.2",
                                         linewidths=0.8, zorder=1))
    circles = np.asarray(world.static.circles, dtype=float).reshape(-1, 3)
    if len(circles):
        ax.add_collection(discs(ax, circles[:, :2], circles[:, 2], facecolors="0.55", edgecolors="0.2",
                                linewidths=0.8, zorder=1))


def discs(ax, centres, radii, **style) -> EllipseCollection:
    """Discs of ``radii`` (metres) at ``centres`` as one collection in ``ax``'s data units (not yet added)."""
    d = 2 * np.asarray(radii, dtype=float)
    return EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=np.asarray(centres, dtype=float).reshape(-1, 2),
                             offset_transform=ax.transData, **style)


def draw_episode(ax, ep: Episode, colour: str = "tab:blue", label: str | None = None,
                 sensor_range: float | None = None, radius: float | None = None) -> None:
    """Draw an episode's path, its moving obstacles with trails, and the sensor range at a few poses."""
    traj = ep.trajectory
    ax.plot(traj[:, 0], traj[:, 1], "-", color=colour, lw=1.6, label=mpl_text(label or f"{ep.planner} ({ep.outcome})"))
    if sensor_range:
        for i in np.linspace(0, len(traj) - 1, 5).astype(int):
            ax.add_patch(Circle(traj[i], sensor_range, fill=False, ls=":", ec=colour, lw=0.7, alpha=0.6))
    if radius:
        ax.add_patch(Circle(traj[-1], radius, fc=colour, ec="k", lw=0.5, alpha=0.8))
    if ep.obstacles.shape[1]:  # the moving discs: their trails, where they ended (filled) and began (dashed)
        ax.add_collection(LineCollection(ep.obstacles.transpose(1, 0, 2), colors="tab:orange", linestyles="--",
                                         linewidths=0.8, alpha=0.7))
        ax.add_collection(discs(ax, ep.obstacles[-1], ep.obstacle_radii, facecolors="tab:orange", edgecolors="k",
                                linewidths=0.5, alpha=0.8))
        ax.add_collection(discs(ax, ep.obstacles[0], ep.obstacle_radii, facecolors="none", edgecolors="tab:orange",
                                linewidths=0.5, linestyles="--"))
    if not np.allclose(ep.targets, ep.targets[0]):
        ax.plot(ep.targets[:, 0], ep.targets[:, 1], ":", color="tab:green", lw=1.0, label="target path")


def mpl_text(text) -> str:
    """Text for a matplotlib title or label: '$' escaped, so a name is never parsed as mathtext
    (a scenario named '$\\undefined$' raised a ValueError while drawing)."""
    return str(text).replace("$", r"\$")


def plot_episodes(episodes: Sequence[Episode], scenario, path: str | None = None, title: str | None = None):
    """Draw one or more episodes of the same scenario on its map; save to ``path`` when given."""
    from vulturenav.viz.replay import check_episode, load

    scenario = load(scenario)
    if not episodes:
        raise ValueError("episodes: give at least one episode to draw")
    for ep in episodes:
        check_episode(ep, scenario)
    world = World(scenario, episodes[0].seed)
    fig, ax = plt.subplots(figsize=(7, 7 * _aspect(world.bounds)))
    draw_static_map(ax, world)
    for i, ep in enumerate(episodes):
        draw_episode(ax, ep, _COLOURS[i % len(_COLOURS)], sensor_range=world.sensor_spec.range if i == 0 else None,
                     radius=world.radius)
    start, goal = episodes[0].trajectory[0], episodes[0].targets[-1]
    ax.plot(*start, "ks", ms=7, label="start")
    ax.plot(*goal, "*", color="tab:green", ms=14, mec="k", label="target")
    ax.set_aspect("equal")
    x0, y0, x1, y1 = world.bounds
    pad = 0.02 * max(x1 - x0, y1 - y0)
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(title if title is not None else mpl_text(scenario.name))  # a given title is the caller's text
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    if path:
        with replacing(path) as tmp:
            fig.savefig(tmp, dpi=120)
        plt.close(fig)
    return fig


def _aspect(bounds) -> float:
    x0, y0, x1, y1 = bounds
    return float(np.clip((y1 - y0) / (x1 - x0), 0.35, 1.4))

"""Animations of episodes (GIF, MP4) and the frame renderer they share with the Gym environment.

Each frame shows the static map, the robot with its sensor footprint and the rays that hit, the
moving obstacles and the target with short trails, the path so far, and at optimising steps the
candidate headings the optimizer evaluated (coloured by cost, infeasible ones grey) and the chosen
one (a red arrow).
"""

from __future__ import annotations

import contextlib
import errno
import math
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle, Wedge  # noqa: E402

from vulturenav.core import Episode  # noqa: E402
from vulturenav.outputs import replacing  # noqa: E402
from vulturenav.viz.plot import _aspect, discs, draw_static_map, mpl_text  # noqa: E402
from vulturenav.viz.replay import Frame, frames, load  # noqa: E402
from vulturenav.world import World  # noqa: E402

PENALTY_FLOOR = 1.0e5  # a cost at least this large marks an infeasible heading (the planner adds 1e6)
MP4_CRF = 15  # H.264 constant rate factor: visually lossless for flat-colour plots
# At most this many frames per animation; a longer episode is drawn every N-th step (frame_stride).
# Pillow holds every GIF frame until the file is written (640 px square: ~0.4 MB a frame); an MP4 is
# streamed to ffmpeg, bounded by time instead (about 20 ms a frame on one core).
MAX_FRAMES = {".gif": 600, ".mp4": 20_000}
WIDTH_PX_RANGE = (64, 4096)
COST_CMAP = matplotlib.colormaps["viridis"].with_extremes(bad="0.6")  # NaN (infeasible) drawn grey


class SceneRenderer:
    """One matplotlib figure of a scenario's map whose moving parts are updated frame by frame."""

    def __init__(self, world: World, width_px: int = 640, dpi: int = 100, title: str = "", legend: bool = True):
        self.world = world
        self.title = mpl_text(title)
        self.sensor = world.sensor_spec
        self.radius = world.radius
        self.ray_len = 0.6 * self.sensor.range  # candidate headings are drawn this long
        w = width_px / dpi
        self.fig, self.ax = plt.subplots(figsize=(w, w * _aspect(world.bounds)), dpi=dpi)
        ax = self.ax
        draw_static_map(ax, world)
        x0, y0, x1, y1 = world.bounds
        pad = 0.02 * max(x1 - x0, y1 - y0)
        ax.set_xlim(x0 - pad, x1 + pad)
        ax.set_ylim(y0 - pad, y1 + pad)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
        start = world.position
        ax.plot(*start, "ks", ms=5)
        self.path, = ax.plot([], [], "-", color="tab:blue", lw=1.4, zorder=4)
        self.target_trail, = ax.plot([], [], ":", color="tab:green", lw=1.2, zorder=4)
        self.target, = ax.plot([], [], "*", color="tab:green", ms=13, mec="k", zorder=6)
        self.rays = LineCollection([], colors="tab:red", lw=0.5, alpha=0.45, zorder=3)
        ax.add_collection(self.rays)
        self.hits, = ax.plot([], [], ".", color="tab:red", ms=2.5, zorder=5)
        self.cands = LineCollection([], lw=0.9, alpha=0.9, zorder=7, cmap=COST_CMAP)
        ax.add_collection(self.cands)
        self.chosen = ax.annotate("", xy=(0, 0), xytext=(0, 0), zorder=9, visible=False,
                                  arrowprops=dict(arrowstyle="-|>", lw=2.2, color="crimson"))
        if self.sensor.fov_deg >= 360.0:
            self.footprint = Circle((0, 0), self.sensor.range, fc="tab:blue", alpha=0.07, ec="tab:blue", lw=0.6)
        else:
            self.footprint = Wedge((0, 0), self.sensor.range, 0, self.sensor.fov_deg, fc="tab:blue", alpha=0.07,
                                   ec="tab:blue", lw=0.6)
        ax.add_patch(self.footprint)
        self.robot = Circle((0, 0), self.radius, fc="tab:blue", ec="k", lw=0.6, zorder=8)
        ax.add_patch(self.robot)
        self.nose, = ax.plot([], [], "-", color="w", lw=1.2, zorder=9)
        # the moving discs and their trails as one collection each: an artist per disc took over a second a frame
        # for 10,000 discs (a 600-frame GIF ran for more than 10 minutes; probe10)
        radii = np.asarray(world.movers.radius, dtype=float)
        self.movers = discs(ax, np.zeros((len(radii), 2)), radii, facecolors="tab:orange", edgecolors="k",
                            linewidths=0.5, alpha=0.9, zorder=6)
        ax.add_collection(self.movers)
        self.trails = LineCollection([], colors="tab:orange", lw=1.0, alpha=0.6, zorder=5)
        ax.add_collection(self.trails)
        if legend:
            ax.set_xlabel("candidate headings: dark = low cost, grey = infeasible; red arrow = chosen",
                          fontsize=7, color="0.3")
        self.text = ax.set_title("step 0 · t = 0.0 s", fontsize=9)
        self.fig.tight_layout()

    def draw(self, f: Frame) -> None:
        """Move every artist to frame ``f``."""
        x, y, th = (float(v) for v in f.pose)
        self.path.set_data(f.path[:, 0], f.path[:, 1])
        self.target.set_data([f.target[0]], [f.target[1]])
        self.target_trail.set_data(f.target_trail[:, 0], f.target_trail[:, 1])
        self.robot.center = (x, y)
        r = self.radius
        self.nose.set_data([x, x + r * math.cos(th)], [y, y + r * math.sin(th)])
        if isinstance(self.footprint, Wedge):
            half = self.sensor.fov_deg / 2
            self.footprint.set_center((x, y))
            self.footprint.set_theta1(math.degrees(th) - half)
            self.footprint.set_theta2(math.degrees(th) + half)
        else:
            self.footprint.center = (x, y)
        if len(f.hits):
            self.rays.set_segments([((x, y), tuple(h)) for h in f.hits])
            self.hits.set_data(f.hits[:, 0], f.hits[:, 1])
        else:
            self.rays.set_segments([])
            self.hits.set_data([], [])
        if len(f.obstacles):
            self.movers.set_offsets(f.obstacles)
            self.trails.set_segments(f.obstacle_trails)
        self._draw_candidates(f, x, y)
        label = f"{self.title}  " if self.title else ""
        mode = f" · {f.mode}" if f.mode else ""
        self.text.set_text(f"{label}step {f.index} · t = {f.t:.1f} s{mode}")

    def _draw_candidates(self, f: Frame, x: float, y: float) -> None:
        """Candidate headings as short rays coloured by cost (infeasible: grey), and the chosen heading."""
        L = self.ray_len
        if f.candidates is not None and len(f.candidates):
            a = f.candidates
            seg = np.stack([np.column_stack((np.full_like(a, x), np.full_like(a, y))),
                            np.column_stack((x + L * np.cos(a), y + L * np.sin(a)))], axis=1)
            self.cands.set_segments(seg)
            ok = f.costs < PENALTY_FLOOR
            vals = np.where(ok, f.costs, np.nan)
            self.cands.set_array(vals)
            if ok.any():
                self.cands.set_clim(np.nanmin(vals), max(np.nanmax(vals), np.nanmin(vals) + 1e-9))
            self.cands.set_visible(True)
        else:
            self.cands.set_segments([])
            self.cands.set_visible(False)
        if f.chosen is not None:
            Lc = 1.25 * L if f.candidates is not None else 0.5 * L
            self.chosen.xy = (x + Lc * math.cos(f.chosen), y + Lc * math.sin(f.chosen))
            self.chosen.set_position((x, y))
            self.chosen.set_visible(True)
        else:
            self.chosen.set_visible(False)

    def rgb(self) -> np.ndarray:
        """The current figure as an (H, W, 3) uint8 array."""
        self.fig.canvas.draw()
        return np.asarray(self.fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        """Release the figure."""
        plt.close(self.fig)


def render_frames(episode: Episode, scenario, stride: int = 1, width_px: int = 640):
    """Yield the episode's frames as RGB arrays, every ``stride`` instants."""
    scen = load(scenario)
    renderer = SceneRenderer(World(scen, episode.seed), width_px=width_px,
                             title=f"{scen.name} · {episode.planner} · seed {episode.seed}")
    try:
        for f in frames(episode, scen, stride):
            renderer.draw(f)
            yield renderer.rgb()
    finally:
        renderer.close()


class AnimationError(ValueError):
    """A user's bad animation request: unknown format, bad stride or fps, MP4 without imageio-ffmpeg."""


def frame_stride(steps: int, stride: int, path) -> int:
    """The stride drawn: ``stride``, raised so that an episode of ``steps`` steps makes at most
    ``MAX_FRAMES`` frames of the format of ``path`` (the last instant is always one of them)."""
    cap = MAX_FRAMES[Path(path).suffix.lower()]
    return max(int(stride), -(-int(steps) // (cap - 1)))  # frames = ceil(steps / stride) + 1


def check_animation(path, stride: int = 1, fps: float = 20, width_px: int = 640) -> Path:
    """Validate an animation request before any rendering; raise AnimationError in one line."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise AnimationError(f"{path}: animation format must be .gif or .mp4 (got '{path.suffix or 'no suffix'}')")
    if not 0.1 <= fps <= 100:  # a GIF frame lasts a whole number of ms, at most 65.5 s
        raise AnimationError(f"--fps must be from 0.1 to 100 (got {fps})")
    if int(stride) != stride or not 1 <= stride <= 1_000_000:
        raise AnimationError(f"--stride must be an integer from 1 to 1,000,000 (got {stride})")
    lo, hi = WIDTH_PX_RANGE
    if isinstance(width_px, bool) or int(width_px) != width_px or not lo <= width_px <= hi:
        raise AnimationError(f"width_px must be an integer from {lo} to {hi} (got {width_px})")
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise AnimationError(f"{path}: MP4 output needs imageio-ffmpeg: pip install 'vulturenav[viz]' "
                                 "(or write a .gif)") from None
    return path


def animate_episode(episode: Episode, scenario, path, stride: int = 1, fps: float = 20,
                    progress: bool = True, width_px: int = 640) -> Path:
    """Write the episode as an animated GIF or an MP4 (by the file's suffix) and return its path.

    At most ``MAX_FRAMES`` frames: a longer episode is drawn every ``frame_stride(...)``-th step."""
    path = check_animation(path, stride, fps, width_px)
    stride = frame_stride(episode.steps, stride, path)
    n_frames = len(range(0, episode.steps + 1, stride)) + (episode.steps % stride != 0)
    images = render_frames(episode, scenario, stride, width_px)
    with _progress(progress, n_frames, f"rendering {path.name}") as tick:
        counted = _counting(images, tick)
        with replacing(path) as tmp:
            if path.suffix.lower() == ".gif":
                _write_gif(counted, tmp, fps)
            else:
                _write_mp4(counted, tmp, fps)
    return path


def _counting(images, tick):
    for img in images:
        yield img
        tick()


def _write_gif(images, path: Path, fps: float) -> None:
    """Write frames as a looping GIF with Pillow (one adaptive palette per frame)."""
    from PIL import Image

    it = iter(images)
    first = Image.fromarray(next(it)).quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    rest = (Image.fromarray(img).quantize(colors=256, method=Image.Quantize.MEDIANCUT) for img in it)
    first.save(path, save_all=True, append_images=rest, duration=max(20, round(1000 / fps)), loop=0)


def _write_mp4(images, path: Path, fps: float) -> None:
    """Write frames as H.264 MP4 with the ffmpeg binary shipped by imageio-ffmpeg (the ``viz`` extra).

    ffmpeg runs as our own subprocess so that its exit status is checked: a full disk often shows only
    when ffmpeg writes the file's index at the end, after every frame was accepted.
    """
    import subprocess
    import tempfile

    import imageio_ffmpeg

    proc = None
    with tempfile.TemporaryFile() as log:
        try:
            for img in images:
                img = np.ascontiguousarray(_pad_even(img))
                if proc is None:
                    h, w = img.shape[:2]
                    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-v", "error", "-f", "rawvideo",
                           "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", f"{fps:g}", "-i", "-", "-an",
                           "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-crf", str(MP4_CRF),
                           "file:" + str(path.absolute())]  # a file, whatever its name ('pipe:1.mp4', '-v.mp4')
                    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=log)
                try:
                    proc.stdin.write(img.tobytes())
                except BrokenPipeError:
                    break  # ffmpeg stopped; its exit status and message say why
        finally:
            if proc is not None:
                with contextlib.suppress(BrokenPipeError):
                    proc.stdin.close()
                status = proc.wait()
        if proc is not None and status != 0:
            log.seek(0)
            lines = log.read().decode(errors="replace").strip().splitlines()
            first = re.sub(r"^\[[^\]]*\]\s*", "", lines[0]) if lines else "no message"  # drop "[out#0/mp4 @ 0x..]"
            raise OSError(errno.EIO, f"ffmpeg failed (exit status {status}): {first[:200]}")


def _pad_even(img: np.ndarray) -> np.ndarray:
    """Pad an image with white to even height and width (yuv420p needs both)."""
    h, w = img.shape[:2]
    if h % 2 == 0 and w % 2 == 0:
        return img
    out = np.full((h + h % 2, w + w % 2, 3), 255, dtype=np.uint8)
    out[:h, :w] = img
    return out


class _progress:
    """A rich progress bar (or nothing) around frame rendering; yields a tick() callable."""

    def __init__(self, enabled: bool, total: int, label: str):
        self.enabled, self.total, self.label = enabled, total, label
        self.bar = None

    def __enter__(self):
        if not self.enabled:
            return lambda: None
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        console = Console(stderr=True)
        if not console.is_terminal:  # a log file or a pipe: no bar (rich would leave an empty line behind)
            return lambda: None
        self.bar = Progress(TextColumn("{task.description}", markup=False), BarColumn(), MofNCompleteColumn(),
                            TimeRemainingColumn(), transient=True, console=console)
        self.bar.start()
        task = self.bar.add_task(self.label, total=self.total)
        return lambda: self.bar.advance(task)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()
        return False

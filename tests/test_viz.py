"""Visualisation: replayed scans, animation frames and files, the HTML replay's content, the inspector."""

from __future__ import annotations

import dataclasses
import html
import json
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from vulturenav.planners import make_planner
from vulturenav.scenario import load_scenario
from vulturenav.sim import simulate
from vulturenav.viz.animate import AnimationError, animate_episode, check_animation, render_frames
from vulturenav.viz.html import render_html_replay, replay_data, write_html_replay
from vulturenav.viz.inspect import InspectError, inspect_step, plot_inspection
from vulturenav.viz.replay import frames, replay_observations
from vulturenav.world import World


@pytest.fixture(scope="module")
def dyn():
    """The two-moving-obstacles scenario run by AVOA (short, with optimising steps and movers)."""
    scen = load_scenario("paper-dynamic-obstacles")
    return scen, simulate(scen, make_planner("avoa"), seed=0)


@pytest.fixture(scope="module")
def noisy():
    """A small scenario with lidar noise and a random walker: the replay must still be exact."""
    scen = load_scenario({
        "name": "noisy", "world": {"bounds": [0, 0, 12, 12], "dt": 0.5, "max_steps": 40},
        "robot": {"start": [1, 1], "radius": 0.4, "speed": 1.0},
        "sensor": {"range": 4.0, "fov_deg": 180, "beams": 31, "noise_std": 0.05},
        "target": {"position": [11, 11], "tolerance": 0.5},
        "obstacles": [{"type": "circle", "center": [6, 6], "radius": 1.0},
                      {"type": "circle", "center": [4, 8], "radius": 0.5,
                       "motion": {"type": "random_walk", "speed": 0.5}}]})
    return scen, simulate(scen, make_planner("avoa"), seed=5)


def test_replay_reproduces_poses_and_scans(noisy):
    """Feeding the recorded commands to a fresh World gives the same poses (noise and random walk included)."""
    scen, ep = noisy
    obs = list(replay_observations(ep, scen))
    assert len(obs) == ep.steps + 1
    np.testing.assert_array_equal(np.array([o.position for o in obs]), ep.trajectory)
    np.testing.assert_array_equal(np.array([o.target for o in obs]), ep.targets)
    # the scan at step 0 is the one a fresh world shows
    first = World(scen, ep.seed).observe()
    np.testing.assert_array_equal(first.ranges, obs[0].ranges)


def test_frames_carry_candidates_and_the_choice(dyn):
    """Optimising steps carry the evaluated headings and costs; the last instant has no choice."""
    scen, ep = dyn
    fs = list(frames(ep, scen, stride=1))
    assert [f.index for f in fs] == list(range(ep.steps + 1))
    opt = [f for f in fs if f.candidates is not None]
    assert opt, "the episode should have optimising steps"
    for f in opt:
        assert len(f.candidates) == len(f.costs) > 0
        assert f.chosen == pytest.approx(ep.infos[f.index]["heading"])
    assert fs[-1].chosen is None
    assert any(len(f.hits) for f in fs)
    assert fs[10].obstacle_trails.shape == (2, 11, 2)
    strided = [f.index for f in frames(ep, scen, stride=7)]
    assert strided[0] == 0 and strided[-1] == ep.steps and strided[1] == 7


def test_rendered_frames_show_the_scene_and_change(dyn):
    """Frames are RGB images with drawn content, and the robot moves between them."""
    scen, ep = dyn
    imgs = list(render_frames(ep, scen, stride=30, width_px=320))
    assert len(imgs) == len(range(0, ep.steps + 1, 30)) + (ep.steps % 30 != 0)
    a, b = imgs[0], imgs[-1]
    assert a.dtype == np.uint8 and a.shape[2] == 3 and a.shape[1] == 320
    assert (a.reshape(-1, 3) != 255).any(axis=1).mean() > 0.03
    assert (np.abs(a.astype(int) - b.astype(int)).sum(axis=2) > 30).mean() > 0.002


def test_animate_gif_has_frames_at_the_fps(dyn, tmp_path):
    """A GIF with one frame per stride, looping, at the requested frame duration."""
    scen, ep = dyn
    out = animate_episode(ep, scen, tmp_path / "ep.gif", stride=10, fps=5, progress=False, width_px=240)
    with Image.open(out) as im:
        assert im.n_frames == len(range(0, ep.steps + 1, 10)) + (ep.steps % 10 != 0)
        assert im.info["duration"] == 200
        assert im.size[0] == 240


def test_animate_mp4(dyn, tmp_path):
    """An MP4 via imageio-ffmpeg's bundled ffmpeg (skipped without the viz extra)."""
    ffmpeg = pytest.importorskip("imageio_ffmpeg", reason="MP4 needs the viz extra (imageio-ffmpeg)")
    scen, ep = dyn
    out = animate_episode(ep, scen, tmp_path / "ep.mp4", stride=10, fps=10, progress=False, width_px=241)
    assert out.stat().st_size > 1000
    meta = ffmpeg.read_frames(str(out))
    info = next(meta)
    assert info["fps"] == pytest.approx(10) and info["size"][0] == 242  # padded to even width
    assert sum(1 for _ in meta) == len(range(0, ep.steps + 1, 10)) + (ep.steps % 10 != 0)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (a device that is always full)")
def test_mp4_to_a_full_disk_is_an_error_not_wrote(dyn, tmp_path):
    """ffmpeg failing only at the end (a full disk, here /dev/full) is an OSError naming the cause, not success."""
    pytest.importorskip("imageio_ffmpeg", reason="MP4 needs the viz extra (imageio-ffmpeg)")
    scen, ep = dyn
    target = tmp_path / "full.mp4"
    target.symlink_to("/dev/full")
    with pytest.raises(OSError, match="No space left on device"):
        animate_episode(ep, scen, target, stride=100_000, progress=False, width_px=200)  # two frames: ffmpeg fails late
    assert target.is_symlink()  # the user's link is left as it was


@pytest.mark.parametrize("name", ["pipe:1.mp4", "-v.mp4"])
def test_mp4_names_that_ffmpeg_would_read_as_a_protocol_or_an_option_are_files(dyn, tmp_path, monkeypatch, name):
    """A relative path such as 'pipe:1.mp4' or '-v.mp4' is a file name, written like any other."""
    pytest.importorskip("imageio_ffmpeg", reason="MP4 needs the viz extra (imageio-ffmpeg)")
    scen, ep = dyn
    monkeypatch.chdir(tmp_path)
    animate_episode(ep, scen, Path(name), stride=100_000, progress=False, width_px=200)
    assert (tmp_path / name).stat().st_size > 0


def test_animate_rejects_bad_arguments(dyn, tmp_path):
    scen, ep = dyn
    with pytest.raises(AnimationError, match=r"\.gif or \.mp4"):
        animate_episode(ep, scen, tmp_path / "ep.avi", progress=False)
    with pytest.raises(AnimationError, match="fps"):
        animate_episode(ep, scen, tmp_path / "ep.gif", fps=0, progress=False)
    with pytest.raises(AnimationError, match="stride"):
        check_animation(tmp_path / "ep.gif", stride=0)
    assert not (tmp_path / "ep.avi").exists()


def test_html_is_self_contained_with_the_episode_data(dyn, tmp_path):
    """One file, no external resources, the data inline and consistent with the episode."""
    scen, ep = dyn
    path = write_html_replay(ep, scen, tmp_path / "r.html")
    text = path.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text), "external resource referenced"
    assert "http://" not in text and "https://" not in text
    blob = re.search(r'<script id="episode-data" type="application/json">(.*?)</script>', text, re.S).group(1)
    data = json.loads(blob)
    assert len(data["pose"]) == ep.steps + 1 == len(data["hits"]) == len(data["cand"])
    assert data["metrics"]["outcome"] == ep.outcome
    np.testing.assert_allclose(np.array(data["pose"])[:, :2], ep.trajectory, atol=1e-3)
    for c, k in zip(data["cand"], data["cost"]):
        if c is not None:
            assert len(c) == len(k) and min(k) >= -1 and max(k) <= 1
    assert any(0.0 in k for k in data["cost"] if k)  # the best feasible candidate maps to 0
    for tag in ('id="scene"', 'id="slider"', 'id="play"', 'id="speed"', 'id="metrics"'):
        assert tag in text


HOSTILE_TEXT = {  # issue 13's reproductions: names and descriptions that once broke or took over the page
    "placeholder": ("x __DATA__ $data $title ${body}", "<img src=x onerror=alert(1)>"),
    "comment": ("<!--", "<!--<script>"),
    "script-end": ("</script><script>alert(2)</script>", "a </SCRIPT><script>alert(3)</script> map"),
    "line-separators": ("u\u2028v\u2029w", "p\u2028q\u2029r & s > t"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE_TEXT))
def test_html_keeps_hostile_names_and_descriptions_inert(dyn, case):
    """One pass, escaped title, inert JSON: the page's own two script blocks only, the text read back intact."""
    scen, ep = dyn
    name, description = HOSTILE_TEXT[case]
    evil = scen.model_copy(update={"name": name, "description": description})
    ep = dataclasses.replace(ep, scenario=name)  # as if run in the renamed scenario (replays check the name)
    text = render_html_replay(ep, evil)
    assert text.lower().count("<script") == 2 and text.lower().count("</script") == 2
    assert "<img" not in text and "<!--" not in text
    blob = re.search(r'<script id="episode-data" type="application/json">(.*?)</script>', text, re.S).group(1)
    assert not any(c in blob for c in "<>&\u2028\u2029")
    data = json.loads(blob)
    assert data == json.loads(json.dumps(replay_data(ep, evil)))  # the same data, every character intact
    assert data["meta"]["scenario"] == name and data["meta"]["description"] == description
    title = html.escape(f"{name} · {ep.planner} · seed {ep.seed}")
    assert text.count(f"<title>{title}</title>") == 1 and text.count(f'<h1 id="title">{title}</h1>') == 1


def test_inspect_captures_the_optimisation(dyn, tmp_path):
    """The captured cost function reproduces the logged costs; the history is the best so far."""
    scen, ep = dyn
    step = [i for i, info in enumerate(ep.infos) if info and "candidates" in info][2]
    ins = inspect_step(scen, make_planner("avoa"), step=step, seed=0)
    info = ep.infos[step]
    assert ins.mode == info["mode"] and ins.chosen_heading == pytest.approx(ep.commands[step, 0])
    # the recorded samples are the planner's logged candidates, and their costs match
    samples = np.concatenate(ins.samples) + ins.base
    np.testing.assert_allclose(samples, info["candidates"], atol=1e-12)
    np.testing.assert_allclose(np.concatenate(ins.values), info["costs"], rtol=1e-12)
    assert len(ins.samples) == len(ins.history) == 10
    assert np.all(np.diff(ins.history) <= 0) and ins.history[-1] == pytest.approx(ins.best_cost)
    # the optimizer's best is no better than the dense grid's minimum by more than its resolution allows
    assert ins.grid_costs.min() <= ins.best_cost + 1e-2
    fig_path = tmp_path / "ins.png"
    plot_inspection(ins, fig_path)
    with Image.open(fig_path) as im:
        assert im.size[0] > 800


def test_inspect_user_errors(dyn):
    scen, ep = dyn
    straight = [i for i, info in enumerate(ep.infos) if info and info.get("mode") == "straight"][0]
    with pytest.raises(InspectError, match="did not optimise.*optimising steps: "):
        inspect_step(scen, make_planner("avoa"), step=straight)
    with pytest.raises(InspectError, match="steps 0.."):
        inspect_step(scen, make_planner("avoa"), step=10_000)
    with pytest.raises(InspectError, match="no optimizer"):
        inspect_step(scen, make_planner("straight"), step=0)


def test_html_report_inlines_figures_and_formats_tables(tmp_path):
    """Figures as data-URI images (SVG too: its scripts cannot run), None as n/a, no external resources."""
    import matplotlib.pyplot as plt

    from vulturenav.viz.html import write_html_report

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    fig.savefig(tmp_path / "a.png")
    fig.savefig(tmp_path / "b.svg")
    plt.close(fig)
    rows = [{"planner": "avoa", "x": np.float64(1.5), "n": 3, "ok": True, "err": None}]
    page = write_html_report(tmp_path / "r.html", "T <1>", "intro & more", [("Summary", rows)],
                             [tmp_path / "a.png", tmp_path / "b.svg"]).read_text(encoding="utf-8")
    assert "data:image/png;base64," in page and "data:image/svg+xml;base64," in page and "<svg" not in page
    assert "T &lt;1&gt;" in page and "intro &amp; more" in page
    assert ">n/a<" in page and ">1.5<" in page and ">True<" in page
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page)
    (tmp_path / "c.bmp").write_bytes(b"BM")
    with pytest.raises(ValueError, match="cannot inline"):
        write_html_report(tmp_path / "r2.html", "T", figures=[tmp_path / "c.bmp"])


def test_inspect_command(tmp_path):
    """`vulturenav inspect` writes the figure; a step without optimisation is one line, status 2."""
    from typer.testing import CliRunner

    from vulturenav.cli import app

    runner = CliRunner()
    out = tmp_path / "fig.png"
    res = runner.invoke(app, ["inspect", "paper-dynamic-obstacles", "--step", "16", "--planner", "avoa",
                              "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert out.exists() and "wrote" in res.output and "step 16" in res.output
    res = runner.invoke(app, ["inspect", "paper-dynamic-obstacles", "--step", "0", "--out", str(out)])
    assert res.exit_code == 2 and "did not optimise" in res.output
    res = runner.invoke(app, ["inspect", "paper-dynamic-obstacles", "--planner", "dwa"])
    assert res.exit_code == 2 and "no optimizer" in res.output


def test_run_writes_animation_and_html(tmp_path):
    """`vulturenav run --animate/--html` (skipped until cli.py's run command has the options)."""
    from typer.testing import CliRunner

    from vulturenav.cli import app

    runner = CliRunner()
    gif, page = tmp_path / "a.gif", tmp_path / "a.html"
    res = runner.invoke(app, ["run", "paper-dynamic-obstacles", "--animate", str(gif), "--stride", "20",
                              "--fps", "5", "--html", str(page)])
    assert res.exit_code == 0, res.output
    with Image.open(gif) as im:
        assert im.n_frames >= 4
    assert "episode-data" in page.read_text(encoding="utf-8")
    res = runner.invoke(app, ["run", "paper-dynamic-obstacles", "--animate", str(tmp_path / "a.avi")])
    assert res.exit_code == 2 and ".gif or .mp4" in res.output


def test_a_long_episode_animates_at_most_max_frames(dyn, tmp_path, monkeypatch):
    """No frame cap: an episode of 10^6 steps was rendered frame by frame, every GIF frame held in memory."""
    from vulturenav.viz import animate

    for suffix, cap in animate.MAX_FRAMES.items():
        for steps in (1, cap - 1, cap, 10 ** 6):
            s = animate.frame_stride(steps, 1, "a" + suffix)
            n = len(range(0, steps + 1, s)) + (steps % s != 0)  # what viz.replay.frames draws
            assert n <= cap and (s == 1 or len(range(0, steps + 1, s - 1)) + (steps % (s - 1) != 0) > cap)
    scen, ep = dyn
    monkeypatch.setitem(animate.MAX_FRAMES, ".gif", 5)
    out = animate_episode(ep, scen, tmp_path / "ep.gif", stride=1, progress=False, width_px=100)
    with Image.open(out) as im:
        assert im.n_frames == 5
    with pytest.raises(AnimationError, match=r"^width_px must be an integer from 64 to 4096 \(got 100000\)$"):
        animate_episode(ep, scen, tmp_path / "ep.gif", progress=False, width_px=100_000)


def test_an_html_replay_too_long_for_one_page_is_one_line(dyn, tmp_path, monkeypatch):
    """No cap: 10^6 steps of scans went into one page (gigabytes of JSON a browser cannot open)."""
    from vulturenav.viz import html as html_mod

    scen, ep = dyn
    monkeypatch.setattr(html_mod, "MAX_REPLAY_STEPS", ep.steps - 1)
    with pytest.raises(html_mod.ReplayError, match=f"the episode has {ep.steps} steps; an HTML replay holds at most"):
        replay_data(ep, scen)
    monkeypatch.setattr(html_mod, "MAX_REPLAY_STEPS", 10 ** 6)
    monkeypatch.setattr(html_mod, "MAX_REPLAY_VALUES", ep.obstacles.size + 100)  # the obstacles fit, the scans not
    with pytest.raises(html_mod.ReplayError, match=f"exceed {ep.obstacles.size + 100:,} values by step"):
        write_html_replay(ep, scen, tmp_path / "r.html")
    assert not (tmp_path / "r.html").exists()


def test_an_episode_is_not_replayed_in_another_scenario(dyn, tmp_path):
    """An episode of one map drawn on another gave a wrong animation, page or figure without a word."""
    from vulturenav.viz.plot import plot_episodes

    scen, ep = dyn
    other = load_scenario("paper-map2")  # the same start and time step
    for call in (lambda: write_html_replay(ep, other, tmp_path / "r.html"),
                 lambda: animate_episode(ep, other, tmp_path / "a.gif", progress=False),
                 lambda: plot_episodes([ep], other, str(tmp_path / "p.png"))):
        with pytest.raises(ValueError, match="the episode was run in scenario 'paper-dynamic-obstacles'"):
            call()
    with pytest.raises(ValueError, match="at least one episode"):
        plot_episodes([], scen)
    # the same name in another file: the message named no difference ('run in scenario X, not in X')
    moved = scen.model_copy(update={"robot": scen.robot.model_copy(update={"start": (1.25, 2.5)})})
    with pytest.raises(ValueError, match=r"^the episode starts at \(.*\); scenario 'paper-dynamic-obstacles' has "
                                         r"robot.start \(1.25, 2.5\)$"):
        plot_episodes([ep], moved)
    slower = scen.model_copy(update={"world": scen.world.model_copy(update={"dt": 0.25})})
    with pytest.raises(ValueError, match=r"^the episode was run with world.dt 0.5 s; scenario .* has 0.25 s$"):
        write_html_replay(ep, slower, tmp_path / "r.html")
    assert not list(tmp_path.iterdir())


def test_moving_discs_are_one_collection_drawn_where_the_episode_puts_them():
    """An artist per moving disc (a patch and a trail line each) took over a second a frame for 10,000 discs, so a
    600-frame GIF ran for more than 10 minutes (probe10): one collection of discs and one of trails, whatever
    their number, each at the episode's positions in data units."""
    from vulturenav.viz.animate import SceneRenderer

    spec = {"name": "crowd", "world": {"bounds": [0, 0, 100, 100], "dt": 0.5, "max_steps": 3},
            "robot": {"start": [1, 1]}, "target": {"position": [99, 99]},
            "obstacles": [{"type": "random_circles", "count": 500, "radius": [0.2, 0.6],
                           "region": [20, 20, 80, 80], "speed": [1, 1]}]}
    scen = load_scenario(spec)
    ep = simulate(scen, make_planner("straight"), seed=0)
    renderer = SceneRenderer(World(scen, 0))
    try:
        lines, patches, collections = len(renderer.ax.lines), len(renderer.ax.patches), len(renderer.ax.collections)
        assert lines < 10 and patches < 5 and collections < 10  # not one per disc
        last = list(frames(ep, scen))[-1]
        renderer.draw(last)
        np.testing.assert_array_equal(renderer.movers.get_offsets(), ep.obstacles[-1])
        np.testing.assert_allclose(renderer.movers._widths, ep.obstacle_radii)  # half-widths, in metres
        assert len(renderer.trails.get_segments()) == 500
        assert (len(renderer.ax.lines), len(renderer.ax.patches), len(renderer.ax.collections)) == (
            lines, patches, collections)
    finally:
        renderer.close()


def test_the_static_map_is_a_few_collections_whatever_its_number_of_obstacles():
    """An animation draws the map again every frame: 10,000 static discs or walls as one patch each made every
    frame slow (probe10). Discs and polygons are one collection each, in data units."""
    import matplotlib.pyplot as plt

    from vulturenav.viz.plot import draw_static_map

    obstacles = [{"type": "circle", "center": [2 + i % 30, 2 + i // 30], "radius": 0.2} for i in range(300)]
    obstacles += [{"type": "wall", "from": [40, 2 + i], "to": [45, 2 + i], "thickness": 0.1} for i in range(30)]
    scen = load_scenario({"name": "many", "world": {"bounds": [0, 0, 50, 50]}, "robot": {"start": [48, 48]},
                          "target": {"position": [48, 1]}, "obstacles": obstacles})
    fig, ax = plt.subplots()
    try:
        draw_static_map(ax, World(scen, 0))
        assert len(ax.patches) == 1 and len(ax.collections) == 2  # the bounds, the walls, the discs
        walls, discs = ax.collections
        assert len(walls.get_paths()) == 30
        np.testing.assert_array_equal(discs.get_offsets(), [o["center"] for o in obstacles[:300]])
    finally:
        plt.close(fig)

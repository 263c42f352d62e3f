"""A Gymnasium environment on the vulturenav simulator: ``vulturenav/UnknownNav-v0``.

``import vulturenav.gym`` registers it; then ``gymnasium.make("vulturenav/UnknownNav-v0",
scenario="paper-map3")``. Without the import, ``gymnasium.make("vulturenav.gym:vulturenav/UnknownNav-v0")``
imports the module itself. Needs the optional extra: ``pip install "vulturenav[gym]"``.

Observation (float32): the lidar ranges (beams,), the target vector in the robot frame (2,: ahead,
left), and the previous command (heading change in rad, speed fraction). Action (float64): the
heading change (rad) relative to the current heading, and with ``speed_control=True`` also a speed
fraction in [0, 1]; an action of another shape, of other than integers or floats (booleans, complex
numbers, dates, objects), or with a NaN or an infinity in it, is a ValueError naming the problem (finite values beyond the bounds are clipped to them). Reward: progress towards the target (m) minus ``time_penalty`` per step, plus
``reach_bonus`` on reaching and minus ``collision_penalty`` on a collision. Episodes end on reaching
or colliding (terminated) or after the scenario's ``max_steps`` (truncated). See docs/gym.md.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from vulturenav import scenario as sc
from vulturenav.core import Command, Observation
from vulturenav.angles import wrap_angle
from vulturenav.world import World
from vulturenav.safe_yaml import short_repr

ENV_ID = "vulturenav/UnknownNav-v0"
MAX_RENDER_WIDTH = 4096  # pixels of a rendered frame's width


class UnknownNavEnv(gymnasium.Env):
    """Navigate to the target in an unknown scenario, seeing only the lidar and the target vector."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, scenario: "str | sc.Scenario" = "paper-map3", render_mode: str | None = None,
                 max_steps: int | None = None, speed_control: bool = False, time_penalty: float = 0.01,
                 collision_penalty: float = 10.0, reach_bonus: float = 10.0, render_width: int = 480):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None (got {render_mode!r})")
        if max_steps is not None:
            max_steps = _positive_int("max_steps", max_steps)
        render_width = _positive_int("render_width", render_width)
        if render_width > MAX_RENDER_WIDTH:  # the figure is width x ~width pixels of RGB: 10^6 asks for terabytes
            raise ValueError(f"render_width must be at most {MAX_RENDER_WIDTH} pixels (got {render_width})")
        if not isinstance(speed_control, (bool, np.bool_)):  # bool("false") is True
            raise ValueError(f"speed_control must be True or False (got {speed_control!r})")
        for name, value in (("time_penalty", time_penalty), ("collision_penalty", collision_penalty),
                            ("reach_bonus", reach_bonus)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number (got {value!r})")
        self.scenario = scenario if isinstance(scenario, sc.Scenario) else sc.load_scenario(scenario)
        self.render_mode = render_mode
        self.speed_control = bool(speed_control)
        self.time_penalty = float(time_penalty)
        self.collision_penalty, self.reach_bonus = float(collision_penalty), float(reach_bonus)
        self.render_width = render_width
        probe = World(self.scenario, 0)
        self.max_steps = probe.max_steps if max_steps is None else max_steps
        if self.max_steps > sc.MAX_STEPS:  # an episode keeps its path and the obstacles' (for render): bounded
            raise ValueError(f"max_steps must be at most {sc.MAX_STEPS:,}, as in scenario files (got {max_steps!r})")
        too_many = sc.mover_steps_problem(self.scenario, self.max_steps)
        if too_many:
            raise ValueError(f"max_steps: {too_many}")
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / probe.dt))}
        self.max_delta = math.pi if probe.max_turn_rate is None else min(math.pi, probe.max_turn_rate * probe.dt)
        x0, y0, x1, y1 = probe.bounds
        diag = float(math.hypot(x1 - x0, y1 - y0))
        beams, rng_max = probe.sensor_spec.beams, probe.sensor_spec.range
        low = np.concatenate((np.zeros(beams), [-diag, -diag, -self.max_delta, 0.0])).astype(np.float32)
        high = np.concatenate((np.full(beams, rng_max), [diag, diag, self.max_delta, 1.0])).astype(np.float32)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        if self.speed_control:
            self.action_space = spaces.Box(np.array([-self.max_delta, 0.0]), np.array([self.max_delta, 1.0]),
                                           dtype=np.float64)
        else:
            self.action_space = spaces.Box(-self.max_delta, self.max_delta, shape=(1,), dtype=np.float64)
        self.world: World | None = None
        self.observation: Observation | None = None  # the planner-facing Observation of the current state
        self._renderer = None
        self._path: list[np.ndarray] = []

    # ------------------------------------------------------------------ API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode on ``World(scenario, seed)``; without a seed, one is drawn from ``np_random``."""
        if options:  # none is defined: a typo or another environment's option would be ignored silently
            raise ValueError(f"reset() takes no options in {ENV_ID} (got {options!r}); see docs/gym.md")
        super().reset(seed=seed)
        episode_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))
        self.world = World(self.scenario, episode_seed)
        self.episode_seed = episode_seed
        self._prev = (0.0, 1.0)
        self._dist = self._distance()
        self._done = False
        self._path = [self.world.position.copy()]
        self._history = {"targets": [self.world.target_position.copy()], "movers": [self.world.moving_positions()]}
        self.observation = self.world.observe()
        return self._obs(), self._info(None)

    def step(self, action):
        """Turn by the action's heading change, move one step (Eqs. 1-2), and score the progress."""
        if self.world is None:
            raise RuntimeError("step() called before reset()")
        if self._done:
            raise RuntimeError("step() called after the episode ended; call reset()")
        a = self._check_action(action)
        delta = float(np.clip(a[0], -self.max_delta, self.max_delta))
        frac = float(np.clip(a[1], 0.0, 1.0)) if self.speed_control else 1.0
        w = self.world
        heading = float(wrap_angle(w.heading + delta))
        event = w.advance(Command(heading=heading, speed=None if frac == 1.0 else frac * w.speed))
        self._prev = (delta, frac)
        dist = self._distance()
        reward = (self._dist - dist) - self.time_penalty
        self._dist = dist
        outcome = None
        if event is not None:
            outcome = event.kind
            reward += self.reach_bonus if event.kind == "reached" else -self.collision_penalty
        terminated = outcome is not None
        truncated = not terminated and w.step_count >= self.max_steps
        if truncated and dist <= w.tolerance:  # as simulate(): ended within tolerance counts as reached
            outcome, terminated, truncated = "reached", True, False
        if terminated or truncated:
            self._done = True
        self._path.append(w.position.copy())
        self._history["targets"].append(w.target_position.copy())
        self._history["movers"].append(w.moving_positions())
        self.observation = w.observe()
        info = self._info(outcome or ("timeout" if truncated else None))
        if event is not None and event.detail:
            info["detail"] = event.detail
        if event is not None and event.collision is not None:
            info["collision"] = event.collision  # what was hit, and whether it was avoidable
        return self._obs(), float(reward), terminated, truncated, info

    def render(self):
        """An RGB array of the scene (the same drawing as the animations); None without render_mode."""
        if self.render_mode != "rgb_array" or self.world is None:
            return None
        from vulturenav.viz.animate import SceneRenderer
        from vulturenav.viz.replay import Frame

        if self._renderer is None:
            self._renderer = SceneRenderer(World(self.scenario, self.episode_seed), width_px=self.render_width,
                                           title=self.scenario.name, legend=False)
        w, lo = self.world, max(0, len(self._path) - 20)
        movers = np.array(self._history["movers"][lo:], dtype=float).reshape(len(self._path) - lo, -1, 2)
        frame = Frame(index=w.step_count, t=w.t, pose=np.array([*w.position, w.heading]),
                      path=np.array(self._path), target=w.target_position,
                      target_trail=np.array(self._history["targets"][lo:]), obstacles=w.moving_positions(),
                      obstacle_trails=movers.transpose(1, 0, 2), hits=self.observation.points,
                      candidates=None, costs=None, chosen=None, mode="")
        self._renderer.draw(frame)
        return self._renderer.rgb()

    def close(self):
        """Release the render figure."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ helpers
    def _check_action(self, action) -> np.ndarray:
        """The action as a float64 array of the action space's shape; ValueError naming what is wrong."""
        shape = self.action_space.shape
        what = "[heading change (rad), speed fraction]" if self.speed_control else "[heading change (rad)]"
        if action is None:
            raise ValueError(f"action is None; expected an array of shape {shape}: {what}")
        try:
            raw = np.asarray(action)
        except (TypeError, ValueError):  # a ragged list
            raise ValueError(f"action must be numbers of shape {shape}: {what} (got {short_repr(action)})") from None
        if raw.dtype.kind not in "iuf":  # complex (its imaginary part dropped), bool (True: 1 rad), dates, objects
            raise ValueError(f"action must be real numbers of shape {shape}: {what} (got {raw.dtype} values: "
                             f"{short_repr(action)})")
        a = raw.astype(np.float64)
        if a.shape != shape:
            raise ValueError(f"action must have shape {shape}: {what} (got shape {a.shape}: {short_repr(action)})")
        if not np.isfinite(a).all():  # None inside an array becomes NaN
            raise ValueError(f"action must be finite: {what} (got {short_repr(action)})")
        return a

    def heading_change(self, heading: float) -> float:
        """The action that turns the robot to the world ``heading`` (e.g. a planner's Command.heading)."""
        return float(wrap_angle(heading - self.world.heading))

    def _distance(self) -> float:
        return float(np.hypot(*(self.world.position - self.world.target_position)))

    def _obs(self) -> np.ndarray:
        o = self.observation
        d = o.target - o.position
        c, s = math.cos(o.heading), math.sin(o.heading)
        local = (c * d[0] + s * d[1], -s * d[0] + c * d[1])  # target in the robot frame: ahead, left
        vec = np.concatenate((o.ranges, local, self._prev))
        return np.clip(vec, self.observation_space.low, self.observation_space.high).astype(np.float32)

    def _info(self, outcome: str | None) -> dict[str, Any]:
        w = self.world
        info = {"seed": self.episode_seed, "step": w.step_count, "t": float(w.t), "distance": self._dist,
                "position": w.position.copy(), "heading": float(w.heading)}
        if outcome is not None:
            info["outcome"] = outcome
        return info


def _positive_int(name: str, value) -> int:
    """``value`` as an int >= 1; ValueError naming ``name`` otherwise (bools and fractions refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a whole number >= 1 (got {value!r})")
    return int(value)


def register() -> None:
    """Register ``vulturenav/UnknownNav-v0`` with Gymnasium (idempotent)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="vulturenav.gym:UnknownNavEnv")


register()

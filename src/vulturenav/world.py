"""The world of one episode: obstacles and target in motion, the robot's kinematics, events.

``World.build(scenario, seed)`` draws the random parts from the seed; ``world.observe()`` gives
the planner its Observation; ``world.advance(command)`` moves the robot by the seed paper's
Eqs. 1–2, moves obstacles and target, and checks contact continuously over the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vulturenav import geometry as geo
from vulturenav import scenario as sc
from vulturenav.core import Command, Observation, SensorSpec, Task
from vulturenav.motion import MOVING_KINDS, build_group
from vulturenav.sensor import Lidar


def wrap_angle(a):
    """Wrap angles to [-π, π)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class StepEvent:
    """What ended a step early: 'reached' or 'collision', with the fraction of the step done."""

    kind: str
    fraction: float
    detail: str = ""


class _Movers:
    """All moving discs (obstacles, or the target) grouped by motion type, in a fixed order."""

    def __init__(self, items, bounds, rng):
        self.groups, order = [], []
        for kind in MOVING_KINDS:
            idx = [i for i, (_, _, m) in enumerate(items) if m.type == kind]
            if idx:
                self.groups.append(build_group(kind, [items[i] for i in idx], bounds, rng))
                order.extend(idx)
        self.inverse = np.argsort(np.array(order, dtype=int)) if order else np.zeros(0, dtype=int)
        self.radius = np.array([r for _, r, _ in items], dtype=float)

    def positions(self) -> np.ndarray:
        """Positions (k, 2) in the order the items were given."""
        if not self.groups:
            return np.zeros((0, 2))
        return np.concatenate([g.pos for g in self.groups])[self.inverse]

    def velocities(self) -> np.ndarray:
        """Velocities (k, 2) in the order the items were given."""
        if not self.groups:
            return np.zeros((0, 2))
        return np.concatenate([g.velocity() for g in self.groups])[self.inverse]

    def advance(self, dt: float, rng: np.random.Generator) -> None:
        """Advance every group by dt."""
        for g in self.groups:
            g.advance(dt, rng)


class World:
    """Obstacles, target and robot of one episode, with their own random generators."""

    def __init__(self, scenario: sc.Scenario, seed: int = 0):
        self.scenario = scenario
        self.seed = int(seed)
        world_ss, sensor_ss, planner_ss = np.random.SeedSequence(self.seed).spawn(3)
        self.rng = np.random.default_rng(world_ss)
        self.planner_rng = np.random.default_rng(planner_ss)
        spec = scenario.world
        self.bounds = tuple(float(b) for b in spec.bounds)
        self.dt = float(spec.dt)
        self.max_steps = int(spec.max_steps)
        r = scenario.robot
        self.radius, self.speed = float(r.radius), float(r.speed)
        self.max_turn_rate = None if r.max_turn_rate is None else float(r.max_turn_rate)
        self._position = np.array(r.start, dtype=float)
        tgt = np.array(scenario.target.position, dtype=float)
        d = tgt - self.position
        self.heading = float(r.heading) if r.heading is not None else math.atan2(d[1], d[0])
        self.tolerance = float(scenario.target.tolerance)
        self.t, self.step_count = 0.0, 0
        s = scenario.sensor
        self.sensor_spec = SensorSpec(float(s.range), float(s.fov_deg), int(s.beams), float(s.noise_std))
        self.lidar = Lidar(self.sensor_spec, np.random.default_rng(sensor_ss))
        self._build_obstacles()
        self.target = _Movers([(tgt, 0.0, scenario.target.motion)], self.bounds, self.rng)
        self._target_static = scenario.target.motion.type == "static"
        self._target_pos = tgt

    # ----------------------------------------------------------------------------- building
    def _build_obstacles(self) -> None:
        """Split the scenario's obstacles into static shapes and moving discs; draw random circles."""
        static_circles, polygons, moving = [], [], []
        for index, ob in enumerate(self.scenario.obstacles):
            if ob.type == "circle":
                item = (np.array(ob.center, dtype=float), float(ob.radius), ob.motion)
                (static_circles.append((*ob.center, ob.radius)) if ob.motion.type == "static" else moving.append(item))
            elif ob.type == "polygon":
                polygons.append(np.array(ob.points, dtype=float))
            elif ob.type == "wall":
                polygons.append(geo.wall_polygon(ob.start, ob.end, ob.thickness))
            elif ob.type == "random_circles":
                for c, rad, vel in self._draw_random_circles(ob, index):
                    if np.any(vel):
                        moving.append((c, rad, sc.LinearMotion(type="linear", velocity=tuple(vel), bounce=True)))
                    else:
                        static_circles.append((c[0], c[1], rad))
        self.static = geo.Shapes.from_parts(static_circles, polygons)
        self.movers = _Movers(moving, self.bounds, self.rng)
        self._moving = np.column_stack((self.movers.positions(), self.movers.radius))
        self.polygons = polygons
        self.position = self._position  # fills the edge-distance cache

    def _draw_random_circles(self, ob: sc.RandomCircles, index: int):
        """Draw ``ob.count`` circles in the region, never on the start or the target (rejection).

        When 1000 draws of a disc all fall too close to the start or the target (the free part of
        the region is a sliver), the disc gets the smallest radius and the centre of the free part
        (``scenario.random_circles_room``) nearest to a uniform draw in the region.
        """
        x0, y0, x1, y1 = ob.region
        start = np.array(self.scenario.robot.start, dtype=float)
        target = np.array(sc.initial_position(self.scenario.target.position, self.scenario.target.motion), dtype=float)
        clear = sc.random_circles_keep_out(self.scenario)
        room = None
        out = []
        lo = np.array([ob.radius[0], x0, y0])
        span = np.array([ob.radius[1], x1, y1]) - lo
        for _ in range(ob.count):
            found = self._first_clear_draw(lo, span, start, target, clear, attempts=1000)
            if found is not None:
                rad, c = found
            else:
                room = sc.random_circles_room(ob, self.scenario) if room is None else room
                rad, c = ob.radius[0], self._nearest_in(room, self.rng.uniform((x0, y0), (x1, y1)), index)
            speed = self.rng.uniform(*ob.speed)
            ang = self.rng.uniform(-np.pi, np.pi)
            out.append((c, rad, speed * np.array([math.cos(ang), math.sin(ang)])))
        return out

    def _first_clear_draw(self, lo, span, start, target, clear: float, attempts: int):
        """The first of up to ``attempts`` draws (radius, centre) clear of start and target, or None.

        The same numbers as drawing ``rng.uniform(*radius)`` then ``rng.uniform(region corners)``
        until one is clear: draws are made in growing batches, then the generator is put back and
        moved on by exactly the draws used, so the stream does not depend on the batching.
        """
        done, size = 0, 4
        while done < attempts:
            size = min(size, attempts - done)
            state = self.rng.bit_generator.state
            u = lo + span * self.rng.random((size, 3))  # = rng.uniform, three doubles per attempt
            ok = (np.hypot(u[:, 1] - start[0], u[:, 2] - start[1]) > u[:, 0] + clear) & (
                np.hypot(u[:, 1] - target[0], u[:, 2] - target[1]) > u[:, 0] + clear
            )
            if ok.any():
                k = int(np.argmax(ok))
                self.rng.bit_generator.state = state
                self.rng.random(3 * (k + 1))
                return float(u[k, 0]), u[k, 1:].copy()
            done, size = done + size, size * 4
        return None

    def _nearest_in(self, room, point: np.ndarray, index: int) -> np.ndarray:
        """The point of ``room`` (a shapely geometry) nearest to ``point``; a one-line error when it is empty."""
        import shapely
        from shapely.ops import nearest_points

        if room.is_empty:  # only for a Scenario built without validation (model_construct)
            raise sc.ScenarioError(
                self.scenario.name, f"obstacles[{index}].region",
                "no room for a random circle away from the start and the target",
            )
        nearest = nearest_points(room, shapely.Point(point))[0]
        return np.array([nearest.x, nearest.y])

    # ----------------------------------------------------------------------------- queries
    @property
    def position(self) -> np.ndarray:
        """The robot's position (2,)."""
        return self._position

    @position.setter
    def position(self, value) -> None:
        self._position = np.asarray(value, dtype=float)
        self._edge_dist = self.static.edge_distance(self._position)  # reused by scan, clearance, contact

    def task(self) -> Task:
        """What the planner may know before it starts."""
        return Task(
            start=self.position.copy(), heading=self.heading, target=self.target_position.copy(),
            target_tolerance=self.tolerance, robot_radius=self.radius, speed=self.speed, dt=self.dt,
            max_turn_rate=self.max_turn_rate, bounds=self.bounds, sensor=self.sensor_spec,
            max_steps=self.max_steps, seed=self.seed,
        )

    @property
    def target_position(self) -> np.ndarray:
        """The target's current position (2,)."""
        return self._target_pos if self._target_static else self.target.positions()[0]

    def moving_circles(self) -> np.ndarray:
        """Moving obstacles as rows (x, y, r) at the current time."""
        return self._moving

    def shapes(self) -> geo.Shapes:
        """Every obstacle at the current time."""
        if not len(self.movers.radius):
            return self.static
        return self.static.with_circles(np.vstack((self.static.circles, self.moving_circles())))

    def clearance(self, shapes: geo.Shapes | None = None) -> float:
        """True distance from the robot's surface to the nearest obstacle surface (negative if overlapping)."""
        shapes = self.shapes() if shapes is None else shapes
        if self.step_count == 0 and shapes.n_polygons:  # the robot cannot enter a polygon later unseen
            return float(geo.distance_to_shapes(self.position[None, :], shapes)[0]) - self.radius
        return geo.surface_distance(self.position, shapes, self._edge_dist) - self.radius

    def observe(self, shapes: geo.Shapes | None = None) -> Observation:
        """Scan and package what the robot perceives now."""
        shapes = self.shapes() if shapes is None else shapes
        angles, ranges, hit = self.lidar.scan(shapes, self.position, self.heading, self._edge_dist)
        return Observation(
            step=self.step_count, t=self.t, position=self.position.copy(), heading=self.heading,
            angles=angles, ranges=ranges, hit=hit, target=self.target_position.copy(),
        )

    # ----------------------------------------------------------------------------- stepping
    def _turn(self, heading: float) -> float:
        """The heading actually taken: the command, limited by max_turn_rate."""
        if self.max_turn_rate is None:
            return float(wrap_angle(heading))
        delta = float(wrap_angle(heading - self.heading))
        lim = self.max_turn_rate * self.dt
        return float(wrap_angle(self.heading + max(-lim, min(lim, delta))))

    def advance(self, command: Command) -> StepEvent | None:
        """Move robot (Eqs. 1–2), obstacles and target by one step; return the event that ended it, if any."""
        if not math.isfinite(command.heading):
            raise ValueError(f"planner returned a non-finite heading {command.heading!r}")
        heading = self._turn(command.heading)
        v = self.speed if command.speed is None else max(0.0, min(self.speed, float(command.speed)))
        p0 = self.position
        p1 = p0 + v * self.dt * np.array([math.cos(heading), math.sin(heading)])  # Eqs. 1–2

        moving0 = self._moving
        g0 = self.target_position.copy()
        if len(moving0):
            self.movers.advance(self.dt, self.rng)
            self._moving = np.column_stack((self.movers.positions(), self.movers.radius))
        if not self._target_static:
            self.target.advance(self.dt, self.rng)
        moving1 = self._moving
        g1 = self.target_position

        s_reach = _reach_fraction(p0, p1, g0, g1, self.tolerance)
        s_hit, detail = self._contact(p0, p1, moving0, moving1)
        event = None
        frac = 1.0
        if s_reach <= s_hit and s_reach <= 1.0:
            frac, event = s_reach, StepEvent("reached", s_reach)
        elif s_hit <= 1.0:
            frac, event = s_hit, StepEvent("collision", s_hit, detail)
        self.position = p0 + frac * (p1 - p0)
        if event is not None:  # the episode ends mid-step: freeze everything at that instant
            self._moving = moving0 + frac * (moving1 - moving0)
            self._target_static, self._target_pos = True, g0 + frac * (g1 - g0)
        self.heading = heading
        self.t += self.dt * frac  # a shortened last step takes its share of dt only
        self.step_count += 1
        return event

    def _contact(self, p0, p1, moving0, moving1) -> tuple[float, str]:
        """First contact fraction over the step with static shapes, moving discs and the bounds."""
        s_static = geo.swept_disc_contact(p0, p1, self.radius, self.static, edge_dist0=self._edge_dist)
        s_moving = np.inf
        if len(moving0):
            s_moving = geo.swept_circles_contact(p0, p1 - p0, self.radius, moving0, moving1)
        s_bounds = geo.bounds_contact(p0, p1, self.radius, self.bounds)
        s = min(s_static, s_moving, s_bounds)
        if s == np.inf:
            return s, ""
        kind = "static obstacle" if s == s_static else ("moving obstacle" if s == s_moving else "world bounds")
        return s, kind


def _reach_fraction(p0, p1, g0, g1, tol: float) -> float:
    """Fraction of the step at which the robot reaches the (moving) target, inf if not in this step.

    The robot reaches the target at the closest approach of its motion relative to the target,
    when that approach lies within this step and within ``tol``; it stops there, so a robot
    heading straight at the target lands on it exactly (the last step is shortened). A closest
    approach beyond the step's end is left to the next step, which comes closer still.
    """
    qx, qy = float(p0[0] - g0[0]), float(p0[1] - g0[1])  # plain floats: two coordinates
    wx, wy = float(p1[0] - p0[0] - (g1[0] - g0[0])), float(p1[1] - p0[1] - (g1[1] - g0[1]))
    ww = wx * wx + wy * wy
    s = 0.0 if ww < 1e-18 else max(0.0, -(qx * wx + qy * wy) / ww)
    if s > 1.0:
        return math.inf
    return s if math.hypot(qx + s * wx, qy + s * wy) <= tol + 1e-12 else math.inf

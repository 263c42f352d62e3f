"""The world of one episode: obstacles and target in motion, the robot's kinematics, events.

``World(scenario, seed)`` draws the random parts from the seed; ``world.observe()`` gives
the planner its Observation; ``world.advance(command)`` moves the robot by the seed paper's
Eqs. 1–2, moves obstacles and target, and checks contact continuously over the step. A collision
is classified here, where the truth is known: what was hit, and whether it was avoidable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vulturenav import geometry as geo
from vulturenav import scenario as sc
from vulturenav.angles import wrap_angle  # noqa: F401  (also re-exported: vulturenav.world.wrap_angle)
from vulturenav.core import Collision, Command, Observation, SensorSpec, Task
from vulturenav.motion import MOVING_KINDS, build_group
from vulturenav.sensor import Lidar


@dataclass(frozen=True)
class StepEvent:
    """What ended a step early: 'reached' or 'collision', with the fraction of the step done."""

    kind: str
    fraction: float
    detail: str = ""
    collision: Collision | None = None  # set for a collision: what was hit, and whether it was avoidable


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


CONTROL_FAN = 73  # headings of the control set that judges a collision avoidable (5° apart over a full turn)


class World:
    """Obstacles, target and robot of one episode, with their own random generators."""

    def __init__(self, scenario: sc.Scenario, seed: int = 0):
        if not isinstance(scenario, sc.Scenario):  # a name or a dict was an AttributeError deep inside
            raise TypeError(f"scenario: expected a Scenario (e.g. load_scenario('paper-map3')), got "
                            f"{type(scenario).__name__}")
        if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed: must be an integer >= 0 (got {sc.short_repr(seed)})")  # int(1.7) was 1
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
        static_circles, polygons, moving, grid, walls = [], [], [], None, []
        sources = ([], [], [])  # index in scenario.obstacles of each static circle, polygon and mover
        for index, ob in enumerate(self.scenario.obstacles):
            counts = len(static_circles), len(polygons), len(moving)
            if ob.type == "circle":
                item = (np.array(ob.center, dtype=float), float(ob.radius), ob.motion)
                (static_circles.append((*ob.center, ob.radius)) if ob.motion.type == "static" else moving.append(item))
            elif ob.type == "polygon":
                polygons.append(np.array(ob.points, dtype=float))
            elif ob.type == "wall":  # its rectangle below, all walls in one vectorised pass
                walls.append((len(polygons), ob.start, ob.end, ob.thickness))
                polygons.append(None)
            elif ob.type == "occupancy_grid":  # at most one per scenario (validated); loaded once, cached
                from vulturenav.gridmap import load_obstacle

                grid = load_obstacle(ob)
            elif ob.type == "random_circles":
                for c, rad, vel in self._draw_random_circles(ob, index):
                    if np.any(vel):
                        moving.append((c, rad, sc.LinearMotion(type="linear", velocity=tuple(vel), bounce=True)))
                    else:
                        static_circles.append((c[0], c[1], rad))
            for src, parts, n in zip(sources, (static_circles, polygons, moving), counts):
                src.extend([index] * (len(parts) - n))
        if walls:
            at, starts, ends, thickness = zip(*walls)
            for k, rect in zip(at, geo.wall_polygons(starts, ends, thickness)):
                polygons[k] = rect
        self._circle_source, self._polygon_source, self._mover_source = (np.array(s, dtype=int) for s in sources)
        self.static = geo.Shapes.from_parts(static_circles, polygons, grid)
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

    def moving_positions(self) -> np.ndarray:
        """Centres (k, 2) of the moving obstacles now: at the event's instant once a step ended early."""
        return self._moving[:, :2].copy()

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

        frac, kind, hit = self._step_outcome(p0, p1, moving0, moving1, g0, g1)
        event = None
        if kind == "collision":
            collision = self._collision(hit, frac, p0, p1, moving0, moving1, g0, g1)
            event = StepEvent(kind, frac, collision.describe(), collision)
        elif kind == "reached":
            event = StepEvent(kind, frac)
        self.position = p0 + frac * (p1 - p0)
        if event is not None:  # the episode ends mid-step: freeze everything at that instant
            self._moving = moving0 + frac * (moving1 - moving0)
            self._target_static, self._target_pos = True, g0 + frac * (g1 - g0)
        self.heading = heading
        self.t += self.dt * frac  # a shortened last step takes its share of dt only
        self.step_count += 1
        return event

    def _step_outcome(self, p0, p1, moving0, moving1, g0, g1) -> tuple[float, str | None, str]:
        """(fraction done, 'reached' / 'collision' / None, what was hit) of the robot's step p0 → p1.

        The obstacles move moving0 → moving1 and the target g0 → g1 over the step; whichever
        event comes first ends it (reaching wins a tie).
        """
        s_reach = _reach_fraction(p0, p1, g0, g1, self.tolerance)
        s_hit, hit = self._contact(p0, p1, moving0, moving1)
        if s_reach <= s_hit and s_reach <= 1.0:
            return s_reach, "reached", ""
        if s_hit <= 1.0:
            return s_hit, "collision", hit
        return 1.0, None, ""

    def _collision(self, kind, frac, p0, p1, moving0, moving1, g0, g1) -> Collision:
        """Classify the contact at ``frac`` of the step p0 → p1: the obstacle hit, its speed, avoidable or not."""
        contact = p0 + frac * (p1 - p0)
        index, speed = None, 0.0
        if kind == "static":
            index = self._static_obstacle_at(contact)
        elif kind == "moving":  # the disc whose surface is nearest at the instant of contact
            at = moving0 + frac * (moving1 - moving0)
            j = int(np.argmin(np.hypot(*(at[:, :2] - contact).T) - at[:, 2]))
            index, speed = int(self._mover_source[j]), float(np.hypot(*(moving1[j, :2] - moving0[j, :2]))) / self.dt
        if index is not None:
            what = self.scenario.obstacles[index].type
        else:
            what = self._bounds_side(contact) if kind == "bounds" else "unknown"
        return Collision(step=self.step_count + 1, t=self.t + frac * self.dt, kind=kind, obstacle=index,
                         type=what, speed=speed,  # touching at the step's start (frac 0): nothing could help
                         avoidable=bool(frac > 0 and self._avoidable(p0, moving0, moving1, g0, g1)))

    def _static_obstacle_at(self, point) -> int | None:
        """Index in scenario.obstacles of the static circle or polygon the robot at ``point`` touches (None if none)."""
        best, index = np.inf, None
        circles = self.static.circles
        if len(circles):
            gap = np.hypot(circles[:, 0] - point[0], circles[:, 1] - point[1]) - circles[:, 2]
            j = int(np.argmin(gap))
            best, index = gap[j], int(self._circle_source[j])
        if self.static.n_polygons:
            dist = self.static.edge_distance(point)
            j = int(np.argmin(dist))
            if dist[j] < best:
                best, index = dist[j], int(self._polygon_source[self.static.owner[j]])
        if self.static.grid is not None:
            gap = float(self.static.grid.signed_distance(point)[0])
            if gap < best:
                best, index = gap, next(i for i, ob in enumerate(self.scenario.obstacles) if ob.type == "occupancy_grid")
        return index if best <= self.radius + 1e-6 else None  # a kind of static shape not listed here

    def _bounds_side(self, point) -> str:
        """The side of the world's bounds ('x_min', 'y_min', 'x_max', 'y_max') nearest to the robot's disc."""
        x0, y0, x1, y1 = self.bounds
        r = self.radius
        slack = {"x_min": point[0] - r - x0, "y_min": point[1] - r - y0,
                 "x_max": x1 - r - point[0], "y_max": y1 - r - point[1]}
        return min(slack, key=slack.get)

    def _avoidable(self, p0, moving0, moving1, g0, g1) -> bool:
        """Whether stopping, or a heading of the fan at full speed, has no contact over the step from p0.

        The fan spans the headings the robot can take in one step (all of them, or ± max_turn_rate·dt),
        ``CONTROL_FAN`` of them evenly; the obstacles and target move as they truly do. Reaching the
        target before any contact also avoids the collision.
        """
        lim = math.pi if self.max_turn_rate is None else min(math.pi, self.max_turn_rate * self.dt)
        headings = self.heading + np.linspace(-lim, lim, CONTROL_FAN)
        reach = self.speed * self.dt
        ends = [p0, *(p0 + reach * np.array([math.cos(h), math.sin(h)]) for h in headings)]  # Eqs. 1–2
        return any(self._step_outcome(p0, p1, moving0, moving1, g0, g1)[1] != "collision" for p1 in ends)

    def _contact(self, p0, p1, moving0, moving1) -> tuple[float, str]:
        """First contact fraction over the step with static shapes, moving discs and the bounds, and its kind."""
        s_static = geo.swept_disc_contact(p0, p1, self.radius, self.static, edge_dist0=self._edge_dist)
        s_moving = np.inf
        if len(moving0):
            s_moving = geo.swept_circles_contact(p0, p1 - p0, self.radius, moving0, moving1)
        s_bounds = geo.bounds_contact(p0, p1, self.radius, self.bounds)
        s = min(s_static, s_moving, s_bounds)
        if s == np.inf:
            return s, ""
        return s, ("static" if s == s_static else ("moving" if s == s_moving else "bounds"))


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

"""Geometry against an independent oracle: shapely for polygons and walls, closed forms for circles."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

from vulturenav import geometry as geo

coord = st.floats(-20, 20, allow_nan=False)


def star_polygon(rng: np.random.Generator, centre, n: int) -> np.ndarray:
    """A random simple (star-shaped, possibly non-convex) polygon around ``centre``."""
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    rad = rng.uniform(1.0, 4.0, n)
    return np.asarray(centre) + np.column_stack((rad * np.cos(ang), rad * np.sin(ang)))


def random_scene(seed: int):
    """Two star polygons and one thick wall at random places."""
    rng = np.random.default_rng(seed)
    polys = [star_polygon(rng, rng.uniform(-12, 12, 2), int(rng.integers(3, 9))) for _ in range(2)]
    a, b = rng.uniform(-15, 15, 2), rng.uniform(-15, 15, 2)
    polys.append(geo.wall_polygon(a, b, float(rng.uniform(0.0, 1.0))))
    return polys


def shapely_range(origin, angle, max_range, polys) -> float:
    """Distance from origin to the first polygon boundary along the ray (shapely)."""
    o = Point(origin)
    ray = LineString([origin, (origin[0] + max_range * math.cos(angle), origin[1] + max_range * math.sin(angle))])
    best = max_range
    for p in polys:
        x = ray.intersection(Polygon(p).boundary if Polygon(p).area > 0 else LineString(p[[0, 1]]))
        if not x.is_empty:
            best = min(best, o.distance(x))
    return best


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), ox=coord, oy=coord)
def test_ray_cast_matches_shapely_on_random_polygons(seed, ox, oy):
    polys = random_scene(seed)
    shapes = geo.Shapes.from_parts([], polys)
    angles = np.linspace(-np.pi, np.pi, 90, endpoint=False)
    ours = geo.ray_cast(np.array([ox, oy]), angles, 30.0, shapes)
    inside = any(Polygon(p).contains(Point(ox, oy)) for p in polys if Polygon(p).area > 0)
    ref = np.array([shapely_range((ox, oy), a, 30.0, polys) for a in angles])
    if not inside:
        np.testing.assert_allclose(ours, ref, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(cx=coord, cy=coord, r=st.floats(0.1, 5), ox=coord, oy=coord)
def test_ray_cast_circle_closed_form(cx, cy, r, ox, oy):
    shapes = geo.Shapes.from_parts([(cx, cy, r)], [])
    angles = np.linspace(-np.pi, np.pi, 64, endpoint=False)
    ours = geo.ray_cast(np.array([ox, oy]), angles, 50.0, shapes)
    for a, got in zip(angles, ours):
        u = np.array([math.cos(a), math.sin(a)])
        w = np.array([ox - cx, oy - cy])
        b, c = u @ w, w @ w - r * r
        disc = b * b - c
        if abs(disc) < 1e-6 * max(1.0, r * r):
            continue  # a tangent ray: hit or miss is decided by rounding, in either implementation
        if c < 0:
            expect = 0.0
        elif disc < 0 or -b - math.sqrt(disc) < 0:
            expect = 50.0
        else:
            expect = min(50.0, -b - math.sqrt(disc))
        assert got == pytest.approx(expect, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_signed_distance_matches_shapely(seed):
    polys = random_scene(seed)
    shapes = geo.Shapes.from_parts([(0.0, 0.0, 1.5)], polys)
    pts = np.random.default_rng(seed).uniform(-18, 18, (50, 2))
    ours = geo.distance_to_shapes(pts, shapes)
    for p, got in zip(pts, ours):
        cands = [math.hypot(*p) - 1.5]
        for poly in polys:
            sp = Polygon(poly)
            d = sp.exterior.distance(Point(p))
            cands.append(-d if sp.contains(Point(p)) else d)
        assert got == pytest.approx(min(cands), abs=1e-9)


def test_polygon_simplicity():
    assert geo.polygon_is_simple([[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]])  # non-convex, simple
    assert not geo.polygon_is_simple([[0, 0], [1, 1], [1, 0], [0, 1]])  # bow-tie
    assert not geo.polygon_is_simple([[0, 0], [1, 1]])
    assert not geo.polygon_is_simple([[0, 0], [1, 1], [2, 2]])  # collinear, no area


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), r=st.floats(0.05, 1.0))
def test_swept_disc_contact_agrees_with_shapely_buffer(seed, r):
    """The swept disc touches an obstacle iff shapely's swept capsule intersects it."""
    rng = np.random.default_rng(seed)
    polys = random_scene(seed)
    shapes = geo.Shapes.from_parts([], polys)
    p0, p1 = rng.uniform(-15, 15, 2), rng.uniform(-15, 15, 2)
    assume(min(Polygon(p).distance(Point(p0)) for p in polys) > r)  # the world validates starts
    s = geo.swept_disc_contact(p0, p1, r, shapes)
    capsule = LineString([p0, p1]).buffer(r, quad_segs=64)
    dist = min(LineString([p0, p1]).distance(Polygon(p)) for p in polys)
    if abs(dist - r) < 1e-6:
        return  # grazing contact: either answer is right
    assert (s <= 1.0) == (dist < r)
    if s <= 1.0:
        at = p0 + s * (p1 - p0)
        touch = min(Polygon(p).distance(Point(at)) for p in polys)
        assert touch == pytest.approx(r, abs=1e-7)
        before = LineString([p0, p0 + (s - 1e-9) * (p1 - p0)]) if s > 1e-9 else Point(p0)
        assert min(before.distance(Polygon(p)) for p in polys) >= r - 1e-7  # it is the first contact
        assert any(capsule.intersects(Polygon(p)) for p in polys)


def test_swept_disc_against_moving_circle_relative_motion():
    shapes = geo.Shapes(circles=np.array([[5.0, -5.0, 1.0]]))
    # robot moves along x from 0 to 10; the circle moves up through the robot's line
    s = geo.swept_disc_contact(np.array([0.0, 0.0]), np.array([10.0, 0.0]), 0.5, shapes, np.array([[5.0, 5.0, 1.0]]))
    # relative position q(s) = (10 s - 5, 5 - 10 s): |q| = 1.5 first at s = (5 - 1.5/√2)/10
    qs = lambda t: math.hypot(10 * t - 5, 5 - 10 * t)  # noqa: E731
    assert s == pytest.approx((5 - 1.5 / math.sqrt(2)) / 10, abs=1e-12)
    assert qs(s) == pytest.approx(1.5, abs=1e-9)
    # the end positions alone overlap nothing: only a continuous check sees this collision
    assert math.hypot(10 - 5, 0 - 5) > 1.5 and math.hypot(0 - 5, 0 + 5) > 1.5
    assert all(qs(t) > 1.5 for t in np.linspace(0, s - 1e-6, 50))


def test_bounds_contact():
    b = (0, 0, 10, 10)
    assert geo.bounds_contact([5, 5], [9.5, 5], 0.5, b) == math.inf  # lands on the bound: inside
    assert geo.bounds_contact([5, 5], [11, 5], 0.5, b) == pytest.approx((9.5 - 5) / 6)
    assert geo.bounds_contact([0.2, 5], [5, 5], 0.5, b) == 0.0

"""Property tests on random simple, non-convex polygons (some with holes).

Each property is checked against an independent or brute-force reference: the moment vanishes
at every equilibrium, Lemma 6 stability agrees with the sign change of M, the count agrees
with a dense uniform scan, squeeze functions are monotone step functions, and every plan
orients the part from any initial orientation.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import Polygon, box
from shapely.ops import unary_union

from feedsim.chladni import models
from feedsim.chladni.bisector import bisector_state
from feedsim.chladni.equilibria import dense_scan, find_equilibria
from feedsim.chladni.geometry import part_edges
from feedsim.chladni.squeeze import arc_span, compose
from feedsim.errors import InputError
from feedsim.planar import PlanarPart, make_part

SETTINGS = settings(
    max_examples=25, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
SCALE = 0.02  # m


@st.composite
def star_polygons(draw) -> PlanarPart:
    """Star-shaped (usually non-convex) polygons, 3..24 vertices, optionally with a hole."""
    n = draw(st.integers(3, 24))
    gaps = np.array(draw(st.lists(st.floats(0.2, 1.0), min_size=n, max_size=n)))
    ang = np.cumsum(gaps / gaps.sum() * 2 * math.pi)
    assume(np.max(gaps / gaps.sum() * 2 * math.pi) < 2.5)  # keeps the centre inside
    r = np.array(draw(st.lists(st.floats(0.3, 1.0), min_size=n, max_size=n))) * SCALE
    verts = np.c_[r * np.cos(ang), r * np.sin(ang)]
    holes = []
    if n >= 6 and draw(st.booleans()):
        hr = 0.15 * float(r.min()) * math.cos(float(np.max(gaps / gaps.sum() * 2 * math.pi)) / 2)
        c = [draw(st.floats(-0.3, 0.3)) * hr, draw(st.floats(-0.3, 0.3)) * hr]
        holes = [[[c[0] + hr * math.cos(t), c[1] + hr * math.sin(t)] for t in np.linspace(0, 2 * math.pi, 7)[:-1]]]
    try:
        return make_part("star", verts.tolist(), holes)
    except InputError:
        assume(False)
        raise


@st.composite
def union_polygons(draw) -> PlanarPart:
    """Unions of 2..4 overlapping rotated rectangles: non-convex, not star-shaped, maybe holes."""
    k = draw(st.integers(2, 4))
    shapes = []
    cx, cy = 0.0, 0.0
    for _ in range(k):
        w = draw(st.floats(0.3, 1.0)) * SCALE
        h = draw(st.floats(0.1, 0.4)) * SCALE
        a = draw(st.floats(0, math.pi))
        shapes.append(affinity.rotate(affinity.translate(box(-w / 2, -h / 2, w / 2, h / 2), cx, cy), a,
                                      origin=(cx, cy), use_radians=True))
        cx += draw(st.floats(-0.35, 0.35)) * SCALE
        cy += draw(st.floats(-0.35, 0.35)) * SCALE
    u = unary_union(shapes)
    assume(isinstance(u, Polygon))
    u = u.simplify(1e-7 * SCALE)
    assume(isinstance(u, Polygon) and u.is_valid)
    try:
        return make_part("union", list(u.exterior.coords)[:-1], [list(h.coords)[:-1] for h in u.interiors])
    except InputError:
        assume(False)
        raise


polygons = st.one_of(star_polygons(), union_polygons())


def _check_equilibria(part: PlanarPart) -> None:
    edges = part_edges(part)
    eq = find_equilibria(edges)
    scale = edges.area * edges.radius
    allr = eq.all
    assert allr.size >= 2 and allr.size % 2 == 0
    # 1. the moment vanishes at every equilibrium (roots to 1e-13 rad: |M| ~ |M'| 1e-13 + rounding)
    m = bisector_state(edges, allr).moment
    assert np.all(np.abs(m) <= 1e-10 * scale)
    # 2. Lemma 6: stable iff M falls through zero; probe 1e-6 rad (or a quarter gap) either side
    gaps = np.diff(np.concatenate([allr, [allr[0] + 2 * math.pi]]))
    d = np.minimum(1e-6, 0.25 * np.minimum(gaps, np.roll(gaps, 1)))
    before = bisector_state(edges, allr - d).moment
    after = bisector_state(edges, allr + d).moment
    is_stable = np.isin(allr, eq.stable)
    assert np.all(is_stable == ((before > 0) & (after < 0)))
    # ... and for simple roots that is the sign of the exact slope
    slopes = np.concatenate([eq.stable_slope, eq.unstable_slope])
    assert np.all(slopes[: eq.stable.size] < 0) and np.all(slopes[eq.stable.size :] > 0)
    # 3. a dense scan (step pi / 20000, window offset so no root sits on a grid point) agrees
    step = math.pi / 20000
    lo = -0.37 * step
    roots, _ = dense_scan(edges, step, lo=lo, hi=lo + math.pi)
    mine = np.sort(np.mod(allr - lo, math.pi) + lo)
    mine = mine[np.concatenate([[True], np.diff(mine) > 1e-9])] if mine.size else mine
    # every scanned root is within one step of one of ours
    assert np.all(np.min(np.abs(roots[:, None] - mine[None, :]), axis=1) <= step)
    if roots.size != mine.size:  # ours may only exceed the scan by pairs closer than its step
        close = np.diff(mine) < 2 * step
        assert mine.size - roots.size <= 2 * int(close.sum())
    # stable and unstable alternate (all roots simple)
    kinds = np.isin(np.sort(allr), eq.stable)
    assert np.all(kinds != np.roll(kinds, 1))


@SETTINGS
@given(polygons)
def test_equilibria_properties(part):
    _check_equilibria(part)


@SETTINGS
@given(polygons, st.sampled_from(["field", "gripper"]))
def test_squeeze_function_and_plan(part, model):
    sq = models.squeeze_function(part, model)
    T = sq.period
    th = np.sort(np.random.default_rng(0).uniform(-2 * math.pi, 4 * math.pi, 4000))
    s = sq(th)
    # monotone step-shaped: non-decreasing, idempotent, periodic, finitely many values per period
    assert np.all(np.diff(s) >= -1e-12)
    assert np.allclose(sq(s), s, atol=1e-12)
    assert np.allclose(sq(th + T), s + T, atol=1e-12)
    on_circle = np.c_[np.cos(2 * math.pi * s / T), np.sin(2 * math.pi * s / T)]
    assert np.unique(np.round(on_circle, 9), axis=0).shape[0] == sq.values.size
    # every step maps into itself (the stable orientation lies between its unstable neighbours)
    ends = np.concatenate([sq.starts[1:], [sq.starts[0] + T]])
    assert np.all((sq.values >= sq.starts - 1e-12) & (sq.values <= ends + 1e-12))
    plan = models.plan(part, model, samples=2000)  # verifies internally
    theta0 = np.random.default_rng(1).uniform(0, 2 * math.pi, 3000)
    assert arc_span(compose(sq, plan.angles, theta0), T) < 1e-9
    # each angle may err by (almost) its margin, the others exact
    for i, margin in enumerate(plan.margins):
        if not math.isfinite(margin):
            continue
        for sign in (-1, 1):
            angles = list(plan.angles)
            angles[i] += sign * 0.9 * margin
            assert arc_span(compose(sq, angles, theta0), T) < 1e-9

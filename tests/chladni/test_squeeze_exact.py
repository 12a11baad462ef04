"""The exact moment function against independent references (shapely clipping, finite differences)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import affinity
from shapely.geometry import box

from feedsim.chladni.bisector import bisector_state
from feedsim.chladni.equilibria import dense_scan, find_equilibria
from feedsim.chladni.events import event_angles
from feedsim.chladni.geometry import part_edges, rotate_xy
from feedsim.planar import load_part

NAMES = ["R10", "triangle", "L", "T", "fig21"]


@pytest.mark.parametrize("name", NAMES)
def test_bisector_and_moment_match_shapely_clipping(name):
    part = load_part(name)
    edges = part_edges(part)
    thetas = np.linspace(0, 2 * math.pi, 23)
    st = bisector_state(edges, thetas)
    big = 10 * edges.radius
    for th, xb, m in zip(thetas, st.offset, st.moment, strict=True):
        poly = affinity.rotate(part.shapely, th, origin=tuple(part.centroid), use_radians=True)
        poly = affinity.translate(poly, -part.centroid[0], -part.centroid[1])
        left = poly.intersection(box(-big, -big, xb, big))
        right = poly.intersection(box(xb, -big, big, big))
        # shapely clips exactly (up to rounding): the two sides' areas agree to 1e-12 relative
        assert left.area == pytest.approx(part.area_m2 / 2, rel=1e-10)
        ref = left.area * right.centroid.y - left.area * left.centroid.y  # (A/2)(c_r,y - c_l,y)
        assert m == pytest.approx(ref, abs=1e-10 * part.area_m2 * edges.radius)


@pytest.mark.parametrize("name", NAMES)
def test_slope_and_potential_derivatives(name):
    edges = part_edges(load_part(name))
    th = np.linspace(0.05, 2 * math.pi, 37)
    ev = event_angles(edges, 0.0, math.pi)
    ev = np.concatenate([ev, ev + math.pi, [0.0, math.pi / 2, math.pi, 3 * math.pi / 2, 2 * math.pi]])
    # M is smooth between events; where a straight edge lies along the bisector its slope jumps
    th = th[np.min(np.abs(th[:, None] - ev[None, :]), axis=1) > 1e-3]
    h = 1e-6
    st = bisector_state(edges, th)
    up, dn = bisector_state(edges, th + h), bisector_state(edges, th - h)
    scale = edges.area * edges.radius
    # central differences have O(h^2) error plus rounding/h ~ 1e-10 of the scale
    fd = (up.moment - dn.moment) / (2 * h)
    assert np.allclose(st.slope, fd, atol=1e-6 * scale)
    assert np.allclose(st.moment, -(up.potential - dn.potential) / (2 * h), atol=1e-6 * scale)


@pytest.mark.parametrize("name", NAMES)
def test_events_fix_the_vertex_sides(name):
    edges = part_edges(load_part(name))
    ev = event_angles(edges, 0.0, math.pi)
    st = bisector_state(edges, ev)
    xv, _ = rotate_xy(edges.vertices, ev)
    gap = np.abs(xv - st.offset[:, None]).min(axis=1)
    # each event has a vertex on the bisector (Newton to 1e-14 rad times the radius, plus rounding)
    assert np.all(gap <= 1e-11 * edges.radius)
    knots = np.concatenate([[0.0], ev, [math.pi]])
    for a, b in zip(knots[:-1], knots[1:], strict=True):
        if b - a < 1e-9:
            continue
        t = np.linspace(a, b, 41)[1:-1]
        s = bisector_state(edges, t)
        x, _ = rotate_xy(edges.vertices, t)
        side = np.sign(x - s.offset[:, None])
        # between events the set of vertices left of the bisector is fixed
        assert np.all(side == side[0]), (a, b)


def test_close_root_pair_is_found():
    """A rectangle just below sqrt(3/2): two stable roots 2 * 1e-3 rad apart around pi/2."""
    from feedsim.planar import make_part

    d = 1e-3  # half the gap between the roots
    c = math.sqrt(3 / (math.tan(d) ** 2 + 2))
    b = 0.02
    part = make_part("r", [[-c * b / 2, -b / 2], [c * b / 2, -b / 2], [c * b / 2, b / 2], [-c * b / 2, b / 2]])
    eq = find_equilibria(part)
    near = eq.all[np.abs(eq.all - math.pi / 2) < 0.01]
    assert near == pytest.approx([math.pi / 2 - d, math.pi / 2, math.pi / 2 + d], abs=1e-9)
    # a uniform scan coarser than the pair misses it entirely
    roots, _ = dense_scan(part_edges(part), 0.01)
    assert np.sum(np.abs(roots - math.pi / 2) < 0.01) < 3


@pytest.mark.parametrize(("scale", "offset", "alpha"), [(1e-3, (5.0, -2.0), 0.0), (50.0, (0.3, 0.1), 0.7)])
def test_equilibria_invariant_under_similarity(scale, offset, alpha):
    """Scaling and moving a part leaves its equilibria; rotating its frame by alpha shifts them by -alpha."""
    from feedsim.planar import make_part

    base = load_part("fig21")
    ref = find_equilibria(base)
    c, s = math.cos(alpha), math.sin(alpha)
    rot = np.array([[c, -s], [s, c]])

    def tf(ring):
        return ((np.asarray(ring) * scale) @ rot.T + np.asarray(offset)).tolist()

    moved = make_part("moved", tf(base.vertices), [tf(h) for h in base.holes])
    eq = find_equilibria(moved)
    shifted = np.sort(np.mod(eq.stable + alpha, 2 * math.pi))
    # only rounding of the transformed coordinates separates the two: 1e-11 rad is ~100x that
    assert np.allclose(shifted, ref.stable, atol=1e-11)
    assert np.allclose(np.sort(np.mod(eq.unstable + alpha, 2 * math.pi)), ref.unstable, atol=1e-11)
    assert np.allclose(eq.stable_offset[np.argsort(np.mod(eq.stable + alpha, 2 * math.pi))] / scale,
                       ref.stable_offset, atol=1e-12)


def test_analysis_does_not_import_mujoco():
    import subprocess
    import sys

    code = "import sys, feedsim.chladni, feedsim.chladni.models, feedsim.planar; print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "False"

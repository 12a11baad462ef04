"""Closed-form checks of one throw: free flight (eqs. 5-6), sticking impact (eqs. 7-9), rolling energy."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from feedsim.throw.flight import first_impact, free_flight, roll, sticking_impact, throw
from feedsim.throw.part import load_throw_part, throw_part

H, TD, G = -0.0025, math.radians(80.0), -2.2


def test_free_flight_is_a_rigid_projectile():
    part = load_throw_part("1jag-bracket")
    i, R = 3, 0.3
    t = np.linspace(0.0, 0.4, 4001)
    com, verts = free_flight(part, i, R, t, h=H, theta_dot=TD, g=G)
    dt = t[1] - t[0]
    acc = np.diff(com[:, :2], 2, axis=0) / dt**2
    assert acc[:, 0] == pytest.approx(0.0, abs=1e-6)  # no horizontal force (rounding eps x / dt^2 ~ 6e-9)
    assert acc[:, 1] == pytest.approx(G, abs=1e-6)  # gravity only (finite-difference rounding ~1e-8)
    # at release: centre of mass (R, h + d), resting edge on the arm, velocity = theta_dot x (pivot -> com)
    assert com[0, :2] == pytest.approx([R, H + part.d[i]], abs=1e-15)
    assert verts[0, [i, (i + 1) % part.n_edges], 1] == pytest.approx([H, H], abs=1e-15)
    v0 = (com[1, :2] - com[0, :2]) / dt
    assert v0 == pytest.approx([-(H + part.d[i]) * TD, R * TD], abs=2e-3)  # O(g dt) first-difference error
    # vertices keep their distances (rigid body)
    dist = np.linalg.norm(verts - com[:, None, :2], axis=2)
    assert np.ptp(dist, axis=0) == pytest.approx(0.0, abs=1e-14)


def test_first_impact_is_the_first_vertex_to_reach_the_arm():
    part = load_throw_part("1jag-triangle")
    edges = np.array([0, 1, 2, 1])
    rs = np.array([0.1, 0.3, 0.5, 0.7])
    imp = first_impact(part, edges, rs, h=H, theta_dot=TD, g=G)
    for k in range(len(rs)):
        t = np.linspace(1e-6, imp.t_s[k], 5000)
        _, v = free_flight(part, edges[k], rs[k], t, h=H, theta_dot=TD, g=G)
        gap = v[:, :, 1] - H
        assert gap[:-1].min() > -1e-12  # nothing below the arm before the impact
        assert gap[-1, imp.vertex[k]] == pytest.approx(0.0, abs=1e-12)  # the impact vertex is on it


def test_sticking_impact_stops_the_vertex_and_keeps_angular_momentum_about_it():
    rng = np.random.default_rng(1)
    r = rng.normal(size=(50, 2)) * 0.02
    v = rng.normal(size=(50, 2))
    w = rng.normal(size=50) * 3
    rho = 0.017
    vp, wp = sticking_impact(r, v, w, rho)
    vertex_v = vp + wp[:, None] * np.stack([-r[:, 1], r[:, 0]], axis=1)  # v + omega x r
    assert vertex_v == pytest.approx(0.0, abs=1e-14)  # eqs. 7-8

    # eq. 9: angular momentum about the impact point, rho^2 w + (c - p) x v, is conserved
    def lp(vel, om):
        return rho**2 * om + (-r[:, 0]) * vel[:, 1] - (-r[:, 1]) * vel[:, 0]

    assert lp(vp, wp) == pytest.approx(lp(v, w), rel=1e-12, abs=1e-15)


def _square(b: float = 0.01):
    return throw_part("sq", [[-b, -b], [b, -b], [b, b], [-b, b]])


def test_rolling_square_closed_forms():
    # a square of half side b rolling about a corner: it passes over the corner iff
    # 1/2 (rho^2 + 2 b^2) w^2 > |g| (sqrt(2) - 1) b; at the next impact w drops to w / 4
    # (rho^2 = 2 b^2 / 3, adjacent corners orthogonal from the centre).
    b = 0.01
    sq = _square(b)
    i_p = sq.rho_m**2 + 2 * b * b
    w_crit = math.sqrt(2 * abs(G) * (math.sqrt(2) - 1) * b / i_p)
    psi = np.array([sq.psi_rest[0]] * 3)
    k = np.array([1, 1, 1])  # right corner of edge 0
    px = np.array([0.1 + b] * 3)
    w = np.array([-0.9 * w_crit, -1.1 * w_crit, -4.5 * w_crit])  # CW
    # the pure rolling model (a pivot that may pull): at 4.5 w_crit the real square lifts off its
    # corner (w^2 b > |g|), which tests/throw/test_throw_map_liftoff.py covers
    st = roll(sq, k, psi, px, w, g=G, liftoff=False)
    # below: rocks back and settles on edge 0 with R unchanged; above: one roll, R + 2 b;
    # 4.5 w_crit: lands at 4.5/4 w_crit > w_crit after the first impact, so it rolls once more
    assert st.edge.tolist() == [0, 1, 2]
    assert st.com_x == pytest.approx([0.1, 0.1 + 2 * b, 0.1 + 4 * b], abs=1e-12)
    assert (st.psi - sq.psi_rest[0]) == pytest.approx([0.0, -math.pi / 2, -math.pi], abs=1e-12)


def test_vectorised_throw_equals_one_by_one():
    part = load_throw_part("1jag-bracket")
    edges = np.array([0, 1, 3, 4, 4, 3])
    rs = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.45])
    out = throw(part, edges, rs, h=H, theta_dot=TD, g=G)
    for k in range(len(rs)):
        one = throw(part, edges[k : k + 1], rs[k : k + 1], h=H, theta_dot=TD, g=G)
        assert one.edge1[0] == out.edge1[k]
        assert one.r1_m[0] == pytest.approx(out.r1_m[k], abs=1e-12)


def test_pure_modules_do_not_import_mujoco():
    code = (
        "import sys; import feedsim.throw.part, feedsim.throw.grasp, feedsim.throw.flight, "
        "feedsim.throw.throwmap, feedsim.throw.design; "
        "bad = [m for m in ('mujoco', 'dm_control') if m in sys.modules]; print(bad); assert not bad"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr


def test_friction_need_bounds_the_first_impact_and_leaves_the_outcome_unchanged():
    part = load_throw_part("1jag-bracket")
    edges = np.array([0, 1, 3, 4])
    rs = np.array([0.1, 0.2, 0.15, 0.3])
    plain = throw(part, edges, rs, h=H, theta_dot=TD, g=G)
    fr = throw(part, edges, rs, h=H, theta_dot=TD, g=G, friction=True)
    assert (plain.edge1 == fr.edge1).all() and np.allclose(plain.r1_m, fr.r1_m, rtol=0, atol=0)
    assert np.isnan(plain.mu_needed).all()
    imp = fr.impact
    vp, _ = sticking_impact(imp.r, imp.vel, imp.omega, part.rho_m)
    j = vp - imp.vel
    assert np.all(fr.mu_needed >= np.abs(j[:, 0]) / j[:, 1] - 1e-12)  # the first impact's |J_t| / J_n


def test_square_tipping_from_rest_needs_closed_form_friction():
    # a square (half side b) released from rest balanced 0.3 rad past its corner: at the start the
    # contact force is F = m (w_dot k x a - g) with w_dot = g a_x / (rho^2 + 2 b^2); its ratio is exact
    b = 0.01
    sq = _square(b)
    tilt = 0.3
    psi = np.array([sq.psi_rest[0] - tilt])  # flat on edge 0, then turned CW by `tilt` about corner 1
    st = roll(sq, np.array([1]), psi, np.array([0.0]), np.array([0.0]), g=G, friction=True)
    a = -np.array(
        [
            math.cos(psi[0]) * sq.hull[1, 0] - math.sin(psi[0]) * sq.hull[1, 1],
            math.sin(psi[0]) * sq.hull[1, 0] + math.cos(psi[0]) * sq.hull[1, 1],
        ]
    )
    wdot = G * a[0] / (sq.rho_m**2 + 2 * b * b)
    f = wdot * np.array([-a[1], a[0]]) + np.array([0.0, abs(G)])
    assert st.mu_needed[0] >= abs(f[0]) / f[1] - 1e-12  # the start of the roll is among the samples

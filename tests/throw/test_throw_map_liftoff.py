"""The catch's lift-off regime and the triangle's former double-flip band (docs/throw.md).

A fast roll after a catch would need the arm to pull on the pivot; the part lifts off and flies
to its next vertex impact instead (feedsim.throw.flight.roll).  MuJoCo's catch used to push the
impact vertex back out of the foam (solref 4 ms, damping ratio 2: +13 % post-impact rate), so a
spinning part landed on its next vertex fast enough to roll on over it: a double flip 1 -> 0 -> 2
that the map lacked.  These tests pin both fixes on throws from that band.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from feedsim.throw.flight import first_impact, roll, sticking_impact, throw
from feedsim.throw.part import load_throw_part, throw_part

G = -2.2
H_DESIGN = -0.005  # the triangle design's offset (feedsim throw design 1jag-triangle)


def test_fast_roll_lifts_off_where_free_flight_is_consistent():
    # square of half side b on corner 1, rolling CW at w: the centre of mass is (-b, b) from the
    # pivot, so the free part's pivot point accelerates upward iff w^2 b > |g|; above it the part
    # must leave the corner (it cannot roll: the pivot would pull), below it it rolls as before
    b = 0.01
    sq = throw_part("sq", [[-b, -b], [b, -b], [b, b], [-b, b]])
    w_sep = math.sqrt(abs(G) / b)
    psi = np.array([sq.psi_rest[0]] * 2)
    k = np.array([1, 1])
    px = np.array([0.1 + b] * 2)
    w = np.array([-0.9 * w_sep, -4.0 * w_sep])
    lift = roll(sq, k, psi, px, w, g=G)
    glued = roll(sq, k, psi, px, w, g=G, liftoff=False)
    # below the separation rate nothing changes (same event sequence, same rest state)
    assert lift.edge[0] == glued.edge[0] and lift.com_x[0] == pytest.approx(glued.com_x[0], abs=1e-12)
    # above it the flight differs from the glued roll, and every impact only removes energy, so the
    # part still settles on an edge, within the reach of its initial kinetic energy
    assert lift.settled.all()
    assert lift.impacts[1] != glued.impacts[1] or lift.com_x[1] != pytest.approx(glued.com_x[1], abs=1e-6)
    ke = 0.5 * (sq.rho_m**2 + 2 * b * b) * w[1] ** 2
    assert abs(lift.com_x[1] - 0.1) < 2 * b * (1 + ke / (abs(G) * (math.sqrt(2) - 1) * b))


def test_band_throws_lift_off_after_the_first_impact():
    # edge 1 of the triangle at 1.667 rad/s from 0.70 m (the funnel throw 1 -> 0 of the edge-0/2
    # designs): after the sticking impact the part spins at ~13.8 rad/s, w^2 a_y ~ 5.7 m/s^2 > |g|
    part = load_throw_part("1jag-triangle")
    e, r = np.array([1]), np.array([0.70])
    imp = first_impact(part, e, r, h=H_DESIGN, theta_dot=1.667, g=G)
    _, wp = sticking_impact(imp.r, imp.vel, imp.omega, part.rho_m)
    a_y = -imp.r[0, 1]  # the centre of mass above the impact vertex
    assert wp[0] ** 2 * a_y > abs(G)
    out = throw(part, e, r, h=H_DESIGN, theta_dot=1.667, g=G)
    glued = throw(part, e, r, h=H_DESIGN, theta_dot=1.667, g=G, liftoff=False)
    assert out.edge1[0] == 0 and glued.edge1[0] == 0  # both flip to edge 0 ...
    assert out.impacts[0] == glued.impacts[0] + 1  # ... the real one after a second flight and impact
    assert abs(out.r1_m[0] - glued.r1_m[0]) > 0.003  # and lands > 3 mm from the glued roll


@pytest.fixture(scope="module")
def design_plant():
    from feedsim.throw.plant import ThrowPlant

    return ThrowPlant.for_part(load_throw_part("1jag-triangle"), h=H_DESIGN)


def _post_impact_rate(plant, edges, rs, rate, after_s=0.015):
    """MuJoCo's part rate ``after_s`` after the first contact, and the sticking impact's prediction from
    the simulated state one step before that contact (true sharp vertex)."""
    s0 = plant.initial_states(edges, rs, rate)
    dt = float(plant.model.opt.timestep)
    imp = first_impact(plant.part, edges, rs, h=plant.h, theta_dot=rate, g=G)
    st = plant.rollout_states(s0, int(math.ceil((np.max(imp.t_s) + 0.05) / dt)))
    nq = plant.model.nq
    q = st[:, :, 1 : 1 + nq][:, :, plant._qadr]
    v = st[:, :, 1 + nq : 1 + nq + plant.model.nv][:, :, plant._vadr]
    c_, s_ = np.cos(q[:, :, 2]), np.sin(q[:, :, 2])
    cen = plant._centres
    cz = q[:, :, 1, None] + s_[:, :, None] * cen[None, None, :, 0] + c_[:, :, None] * cen[None, None, :, 1]
    gap = (cz - plant.sphere_radius - plant.h).min(axis=2)
    w_sim, w_stick = [], []
    for n in range(len(rs)):
        k0 = int(np.argmax((gap[n] < 0.0) & (np.arange(gap.shape[1]) > 100))) - 1
        ps = q[n, k0, 2]
        vk = int(np.argmin(cz[n, k0]))
        rot = np.array([[math.cos(ps), -math.sin(ps)], [math.sin(ps), math.cos(ps)]])
        _, wst = sticking_impact((rot @ plant.part.hull[vk])[None], v[n, k0, :2][None], v[n, k0, 2:3], plant.part.rho_m)
        w_stick.append(float(wst[0]))
        w_sim.append(float(v[n, k0 + int(round(after_s / dt)), 2]))
    return np.array(w_sim), np.array(w_stick)


def test_mujoco_catch_is_close_to_a_sticking_impact(design_plant):
    # throws that lift off right after the impact (the rate is then constant in flight): MuJoCo's
    # post-impact rate within 6 % of eqs. 7-9 (measured +4 %: the foam's 0.4 mm decompression push;
    # the former solref (4 ms, 2) gave +13 %, enough for the double flip)
    w_sim, w_stick = _post_impact_rate(design_plant, np.array([1, 1]), np.array([0.70, 0.74]), 1.667)
    assert np.all(w_sim / w_stick > 1.0) and np.all(w_sim / w_stick < 1.06)


def test_former_double_flip_band_agrees_with_the_map(design_plant):
    # edge 1 at 1.667 rad/s: before the fix MuJoCo landed on edge 2 at R 0.69-0.73 m while the map
    # said edge 0; now both say edge 0 and land within the comparison goal (3 mm).  (MuJoCo's
    # remaining +4 % post-impact rate still double-flips in slivers at 0.722-0.752 m: kept out of
    # this test and reported in docs/throw.md.)
    part = design_plant.part
    rs = np.array([0.66, 0.69, 0.70, 0.71])
    e = np.ones(len(rs), dtype=int)
    sim = design_plant.throw_batch(e, rs, 1.667)
    an = throw(part, e, rs, h=H_DESIGN, theta_dot=1.667, g=G)
    assert (sim.edge1 == an.edge1).all() and (an.edge1 == 0).all()
    assert np.max(np.abs(sim.r1_m - an.r1_m)) < 0.003


@pytest.mark.slow
def test_band_grid_throw_by_throw(design_plant):
    # the band of docs/throw.md on a full grid: edge 1, R 0.60-0.80 m (1 cm), five release rates
    # around the funnel's 1.667 rad/s; goal of the issue: >= 95 % same edge, median |dR1| <= 3 mm
    part = design_plant.part
    rs = np.round(np.arange(0.60, 0.8001, 0.01), 3)
    same, dr = [], []
    for rate in (1.52, 1.60, 1.667, 1.75, 1.81):
        e = np.ones(len(rs), dtype=int)
        sim = design_plant.throw_batch(e, rs, rate)
        an = throw(part, e, rs, h=H_DESIGN, theta_dot=rate, g=G)
        ok = sim.edge1 == an.edge1
        same.append(ok)
        dr.append(np.abs(sim.r1_m - an.r1_m)[ok])
    same, dr = np.concatenate(same), np.concatenate(dr)
    assert same.mean() >= 0.95
    assert np.median(dr) <= 0.003

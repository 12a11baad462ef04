"""§3.1.1: the contact wrench cone, constraints (1)-(4) and R_grasp (Proposition 3.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import nnls

from feedsim.throw.grasp import (
    friction_need,
    grasp_bounds,
    impulse,
    in_cone,
    is_dynamic_grasp,
    is_impulsive_grasp,
    r_grasp,
    wrench_cone,
)
from feedsim.throw.part import load_throw_part

H, TD, G = -0.0025, math.radians(80.0), -2.2
PARTS = ["1jag-triangle", "1jag-bracket"]


def _in_cone_nnls(w: np.ndarray, cone: np.ndarray) -> bool:
    """Independent membership: w is a non-negative combination of the generators (NNLS residual ~ 0)."""
    _, res = nnls(cone.T, w)
    return res <= 1e-10 * np.linalg.norm(w)


def _r_grasp_by_bisection(part, i: int, mu: float) -> float:
    """R_grasp from the cone membership alone (no formula): the smallest R with p(R) in W^i."""
    cone = wrench_cone(part, i, mu)
    lo, hi = 0.0, 10.0
    assert _in_cone_nnls(impulse(part, i, hi, h=H, theta_dot=TD), cone)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if _in_cone_nnls(impulse(part, i, mid, h=H, theta_dot=TD), cone):
            hi = mid
        else:
            lo = mid
    return hi


@pytest.mark.parametrize("name", PARTS)
@pytest.mark.parametrize("mu", [0.3, 1.0])
def test_r_grasp_equals_independent_cone_bound(name, mu):
    part = load_throw_part(name)
    for i in part.stable_edges:
        ref = _r_grasp_by_bisection(part, i, mu)
        # 1e-6: the NNLS residual tolerance (1e-10 of the wrench) blurs the boundary by ~1e-8 relative
        assert r_grasp(part, i, h=H, mu=mu) == pytest.approx(ref, rel=1e-6)


@pytest.mark.parametrize("name", PARTS)
def test_throw_just_below_r_grasp_violates_the_cone_and_just_above_holds(name):
    part = load_throw_part(name)
    for mu in (0.3, 1.0):
        for i in part.stable_edges:
            rg = r_grasp(part, i, h=H, mu=mu)
            eps = 1e-6 * rg  # 1 ppm either side of the bound
            assert not is_impulsive_grasp(part, i, rg - eps, h=H, mu=mu, theta_dot=TD)
            assert is_impulsive_grasp(part, i, rg + eps, h=H, mu=mu, theta_dot=TD)
            # the general arm-state test agrees in the impulsive limit (theta_ddot >> g, theta_dot^2)
            for r, want in ((rg - 1e-3 * rg, False), (rg + 1e-3 * rg, True)):
                got = is_dynamic_grasp(part, i, r, h=H, g=G, mu=mu, theta=0.0, theta_dot=0.0, theta_ddot=1e7)
                assert got is want


def test_cone_facet_test_matches_nnls_on_random_wrenches():
    part = load_throw_part("1jag-bracket")
    rng = np.random.default_rng(0)
    for i in part.stable_edges:
        cone = wrench_cone(part, i, 0.6)
        for w in rng.normal(size=(300, 3)) * [1.0, 1.0, 0.02]:
            assert in_cone(w, cone) == _in_cone_nnls(w, cone)


def test_resting_part_is_in_a_dynamic_grasp_and_a_fast_drop_is_not():
    # Example 3.2: an open palm holds the coin unless it accelerates down faster than gravity
    part = load_throw_part("1jag-triangle")
    for i in part.stable_edges:
        assert is_dynamic_grasp(part, i, 0.3, h=H, g=G, mu=1.0, theta=0.0, theta_dot=0.0, theta_ddot=0.0)
        # arm rotating down: the surface at R accelerates down at theta_ddot * R; beyond |g| the part floats
        drop = 1.5 * abs(G) / 0.3
        assert not is_dynamic_grasp(part, i, 0.3, h=H, g=G, mu=1.0, theta=0.0, theta_dot=0.0, theta_ddot=-drop)


def test_bounds_are_the_four_closed_forms():
    part = load_throw_part("1jag-triangle")
    i = 1
    ul, ur, d, rho2 = part.u_l[i], part.u_r[i], part.d[i], part.rho_m**2
    v = -d
    b = grasp_bounds(part, i, h=H, mu=0.5)
    assert b == pytest.approx([(rho2 - v * (H + d)) / ul, -(H + d) / 0.5, (rho2 - v * (H + d)) / ur, (H + d) / 0.5])


def test_minimum_friction():
    part = load_throw_part("1jag-bracket")
    need = friction_need(part, h=H)
    r = need.r_all_m
    for i in part.stable_edges:
        assert is_impulsive_grasp(part, i, r * (1 + 1e-9), h=H, mu=need.mu_min * (1 + 1e-6), theta_dot=TD)
    # just below mu_min some edge fails at R = r_all
    assert not all(
        is_impulsive_grasp(part, i, r, h=H, mu=need.mu_min * (1 - 1e-3), theta_dot=TD) for i in part.stable_edges
    )

"""Relaxed 2PHASE (section 5.4): (x, theta) equilibria checked with shapely, independently.

The potential of the unit squeeze field is U(x, theta) = integral |x| dA over the part with its
centre of area at (x, 0) and orientation theta.  An equilibrium pair balances force and moment;
a stable one is a strict local minimum of U (the field is conservative, so that is what makes
it an attractor of first-order dynamics).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import affinity
from shapely.geometry import box

from feedsim.chladni.equilibria import find_equilibria
from feedsim.planar import load_part


def _placed(part, x, theta):
    poly = affinity.rotate(part.shapely, theta, origin=tuple(part.centroid), use_radians=True)
    return affinity.translate(poly, x - part.centroid[0], -part.centroid[1])


def _halves(part, x, theta):
    big = 10 * part.radius_m + abs(x)
    poly = _placed(part, x, theta)
    return poly.intersection(box(-big, -big, 0, big)), poly.intersection(box(0, -big, big, big))


def _potential(part, x, theta):
    left, right = _halves(part, x, theta)
    return right.area * right.centroid.x - left.area * left.centroid.x


@pytest.mark.parametrize("name", ["trapezoid", "L", "T", "fig21"])
def test_pairs_balance_force_and_moment(name):
    part = load_part(name)
    eq = find_equilibria(part)
    assert np.any(np.abs(eq.stable_offset) > 1e-5)  # "the x offset in an equilibrium is usually not 0"
    scale = part.area_m2 * part.radius_m
    for x, th in zip(np.r_[eq.stable_offset, eq.unstable_offset], np.r_[eq.stable, eq.unstable], strict=True):
        left, right = _halves(part, x, th)
        # force: the areas either side of the squeeze line match (shapely clipping, rounding only)
        assert left.area == pytest.approx(right.area, rel=1e-9)
        # moment about the centre of area: (A/2)(c_right,y - c_left,y) vanishes
        assert abs(left.area * (right.centroid.y - left.centroid.y)) <= 1e-9 * scale


@pytest.mark.parametrize("name", ["trapezoid", "L", "fig21"])
def test_stable_pairs_are_local_minima_of_the_potential(name):
    part = load_part(name)
    eq = find_equilibria(part)
    hx, ht = 1e-4 * part.radius_m, 1e-3
    for pairs, stable in (((eq.stable_offset, eq.stable), True), ((eq.unstable_offset, eq.unstable), False)):
        for x, th in zip(*pairs, strict=True):
            u = {(i, j): _potential(part, x + i * hx, th + j * ht) for i in (-1, 0, 1) for j in (-1, 0, 1)}
            uxx = (u[1, 0] - 2 * u[0, 0] + u[-1, 0]) / hx**2
            utt = (u[0, 1] - 2 * u[0, 0] + u[0, -1]) / ht**2
            uxt = (u[1, 1] - u[1, -1] - u[-1, 1] + u[-1, -1]) / (4 * hx * ht)
            det = uxx * utt - uxt**2
            assert uxx > 0  # translation is always restoring (2 L > 0)
            # central differences of an exact potential: the Hessian's sign is far above their error
            assert (det > 0) == stable, (name, x, th, det)
            assert math.isfinite(det)

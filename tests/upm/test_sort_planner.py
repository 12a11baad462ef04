"""The upm-sort goal planner (pure): straight to the chip's half, around oncoming chips."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.upm import sort_planner as sp

R = 0.0195  # poker chip radius
G = sp.SortGoals(done_x_m=0.05, goal_x_m=0.1, goal_y_m=0.12, safe_half_m=0.155, edge_inset_m=0.01, chip_radius_m=R)
REACH = 2 * R + G.clearance_m


def _segment_distance(a, b, q):
    d = b - a
    t = np.clip((q - a) @ d / (d @ d), 0.0, 1.0)
    return float(np.hypot(*(a + t * d - q)))


def test_free_path_goes_straight_to_the_chip_half():
    xy = np.array([[-0.08, 0.03], [0.0, 0.10]])  # the dark chip is far off the light chip's lane
    side = np.array([1.0, -1.0])
    np.testing.assert_allclose(sp.chip_goal(xy, side, 0, G), [0.1, 0.03])
    np.testing.assert_allclose(sp.chip_goal(xy, side, 1, G), [-0.1, 0.10])


def test_sorted_chips_get_no_jet_and_chips_past_the_box_come_back():
    xy = np.array([[0.07, 0.0], [-0.16, 0.02], [0.06, 0.17]])
    side = np.array([1.0, -1.0, 1.0])
    assert sp.chip_goal(xy, side, 0, G) is None
    np.testing.assert_allclose(sp.chip_goal(xy, side, 1, G), [-0.145, 0.02])
    np.testing.assert_allclose(sp.chip_goal(xy, side, 2, G), [0.06, 0.145])
    assert list(sp.is_sorted(xy, side, G)) == [True, False, False]


def test_chips_of_the_same_shade_are_not_obstacles():
    xy = np.array([[-0.06, 0.0], [0.0, 0.002]])
    side = np.array([1.0, 1.0])
    np.testing.assert_allclose(sp.chip_goal(xy, side, 0, G), [0.1, 0.0])


@pytest.mark.parametrize("dy", [-0.02, -0.004, 0.004, 0.02])
def test_oncoming_chips_in_one_lane_pass_on_opposite_sides_with_the_clearance(dy):
    light, dark = np.array([-0.06, 0.0]), np.array([0.04, dy])
    xy, side = np.array([light, dark]), np.array([1.0, -1.0])
    w_light = sp.chip_goal(xy, side, 0, G)
    w_dark = sp.chip_goal(xy, side, 1, G)
    # each aims at the tangent point of the clearance circle about the other (exact geometry)
    assert np.hypot(*(w_light - dark)) == pytest.approx(REACH, abs=1e-12)
    assert np.hypot(*(w_dark - light)) == pytest.approx(REACH, abs=1e-12)
    # ... so the straight move there keeps the centres >= one diameter + clearance apart
    assert _segment_distance(light, w_light, dark) >= REACH - 1e-12
    # the light chip passes on the side it already is, the dark one on the other side
    assert np.sign(w_light[1] - dark[1]) == -np.sign(dy)
    assert np.sign(w_dark[1] - light[1]) == np.sign(dy)
    assert w_light[0] > light[0] and w_dark[0] < dark[0]  # both still advance towards their halves


def test_detour_stays_within_the_goal_band_and_off_other_chips():
    # blocker near the top of the band: passing above would leave |y| <= 0.12, so pass below
    xy, side = np.array([[-0.06, 0.118], [0.0, 0.11]]), np.array([1.0, -1.0])
    w = sp.chip_goal(xy, side, 0, G)
    assert abs(w[1]) <= G.goal_y_m and w[1] < 0.11
    # a second dark chip where the natural side's waypoint would be: take the other side
    xy, side = np.array([[-0.1, 0.0], [0.0, 0.0]]), np.array([1.0, -1.0])
    natural = sp.chip_goal(xy, side, 0, G)
    assert natural[1] > 0.0  # a tie passes on the +y side (towards y = 0 is undefined at y = 0)
    third = natural + [0.0, 0.01]  # just outside the lane, on that waypoint
    xy, side = np.vstack([xy, third]), np.array([1.0, -1.0, -1.0])
    assert sp.blocking_chip(xy, side, 0, np.array([0.1, 0.0]), G) == 1
    w = sp.chip_goal(xy, side, 0, G)
    np.testing.assert_allclose(w, natural * [1.0, -1.0], atol=1e-12)  # the mirror waypoint below


def test_a_chip_already_inside_the_clearance_circle_steps_sideways_first():
    xy, side = np.array([[-0.02, 0.0], [0.02, 0.003]]), np.array([1.0, -1.0])
    w = sp.chip_goal(xy, side, 0, G)
    np.testing.assert_allclose(w, [0.02, 0.003 - REACH], atol=1e-12)


def test_zero_clearance_disables_the_detour():
    g0 = sp.SortGoals(**{**G.__dict__, "clearance_m": 0.0})
    xy, side = np.array([[-0.06, 0.0], [0.0, 0.0]]), np.array([1.0, -1.0])
    np.testing.assert_allclose(sp.chip_goal(xy, side, 0, g0), [0.1, 0.0])


def test_a_detour_never_aims_outside_the_safe_box():
    # goals at the box's edge and a dark chip just outside it, touching the light chip's lane:
    # the point beside it lies outside the box and is clipped back
    g = sp.SortGoals(**{**G.__dict__, "goal_x_m": 0.15, "done_x_m": 0.14})
    xy, side = np.array([[0.13, 0.0], [0.165, 0.01]]), np.array([1.0, -1.0])
    assert sp.blocking_chip(xy, side, 0, np.array([0.15, 0.0]), g) == 1
    np.testing.assert_allclose(sp.chip_goal(xy, side, 0, g), [g.safe_half_m, 0.01 - REACH], atol=1e-12)

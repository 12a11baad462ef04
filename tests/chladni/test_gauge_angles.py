"""The averaged-field gauge (MuJoCo, resolved hopping contact) against Appendix A's -grad(W^2)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from feedsim.chladni.gauge_plant import GaugePlant, measure, measure_local
from feedsim.chladni.modal_field import forced_response

# a 7 x 3 grid of set-up 1 at 60 Hz; the drive is the forced response scaled 2.4x (peak amplitude
# 0.3 mm) so that the peak acceleration ratio Gamma = omega^2 |W| / g spans 0.9 .. 3.6
POINTS = np.array([[x, y] for x in (0.06, 0.12, 0.18, 0.24, 0.30, 0.44, 0.48) for y in (0.08, 0.2, 0.32)])
SCALE = 2.4


@pytest.fixture(scope="module")
def plant():
    return GaugePlant.build()


@pytest.fixture(scope="module")
def survey(plant):
    return measure(forced_response(1, 60.0), POINTS, scale=SCALE, duration_s=3.0, plant=plant)


def test_drift_direction_matches_minus_grad_w2_within_10_degrees(survey):
    # Appendix A's law holds in full contact where the ball slides without hopping (Gamma < 1) and where
    # it hops with Gamma >= 2.45: at least 12 points, each within the 10 degrees
    good = [g for g in survey if g.gamma < 1.0 or g.gamma >= 2.45]
    errs = [math.degrees(g.angle_error_rad) for g in good]
    assert len(good) >= 12
    assert max(errs) <= 10.0, errs


def test_drift_reverses_in_the_period_doubling_window(survey):
    # the disagreement docs/chladni-modes.md reports: for 1.7 <= Gamma <= 2.1 the hopping ball drifts
    # *away* from the node (angle error ~180 degrees); if this changes, the docs must change with it
    window = [g for g in survey if 1.7 <= g.gamma <= 2.1]
    assert len(window) >= 5
    assert all(math.degrees(g.angle_error_rad) > 150.0 for g in window)


def test_flat_patch_gives_no_drift_and_the_drift_flips_with_the_phase(plant):
    # no slope: nothing to drift along; W -> -W reverses -W grad W and so must the drift
    a, s = 0.2e-3, 2e-3
    res = measure_local([a, a, -a], [0, s, s], [0, 0, 0], 60.0, duration_s=2.0, plant=plant)
    flat, pos, neg = (g.measured for g in res)
    assert np.linalg.norm(flat) < 0.1 * np.linalg.norm(pos)  # rounding-level drift vs the sloped one
    assert pos[0] < 0 < neg[0]
    assert abs(pos[1]) < 0.05 * abs(pos[0]) and abs(neg[1]) < 0.05 * abs(neg[0])


def test_patch_tracks_the_plate_motion(survey):
    # the servo + feed-forward patch follows the prescribed plate height within 1 % of the amplitude
    # although the hopping ball's impacts load it
    for g in survey:
        assert g.tracking_error_m <= 0.01 * g.amplitude_m

"""Conveying theory: closed-form regime boundaries against the point-mass steady state."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.bowl import conveying as cv

PSI, THETA, MU = np.deg2rad(20.0), np.deg2rad(3.0), 0.4


def test_thresholds_closed_forms():
    t = cv.thresholds_g(PSI, THETA, MU)
    # Boothroyd: A_f = (sin th + mu cos th) / (cos psi + mu sin psi), A_n = cos th / sin psi
    assert t["forward_slide"] == pytest.approx((np.sin(THETA) + MU * np.cos(THETA)) / (np.cos(PSI) + MU * np.sin(PSI)))
    assert t["hop"] == pytest.approx(np.cos(THETA) / np.sin(PSI))
    # a vertical vibration line never slides on a level track; a horizontal one never hops
    assert np.isinf(cv.thresholds_g(0.0, 0.0, MU)["hop"])


@pytest.mark.parametrize("psi_deg,theta_deg,mu", [(20, 3, 0.4), (30, 0, 0.3), (10, 5, 0.6)])
def test_no_sliding_below_forward_sliding_acceleration(psi_deg, theta_deg, mu):
    """Just below min(A_f, A_b) the part sticks (zero speed); 5 % above A_f it slides forward."""
    psi, th = np.deg2rad(psi_deg), np.deg2rad(theta_deg)
    t = cv.thresholds_g(psi, th, mu)
    a_stick = 0.98 * min(t["forward_slide"], t["backward_slide"], t["hop"])
    r = cv.steady_state([a_stick, 1.05 * t["forward_slide"]], 50.0, psi, th, mu, steps_per_cycle=1000, max_cycles=12)
    assert r.motion[0] == "stick" and r.speed_m_s[0] == 0.0
    assert r.motion[1] in ("slide", "hop") and r.slide_m[1] >= 0.0
    assert r.form[1] in ("forward-slide", "forward-backward-slide", "hop-slide")


def test_no_hopping_below_g_normal():
    """No flight while A sin psi < g cos theta; flight just above it."""
    t = cv.thresholds_g(PSI, THETA, MU)["hop"]
    r = cv.steady_state([0.99 * t, 1.05 * t], 60.0, PSI, THETA, MU, steps_per_cycle=1000, max_cycles=20)
    assert list(r.motion) == ["slide", "hop"]
    assert r.flight_fraction[0] == 0.0 and r.jump_m[0] == 0.0
    assert r.flight_fraction[1] > 0.0


def test_speed_increases_with_amplitude_and_converges_in_dt():
    """Mean speed grows with amplitude in the sliding regime; halving dt moves it < 3 %
    (first-order slip-event timing at 1000 steps per cycle)."""
    a = np.array([0.8, 1.5, 2.5])
    r1 = cv.steady_state(a, 60.0, PSI, THETA, MU, steps_per_cycle=1000, max_cycles=20)
    r2 = cv.steady_state(a, 60.0, PSI, THETA, MU, steps_per_cycle=2000, max_cycles=20)
    assert np.all(np.diff(r1.speed_m_s) > 0)
    assert np.all(np.abs(r1.speed_m_s - r2.speed_m_s) <= 0.03 * np.abs(r2.speed_m_s))
    assert np.all(r1.converged)


def test_backward_on_steep_slope():
    """On a slope steeper than the friction angle's reach the part slides back (speed < 0)."""
    r = cv.steady_state(1.0, 60.0, np.deg2rad(5), np.deg2rad(15), 0.3, steps_per_cycle=1000, max_cycles=20)
    assert r.speed_m_s < 0

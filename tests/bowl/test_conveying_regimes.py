"""Conveying theory where no steady conveying exists (runaway slopes, mu = 0) and long flights."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feedsim.bowl import conveying as cv
from feedsim.cli import main

PSI = np.deg2rad(20.0)


def test_runaway_steeper_than_friction_angle():
    """|slope| > atan(mu): no drive holds the part (friction impulse <= mu x normal impulse per period)."""
    mu = 0.4
    steep = -np.deg2rad(30.0)
    r = cv.steady_state([0.0, 1.5, 3.5], 30.0, PSI, steep, mu, steps_per_cycle=500, max_cycles=10)
    assert list(r.motion) == ["runaway"] * 3
    assert np.all(np.isnan(r.speed_m_s)) and not np.any(r.converged)
    # just inside the friction angle (atan 0.4 = 21.8 deg) the same track holds the part at rest,
    # and a drive conveys it at a finite, converged speed
    held = cv.steady_state([0.0, 1.5], 30.0, PSI, -np.deg2rad(21.0), mu, steps_per_cycle=500, max_cycles=20)
    assert held.motion[0] == "stick" and held.speed_m_s[0] == 0.0
    assert np.all(held.converged) and np.all(np.isfinite(held.speed_m_s))
    # the criterion is symmetric: climbing steeper than atan(mu) slides back down
    assert cv.runaway(np.deg2rad(25.0), mu) and not cv.runaway(np.deg2rad(20.0), mu)


def test_mu_zero_no_conveying():
    """mu = 0: no tangential force; level track -> free (no conveying), any slope -> runaway."""
    r = cv.steady_state([0.0, 1.5], 30.0, PSI, [0.0, np.deg2rad(3.0)], 0.0, steps_per_cycle=500, max_cycles=10)
    assert list(r.motion) == ["free", "runaway"]
    assert np.all(np.isnan(r.speed_m_s))


def _flight_fraction_closed_form(a_g, f, psi, th, periods=120):
    """Independent of the integrator: the relative normal motion in closed form from each take-off
    (h(t) = -g_n tau^2/2 + (a_n/w^2)(sin w t - sin w t_s) - (a_n/w) cos(w t_s) tau), landing at its
    first root (dense scan), plastic: the next flight starts at once if the track then accelerates
    down faster than g (N < 0), else at the next take-off phase.  Flight time over ``periods``
    after the first 20."""
    g, w = 9.81, 2 * np.pi * f
    an, gn = a_g * g * np.sin(psi), g * np.cos(th)
    phase0 = np.pi + np.arcsin(gn / an)  # N = gn + an sin(w t) < 0 for phase in (phase0, 3 pi - phase0)
    tau = np.linspace(1e-9, 20 / f, 200001)
    t_s, t_end, t_warm = phase0 / w, (20 + periods) / f, 20 / f
    flight = 0.0
    while t_s < t_end:
        t = t_s + tau
        h = -gn * tau**2 / 2 + an / w**2 * (np.sin(w * t) - np.sin(w * t_s)) - an / w * np.cos(w * t_s) * tau
        up = np.argmax(h > 0)  # first rise (round-off can put h(1e-9) just below 0)
        t_l = t_s + tau[up + np.argmax(h[up:] < 0)]
        flight += max(0.0, min(t_l, t_end) - max(t_s, t_warm))
        if gn + an * np.sin(w * t_l) < 0:
            t_s = t_l
        else:
            t_s = (np.ceil((w * t_l - phase0) / (2 * np.pi)) * 2 * np.pi + phase0) / w
    return flight / (periods / f)


def test_long_flight_at_high_frequency():
    """50 g at 1000 Hz: a flight lasts several periods.  The model measures whole flights (window of
    periods), so d_j > 0 and the flight fraction matches the closed-form flights."""
    r = cv.steady_state(50.0, 1000.0, PSI, 0.0, 0.4, steps_per_cycle=500, max_cycles=20)
    frac = _flight_fraction_closed_form(50.0, 1000.0, PSI, 0.0)
    assert r.window_cycles > 1 and r.converged
    assert r.motion == "hop" and r.jump_m > 0 and 0 < r.flight_fraction < 1
    # 2 %: a 7-period window over an orbit whose period need not divide it, dt = T / 500 timing
    assert r.flight_fraction == pytest.approx(frac, rel=0.02)
    # 4.5 g at 30 Hz: flights longer than half a period chain over two (window 2); 1 %: dt = T / 500
    r = cv.steady_state(4.5, 30.0, PSI, 0.0, 0.4, steps_per_cycle=500, max_cycles=20)
    assert r.window_cycles == 2
    assert r.flight_fraction == pytest.approx(_flight_fraction_closed_form(4.5, 30.0, PSI, 0.0), rel=0.01)


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cli_states_runaway_and_no_conveying(capsys):
    base = ["bowl", "convey", "--accel-g", "0", "--freq", "30", "--angle-deg", "20"]
    rc, out, _ = _run(capsys, [*base, "--slope-deg", "-30", "--mu", "0.4"])
    assert rc == 0 and out.splitlines()[0].startswith("motion runaway: no steady speed")
    rc, out, _ = _run(capsys, [*base, "--slope-deg", "-30", "--mu", "0.4", "--json"])
    d = json.loads(out)
    assert rc == 0 and d["motion"] == "runaway" and d["speed_m_s"] is None and d["converged"] is False
    rc, out, _ = _run(capsys, [*base, "--slope-deg", "0", "--mu", "0"])
    assert rc == 0 and "no conveying" in out.splitlines()[0]


def test_excursion_bounds_the_run():
    """disp_end accumulates every integrated cycle (the start-up transient included): after one period
    it is that period's displacement (speed / f with a 1-period window), after two the first plus the
    second's; disp_min/max bracket the start (0) and the end."""
    args = (2.0, 30.0, np.deg2rad(20.0), 0.0, 0.4)
    one = cv.steady_state(*args, steps_per_cycle=400, max_cycles=1)
    two = cv.steady_state(*args, steps_per_cycle=400, max_cycles=2)
    assert one.cycles_run == 1 and two.cycles_run == 2
    assert float(one.disp_end_m) == pytest.approx(float(one.speed_m_s) / 30.0, rel=1e-12)  # rounding only
    second = float(two.disp_end_m) - float(one.disp_end_m)
    assert second == pytest.approx(float(two.speed_m_s) / 30.0, rel=1e-9)  # rounding only
    for r in (one, two):
        lo, hi, end = float(r.disp_min_m), float(r.disp_max_m), float(r.disp_end_m)
        assert lo <= min(0.0, end) and hi >= max(0.0, end)
    assert float(two.disp_min_m) < 0.0  # the first half period slides back (the track accelerates forward)


def test_violent_start_runs_backwards():
    """50 g, 30 Hz: from rest on the track the first half period slides the part back (the track
    accelerates forward at 46 g under it, friction holds 0.4 x 17 g); the excursion's low end is below
    zero by more than the track's stroke although the steady speed is forward."""
    r = cv.steady_state(50.0, 30.0, np.deg2rad(20.0), 0.0, 0.4, steps_per_cycle=200, max_cycles=1)
    stroke = 50.0 * cv.G / (2 * np.pi * 30.0) ** 2
    assert float(r.disp_min_m) < -stroke
    steady = cv.steady_state(50.0, 30.0, np.deg2rad(20.0), 0.0, 0.4, steps_per_cycle=100)
    assert float(steady.speed_m_s) > 0

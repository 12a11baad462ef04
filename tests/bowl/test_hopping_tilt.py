"""``hopping.integrate_tilt`` skips settled stretches (audit finding 2): the same result as stepping
through every step, and a long dwell (small alpha) costs samples x settling steps, not dwell / dt."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.bowl import hopping


def _stepped(e_over_h, dwell_s, rate2, period_s, phases):
    """The integration without skips: every step of min(period / 40, dwell / n) (the reference)."""
    n = len(e_over_h)
    dt = min(period_s / 40.0, dwell_s / n)
    t0 = np.arange(phases) / phases * period_s
    phi, dphi, t_tip = np.zeros(phases), np.zeros(phases), np.full(phases, np.inf)
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(int(np.ceil(dwell_s / dt))):
            t = k * dt
            ek = float(e_over_h[min(int(t / dwell_s * n), n - 1)])
            w = np.sqrt(np.maximum(rate2(t0 + t + 0.5 * dt), 0.0))
            y, dy = phi + ek, dphi
            ch, sh = np.cosh(w * dt), np.sinh(w * dt)
            ws = np.where(w > 0, w, 1.0)
            y_new = np.where(w > 0, y * ch + dy / ws * sh, y + dy * dt)
            dphi = np.where(w > 0, y * ws * sh + dy * ch, dy)
            phi = y_new - ek
            back = phi <= 0
            phi = np.where(back, 0.0, phi)
            dphi = np.where(back, np.maximum(dphi, 0.0), dphi)
            t_tip = np.where((phi >= hopping.TIP_ANGLE_RAD) & ~np.isfinite(t_tip), t + dt, t_tip)
            phi = np.minimum(phi, 10.0)
            if np.isfinite(t_tip).all():
                break
    return t_tip, phi


def _drive_rate(scale):
    def rate2(t):
        return hopping.normal_accel(t, *hopping.TRAP_DRIVE) * scale

    return rate2


@pytest.mark.parametrize("seed", range(6))
def test_skipping_settled_stretches_changes_nothing(seed):
    """Profiles with supported (e < 0) and overhanging samples, some too shallow to tip in one sample:
    t_tip and the final tilt agree with plain stepping to rounding (1e-12: the same operations, only
    the skipped steps, which change nothing, are left out)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 16))
    e = rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-6, -2, n)
    e[rng.random(n) < 0.3] = 0.0
    dwell = float(rng.uniform(0.5, 20.0))
    rate2 = _drive_rate(float(rng.uniform(200.0, 2000.0)))
    got = hopping.integrate_tilt(e, dwell, rate2, 1.0 / hopping.TRAP_DRIVE[1], 8)
    ref = _stepped(e, dwell, rate2, 1.0 / hopping.TRAP_DRIVE[1], 8)
    for a, b in zip(got, ref, strict=True):
        assert np.array_equal(np.isinf(a), np.isinf(b))
        assert a[np.isfinite(a)] == pytest.approx(b[np.isfinite(b)], rel=1e-12, abs=1e-12)


def test_a_very_long_dwell_costs_settling_steps_only():
    """A 1e12 s dwell (the old loop: 8e14 steps) with supported samples and one overhang: the drive is
    evaluated at most a few hundred times per sample (settling takes ~tau ln(10 h / e) / dt steps)."""
    calls = []
    rate = _drive_rate(800.0)

    def rate2(t):
        calls.append(1)
        return rate(t)

    e = np.array([-1e-3, 0.0, -1e-4, 1e-4, -1e-3])
    t_tip, phi = hopping.integrate_tilt(e, 1e12, rate2, 1.0 / hopping.TRAP_DRIVE[1], 8)
    assert np.isfinite(t_tip).all() and np.all(t_tip > 0.6e12) and np.all(t_tip < 0.8e12)  # tips in sample 3
    assert len(calls) < 500 * len(e)

"""The jet (eq. 4): field, rigid decomposition, closed motion, force map (eq. 2), rotations method."""

from __future__ import annotations

import math

import numpy as np
import pytest

from feedsim.upm import jets, rotations, theory

KW = dict(center_xy=(0.03, -0.02), direction_xy=(0.6, 0.8), amplitude_m_s=0.2, rho_m=0.04)


def test_period_is_three_over_f() -> None:
    assert jets.jet_period_s() == pytest.approx(3 / 35)
    assert jets.jet_period_s(50.0) == pytest.approx(0.06)
    with pytest.raises(ValueError):
        jets.jet_period_s(0.0)


def test_velocity_shapes_and_centre_reduces_to_eq3() -> None:
    pts = np.array([[0.0, 0.0], [0.1, 0.05], [0.03, -0.02]])
    t = np.linspace(0, jets.jet_period_s(), 50)
    v = jets.jet_velocity(pts, t, **KW)
    assert v.shape == (50, 3, 2)
    assert jets.jet_velocity(pts, 0.01, **KW).shape == (3, 2)
    tau = 2 * math.pi * 35 * t
    expected = 0.2 * (np.cos(tau) - np.cos(2 * tau))[:, None] * np.array([0.6, 0.8])
    assert np.allclose(v[:, 2], expected, atol=1e-15)  # at C only the translation of eq. 3 remains


def test_rigid_decomposition_reproduces_field_everywhere() -> None:
    rng = np.random.default_rng(0)
    pts = rng.uniform(-0.2, 0.2, (40, 2))
    t = rng.uniform(0, 1, 17)
    v = jets.jet_velocity(pts, t, **KW)
    v_ref, omega = jets.plate_rigid_velocity_jet(t, **KW)
    perp = np.stack([-pts[:, 1], pts[:, 0]], axis=1)
    assert np.allclose(v, v_ref[:, None, :] + omega[:, None, None] * perp[None], atol=1e-14)


def test_displacement_is_closed_and_integrates_the_velocity() -> None:
    period = jets.jet_period_s()
    t = np.linspace(0, period, 20001)
    x, th = jets.plate_rigid_displacement_jet(t, **KW)
    v, w = jets.plate_rigid_velocity_jet(t, **KW)
    assert np.allclose(x[0], x[-1], atol=1e-15) and th[0] == pytest.approx(th[-1], abs=1e-15)  # closed
    dt = t[1] - t[0]
    assert np.allclose(np.gradient(x, dt, axis=0)[1:-1], v[1:-1], atol=2e-5)  # central difference O(dt^2)
    assert np.allclose(np.gradient(th, dt)[1:-1], w[1:-1], atol=2e-4)
    assert np.allclose(x.mean(axis=0), 0.0, atol=1e-6)  # zero-mean pose


def test_force_map_at_centre_is_corollary1_along_d() -> None:
    f = jets.jet_force_map(
        np.array([KW["center_xy"]]), center_xy=KW["center_xy"], direction_xy=KW["direction_xy"], rho_m=0.04
    )[0]
    # midpoint rule on a sign with 4 jumps per period: error < 4 / 24000
    assert f == pytest.approx(np.array([0.6, 0.8]) / 3, abs=2e-4)


def test_force_map_matches_generic_integrator_and_is_amplitude_free() -> None:
    p = np.array([[0.05, 0.01]])
    f = jets.jet_force_map(p, center_xy=(0, 0), direction_xy=(0, 1), rho_m=0.03)[0]
    for amp in (0.05, 0.7):
        fn = lambda t, amp=amp: jets.jet_velocity(  # noqa: E731
            p, t, center_xy=(0, 0), direction_xy=(0, 1), amplitude_m_s=amp, rho_m=0.03
        )[:, 0]
        ref = theory.mean_coulomb_force(fn, jets.jet_period_s(), 60_000)
        assert np.allclose(f, ref, atol=3e-4)  # two quadratures of a field with jumps: O(1/n)


def test_force_map_symmetry_and_decay() -> None:
    rho = 0.05
    pts = np.array([[0.02, 0.01], [-0.02, 0.01]])
    f = jets.jet_force_map(pts, center_xy=(0, 0), direction_xy=(0, 1), rho_m=rho)
    # mirror x -> -x with d along y: f_x flips, f_y stays (midpoint-rule noise 1e-4)
    assert f[0, 0] == pytest.approx(-f[1, 0], abs=1e-4) and f[0, 1] == pytest.approx(f[1, 1], abs=1e-4)
    prof = jets.jet_radial_profile(np.array([0.0, 0.5, 1.0, 2.0, 4.0]) * rho, rho_m=rho)
    assert np.all(np.diff(prof) < 0)  # focused: decays monotonically away from C
    assert prof[0] == pytest.approx(1 / 3, abs=2e-3)  # 6000 samples per period
    assert jets.jet_focus_radius_m(rho) == pytest.approx(2 * rho)
    r_half = jets.jet_half_force_radius_m(rho)
    assert 0.0 < r_half < jets.jet_focus_radius_m(rho)
    assert jets.jet_half_force_radius_m(2 * rho) == pytest.approx(2 * r_half, rel=1e-3)  # scale-free


def test_jet_components_are_mutually_non_feeding() -> None:
    """§2: sin(2t/3) is non-feeding with cos(2t) (Lemma 1) and with cos(t) (common root)."""
    t = np.linspace(0, 6 * math.pi, 60_000, endpoint=False)
    for comp in (np.cos(2 * t), np.cos(t)):
        v = comp + 0.8 * np.sin(2 * t / 3)
        assert abs(theory.mean_coulomb_force_samples(v)) < 1e-6  # symmetric: exact up to quadrature


def test_bad_arguments() -> None:
    with pytest.raises(ValueError):
        jets.jet_velocity(np.zeros((2, 2)), 0.0, center_xy=(0, 0), direction_xy=(1, 1), amplitude_m_s=1, rho_m=1)
    with pytest.raises(ValueError):
        jets.jet_velocity(np.zeros((2, 3)), 0.0, center_xy=(0, 0), direction_xy=(1, 0), amplitude_m_s=1, rho_m=1)
    with pytest.raises(ValueError):
        jets.jet_force_map(np.zeros((1, 2)), center_xy=(0, 0), direction_xy=(1, 0), rho_m=-1)


def test_rotations_method_solves_and_is_ill_conditioned_compared_to_jets() -> None:
    rng = np.random.default_rng(2)
    pts = np.array([[-0.03, -0.03], [0.03, -0.03], [0.03, 0.03], [-0.04, 0.05]])  # >= 6 cm apart
    disp = rng.uniform(-0.005, 0.005, (4, 2))
    centers = rotations.ring_centers(pts, 8, radius_m=0.15)
    k, cond, res = rotations.solve_durations(pts, disp, centers, drift_speed_m_s=0.01)
    assert k.shape == (8,) and res < 1e-12  # M = 2N square system: exact solve
    assert cond == pytest.approx(rotations.condition_number(pts, centers))
    assert cond > 5  # rotations are far from orthogonal
    u = rotations.rotation_matrix(pts, centers)
    assert np.allclose(u @ k * 0.01, disp.reshape(-1), atol=1e-12)
    assert np.all(rotations.rotation_crosstalk(pts, centers, k) >= 1 - 1e-12)
    with pytest.raises(ValueError):
        rotations.solve_durations(pts, disp, centers[:7], drift_speed_m_s=0.01)  # M < 2N
    ct = rotations.jet_crosstalk(pts, rho_m=0.01)
    assert np.allclose(np.diag(ct), 1.0, atol=2e-3)  # force at its own centre: 1/3 (6000 samples)
    off = ct[~np.eye(4, dtype=bool)]
    assert off.max() < 0.2  # parts >= 6 cm apart, rho = 1 cm: a jet barely moves the others


def test_rotation_field_is_unit_tangent() -> None:
    u = rotations.rotation_field(np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]]), (0.0, 0.0))
    assert np.allclose(u, [[0, 1], [-1, 0], [0, 0]])

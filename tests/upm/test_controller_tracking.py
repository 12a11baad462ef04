"""Plate controller: feed-forward tracking of eq. 4, coil-lag inverse, accelerometer calibration."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.upm import calibration as cal
from feedsim.upm import feedforward as fwd
from feedsim.upm import parts
from feedsim.upm import plant as upm_plant
from feedsim.upm import trajectory as tr
from feedsim.upm.plant import UpmPlant

TRUE_GAIN = np.array([0.85, 1.10, 0.95, 1.20])
TRUE_TAU_S = np.array([6.0e-4, 9.0e-4, 1.2e-3, 7.5e-4])
POINTS = np.array([[0.1, -0.05], [0.2, 0.2], [-0.2, -0.2]])  # jet centre and two plate corners


@pytest.fixture(scope="module")
def plant():
    root = parts.load_scene()
    parts.apply_regime(root)
    return UpmPlant.from_root(root)


def _jet(**kw):
    args = dict(center_xy=np.array([0.1, -0.05]), direction_xy=np.array([0.6, 0.8]), amplitude_m_s=0.15, rho_m=0.05)
    args.update(kw)
    return tr.jet_trajectory(n_periods=2, timestep_s=1e-4, **args)


def _tracking_rms(plant, traj, calib):
    plant.reset()
    plan = fwd.plan_feedforward(traj, plant.params, calib, act0=np.zeros(4))
    _, states = plant.run_coils(plan.ctrl, return_states=True)
    err = fwd.field_velocity_error(plant.plate_velocities(states), traj.qd[1:], POINTS)
    peak = fwd.field_velocity_error(np.zeros_like(traj.qd), traj.qd, POINTS).max()
    return np.sqrt(np.mean(err**2, axis=0)) / peak, plan


def test_jet_trajectory_matches_jets_module_and_is_closed():
    from feedsim.upm import jets

    traj = _jet(lead_s=0.0)
    v, w = jets.plate_rigid_velocity_jet(
        traj.t_s, center_xy=(0.1, -0.05), direction_xy=(0.6, 0.8), amplitude_m_s=0.15, rho_m=0.05
    )
    np.testing.assert_allclose(traj.qd[: len(traj) // 2, :2], v[: len(traj) // 2], atol=1e-12)
    np.testing.assert_allclose(traj.qd[: len(traj) // 2, 2], w[: len(traj) // 2], atol=1e-12)
    full = _jet()
    np.testing.assert_allclose(full.q[[0, -1]], 0.0, atol=1e-12)  # starts and ends at home
    np.testing.assert_allclose(full.qd[[0, -1]], 0.0, atol=1e-12)  # at rest
    # q is the integral of qd: trapezoid error h^2 T max|qddd| / 12 ~ 2e-5 of max|q| here.
    integ = np.concatenate([[0.0], np.cumsum(0.5 * (full.qd[1:, 0] + full.qd[:-1, 0]) * 1e-4)])
    assert np.max(np.abs(integ - full.q[:, 0])) < 1e-4 * np.max(np.abs(full.q[:, 0]))


def test_coil_command_inverse_matches_slow_filter_reference():
    rng = np.random.default_rng(3)
    forces = rng.normal(0, 50, (200, 4))
    calib = fwd.CoilCalibration(TRUE_GAIN, TRUE_TAU_S)
    u = fwd.coil_commands(forces, calib, 1e-4)
    act = forces[0] / TRUE_GAIN
    out = [TRUE_GAIN * act]
    for n in range(len(u)):  # MuJoCo's filterexact, written out step by step
        act = act + (u[n] - act) * (1 - np.exp(-1e-4 / TRUE_TAU_S))
        out.append(TRUE_GAIN * act)
    np.testing.assert_allclose(np.array(out), forces, atol=1e-9)


def test_feedforward_tracks_the_jet_with_nominal_coils(plant):
    plant.set_true_coils(np.ones(4), np.full(4, 7.5e-4))
    rms, plan = _tracking_rms(plant, _jet(), fwd.CoilCalibration.nominal(plant.params))
    assert plan.saturation < 1.0
    # 1 % of the peak field speed: the model is exact up to MuJoCo's integration (~0.1 % measured).
    assert np.all(rms < 0.01), rms


def test_calibration_recovers_coil_gains_and_lags_from_accelerometers(plant):
    plant.set_true_coils(TRUE_GAIN, TRUE_TAU_S)
    rep = cal.calibrate(plant, accel_noise_m_s2=0.5, rng=np.random.default_rng(1))
    np.testing.assert_allclose(rep.calib.gain, TRUE_GAIN, rtol=0.005)  # measured 0.02 % with noise
    np.testing.assert_allclose(rep.calib.tau_s, TRUE_TAU_S, rtol=0.03)  # measured 0.3 %
    assert np.all(rep.residual < 0.01)  # the first-order coil model explains the response
    rms_nom, _ = _tracking_rms(plant, _jet(), fwd.CoilCalibration.nominal(plant.params))
    rms_cal, _ = _tracking_rms(plant, _jet(), rep.calib)
    assert np.all(rms_nom > 0.02)  # +-20 % coil spread: uncalibrated errors measure 3-8 % of peak
    assert np.all(rms_cal < 0.01)  # calibrated: within 1 % of the peak field speed
    plant.set_true_coils(np.ones(4), np.full(4, 7.5e-4))


def test_pd_feedback_reduces_the_error_of_a_miscalibrated_feedforward(plant):
    plant.set_true_coils(TRUE_GAIN, TRUE_TAU_S)
    traj = _jet()
    nominal = fwd.CoilCalibration.nominal(plant.params)
    plant.reset()
    open_loop = upm_plant.run_closed_loop(plant, traj, nominal, None)
    plant.reset()
    closed = upm_plant.run_closed_loop(plant, traj, nominal, fwd.PdGains.for_bandwidth(plant.params))
    e_ol = fwd.field_velocity_error(open_loop[:, 3:], traj.qd, POINTS[:1])
    e_cl = fwd.field_velocity_error(closed[:, 3:], traj.qd, POINTS[:1])
    # 30 Hz PD against 20-60 % coil errors at 23-70 Hz: measured ratio 0.54.
    assert np.sqrt(np.mean(e_cl**2)) < 0.7 * np.sqrt(np.mean(e_ol**2))
    plant.set_true_coils(np.ones(4), np.full(4, 7.5e-4))


def test_plate_acceleration_from_two_corner_accelerometers_closed_form():
    sites = np.array([[0.19, 0.19], [-0.19, -0.19]])
    ac, alpha, w = np.array([3.0, -2.0]), 40.0, 5.0
    acc = np.array([ac + alpha * np.array([-p[1], p[0]]) - w**2 * p for p in sites])
    np.testing.assert_allclose(cal.plate_acceleration_from_accelerometers(acc, sites), [3.0, -2.0, 40.0])
    with pytest.raises(ValueError, match="symmetrically"):
        cal.plate_acceleration_from_accelerometers(acc, np.array([[0.19, 0.19], [0.1, -0.19]]))


def test_blend_starts_at_the_measured_state_and_returns_to_the_reference():
    traj = _jet()
    q0, qd0 = np.array([1e-4, -2e-4, 1e-3]), np.array([0.01, 0.0, -0.05])
    b = tr.blend_initial_error(traj, q0, qd0, blend_time_s=0.01)
    np.testing.assert_allclose(b.q[0], q0, atol=1e-15)
    np.testing.assert_allclose(b.qd[0], qd0, atol=1e-15)
    late = b.t_s > 0.15
    assert np.max(np.abs(b.q[late] - traj.q[late])) < 1e-8  # e(t) ~ t exp(-t/tb): 1e-6 of e0

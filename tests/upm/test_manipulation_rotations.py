"""Rotations-method plant side: the rotation motion, its Coulomb drift and its run through the coils."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from feedsim.contact import coulomb
from feedsim.contact.upm import MU_PART
from feedsim.upm import feedforward as fwd
from feedsim.upm import manipulator as mp
from feedsim.upm import parts
from feedsim.upm import rotations_plant as rp
from feedsim.upm.plant import UpmPlant

G = 9.81  # |g| of models/upm (MuJoCo's default gravity), m/s^2

CENTER = np.array([0.12, -0.05])


def test_rotation_is_closed_and_spins_about_its_centre():
    traj = rp.rotation_trajectory(center_xy=CENTER, omega0_rad_s=2.0, n_periods=3, timestep_s=1e-4)
    np.testing.assert_allclose(traj.q[-1], 0.0, atol=1e-12)  # closed motion, back at home
    np.testing.assert_allclose(traj.qd[-1], 0.0, atol=1e-12)
    # Velocity of the plate point at C: v_centre + omega C^perp = 0 at every sample.
    v_c = traj.qd[:, :2] + traj.qd[:, 2:3] * np.array([-CENTER[1], CENTER[0]])
    assert np.abs(v_c).max() < 1e-12
    assert np.abs(traj.qd[:, 2]).max() == pytest.approx(2 * 2.0, rel=1e-3)  # peak |g| = 2


def test_free_parts_drift_tangentially_with_the_sense():
    pts = np.array([[0.0, 0.0], [-0.1, 0.08], [0.05, 0.1]])
    tangent = np.stack([-(pts - CENTER)[:, 1], (pts - CENTER)[:, 0]], axis=1)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    for sense in (1.0, -1.0):
        traj = rp.rotation_trajectory(center_xy=CENTER, omega0_rad_s=2.0, n_periods=3, timestep_s=1e-4, sense=sense)
        d = coulomb.predict_free_part_displacement(traj, pts, mu=0.3, gravity_m_s2=G)
        cos = (d * tangent).sum(1) / np.linalg.norm(d, axis=1)
        assert np.all(sense * cos > 0.98)  # along the unit tangential field of rotations.py
    # Every part moves about the same amount: the rotation field has unit magnitude everywhere.
    mags = np.linalg.norm(d, axis=1)
    assert mags.min() > 0.6 * mags.max()


def test_run_rotation_through_the_voice_coils_moves_free_pennies_like_the_coulomb_model():
    root = parts.load_scene()
    pts = np.array([[0.0, 0.0], [-0.08, 0.06]])
    for i, xy in enumerate(pts):
        parts.add_penny(root, name=f"p{i}", xy_m=xy)
    parts.apply_regime(root)
    plant = UpmPlant.from_root(root)
    mujoco.mj_step(plant.model, plant.data, 1000)
    calib = fwd.CoilCalibration.nominal(plant.params)
    man = mp.JetManipulator(plant, calib, mp.JetSettings())
    w0 = rp.feasible_omega0(plant, calib, CENTER, 3.0, 0.9)
    assert 0 < w0 <= 3.0
    rec = rp.run_rotation(man, CENTER, w0, 3, 1.0)
    assert rec.saturation < 1.0
    traj = rp.rotation_trajectory(center_xy=CENTER, omega0_rad_s=w0, n_periods=3, timestep_s=1e-4)
    pred = coulomb.predict_free_part_displacement(traj, rec.xy_before, mu=MU_PART, gravity_m_s2=G, coast_s=0.03)
    sim = rec.xy_after - rec.xy_before
    # Scaled-load MuJoCo pennies vs point Coulomb: per-pulse agreement ~0.1 mm (docs/upm.md).
    np.testing.assert_allclose(sim, pred, atol=3e-4)
    assert rp.rotation_crosstalk_measured([rec]) > 0.5  # a rotation moves every part

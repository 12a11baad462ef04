"""Round-robin jets: the focused part moves along the jet, others much less; Coulomb predictor."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from feedsim.contact import coulomb
from feedsim.upm import feedforward as fwd
from feedsim.upm import manipulator as mp
from feedsim.upm import parts, predictions
from feedsim.upm import trajectory as tr
from feedsim.upm.plant import UpmPlant

G = 9.81  # |g| of models/upm (MuJoCo's default gravity), m/s^2

START = np.array([[0.0, 0.0], [0.08, 0.03], [-0.05, 0.08]])


@pytest.fixture()
def manipulator():
    root = parts.load_scene()
    for i, xy in enumerate(START):
        parts.add_penny(root, name=f"p{i}", xy_m=xy)
    parts.apply_regime(root)
    plant = UpmPlant.from_root(root)
    mujoco.mj_step(plant.model, plant.data, 1000)
    return mp.JetManipulator(plant, fwd.CoilCalibration.nominal(plant.params), mp.JetSettings())


def test_focused_penny_moves_along_each_jet_direction_and_others_much_less(manipulator):
    along, focused, others = [], [], []
    for k in range(4):
        d = np.array([np.cos(k * np.pi / 2 + 0.3), np.sin(k * np.pi / 2 + 0.3)])
        rec = manipulator.jet(0, manipulator.plant.part_xy()[0], d, 1)
        disp = rec.xy_after - rec.xy_before
        along.append(disp[0] @ d)
        focused.append(np.hypot(*disp[0]))
        others.extend(np.hypot(*disp[1:].T))
        assert rec.saturation < 1.0
    along, focused = np.array(along), np.array(focused)
    assert np.all(along > 0.8 * focused)  # direction within ~37 deg of the jet's (measured < 15)
    assert 0.002 < along.mean() < 0.012  # Coulomb point model predicts ~4.5 mm per period pair
    # Cross-talk: pennies 8-9 cm away move ~0.1 of the focused one (Coulomb and MuJoCo alike).
    assert np.mean(others) < 0.25 * focused.mean()


def test_coulomb_prediction_matches_mujoco_for_the_focused_penny(manipulator):
    recs = [manipulator.jet(0, manipulator.plant.part_xy()[0], np.array([0.0, 1.0]), 1) for _ in range(3)]
    pa, sa, pc, sc = predictions.prediction_checks(
        recs, 0.05, 0.3, 1e-4, 35.0, radius_m=parts.PENNY.radius_m, gravity_m_s2=manipulator.plant.gravity_m_s2()
    )
    # Flat-disc Coulomb vs scaled-load MuJoCo penny: measured within 2 % (docs/upm.md); 10 %.
    assert sa == pytest.approx(pa, rel=0.1)
    assert sc == pytest.approx(pc, abs=0.05)  # cross-talk ratios: measured within 0.01


def test_alternating_spin_cancels_the_tangential_drift_of_far_parts():
    far = np.array([[0.12, 0.0], [0.0, 0.12], [-0.12, 0.0]])
    kw = dict(center_xy=np.zeros(2), direction_xy=np.array([0.0, 1.0]), amplitude_m_s=0.1, rho_m=0.05)
    same = tr.jet_trajectory(n_periods=2, timestep_s=1e-4, alternate_spin=False, **kw)
    alt = tr.jet_trajectory(n_periods=2, timestep_s=1e-4, **kw)
    d_same = np.hypot(*coulomb.predict_free_part_displacement(same, far, mu=0.3, gravity_m_s2=G).T)
    d_alt = np.hypot(*coulomb.predict_free_part_displacement(alt, far, mu=0.3, gravity_m_s2=G).T)
    # Drift mu g pi^2 / w1^2 = 1.3 mm per period without alternation (feedsim.upm.trajectory.jet_trajectory).
    assert np.all(d_same > 2e-3)
    assert np.all(d_alt < 0.3 * d_same)
    centre = coulomb.predict_free_part_displacement(alt, np.zeros((1, 2)), mu=0.3, gravity_m_s2=G)[0]
    assert centre[1] > 5 * abs(centre[0]) and centre[1] > 2e-3  # the focused part still feeds along +y


def test_tracking_noise_has_the_requested_spread(manipulator):
    manipulator.tracking_noise_m = 0.001
    manipulator.rng = np.random.default_rng(5)
    true = manipulator.plant.part_xy()
    samples = np.array([manipulator.track() - true for _ in range(400)])
    assert samples.std() == pytest.approx(0.001, rel=0.1)  # 2400 samples: std error ~1.5 %
    assert abs(samples.mean()) < 2e-4


def test_amplitude_is_reduced_where_the_coils_would_saturate(manipulator):
    near = manipulator.amplitude_for(np.zeros(2), np.array([1.0, 0.0]))
    corner = manipulator.amplitude_for(np.array([0.18, 0.18]), np.array([1.0, 0.0]))
    assert near == pytest.approx(manipulator.settings.amplitude_m_s)
    assert corner < near  # a spin about a far centre swings the whole plate

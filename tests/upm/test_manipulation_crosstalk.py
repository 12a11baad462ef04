"""Free discs under a jet: MuJoCo against the flat-face Coulomb reference (docs/upm.md, "Cross-talk")."""

from __future__ import annotations

import json

import numpy as np
import pytest

from feedsim.cli import main
from feedsim.contact import coulomb
from feedsim.upm import trajectory as tr
from feedsim.upm.crosstalk_study import StudyOptions, pulse_study

G = 9.81  # |g| of models/upm (MuJoCo's default gravity), m/s^2

RADII = (0.0, 0.04, 0.08, 0.12)  # focus, inside 2 rho, at 2 rho - 2 cm, beyond


@pytest.fixture(scope="module")
def penny_scaled():
    return pulse_study("penny", amplitude_m_s=0.15, radii_m=RADII)


def _mag(rows) -> np.ndarray:
    return np.hypot(*np.asarray(rows).T)


def test_free_pennies_reproduce_flat_face_coulomb_sliding(penny_scaled):
    r = penny_scaled
    err = _mag(np.asarray(r["sim_m"]) - np.asarray(r["flat_disc_m"]))
    # Measured 0.06 mm RMS, 0.11 max over 7 radii; 0.3 mm is 7 % of the focused displacement.
    assert err.max() < 3e-4
    focused_sim, focused_ref = _mag(r["sim_m"])[0], _mag(r["flat_disc_m"])[0]
    assert focused_sim == pytest.approx(focused_ref, rel=0.05)  # measured 0.2 %
    assert max(r["hop_m"]) < 2e-5  # scaled load: no lift-off (measured 2 um; unscaled 0.2 mm)
    assert r["contacts_per_disc"] == 4  # multiccd: 4 support points per disc


def test_free_chip_focused_displacement_matches_the_flat_face_with_rms_radius_support():
    r = pulse_study("chip_light", amplitude_m_s=0.25, radii_m=(0.0, 0.06, 0.12))
    sim, ref = _mag(r["sim_m"]), _mag(r["flat_disc_m"])
    # Support at a / sqrt(2): measured 3 % low (rim points: 19 % low); 8 % bound.
    assert sim[0] == pytest.approx(ref[0], rel=0.08)
    assert np.all(np.abs(sim[1:] - ref[1:]) < 3e-4)  # far chips: measured <= 0.15 mm


def test_unscaled_free_contact_lifts_and_random_walks(penny_scaled):
    # Characterises MuJoCo's convex-cone lift, the reason for the load scaling: under their own
    # weight free pennies hop and wander ~3x farther than Coulomb sliding allows.
    r = pulse_study("penny", amplitude_m_s=0.15, radii_m=RADII, options=StudyOptions(load_factor=1.0))
    far_unscaled = _mag(r["sim_m"])[1:].mean()
    far_ref = _mag(penny_scaled["flat_disc_m"])[1:].mean()
    assert far_unscaled > 1.8 * far_ref  # measured 3.3x on 6 radii
    assert max(r["hop_m"]) > 5e-5  # measured 0.06-0.18 mm


def test_flat_disc_reference_of_a_tiny_disc_is_the_point_part_model():
    traj = tr.jet_trajectory(
        center_xy=np.zeros(2),
        direction_xy=np.array([0.6, 0.8]),
        amplitude_m_s=0.2,
        rho_m=0.05,
        n_periods=2,
        timestep_s=1e-4,
    )
    pts = np.array([[0.0, 0.0], [0.05, -0.02], [-0.1, 0.07]])
    point = coulomb.predict_free_part_displacement(traj, pts, mu=0.3, gravity_m_s2=G)
    tiny, _ = coulomb.predict_flat_disc_displacement(
        traj, pts, radius_m=1e-5, mu=0.3, gravity_m_s2=G, n_rings=1, n_sectors=4
    )
    # Regularised sgn (band 0.3 mm/s) vs exact stick-slip: measured 0.03 mm on 4 mm.
    np.testing.assert_allclose(tiny, point, atol=1e-4)


def test_flat_disc_spins_less_than_the_plate_and_feeds_less_than_a_point_at_the_focus():
    traj = tr.jet_trajectory(
        center_xy=np.zeros(2),
        direction_xy=np.array([0.0, 1.0]),
        amplitude_m_s=0.15,
        rho_m=0.05,
        n_periods=2,
        timestep_s=1e-4,
    )
    pts = np.zeros((1, 2))
    point = coulomb.predict_free_part_displacement(traj, pts, mu=0.3, gravity_m_s2=G)[0, 1]
    chip, spin = coulomb.predict_flat_disc_displacement(traj, pts, radius_m=0.0195, mu=0.3, gravity_m_s2=G)
    # Friction torque 2/3 mu m g a cannot follow the plate's +-6 rad/s at 23 Hz.
    assert 0.0 < spin[0] < 0.5 * 2 * 0.15 / 0.05
    assert 0.7 * point < chip[0, 1] < 0.95 * point  # measured 0.83: the face sees the spin slip


def test_cli_crosstalk_json(capsys):
    rc = main(["upm", "crosstalk", "--part", "penny", "--amplitude", "0.1", "--json"])
    out, err = capsys.readouterr()
    assert rc == 0 and err == ""
    payload = json.loads(out)
    assert len(payload["sim_m"]) == len(payload["radii_m"]) == 7
    assert payload["crosstalk_sim"] < 0.5  # free pennies beyond 2 rho move far less than the focus

"""The MuJoCo force gauge against eq. 7: |sim - numeric| <= 0.02 mu m g (issue 4).

Default run: a seeded subset of the full case list plus the settings checks; ``-m slow`` runs
every case and a small robustness sweep of the contact settings.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from feedsim.contact import upm as contact
from feedsim.upm import gauge, gauge_drive, theory

TOL = 0.02  # mu m g: the goal for every (n1, n2, psi, b) case
SEED = 4  # chooses the default-run subset

FULL_CASES = [
    (1, 2, 0.0, 1.0),  # Corollary 1 peak, 1/3
    (1, 2, 0.0, 0.5),  # the paper's b = 1/2, ~0.24
    (1, 2, math.pi / 2, 1.0),  # Theorem 1 trough, -1/3
    (1, 2, 0.3, 1.0),  # Theorem 1 on a slope
    (1, 2, 0.5, 1.5),  # b > 1, no closed form
    (1, 3, 0.3, 1.0),  # Lemma 1 (odd-odd): 0
    (3, 5, 1.1, 0.7),  # Lemma 1 (odd-odd): 0
    (1, 2, theory.lemma2_zero_phase(1, 2), 1.0),  # Lemma 2 (pure sines): 0
    (2, 3, theory.lemma2_zero_phase(2, 3), 0.6),  # Lemma 2 (pure sines), b != 1: 0
    (2, 3, 0.0, 1.0),  # 1/5
    (2, 3, 0.1, 1.0),  # Theorem 1 slope
    (1, 4, 0.2, 1.0),  # Theorem 1 slope
    (2, 5, 0.0, 1.0),  # 1/21 (Fig. 7)
    (3, 4, 0.2, 1.0),  # higher harmonics
]


def _subset() -> list[tuple[int, int, float, float]]:
    rng = np.random.default_rng(SEED)
    idx = sorted(rng.choice(len(FULL_CASES), size=3, replace=False).tolist())
    return [FULL_CASES[0]] + [FULL_CASES[i] for i in idx if i != 0]


def _errors(cases, config=None) -> np.ndarray:
    sim = gauge.measure_two_sinusoid(cases, config)
    exact = np.array([theory.mean_force_two_sinusoid(*c) for c in cases])
    return sim - exact


def test_gauge_subset_within_tolerance() -> None:
    cases = _subset()
    err = _errors(cases)
    assert np.all(np.abs(err) <= TOL), dict(zip(map(str, cases), np.round(err, 4), strict=True))


def test_gauge_scene_uses_the_upm_contact_settings() -> None:
    cfg = gauge.GaugeConfig()
    model = mujoco.MjModel.from_xml_string(gauge.build_gauge_mjcf(np.zeros((1, 2)), cfg).to_xml_string())
    assert model.opt.timestep == contact.TIMESTEP_S
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert np.allclose(model.pair_solref[0], contact.SOLREF)
    assert np.allclose(model.pair_solimp[0], contact.SOLIMP)
    # the regime conditions of contact.py hold for the gauge: no lift-off, small friction lead
    v_peak = cfg.amplitude_m_s * 2.5  # |cos| + b |cos| with b <= 1.5
    # measured (docs/upm-theory.md): errors stay < 0.012 mu m g up to Pi_lift ~ 8, 0.05 at Pi ~ 20
    assert contact.lift_number(cfg.mu, v_peak, cfg.normal_load_g * float(np.linalg.norm(model.opt.gravity))) < 2.0
    assert contact.lead_angle_rad(5 * 2 * math.pi * cfg.freq_hz) < 0.15


def test_gauge_readouts_are_consistent() -> None:
    """Normal force is the load, the plate tracks its reference, spring and contact readouts agree."""
    res = gauge.measure_two_sinusoid_full([(1, 2, 0.0, 0.5)], gauge.GaugeConfig())[0]
    assert res.normal[0] == pytest.approx(1.0, abs=0.01)  # mean N = load: momentum balance over whole cycles
    assert res.tracking_error_m_s < 1e-3  # 0.5 % of the 0.2 m/s amplitude
    # spring + damper force = friction in the mean (the part's momentum is periodic)
    assert res.spring_force[0, 0] == pytest.approx(res.force[0, 0], abs=2e-3)
    assert res.force[0, 0] == pytest.approx(theory.mean_force_two_sinusoid(1, 2, 0.0, 0.5), abs=TOL)


def test_default_mujoco_contact_fails_the_goal() -> None:
    """Negative control: MuJoCo's default 20 ms solref leads the friction sign by 1/b = 10 ms."""
    soft = gauge.GaugeConfig(contact_overrides={"solref": (0.02, 1.0), "solimp": (0.9, 0.95, 0.001, 0.5, 2.0)})
    err = _errors([FULL_CASES[0]], soft)
    assert abs(err[0]) > 0.05


@pytest.mark.slow
def test_gauge_full_grid_within_tolerance() -> None:
    err = _errors(FULL_CASES)
    assert np.all(np.abs(err) <= TOL), dict(zip(map(str, FULL_CASES), np.round(err, 4), strict=True))


@pytest.mark.slow
@pytest.mark.parametrize(
    "overrides",
    [
        {"timestep": 5e-5, "solref": (1e-4, 2.0)},
        {"timestep": 5e-5},
        {"solref": (2e-4, 4.0)},
        {"solref": (2e-4, 1.0)},
        {"cone": "pyramidal"},
        {"impratio": 10.0, "noslip_iterations": 5},
    ],
)
def test_gauge_robust_to_contact_settings(overrides: dict) -> None:
    cases = FULL_CASES[:6]
    err = _errors(cases, gauge.GaugeConfig(contact_overrides=overrides))
    assert np.all(np.abs(err) <= TOL), np.round(err, 4)


@pytest.mark.slow
@pytest.mark.parametrize(
    "kw",
    [
        {"hold": "rigid"},  # no horizontal freedom at all instead of the spring
        {"part": "chip"},
        {"contact": "point"},
        {"normal_load_g": 1.0, "amplitude_m_s": 0.2 / 150},  # own weight only, slow plate: same Pi numbers
    ],
)
def test_gauge_variants(kw: dict) -> None:
    cases = FULL_CASES[:6]
    err = _errors(cases, gauge.GaugeConfig(**kw))
    assert np.all(np.abs(err) <= TOL), np.round(err, 4)


def test_plate_feedforward_matches_mujoco_inverse_dynamics() -> None:
    """The vectorised closed-form feed-forward equals MuJoCo's mj_rne (slow reference)."""
    cfg = gauge.GaugeConfig(contact="point")
    model = mujoco.MjModel.from_xml_string(gauge.build_gauge_mjcf(np.zeros((1, 2)), cfg).to_xml_string())
    t = np.arange(2001) * model.opt.timestep
    g, w = gauge.jet_field(t, direction_xy=(0.3, 0.954), amplitude_m_s=0.3, rho_m=0.02, freq_hz=35.0)
    ref = gauge_drive.reference_from_field(t, g, w)
    acc = np.diff(ref.v, axis=0) / model.opt.timestep
    fast = gauge_drive.plate_inverse_dynamics(model, ref.q[:-1], ref.v[:-1], acc)
    slow = gauge_drive.plate_inverse_dynamics_rne(model, ref.q[:-1], ref.v[:-1], acc)
    assert np.allclose(fast, slow, rtol=1e-9, atol=1e-7)  # same equations; float round-off only

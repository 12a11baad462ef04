"""A *free* penny on the vibrating plate: MuJoCo's drift velocity against 1-D Coulomb physics.

This is the regime of the ``models/upm/`` scenes (parts under their own weight); see
docs/upm-theory.md, "Free parts": no contact setting reaches the held-part accuracy here.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from feedsim.contact import upm as contact
from feedsim.upm import gauge, theory

CASES = [(1, 2, 0.0, 0.5), (1, 2, 0.0, 1.0), (1, 2, 0.5, 0.7), (2, 3, 0.0, 1.0), (1, 3, 0.3, 1.0)]
AMP, MU, F = 0.2, 0.3, 35.0
G = 9.81  # |g| of the gauge model (MuJoCo's default opt.gravity)


@functools.lru_cache(maxsize=1)
def _coulomb() -> np.ndarray:
    return np.array(
        [theory.coulomb_drift_velocity(*c, amplitude_m_s=AMP, mu=MU, freq_hz=F, gravity_m_s2=G) for c in CASES]
    )


def test_coulomb_drift_reference_agrees_with_footnote2() -> None:
    ref = _coulomb()
    fn2 = np.array([theory.equilibrium_velocity(*c) * AMP for c in CASES])
    # footnote 2 ignores the part's velocity ripple mu g / omega = 0.013 m/s: agreement to ~0.006
    assert np.allclose(ref, fn2, atol=0.006)
    assert abs(ref[4]) < 1e-3  # Lemma 1 (odd-odd): no drift


def test_free_part_drift_in_the_free_regime() -> None:
    v = gauge.measure_free_drift(CASES, gauge.free_part_config(n_cycles=30, mu=MU, amplitude_m_s=AMP))
    # measured max 0.0082 m/s (hops of ~15 um scatter the drift): bound at 5 % of the amplitude
    assert np.all(np.abs(v - _coulomb()) <= 0.05 * AMP), np.round(v - _coulomb(), 4)


def test_held_part_settings_do_not_transfer_to_free_parts() -> None:
    """With the gauge's stiff solref a free penny hops (Pi_lift ~ 60) and loses most of its drift."""
    cfg = gauge.free_part_config(mu=MU, amplitude_m_s=AMP, contact_overrides={"solref": contact.SOLREF})
    v = gauge.measure_free_drift(CASES[:1], cfg)
    assert v[0] < 0.7 * _coulomb()[0]


def test_free_part_config_is_free() -> None:
    with pytest.raises(ValueError):
        gauge.measure_free_drift(CASES[:1], gauge.GaugeConfig())

"""Reznik & Canny §5: Theorem 1, Lemmas 1-3, Corollaries 1-2 and footnote 2 against numerics.

The exact integrator (sign-change roots) is checked against an independent sample-based
integrator, and each closed-form result against the exact integrator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from feedsim.upm import theory

# coprime pairs with exactly one even member (Theorem 1's hypothesis), n2 > n1
FEEDING_PAIRS = [
    (n1, n2) for n1 in range(1, 5) for n2 in range(n1 + 1, 7) if math.gcd(n1, n2) == 1 and (n1 + n2) % 2 == 1
]
ODD_PAIRS = [(1, 3), (1, 5), (3, 5), (3, 7), (5, 7)]
PSI_GRID = np.linspace(-math.pi, math.pi, 37)


def sampled(n1: int, n2: int, psi: float, b: float, n: int = 200_000) -> float:
    """Independent reference: the sample integrator on a fine grid."""
    return theory.mean_coulomb_force(lambda t: theory.two_sinusoid_velocity(t, n1, n2, psi, b), 2 * math.pi, n)


@pytest.mark.parametrize(("n1", "n2"), FEEDING_PAIRS)
def test_theorem1_triangle_wave_matches_exact_integral_over_psi_grid(n1: int, n2: int) -> None:
    for psi in PSI_GRID:
        exact = theory.mean_force_two_sinusoid(n1, n2, psi, 1.0)
        # root-based integral is exact up to root precision (~1e-12)
        assert exact == pytest.approx(theory.theorem1_force(n1, n2, psi), abs=1e-9)


@pytest.mark.parametrize(("n1", "n2"), FEEDING_PAIRS[:4])
def test_theorem1_matches_independent_sample_integration(n1: int, n2: int) -> None:
    for psi in PSI_GRID[::6]:
        # 2e5 samples with linear zero-crossing interpolation: error < 1e-6
        assert sampled(n1, n2, psi, 1.0) == pytest.approx(theory.theorem1_force(n1, n2, psi), abs=1e-6)


@settings(max_examples=60, deadline=None)
@given(n1=st.integers(1, 6), n2=st.integers(1, 6), psi=st.floats(-10, 10), b=st.floats(0, 3))
def test_exact_integrator_agrees_with_sample_integrator(n1: int, n2: int, psi: float, b: float) -> None:
    # sample integrator: 2e5 samples, second order; near-tangent roots bound the error by ~1e-5
    assert theory.mean_force_two_sinusoid(n1, n2, psi, b) == pytest.approx(sampled(n1, n2, psi, b), abs=2e-5)


def test_theorem1_period_and_amplitude() -> None:
    for n1, n2 in FEEDING_PAIRS:
        period = 2 * math.pi / (n1 * n2)
        amp = 1.0 / (n2 * n2 - n1 * n1)
        assert theory.theorem1_force(n1, n2, 0.0) == pytest.approx(amp, abs=1e-15)
        assert theory.theorem1_force(n1, n2, period / 2) == pytest.approx(-amp, abs=1e-12)
        assert theory.mean_force_two_sinusoid(n1, n2, 0.3 + period, 1.0) == pytest.approx(
            theory.mean_force_two_sinusoid(n1, n2, 0.3, 1.0), abs=1e-9
        )  # exact integral: root precision


def test_figure9_values() -> None:
    """Fig. 9's three curves: peaks 1/3, 1/5, 1/15 at psi = 0."""
    for (n1, n2), peak in (((1, 2), 1 / 3), ((2, 3), 1 / 5), ((1, 4), 1 / 15)):
        assert theory.mean_force_two_sinusoid(n1, n2, 0.0, 1.0) == pytest.approx(peak, abs=1e-9)


@pytest.mark.parametrize(("n1", "n2"), ODD_PAIRS)
def test_lemma1_odd_odd_pairs_never_feed(n1: int, n2: int) -> None:
    rng = np.random.default_rng(1)
    assert theory.lemma1_applies(n1, n2)
    for psi, b in zip(rng.uniform(-4, 4, 12), rng.uniform(0, 3, 12), strict=True):
        assert abs(theory.mean_force_two_sinusoid(n1, n2, psi, b)) < 1e-9  # exact up to root precision
        assert theory.theory_force(n1, n2, psi, b) == 0.0


@pytest.mark.parametrize(("n1", "n2"), FEEDING_PAIRS + ODD_PAIRS)
def test_lemma2_common_root_phase_gives_zero_for_any_b(n1: int, n2: int) -> None:
    psi = theory.lemma2_zero_phase(n1, n2)
    assert theory.roots_aligned(n1, n2, psi)
    for b in (0.2, 0.5, 1.0, 1.7, 3.0):
        # at b = n1 / n2 the common root is triple: float rounding locates it only to eps^(1/3)
        assert abs(theory.mean_force_two_sinusoid(n1, n2, psi, b)) < 2e-5
        assert theory.theory_force(n1, n2, psi, b) == 0.0


def test_lemma2_is_the_pure_sine_case_of_eq6() -> None:
    """sin(n1 t) + b sin(n2 t) (eq. 6, phi = 0) is odd, so its mean sign vanishes."""
    for n1, n2 in FEEDING_PAIRS:
        v = lambda t, n1=n1, n2=n2: np.sin(n1 * t) + 0.7 * np.sin(n2 * t)  # noqa: E731
        assert abs(theory.mean_coulomb_force(v, 2 * math.pi, 100_000)) < 1e-9  # odd: symmetric samples


@pytest.mark.parametrize(("n1", "n2"), FEEDING_PAIRS)
def test_lemma3_one_even_harmonic_feeds(n1: int, n2: int) -> None:
    assert theory.lemma3_feeding_possible(n1, n2)
    # Lemma 3's construction (peaks opposed, b near 1) feeds; eq. 23 gives its value at b = 1
    for b in (0.9, 1.0, 1.1):
        assert abs(theory.mean_force_two_sinusoid(n1, n2, 0.0, b)) > 1e-3


def test_lemma3_sign_sum_of_eq11() -> None:
    """Eq. 11: at b = 1, psi = 0, the alpha*beta equal sub-intervals have one more + than -."""
    for n1, n2 in FEEDING_PAIRS:
        ab = n2 * n2 - n1 * n1
        mids = (np.arange(ab) + 0.5) * 2 * math.pi / ab
        signs = np.sign(theory.two_sinusoid_velocity(mids, n1, n2, 0.0, 1.0))
        assert signs.sum() == 1
        assert theory.mean_force_two_sinusoid(n1, n2, 0.0, 1.0) == pytest.approx(1 / ab, abs=1e-9)


def test_corollary1_global_maximum_is_one_third() -> None:
    best = max(
        abs(theory.mean_force_two_sinusoid(n1, n2, psi, 1.0))
        for n1 in range(1, 6)
        for n2 in range(1, 8)
        for psi in np.linspace(0, 2 * math.pi, 49)
        if n1 != n2
    )
    assert best == pytest.approx(1 / 3, abs=1e-9)  # exact integral
    n1, n2, psi, f = theory.corollary1_best()
    assert theory.mean_force_two_sinusoid(n1, n2, psi, 1.0) == pytest.approx(f, abs=1e-9)


def test_corollary1_maximum_over_amplitude_ratio_too() -> None:
    """b = 1 is the best amplitude ratio for (1, 2, 0) (the paper picks b = 1/2 for speed)."""
    bs = np.linspace(0.05, 3.0, 60)
    vals = [theory.mean_force_two_sinusoid(1, 2, 0.0, b) for b in bs]
    assert max(vals) <= 1 / 3 + 1e-9  # exact integral
    assert bs[int(np.argmax(vals))] == pytest.approx(1.0, abs=0.06)  # grid step 0.05


def test_corollary2_peak_alignment_gives_theorem1_extremum() -> None:
    for n1, n2 in FEEDING_PAIRS:
        # positive peak of cos(n1 t) at t = 0 meets the positive peak of cos(n2 (t - psi)) iff
        # n2 psi is a multiple of 2 pi: the theorem's +-1/(n2^2 - n1^2)
        psi = 2 * math.pi / n2
        assert abs(theory.mean_force_two_sinusoid(n1, n2, psi, 1.0)) == pytest.approx(1 / (n2 * n2 - n1 * n1), abs=1e-9)


def test_paper_b_half_value_and_equilibrium_velocity() -> None:
    f_half = theory.mean_force_two_sinusoid(1, 2, 0.0, 0.5)
    assert f_half == pytest.approx(0.24, abs=0.002)  # the paper quotes "about 0.24 mu m g"
    assert theory.theory_force(1, 2, 0.0, 0.5) is None  # no closed form for b != 1
    vp_half = theory.equilibrium_velocity(1, 2, 0.0, 0.5)
    vp_one = theory.equilibrium_velocity(1, 2, 0.0, 1.0)
    # footnote 2: the mean of sgn(v - v_p) vanishes at v_p (bisection tolerance 1e-12)
    assert abs(theory.mean_force_two_sinusoid(1, 2, 0.0, 0.5, part_velocity=vp_half)) < 1e-9
    assert abs(theory.mean_force_two_sinusoid(1, 2, 0.0, 1.0, part_velocity=vp_one)) < 1e-9
    assert vp_half > vp_one > 0  # the paper: b = 1/2 "yields a higher equilibrium velocity"


def test_equilibrium_velocity_is_zero_for_non_feeding_motions() -> None:
    assert abs(theory.equilibrium_velocity(1, 3, 0.4, 0.8)) < 1e-9  # Lemma 1 symmetry v(t) = -v(t - pi)
    assert abs(theory.equilibrium_velocity(1, 2, theory.lemma2_zero_phase(1, 2), 0.8)) < 1e-9


def test_gcd_reduction_and_role_swap() -> None:
    # (2, 4) is (1, 2) in time 2t with phase 2 psi; swapping the roles flips the sign
    for psi in (0.0, 0.1, 0.7):
        assert theory.mean_force_two_sinusoid(2, 4, psi, 1.0) == pytest.approx(
            theory.mean_force_two_sinusoid(1, 2, 2 * psi, 1.0), abs=1e-9
        )
        assert theory.theory_force(2, 1, psi, 1.0) == pytest.approx(-theory.theorem1_force(1, 2, psi), abs=1e-12)
        assert theory.mean_force_two_sinusoid(2, 1, psi, 1.0) == pytest.approx(
            theory.theory_force(2, 1, psi, 1.0), abs=1e-9
        )


def test_sign_change_roots_are_roots() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        n1, n2 = rng.integers(1, 7, 2)
        psi, b = rng.uniform(-3, 3), rng.uniform(0, 2)
        r = theory.sign_change_roots(int(n1), int(n2), psi, b)
        assert len(r) <= 2 * max(n1, n2)
        assert np.all(np.abs(theory.two_sinusoid_velocity(r, int(n1), int(n2), psi, b)) < 1e-9)


def test_triangle_wave() -> None:
    x = np.linspace(-10, 10, 1001)
    d = theory.triangle_wave(x)
    assert np.all(np.abs(d) <= 1 + 1e-15)
    assert np.allclose(d, theory.triangle_wave(x + 2 * math.pi), atol=1e-12)
    assert theory.triangle_wave(0.0) == 1.0 and theory.triangle_wave(math.pi) == pytest.approx(-1.0)
    assert theory.triangle_wave(math.pi / 2) == pytest.approx(0.0, abs=1e-15)


def test_generic_integrator_planar_and_bad_shapes() -> None:
    t = np.linspace(0, 2 * math.pi, 1000, endpoint=False)
    v = np.stack([np.cos(t), np.sin(t)], axis=1)  # rotating unit vector: mean zero
    assert np.allclose(theory.mean_coulomb_force_samples(v), 0.0, atol=1e-12)
    with pytest.raises(ValueError):
        theory.mean_coulomb_force_samples(np.zeros((4, 3)))
    with pytest.raises(ValueError):
        theory.mean_force_two_sinusoid(0, 2, 0.0)
    with pytest.raises(ValueError):
        theory.mean_force_two_sinusoid(1, 2, float("nan"))
    with pytest.raises(ValueError):
        theory.theorem1_force(1, 3, 0.0)

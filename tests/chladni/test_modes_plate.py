"""Rayleigh-Ritz plate modes against closed forms, published tables and their own convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from feedsim.chladni.plate import DEFAULT_PLATE, Plate
from feedsim.chladni.plate_modes import (
    Basis1D,
    _basis,
    beam_functions,
    beam_roots,
    edge_basis,
    plate_modes,
    rayleigh_ritz,
    setup_basis,
)
from feedsim.errors import InputError

SQUARE = Plate(length_m=1.0, width_m=1.0, thickness_m=0.01, poisson_ratio=0.3)


def _lam(modes, plate):
    """Leissa's frequency parameter omega a^2 sqrt(rho h / D)."""
    return modes.omega * plate.length_m**2 * math.sqrt(plate.mass_per_area / plate.flexural_rigidity)


def test_beam_roots_match_the_classical_values():
    # textbook beta*l of clamped-free, free-free and simply supported beams (to the digits printed)
    assert beam_roots("C", "F", 3) == pytest.approx((1.875104, 4.694091, 7.854757), abs=2e-6)
    assert beam_roots("F", "F", 3) == pytest.approx((4.730041, 7.853205, 10.995608), abs=2e-6)
    assert beam_roots("S", "S", 4) == pytest.approx([math.pi * k for k in (1, 2, 3, 4)], abs=1e-10)


@pytest.mark.parametrize("ends", [("C", "F"), ("F", "F"), ("C", "S")])
def test_beam_functions_meet_their_end_conditions_and_are_normalised(ends):
    length = 0.5
    fs = [f for f in beam_functions(*ends, length, 12) if f.rigid < 0]
    x, w = np.polynomial.legendre.leggauss(200)
    x, w = 0.5 * length * (x + 1), 0.5 * length * w
    need = {"C": (0, 1), "S": (0, 2), "F": (2, 3)}
    for f in fs:
        for end, s in ((ends[0], 0.0), (ends[1], length)):
            for d in need[end]:
                # relative to the derivative's natural size beta^d (exact conditions: rounding only)
                assert abs(f(np.array(s), d)) <= 1e-9 * f.beta**d
        assert np.sum(w * f(x) ** 2) / length == pytest.approx(1.0, rel=1e-10)
        # derivative 1 against a central difference of derivative 0
        h = 1e-6
        s = np.linspace(0.01, length - 0.01, 7)
        assert np.allclose(f(s, 1), (f(s + h) - f(s - h)) / (2 * h), rtol=0, atol=1e-6 * f.beta)


def test_simply_supported_plate_is_exact():
    # sine beam functions are the exact SSSS modes: omega_mn = pi^2 ((m/a)^2 + (n/b)^2) sqrt(D / rho h)
    p = Plate(length_m=0.5, width_m=0.4, thickness_m=0.003, poisson_ratio=0.33)
    m = rayleigh_ritz(*edge_basis(p, ("S", "S"), ("S", "S"), 5), p)
    c = math.sqrt(p.flexural_rigidity / p.mass_per_area) * math.pi**2
    exact = sorted(c * ((i / p.length_m) ** 2 + (j / p.width_m) ** 2) for i in range(1, 6) for j in range(1, 6))
    assert m.omega[:10] == pytest.approx(exact[:10], rel=1e-9)


def test_plate_strip_limit_is_the_clamped_free_beam():
    # with only the constant y function the Ritz problem is the beam of rigidity D: omega = (beta L)^2 sqrt(D/rho h L^4)
    p = DEFAULT_PLATE
    bx, _ = setup_basis(1, p, 6)
    f0 = beam_functions("F", "F", p.width_m, 1)
    by = _basis(p.width_m, f0)
    assert isinstance(by, Basis1D) and by.size == 1
    m = rayleigh_ritz(bx, by, p)
    beam = [
        bl**2 * math.sqrt(p.flexural_rigidity / (p.mass_per_area * p.length_m**4)) for bl in beam_roots("C", "F", 6)
    ]
    assert m.omega == pytest.approx(beam, rel=1e-9)


def test_cantilever_square_plate_matches_leissa():
    # Leissa (1969, Table 4.41, nu = 0.3, 6 x 6 beam functions): the same method and basis size must agree
    leissa = [3.4917, 8.5246, 21.429, 27.331, 31.111]
    m6 = rayleigh_ritz(*setup_basis(1, SQUARE, 6), SQUARE)
    assert _lam(m6, SQUARE)[:5] == pytest.approx(leissa, rel=2e-4)  # Leissa prints 5 digits
    # a larger basis lowers every value (Ritz values are upper bounds), by under 1 %
    m12 = rayleigh_ritz(*setup_basis(1, SQUARE, 12), SQUARE)
    lam12 = _lam(m12, SQUARE)[:5]
    assert np.all(lam12 <= np.asarray(leissa) * (1 + 2e-4))
    assert lam12 == pytest.approx(leissa, rel=1e-2)


def test_free_square_plate_matches_leissa():
    # Leissa FFFF square, nu = 0.3: three rigid modes, then 13.489, 19.789, 24.432, 35.024 (twice)
    m = rayleigh_ritz(*edge_basis(SQUARE, ("F", "F"), ("F", "F"), 6), SQUARE)
    lam = _lam(m, SQUARE)
    assert np.all(lam[:3] < 1e-4)  # rigid-body modes (round-off only)
    assert lam[3:8] == pytest.approx([13.489, 19.789, 24.432, 35.024, 35.024], rel=2e-4)


@pytest.mark.parametrize("setup", [1, 2])
def test_first_ten_frequencies_converge(setup):
    f8 = plate_modes(setup, DEFAULT_PLATE, 8).freq_hz[:10]
    f12 = plate_modes(setup, DEFAULT_PLATE, 12).freq_hz[:10]
    f16 = plate_modes(setup, DEFAULT_PLATE, 16).freq_hz[:10]
    elastic = slice(0 if setup == 1 else 1, 10)
    # monotone from above (Ritz upper bounds) up to rounding
    assert np.all(f12[elastic] <= f8[elastic] * (1 + 1e-9))
    assert np.all(f16[elastic] <= f12[elastic] * (1 + 1e-9))
    # 12 -> 16 functions changes no frequency by more than 0.3 % (the documented convergence)
    assert np.max(np.abs(f16[elastic] / f12[elastic] - 1)) < 3e-3


def test_modes_are_mass_normalised():
    m = plate_modes(1)
    p = m.plate
    x, wx = np.polynomial.legendre.leggauss(80)
    x, wx = 0.5 * p.length_m * (x + 1), 0.5 * p.length_m * wx
    y, wy = np.polynomial.legendre.leggauss(80)
    y, wy = 0.5 * p.width_m * (y + 1), 0.5 * p.width_m * wy
    gx, gy = np.meshgrid(x, y, indexing="ij")
    ww = np.outer(wx, wy)
    for k in range(5):
        w = m.shape(k, gx, gy)
        assert p.mass_per_area * np.sum(ww * w * w) == pytest.approx(1.0, rel=1e-6)


def test_setup2_every_mode_vanishes_on_the_hinge_and_mode1_is_the_rigid_rotation():
    m = plate_modes(2)
    p = m.plate
    x = np.linspace(0, p.length_m, 23)
    for k in range(12):
        w_hinge = m.shape(k, x, np.full_like(x, 0.5 * p.width_m))
        w_edge = m.shape(k, x, np.zeros_like(x))
        assert np.max(np.abs(w_hinge)) <= 1e-9 * max(np.max(np.abs(w_edge)), 1.0)
    assert m.freq_hz[0] < 1e-3  # rigid rotation about the hinge (0 Hz up to round-off)
    y = np.linspace(0, p.width_m, 9)
    w0 = m.shape(0, np.full_like(y, 0.2), y)
    assert np.allclose(w0, w0[-1] * (y - 0.2) / 0.2, atol=1e-9)  # linear in y: a rotation


def test_narrow_plate_node_matches_the_beam_node():
    # a 50 cm x 4 cm clamped-free strip: its second bending mode's node sits at the beam's x/L = 0.7834
    p = Plate(length_m=0.5, width_m=0.04, thickness_m=0.002)
    from feedsim.chladni.modal_field import mode_node_lines, node_x_on_line

    m = plate_modes(1, p, 8)
    k = 1  # torsion modes of a narrow strip are far higher; the 2nd mode is the 2nd bending mode
    xs = node_x_on_line(mode_node_lines(m, k, 401), 0.02)
    assert xs == pytest.approx([0.7834 * 0.5], abs=2e-3)  # 2 mm: plate (1 - nu^2) and grid effects


def test_bad_plates_are_input_errors():
    for kw in ({"thickness_m": -1.0}, {"width_m": float("nan")}, {"poisson_ratio": 0.6}, {"thickness_m": 0.2}):
        with pytest.raises(InputError):
            Plate(**kw)

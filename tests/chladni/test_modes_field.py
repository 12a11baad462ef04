"""Forced response, the averaged field -kappa nu grad|W|^2 and node lines (source paper Appendix A, Figs. 4-5)."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.chladni.modal_field import (
    forced_response,
    modal_field,
    mode_node_lines,
    node_x_on_line,
    plate_grid,
    response_node_lines,
)
from feedsim.chladni.plate import DEFAULT_PLATE
from feedsim.chladni.plate_modes import plate_modes
from feedsim.errors import InputError

RNG = np.random.default_rng(7)
PTS = np.column_stack([RNG.uniform(0.01, 0.49, 400), RNG.uniform(0.01, 0.39, 400)])


def _w2_exact(resp, pts):
    w, _, _ = resp.amplitude_and_gradient(pts, gradient=False, exact=True)
    return np.abs(w) ** 2


@pytest.mark.parametrize(("setup", "freq"), [(1, 60.0), (1, 100.0), (2, 20.0)])
def test_grad_w2_matches_finite_differences(setup, freq):
    r = forced_response(setup, freq)
    w, wx, wy = r.amplitude_and_gradient(PTS, exact=True)
    g = np.stack([2 * (w.conj() * wx).real, 2 * (w.conj() * wy).real], axis=1)
    h = 1e-6
    ex = np.array([h, 0.0])
    ey = np.array([0.0, h])
    fd = np.stack(
        [
            (_w2_exact(r, PTS + ex) - _w2_exact(r, PTS - ex)) / (2 * h),
            (_w2_exact(r, PTS + ey) - _w2_exact(r, PTS - ey)) / (2 * h),
        ],
        axis=1,
    )
    scale = np.abs(g).max()
    assert np.abs(g - fd).max() <= 1e-6 * scale  # central differences: O(h^2 k^3) ~ 1e-9 relative, rounding ~1e-8
    # the fast (Hermite-table) path agrees with the closed form
    assert np.abs(r.grad_squared_amplitude(PTS) - g).max() <= 1e-7 * scale


@pytest.mark.parametrize(("setup", "freq"), [(1, 60.0), (1, 100.0), (1, 400.0), (2, 20.0)])
def test_field_table_is_within_1e3_of_the_modal_sum(setup, freq):
    f = modal_field(setup, freq, kappa=2.5)
    a, b = f.force_density(PTS), f.force_density_exact(PTS)
    assert np.abs(a - b).max() <= 1e-3 * f.peak_density()  # bilinear 1 mm table: (k h)^2 / 8 < 1e-3 up to 400 Hz
    # f = -kappa nu grad|W|^2 exactly (sign and scale)
    g = f.response.grad_squared_amplitude(PTS, exact=True)
    assert np.allclose(b, -2.5 * freq * g, rtol=1e-12, atol=0)


def test_field_points_toward_the_60hz_node_from_both_sides():
    f = modal_field(1, 60.0)
    (xn,) = node_x_on_line(response_node_lines(f.response), 0.2)
    for d in (0.01, 0.02, 0.03):
        left, right = f.force_density(np.array([[xn - d, 0.2], [xn + d, 0.2]]))
        assert left[0] > 0 and right[0] < 0  # both push toward x = xn


def test_drive_at_a_resonance_gives_that_mode_shape():
    m = plate_modes(1)
    k = 2  # mode 3 (symmetric about y = b/2, so the base drive excites it)
    r = forced_response(1, float(m.freq_hz[k]))
    _, _, pts = plate_grid(DEFAULT_PLATE, 41, 33)
    shape = r.real_shape(pts)
    mode = m.shape(k, pts[:, 0], pts[:, 1])
    corr = abs(np.dot(shape, mode)) / (np.linalg.norm(shape) * np.linalg.norm(mode))
    assert corr > 0.99  # at resonance with 1 % damping the resonant term dominates by ~50x


def test_setup2_node_lies_on_the_hinge_axis():
    # paper section 3.1 / Fig. 5: the node lines up with the hinge axis at low frequency
    for freq in (10.0, 20.0):
        r = forced_response(2, freq)
        lines = response_node_lines(r)
        assert len(lines) == 1
        assert np.allclose(lines[0][:, 1], 0.5 * DEFAULT_PLATE.width_m, atol=1e-12)
        x = np.linspace(0, DEFAULT_PLATE.length_m, 11)
        w_axis = np.abs(r.amplitude(np.column_stack([x, np.full_like(x, 0.2)])))
        assert w_axis.max() <= 1e-9 * np.abs(r.amplitude(PTS)).max()  # W = 0 on the hinge by construction
        # the averaged force points toward the axis from both halves
        f = modal_field(2, freq).force_density(np.array([[0.1, 0.1], [0.4, 0.3]]))
        assert f[0, 1] > 0 and f[1, 1] < 0


def test_setup1_node_moves_between_60_and_100_hz():
    # paper Fig. 4: the node of set-up 1 depends on the drive frequency
    m = plate_modes(1)
    x60 = node_x_on_line(response_node_lines(forced_response(1, 60.0)), 0.2)
    x100 = node_x_on_line(response_node_lines(forced_response(1, 100.0)), 0.2)
    x_mode3 = node_x_on_line(mode_node_lines(m, 2), 0.2)
    # 60 Hz lies 3 Hz below mode 3 (63 Hz): one node line, within 1 cm of mode 3's node
    assert len(x60) == 1 and abs(x60[0] - x_mode3[0]) < 0.01
    # 100 Hz: mode 4 (102 Hz) is antisymmetric and not excited by the base drive; the response mixes
    # modes 1, 3 and 5 and has two node lines: a new one nearer the clamp and the outer one moved
    assert len(x100) == 2
    assert x100[0] < 0.3
    assert abs(x100[1] - x60[0]) > 0.005


def test_bad_frequencies_are_input_errors():
    for bad in (0.0, -5.0, float("nan"), float("inf"), 5000.0):
        with pytest.raises(InputError):
            forced_response(1, bad)
    with pytest.raises(InputError):
        forced_response(3, 60.0)

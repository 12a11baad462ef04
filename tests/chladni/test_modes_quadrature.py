"""Adaptive quadrature of force and moment over polygons (eqs. 1-2) against exact and dense references."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.chladni.modal_field import modal_field
from feedsim.chladni.quadrature import integrate_polygon, integrate_wrench, polygon_edges
from feedsim.sim.force_fields import Footprints


def _rect(x0, y0, x1, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def _mono(p, q, x0, x1, y0, y1):
    return (x1 ** (p + 1) - x0 ** (p + 1)) / (p + 1) * (y1 ** (q + 1) - y0 ** (q + 1)) / (q + 1)


def test_polynomial_field_over_a_holed_polygon_is_exact():
    # f = (x^2, x y); moment about c: (x - cx) x y - (y - cy) x^2 = -cx x y + cy x^2 (degree <= 6: exact rule)
    outer, hole = (0.1, 0.2, 0.16, 0.23), (0.12, 0.21, 0.13, 0.22)
    c = np.array([0.13, 0.215])

    def exact(p, q):
        return _mono(p, q, outer[0], outer[2], outer[1], outer[3]) - _mono(p, q, hole[0], hole[2], hole[1], hole[3])

    r = integrate_polygon(lambda p: np.stack([p[:, 0] ** 2, p[:, 0] * p[:, 1]], 1), [_rect(*outer), _rect(*hole)], c)
    assert r.force[0] == pytest.approx([exact(2, 0), exact(1, 1)], rel=1e-12)
    assert r.moment[0] == pytest.approx(-c[0] * exact(1, 1) + c[1] * exact(2, 0), rel=1e-10)
    assert r.levels == 0 and r.converged


L_PART = [
    np.array([[0, 0], [0.04, 0], [0.04, 0.01], [0.015, 0.01], [0.015, 0.03], [0, 0.03]]) + [0.2, 0.15],
    np.array([[0.003, 0.003], [0.008, 0.003], [0.008, 0.008], [0.003, 0.008]]) + [0.2, 0.15],
]
BIG = [np.array([[0.02, 0.02], [0.45, 0.05], [0.3, 0.38], [0.1, 0.3]])]


@pytest.mark.parametrize(("rings", "about"), [(L_PART, (0.21, 0.16)), (BIG, (0.2, 0.2))])
def test_error_bound_holds_against_a_dense_reference(rings, about):
    f = modal_field(1, 100.0).force_density_exact  # smooth (closed-form beam functions)
    about = np.array(about)
    ref = integrate_polygon(f, rings, about, rtol=1e-9)
    for rtol in (1e-2, 1e-3, 1e-4, 1e-5):
        r = integrate_polygon(f, rings, about, rtol=rtol)
        err_f = np.linalg.norm(r.force[0] - ref.force[0])
        err_m = abs(r.moment[0] - ref.moment[0])
        # the stated bound holds (plus the reference's own bound)
        assert err_f <= r.error_force[0] + ref.error_force[0]
        assert err_m <= r.error_moment[0] + ref.error_moment[0]
        assert r.converged


def test_a_fixed_coarse_grid_biases_the_moment_the_adaptive_rule_does_not():
    f = modal_field(1, 100.0).force_density_exact
    rings = [_rect(0.3, 0.05, 0.34, 0.07)]  # 40 x 20 mm part across the 100 Hz field's slope
    c = np.array([0.32, 0.06])
    ref = integrate_polygon(f, rings, c, rtol=1e-9)
    r = integrate_polygon(f, rings, c, rtol=1e-4)
    h = 0.01  # 10 mm cells with the part not aligned to them: cells counted whole if their centre is inside
    xs = np.arange(0.0, 0.5, h) + h / 2 + 0.004
    ys = np.arange(0.0, 0.4, h) + h / 2 + 0.003
    gx, gy = np.meshgrid(xs, ys)
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    inside = (pts[:, 0] > 0.3) & (pts[:, 0] < 0.34) & (pts[:, 1] > 0.05) & (pts[:, 1] < 0.07)
    q = pts[inside]
    fq = f(q)
    grid_m = h * h * np.sum((q[:, 0] - c[0]) * fq[:, 1] - (q[:, 1] - c[1]) * fq[:, 0])
    assert abs(grid_m - ref.moment[0]) > 100 * abs(r.moment[0] - ref.moment[0])


def test_batched_footprints_equal_one_at_a_time_and_the_field_protocol():
    fld = modal_field(1, 60.0, kappa=3.0)
    names = ["a", "b"]
    rings = [[_rect(-0.02, -0.01, 0.02, 0.01)], [r - [0.21, 0.16] for r in L_PART]]
    fp = Footprints.from_rings(names, rings)
    xy = np.array([[0.3, 0.2], [0.15, 0.12]])
    theta = np.array([0.3, -1.1])
    p0, p1 = fp.placed(xy, theta)
    force, moment = fld.wrench(p0, p1, fp.owner, xy)
    for i in range(2):
        sel = fp.owner == i
        one = integrate_wrench(fld.force_density, p0[sel], p1[sel], np.zeros(sel.sum(), int), xy[i : i + 1], rtol=1e-4)
        assert np.allclose(force[i], one.force[0], rtol=1e-6, atol=1e-6 * np.abs(one.force).max())
        assert moment[i] == pytest.approx(one.moment[0], rel=1e-6, abs=1e-6 * abs(one.moment[0]) + 1e-30)


def test_polygon_edges_orients_rings():
    p0, p1 = polygon_edges([_rect(0, 0, 1, 1)[::-1], _rect(0.2, 0.2, 0.4, 0.4)])
    cross = p0[:, 0] * p1[:, 1] - p1[:, 0] * p0[:, 1]
    assert 0.5 * cross[:4].sum() == pytest.approx(1.0) and 0.5 * cross[4:].sum() == pytest.approx(-0.04)

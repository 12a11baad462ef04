"""feedsim.sim.force_fields: footprints placed at body poses, wrench written into xfrc_applied."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from feedsim.sim.force_fields import FieldApplier, Footprints, yaw_from_quat


class LinearField:
    """f(r) = g + w * z x (r - r0) (N/m^2): uniform push plus a rigid rotation about r0.

    Exact wrench from the boundary edges (Green's theorem), so the test checks the placement
    of the footprints, not a quadrature: F = g A + w z x (S - r0 A), M about c = w * (polar about c)
    + (S - c A) x (g + w z x (c - r0))."""

    def __init__(self, g, w, r0):
        self.g, self.w, self.r0 = np.asarray(g, float), float(w), np.asarray(r0, float)

    def wrench(self, p0, p1, owner, centres):
        n = len(centres)
        q0 = p0 - centres[owner]
        q1 = p1 - centres[owner]
        x0, y0, x1, y1 = q0[:, 0], q0[:, 1], q1[:, 0], q1[:, 1]
        cr = x0 * y1 - x1 * y0
        a = np.bincount(owner, 0.5 * cr, n)
        sx = np.bincount(owner, (x0 + x1) * cr / 6.0, n)
        sy = np.bincount(owner, (y0 + y1) * cr / 6.0, n)
        j = np.bincount(owner, cr * (x0 * x0 + x0 * x1 + x1 * x1 + y0 * y0 + y0 * y1 + y1 * y1) / 12.0, n)
        s = np.stack([sx, sy], axis=1)  # first moment about the centres
        cvec = centres - self.r0  # centre relative to r0
        fc = self.g + self.w * np.stack([-cvec[:, 1], cvec[:, 0]], axis=1)  # field at the centres
        force = fc * a[:, None] + self.w * np.stack([-s[:, 1], s[:, 0]], axis=1)
        moment = self.w * j + (s[:, 0] * fc[:, 1] - s[:, 1] * fc[:, 0])
        return force, moment


MJCF = """
<mujoco model="ff_test">
  <compiler angle="radian"/>
  <option timestep="0.001" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1" friction="0 0 0" condim="1"/>
    <body name="holed" pos="0.1 0.05 0.0025" euler="0 0 0.4">
      <freejoint name="holed_free"/>
      <inertial pos="{cx} {cy} 0" mass="0.01" diaginertia="1e-6 1e-6 2e-6"/>
      <geom name="holed_box" type="box" size="0.02 0.02 0.0025" pos="0.01 0 0" contype="0" conaffinity="0"/>
    </body>
    <body name="square" pos="-0.1 0 0.0025">
      <freejoint name="square_free"/>
      <geom name="square_box" type="box" size="0.01 0.01 0.0025" mass="0.004" condim="1"/>
    </body>
  </worldbody>
</mujoco>
"""


def _holed_rings():
    outer = np.array([[-0.01, -0.02], [0.03, -0.02], [0.03, 0.02], [-0.01, 0.02]])
    hole = np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]])  # off-centre hole
    return [outer, hole]


def _model():
    fp = Footprints.from_rings(
        ["holed", "square"], [_holed_rings(), [np.array([[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]])]]
    )
    cx, cy = fp.centre[0]
    model = mujoco.MjModel.from_xml_string(MJCF.format(cx=cx, cy=cy))
    return model, mujoco.MjData(model), fp


def test_footprint_area_centre_polar():
    fp = Footprints.from_rings(["holed"], [_holed_rings()])
    # 0.04 x 0.04 square minus a 0.01 x 0.01 hole: area and centre of area by hand
    assert fp.area[0] == pytest.approx(0.0016 - 0.0001, rel=1e-12)
    expect_c = (0.0016 * np.array([0.01, 0.0]) - 0.0001 * np.array([0.005, 0.005])) / 0.0015
    np.testing.assert_allclose(fp.centre[0], expect_c, atol=1e-15)
    # polar moment by parallel axes: square (a^4/6) and hole (h^4/6) about their own centres
    j = 0.0016 * (0.04**2 / 6) + 0.0016 * np.sum((np.array([0.01, 0]) - expect_c) ** 2)
    j -= 0.0001 * (0.01**2 / 6) + 0.0001 * np.sum((np.array([0.005, 0.005]) - expect_c) ** 2)
    assert fp.polar[0] == pytest.approx(j, rel=1e-12)


def test_applied_wrench_matches_closed_form_at_body_pose():
    model, data, fp = _model()
    mujoco.mj_forward(model, data)
    field = LinearField(g=[0.3, -0.2], w=5.0, r0=[0.02, -0.03])
    app = FieldApplier(model, data, fp, field)
    app.apply()
    xy, yaw = app.poses()
    assert yaw[0] == pytest.approx(0.4, abs=1e-12)  # body euler z = 0.4 rad
    # closed form with the footprint's own area and polar moment, at the world centre of mass
    a, j = fp.area, fp.polar
    rel = xy - field.r0
    fexp = field.g * a[:, None] + field.w * a[:, None] * np.stack([-rel[:, 1], rel[:, 0]], axis=1)
    mexp = field.w * j
    # tolerance: 1e-12 relative, the rounding of sums over a dozen edges
    np.testing.assert_allclose(data.xfrc_applied[app.body_ids, :2], fexp, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(data.xfrc_applied[app.body_ids, 5], mexp, rtol=1e-12, atol=1e-18)
    assert np.all(data.xfrc_applied[app.body_ids, 2:5] == 0)
    # the world centre of mass is where the footprint's centre of area was placed
    np.testing.assert_allclose(xy[0], data.body("holed").xipos[:2], atol=1e-15)


def test_force_moves_the_body_as_newton_says():
    model, data, fp = _model()
    mujoco.mj_forward(model, data)
    field = LinearField(g=[0.25, 0.0], w=0.0, r0=[0.0, 0.0])
    app = FieldApplier(model, data, fp, field)
    for _ in range(100):  # 0.1 s, field re-applied every step
        app.apply()
        mujoco.mj_step(model, data)
    # frictionless square: a = F / m = 0.25 N/m^2 * 4e-4 m^2 / 0.004 kg = 0.025 m/s^2
    v = data.joint("square_free").qvel[0]
    # tolerance: contact-normal solver noise only (frictionless support), 0.1 %
    assert v == pytest.approx(0.025 * 0.1, rel=1e-3)


def test_swapping_and_clearing_the_field():
    model, data, fp = _model()
    mujoco.mj_forward(model, data)
    app = FieldApplier(model, data, fp, LinearField([1.0, 0.0], 0.0, [0, 0]))
    app.apply()
    assert np.any(data.xfrc_applied[app.body_ids] != 0)
    app.field = None
    app.apply()
    assert np.all(data.xfrc_applied[app.body_ids] == 0)


def test_yaw_from_quat_and_centre_check():
    th = np.linspace(-3.0, 3.0, 7)
    q = np.stack([np.cos(th / 2), 0 * th, 0 * th, np.sin(th / 2)], axis=1)
    np.testing.assert_allclose(yaw_from_quat(q), th, atol=1e-14)
    model, data, _ = _model()
    wrong = Footprints.from_rings(["holed"], [[_holed_rings()[0] + 0.001]])
    with pytest.raises(ValueError, match="centres of mass"):
        FieldApplier(model, data, wrong)
    assert math.isfinite(FieldApplier.hold_displacement_bound(0.02, 10, 0.001))


def test_gain_scales_each_body():
    model, data, fp = _model()
    mujoco.mj_forward(model, data)
    field = LinearField([1.0, 0.5], 2.0, [0, 0])
    app = FieldApplier(model, data, fp, field, gain=[2.0, 3.0])
    app.apply()
    f, m = app.wrench()
    np.testing.assert_allclose(data.xfrc_applied[app.body_ids, :2], f * np.array([[2.0], [3.0]]), rtol=1e-15)
    np.testing.assert_allclose(data.xfrc_applied[app.body_ids, 5], m * np.array([2.0, 3.0]), rtol=1e-15)


class ListsField(LinearField):
    """The same field offering the scalar path (``wrench_lists``): the applier's small-body branch."""

    def __init__(self, *a):
        super().__init__(*a)
        self.calls = 0

    def wrench_lists(self, fp, poses):
        self.calls += 1
        q = np.asarray(poses, dtype=float)
        p0, p1 = fp.placed(q[:, :2], q[:, 2])
        f, m = self.wrench(p0, p1, fp.owner, q[:, :2])
        return [(a, b, c) for (a, b), c in zip(f.tolist(), m.tolist(), strict=True)]


def test_scalar_path_writes_what_the_array_path_does_and_follows_the_bodies_and_gain():
    model, data, fp = _model()
    data.qpos[:3] += [0.01, -0.02, 0.0]  # move the holed part off its built pose, then compute its frame
    mujoco.mj_forward(model, data)
    args = ([0.3, -0.2], 5.0, [0.02, -0.03])
    fast = FieldApplier(model, data, fp, ListsField(*args), gain=[2.0, 3.0])
    fast.apply()
    assert fast.field.calls == 1  # the scalar branch ran
    got = data.xfrc_applied[fast.body_ids].copy()
    data.xfrc_applied[:] = 0.0
    ref = FieldApplier(model, data, fp, LinearField(*args), gain=[2.0, 3.0])
    ref.apply()
    # the same wrench at the current (moved) poses: rounding only
    np.testing.assert_allclose(got, data.xfrc_applied[ref.body_ids], rtol=1e-12, atol=1e-18)
    fast.gain[1] = 0.0  # an in-place change of the gain takes effect at the next application
    fast.apply()
    assert np.all(data.xfrc_applied[fast.body_ids[1]] == 0) and np.any(data.xfrc_applied[fast.body_ids[0]] != 0)

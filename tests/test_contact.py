"""``feedsim.contact``: regimes reach a compiled model and the record; the normal-load device's
checks; the pure Coulomb predictors against closed forms."""

from __future__ import annotations

import math
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest
from dm_control import mjcf

from feedsim.contact import coulomb
from feedsim.contact.normal_load import (
    MAX_TIP_RATIO,
    WORLD_SITE,
    NormalLoadScaling,
    apply_normal_load_scaling,
    check_flat_part,
    gravity_m_s2,
)
from feedsim.contact.regime import AS_MODELLED, ContactClass, Regime, SolverRegime
from feedsim.errors import InputError

G = 9.81  # MuJoCo's default |g|


def _root() -> mjcf.RootElement:
    root = mjcf.RootElement(model="t")
    root.default.add("default", dclass="part")
    root.worldbody.add("geom", name="floor", type="plane", size=[1, 1, 0.1])
    return root


def test_regime_applies_options_classes_and_records_itself():
    regime = Regime(
        name="test",
        solver=SolverRegime(timestep_s=5e-4, cone="elliptic", impratio=2.0, noslip_iterations=3, multiccd=True),
        contacts=(
            ContactClass(solref=(0.01, 1.0), condim=3),
            ContactClass(dclass="part", solref=(0.002, 1.5), friction=(0.4, 0.01, 1e-4), priority=1),
        ),
        numerical_devices=("a_named_device", NormalLoadScaling(20.0)),
        description="unit test",
    )
    root = regime.apply(_root())
    body = root.worldbody.add("body", name="b", pos=[0, 0, 0.1])
    body.add("freejoint")
    body.add("geom", name="g", type="sphere", size=[0.01], dclass="part")
    m = mujoco.MjModel.from_xml_string(root.to_xml_string())
    assert m.opt.timestep == 5e-4 and m.opt.impratio == 2.0 and m.opt.noslip_iterations == 3
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_MULTICCD
    off = regime.with_solver(multiccd=False).apply(_root())
    assert mujoco.MjModel.from_xml_string(off.to_xml_string()).opt.disableflags & mujoco.mjtDisableBit.mjDSBL_MULTICCD
    np.testing.assert_allclose(m.geom_solref[m.geom("floor").id], [0.01, 1.0])
    g = m.geom("g").id
    np.testing.assert_allclose(m.geom_solref[g], [0.002, 1.5])
    np.testing.assert_allclose(m.geom_friction[g], [0.4, 0.01, 1e-4])
    assert m.geom_priority[g] == 1
    meta = regime.as_metadata()
    assert meta["solver"] == {
        "timestep_s": 5e-4,
        "cone": "elliptic",
        "impratio": 2.0,
        "noslip_iterations": 3,
        "multiccd": True,
    }
    assert meta["contacts"][1] == {
        "dclass": "part",
        "solref": [0.002, 1.5],
        "friction": [0.4, 0.01, 1e-4],
        "priority": 1,
    }
    assert meta["numerical_devices"] == ["a_named_device", {"name": "normal_load_scaling", "factor": 20.0}]
    assert regime.with_solver(timestep_s=1e-3).solver.timestep_s == 1e-3
    assert regime.contact("part").priority == 1


def test_as_modelled_changes_nothing_and_unknown_class_is_refused():
    root = _root()
    before = root.to_xml_string()
    assert AS_MODELLED.apply(root).to_xml_string() == before
    with pytest.raises(ValueError, match="no default class 'nope'"):
        ContactClass(dclass="nope", condim=3).apply(root)


def _disc(root, quat=(1.0, 0.0, 0.0, 0.0)):
    body = root.worldbody.add("body", name="disc", pos=[0, 0, 0.002], quat=list(quat))
    body.add("freejoint")
    geom = body.add("geom", name="disc_support", type="cylinder", size=[0.01, 0.001], mass=0.0025)
    return body, geom


def _apply(root, body, geom, factor: float):
    return apply_normal_load_scaling(
        root,
        body,
        NormalLoadScaling(factor),
        mass_kg=0.0025,
        friction=(0.3, 0.005, 1e-4),
        radius_m=0.01,
        half_height_m=0.001,
        support_geoms=[geom],
    )


def test_normal_load_scaling_loads_along_world_minus_z_and_divides_friction():
    root = _root()
    body, geom = _disc(root)
    act = _apply(root, body, geom, 20.0)
    assert act is not None and root.find("site", WORLD_SITE) is not None
    m = mujoco.MjModel.from_xml_string(root.to_xml_string())
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(m.geom_friction[m.geom("disc_support").id], [0.3 / 20, 0.005 / 20, 1e-4])
    np.testing.assert_allclose(d.qfrc_actuator[:3], [0.0, 0.0, -19 * 0.0025 * G], rtol=1e-12)
    assert gravity_m_s2(root) == pytest.approx(G)


def test_normal_load_scaling_factor_one_adds_no_load():
    root = _root()
    body, geom = _disc(root)
    assert _apply(root, body, geom, 1.0) is None
    assert root.find("site", WORLD_SITE) is None


@pytest.mark.parametrize("factor", [0.5, math.nan, math.inf])
def test_normal_load_factor_must_be_finite_and_at_least_one(factor):
    with pytest.raises(InputError, match="normal-load factor"):
        NormalLoadScaling(factor)


def test_normal_load_scaling_refuses_parts_that_could_tip_or_are_not_flat():
    check_flat_part(mu=0.3, radius_m=0.0095, half_height_m=0.00076, quat_wxyz=(1, 0, 0, 0))  # a penny: fine
    tall = MAX_TIP_RATIO * 0.01 / 0.3 * 1.01  # half-height just past the tipping bound
    with pytest.raises(InputError, match="could tip"):
        check_flat_part(mu=0.3, radius_m=0.01, half_height_m=tall, quat_wxyz=(1, 0, 0, 0))
    tilted = (math.cos(0.05), math.sin(0.05), 0.0, 0.0)  # 0.1 rad about x
    with pytest.raises(InputError, match="must lie flat"):
        check_flat_part(mu=0.3, radius_m=0.01, half_height_m=0.001, quat_wxyz=tilted)
    root = _root()
    body, geom = _disc(root, quat=tilted)
    with pytest.raises(InputError, match="must lie flat"):
        _apply(root, body, geom, 20.0)
    yawed = (math.cos(0.4), 0.0, 0.0, math.sin(0.4))  # turning about z keeps it flat
    check_flat_part(mu=0.3, radius_m=0.01, half_height_m=0.001, quat_wxyz=yawed)


def _translation(v_m_s: float, duration_s: float, h: float = 1e-4):
    """Plate translating along x at constant ``v`` (from t = 0), no rotation."""
    t = np.arange(int(round(duration_s / h)) + 1) * h
    q = np.column_stack([v_m_s * t, np.zeros_like(t), np.zeros_like(t)])
    qd = np.column_stack([np.full_like(t, v_m_s), np.zeros_like(t), np.zeros_like(t)])
    return SimpleNamespace(t_s=t, q=q, qd=qd)


def test_point_part_on_a_plate_that_starts_moving_slides_then_sticks():
    """Closed form: the part accelerates at mu g until it matches v (t* = v / mu g), then sticks."""
    mu, v = 0.3, 0.2
    traj = _translation(v, 0.2)
    d = coulomb.predict_free_part_displacement(traj, np.zeros((1, 2)), mu=mu, gravity_m_s2=G, coast_s=0.0)
    t_star = v / (mu * G)
    expected = 0.5 * mu * G * t_star**2 + v * (0.2 - t_star)
    assert d[0, 0] == pytest.approx(expected, abs=2 * v * 1e-4)  # one step of 1e-4 s at v
    assert abs(d[0, 1]) < 1e-15


def test_flat_disc_in_pure_translation_moves_like_a_point_part():
    """Without plate rotation every cell slips alike: the disc is the point part (band-limited sgn)."""
    mu, v = 0.3, 0.2
    traj = _translation(v, 0.1)
    point = coulomb.predict_free_part_displacement(traj, np.zeros((1, 2)), mu=mu, gravity_m_s2=G, coast_s=0.0)
    disc, spin = coulomb.predict_flat_disc_displacement(
        traj, np.zeros((1, 2)), radius_m=0.01, mu=mu, gravity_m_s2=G, coast_s=0.0
    )
    assert disc[0, 0] == pytest.approx(point[0, 0], rel=5e-3)  # the 0.3 mm/s slip band, ~0.1 %
    assert spin[0] < 1e-9


def test_drift_velocity_1d_follows_a_slow_plate_and_lags_a_fast_start():
    h = 1e-4
    dv = 0.3 * G * h  # the largest velocity change friction gives in one step
    slow = np.full(10, 0.001)  # a plate at 1 mm/s: ~3.4 steps of sliding, then stuck
    out = coulomb.drift_velocity_1d(slow, h, mu=0.3, gravity_m_s2=G)
    np.testing.assert_allclose(out[:5], [dv, 2 * dv, 3 * dv, 0.001, 0.001])
    fast = np.full(100, 1.0)
    out = coulomb.drift_velocity_1d(fast, h, mu=0.3, gravity_m_s2=G)
    np.testing.assert_allclose(out, dv * np.arange(1, 101))  # sliding at mu g the whole time

"""``feedsim.contact.upm``: the UPM regimes reach a compiled model; the regime numbers."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from dm_control import mjcf

from feedsim.contact import upm as contact


def _model(root: mjcf.RootElement) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(root.to_xml_string())


def test_held_regime_compiles_into_the_model() -> None:
    root = mjcf.RootElement(model="t")
    body = root.worldbody.add("body", name="b")
    body.add("freejoint")
    body.add("geom", name="own", type="sphere", size=[0.01], solref=[0.05, 1.0])
    root.worldbody.add("geom", name="floor", type="plane", size=[1, 1, 0.1])
    contact.UPM_HELD.apply(root)
    m = _model(root)
    assert m.opt.timestep == contact.TIMESTEP_S
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert m.opt.impratio == contact.IMPRATIO
    assert m.opt.noslip_iterations == contact.NOSLIP_ITERATIONS
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.iterations == contact.SOLVER_ITERATIONS and m.opt.tolerance == contact.SOLVER_TOLERANCE
    floor = m.geom("floor").id
    assert np.allclose(m.geom_solref[floor], contact.SOLREF)
    assert np.allclose(m.geom_solimp[floor], contact.SOLIMP)
    assert np.allclose(m.geom_solref[m.geom("own").id], [0.05, 1.0])  # explicit geom values are kept
    meta = contact.UPM_HELD.as_metadata()
    assert meta["name"] == "upm-held" and meta["solver"]["timestep_s"] == contact.TIMESTEP_S
    assert meta["contacts"][0]["solref"] == list(contact.SOLREF)


def test_regime_numbers() -> None:
    b = contact.friction_damping_per_s()
    assert b == pytest.approx(2 / (contact.SOLIMP[1] * contact.SOLREF[0]))
    assert 5e3 < b < 2e4  # the lead requirement b >> n omega for n <= 5 at 35 Hz (docs/upm-theory.md)
    assert contact.lead_angle_rad(5 * 2 * math.pi * 35.0) < 0.15
    # a penny under its own weight sliding at 0.2 m/s hops (Pi >> 1); the gauge's pressed part does not
    assert contact.lift_number(0.3, 0.2, 9.81) > 30
    assert contact.lift_number(0.3, 0.4, 150 * 9.81) < 1.0
    with pytest.raises(ValueError):
        contact.friction_damping_per_s((-1000.0, -10.0))

"""models/chladni: Menagerie conventions and agreement with the contact regime's values."""

from __future__ import annotations

import mujoco
import pytest

from feedsim.contact import chladni as regime
from feedsim.paths import MODELS_DIR


def test_model_compiles_with_named_elements_and_home_key():
    m = mujoco.MjModel.from_xml_path(str(MODELS_DIR / "chladni" / "scene.xml"))
    assert m.nkey == 1 and m.key(0).name == "home"
    for i in range(m.ngeom):
        assert m.geom(i).name, f"geom {i} has no name"
    assert m.body("plate") is not None and m.site("plate_corner").pos[0] == pytest.approx(-0.25)


def test_model_options_match_the_regime():
    m = mujoco.MjModel.from_xml_path(str(MODELS_DIR / "chladni" / "scene.xml"))
    assert m.opt.timestep == pytest.approx(regime.TIMESTEP_S)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    g = m.geom("plate_top")
    assert g.condim[0] == regime.CONDIM and g.friction[0] == 0.0
    assert tuple(g.solref) == pytest.approx(regime.SOLREF)
    assert tuple(g.solimp) == pytest.approx(regime.SOLIMP)

"""MuJoCo plant of the vibrating plate: prisms, averaged support, field through xfrc_applied."""

from __future__ import annotations

import numpy as np
import pytest

from feedsim.chladni.fields import paper_vocabulary
from feedsim.chladni.firstorder import FirstOrderSimulator
from feedsim.chladni.plant import ChladniPlant, add_part, area_moments, convex_partition
from feedsim.contact.chladni import CHLADNI_AVERAGED
from feedsim.planar import builtin_part
from feedsim.sim.scene import compile_scene, load_scene
from feedsim.sim.simulation import Simulation


def _plant(parts, **kw):
    root = load_scene("chladni")
    builds = [add_part(root, p, name=n) for n, p in parts.items()]
    CHLADNI_AVERAGED.apply(root)
    return ChladniPlant(Simulation(compile_scene(root)), parts, **kw), builds


def test_convex_partition_is_exact_for_holed_nonconvex_part():
    part = builtin_part("fig21")
    pieces = convex_partition(part)
    from shapely.geometry import Polygon
    from shapely.ops import unary_union

    polys = [Polygon(r) for r in pieces]
    for p in polys:  # each piece convex
        assert p.convex_hull.area - p.area <= 1e-12 * p.area
    u = unary_union(polys)
    # tolerance: rounding of shapely's overlay on 1e-3 m^2 areas
    assert u.symmetric_difference(part.shapely).area <= 1e-12
    assert sum(p.area for p in polys) == pytest.approx(part.area_m2, rel=1e-9)  # no overlaps


def test_prism_mass_properties_match_the_compiled_model():
    part = builtin_part("L")
    plant, (b,) = _plant({"L": part})
    m = plant.model
    area, c, ixx, iyy, ixy = area_moments(part)
    # L-bracket area by hand: 0.04 x 0.01 + 0.01 x 0.02
    assert area == pytest.approx(6e-4, rel=1e-12)
    assert m.body("L").mass[0] == pytest.approx(1190 * 0.003 * 6e-4, rel=1e-9)
    np.testing.assert_allclose(m.body("L").ipos[:2], c, atol=1e-12)
    # the part rests on the plate: centre of mass half a thickness above it
    plant.set_poses(np.array([[0.02, -0.01, 0.3]]))
    np.testing.assert_allclose(plant.poses()[0], [0.02, -0.01, 0.3], atol=1e-12)
    assert plant.heights()[0] == pytest.approx(0.0015, abs=1e-12)


def test_no_field_no_motion_and_weight_carried():
    part = builtin_part("R20")
    plant, _ = _plant({"p": part})
    plant.set_poses(np.array([[0.05, 0.02, 1.0]]))
    run = plant.run_field(None, max_time_s=0.5, settle=False)
    # frictionless support, no field: the part stays (solver noise only); sinks < 0.5 mm (solimp width)
    np.testing.assert_allclose(run.poses[0], [0.05, 0.02, 1.0], atol=1e-9)
    assert 0.001 < plant.heights()[0] <= 0.0015 + 1e-9


def test_rollout_matches_first_order_prediction_ab_r20_and_fig21():
    """Terminal velocities equal the first-order model's (same drag and field densities): the final
    poses after A then B agree to the settle tolerance."""
    v = paper_vocabulary()
    for name, q0 in (("R20", [0.1, -0.05, 0.7]), ("fig21", [-0.08, 0.1, 2.5])):
        part = builtin_part(name)
        plant, _ = _plant({"p": part})
        plant.set_poses(np.array([q0]))
        runs = plant.run_sequence([v["A"], v["B"]], max_time_s=60)
        assert all(r.settled for r in runs)
        fo = FirstOrderSimulator.for_part(part, 1, plant.first_order_model())
        pred = fo.run_sequence([v["A"], v["B"]], np.array([q0]))[-1].poses[0]
        sim = runs[-1].poses[0]
        # tolerances: settle test (spin < 2e-4 rad/s over a rotation rate >= 0.5 /s: < 1e-3 rad)
        # and the 1 mm / 1 deg goal of issue 10
        assert np.hypot(*(sim[:2] - pred[:2])) < 1e-4
        assert abs(np.angle(np.exp(1j * (sim[2] - pred[2])))) < 1e-3


def test_as_built_pose_and_set_poses_agree():
    """The pose a part is built at is where it starts; set_poses moves it anywhere (slide joints are
    measured from qpos0 in MuJoCo, so poses are built in, never written into qpos0)."""
    from feedsim.chladni.plant import build_scene

    part = builtin_part("fig21")
    sc = build_scene({"p": part}, {"p": (0.07, -0.03, 2.0)})
    plant = ChladniPlant(Simulation(sc), {"p": part})
    np.testing.assert_allclose(plant.poses()[0], [0.07, -0.03, 2.0], atol=1e-12)
    plant.set_poses(np.array([[-0.1, 0.05, -1.0]]))
    np.testing.assert_allclose(plant.poses()[0], [-0.1, 0.05, -1.0], atol=1e-12)
    origin, quat = plant.body_pose_for("p", [-0.1, 0.05, -1.0])
    np.testing.assert_allclose(plant.data.body("p").xpos, origin, atol=1e-12)
    np.testing.assert_allclose(np.abs(plant.data.body("p").xquat @ quat), 1.0, atol=1e-12)


@pytest.mark.parametrize(("name", "q0", "seq"), [("R20", [0.1, -0.05, 0.7], "AB"), ("T", [0.05, 0.05, 1.0], "ABCD")])
def test_field_hold_of_40_steps_ends_where_every_step_evaluation_does(name, q0, seq):
    """feedsim.contact.chladni.HOLD_STEPS: the field wrench held 40 steps (40 ms) gives the final poses of
    re-evaluating it every step.  Each field runs a fixed 20 s (no settle test, so both runs stop at the
    same time).  Measured: on the way the 40 ms zero-order hold lags by up to 0.7 mm and 0.015 rad (R20
    0.5 s into A); after each 20 s field R20 differs by 2e-16 m and 7e-7 rad (it still turns slowly towards
    its equilibrium, rate 0.5 /s), T by 3e-16 m and 2e-14 rad."""
    from feedsim.contact.chladni import HOLD_STEPS

    assert HOLD_STEPS == 40
    v = paper_vocabulary()
    part = builtin_part(name)
    finals = {}
    for hold in (HOLD_STEPS, 1):
        plant, _ = _plant({"p": part}, hold_steps=hold)
        plant.set_poses(np.array([q0]))
        out = []
        for f in seq:
            plant.run_field(v[f], max_time_s=20.0, settle=False)
            out.append(plant.poses()[0].copy())
        finals[hold] = np.array(out)
    d = finals[HOLD_STEPS] - finals[1]
    # tolerances: the claim in feedsim/contact/chladni.py (1e-7 m, 1e-5 rad), far above what the hold leaves
    # after 20 s (the hold's lag decays with the equilibrium's own convergence) and far below issue 10's 1 mm / 1 deg
    assert np.hypot(d[:, 0], d[:, 1]).max() <= 1e-7
    assert np.abs(np.angle(np.exp(1j * d[:, 2]))).max() <= 1e-5

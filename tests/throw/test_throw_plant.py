"""The MuJoCo arm against the analytic model: throw by throw, sticking catch, creep, actuated throw."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from feedsim.throw.part import load_throw_part
from feedsim.throw.plant import ThrowPlant
from feedsim.throw.throwmap import ThrowSettings, throw_map

S = ThrowSettings()


@pytest.fixture(scope="module")
def tri_plant():
    return ThrowPlant.for_part(load_throw_part("1jag-triangle"), h=S.h)


def test_scene_steps_with_noisy_controls_without_warnings(tri_plant):
    pl = tri_plant
    pl.place(1, 0.3)
    rng = np.random.default_rng(0)
    for _ in range(2000):  # 0.5 s
        pl.data.ctrl[:] = rng.normal(scale=0.01)
        mujoco.mj_step(pl.model, pl.data)
    assert all(pl.data.warning[w].number == 0 for w in range(int(mujoco.mjtWarning.mjNWARNING)))
    assert np.all(np.isfinite(pl.data.qpos))


def test_mujoco_throws_land_where_the_analytic_map_says(tri_plant):
    part = tri_plant.part
    edges = np.array([0, 0, 1, 1, 2, 2])
    rs = np.array([0.1, 0.45, 0.2, 0.6, 0.3, 0.55])
    sim = tri_plant.throw_batch(edges, rs, S.theta_dot)
    an = throw_map(part, edges, rs, S)
    assert sim.settled.all()
    assert (sim.edge1 == an.edge1).all() and (sim.jog == an.jog).all()
    assert np.abs(sim.r1_m - an.r1_m).max() < 0.003  # the comparison goal: |dR1| <= 3 mm
    # the catch is close to the paper's sticking impact: sub-0.2 mm slip and bounce of the impact vertex
    assert np.nanmax(sim.slip_m) < 2e-4
    assert np.nanmax(sim.bounce_m) < 2e-4


@pytest.mark.parametrize("tilt", [0.0, 0.05])
def test_resting_part_does_not_creep(tri_plant, tilt):
    # on the horizontal arm and on the arm held 2.9 deg down (the friction notes' 3 deg incline,
    # where MuJoCo's defaults creep 169 um/s): the sticking-catch regime holds the part
    pl = tri_plant
    pl.place_tilted(1, 0.3, tilt)
    st = pl.rollout_states(pl.state()[None], 8000, arm_angle=tilt)  # 2 s at rest
    q = st[0, :, 1 : 1 + pl.model.nq][:, pl._qadr]
    along = np.cos(tilt) * q[:, 0] + np.sin(tilt) * q[:, 1]
    creep = abs(along[-1] - along[2000]) / 1.5  # after 0.5 s of settling into the soft contact
    assert creep < 1e-6  # m/s: well under the 1.3e-5 m/s of elliptic + impratio 10 alone (friction notes)


def test_actuated_throw_keeps_the_grasp_and_lands_as_predicted(tri_plant):
    out = tri_plant.actuated_throw(1, 0.3, S.theta_dot, mu=S.mu)
    assert out["grasp_ok"]  # wrench cone on the measured arm state, and < 0.1 mm slip during the carry
    assert out["release_rate"] == pytest.approx(S.theta_dot, rel=0.02)  # servo tracking
    assert abs(out["arm_rate_at_impact"]) < 1e-3  # the arm is still during the catch
    pred = throw_map(
        tri_plant.part, np.array([1]), np.array([out["r_release_m"]]), ThrowSettings(theta_dot=out["release_rate"])
    )
    assert out["edge1"] == pred.edge1[0]
    assert abs(out["r1_m"] - pred.r1_m[0]) < 0.003
    assert math.isfinite(out["r1_m"])


@pytest.mark.slow
@pytest.mark.parametrize("name", ["1jag-triangle", "1jag-bracket"])
def test_mujoco_arm_reaches_the_analytic_cycle(name):
    # Figs. 6-7 on the MuJoCo arm: states spread over the grid, thrown until the cycle shows
    from feedsim.throw.plant import compare_cycle
    from feedsim.throw.throwmap import limit_set

    part = load_throw_part(name)
    ls = limit_set(part, S, n_r=6)
    n_throws = 400 if name == "1jag-bracket" else 250
    out = compare_cycle(part, S, ls, n_states=6, n_throws=n_throws)
    assert out["same_cycle_as_analytic"]
    assert out["converged_fraction"] >= 5 / 6  # one slow transient from R_min may still be jogging
    assert abs(out["throws_per_cycle"] - ls.throws_per_cycle) <= 1.0  # the comparison goal: +-1 throw
    assert out["same_edge_fraction"] >= 0.95 and out["median_abs_dr1_m"] <= 0.003

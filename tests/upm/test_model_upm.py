"""UPM model checks (Menagerie style): steps with noisy controls, limits, sensors, named access."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from feedsim.contact.upm import MU_PART, NORMAL_LOAD, PART_FRICTION
from feedsim.upm import parts
from feedsim.upm.plant import UpmPlant
from feedsim.upm.plate import PLATE_TOP_Z_M


def _scene_with_parts():
    root = parts.load_scene()
    parts.add_penny(root, name="penny0", xy_m=(0.05, 0.0))
    parts.add_chip(root, name="chip_l", xy_m=(-0.06, 0.05), shade="light")
    parts.add_chip(root, name="chip_d", xy_m=(0.0, -0.08), shade="dark")
    parts.add_mesh_object(root, "cube", name="cube0", xy_m=(0.1, 0.1))
    parts.apply_regime(root)
    return root


def test_scene_with_parts_steps_one_second_with_noisy_controls_without_warnings():
    plant = UpmPlant.from_root(_scene_with_parts())
    m, d = plant.model, plant.data
    rng = np.random.default_rng(0)
    for _ in range(int(round(1.0 / m.opt.timestep))):
        d.ctrl[:] = rng.normal(0.0, 30.0, m.nu)  # N: noisy coil commands, ~15 % of the limit
        mujoco.mj_step(m, d)
    assert all(d.warning[w].number == 0 for w in range(int(mujoco.mjtWarning.mjNWARNING)))
    assert np.all(np.isfinite(d.qpos))
    assert plant.parts_on_plate().all()


def test_timestep_and_coil_limits():
    plant = UpmPlant.from_root(_scene_with_parts())
    m, d = plant.model, plant.data
    assert m.opt.timestep <= 1e-4
    np.testing.assert_allclose(plant.params.coil_limit_n, 222.0)  # 50 lbf
    plant.set_coil_commands(np.array([1000.0, -1000.0, 1000.0, -1000.0]))
    mujoco.mj_step(m, d, 200)  # 20 ms = 27 coil time constants
    np.testing.assert_allclose(np.abs(plant.coil_forces()), 222.0, rtol=1e-6)


def test_plate_mass_matrix_is_constant_diagonal():
    plant = UpmPlant.from_root(parts.load_scene())
    m, d = plant.model, plant.data
    d.qpos[:3] = [0.002, -0.001, 0.03]
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    for i in range(m.nv):
        e = np.zeros(m.nv)
        e[i] = 1.0
        col = np.zeros(m.nv)
        mujoco.mj_mulM(m, d, col, e)
        full[:, i] = col
    np.testing.assert_allclose(full[:3, :3], plant.params.mass_matrix, atol=1e-12)


def test_accelerometers_measure_the_plate_acceleration():
    plant = UpmPlant.from_root(parts.load_scene())
    m, d = plant.model, plant.data
    plant.set_coil_commands(np.array([20.0, 20.0, 0.0, 0.0]))  # pure +x force, 40 N
    mujoco.mj_step(m, d, 100)
    mujoco.mj_forward(m, d)
    acc = plant.accelerometers_xy()
    a = d.qacc[:3]
    # Rigid plate: reading = a_c + alpha P^perp - w^2 P in the plate frame (yaw ~ 0 here).
    for k, site in enumerate(plant.accelerometer_sites_xy()):
        pred = a[:2] + a[2] * np.array([-site[1], site[0]]) - d.qvel[2] ** 2 * site
        np.testing.assert_allclose(acc[k], pred, rtol=1e-6, atol=1e-9)
    expected = (40.0 - 423.0 * d.qpos[0] - 0.55 * d.qvel[0]) / 0.8  # Newton: (F - k x - c v) / m
    # implicitfast treats the damping implicitly: qacc differs by ~ h c / m = 7e-5 relative.
    assert abs(plant.plate_acceleration()[0] - expected) < 2e-4 * abs(expected)


def test_torque_command_spins_the_plate_without_translation():
    plant = UpmPlant.from_root(parts.load_scene())
    # Allocation null space is (1, -1, 1, -1); a pure torque is (-1, 1, 1, -1) scaled.
    plant.set_coil_commands(np.array([-10.0, 10.0, 10.0, -10.0]))
    mujoco.mj_step(plant.model, plant.data, 100)
    pose = plant.plate_pose()
    assert abs(pose[2]) > 1e-4
    assert np.all(np.abs(pose[:2]) < 1e-9)


def test_parts_have_paper_dimensions_and_masses():
    plant = UpmPlant.from_root(_scene_with_parts())
    m = plant.model
    assert m.body("penny0").mass[0] == pytest.approx(0.0025)
    np.testing.assert_allclose(m.geom("penny0_rim").size[:2], [0.01905 / 2, 0.00152 / 2])
    np.testing.assert_allclose(m.geom("chip_l_rim").size[:2], [0.0195, 0.00165])
    # Support (plate contact) at the flat face's rms radius a / sqrt(2), same thickness.
    np.testing.assert_allclose(m.geom("chip_l_collision").size[:2], [0.0195 / np.sqrt(2), 0.00165])
    assert m.geom("chip_l_collision").rgba[0] > m.geom("chip_d_collision").rgba[0]  # light vs dark
    assert plant.part_names == ["penny0", "chip_l", "chip_d", "cube0"]
    np.testing.assert_allclose(plant.part_xy()[0], [0.05, 0.0])


def test_parts_rest_on_the_plate_top():
    plant = UpmPlant.from_root(_scene_with_parts())
    mujoco.mj_step(plant.model, plant.data, 2000)
    z = plant.part_positions()[:3, 2]
    expected = PLATE_TOP_Z_M + np.array([0.00152, 0.0033, 0.0033]) / 2
    np.testing.assert_allclose(z, expected, atol=1e-4)  # 0.1 mm: contact penetration is microns
    assert np.all(np.abs(plant.part_velocities()) < 1e-3)


def test_scaled_normal_load_gives_the_coulomb_friction_bound_mu_m_g():
    plant = UpmPlant.from_root(_scene_with_parts())
    m, d = plant.model, plant.data
    plant.sim.step(2000)
    mujoco.mj_forward(m, d)
    # discs carry the normal-load scaling; the mesh cube could tip, so it keeps its own weight
    lam = np.array([NORMAL_LOAD.factor if n != "cube0" else 1.0 for n in plant.part_names])
    normal = np.zeros(len(plant.part_names))
    f = np.zeros(6)
    bodies = [m.body(n).id for n in plant.part_names]
    for i in range(d.ncon):
        c = d.contact[i]
        mujoco.mj_contactForce(m, d, i, f)
        for k, b in enumerate(bodies):
            if b in (m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]):
                normal[k] += f[0]
                assert c.friction[0] == pytest.approx(MU_PART / lam[k])  # part geom wins (priority 1)
    weight = np.array([m.body(n).mass[0] for n in plant.part_names]) * plant.gravity_m_s2()
    np.testing.assert_allclose(normal, lam * weight, rtol=1e-4)  # at rest: load = lambda m g
    np.testing.assert_allclose(MU_PART / lam * normal, MU_PART * weight, rtol=1e-4)
    # Part-part rims keep the real coefficient (their normal force is not scaled).
    assert m.geom_friction[m.geom("chip_l_rim").id, 0] == pytest.approx(MU_PART)


def test_normal_load_pushes_along_world_minus_z_even_when_the_part_turns():
    plant = UpmPlant.from_root(_scene_with_parts())
    m, d = plant.model, plant.data
    a = m.actuator("penny0_load").id
    body = m.body("penny0").id
    d.qpos[m.jnt_qposadr[m.body_jntadr[body]] + 3 :][:4] = [np.cos(0.3), np.sin(0.3), 0.0, 0.0]  # tilted 0.6 rad
    mujoco.mj_forward(m, d)
    extra = (NORMAL_LOAD.factor - 1.0) * m.body_mass[body] * plant.gravity_m_s2()
    assert d.actuator_force[a] == pytest.approx(-extra)
    dof = m.jnt_dofadr[m.body_jntadr[body]]
    np.testing.assert_allclose(d.qfrc_actuator[dof : dof + 3], [0.0, 0.0, -extra], atol=1e-12)


def test_xml_carries_the_regime_values_and_the_true_friction():
    """models/upm/upm.xml alone compiles to the options and part class of UPM_FREE_PARTS."""
    bare = parts.load_scene()
    parts.add_penny(bare, name="p", xy_m=(0.0, 0.0))
    with_regime = parts.apply_regime(parts.load_scene())
    parts.add_penny(with_regime, name="p", xy_m=(0.0, 0.0))
    from feedsim.sim.scene import compile_scene

    a, b = compile_scene(bare).model, compile_scene(with_regime).model
    for key in ("timestep", "integrator", "cone", "impratio", "noslip_iterations", "solver", "iterations", "tolerance"):
        assert getattr(a.opt, key) == getattr(b.opt, key), key
    for g in ("p_rim", "p_collision"):
        for field in ("geom_solref", "geom_priority", "geom_condim", "geom_friction"):
            np.testing.assert_array_equal(getattr(a, field)[a.geom(g).id], getattr(b, field)[b.geom(g).id])
    assert tuple(a.geom_friction[a.geom("p_rim").id]) == pytest.approx(PART_FRICTION)  # true mu in the XML


def test_named_accessors_match_raw_arrays():
    plant = UpmPlant.from_root(_scene_with_parts())
    d = plant.data
    d.qvel[:3] = [0.1, -0.2, 0.3]
    np.testing.assert_allclose(plant.plate_velocity(), [0.1, -0.2, 0.3])
    np.testing.assert_allclose(plant.plate_pose(), d.qpos[:3])


def test_duplicate_part_name_is_rejected():
    from feedsim.errors import InputError

    root = parts.load_scene()
    parts.add_penny(root, name="a", xy_m=(0, 0))
    with pytest.raises(InputError, match="already has a body named 'a'"):
        parts.add_penny(root, name="a", xy_m=(0.05, 0))

"""Menagerie-style model checks for every device: compiles, steps 1 s with noisy controls, no warnings."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from feedsim.paths import MODELS_DIR
from feedsim.sim.scene import available_devices, compile_scene, load_scene

DEVICES = available_devices()


def test_every_device_folder_has_scene_model_and_readme():
    for device in DEVICES:
        folder = MODELS_DIR / device
        assert (folder / f"{device}.xml").is_file(), device
        assert (folder / "README.md").is_file(), device
        assert f'file="{device}.xml"' in (folder / "scene.xml").read_text(), device


@pytest.mark.parametrize("device", DEVICES)
def test_scene_steps_one_second_with_noisy_controls(device):
    scene = compile_scene(load_scene(device))
    m = scene.model
    d = mujoco.MjData(m)
    if m.nkey:
        mujoco.mj_resetDataKeyframe(m, d, 0)
    rng = np.random.default_rng(0)
    lo, hi = m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]
    limited = m.actuator_ctrllimited.astype(bool)
    n = int(round(1.0 / m.opt.timestep))
    for _ in range(n):
        u = rng.normal(scale=0.1, size=m.nu)
        d.ctrl[:] = np.where(limited, lo + (hi - lo) * (0.5 + 0.5 * np.clip(u, -1, 1)), u)
        mujoco.mj_step(m, d)
    assert all(d.warning[w].number == 0 for w in range(int(mujoco.mjtWarning.mjNWARNING))), device
    assert np.all(np.isfinite(d.qpos))


@pytest.mark.parametrize("device", DEVICES)
def test_every_element_named(device):
    m = compile_scene(load_scene(device)).model
    for i in range(1, m.nbody):
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i), f"{device}: body {i} unnamed"
    for i in range(m.njnt):
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i), f"{device}: joint {i} unnamed"
    for i in range(m.nu):
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i), f"{device}: actuator {i} unnamed"

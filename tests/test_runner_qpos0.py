"""ctx.simulate(qpos0=...) may set free-joint start poses only (slide/hinge are measured from qpos0)."""

import mujoco
import numpy as np
import pytest

from feedsim.runner import _check_free_only_qpos0

XML = """
<mujoco>
  <worldbody>
    <body name="free_part" pos="0 0 1"><freejoint/><geom size="0.01"/></body>
    <body name="slider"><joint name="x" type="slide" axis="1 0 0"/><geom size="0.01"/></body>
  </worldbody>
</mujoco>
"""


def test_free_joint_entries_may_change_but_a_slide_joint_may_not():
    model = mujoco.MjModel.from_xml_string(XML)
    q = model.qpos0.copy()
    q[:3] = (0.1, 0.2, 0.3)  # free joint position: allowed
    _check_free_only_qpos0(model, q)
    q[7] = 0.05  # the slide joint: would move its reference, not the body
    with pytest.raises(ValueError, match="slide/hinge joint 'x'"):
        _check_free_only_qpos0(model, q)


def test_why_it_is_refused_a_slide_body_does_not_move_with_qpos0():
    model = mujoco.MjModel.from_xml_string(XML)
    data = mujoco.MjData(model)
    model.qpos0[7] = 0.05
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    assert np.isclose(data.body("slider").xpos[0], 0.0)  # exact kinematics: qpos - qpos0 = 0

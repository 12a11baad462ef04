"""Per-frame body speeds: every recording plots how its moving bodies moved."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from feedsim.sim.frame_metrics import BodySpeeds

XML = """
<mujoco>
  <option timestep="0.001" gravity="0 0 0"/>
  <worldbody>
    <body name="slider"><joint name="x" type="slide" axis="1 0 0"/><geom size="0.01" mass="1"/></body>
    <body name="fixed" pos="0 1 0"><geom size="0.01"/></body>
    <body pos="0 2 0"><freejoint/><geom size="0.01" mass="1"/></body>
  </worldbody>
</mujoco>
"""


def test_speeds_are_the_body_origin_speeds_of_bodies_with_joints():
    m = mujoco.MjModel.from_xml_string(XML)
    d = mujoco.MjData(m)
    d.qvel[0] = 0.25  # slider along x, m/s
    d.qvel[1:7] = [0.0, 0.3, 0.4, 0.0, 0.0, 2.0]  # the free body: 0.5 m/s, spinning about z through its origin
    mujoco.mj_forward(m, d)
    speeds = BodySpeeds(m)
    assert speeds.names == ("slider_speed_m_s", "body3_speed_m_s")  # the welded body has no joint
    # force-free bodies keep their velocities; the spin about the origin adds nothing to its speed
    assert speeds(m, d) == pytest.approx({"slider_speed_m_s": 0.25, "body3_speed_m_s": 0.5}, rel=1e-12)
    mujoco.mj_step(m, d, nstep=10)
    assert speeds(m, d) == pytest.approx({"slider_speed_m_s": 0.25, "body3_speed_m_s": 0.5}, rel=1e-9)


def test_speed_of_an_offset_body_on_a_spinning_parent_is_omega_times_radius():
    xml = """<mujoco><option gravity="0 0 0"/><worldbody>
      <body name="arm"><joint name="hinge" axis="0 0 1"/><geom size="0.01" mass="1"/>
        <body name="tip" pos="0.2 0 0">
          <joint name="tip_slide" type="slide" axis="0 0 1"/><geom size="0.01" mass="1"/>
        </body>
      </body></worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.qvel[:] = [3.0, 0.0]  # 3 rad/s about z: the tip's origin moves at 0.6 m/s
    mujoco.mj_forward(m, d)
    got = BodySpeeds(m)(m, d)
    assert got == pytest.approx({"arm_speed_m_s": 0.0, "tip_speed_m_s": 0.6}, abs=1e-12)  # rounding only


def test_every_recording_without_its_own_speeds_gets_body_speeds_over_time(tmp_path):
    from feedsim.recording.reader import read_recording
    from feedsim.runner import run_scenario

    out = tmp_path / "bowl-convey.mcap"
    run_scenario("bowl-convey", seed=0, overrides={"cycles": "15", "measure_cycles": "2"}, out=out)  # 0.5 s at 30 Hz
    rec = read_recording(out)
    speed_names = [n for n in rec.metrics if n.endswith("_speed_m_s")]
    assert speed_names, rec.metrics.keys()
    t, v = rec.metrics[speed_names[0]]
    assert len(t) >= 25 and np.all(np.diff(t) > 0) and np.all(np.isfinite(v))  # 100 Hz frames over 0.5 s

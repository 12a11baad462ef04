"""The stepping loop: hooks, frame cadence, the open-loop fast path, divergence detection."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from feedsim.errors import SimulationError
from feedsim.recording.reader import read_recording
from feedsim.recording.writer import Recorder
from feedsim.sim.plant import Plant
from feedsim.sim.scene import CompiledScene
from feedsim.sim.simulation import Simulation

SLIDER_XML = """
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <body name="cart">
      <joint name="slide" type="slide" axis="1 0 0" damping="0.5"/>
      <geom type="box" size="0.05 0.05 0.05" mass="1"/>
    </body>
    <body name="ball" pos="0 0 1">
      <freejoint/>
      <geom type="sphere" size="0.05" mass="0.2"/>
    </body>
  </worldbody>
  <actuator><motor name="push" joint="slide" ctrllimited="true" ctrlrange="-5 5"/></actuator>
  <sensor><jointpos name="x" joint="slide"/></sensor>
</mujoco>
"""


def _scene(xml: str = SLIDER_XML) -> CompiledScene:
    return CompiledScene(model=mujoco.MjModel.from_xml_string(xml), xml=xml, assets={})


def test_run_advances_exact_steps_and_calls_hooks():
    sim = Simulation(_scene())
    calls = []
    sim.add_hook(lambda m, d: calls.append(d.time))
    sim.run(0.1)
    assert sim.time_s == pytest.approx(0.1, abs=1e-12)
    assert len(calls) == 50  # one call before each of the 0.1 / 0.002 steps


def test_hook_period():
    sim = Simulation(_scene())
    calls = []
    sim.add_hook(lambda m, d: calls.append(1), period_steps=5)
    sim.step(50)
    assert len(calls) == 10


def test_hook_free_chunks_match_plain_stepping():
    """The nstep fast path gives bit-identical states to a per-step mj_step loop."""
    sim = Simulation(_scene())
    sim.data.ctrl[:] = 1.5
    sim.run(0.5)
    m = mujoco.MjModel.from_xml_string(SLIDER_XML)
    d = mujoco.MjData(m)
    d.ctrl[:] = 1.5
    for _ in range(250):
        mujoco.mj_step(m, d)
    np.testing.assert_array_equal(sim.data.qpos, d.qpos)
    np.testing.assert_array_equal(sim.data.qvel, d.qvel)


def test_open_loop_matches_per_step_reference():
    """Plant.rollout (mujoco.rollout, chunked per frame) reproduces a slow reference loop."""
    rng = np.random.default_rng(0)
    ctrl = rng.uniform(-5, 5, size=(237, 1))  # not a multiple of the frame period
    sim = Simulation(_scene())
    sensors = Plant(sim).rollout(ctrl)
    m = mujoco.MjModel.from_xml_string(SLIDER_XML)
    d = mujoco.MjData(m)
    ref = []
    for u in ctrl:
        d.ctrl[:] = u
        mujoco.mj_step(m, d)
        ref.append(d.sensordata.copy())
    # Same dynamics, same order of operations: agreement to rounding.
    np.testing.assert_allclose(sim.data.qpos, d.qpos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sensors[:, 0], np.array(ref)[:, 0], rtol=0, atol=1e-12)
    assert sim.time_s == pytest.approx(237 * 0.002, abs=1e-12)


def test_plant_named_access_and_state_round_trip():
    sim = Simulation(_scene())
    plant = Plant(sim)
    plant.actuator("push").ctrl[:] = 2.0
    sim.step(37)
    assert plant.joint("slide").qpos[0] > 0  # pushed along +x
    assert plant.sensor("x").data[0] == sim.data.sensordata[plant.sensor_slice("x")][0]
    saved = plant.state()
    mujoco.mj_forward(sim.model, sim.data)  # derived quantities (xpos, cvel) of the current state
    pos, quat = plant.part_pose("ball")
    vel = plant.part_velocity("ball")
    # free fall from rest for 37 steps of semi-implicit Euler: v = -g n h, linear part of (6,)
    assert vel[2] == pytest.approx(-9.81 * 37 * 0.002, rel=1e-12)
    np.testing.assert_array_equal(vel[3:], 0.0)
    np.testing.assert_array_equal(quat, [1.0, 0.0, 0.0, 0.0])
    sim.step(20)
    assert plant.part_pose("ball")[0][2] < pos[2]
    plant.set_state(saved)
    np.testing.assert_array_equal(plant.part_pose("ball")[0], pos)
    assert sim.time_s == pytest.approx(37 * 0.002, abs=1e-15)


def test_plant_rollout_is_the_same_chunked_or_not_and_returns_states():
    """Chunking at frames does not change the trajectory (one rollout vs frame-sized calls)."""
    ctrl = np.random.default_rng(1).uniform(-5, 5, size=(123, 1))
    a = Plant(Simulation(_scene(), tf_rate_hz=500.0))  # a frame every step: 123 chunks
    b = Plant(Simulation(_scene(), tf_rate_hz=1.0))  # one chunk
    sa, states = a.rollout(ctrl, return_states=True)
    sb = b.rollout(ctrl)
    np.testing.assert_array_equal(sa, sb)
    np.testing.assert_array_equal(a.state_qpos(states[-1]), b.data.qpos)
    with pytest.raises(ValueError, match="shape"):
        a.rollout(np.zeros((3, 2)))


def test_open_loop_records_frames_at_rate(tmp_path):
    path = tmp_path / "r.mcap"
    with Recorder(path) as rec:
        rec.write_metadata({"scenario": "unit", "seed": 0, "parameters": {}})
        sim = Simulation(_scene(), recorder=rec, tf_rate_hz=100.0)
        Plant(sim).rollout(np.zeros((100, 1)))  # 0.2 s
        rec.commit()
    r = read_recording(path)
    np.testing.assert_allclose(r.tf_times_s, np.arange(21) * 0.01, atol=1e-9)


@pytest.mark.parametrize(
    "setup, message",
    [
        # 1e9 N on a 0.2 kg ball: finite but absurd energy.
        (lambda sim: sim.add_hook(lambda m, d: d.xfrc_applied.__setitem__((2, 2), 1e9)), "kinetic energy"),
        # 1e300 N overflows the acceleration: MuJoCo flags it and silently resets the state.
        (lambda sim: sim.add_hook(lambda m, d: d.xfrc_applied.__setitem__((2, 2), 1e300)), "mjWARN_BADQACC"),
        (lambda sim: sim.data.ctrl.__setitem__(slice(None), np.nan), "mjWARN_BADCTRL"),
        (lambda sim: sim.data.qvel.__setitem__(0, 100.0), "kinetic energy"),  # 1 kg cart at 100 m/s > 50 m/s bound
    ],
)
def test_divergence_is_reported(setup, message):
    sim = Simulation(_scene())
    setup(sim)
    with pytest.raises(SimulationError, match=message):
        sim.run(1.0)


def test_diverged_run_exits_1_with_one_line(capsys, monkeypatch):
    import feedsim.runner
    from feedsim.cli import main

    def diverging(*args, **kwargs):
        sim = Simulation(_scene())
        sim.data.qvel[0] = 100.0
        sim.run(1.0)

    monkeypatch.setattr(feedsim.runner, "run_scenario", diverging)
    assert main(["run", "drop-test", "--no-record"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: simulation diverged") and "Traceback" not in err


def test_until_stops_early():
    sim = Simulation(_scene())
    stopped = sim.run(1.0, until=lambda s: s.time_s >= 0.3 - 1e-9)
    assert stopped
    assert sim.time_s == pytest.approx(0.3, abs=1e-9)

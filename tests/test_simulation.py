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


def test_reused_data_gives_the_fresh_trajectory_bit_for_bit():
    """Simulation(data=...) resets a used MjData (mj_resetData): the same run as with a fresh one."""
    scene = _scene()
    fresh = Simulation(scene)
    fresh.data.ctrl[:] = 1.5
    fresh.run(0.3)
    used = mujoco.MjData(scene.model)
    used.ctrl[:] = -4.0  # leave everything dirty: state, time, warm start, controls, warnings
    used.xfrc_applied[2, 0] = 3.0
    mujoco.mj_step(scene.model, used, nstep=77)
    used.warning[int(mujoco.mjtWarning.mjWARN_INERTIA)].number = 5
    again = Simulation(scene, data=used)
    assert again.data is used and again.time_s == 0.0
    again.data.ctrl[:] = 1.5
    again.run(0.3)
    for field in ("qpos", "qvel", "qacc", "qacc_warmstart", "act", "sensordata", "xpos", "cvel"):
        np.testing.assert_array_equal(getattr(again.data, field), getattr(fresh.data, field), err_msg=field)
    np.testing.assert_array_equal(again.data.warning.number, fresh.data.warning.number)  # counters reset too
    assert again.time_s == fresh.time_s


def test_reused_data_must_belong_to_the_model():
    other = mujoco.MjModel.from_xml_string(SLIDER_XML)
    with pytest.raises(ValueError, match="scene.model"):
        Simulation(_scene(), data=mujoco.MjData(other))


@pytest.mark.filterwarnings("ignore:overflow encountered")  # 1e200 squared: the point of the sample
def test_divergence_prefilter_is_clean_on_a_calm_state_and_never_misses_a_stepped_one():
    """The scalar pre-filter passes a calm state (else it saves nothing), and on 300 states MuJoCo
    stepped to from random bad inputs (NaN, +-inf, huge and absurd values in positions,
    velocities, controls, applied forces) it trips wherever the full diagnosis raises."""
    from feedsim.sim.divergence import DivergenceMonitor

    sim = Simulation(_scene())
    sim.run(0.05)
    sim.data.energy[:] = (3.0, 7.0)
    assert DivergenceMonitor(sim.model, data=sim.data).clean(sim.model, sim.data)
    np.testing.assert_array_equal(sim.data.energy, (3.0, 7.0))  # mj_energyVel's output is put back
    rng = np.random.default_rng(3)
    bad = (np.nan, np.inf, -np.inf, 1e200, 1e5, 0.0)
    raised = 0
    for _ in range(300):
        sim = Simulation(_scene())
        m, d = sim.model, sim.data
        mon = DivergenceMonitor(m, data=d)
        mujoco.mj_step(m, d, nstep=int(rng.integers(1, 20)))
        target = (d.qpos, d.qvel, d.ctrl, d.xfrc_applied.reshape(-1))[rng.integers(4)]
        target[rng.integers(len(target))] = bad[rng.integers(len(bad))]
        mujoco.mj_step(m, d, nstep=int(rng.integers(1, 11)))  # up to one frame's chunk
        clean = mon.clean(m, d)
        try:
            mon.diagnose(m, d)
        except SimulationError:
            raised += 1
            assert not clean, (d.qpos, d.qvel)
    assert raised > 80  # the sample does exercise the failing side


@pytest.mark.parametrize("field", ["qpos", "qvel"])
def test_non_finite_state_is_reported(field):
    """A NaN written by hand: the full diagnosis names it; stepping on, the frame check raises
    (a NaN velocity makes the energy NaN; a NaN position MuJoCo flags at the next step)."""
    sim = Simulation(_scene())
    sim.step(3)
    getattr(sim.data, field)[0] = np.nan
    with pytest.raises(SimulationError, match="non-finite state"):
        sim._monitor.diagnose(sim.model, sim.data)
    if field == "qvel":
        with pytest.raises(SimulationError, match="non-finite state"):
            sim._monitor.check(sim.model, sim.data)
    with pytest.raises(SimulationError, match="non-finite|mjWARN_BADQ"):
        sim.run(0.1)


def test_harmless_warning_does_not_disable_the_prefilter():
    """An inertia warning is not divergence; after one diagnosis it is the new baseline."""
    sim = Simulation(_scene())
    sim.data.warning[int(mujoco.mjtWarning.mjWARN_INERTIA)].number += 1
    assert not sim._monitor.clean(sim.model, sim.data)
    sim._monitor.check(sim.model, sim.data)  # not divergence
    assert sim._monitor.clean(sim.model, sim.data)
    sim.data.warning[int(mujoco.mjtWarning.mjWARN_CONTACTFULL)].number += 1
    with pytest.raises(SimulationError, match="mjWARN_CONTACTFULL"):
        sim._monitor.check(sim.model, sim.data)

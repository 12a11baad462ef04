"""The /feedsim/predictions channel: ctx.predict_* -> JSON records + Foxglove ghosts, read back."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader

from feedsim.recording import topics
from feedsim.recording.reader import read_recording
from feedsim.recording.writer import Recorder
from feedsim.runner import RunContext
from feedsim.scenario import Params, Scenario
from feedsim.sim.scene import CompiledScene

XML = """
<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1" material="m"/>
    <body name="tumbler" pos="0 0 0.3">
      <freejoint/>
      <geom name="tumbler_box" type="box" size="0.03 0.02 0.01" pos="0.01 0 0" rgba="0.8 0.4 0.1 1"/>
    </body>
  </worldbody>
  <asset><material name="m" rgba="1 1 1 1"/></asset>
</mujoco>
"""


def _ctx(rec: Recorder) -> RunContext:
    scenario = Scenario(name="unit", device="testbed", description="", params=(), run=lambda ctx: None)
    ctx = RunContext(scenario, Params({}), 0, rec)
    model = mujoco.MjModel.from_xml_string(XML)
    ctx.simulate(CompiledScene(model, XML, {}))
    return ctx


def _record(path) -> None:
    with Recorder(path) as rec:
        rec.write_metadata({"scenario": "unit", "seed": 0, "parameters": {}})
        ctx = _ctx(rec)
        ctx.simulation.step(30)
        # 90 degrees about z, MuJoCo order (w, x, y, z).
        q = np.array([np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)])
        ctx.predict_pose("tumbler", 0.5, [0.1, 0.0, 0.01], q, label="rest_pose")
        ctx.predict_trajectory("tumbler", [0.0, 0.1, 0.2], [[0, 0, 0.3], [0, 0, 0.2], [0, 0, 0.05]], label="fall")
        ctx.predict_fate("tumbler", 0.6, "fed", pos_m=[0.1, 0.0, 0.01])
        rec.commit()


def test_predictions_roundtrip_with_xyzw_and_times(tmp_path):
    path = tmp_path / "p.mcap"
    _record(path)
    preds = read_recording(path).predictions
    # log-time order: trajectory (t=0), pose (0.5), fate (0.6)
    assert [p["kind"] for p in preds] == ["trajectory", "pose", "fate"]
    traj, pose, fate = preds
    assert pose["name"] == "tumbler" and pose["label"] == "rest_pose"
    # issued at the simulated time of the call: 30 steps of the default 2 ms timestep.
    assert pose["issued_t_s"] == pytest.approx(0.06, abs=1e-12)
    assert pose["t_s"] == 0.5
    np.testing.assert_allclose(pose["quat_xyzw"], [0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)], atol=1e-15)
    assert traj["times_s"] == [0.0, 0.1, 0.2] and len(traj["points_m"]) == 3
    assert fate["fate"] == "fed" and fate["pos_m"] == [0.1, 0.0, 0.01]


def test_prediction_ghost_scene_places_the_body_geometry(tmp_path):
    path = tmp_path / "p.mcap"
    _record(path)
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        by_topic = {c.topic: reader.get_summary().schemas[c.schema_id] for c in reader.get_summary().channels.values()}
        scenes = [SceneUpdate.FromString(m.data) for _, c, m in reader.iter_messages(topics=[topics.PREDICTIONS_SCENE])]
    assert by_topic[topics.PREDICTIONS].encoding == "jsonschema"
    assert by_topic[topics.PREDICTIONS_SCENE].name == "foxglove.SceneUpdate"
    ent = {e.id: e for s in scenes for e in s.entities}
    ghost = ent["predicted/tumbler/rest_pose"]
    assert ghost.frame_id == "world" and len(ghost.cubes) == 1
    cube = ghost.cubes[0]
    # geom offset (0.01, 0, 0) in the body turned 90 degrees about z -> (0, 0.01, 0) + body position.
    p = cube.pose.position
    np.testing.assert_allclose([p.x, p.y, p.z], [0.1, 0.01, 0.01], atol=1e-12)
    assert cube.color.a < 0.5 and cube.color.r == pytest.approx(0.8)  # translucent, the body's own colour
    assert len(ent["predicted/tumbler/fall"].lines[0].points) == 3
    assert ent["predicted/tumbler/fate"].texts[0].text == "tumbler: fed"


@pytest.mark.parametrize(
    ("kind", "kwargs", "match"),
    [
        ("pose", {"pos_m": [0, 0, np.nan], "quat_xyzw": [0, 0, 0, 1]}, "finite"),
        ("pose", {"pos_m": [0, 0, 0], "quat_xyzw": [0, 0, 0, 2]}, "unit quaternion"),
        ("pose", {"pos_m": [0, 0], "quat_xyzw": [0, 0, 0, 1]}, "shape"),
        ("trajectory", {"points_m": [[0, 0, 0]], "times_s": [0.0, 1.0]}, "shape"),
        ("fate", {}, "fate"),
        ("landing", {}, "kind"),
    ],
)
def test_bad_predictions_raise(tmp_path, kind, kwargs, match):
    with Recorder(tmp_path / "bad.mcap") as rec, pytest.raises(ValueError, match=match):
        rec.write_prediction(0.0, kind, "tumbler", **kwargs)


def test_context_without_recorder_ignores_predictions():
    scenario = Scenario(name="unit", device="testbed", description="", params=(), run=lambda ctx: None)
    ctx = RunContext(scenario, Params({}), 0, None)
    ctx.predict_pose("x", 0.0, [0, 0, 0], [1, 0, 0, 0])  # no recording: nothing to write, no error


def test_play_draws_every_prediction_kind(tmp_path):
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    from feedsim.playback.rerun_play import play

    rerun = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")
    if rerun is None:
        pytest.skip("rerun CLI not installed")
    path = tmp_path / "p.mcap"
    _record(path)
    rrd = play(path, save=tmp_path / "p.rrd")
    text = subprocess.run([rerun, "rrd", "print", "-vv", str(rrd)], capture_output=True, text=True, timeout=300).stdout
    ghost = "/world/predicted/tumbler/rest_pose/tumbler_box"
    for needle in (ghost, f"{ghost}/outline", "/world/predicted/tumbler/fall", "LineStrips3D:strips",
                   "/world/predicted/tumbler/fate", "Points3D:labels"):
        assert needle in text, needle


def test_prediction_paths_escape_spaces_in_labels():
    """A label such as "theory mean speed" becomes one escaped entity-path part (Rerun warns about
    raw whitespace in entity paths)."""
    import rerun as rr

    from feedsim.playback.predictions import prediction_path

    path = prediction_path({"name": "part", "label": "theory mean speed", "kind": "trajectory"})
    assert path == "world/predicted/part/theory\\ mean\\ speed"
    assert rr.new_entity_path(["world", "predicted", "part", "theory mean speed"]).lstrip("/") == path

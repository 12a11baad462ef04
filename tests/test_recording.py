"""MCAP recordings: round trip against MjData, atomic writes, determinism, Foxglove schemas."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader

from feedsim.errors import InputError
from feedsim.recording import topics
from feedsim.recording.reader import read_recording
from feedsim.recording.writer import Recorder
from feedsim.runner import run_scenario
from feedsim.sim.scene import CompiledScene
from feedsim.sim.simulation import Simulation

XML = """
<mujoco>
  <option timestep="0.001"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="tumbler" pos="0 0 0.3" euler="0.3 0.2 0.1">
      <freejoint/>
      <geom type="box" size="0.03 0.02 0.01" mass="0.1"/>
      <geom type="capsule" size="0.005 0.02" pos="0 0 0.02" mass="0.01"/>
    </body>
  </worldbody>
</mujoco>
"""


def test_roundtrip_poses_match_mjdata(tmp_path):
    path = tmp_path / "rt.mcap"
    model = mujoco.MjModel.from_xml_string(XML)
    expected_pos, expected_quat = [], []
    with Recorder(path, tf_rate_hz=50.0) as rec:
        rec.write_metadata({"scenario": "unit", "seed": 1, "parameters": {"a": 1}})
        sim = Simulation(CompiledScene(model, XML, {}), recorder=rec, tf_rate_hz=50.0)
        expected_pos.append(sim.data.xpos[1:].copy())
        expected_quat.append(sim.data.xquat[1:].copy())
        for _ in range(10):
            sim.step(20)  # one frame per 20 steps at 50 Hz
            expected_pos.append(sim.data.xpos[1:].copy())
            expected_quat.append(sim.data.xquat[1:].copy())
        sim.event("done", "ten frames", count=10)
        sim.metric("height_m", float(sim.data.xpos[1, 2]))
        rec.commit()
    r = read_recording(path)
    assert r.frame_names == ["tumbler"]
    np.testing.assert_allclose(r.tf_times_s, np.arange(11) * 0.02, atol=1e-9)
    # protobuf stores doubles: the poses come back bit-exact.
    np.testing.assert_array_equal(r.positions, np.array(expected_pos))
    np.testing.assert_array_equal(r.quaternions_wxyz, np.array(expected_quat))
    assert r.events[0]["kind"] == "done" and r.events[0]["data"] == {"count": 10}
    assert r.metrics["height_m"][1][0] == pytest.approx(expected_pos[-1][0, 2])
    assert r.metadata["format_version"] == topics.FORMAT_VERSION
    # The attached model recompiles to the same model.
    again = mujoco.MjModel.from_xml_string(r.model_xml, r.assets)
    assert again.nbody == model.nbody and again.ngeom == model.ngeom
    scene = SceneUpdate.FromString(r.scene_payload)
    ids = {e.id for e in scene.entities}
    assert ids == {"world", "tumbler"}
    tumbler = next(e for e in scene.entities if e.id == "tumbler")
    assert len(tumbler.cubes) == 1 and len(tumbler.cylinders) == 1 and len(tumbler.spheres) == 2


def test_schemas_are_foxglove_protobuf(tmp_path):
    summary = run_scenario("drop-test", seed=1, out=tmp_path / "d.mcap")
    with open(summary["recording"], "rb") as fh:
        s = make_reader(fh).get_summary()
    by_topic = {c.topic: s.schemas[c.schema_id] for c in s.channels.values()}
    assert by_topic["/tf"].name == "foxglove.FrameTransforms" and by_topic["/tf"].encoding == "protobuf"
    assert by_topic["/scene"].name == "foxglove.SceneUpdate"
    for t in (topics.METADATA, topics.EVENTS, topics.METRICS):
        assert by_topic[t].encoding == "jsonschema"


def test_failed_run_leaves_no_file_and_keeps_old_one(tmp_path):
    path = tmp_path / "keep.mcap"
    path.write_bytes(b"previous recording")
    with pytest.raises(RuntimeError):
        with Recorder(path) as rec:
            rec.write_metadata({"scenario": "unit", "seed": 0, "parameters": {}})
            raise RuntimeError("crash mid-run")
    assert path.read_bytes() == b"previous recording"
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind


@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o027, 0o640)])
def test_recording_is_one_temporary_file_with_the_umask_mode_then_the_target(tmp_path, monkeypatch, mask, mode):
    """While writing, the folder holds the recording's temporary file only, and making it is the
    write check (no probe file made and removed first: mkstemp, which the probe uses, is not
    called); the file has the mode ``open()`` gives under the umask; a target that is a folder,
    or in a missing folder, is refused up front."""
    import os
    import tempfile

    def no_probe(*args, **kwargs):
        raise AssertionError("a probe file was made")

    old = os.umask(mask)
    try:
        path = tmp_path / "r.mcap"
        with monkeypatch.context() as m:
            m.setattr(tempfile, "mkstemp", no_probe)
            rec = Recorder(path)
        with rec:
            rec.write_metadata({"scenario": "unit", "seed": 0, "parameters": {}})
            during = list(tmp_path.iterdir())
            assert len(during) == 1 and during[0].name.startswith(".r.mcap.") and during[0].suffix == ".tmp"
            assert during[0].stat().st_mode & 0o777 == mode
            rec.commit()
        assert list(tmp_path.iterdir()) == [path] and path.stat().st_mode & 0o777 == mode
    finally:
        os.umask(old)
    with pytest.raises(InputError, match="is a directory"):
        Recorder(tmp_path)
    with pytest.raises(InputError, match="does not exist"):
        Recorder(tmp_path / "missing" / "r.mcap")
    assert list(tmp_path.iterdir()) == [path]


def test_recordings_are_flushed_to_disk_only_when_durable_and_other_outputs_always(tmp_path, monkeypatch):
    """A recording is renamed without an fsync unless made with ``durable=True``; every other
    output written through feedsim.outputs (atomic_write) is fsynced before its rename."""
    import os

    from feedsim import outputs

    synced = []
    real_fsync = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: synced.append(fd) or real_fsync(fd))
    for durable, calls in ((False, 0), (True, 1)):
        synced.clear()
        with Recorder(tmp_path / f"d{durable}.mcap", durable=durable) as rec:
            rec.write_metadata({"scenario": "unit", "seed": 0, "parameters": {}})
            rec.commit()
        assert len(synced) == calls
        assert read_recording(tmp_path / f"d{durable}.mcap").metadata["scenario"] == "unit"
    synced.clear()
    with outputs.atomic_write(tmp_path / "table.bin") as fh:
        fh.write(b"rows")
    assert len(synced) == 1 and (tmp_path / "table.bin").read_bytes() == b"rows"


def test_same_seed_same_tf_payloads_and_other_seed_differs(tmp_path):
    a = read_recording(run_scenario("drop-test", seed=7, out=tmp_path / "a.mcap")["recording"])
    b = read_recording(run_scenario("drop-test", seed=7, out=tmp_path / "b.mcap")["recording"])
    c = read_recording(run_scenario("drop-test", seed=8, out=tmp_path / "c.mcap")["recording"])
    assert a.tf_payloads == b.tf_payloads
    assert a.scene_payload == b.scene_payload
    # Nothing in the file depends on wall-clock time or thread timing: the files are byte-identical.
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()
    n = min(len(a.tf_payloads), len(c.tf_payloads))
    assert not np.allclose(a.positions[:n], c.positions[:n])


def test_reader_errors(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_recording(tmp_path / "missing.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x00" * 64)
    with pytest.raises(InputError, match="junk.mcap"):
        read_recording(junk)


def test_data_section_crc_is_written_and_checks_the_bytes(tmp_path):
    import shutil
    import subprocess
    import sys
    import zlib
    from pathlib import Path

    from mcap.records import DataEnd, Footer
    from mcap.stream_reader import StreamReader

    path = Path(run_scenario("drop-test", seed=3, out=tmp_path / "crc.mcap")["recording"])
    with path.open("rb") as fh:
        records = list(StreamReader(fh).records)
    data_end = next(r for r in records if isinstance(r, DataEnd))
    footer = next(r for r in records if isinstance(r, Footer))
    raw = path.read_bytes()
    # DataEnd (opcode 1 B + length 8 B + crc 4 B) sits just before the summary section; its CRC
    # is the CRC-32 of every byte before it (MCAP spec), magic included.
    assert data_end.data_section_crc != 0
    assert data_end.data_section_crc == zlib.crc32(raw[: footer.summary_start - 13])
    assert read_recording(path).predictions  # our reader still accepts the file
    rerun = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")
    if rerun is not None:
        r = subprocess.run([rerun, "mcap", "check", str(path)], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr


def test_runner_plots_final_metrics_of_a_scenario_without_time_series(tmp_path, monkeypatch):
    import feedsim.runner as runner
    from feedsim.scenario import Scenario, ScenarioResult

    def run(ctx):
        sim = ctx.simulate(CompiledScene(mujoco.MjModel.from_xml_string(XML), XML, {}))
        sim.run(0.05)
        return ScenarioResult(metrics={"height_m": float(sim.data.xpos[1, 2]), "label": "x", "ok": True})

    quiet = Scenario(name="quiet", device="testbed", description="", params=(), run=run)
    monkeypatch.setattr(runner, "get_scenario", lambda name: quiet)
    summary = runner.run_scenario("quiet", out=tmp_path / "q.mcap")
    rec = read_recording(summary["recording"])
    # one sample at the end of the run, numbers only (strings and booleans are not plotted); the
    # falling body's speed is recorded at every frame (BodySpeeds)
    assert set(rec.metrics) == {"height_m", "tumbler_speed_m_s"}
    assert len(rec.metrics["tumbler_speed_m_s"][0]) == 5  # 0.05 s at 100 Hz
    t, v = rec.metrics["height_m"]
    assert t.tolist() == [summary["sim_time_s"]] and v[0] == summary["metrics"]["height_m"]


def test_benchmark_candidate_writers_write_the_same_recording(tmp_path, monkeypatch):
    """The recording-cost candidates (benchmarks/bench_runner.py) write what the default Recorder
    writes.  The default (bulk encoders, batched Message records into the ``mcap`` package's
    writer) writes the thread's bytes: the thread encodes record by record with the protobuf
    runtime and json and calls ``Writer.add_message`` per message, so byte equality checks the
    vectorised /tf and metrics encoders and the batch writer (chunks, message indexes,
    statistics) at once.  The writer process writes the thread's bytes too; the two
    foxglove-sdk candidates each other's (same Rust writer, byte-identical encoders); each
    candidate the same bytes twice for one seed."""
    import feedsim.runner as runner
    from feedsim.recording.backends import BulkSdkRecorder, ProcessRecorder, SdkRecorder, ThreadRecorder

    paths = {}
    candidates = (("bulk", Recorder), ("bulk2", Recorder), ("thread", ThreadRecorder), ("process", ProcessRecorder),
                  ("sdk", SdkRecorder), ("bulk_sdk", BulkSdkRecorder))  # fmt: skip
    for name, cls in candidates:
        monkeypatch.setattr(runner, "Recorder", cls)
        paths[name] = runner.run_scenario("drop-test", seed=2, out=tmp_path / f"{name}.mcap")["recording"]
    raw = {k: open(v, "rb").read() for k, v in paths.items()}
    assert raw["bulk"] == raw["bulk2"] == raw["thread"] == raw["process"]
    assert raw["sdk"] == raw["bulk_sdk"]
    a, b = read_recording(paths["sdk"]), read_recording(paths["bulk"])
    assert a.tf_payloads == b.tf_payloads and a.events == b.events and a.predictions == b.predictions
    assert a.scene_payload == b.scene_payload and a.metadata == b.metadata and a.model_xml == b.model_xml
    assert {k: v[1].tolist() for k, v in a.metrics.items()} == {k: v[1].tolist() for k, v in b.metrics.items()}


@pytest.mark.parametrize(
    "names",
    [["plate", "part", "a_longer_body_name", "x" * 200],  # the last: two-byte varint lengths
     [f"b{i}" for i in range(9)]],  # over 7 bodies: layouts keyed by byte rows, not one int64
)  # fmt: skip
def test_vectorised_tf_encoder_matches_the_protobuf_runtime(names):
    from feedsim.recording.foxglove import tf_template
    from feedsim.recording.tf_encode import encode_frame_transforms

    rng = np.random.default_rng(0)
    n = len(names)
    t = np.arange(300) * 10_000_000
    t[5], t[6] = 3_000_000_000, 0  # whole seconds (nanos 0), and t = 0 (empty timestamp)
    pos, quat = rng.normal(size=(300, n, 3)), rng.normal(size=(300, n, 4))
    pos[0], quat[0] = 0.0, [1.0, 0.0, 0.0, 0.0]  # zero fields are left out ...
    pos[1, 0, 1], quat[3, 2, 2] = -0.0, -0.0  # ... but -0.0 is not (its bits are not zero)
    pos[rng.random(pos.shape) < 0.1] = 0.0  # frames of many layouts (the encoder groups them)
    quat[rng.random(quat.shape) < 0.1] = 0.0
    msg = tf_template(names)
    expected = []
    for i in range(len(t)):
        sec, nsec = divmod(int(t[i]), 1_000_000_000)
        for tr, p, q in zip(msg.transforms, pos[i].tolist(), quat[i].tolist(), strict=True):
            tr.timestamp.seconds, tr.timestamp.nanos = sec, nsec
            tr.translation.x, tr.translation.y, tr.translation.z = p
            tr.rotation.w, tr.rotation.x, tr.rotation.y, tr.rotation.z = q
        expected.append(msg.SerializeToString())
    assert encode_frame_transforms(t, pos, quat, "world", names) == expected
    with pytest.raises(ValueError):  # a negative time has no varint
        encode_frame_transforms(t[:1] - 1, pos[:1], quat[:1], "world", names)


def test_intermediate_writes_and_long_body_names_give_the_same_payloads(tmp_path, monkeypatch):
    import feedsim.recording.writer as writer
    from feedsim.recording.backends import ThreadRecorder

    long_xml = XML.replace('name="tumbler"', 'name="' + "tumbler_with_a_very_long_body_name_" * 3 + '"')

    def record(path, cls, xml):
        with cls(path, tf_rate_hz=50.0) as rec:
            rec.write_metadata({"scenario": "unit", "seed": 1, "parameters": {}})
            sim = Simulation(CompiledScene(mujoco.MjModel.from_xml_string(xml), xml, {}), recorder=rec, tf_rate_hz=50.0)
            for _ in range(12):
                sim.step(20)
                sim.metrics(height_m=float(sim.data.xpos[1, 2]))
            rec.commit()
        return read_recording(path)

    ref = record(tmp_path / "ref.mcap", ThreadRecorder, XML)
    monkeypatch.setattr(writer, "BULK_FRAMES", 5)  # flushes every 5 frames mid-run
    chunked = record(tmp_path / "chunked.mcap", Recorder, XML)
    assert chunked.tf_payloads == ref.tf_payloads
    assert chunked.metrics["height_m"][1].tolist() == ref.metrics["height_m"][1].tolist()
    # written in several batches, the file is still the record-by-record writer's, byte for byte
    assert (tmp_path / "chunked.mcap").read_bytes() == (tmp_path / "ref.mcap").read_bytes()
    # a transform over 127 bytes: the protobuf runtime encodes it, frame by frame
    long_ref = record(tmp_path / "long_ref.mcap", ThreadRecorder, long_xml)
    long_new = record(tmp_path / "long.mcap", Recorder, long_xml)
    assert long_new.tf_payloads == long_ref.tf_payloads and len(long_new.tf_payloads) == 13


def test_many_records_without_frames_are_written_in_order(tmp_path, monkeypatch):
    import feedsim.recording.writer as writer

    monkeypatch.setattr(writer, "MAX_BUFFERED", 4)  # intermediate writes every 4 records
    path = tmp_path / "m.mcap"
    with Recorder(path) as rec:
        rec.write_metadata({"scenario": "unit", "seed": 0, "parameters": {}})
        for i in range(10):
            rec.write_metrics(i * 0.1, {"x_m": float(i)})
            rec.write_event(i * 0.1, "tick", str(i))
        rec.commit()
    r = read_recording(path)
    assert r.metrics["x_m"][1].tolist() == [float(i) for i in range(10)]
    assert [e["message"] for e in r.events] == [str(i) for i in range(10)]


@pytest.mark.parametrize(
    ("chunk_size", "batched"),
    [(1 << 20, True), (5000, True), (0, True), (5000, False)],  # one chunk, many, one per message; fallback
)
def test_batch_writer_writes_what_add_message_per_message_writes(chunk_size, batched):
    """BulkWriter.add_messages (NumPy-built Message records and indexes) gives the very bytes of
    the mcap package's Writer.add_message called once per message: records, chunk cuts, message
    indexes, statistics, CRCs; batches and single messages mixed.  Without the writer's private
    chunk builder (``batched`` False: a future mcap) it falls back to add_message, same bytes."""
    import io

    from mcap.writer import Writer

    from feedsim.recording.mcap_bulk import BulkWriter

    rng = np.random.default_rng(5)
    n = 2000 if chunk_size else 950  # a chunk per message is slow in the library (a zstd call each)
    chans = rng.integers(1, 4, n).tolist()
    times = rng.integers(0, 10**12, n).tolist()  # not sorted: start/end times are min/max
    datas = [rng.integers(0, 256, int(rng.integers(0, 300)), dtype=np.uint8).tobytes() for _ in range(n)]
    files = []
    for cls in (Writer, BulkWriter):
        fh = io.BytesIO()
        w = cls(fh, chunk_size=chunk_size, enable_data_crcs=True)
        if cls is BulkWriter:
            assert w._batched
            w._batched = batched
        w.start(library="test")
        schema = w.register_schema("s", "jsonschema", b"{}")
        for topic in ("/c", "/a", "/b"):
            w.register_channel(topic, "json", schema)
        w.add_attachment(0, 0, "a", "text/plain", b"123")
        if cls is Writer:
            for c, t, d in zip(chans, times, datas, strict=True):
                w.add_message(c, t, d, t)
        else:
            w.add_messages(chans[:900], times[:900], datas[:900])
            for c, t, d in zip(chans[900:905], times[900:905], datas[900:905], strict=True):
                w.add_message(c, t, d, t)
            w.add_messages(chans[905:908], times[905:908], datas[905:908])  # a small batch
            w.add_messages(chans[908:], times[908:], datas[908:])
        w.finish()
        files.append(fh.getvalue())
    assert files[0] == files[1]


def test_bulk_metrics_encoder_writes_what_metrics_json_writes(tmp_path):
    """The samples as Recorder.write_metrics buffers them, encoded by _encode_metrics (one orjson
    call over a NumPy array per name set, one template), give byte for byte metrics_json of each
    sample: mixed name sets in any order, non-finite values (null), ints and NumPy scalars, names
    that need escaping (quotes, %, newline, non-ASCII), floats whose text needs an exponent; and
    every payload is JSON that reads back exactly."""
    import json

    from feedsim.recording.writer import _encode_metrics, metrics_json

    rng = np.random.default_rng(3)
    name_sets = [("part_speed_m_s", "part_angular_speed_rad_s"), ("x_m",),
                 ('odd "name" %s %%', "tab\tnew\nline", "µ_m"), ()]  # fmt: skip
    specials = [0.0, -0.0, 1e-5, 1.5e-7, 1e16, 1e22, 5e-324, 1.7976931348623157e308, np.nan, np.inf, -np.inf, 3, True,
                "2.5"]  # the last: a numeric string, which float() (metrics_json) reads
    times, samples = [], []
    for i in range(400):
        names = name_sets[int(rng.integers(len(name_sets)))]
        vals = [rng.normal() * 10.0 ** int(rng.integers(-12, 12)) for _ in names]
        if i % 7 == 0 and names:
            vals[0] = specials[i // 7 % len(specials)]
        if i % 11 == 0 and names:
            vals[-1] = np.float32(vals[-1])
        times.append(i * 0.01 if i % 13 else float(i))
        samples.append(dict(zip(names, vals, strict=True)))
    with Recorder(tmp_path / "m.mcap") as rec:
        for t, sample in zip(times, samples, strict=True):
            rec.write_metrics(t, sample)
        got = _encode_metrics(rec._times, rec._m_runs, rec._m_values, rec._n_m)
    assert got == [metrics_json(t, s) for t, s in zip(times, samples, strict=True)]
    for t, s, payload in zip(times, samples, got, strict=True):
        back = json.loads(payload)
        assert back["t_s"] == t and list(back["values"]) == list(s)
        for name, v in s.items():
            v = float(v)
            assert back["values"][name] == (v if np.isfinite(v) else None)


def test_mesh_points_as_wire_bytes_match_point3_objects():
    """/scene (and prediction ghosts) put a mesh's triangle points into the TriangleListPrimitive
    as wire bytes parsed by upb (feedsim.recording.foxglove._points_field) instead of one Point3
    object per vertex: the serialised message is the one built from Point3 objects, zero
    coordinates left out and -0.0 kept alike."""
    from foxglove_schemas_protobuf.Point3_pb2 import Point3
    from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive

    from feedsim.recording.foxglove import _points_field

    rng = np.random.default_rng(4)
    pts = rng.normal(size=(300, 3))
    pts[rng.random(pts.shape) < 0.2] = 0.0
    pts[rng.random(pts.shape) < 0.05] = -0.0
    pts[:3] = [[0.0, 0.0, 0.0], [-0.0, 1e-300, 5e-324], [1e308, -1e308, 0.5]]
    for n in (0, 1, 300):
        ref = TriangleListPrimitive(points=[Point3(x=p[0], y=p[1], z=p[2]) for p in pts[:n].tolist()])
        got = TriangleListPrimitive()
        got.MergeFromString(_points_field(pts[:n]))
        assert got.SerializeToString() == ref.SerializeToString()
    # through scene_update: a mesh part (the drop-test's l-block) and its /scene bytes
    xml = """<mujoco><asset><mesh name="m" vertex="0 0 0  0.02 0 0  0 -0.0 0.01  0.01 0.01 0.01"/></asset>
      <worldbody><body name="p"><freejoint/><geom type="mesh" mesh="m"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
    from google.protobuf.timestamp_pb2 import Timestamp

    from feedsim.recording.foxglove import _color, _pose, scene_update
    from feedsim.recording.geometry import drawable_geoms

    (shape,) = drawable_geoms(model)
    tri = shape.vertices[shape.faces.reshape(-1)]
    assert tri.shape == (12, 3)  # four faces (MuJoCo moves the mesh to its centre: zeros are tested above)
    ent = SceneEntity(timestamp=Timestamp(), frame_id="p", id="p", frame_locked=True)
    ent.triangles.append(TriangleListPrimitive(pose=_pose(shape), points=[Point3(x=p[0], y=p[1], z=p[2])
                         for p in tri.tolist()], color=_color(shape.rgba)))  # fmt: skip
    assert scene_update(model).SerializeToString() == SceneUpdate(entities=[ent]).SerializeToString()

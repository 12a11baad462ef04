"""Offline Rerun playback, and Rerun's own tools accepting our files."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from feedsim.cli import main
from feedsim.recording.reader import read_recording
from feedsim.runner import run_scenario

RERUN = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("rec") / "l-block.mcap"
    run_scenario("drop-test", seed=4, overrides={"part": "l-block"}, out=out)
    return out


def test_play_save_writes_rrd_that_rerun_verifies(recording, tmp_path, capsys):
    rrd = tmp_path / "out.rrd"
    assert main(["play", str(recording), "--save", str(rrd)]) == 0
    assert rrd.stat().st_size > 0
    assert not list(tmp_path.glob(".*.tmp"))
    if RERUN is None:
        pytest.skip("rerun CLI not installed")
    r = subprocess.run([RERUN, "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr


def test_play_rrd_content_has_geometry_and_poses(recording, tmp_path):
    if RERUN is None:
        pytest.skip("rerun CLI not installed")
    rrd = tmp_path / "out.rrd"
    assert main(["play", str(recording), "--save", str(rrd)]) == 0
    r = subprocess.run([RERUN, "rrd", "print", "-vv", str(rrd)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    text = r.stdout
    for needle in ("/world/part/part_visual", "Mesh3D:vertex_positions", "Transform3D:quaternion",
                   "/metrics/part_speed_m_s", "index_name: sim_time", "/world/predicted/part/rest_pose",
                   "/checks", "TextDocument:text"):
        assert needle in text, needle
    # The part's pose column holds one row per /tf frame of the recording.
    rows = [int(m.group(1)) for m in re.finditer(r"with (\d+) rows .* - /world/part - ", text)]
    assert rows == [len(read_recording(recording).tf_times_s)]


def test_rerun_mcap_convert_accepts_our_file(recording, tmp_path):
    if RERUN is None:
        pytest.skip("rerun CLI not installed")
    out = tmp_path / "conv.rrd"
    r = subprocess.run([RERUN, "mcap", "convert", str(recording), "-o", str(out)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    v = subprocess.run([RERUN, "rrd", "verify", str(out)], capture_output=True, text=True, timeout=300)
    assert v.returncode == 0, v.stderr


def test_play_rejects_wrong_suffix(recording, tmp_path, capsys):
    assert main(["play", str(recording), "--save", str(tmp_path / "x.txt")]) == 2
    assert ".rrd" in capsys.readouterr().err


def test_flat_mesh_gives_each_face_its_own_normal():
    import numpy as np
    import trimesh

    from feedsim.playback.shapes import feature_edges, flat_mesh

    box = trimesh.creation.box(extents=(0.04, 0.03, 0.02))
    pos, idx, normals = flat_mesh(box.vertices, box.faces)
    assert pos.shape == (3 * len(box.faces), 3) and idx.shape == box.faces.shape
    # the three corners of a face share its normal exactly, and it is the face's (trimesh) normal
    np.testing.assert_allclose(normals.reshape(-1, 3, 3), np.repeat(box.face_normals[:, None], 3, axis=1), atol=1e-12)
    # a box's outline is its 12 edges, not the diagonals of its triangulated faces
    assert len(feature_edges(box.vertices, box.faces)) == 12


def test_summary_text_shows_checks_and_never_a_unit_alone():
    from feedsim.playback import summary as text

    md = {"scenario": "drop-test", "seed": 1, "device": "testbed", "parameters": {"com": "", "friction": 0.5,
                                                                                  "drop_height_m": 0.03},
          "units": {"com": "m", "friction": None, "drop_height_m": "m"}}
    checks = [{"name": "rest_com_height_m", "predicted": 0.01, "simulated": 0.0099, "tolerance": 1e-4, "passed": False}]
    summary = {"metrics": {"settle_time_s": 0.37}, "checks": checks, "notes": ["a note"]}
    info = text.info_markdown(md, summary)
    assert "| com | — |" in info and "| drop_height_m | 0.03 m |" in info and "| settle_time_s | 0.37 |" in info
    table = text.checks_markdown(summary)
    assert "checks: 0/1 passed" in table and "| rest_com_height_m | 0.01 | 0.0099 | 1.000e-04 | **NO** |" in table
    line = text.event_line({"kind": "summary", "data": summary})
    assert line.startswith("summary: 0/1 checks passed (failed: rest_com_height_m)") and "settle_time_s = 0.37" in line
    assert text.metric_groups(["part_speed_m_s", "part_angular_speed_rad_s", "tracking_error_max_m", "jets"]) == {
        "angular speed (rad/s)": ["part_angular_speed_rad_s"],
        "other": ["jets"],
        "speed (m/s)": ["part_speed_m_s"],
        "length (m)": ["tracking_error_max_m"],
    }


def test_metric_views_split_a_unit_group_by_scale_and_the_blueprint_tabs_the_overflow(recording):
    """A 2e-5 rad error is not drawn on the axis of a 1.5 rad angle (it would be a flat line at 0):
    series of one unit more than SCALE_SPLIT apart get views of their own; past MAX_METRIC_VIEWS the
    views become tabs in the last slot, none merged with another."""
    import numpy as np

    from feedsim.playback import blueprints
    from feedsim.playback import summary as text

    t = np.array([0.0, 0.1, 0.2])
    series = {
        "orientation_error_to_plan_rad": (t, np.array([1.5, 0.7, 0.01])),
        "step_orientation_error_vs_first_order_rad": (t, np.array([np.nan, 2.4e-5, -1e-6])),  # null sample: NaN
        "heading_rad": (t, np.array([0.2, -0.9, 0.3])),  # within 1e3 of the largest: same view
        "part_speed_m_s": (t, np.array([0.1, 0.1, 0.0])),
        "still_m_s": (t, np.zeros(3)),  # no scale: the group's first view
        "a_count": (t, np.array([1.0, 2.0, 3.0])),  # no unit: "other", the last view
        "x_m": (t, np.array([0.3, 0.2, 0.1])),
        "err_m": (t, np.array([4e-9, 1e-9, 0.0])),
    }
    views = text.metric_views(series)
    assert views == {
        "angle (rad)": ["heading_rad", "orientation_error_to_plan_rad"],
        "angle (rad), <= 2.400e-05": ["step_orientation_error_vs_first_order_rad"],
        "speed (m/s)": ["part_speed_m_s", "still_m_s"],
        "length (m)": ["x_m"],
        "length (m), <= 4.000e-09": ["err_m"],
        "other": ["a_count"],
    }
    assert list(views)[-1] == "other"
    assert text.metric_views({"x_m": (t, np.array([0.3, 0.2, 0.1]))}) == text.metric_groups(["x_m"])

    rec = read_recording(recording)
    rec.metrics.update(series)
    shapes: dict = {}
    root = blueprints.make_blueprint(rec, shapes).root_container
    right = root.contents[1]
    k = blueprints.MAX_METRIC_VIEWS
    kinds = [type(c).__name__ for c in right.contents]
    assert kinds[: k - 1] == ["TimeSeriesView"] * (k - 1) and kinds[k - 1] == "Tabs" and kinds[k] != "TimeSeriesView"
    assert {type(v).__name__ for v in right.contents[k - 1].contents} == {"TimeSeriesView"}
    shown = {v.name: [str(c) for c in v.contents] for v in _views(right) if type(v).__name__ == "TimeSeriesView"}
    series_all, _ = text.split_metrics(rec.metrics)
    assert shown == {g: [f"$origin/{n}" for n in names] for g, names in text.metric_views(series_all).items()}


def test_blueprint_framing_is_device_driven(recording):
    import numpy as np

    from feedsim.playback import blueprints
    from feedsim.playback.rerun_play import compile_attached_model
    from feedsim.recording.geometry import drawable_geoms

    rec = read_recording(recording)
    shapes: dict = {}
    for s in drawable_geoms(compile_attached_model(rec)):
        shapes.setdefault(s.body, []).append(s)
    assert blueprints.moving_bodies(rec) == ["part"]
    cam = blueprints.framing_for(rec, shapes)
    rest = rec.positions[-1, rec.frame_names.index("part")]
    # testbed: the camera looks at the part at rest (within its size, ~3 cm) from above the plate
    assert np.linalg.norm(cam.target_m - rest) < 0.03 and cam.eye_m[2] > rest[2]
    assert 0.05 < np.linalg.norm(cam.eye_m - cam.target_m) < 0.6  # close enough to see the part's shape
    # an unknown device falls back to the moving bodies' bounding box over the recording
    rec.metadata["device"] = "no-such-device"
    generic = blueprints.framing_for(rec, shapes)
    track = rec.positions[:, rec.frame_names.index("part")]
    assert np.all(generic.target_m >= track.min(axis=0) - 0.05) and np.all(generic.target_m <= track.max(axis=0) + 0.05)
    from feedsim.playback import summary as text

    views = list(_views(blueprints.make_blueprint(rec, shapes).root_container))
    kinds = [(type(v).__name__, v.name, v.origin) for v in views]
    assert kinds[0][0] == "Spatial3DView" and kinds[0][2] == "world"
    # one time-series view per metric group (split by scale), each plotting exactly its metrics
    groups = text.metric_views(rec.metrics)
    series = {v.name: v for v in views if type(v).__name__ == "TimeSeriesView"}
    assert set(series) == set(groups) and all(v.origin == "metrics" for v in series.values())
    for name, names in groups.items():
        assert [str(c) for c in series[name].contents] == [f"$origin/{n}" for n in names]
    assert ("TextDocumentView", "checks", "checks") in kinds and ("TextLogView", "events", "events") in kinds
    assert not any(v.origin == blueprints.SINGLE_METRICS for v in views)  # drop-test: every metric is a time series

    # a metric sampled once (a scenario's final value) goes to a table, not to a plot of one point
    t_end = float(rec.tf_times_s[-1])
    rec.metrics["settle_time_s"] = (np.array([t_end]), np.array([0.37]))
    rec.metrics["part_mass_kg"] = (np.array([t_end]), np.array([0.012]))
    views = list(_views(blueprints.make_blueprint(rec, shapes).root_container))
    series = [v for v in views if type(v).__name__ == "TimeSeriesView"]
    plotted = {str(c).removeprefix("$origin/") for v in series for c in v.contents}
    assert plotted == {"part_speed_m_s", "part_angular_speed_rad_s"}
    assert [(type(v).__name__, v.origin) for v in views if v.origin == blueprints.SINGLE_METRICS] == [
        ("TextDocumentView", blueprints.SINGLE_METRICS)
    ]
    table = text.single_metrics_markdown(text.split_metrics(rec.metrics)[1])
    assert "| part_mass_kg | 0.012 |" in table and "| settle_time_s | 0.37 |" in table
    assert "part_speed_m_s" not in table


def _views(node):
    """The views of a blueprint container tree, depth first."""
    from rerun.blueprint.api import Container

    if not isinstance(node, Container):
        yield node
        return
    for child in node.contents:
        yield from _views(child)


def _panels(node):
    if node.get("type") == "panel":
        yield node
    for item in node.get("items", []):
        yield from _panels(item["content"])


def test_foxglove_layout_opens_3d_plots_log_and_checks_of_this_recording(recording, tmp_path):
    import json

    from foxglove_schemas_protobuf.Log_pb2 import Log
    from mcap.reader import make_reader

    out = tmp_path / "layout.json"
    assert main(["play", str(recording), "--foxglove-layout", str(out)]) == 0
    layout = json.loads(out.read_text())
    panels = {p["panelType"]: p for p in _panels(layout["content"])}
    assert set(panels) == {"ThreeDee", "Plot", "Table", "Log"}
    with open(recording, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        schema_of = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        logs = [Log.FromString(m.data) for _, _, m in reader.iter_messages(topics=["/feedsim/log"])]
    # every topic the layout shows is in the recording, with the schema its panel reads
    for topic in panels["ThreeDee"]["config"]["topics"]:
        assert schema_of[topic] == "foxglove.SceneUpdate"
    assert schema_of[panels["Log"]["config"]["topicToRender"]] == "foxglove.Log"
    rec = read_recording(recording)
    plotted = {s["value"].removeprefix("/feedsim/metrics.values.") for p in _panels(layout["content"])
               if p["panelType"] == "Plot" for s in p["config"]["paths"]}
    assert plotted == set(rec.metrics)
    # the log carries every event, the summary spelled out
    assert len(logs) == len(rec.events) and logs[-1].message.startswith("summary: 4/4 checks passed")
    cam = panels["ThreeDee"]["config"]["cameraState"]
    rest = rec.positions[-1, rec.frame_names.index("part")]
    assert abs(cam["target"][0] - rest[0]) < 0.03 and abs(cam["target"][1] - rest[1]) < 0.03


def test_play_needs_an_output(recording, capsys):
    assert main(["play", str(recording)]) == 2
    assert "--save" in capsys.readouterr().err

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
                   "/metrics/part_speed_m_s", "index_name: sim_time"):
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

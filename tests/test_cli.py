"""The CLI contract: JSON outputs and one-line errors with exit status 2."""

from __future__ import annotations

import json
import subprocess

import pytest

from feedsim.cli import main


def _run(cmd, *args):
    return subprocess.run([*cmd, *args], capture_output=True, text=True, timeout=300)


def test_list_json(capsys):
    assert main(["list", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    names = {s["name"] for s in payload["scenarios"]}
    assert "drop-test" in names
    for s in payload["scenarios"]:
        assert set(s) >= {"name", "device", "description"}


def test_run_json_fields(tmp_path, capsys):
    out = tmp_path / "r.mcap"
    assert main(["run", "drop-test", "--seed", "2", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert set(s) >= {"scenario", "seed", "recording", "sim_time_s", "wall_time_s", "metrics", "checks"}
    assert s["recording"] == str(out) and out.is_file()
    for c in s["checks"]:
        assert set(c) == {"name", "predicted", "simulated", "tolerance", "passed"}


def test_parts_json_lists_3d_builtins(capsys):
    assert main(["parts", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["parts"]
    assert {"box", "l-block"} <= {r["name"] for r in rows if r["kind"] == "3d"}


@pytest.mark.parametrize(
    "args, needle",
    [
        (["run", "no-such-scenario"], "unknown scenario"),
        (["run", "drop-test", "--set", "bogus=1"], "unknown parameter 'bogus'"),
        (["run", "drop-test", "--set", "friction=abc"], "expected float"),
        (["run", "drop-test", "--set", "friction=-0.1"], "must be >= 0"),
        (["run", "drop-test", "--set", "friction=nan"], "must be finite"),
        (["run", "drop-test", "--set", "noequals"], "expected KEY=VALUE"),
        (["run", "drop-test", "--set", "part=/nonexistent/part.stl"], "no such file"),
        (["run", "drop-test", "--seed", "x"], "argument --seed: expected an integer"),
        (["play", "/nonexistent/rec.mcap", "--save", "/tmp/x.rrd"], "no such file"),
        (["parts", "no-such-part"], "unknown part"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, needle, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert needle in err
    assert "Traceback" not in err


def test_subprocess_bad_input_no_traceback(feedsim_cmd, tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("garbage\n")
    r = _run(feedsim_cmd, "run", "drop-test", "--set", f"part={bad}", "--out", str(tmp_path / "x.mcap"))
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert r.stdout == ""
    assert not (tmp_path / "x.mcap").exists()  # nothing written for a run that never started


def test_subprocess_json_is_one_object(feedsim_cmd, tmp_path):
    r = _run(feedsim_cmd, "run", "drop-test", "--no-record", "--json")
    assert r.returncode == 0, r.stderr
    json.loads(r.stdout)  # exactly one JSON document on stdout
    assert r.stdout.count("\n") == 1

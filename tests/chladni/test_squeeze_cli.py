"""``feedsim squeeze ...`` through the CLI core: JSON fields, errors as one line, exit codes."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from feedsim.cli import main


def _run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_equilibria_json_fields(capsys):
    rc, out, err = _run(capsys, "squeeze", "equilibria", "R10", "--json")
    assert rc == 0 and err == ""
    data = json.loads(out)  # exactly one JSON object on stdout
    assert {"part", "stable", "unstable", "symmetry_order"} <= set(data)
    assert data["part"] == "R10" and data["symmetry_order"] == 2
    assert data["stable"] == sorted(data["stable"]) and data["unstable"] == sorted(data["unstable"])
    assert all(0 <= t < 2 * math.pi for t in data["stable"] + data["unstable"])
    # Table 1 (two printed decimals): R10 stable 0.97, 2.18, 4.11, 5.32
    assert data["stable"] == pytest.approx([0.97, 2.18, 4.11, 5.32], abs=0.005)
    assert [d["theta"] for d in data["stable_details"]] == pytest.approx(data["stable"], abs=1e-11)


def test_plan_json_fields(capsys):
    rc, out, _ = _run(capsys, "squeeze", "plan", "R30", "--json")
    data = json.loads(out)
    assert rc == 0 and data["model"] == "field" and len(data["angles"]) == 1
    assert {"part", "model", "angles", "final_orientations", "margins"} <= set(data)
    rc, out, _ = _run(capsys, "squeeze", "plan", "square", "--model", "gripper", "--json")
    data = json.loads(out)
    assert rc == 0 and data["model"] == "gripper" and len(data["angles"]) == 1
    # the gripper leaves a square flat (Fig. 11): final orientations are multiples of pi/2
    assert all(abs(math.remainder(t, math.pi / 2)) < 1e-9 for t in data["final_orientations"])


def test_plot_writes_png_and_svg(capsys, tmp_path):
    png = tmp_path / "r10.png"
    rc, out, _ = _run(capsys, "squeeze", "plot", "R10", "--out", str(png), "--json")
    assert rc == 0 and json.loads(out)["out"] == str(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = tmp_path / "t.svg"
    assert _run(capsys, "squeeze", "plot", "T", "--out", str(svg), "--model", "gripper")[0] == 0
    assert b"<svg" in svg.read_bytes()[:500]


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ('{"vertices": [[0,0],[1,1],[1,0],[0,1]]}', "polygon is self-intersecting at vertex 2"),
        ('{"vertices": [[0,0],[1,0]]}', "polygon needs at least 3 vertices"),
        ("not json", "malformed JSON"),
    ],
)
def test_bad_part_file_is_one_line_exit_2(capsys, tmp_path, content, message):
    f = tmp_path / "x.json"
    f.write_text(content)
    rc, out, err = _run(capsys, "squeeze", "equilibria", str(f), "--json")
    assert rc == 2 and out == ""
    assert err.startswith(f"error: part file {f}: {message}")
    assert err.count("\n") == 1 and "Traceback" not in err


def test_unknown_part_and_usage_errors(capsys, tmp_path):
    rc, _, err = _run(capsys, "squeeze", "plan", "nosuch")
    assert rc == 2 and err.startswith("error: unknown part 'nosuch' (built-ins: R10") and err.count("\n") == 1
    rc, _, err = _run(capsys, "squeeze", "plan", "R10", "--model", "magnet")
    assert rc == 2 and err.count("\n") == 1 and "invalid choice" in err
    rc, _, err = _run(capsys, "squeeze")
    assert rc == 2 and err.count("\n") == 1
    rc, _, err = _run(capsys, "squeeze", "plot", "R10", "--out", str(tmp_path / "a.pdf"))
    assert rc == 2 and "expected a .png or .svg" in err


def test_console_script_subprocess(tmp_path):
    exe = Path(sys.executable).parent / "feedsim"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "feedsim"]
    bad = tmp_path / "bad.json"
    bad.write_text('{"vertices": [[0, 0], [2, 0], [2, 2], [1, -1]]}')
    proc = subprocess.run([*cmd, "squeeze", "equilibria", str(bad)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.startswith(f"error: part file {bad}: polygon is self-intersecting at vertex")
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    ok = subprocess.run([*cmd, "squeeze", "equilibria", "R20", "--json"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0
    assert json.loads(ok.stdout)["stable"] == pytest.approx([1.29, 1.85, 4.43, 4.99], abs=0.005)
